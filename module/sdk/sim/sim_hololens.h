#pragma once
// The simulated HoloLens (device model). It rides on a SimPepper: at each 60 Hz sample its
// true pose is the chain  world_T_device = world_T_map · map_T_foot · foot_T_head · head_T_device
// (true foot, true head including torso sway, the true mount). What it reports (defaults in
// SimHoloLensOptions, documented in docs/simulation.md):
//   - stamp on the device clock = robot time + clock_offset_s; delivered to the listener when
//     the robot clock reaches received = sample time + latency (+ jitter, in order, as TCP);
//   - pose jitter: Gaussian, position_noise_m per axis, rotation_noise_rad per axis;
//   - drift: one rigid error E of the device's world (what SLAM drift is: the device keeps
//     integrating its motion along its believed heading), measured = E * true, grown with each
//     metre the device travels: a translation of drift_fraction of it in a horizontal
//     direction that turns slowly (correlation drift_direction_correlation_m), and a yaw random
//     walk of yaw_drift_rad_per_m per sqrt(metre) about the device's own position (so the
//     device does not jump; what it then travels is rotated). Travel is counted on a leash: a
//     reference point follows the device at up to drift_travel_slack_m behind and only its
//     motion counts, so shaking or turning the head in place is not travel. The walls the
//     device sees around it now are E * (true walls);
//   - tracking losses (the pose freezes, tracking "lost") and relocalisation jumps;
//   - floor: the plane the app sends (world frame), with floor_plane_*_noise as a
//     piecewise-constant error redrawn every floor_plane_period_s (the app's plane estimate is
//     refitted now and then, not per pose), tilting about the floor below the device at the
//     refit. The robot's floor sample (height, normal in the device frame) comes from it through
//     the pose received (behavior::FloorSampleFromPlane), in the simulation as on the robot.

#include <Eigen/Geometry>
#include <deque>
#include <functional>
#include <random>
#include <vector>

#include "common/result.h"
#include "localization/stream_records.h"
#include "sdk/sim/sim_pepper.h"

namespace holonav::sim {

/// The paper's Table-1 two-rotation mean (method.md §2.4): the default true mount.
Eigen::Isometry3d PaperHeadTDevice();

struct TrackingLoss {
  double start_s = 0.0;  ///< robot clock
  double end_s = 0.0;
};

struct RelocalisationJump {
  double at_s = 0.0;                              ///< robot clock
  double dx_m = 0.0, dy_m = 0.0, dyaw_rad = 0.0;  ///< world frame
};

struct SimHoloLensOptions {
  std::uint64_t seed = 2;
  double rate_hz = 60.0;
  double latency_s = 0.030;         ///< transport latency, mean
  double latency_jitter_s = 0.005;  ///< its Gaussian sigma (received never before stamp+1 ms)
  double clock_offset_s = 1000.0;   ///< device clock minus robot clock
  double position_noise_m = 0.0015;
  double rotation_noise_rad = 0.002;
  double drift_fraction = 0.01;                     ///< position drift per metre travelled
  double yaw_drift_rad_per_m = 0.1 * M_PI / 180.0;  ///< random walk: sigma per sqrt(metre)
  double drift_travel_slack_m = 0.3;  ///< motion within this of the reference is not travel
  double drift_direction_correlation_m = 30.0;
  /// The floor plane the app sends (world frame; the robot brings it into the device frame
  /// through the pose it receives): its error's σs, the app's documented 3 mrad / 3 mm, and how
  /// often it is redrawn (the app refits its plane now and then, not per pose).
  double floor_plane_normal_noise_rad = 0.003;
  double floor_plane_height_noise_m = 0.003;
  double floor_plane_period_s = 2.0;
  Eigen::Isometry3d head_T_device = PaperHeadTDevice();  ///< the true mount
  /// The HoloLens world frame on the map: planar x, y, yaw, and the height of its origin
  /// above the floor (the app starts where the device is). Gravity-aligned: no roll/pitch.
  Eigen::Vector3d map_T_world_planar = Eigen::Vector3d(0.0, 0.0, 0.0);
  double world_origin_height_m = 1.2;
  std::vector<TrackingLoss> losses;
  std::vector<RelocalisationJump> jumps;

  Status Validate() const;
  /// The true map_T_world these options describe.
  Eigen::Isometry3d MapTWorld() const;
};

/// One measurement as the app would send it.
struct DeviceMeasurement {
  localization::DeviceSample sample;  ///< world_T_device with noise and drift
  Eigen::Vector4d floor_plane_world = Eigen::Vector4d(0, 0, 1, 0);  ///< a, b, c, d
  // Truth, for tests and benchmarks only.
  double true_time_s = 0.0;  ///< robot clock at the instant measured
  Eigen::Isometry3d true_world_T_device = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d true_map_T_foot = Eigen::Isometry3d::Identity();
};

class SimHoloLens {
 public:
  /// Attaches to `robot` (as a step listener); `robot` must outlive this object.
  SimHoloLens(const SimHoloLensOptions& options, SimPepper& robot);

  /// Called when a measurement arrives at the robot (robot clock >= received).
  void SetListener(std::function<void(const DeviceMeasurement&)> listener) {
    listener_ = std::move(listener);
  }

  /// The true pose now (no noise, no drift).
  Eigen::Isometry3d TrueWorldTDevice() const;
  const SimHoloLensOptions& Options() const { return options_; }
  /// The current drift: the rigid error of the device's world (measured = E * true), and the
  /// error it makes of the device's position and heading now.
  const Eigen::Isometry3d& DriftTransform() const { return drift_; }
  Eigen::Vector3d DriftPosition() const;
  double DriftYaw() const;

 private:
  void OnStep(double now);
  DeviceMeasurement Measure(double now);

  SimHoloLensOptions options_;
  SimPepper& robot_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
  std::function<void(const DeviceMeasurement&)> listener_;
  Eigen::Isometry3d world_T_map_;
  double next_sample_s_ = 0.0;
  double last_received_s_ = -1e9;
  /// The sent floor plane's current error: a tilt (rotation vector, world frame) and a height.
  Eigen::Vector3d floor_plane_tilt_ = Eigen::Vector3d::Zero();
  double floor_plane_dz_m_ = 0.0;
  Eigen::Vector3d floor_plane_pivot_ = Eigen::Vector3d::Zero();  ///< floor point it tilts about
  double next_floor_plane_s_ = 0.0;
  std::deque<DeviceMeasurement> in_flight_;
  std::size_t next_jump_ = 0;
  // Drift state.
  bool travel_initialised_ = false;
  Eigen::Vector3d travel_reference_ = Eigen::Vector3d::Zero();
  double drift_direction_rad_ = 0.0;
  Eigen::Isometry3d drift_ = Eigen::Isometry3d::Identity();
  std::optional<Eigen::Isometry3d> last_tracked_world_T_device_;
};

}  // namespace holonav::sim
