#include "service/holonav_service.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "geometry/mesh_patches.h"
#include "geometry/rigid_transform.h"
#include "map/map_io.h"
#include "service/status_json.h"

namespace holonav::service {

using Eigen::Isometry3d;
using Eigen::Vector2d;
using Eigen::Vector3d;
using localization::LocalizationState;

const char* CalibrationStateName(CalibrationState state) {
  switch (state) {
    case CalibrationState::kNone:
      return "none";
    case CalibrationState::kRunning:
      return "running";
    case CalibrationState::kDone:
      return "done";
  }
  return "?";
}

const char* NavigationStateName(NavigationState state) {
  switch (state) {
    case NavigationState::kIdle:
      return "idle";
    case NavigationState::kNavigating:
      return "navigating";
    case NavigationState::kPaused:
      return "paused";
  }
  return "?";
}

Result<std::unique_ptr<HoloNavService>> HoloNavService::Create(Robot robot,
                                                               const ServiceOptions& options,
                                                               PairingCodeSource pairing) {
  if (Status s = options.Validate(); !s.ok) return Error{"invalid options: " + s.message};
  auto map = nav::LoadMapServerMap(options.map_yaml);
  if (!map) return Error{"cannot load the floor map: " + map.error()};
  std::unique_ptr<HoloNavService> service(new HoloNavService(robot, options, std::move(*map)));
  service->pairing_ = std::move(pairing);

  // The calibration in force from the last run.
  std::string load_error;
  auto loaded = CalibrationJob::Load(options.calibration_path);
  if (!loaded) {
    load_error = loaded.error();
    service->status_.calibration.last_error = load_error;
  } else if (*loaded) {
    service->head_T_device_ = (*loaded)->head_T_device;
    service->calibrated_lag_ = (*loaded)->encoder_lag;
    service->status_.calibration.state = CalibrationState::kDone;
    service->status_.calibration.result = (*loaded)->summary;
    service->status_.calibration.method = (*loaded)->summary.method;
  }
  service->RebuildLocalizerLocked();
  service->move_failed_ = robot.memory.subscriber("ALMotion/MoveFailed",
                                                  [raw = service.get()](const sdk::MemoryValue&) {
                                                    std::lock_guard<std::mutex> lock(raw->mutex_);
                                                    raw->collision_ = true;
                                                  });
  const double now = robot.clock.Now();
  {
    std::lock_guard<std::mutex> lock(service->mutex_);
    service->UpdateOverallLocked(now, "started");
  }
  service->next_control_s_ = now;
  if (!load_error.empty()) service->RaiseError(load_error);
  service->Publish(true);
  return service;
}

HoloNavService::HoloNavService(Robot robot, const ServiceOptions& options, nav::OccupancyGrid map)
    : robot_(robot), options_(options), map_(std::move(map)) {
  navigator_ =
      std::make_unique<Navigator>(map_, options_.costmap, options_.dwa, options_.navigation);
  anchors_ = std::make_unique<AnchorKeeper>(
      map_, AnchorKeeperOptions{options_.alignment, options_.reanchoring, options_.reanchor});
  head_T_device_ = options_.nominal_head_T_device;
}

HoloNavService::~HoloNavService() = default;

// ------------------------------------------------------------------------------ methods

Status HoloNavService::Calibrate(const std::string& method) {
  const auto job = CalibrationJob::MethodFromName(method);
  if (!job) {
    return Status::Failure("calibrate: unknown method \"" + method +
                           "\" (use \"two-rotation\" or \"horizontal\")");
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const double now = robot_.clock.Now();
    if (status_.calibration.state == CalibrationState::kRunning || pending_job_)
      return Status::Failure("calibrate: a calibration is already running");
    if (status_.navigation.state != NavigationState::kIdle)
      return Status::Failure("calibrate: the robot is navigating: stop first");
    if (!robot_unavailable_.empty())
      return Status::Failure("calibrate: the robot is unavailable: " + robot_unavailable_);
    if (now - last_pose_received_ > options_.device_timeout_s)
      return Status::Failure("calibrate: no HoloLens poses: pair the companion app first");
    if (!tracking_ok_) return Status::Failure("calibrate: the HoloLens is not tracking");
    if (*job == CalibrationJob::Method::kHorizontal) {
      if (Status s = CheckHorizontalSpace(); !s.ok)
        return Status::Failure("calibrate: " + s.message);
    }
    pending_job_ = job;
    cancel_requested_ = false;
    status_.calibration.state = CalibrationState::kRunning;
    status_.calibration.method = method;
    status_.calibration.progress = 0.0;
    status_.calibration.step = "starting";
    status_.calibration.last_error.clear();
    UpdateOverallLocked(now, "calibration (" + method + ") started");
  }
  Publish(false);
  return Status::Ok();
}

Status HoloNavService::CancelCalibration() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (status_.calibration.state != CalibrationState::kRunning)
      return Status::Failure("cancelCalibration: no calibration is running");
    cancel_requested_ = true;
  }
  if (robot_.interrupt) robot_.interrupt();
  return Status::Ok();
}

