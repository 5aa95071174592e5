#pragma once
// The HoloNav service: one object on the robot that ties together the HoloLens input, the
// calibration behavior, localization, alignment and navigation, and reports what it does. It is
// a thin state machine over three parts, each its own file: the calibration job
// (calibration_job.h: the motions, the solve, the file), the anchor keeper (anchor_keeper.h:
// the alignment and re-anchoring) and the navigator (navigator.h: the plan and DWA).
// SDK-agnostic: it talks to the robot through sdk::Motion / Memory / Tablet and a
// RobotClock; the libqi adapter (sdk/naoqi/) and the simulated Pepper both plug in.
//
// Threads:
//   - Methods (Calibrate, NavigateTo, Stop, ...) may be called from any thread (qi, HTTP,
//     tests). They check the state, record a request and return at once; a wrong state is an
//     error Status naming what is missing ("navigate: not calibrated: run calibrate first").
//   - Device input (OnDevicePose, OnFloor, OnTracking, OnMesh) comes from the bridge thread.
//   - Step() is the robot loop, on one thread: a robot sample into the localizer every
//     robot_sample_period_s, the 10 Hz control cycle (health, re-anchoring, DWA), and a
//     requested calibration sequence (which blocks that thread while the robot moves).
//   A mutex guards the state; it is never held across a call into the SDK, so SDK callbacks
//   (the simulated robot's step listeners) may call back into the service.
//   Stop and CancelCalibration also call Robot::interrupt at once (from the calling thread) so
//   that a blocking motion returns without waiting for the robot loop.
//
// Memory events (ALMemory): HoloNav/Status (status_json), HoloNav/CalibrationProgress
// {fraction, step}, HoloNav/GoalReached {reached, x, y, theta, reason}, HoloNav/Error
// {message}. The same status goes to AddStatusListener (the bridge's /holonav/status, the web
// page's /api/events).

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "behavior/device_feed.h"
#include "common/result.h"
#include "costmap/costmap.h"
#include "geometry/triangle_mesh.h"
#include "localization/localizer.h"
#include "map/occupancy_grid.h"
#include "sdk/memory.h"
#include "sdk/motion.h"
#include "sdk/tablet.h"
#include "service/anchor_keeper.h"
#include "service/calibration_job.h"
#include "service/navigator.h"
#include "service/service_options.h"
#include "service/service_status.h"

namespace holonav::service {

/// The robot as the service uses it. `interrupt` is called from any thread by Stop and
/// CancelCalibration: it must make a blocking motion return early (NAOqi: stopMove and
/// killTasksUsingResources; the simulated Pepper: its interrupt check).
struct Robot {
  sdk::Motion& motion;
  sdk::Memory& memory;
  sdk::Tablet& tablet;
  behavior::RobotClock& clock;
  std::function<void()> interrupt;
  /// Ends an interrupt: called by the robot loop before it moves the robot again.
  std::function<void()> resume;
};

/// The pairing code for the companion app, from whoever owns the bridge (may be empty: then
/// GetPairingCode is an error).
using PairingCodeSource = std::function<Result<std::string>()>;

class HoloNavService {
 public:
  /// Loads the map and the calibration file (a missing file: not calibrated; a broken one: not
  /// calibrated, HoloNav/Error says why and the file is left for inspection until a new
  /// calibration replaces it). Errors: invalid options, an unreadable map.
  static Result<std::unique_ptr<HoloNavService>> Create(Robot robot, const ServiceOptions& options,
                                                        PairingCodeSource pairing = nullptr);
  ~HoloNavService();

