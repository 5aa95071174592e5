#pragma once
// What the HoloNav service is doing, as the user follows it (tablet, memory events, the
// /holonav/status topic). Plain data; status_json.h turns it into JSON.
//
// The overall state, first match wins:
//   calibrating          a calibration sequence is running (the robot moves its head or base)
//   navigating           going to a goal with localization ok
//   lost                 localization is not ok (navigation, if any, is paused)
//   waiting_for_device   no HoloLens pose for device_timeout_s (not paired, or disconnected)
//   needs_calibration    no head <-> device calibration yet
//   needs_alignment      calibrated, but the HoloLens world is not aligned to the floor map
//   idle                 ready: a goal may be given
// Every change of the overall state carries a reason ("goal reached", "HoloLens tracking lost").

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace holonav::service {

enum class CalibrationState { kNone, kRunning, kDone };
enum class NavigationState { kIdle, kNavigating, kPaused };

const char* CalibrationStateName(CalibrationState state);
const char* NavigationStateName(NavigationState state);

struct DeviceStatus {
  bool connected = false;                ///< a pose arrived within device_timeout_s
  std::string tracking = "Unavailable";  ///< Windows SpatialLocatability name
  std::size_t poses = 0;                 ///< received since start
};

struct CalibrationSummary {
  std::string method;   ///< "two-rotation" | "horizontal"
  std::string created;  ///< ISO-8601 UTC
  Eigen::Isometry3d head_T_device = Eigen::Isometry3d::Identity();
  Eigen::Vector3d stddev_translation_m = Eigen::Vector3d::Constant(NAN);
  Eigen::Vector3d stddev_rotation_rad = Eigen::Vector3d::Constant(NAN);
  std::map<std::string, double> residual_rms;  ///< per term, the term's unit
};

struct CalibrationStatus {
  CalibrationState state = CalibrationState::kNone;
  std::string method;                        ///< of the running (or last) calibration
  double progress = 0.0;                     ///< [0, 1] while running
  std::string step;                          ///< what the robot does now
  std::optional<CalibrationSummary> result;  ///< the calibration in force
  std::string last_error;                    ///< why the last attempt failed or was cancelled
};

struct AlignmentStatus {
  bool aligned = false;
  Eigen::Vector3d map_T_world = Eigen::Vector3d::Zero();  ///< planar x, y (m), yaw (rad)
  double inlier_ratio = 0.0;
  double residual_rms_m = 0.0;
  int reanchors = 0;
};

struct LocalizationStatus {
  std::string state = "initializing";  ///< initializing | ok | suspect | lost
  std::string reason;
  std::optional<Eigen::Vector3d> map_T_foot;    ///< x, y, yaw on the map, now
  std::optional<Eigen::Vector3d> world_T_foot;  ///< x, y, yaw in the HoloLens world
  std::optional<Eigen::Vector3d> map_T_device;  ///< the HoloLens on the map (aligned), now
  /// The encoders' lag in use (s, against the clock mapping) and its standard deviation; the
  /// prior's until measured (lag_measurements 0).
  std::optional<double> encoder_lag_s;
  double encoder_lag_sigma_s = INFINITY;
  std::size_t lag_measurements = 0;
};

struct NavigationStatus {
  NavigationState state = NavigationState::kIdle;
  std::optional<Eigen::Vector3d> goal;  ///< x, y, yaw
  std::vector<Eigen::Vector2d> path;    ///< the global plan in force
  std::string last_result;              ///< "goal reached", "stopped", "blocked: ..."
  std::string waiting;  ///< why the robot stands still while navigating; empty when it moves
  /// The base sensors: "ok", "slow" (not updating: the robot slows down) or "stalled" (stopped).
  std::string sensors = "ok";
  double sensor_age_s = 0.0;       ///< since the lasers' values last changed
  std::size_t obstacle_cells = 0;  ///< cells in the live layer
  int replans = 0;                 ///< plans made again around obstacles (this goal)
};

struct ServiceStatus {
  std::string state = "waiting_for_device";
  std::string reason = "started";
  double time_s = 0.0;  ///< robot clock
  DeviceStatus device;
  CalibrationStatus calibration;
  AlignmentStatus alignment;
  LocalizationStatus localization;
  NavigationStatus navigation;
};

}  // namespace holonav::service