CalibrationStatus HoloNavService::GetCalibration() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return status_.calibration;
}

Result<std::string> HoloNavService::GetPairingCode() {
  if (!pairing_) return Error{"getPairingCode: no HoloLens bridge is running"};
  return pairing_();
}

Result<AlignmentStatus> HoloNavService::SetInitialPose(double x, double y, double theta) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(theta))
    return Error{"setInitialPose: x, y and theta must be finite numbers"};
  std::shared_ptr<const geometry::TriangleMesh> mesh;
  Eigen::Vector4d floor;
  Isometry3d world_T_foot;
  Vector2d anchor = Vector2d::Zero();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!map_.CellAt(x, y)) return Error{"setInitialPose: (x, y) is outside the floor map"};
    if (status_.calibration.state == CalibrationState::kRunning)
      return Error{"setInitialPose: a calibration is running"};
    if (status_.navigation.state != NavigationState::kIdle)
      return Error{"setInitialPose: the robot is navigating: stop first"};
    if (!mesh_) return Error{"setInitialPose: no spatial mesh from the HoloLens yet"};
    if (!floor_plane_) return Error{"setInitialPose: no floor plane from the HoloLens yet"};
    const auto w = WorldTFootNow();
    if (!w) return Error{"setInitialPose: no HoloLens pose yet"};
    mesh = mesh_;
    floor = *floor_plane_;
    world_T_foot = *w;
    if (world_T_device_latest_) anchor = world_T_device_latest_->translation().head<2>();
  }
  auto aligned_to =
      anchors_->Align(*mesh, floor, world_T_foot, x, y, theta, anchor, robot_.clock.Now());
  if (!aligned_to) {
    RaiseError("alignment refused: " + aligned_to.error());
    return Error{"setInitialPose: alignment refused: " + aligned_to.error() +
                 " (the previous alignment stays in force; move the guess and retry)"};
  }
  const nav::AlignmentResult& result = *aligned_to;
  AlignmentStatus aligned;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const double now = robot_.clock.Now();
    map_T_world_ = result.map_T_world;
    localizer_->SetMapTWorld(map_T_world_, Vector3d(anchor.x(), anchor.y(), 0.0));
    localizer_->ResetTrack();  // the step to the new alignment is not a jump
    latest_foot_.reset();      // it was on the previous alignment: wait for the next pose
    status_.alignment.aligned = true;
    status_.alignment.map_T_world = Vector3d(result.x, result.y, result.yaw);
    status_.alignment.inlier_ratio = result.inlier_ratio;
    status_.alignment.residual_rms_m = result.residual_rms_m;
    std::ostringstream reason;
    reason.precision(2);
    reason << std::fixed << "aligned (" << 100.0 * result.inlier_ratio
           << " % of the mesh on walls, " << 100.0 * result.residual_rms_m << " cm RMS)";
    UpdateOverallLocked(now, reason.str());
    aligned = status_.alignment;
  }
  Publish(false);
  return aligned;
}

Status HoloNavService::CheckGoal(double x, double y) const {
  return navigator_->CheckGoal(x, y);  // the costmap is read-only: no lock needed
}

Status HoloNavService::NavigateTo(double x, double y, double theta) {
  if (!std::isfinite(theta)) return Status::Failure("navigateTo: theta must be finite");
  if (Status s = CheckGoal(x, y); !s.ok) return Status::Failure("navigateTo: " + s.message);
  std::vector<Vector2d> path;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (status_.calibration.state == CalibrationState::kRunning)
      return Status::Failure("navigateTo: a calibration is running");
    if (!robot_unavailable_.empty())
      return Status::Failure("navigateTo: the robot is unavailable: " + robot_unavailable_);
    if (status_.calibration.state != CalibrationState::kDone)
      return Status::Failure("navigateTo: not calibrated: run calibrate first");
    if (!status_.alignment.aligned)
      return Status::Failure("navigateTo: not aligned to the floor map: setInitialPose first");
    const double now = robot_.clock.Now();
    const auto health = localizer_->HealthAt(now);
    const auto pose = MapTFootNow();
    if (health.state != LocalizationState::kOk || !pose)
      return Status::Failure("navigateTo: localization is not ok (" +
                             std::string(localization::StateName(health.state)) +
                             (health.reason.empty() ? "" : ": " + health.reason) + ")");
    auto started = navigator_->Start(geometry::ToPlanar(*pose).head<2>(), Vector3d(x, y, theta));
    if (!started) return Status::Failure("navigateTo: no path: " + started.error());
    const nav::Plan& plan = *started;
    stop_requested_ = false;
    collision_ = false;
    status_.navigation.state = NavigationState::kNavigating;
    status_.navigation.goal = Vector3d(x, y, theta);
    status_.navigation.path = plan.path;
    status_.navigation.last_result.clear();
    status_.navigation.waiting.clear();
    status_.navigation.replans = 0;
    std::ostringstream reason;
    reason.precision(2);
    reason << std::fixed << "navigating to (" << x << ", " << y << "), ";
    if (plan.found()) {
      reason << plan.length << " m";
    } else {
      reason << "waiting: the way is closed by obstacles the map does not have (" << plan.reason
             << ")";
    }
    UpdateOverallLocked(now, reason.str());
  }
  Publish(false);
  return Status::Ok();
}