  // --- methods (bound to qi as calibrate, cancelCalibration, ...: service/methods.h) ---
  /// "two-rotation" (head nods and turns) or "horizontal" (base spins and drives; needs the
  /// alignment so that free space can be checked on the costmap). Returns at once.
  Status Calibrate(const std::string& method);
  /// Stops the robot at once; the calibration in force (and its file) is kept.
  Status CancelCalibration();
  CalibrationStatus GetCalibration() const;
  Result<std::string> GetPairingCode();
  /// The robot's pose on the map (m, rad) as a guess: aligns the HoloLens' spatial mesh to the
  /// floor map around it. Returns the alignment (refused: error with the reason; the previous
  /// alignment stays in force).
  Result<AlignmentStatus> SetInitialPose(double x, double y, double theta);
  /// Plans and starts driving to (x, y) on the map, ending at heading theta. Needs calibration,
  /// alignment and localization ok; a goal outside the map or in an obstacle is an error.
  Status NavigateTo(double x, double y, double theta);
  /// Stops everything at once (navigation, calibration). Always succeeds.
  Status Stop();
  /// x, y, theta of the foot on the map, now. Error when not localized.
  Result<Eigen::Vector3d> GetRobotPositionInMap() const;
  ServiceStatus GetStatus() const;

  // --- device input (the bridge's thread) ---
  /// A device pose, its stamp on the device clock, received on the robot clock.
  void OnDevicePose(double stamp_s, double received_s, const Eigen::Isometry3d& world_T_device);
  /// The floor plane (a, b, c, d) in the device's world frame, unit normal up.
  void OnFloor(const Eigen::Vector4d& plane_in_world);
  /// Tracking state by its SpatialLocatability name; only PositionalTrackingActive is ok.
  void OnTracking(const std::string& locatability);
  /// The surfaces of the spatial mesh that changed (world frame), merged into the mesh the
  /// service holds: they replace what it had where they lie (geometry/mesh_patches.h).
  void OnMesh(geometry::TriangleMesh mesh_in_world);

  /// Where GetPairingCode gets its code (the bridge's owner); set before other threads call.
  void SetPairingCodeSource(PairingCodeSource pairing) { pairing_ = std::move(pairing); }

  // --- listeners (called without the service's lock, from the thread that changed it) ---
  void AddStatusListener(std::function<void(const ServiceStatus&)> listener);
  void AddFootPoseListener(std::function<void(const localization::FootPose&)> listener);

  // --- the robot loop ---
  /// One robot period (blocks for a whole calibration sequence when one was requested).
  /// An SDK call that throws (the robot's NAOqi gone, a refused command) ends navigation and
  /// calibration as OnRobotUnavailable does; the loop goes on (and keeps trying the robot).
  void Step();
  /// Steps until `stop` is set.
  void Run(const std::atomic<bool>& stop);

  // --- the robot's own availability (the NAOqi session; any thread) ---
  /// The robot cannot be commanded (`reason`: NAOqi's session dropped, an SDK call failed):
  /// navigation and calibration end with the reason, goals and calibrations are refused, and
  /// the state is "robot_unavailable" until OnRobotAvailable.
  void OnRobotUnavailable(const std::string& reason);
  /// The robot answers again (a new NAOqi session; Step calls it after a period whose SDK calls
  /// all answered): the robot stays still; new goals are taken.
  void OnRobotAvailable();

  // --- for the web page and tests ---
  const nav::OccupancyGrid& Map() const { return map_; }
  const nav::Costmap& CostmapInUse() const { return navigator_->CostmapInUse(); }
  /// The rendered walls of the latest mesh (world frame, 2D), for the alignment overlay.
  std::vector<Eigen::Vector2d> MeshRender(std::size_t max_points) const;
  /// Is a goal acceptable (inside the map, traversable)? The reason when not.
  Status CheckGoal(double x, double y) const;
  /// What the robot's sensors see that the floor map does not have, now (any thread).
  struct LiveObstacles {
    double time_s = 0.0;                   ///< robot clock
    double resolution_m = 0.05;            ///< the cells' size
    std::vector<Eigen::Vector2d> cells;    ///< the live layer's cell centres, map frame
    std::vector<Eigen::Vector2d> returns;  ///< the last laser returns, map frame
  };
  LiveObstacles GetLiveObstacles() const;
  const ServiceOptions& Options() const { return options_; }

 private:
  HoloNavService(Robot robot, const ServiceOptions& options, nav::OccupancyGrid map);

