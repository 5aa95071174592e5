#pragma once
// Two-rotation calibration logs made without the simulator (issue 16: estimators tested on
// inputs made differently). A kinematic chain of its own (not sdk/sim's Pepper):
//   foot_T_head = Tz(0.33) Ry(knee) Tz(0.27) Ry(hip_pitch) Rx(hip_roll) Tz(0.45) Rz(yaw)
//                 Ry(pitch) Tz(0.09)
// The base stands still (odom_T_foot fixed); each station's joints are the commanded head angles
// plus a small real tracking error (legs sag a little), and the encoders read them with
// Gaussian noise encoder_noise_rad per joint per station (a station average). The device is
// rigidly mounted; its station pose is world_T_odom odom_T_head head_T_device with Gaussian
// rotation (rad, per axis, device frame) and position (m, per axis) noise. A floor sample gives
// the device's height above the floor and the floor's normal in the device frame, with the
// documented HoloLens plane error (3 mm, 3 mrad) that is *not* averaged down by a station: it
// is piecewise constant and kept for the next station with probability floor_keep_probability
// (the app redraws it every ~2 s, a station takes ~1-4 s); the app brings the plane's normal
// into the device frame through its own noisy pose (the simulator uses the true pose).

#include <Eigen/Geometry>
#include <cstdint>
#include <utility>
#include <vector>

#include "calibration/calibration_log.h"

namespace holonav::testing {

enum class StationLayout {
  kMinimal,   ///< 5 stations (yaw, pitch): (0,0) (+a,0) (-a,0) (0,p) (+a/2,p/2): 2 turns, 2 nods
  kBehavior,  ///< the calibration behavior's 6: (0,0) (+a,0) (-a,0) (0,0) (0,p) (0,0)
};
const char* StationLayoutName(StationLayout layout);

struct HandEyeLogOptions {
  StationLayout layout = StationLayout::kMinimal;
  double head_yaw_rad = 0.7;          ///< a
  double head_pitch_rad = -0.35;      ///< p
  double device_noise_m = 0.8e-3;     ///< per axis, per station
  double device_noise_rad = 0.8e-3;   ///< per axis, per station
  double encoder_noise_rad = 1.5e-3;  ///< per joint, per station
  bool floor = true;                  ///< stations carry a floor sample
  double floor_height_noise_m = 3e-3;
  double floor_normal_noise_rad = 3e-3;  ///< per tilt axis
  double floor_keep_probability = 0.5;
  std::uint64_t seed = 1;
};

struct HandEyeLog {
  calibration::CalibrationLog log;
  Eigen::Isometry3d head_T_device = Eigen::Isometry3d::Identity();  ///< the truth
};

HandEyeLog MakeHandEyeLog(const HandEyeLogOptions& options);

}  // namespace holonav::testing