Status HoloNavService::Stop() {
  stop_requested_ = true;
  bool calibrating = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    calibrating = status_.calibration.state == CalibrationState::kRunning;
    if (calibrating) cancel_requested_ = true;
  }
  if (robot_.interrupt) robot_.interrupt();
  return Status::Ok();
}

Result<Eigen::Vector3d> HoloNavService::GetRobotPositionInMap() const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!status_.alignment.aligned)
    return Error{"getRobotPositionInMap: not aligned to the floor map"};
  const auto health = localizer_->HealthAt(robot_.clock.Now());
  const auto pose = MapTFootNow();
  if (health.state == LocalizationState::kLost || !pose)
    return Error{"getRobotPositionInMap: not localized (" +
                 std::string(localization::StateName(health.state)) + ")"};
  return geometry::ToPlanar(*pose);
}

ServiceStatus HoloNavService::GetStatus() const {
  std::lock_guard<std::mutex> lock(mutex_);
  ServiceStatus s = status_;
  s.time_s = robot_.clock.Now();
  if (const auto p = MapTFootNow(); p && status_.alignment.aligned)
    s.localization.map_T_foot = geometry::ToPlanar(*p);
  if (const auto w = WorldTFootNow()) s.localization.world_T_foot = geometry::ToPlanar(*w);
  if (world_T_device_latest_ && status_.alignment.aligned)
    s.localization.map_T_device = geometry::ToPlanar(map_T_world_ * *world_T_device_latest_);
  return s;
}

std::vector<Vector2d> HoloNavService::MeshRender(std::size_t max_points) const {
  std::shared_ptr<const geometry::TriangleMesh> mesh;
  Eigen::Vector4d floor;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!mesh_ || !floor_plane_) return {};
    mesh = mesh_;
    floor = *floor_plane_;
  }
  return anchors_->RenderWalls(*mesh, floor, max_points);
}

// ------------------------------------------------------------------------- device input

void HoloNavService::OnDevicePose(double stamp_s, double received_s,
                                  const Isometry3d& world_T_device) {
  std::vector<localization::FootPose> ready;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++status_.device.poses;
    last_pose_received_ = received_s;
    world_T_device_latest_ = world_T_device;
    behavior::DeviceReading reading;
    reading.received_s = received_s;
    reading.device_stamp = stamp_s;
    reading.world_T_device = world_T_device;
    reading.tracking_ok = tracking_ok_;
    if (floor_plane_) {
      reading.floor = behavior::FloorSampleFromPlane(*floor_plane_, world_T_device);
    }
    feed_.Push(reading);
    localization::DeviceSample sample;
    sample.stamp = stamp_s;
    sample.received = received_s;
    sample.world_T_device = world_T_device;
    sample.tracking_ok = tracking_ok_;
    last_stamp_ = stamp_s;
    localizer_->AddDeviceSample(sample);
    TakeFootPosesLocked(&ready);
  }
  NotifyFootPoses(ready);
}

void HoloNavService::OnFloor(const Eigen::Vector4d& plane_in_world) {
  if (!plane_in_world.allFinite() || plane_in_world.head<3>().norm() < 1e-6) return;
  std::lock_guard<std::mutex> lock(mutex_);
  const double norm = plane_in_world.head<3>().norm();
  floor_plane_ = plane_in_world / norm;
}

void HoloNavService::OnTracking(const std::string& locatability) {
  std::lock_guard<std::mutex> lock(mutex_);
  status_.device.tracking = locatability;
  tracking_ok_ = locatability == "PositionalTrackingActive";
}