  void RunCalibration(CalibrationJob::Method method);
  void ControlCycle(double now);
  /// Reads the base sensors' frame into the live layer (and a new mesh), applies it, and
  /// returns the speed the robot may drive at (0: the sensors stalled), with mutex_ held.
  double UpdateLiveLayerLocked(double now, bool localization_ok, const Eigen::Vector3d& velocity,
                               const Result<std::vector<double>>& values);
  Status CheckHorizontalSpace() const;                     // with mutex_ held
  std::optional<Eigen::Isometry3d> MapTFootNow() const;    // with mutex_ held
  std::optional<Eigen::Isometry3d> WorldTFootNow() const;  // with mutex_ held
  void UpdateOverallLocked(double now, const std::string& reason);
  void Publish(bool force);  // without mutex_: events and listeners on change
  void RaiseError(const std::string& message);
  /// ALMemory.raiseEvent that never throws: an event lost while the robot is away is no error
  /// of the caller (a web request, a qi call).
  void RaiseEvent(const std::string& name, const nlohmann::json& value);
  void StepRobot();
  /// OnRobotUnavailable; `reported` false for a failed SDK call (kept only when nothing else
  /// was reported).
  void RobotUnavailable(const std::string& reason, bool reported);
  void RebuildLocalizerLocked();
  /// The encoders' lag the calibration file recorded (the localizer's prior), if any.
  std::optional<io::EncoderLagRecord> calibrated_lag_;
  void TakeFootPosesLocked(std::vector<localization::FootPose>* out);
  void NotifyFootPoses(const std::vector<localization::FootPose>& poses);

  Robot robot_;
  ServiceOptions options_;
  nav::OccupancyGrid map_;
  PairingCodeSource pairing_;
  behavior::DeviceFeed feed_;

  mutable std::mutex mutex_;  // guards everything below
  ServiceStatus status_;
  std::string published_digest_;
  double last_published_s_ = -1e300;
  Eigen::Isometry3d head_T_device_;
  std::unique_ptr<localization::Localizer> localizer_;
  std::optional<localization::FootPose> latest_foot_;
  Eigen::Isometry3d odom_T_foot_now_ = Eigen::Isometry3d::Identity();
  std::optional<Eigen::Isometry3d> head_T_foot_now_;
  std::optional<Eigen::Isometry3d> world_T_device_latest_;
  double last_pose_received_ = -1e300;
  double last_stamp_ = -1e300;
  bool tracking_ok_ = false;
  std::optional<Eigen::Vector4d> floor_plane_;
  std::shared_ptr<const geometry::TriangleMesh> mesh_;
  bool mesh_changed_ = false;
  std::unique_ptr<AnchorKeeper> anchors_;                          ///< thread-safe itself
  Eigen::Isometry3d map_T_world_ = Eigen::Isometry3d::Identity();  ///< the keeper's, this cycle
  std::optional<CalibrationJob::Method> pending_job_;
  bool navigation_requested_ = false;  // a new goal for the robot loop to plan
  double paused_since_ = 0.0;
  localization::LocalizationState last_health_ = localization::LocalizationState::kInitializing;
  std::unique_ptr<Navigator> navigator_;
  /// The base sensors' last values and when they last changed (robot clock): a sensor whose
  /// values stay bit-identical while it sees something has stopped updating.
  std::vector<double> sensor_values_;
  double sensor_changed_s_ = -1e300;
  std::uint64_t mesh_generation_ = 0, mesh_generation_in_layer_ = 0;
  bool collision_ = false;
  std::vector<std::function<void(const ServiceStatus&)>> status_listeners_;
  std::vector<std::function<void(const localization::FootPose&)>> foot_listeners_;

  std::atomic<bool> cancel_requested_{false};
  std::atomic<bool> stop_requested_{false};
  std::string robot_unavailable_;  ///< why the robot cannot be commanded; empty: it can (mutex_)
  double next_control_s_ = 0.0;
  std::unique_ptr<sdk::Subscriber> move_failed_;
};

}  // namespace holonav::service