void HoloNavService::OnMesh(geometry::TriangleMesh mesh_in_world) {
  // A message carries the surfaces that changed: merged into what the service has
  // (geometry/mesh_patches.h), outside the lock; readers keep the mesh they took.
  std::shared_ptr<const geometry::TriangleMesh> before;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    before = mesh_;
  }
  auto merged =
      std::make_shared<geometry::TriangleMesh>(before ? *before : geometry::TriangleMesh{});
  geometry::MergeMeshPatch(merged.get(), mesh_in_world);
  std::lock_guard<std::mutex> lock(mutex_);
  mesh_ = std::move(merged);
  mesh_changed_ = true;
  ++mesh_generation_;
}

// ---------------------------------------------------------------------------- listeners

void HoloNavService::AddStatusListener(std::function<void(const ServiceStatus&)> listener) {
  std::lock_guard<std::mutex> lock(mutex_);
  status_listeners_.push_back(std::move(listener));
}

void HoloNavService::AddFootPoseListener(
    std::function<void(const localization::FootPose&)> listener) {
  std::lock_guard<std::mutex> lock(mutex_);
  foot_listeners_.push_back(std::move(listener));
}

void HoloNavService::TakeFootPosesLocked(std::vector<localization::FootPose>* out) {
  for (auto& foot : localizer_->TakeReady()) {
    latest_foot_ = foot;
    out->push_back(std::move(foot));
  }
}

void HoloNavService::NotifyFootPoses(const std::vector<localization::FootPose>& poses) {
  if (poses.empty()) return;
  std::vector<std::function<void(const localization::FootPose&)>> listeners;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    listeners = foot_listeners_;
  }
  for (const auto& pose : poses) {
    for (const auto& listener : listeners) listener(pose);
  }
}

void HoloNavService::Publish(bool force) {
  ServiceStatus status = GetStatus();
  std::vector<std::function<void(const ServiceStatus&)>> listeners;
  bool periodic = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // The digest: everything but the live pose and the clock, so that a change is an event.
    std::ostringstream digest;
    digest << status.state << '|' << status.reason << '|' << status.device.connected << '|'
           << status.device.tracking << '|' << CalibrationStateName(status.calibration.state) << '|'
           << status.calibration.step << '|' << status.calibration.last_error << '|'
           << status.alignment.aligned << '|' << status.alignment.reanchors << '|'
           << status.localization.state << '|' << NavigationStateName(status.navigation.state)
           << '|' << status.navigation.last_result << '|' << status.navigation.path.size() << '|'
           << status.navigation.waiting << '|' << status.navigation.sensors;
    const bool changed = digest.str() != published_digest_;
    const bool due = status.time_s - last_published_s_ >= options_.status_period_s;
    if (!force && !changed && !due) return;
    published_digest_ = digest.str();
    last_published_s_ = status.time_s;
    listeners = status_listeners_;
    periodic = !changed && !force;
  }
  // Listeners outside the lock: they may ask the service (GetLiveObstacles).
  if (periodic) {  // listeners only (the live pose), no memory event
    for (const auto& l : listeners) l(status);
    return;
  }
  RaiseEvent("HoloNav/Status", StatusToJson(status));
  for (const auto& l : listeners) l(status);
}

void HoloNavService::RaiseError(const std::string& message) {
  RaiseEvent("HoloNav/Error", nlohmann::json{{"message", message}});
}

// ----------------------------------------------------------------------------- state

void HoloNavService::UpdateOverallLocked(double now, const std::string& reason) {
  status_.device.connected = now - last_pose_received_ <= options_.device_timeout_s;
  const auto health = localizer_->HealthAt(now);
  last_health_ = health.state;
  status_.localization.state = localization::StateName(health.state);
  status_.localization.reason = health.reason;
  status_.localization.encoder_lag_s = localizer_->EncoderLag();
  status_.localization.encoder_lag_sigma_s = localizer_->EncoderLagSigma(now);
  status_.localization.lag_measurements = localizer_->LagMeasurements();
  std::string state;
  if (!robot_unavailable_.empty()) {
    state = "robot_unavailable";
  } else if (status_.calibration.state == CalibrationState::kRunning) {
    state = "calibrating";
  } else if (status_.navigation.state == NavigationState::kPaused) {
    state = "lost";
  } else if (status_.navigation.state == NavigationState::kNavigating) {
    state = "navigating";
  } else if (!status_.device.connected) {
    state = "waiting_for_device";
  } else if (status_.calibration.state != CalibrationState::kDone) {
    state = "needs_calibration";
  } else if (!status_.alignment.aligned) {
    state = "needs_alignment";
  } else if (health.state == LocalizationState::kLost) {
    state = "lost";
  } else {
    state = "idle";
  }
  if (state != status_.state) {
    std::string why = reason;
    if (why.empty()) {
      if (state == "waiting_for_device") {
        why = "no HoloLens pose for " + std::to_string(options_.device_timeout_s) +
              " s (companion app not paired or disconnected)";
      } else if (state == "lost") {
        why = "localization lost: " + health.reason;
      } else if (state == "needs_calibration") {
        why = "HoloLens connected; not calibrated yet";
      } else if (state == "needs_alignment") {
        why = "HoloLens connected; not aligned to the floor map yet";
      } else {
        why = "localization " + status_.localization.state;
      }
    }
    status_.state = state;
    status_.reason = why;
  } else if (!reason.empty()) {
    status_.reason = reason;
  }
}

void HoloNavService::RebuildLocalizerLocked() {
  localization::LocalizerOptions options = options_.localizer;
  if (calibrated_lag_) {  // measured by a calibration: the prior instead of the config's
    options.lag.prior_s = calibrated_lag_->lag_s;
    options.lag.prior_sigma_s = calibrated_lag_->sigma_s;
  }
  localizer_ = std::make_unique<localization::Localizer>(head_T_device_, options);
  const Vector2d anchor = anchors_->AnchorInWorld();
  localizer_->SetMapTWorld(map_T_world_, Vector3d(anchor.x(), anchor.y(), 0.0));
  latest_foot_.reset();
}

std::optional<Isometry3d> HoloNavService::MapTFootNow() const {
  if (!latest_foot_) return std::nullopt;
  // Carry the localized pose (which lags by the encoder lag) forward with odometry.
  return latest_foot_->map_T_foot * latest_foot_->odom_T_foot.inverse(Eigen::Isometry) *
         odom_T_foot_now_;
}

std::optional<Isometry3d> HoloNavService::WorldTFootNow() const {
  if (!world_T_device_latest_ || !head_T_foot_now_) return std::nullopt;
  return *world_T_device_latest_ * head_T_device_.inverse(Eigen::Isometry) * *head_T_foot_now_;
}

Status HoloNavService::CheckHorizontalSpace() const {
  if (!status_.alignment.aligned)
    return Status::Failure(
        "horizontal calibration spins and drives the base: align to the floor map first "
        "(setInitialPose) so that free space can be checked");
  const auto pose = MapTFootNow();
  if (!pose) return Status::Failure("the robot is not localized on the map");
  const Vector3d p = geometry::ToPlanar(*pose);
  // The base's own radius and the clearance, to the obstacle cells' squares.
  const double needed = options_.dwa.robot_radius_m + options_.calibration_clearance_m;
  const nav::Costmap& costmap = navigator_->CostmapInUse();
  auto clear_at = [&](const Vector2d& q) {
    const double clearance = costmap.ClearanceAt(q.x(), q.y());
    if (clearance >= needed) return true;
    // ClearanceAt stops at the inflation radius (less up to 0.36 cell between lattice points);
    // beyond it, the distance between cell centres less a cell's diagonal (the wall's and the
    // robot's offsets within their cells).
    const auto cell = map_.CellAt(q.x(), q.y());
    return clearance >= costmap.Options().inflation_radius_m - 0.5 * map_.resolution && cell &&
           costmap.ObstacleDistance(*cell) - std::sqrt(2.0) * map_.resolution >= needed;
  };
  if (!clear_at(p.head<2>()))
    return Status::Failure("no room to spin here: move the robot at least " +
                           std::to_string(needed) + " m from obstacles");
  // After the two spins the robot drives forward twice along its new heading.
  const double heading = p.z() + 2.0 * options_.motions.spin_angle_rad;
  const Vector2d direction(std::cos(heading), std::sin(heading));
  const double length = 2.0 * options_.motions.drive_distance_m;
  for (double s = 0.0; s <= length + 1e-9; s += 0.5 * map_.resolution) {
    if (!clear_at(p.head<2>() + s * direction)) {
      return Status::Failure("no room to drive " + std::to_string(length) +
                             " m after the spins: the costmap shows an obstacle " +
                             std::to_string(s) + " m ahead");
    }
  }
  return Status::Ok();
}

// ------------------------------------------------------------------------- robot loop

void HoloNavService::Run(const std::atomic<bool>& stop) {
  while (!stop) Step();
}

void HoloNavService::Step() {
  try {
    StepRobot();
    OnRobotAvailable();  // a whole period of SDK calls answered
  } catch (const std::exception& e) {
    RobotUnavailable(std::string("the robot did not answer: ") + e.what(), /*reported=*/false);
    robot_.clock.Sleep(options_.robot_sample_period_s);
  }
}

void HoloNavService::OnRobotUnavailable(const std::string& reason) {
  RobotUnavailable(reason, /*reported=*/true);
}

void HoloNavService::RobotUnavailable(const std::string& reason, bool reported) {
  bool newly = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    newly = robot_unavailable_.empty();
    auto& nav = status_.navigation;
    if (nav.state != NavigationState::kIdle) {
      nav.state = NavigationState::kIdle;
      nav.last_result = "stopped: " + reason;
    }
    if (status_.calibration.state == CalibrationState::kRunning) cancel_requested_ = true;
    // A reported reason (the NAOqi session dropped) stands; a failed call only says so when
    // nothing was reported (its message changes from call to call).
    if (robot_unavailable_.empty() || reported) {
      robot_unavailable_ = reason;
      UpdateOverallLocked(robot_.clock.Now(), reason);
    }
  }
  // Once per outage: while it lasts every robot period fails again, and stopping is moot.
  if (newly && robot_.interrupt) robot_.interrupt();
  Publish(false);
}

void HoloNavService::OnRobotAvailable() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (robot_unavailable_.empty()) return;
    robot_unavailable_.clear();
    UpdateOverallLocked(robot_.clock.Now(), "the robot answers again; it stays where it is");
  }
  Publish(false);
}

void HoloNavService::RaiseEvent(const std::string& name, const nlohmann::json& value) {
  try {
    robot_.memory.raiseEvent(name, value);
  } catch (const std::exception&) {  // the robot is away; its status says so
  }
}

void HoloNavService::StepRobot() {
  std::optional<CalibrationJob::Method> job;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::swap(job, pending_job_);
  }
  if (job) {
    RunCalibration(*job);
    return;
  }
  const double now = robot_.clock.Now();
  const Isometry3d foot_T_head =
      geometry::FromRowMajor(robot_.motion.getTransform("Head", sdk::Space::kRobot, true));
  const std::vector<double> odom = robot_.motion.getRobotPosition(true);
  const localization::RobotSample sample{now, foot_T_head.inverse(Eigen::Isometry),
                                         geometry::FromPlanar(odom.at(0), odom.at(1), odom.at(2))};
  std::vector<localization::FootPose> ready;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    localizer_->AddRobotSample(sample);
    odom_T_foot_now_ = sample.odom_T_foot;
    head_T_foot_now_ = sample.head_T_foot;
    TakeFootPosesLocked(&ready);
  }
  NotifyFootPoses(ready);
  // The control cycle runs at 10 Hz, and at once on a stop or a change of localization health
  // (so that a disconnected device stops the robot within one robot period of going stale).
  bool health_changed = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    health_changed = localizer_->HealthAt(now).state != last_health_;
  }
  if (now + 1e-9 >= next_control_s_ || stop_requested_ || health_changed) {
    next_control_s_ = std::max(next_control_s_ + options_.dwa.control_period_s, now);
    ControlCycle(now);
  }
  robot_.clock.Sleep(options_.robot_sample_period_s);
}

void HoloNavService::ControlCycle(double now) {
  // Re-anchoring (not while navigation blends would surprise the user: it blends itself).
  std::shared_ptr<const geometry::TriangleMesh> mesh;
  Eigen::Vector4d floor = Eigen::Vector4d::Zero();
  Vector2d device = Vector2d::Zero();
  bool try_reanchor = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (status_.alignment.aligned && mesh_ && floor_plane_ && world_T_device_latest_ &&
        mesh_changed_ && anchors_->ReanchorDue(world_T_device_latest_->translation().head<2>())) {
      mesh = mesh_;
      floor = *floor_plane_;
      device = world_T_device_latest_->translation().head<2>();
      try_reanchor = true;
    }
  }
  if (try_reanchor) {
    const auto attempt = anchors_->Reanchor(now, device, *mesh, floor);
    std::lock_guard<std::mutex> lock(mutex_);
    if (attempt.attempted) mesh_changed_ = false;  // wait for a newer mesh before retrying
    if (attempt.accepted) ++status_.alignment.reanchors;
  }

  const std::vector<double> v = robot_.motion.getRobotVelocity();
  const Vector3d velocity(v.at(0), v.at(1), v.at(2));
  // The base sensors, outside the lock (over libqi a read is a round trip).
  const Result<std::vector<double>> sensor_values = sdk::ReadBaseSensorValues(robot_.memory);
  enum class Action { kNone, kMove, kStop } action = Action::kNone;
  nav::DwaCommand command;
  std::optional<nav::DwaCommand::Status> finished;
  std::string finish_reason;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (options_.reanchoring && status_.alignment.aligned) {
      map_T_world_ = anchors_->MapTWorld(now);
      const Vector2d anchor = anchors_->AnchorInWorld();
      localizer_->SetMapTWorld(map_T_world_, Vector3d(anchor.x(), anchor.y(), 0.0));
      status_.alignment.map_T_world = geometry::ToPlanar(map_T_world_);
    }
    const auto health = localizer_->HealthAt(now);
    const bool ok = health.state == LocalizationState::kOk;
    const double max_speed = UpdateLiveLayerLocked(now, ok, velocity, sensor_values);
    // Taken once: a Stop() arriving after this acts on the next robot period.
    const bool stop = stop_requested_.exchange(false);
    auto& nav = status_.navigation;
    std::string reason;
    if (nav.state != NavigationState::kIdle) {
      if (stop) {
        nav.state = NavigationState::kIdle;
        nav.last_result = "stopped";
        reason = "stopped by the user";
        action = Action::kStop;
        finished = nav::DwaCommand::Status::kStopped;
        finish_reason = "stopped";
      } else if (collision_) {
        nav.state = NavigationState::kIdle;
        nav.last_result = "collision: the base stopped";
        reason = nav.last_result;
        action = Action::kStop;
        finished = nav::DwaCommand::Status::kBlocked;
        finish_reason = nav.last_result;
      } else if (!ok) {
        if (nav.state == NavigationState::kNavigating) {
          nav.state = NavigationState::kPaused;
          paused_since_ = now;
          reason = "localization " + std::string(localization::StateName(health.state)) + ": " +
                   health.reason + " (navigation paused)";
        } else if (now - paused_since_ > options_.resume_timeout_s) {
          nav.state = NavigationState::kIdle;
          nav.last_result = "abandoned: localization lost for too long";
          reason = nav.last_result;
          finished = nav::DwaCommand::Status::kStopped;
          finish_reason = nav.last_result;
        }
        action = Action::kStop;
      } else if (!MapTFootNow()) {
        action = Action::kStop;  // ok but no pose emitted yet: wait a cycle
      } else {
        if (nav.state == NavigationState::kPaused) {
          nav.state = NavigationState::kNavigating;
          reason = "localization ok again: navigation resumed";
        }
        Navigator::Cycle cycle;
        if (max_speed > 0.0) {
          cycle = navigator_->Step(geometry::ToPlanar(*MapTFootNow()), velocity, now, max_speed);
        } else {
          char age[32];
          std::snprintf(age, sizeof age, "%.1f s", nav.sensor_age_s);
          cycle.reason = "waiting: the base lasers have not updated for " + std::string(age) +
                         " (the robot cannot see what is in its way)";
          cycle.waiting = true;
        }
        command = cycle.command;
        if (cycle.replanned) {
          nav.path = navigator_->Path();
          ++nav.replans;
        }
        nav.waiting = cycle.waiting ? cycle.reason : "";
        switch (cycle.kind) {
          case Navigator::Cycle::Kind::kMove:
            action = Action::kMove;
            break;
          case Navigator::Cycle::Kind::kWait:
            action = Action::kStop;
            break;
          case Navigator::Cycle::Kind::kGoalReached:
          case Navigator::Cycle::Kind::kBlocked:
            nav.state = NavigationState::kIdle;
            nav.last_result = cycle.reason;
            reason = cycle.reason;
            action = Action::kStop;
            finished = command.status;
            finish_reason = cycle.reason;
            break;
        }
      }
    } else if (stop) {
      action = Action::kStop;
    }
    if (nav.state != NavigationState::kNavigating) nav.waiting.clear();
    UpdateOverallLocked(now, reason);
  }
  // Motion outside the lock.
  if (action == Action::kMove) {
    robot_.motion.move(command.vx, command.vy, command.wz);
  } else if (action == Action::kStop) {
    if (robot_.resume) robot_.resume();
    robot_.motion.stopMove();
  }
  if (finished) {
    const auto goal = GetStatus().navigation.goal.value_or(Vector3d::Zero());
    RaiseEvent("HoloNav/GoalReached",
               nlohmann::json{{"reached", *finished == nav::DwaCommand::Status::kGoalReached},
                              {"x", goal.x()},
                              {"y", goal.y()},
                              {"theta", goal.z()},
                              {"reason", finish_reason}});
    if (*finished != nav::DwaCommand::Status::kGoalReached && finish_reason != "stopped")
      RaiseError("navigation: " + finish_reason);
  }
  Publish(false);
}

double HoloNavService::UpdateLiveLayerLocked(double now, bool localization_ok,
                                             const Vector3d& velocity,
                                             const Result<std::vector<double>>& values) {
  auto& nav = status_.navigation;
  // Fresh when the values changed since the last read; values that stay bit-identical while
  // some segment sees something mean the sensor stopped (a live laser's noise changes them
  // every frame). Nothing seen at all cannot be told from stalled: counted as fresh.
  std::optional<sdk::BaseScan> scan;
  if (values) {
    auto decoded = sdk::DecodeBaseScan(*values, sdk::BaseSensorSpec{});
    if (decoded) {
      const bool same = *values == sensor_values_;
      if (!same || decoded->laser_returns == 0) sensor_changed_s_ = now;
      if (!same) scan = std::move(*decoded);
      sensor_values_ = *values;
    }
  }
  nav.sensor_age_s = std::max(0.0, now - sensor_changed_s_);
  // The live layer needs the robot's pose on the map: only calibrated, aligned and localized.
  const auto map_T_foot = MapTFootNow();
  if (localization_ok && map_T_foot && status_.alignment.aligned &&
      status_.calibration.state == CalibrationState::kDone) {
    const Vector3d pose = geometry::ToPlanar(*map_T_foot);
    if (scan) navigator_->AddBaseScan(*scan, pose, velocity, now);
    if (mesh_ && floor_plane_ && status_.alignment.aligned &&
        mesh_generation_in_layer_ != mesh_generation_) {
      mesh_generation_in_layer_ = mesh_generation_;
      navigator_->AddMesh(*mesh_, map_T_world_, *floor_plane_, pose.head<2>(), now);
    }
  }
  navigator_->UpdateLayer(now);
  nav.obstacle_cells = navigator_->ObstacleCells().size();
  if (nav.sensor_age_s > options_.sensor_stop_after_s) {
    nav.sensors = "stalled";
    return 0.0;
  }
  if (nav.sensor_age_s > options_.sensor_slow_after_s) {
    nav.sensors = "slow";
    return std::min(options_.stalled_speed_mps, options_.dwa.max_speed);
  }
  nav.sensors = "ok";
  return options_.dwa.max_speed;
}

HoloNavService::LiveObstacles HoloNavService::GetLiveObstacles() const {
  std::lock_guard<std::mutex> lock(mutex_);
  LiveObstacles live;
  live.time_s = status_.time_s;
  live.resolution_m = map_.resolution;
  live.cells = navigator_->ObstacleCells();
  live.returns = navigator_->LastReturns();
  return live;
}

void HoloNavService::RunCalibration(CalibrationJob::Method method) {
  const std::string name = CalibrationJob::Name(method);
  if (robot_.resume) robot_.resume();
  auto progress = [this](const behavior::Progress& p) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      status_.calibration.progress = p.fraction;
      status_.calibration.step = p.step;
    }
    RaiseEvent("HoloNav/CalibrationProgress",
               nlohmann::json{{"fraction", p.fraction}, {"step", p.step}});
    Publish(false);
  };
  auto cancelled = [this] { return cancel_requested_.load(); };
  CalibrationJob job(robot_.motion, robot_.clock, feed_, options_.motions, options_.calibration,
                     options_.calibration_path);
  std::string robot_error;  // an SDK call threw (the robot went away mid-sequence)
  auto done = [&]() -> Result<CalibrationInForce> {
    try {
      return job.Run(method, progress, cancelled);
    } catch (const std::exception& e) {
      robot_error = e.what();
      return Error{"stopped: the robot did not answer: " + robot_error};
    }
  }();
  std::string error, reason;
  if (done) {
    reason = "calibration (" + name + ") done";
  } else {
    error = done.error();
    if (error.rfind("solve failed", 0) == 0) {
      reason = "calibration failed; the previous one is kept";
    } else if (error.rfind("could not save", 0) == 0) {
      reason = "calibration not saved; the previous one is kept";
    } else {  // cancelled, or the motions failed
      reason = "calibration " + error + "; the previous calibration is kept";
    }
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (done) {
      head_T_device_ = done->head_T_device;
      status_.calibration.result = done->summary;
      calibrated_lag_ = done->encoder_lag;
      // The new mount; the clock offset and the lag measured meanwhile are kept.
      localizer_->SetHeadTDevice(head_T_device_);
      latest_foot_.reset();
    }
    status_.calibration.state =
        status_.calibration.result ? CalibrationState::kDone : CalibrationState::kNone;
    status_.calibration.last_error = error;
    status_.calibration.step = error.empty() ? "done" : error;
    UpdateOverallLocked(robot_.clock.Now(), reason);
  }
  if (!error.empty() && error != "cancelled") RaiseError("calibration: " + error);
  Publish(false);
  if (!robot_error.empty())
    RobotUnavailable("the robot did not answer: " + robot_error, /*reported=*/false);
}

}  // namespace holonav::service
