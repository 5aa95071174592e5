#include "service/navigator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_set>

#include "geometry/rigid_transform.h"
#include "planning/segment.h"

namespace holonav::service {

namespace {

constexpr const char* kLookingReason =
    "looking: turning to see where something may stand that the lasers have not seen lately";

/// A move the robot makes while it waits (a look, a step back), and why.
Navigator::Cycle WaitingMove(const nav::DwaCommand& command, std::string reason) {
  Navigator::Cycle cycle;
  cycle.kind = Navigator::Cycle::Kind::kMove;
  cycle.command = command;
  cycle.waiting = true;
  cycle.reason = std::move(reason);
  return cycle;
}

/// A backing step's velocity in the robot frame: 0.1 m/s (at most `max_speed`) along the unit
/// map-frame `direction`, the robot at `pose`.
Eigen::Vector2d BackingVelocity(const Eigen::Vector3d& pose, const Eigen::Vector2d& direction,
                                double max_speed) {
  const double speed = std::min(0.1, max_speed);
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  const Eigen::Vector2d v_in_map = speed * direction;
  return Eigen::Vector2d(c * v_in_map.x() + s * v_in_map.y(), -s * v_in_map.x() + c * v_in_map.y());
}

/// DWA's command for the velocity `v` (robot frame, m/s), turning not.
nav::DwaCommand Velocity(const Eigen::Vector2d& v) {
  nav::DwaCommand command;
  command.status = nav::DwaCommand::Status::kMoving;
  command.vx = v.x();
  command.vy = v.y();
  return command;
}

std::string Where(const Eigen::Vector2d& p) {
  char text[64];
  std::snprintf(text, sizeof text, "(%.2f, %.2f)", p.x(), p.y());
  return text;
}

/// Map frame point of a foot-frame point for the robot at (x, y, yaw).
Eigen::Vector2d InMap(const Eigen::Vector3d& pose, const Eigen::Vector2d& p_in_foot) {
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  return Eigen::Vector2d(pose.x() + c * p_in_foot.x() - s * p_in_foot.y(),
                         pose.y() + s * p_in_foot.x() + c * p_in_foot.y());
}

}  // namespace

Status NavigatorOptions::Validate() const {
  if (Status s = obstacles.Validate(); !s.ok) return s;
  auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!(non_negative(blocked_wait_s) && blocked_wait_s <= 600.0))
    return Status::Failure("navigation blocked_wait_s must be in [0, 600] s");
  if (!(non_negative(replan_period_s) && replan_period_s <= 10.0))
    return Status::Failure("navigation replan_period_s must be in [0, 10] s");
  if (!(non_negative(sensor_latency_s) && sensor_latency_s <= 1.0))
    return Status::Failure("navigation sensor_latency_s must be in [0, 1] s");
  if (!(turn_tolerance_m > 0.0 && std::isfinite(turn_tolerance_m)))
    return Status::Failure("navigation turn_tolerance_m must be > 0");
  if (!non_negative(sonar_mark_range_m) || !non_negative(sonar_explained_m))
    return Status::Failure("navigation sonar ranges must be >= 0");
  if (!(non_negative(surface_min_height_m) && surface_max_height_m > surface_min_height_m &&
        std::isfinite(surface_max_height_m)))
    return Status::Failure("navigation surface heights: 0 <= min < max");
  if (!non_negative(surface_radius_m)) return Status::Failure("navigation surface_radius_m >= 0");
  // Each in [0, max], finite.
  const struct {
    const char* name;
    double value, max;
    const char* unit;
  } ranges[] = {{"wall_return_memory_s", wall_return_memory_s, 30.0, "s"},
                {"standing_closes_after_s", standing_closes_after_s, 60.0, "s"},
                {"blind_reach_m", blind_reach_m, 2.0, "m"},
                {"blind_after_s", blind_after_s, 30.0, "s"},
                {"look_s", look_s, 30.0, "s"},
                {"edge_extension_m", edge_extension_m, 2.0, "m"},
                {"give_way_after_s", give_way_after_s, 600.0, "s"},
                {"give_way_m", give_way_m, 3.0, "m"},
                {"give_way_again_after_s", give_way_again_after_s, 3600.0, "s"},
                {"give_way_turn_s", give_way_turn_s, 3600.0, "s"},
                {"track_wall_margin_m", track_wall_margin_m, 2.0, "m"},
                {"mover_blocked_wait_s", mover_blocked_wait_s, 3600.0, "s"},
                {"no_progress_blocked_s", no_progress_blocked_s, 3600.0, "s"},
                {"mover_near_m", mover_near_m, 5.0, "m"}};
  for (const auto& r : ranges) {
    if (!(non_negative(r.value) && r.value <= r.max)) {
      char text[96];
      std::snprintf(text, sizeof text, "navigation %s must be in [0, %g] %s", r.name, r.max,
                    r.unit);
      return Status::Failure(text);
    }
  }
  if (Status s = tracks.Validate(); !s.ok) return s;
  return Status::Ok();
}

Navigator::Navigator(const nav::OccupancyGrid& map, const nav::CostmapOptions& costmap,
                     const nav::DwaOptions& dwa, const NavigatorOptions& options)
    : map_(map),
      dwa_options_(dwa),
      options_(options),
      costmap_(std::make_unique<nav::Costmap>(map, costmap)),
      layer_(std::make_unique<nav::ObstacleLayer>(*costmap_, options.obstacles)),
      planner_(std::make_unique<nav::BackgroundPlanner>(*costmap_)),
      dwa_(std::make_unique<nav::DwaController>(*costmap_, dwa)),
      tracks_(std::make_unique<nav::ObstacleTracks>(options.tracks)) {}

Status Navigator::CheckGoal(double x, double y) const {
  if (!std::isfinite(x) || !std::isfinite(y)) return Status::Failure("the goal must be finite");
  const auto cell = map_.CellAt(x, y);
  if (!cell) return Status::Failure("the goal is outside the floor map");
  if (costmap_->StaticData()[costmap_->Index(*cell)] >= nav::kInscribedCost)
    return Status::Failure("the goal is in an obstacle (or too close to one for the robot)");
  return Status::Ok();
}

Result<nav::Plan> Navigator::Start(const Eigen::Vector2d& start, const Eigen::Vector3d& goal) {
  nav::Plan plan = planner_->PlanNow(start, goal.head<2>());
  // No path with obstacles the map does not have on the floor: they may move; the goal is taken
  // and the robot waits (Step). Without any, the map itself has no way: refused.
  const bool live_may_block = plan.status == nav::PlanStatus::kNoPath ||
                              plan.status == nav::PlanStatus::kStartOccupied ||
                              plan.status == nav::PlanStatus::kGoalOccupied;
  if (!plan.found() && !(live_may_block && !layer_->MarkedCells().empty()))
    return Error{plan.reason};
  dwa_ = std::make_unique<nav::DwaController>(*costmap_, dwa_options_);
  dwa_->SetSensedPoints(SensedPoints(last_scan_s_));
  dwa_->SetPath(plan.path, goal.z());
  goal_ = goal;
  path_ = plan.path;
  waiting_since_.reset();
  closed_since_.reset();
  stalled_since_.reset();
  looking_since_.reset();
  standing_since_.reset();
  next_replan_s_ = 0.0;
  closed_at_ = start;
  replans_ = 0;
  return plan;
}

bool Navigator::MapExplainsEcho(const Eigen::Vector2d& origin, double yaw, double range) const {
  // The nearest static obstacle within the cone (13 rays, as wide as the sonar's).
  const double cone = sensor_spec_.sonar_cone_rad;
  const double step = 0.5 * map_.resolution;
  double nearest = INFINITY;
  for (int r = 0; r < 13; ++r) {
    const double a = yaw + cone * (r / 12.0 - 0.5);
    const Eigen::Vector2d dir(std::cos(a), std::sin(a));
    for (double d = 0.0; d < nearest && d <= range + options_.sonar_explained_m; d += step) {
      const auto cell = map_.CellAt(origin.x() + d * dir.x(), origin.y() + d * dir.y());
      if (!cell || costmap_->StaticData()[costmap_->Index(*cell)] == nav::kLethalCost) {
        nearest = d;
        break;
      }
    }
  }
  return range >= nearest - options_.sonar_explained_m;
}

bool Navigator::LasersExplainEcho(const Eigen::Vector2d& origin, double yaw, double range) const {
  // The lasers come before the sonars in a scan: last_returns_ holds this frame's.
  for (const Eigen::Vector2d& p : last_returns_) {
    const Eigen::Vector2d to = p - origin;
    if (std::abs(to.norm() - range) <= options_.sonar_explained_m &&
        std::abs(geometry::WrapAngle(std::atan2(to.y(), to.x()) - yaw)) <=
            0.5 * sensor_spec_.sonar_cone_rad)
      return true;
  }
  return false;
}

void Navigator::AddBaseScan(const sdk::BaseScan& scan, const Eigen::Vector3d& map_pose_at_read,
                            const Eigen::Vector3d& velocity, double now_s) {
  // Where the robot was when the frame was taken: back along its velocity by the latency.
  const double dt = options_.sensor_latency_s;
  const double yaw_then = map_pose_at_read.z() - velocity.z() * dt;
  const double c = std::cos(map_pose_at_read.z()), s = std::sin(map_pose_at_read.z());
  const Eigen::Vector3d pose(map_pose_at_read.x() - dt * (c * velocity.x() - s * velocity.y()),
                             map_pose_at_read.y() - dt * (s * velocity.x() + c * velocity.y()),
                             yaw_then);
  std::vector<nav::ObstacleRay> rays;
  rays.reserve(scan.rays.size());
  last_returns_.clear();
  edge_points_.clear();
  // How far a return is placed well enough while turning (see turn_tolerance_m).
  const double turn = std::abs(velocity.z()) * std::max(dt, 1e-3);
  const double trusted_m = turn > 0.0 ? options_.turn_tolerance_m / turn : INFINITY;
  for (const sdk::SensorRay& r : scan.rays) {
    nav::ObstacleRay ray;
    ray.origin = InMap(pose, r.origin);
    ray.end = InMap(pose, r.end);
    ray.hit = r.hit;
    const double length = (ray.end - ray.origin).norm();
    if (length > trusted_m) {  // only what is near enough: clear up to there, mark nothing
      ray.end = ray.origin + (ray.end - ray.origin) * (trusted_m / length);
      ray.hit = false;
    }
    ray.width_rad = r.sonar ? 0.0 : sensor_spec_.segment_width_rad;
    if (r.sonar) {
      // A sonar only marks an echo that is near and that the map does not explain; it never
      // clears (it cannot say where in its cone the echo was not).
      const double range = (r.end - r.origin).norm();
      const Eigen::Vector2d d = ray.end - ray.origin;
      const double yaw = std::atan2(d.y(), d.x());
      if (!r.hit || range > options_.sonar_mark_range_m ||
          MapExplainsEcho(ray.origin, yaw, range) || LasersExplainEcho(ray.origin, yaw, range))
        continue;
      ray.clears = false;
    }
    // A return only where it is placed well enough (ray.hit: not one cut short above while
    // turning, whose end is free floor the ray only cleared to; taken as returns, the cut ends
    // swept round with the robot as it turned, and went to DWA and the tracker as obstacles).
    if (ray.hit && !r.sonar) {
      last_returns_.push_back(ray.end);
      // Something at a field's edge may go on beyond it, into the gap: a body's width on.
      const bool left_edge = r.segment == 0, right_edge = r.segment == sdk::kLaserSegments - 1;
      if ((left_edge || right_edge) && !layer_->IsMapWall(ray.end)) {
        const Eigen::Vector2d along = (ray.end - ray.origin).normalized();
        const Eigen::Vector2d out = left_edge ? Eigen::Vector2d(-along.y(), along.x())
                                              : Eigen::Vector2d(along.y(), -along.x());
        for (double d = 0.05; d <= options_.edge_extension_m + 1e-9; d += 0.05)
          edge_points_.push_back(ray.end + d * out);
      }
    }
    rays.push_back(ray);
  }
  layer_->AddRays(rays, now_s);
  last_scan_s_ = now_s;
  // The movers the lasers see (not the map's walls), once per laser frame (a read may bring a
  // new sonar value with the same laser frame).
  std::vector<Eigen::Vector2d> laser_ends;
  for (const sdk::SensorRay& r : scan.rays)
    if (!r.sonar) laser_ends.push_back(r.end);
  if (options_.follow_movers && laser_ends != last_laser_ends_) {
    last_laser_ends_ = std::move(laser_ends);
    std::vector<Eigen::Vector2d> off_map;
    for (const Eigen::Vector2d& p : last_returns_) {
      const auto cell = map_.CellAt(p.x(), p.y());
      if (cell && costmap_->StaticObstacleDistance(*cell) > options_.track_wall_margin_m)
        off_map.push_back(p);
    }
    tracks_->Update(off_map, now_s,
                    [&](const Eigen::Vector2d& p) { return InLasersView(pose, p); });
    if (waiting_since_ && tracks_->MovedNear(closed_at_, options_.mover_near_m, now_s))
      mover_near_closed_s_ = now_s;
  }
  // DWA keeps the footprint off the returns themselves too: they are right relative to the
  // robot when its localized pose is off, and the layer leaves those near the map's walls out.
  std::vector<Eigen::Vector2d> near_walls;
  for (const Eigen::Vector2d& p : last_returns_) {
    if (layer_->IsMapWall(p)) near_walls.push_back(p);
  }
  KeepWallReturns(rays, near_walls, pose.head<2>(), now_s);
  blind_cells_ = BlindCells(map_pose_at_read.head<2>(), now_s);
  dwa_->SetSensedPoints(SensedPoints(now_s));
}

void Navigator::KeepWallReturns(const std::vector<nav::ObstacleRay>& rays,
                                const std::vector<Eigen::Vector2d>& near_walls,
                                const Eigen::Vector2d& robot, double now_s) {
  // Kept while DWA may reach them in a roll-out, and half a metre beyond (the robot that turns
  // back finds them still there), for up to wall_return_memory_s.
  const double keep_m = RollOutReachM() + 0.5;
  std::vector<double> cos_half_width;  // per ray: its wedge's half-angle's cosine
  cos_half_width.reserve(rays.size());
  for (const nav::ObstacleRay& ray : rays) cos_half_width.push_back(std::cos(0.5 * ray.width_rad));
  auto forgotten = [&](const WallReturn& w) {
    if (w.seen_s < now_s - options_.wall_return_memory_s || (w.at - robot).norm() > keep_m)
      return true;
    // In view: a laser segment whose wedge holds it reached it (stopped no more than
    // kWallOccludedM short of it); this frame's returns speak for it. Kept only out of view:
    // in the gaps, beyond the lasers' reach, or behind what stands nearer.
    for (std::size_t k = 0; k < rays.size(); ++k) {
      const nav::ObstacleRay& ray = rays[k];
      if (!ray.clears || ray.width_rad <= 0.0) continue;  // the lasers' only
      const Eigen::Vector2d along = ray.end - ray.origin, to = w.at - ray.origin;
      const double range = along.norm(), distance = to.norm();
      if (along.dot(to) < range * distance * cos_half_width[k]) continue;  // not in its wedge
      if (range > distance - kWallOccludedM) return true;
    }
    return false;
  };
  wall_returns_.erase(std::remove_if(wall_returns_.begin(), wall_returns_.end(), forgotten),
                      wall_returns_.end());
  // The new frame's, each replacing what is remembered within kWallReturnSpacingM of it.
  for (const Eigen::Vector2d& p : near_walls) {
    wall_returns_.erase(std::remove_if(wall_returns_.begin(), wall_returns_.end(),
                                       [&](const WallReturn& w) {
                                         return (w.at - p).norm() < kWallReturnSpacingM;
                                       }),
                        wall_returns_.end());
    wall_returns_.push_back({p, now_s});
  }
}

double Navigator::RollOutReachM() const {
  return dwa_options_.max_speed * dwa_options_.sim_time_s + dwa_options_.robot_radius_m +
         dwa_options_.clearance_m;
}

std::vector<Eigen::Vector2d> Navigator::RememberedWallReturns() const {
  std::vector<Eigen::Vector2d> points;
  for (const WallReturn& w : wall_returns_) points.push_back(w.at);
  return points;
}

std::vector<nav::Cell> Navigator::BlindCells(const Eigen::Vector2d& robot, double now_s) const {
  std::vector<nav::Cell> blind;
  const double reach = options_.blind_reach_m;
  if (reach <= 0.0 && !options_.unseen_path) return blind;
  // Only near enough to matter within one roll-out (DWA looks no further).
  const double horizon = RollOutReachM();
  const int r = static_cast<int>(std::ceil(reach / map_.resolution));
  const std::uint8_t* static_costs = costmap_->StaticData();
  // On a lattice of ~0.1 m (every `stride` cells): DWA keeps its footprint and clearance off
  // each point, so what lies between neighbours is covered to within 0.07 m; a new stamp per
  // call marks the lattice cells already taken.
  const int stride = std::max(1, static_cast<int>(std::lround(0.1 / map_.resolution)));
  if (blind_stamp_.size() != static_cast<std::size_t>(costmap_->Width()) * costmap_->Height())
    blind_stamp_.assign(static_cast<std::size_t>(costmap_->Width()) * costmap_->Height(), 0);
  if (++blind_call_ == 0) {  // wrapped: start the stamps afresh
    std::fill(blind_stamp_.begin(), blind_stamp_.end(), 0);
    blind_call_ = 1;
  }
  auto aligned = [&](int v) { return v - ((v % stride) + stride) % stride; };
  // A lattice cell DWA may reach that no laser has seen for blind_after_s (not the map's own
  // obstacles, nor within `nearest_m` of the robot), in sight of it on the map: blind.
  auto take = [&](const nav::Cell& c, double nearest_m) {
    if (!costmap_->Contains(c)) return;
    const Eigen::Vector2d p = map_.CellCenter(c);
    const std::size_t i = costmap_->Index(c);
    if (blind_stamp_[i] == blind_call_) return;
    const double from_robot = (p - robot).norm();
    if (from_robot > horizon || from_robot < nearest_m || static_costs[i] >= nav::kLethalCost)
      return;
    blind_stamp_[i] = blind_call_;
    if (layer_->SecondsSinceObserved(c, now_s) < options_.blind_after_s) return;
    // In sight past the map's walls (what is round a corner no look can see, and the robot
    // must come round the corner, in sight of it, before it can get there).
    if (InSight(robot, p)) blind.push_back(c);
  };
  if (options_.unseen_path && path_.size() >= 2) {
    // The way ahead: what the base would sweep along the path within one roll-out. Nearer than
    // twice the robot's radius is left out: that is where the robot stands and its next step,
    // much of it beside the base in the lasers' gaps, which would hold it for good (what stood
    // there was seen coming: the blind cells round the marks below).
    const double sweep = dwa_options_.robot_radius_m + dwa_options_.clearance_m;
    const int rs = static_cast<int>(std::ceil(sweep / map_.resolution));
    // From the robot's projection on the path, every 0.1 m, as far as a roll-out reaches.
    const OnPath on = Project(robot);
    double along = 0.0;
    for (std::size_t k = on.segment; k + 1 < path_.size() && along <= horizon + sweep; ++k) {
      const Eigen::Vector2d a =
          k == on.segment ? path_[k] + on.t * (path_[k + 1] - path_[k]) : path_[k];
      const Eigen::Vector2d b = path_[k + 1];
      const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.1)));
      for (int j = 0; j <= n && along + (b - a).norm() * j / n <= horizon + sweep; ++j) {
        const Eigen::Vector2d q = a + (b - a) * (static_cast<double>(j) / n);
        const auto at = map_.CellAt(q.x(), q.y());
        if (!at) continue;
        for (int y = aligned(at->y - rs); y <= at->y + rs; y += stride)
          for (int x = aligned(at->x - rs); x <= at->x + rs; x += stride)
            if ((map_.CellCenter({x, y}) - q).norm() <= sweep)
              take({x, y}, 2.0 * dwa_options_.robot_radius_m);
      }
      along += (b - a).norm();
    }
  }
  if (reach <= 0.0) return blind;
  std::unordered_set<std::size_t> marks_taken;  // one mark per lattice cell is enough
  for (const nav::Cell& mark : layer_->MarkedCells()) {
    const Eigen::Vector2d centre = map_.CellCenter(mark);
    if ((centre - robot).norm() > horizon + reach) continue;
    // A mark the lasers see still (or its shadow) is where it is; one they have not seen for a
    // while may have moved: round it.
    if (layer_->SecondsSinceObserved(mark, now_s) < options_.blind_after_s) continue;
    if (!marks_taken.insert(costmap_->Index({aligned(mark.x), aligned(mark.y)})).second) continue;
    for (int y = aligned(mark.y - r); y <= mark.y + r; y += stride) {
      for (int x = aligned(mark.x - r); x <= mark.x + r; x += stride) {
        const nav::Cell c{x, y};
        if (!costmap_->Contains(c)) continue;
        const Eigen::Vector2d p = map_.CellCenter(c);
        if ((p - centre).norm() > reach) continue;  // this mark's; another's may reach it
        take(c, dwa_options_.robot_radius_m);       // not under the robot (nothing can be)
      }
    }
  }
  return blind;
}

std::optional<nav::DwaCommand> Navigator::Look(const Eigen::Vector3d& pose,
                                               const Eigen::Vector3d& velocity, double now_s) {
  const std::vector<Eigen::Vector2d> unseen = UnseenPoints(now_s);
  if (unseen.empty()) {
    looking_since_.reset();
    return std::nullopt;
  }
  // Only when it is the unseen that hold the robot: without them DWA would move (asked when a
  // look would begin: a look then goes on until it has seen them, or for look_s).
  if (!looking_since_) {
    dwa_->SetSensedPoints(SeenPoints(now_s));
    const bool held = !Stands(dwa_->Compute(pose, velocity, true));
    dwa_->SetSensedPoints(SensedPoints(now_s));
    if (!held) {
      looking_since_.reset();
      return std::nullopt;
    }
  }
  if (!looking_since_) looking_since_ = now_s;
  if (now_s - *looking_since_ >= options_.look_s) {
    // Looked: what no laser can see from here counts as seen (for as long as a mark lasts).
    layer_->MarkObserved(blind_cells_, now_s + layer_->Options().decay_s);
    blind_cells_.clear();
    tracks_->Clear();
    dwa_->SetSensedPoints(SensedPoints(now_s));
    looking_since_.reset();
    return std::nullopt;
  }
  const Eigen::Vector2d robot = pose.head<2>();
  Eigen::Vector2d nearest = unseen.front();
  for (const Eigen::Vector2d& p : unseen)
    if ((p - robot).squaredNorm() < (nearest - robot).squaredNorm()) nearest = p;
  const Eigen::Vector2d to = nearest - robot;
  const double bearing = geometry::WrapAngle(std::atan2(to.y(), to.x()) - pose.z());
  nav::DwaCommand command;
  command.status = nav::DwaCommand::Status::kMoving;
  // Towards it, slowing as it comes in front (at least 0.3 rad/s: the lasers need a frame).
  command.wz =
      std::copysign(std::clamp(1.5 * std::abs(bearing), 0.3, dwa_options_.max_wz), bearing);
  return command;
}

bool Navigator::Stands(const nav::DwaCommand& command) const {
  const double period = dwa_options_.control_period_s;
  return command.status != nav::DwaCommand::Status::kMoving ||
         (std::hypot(command.vx, command.vy) < 0.5 * dwa_options_.linear_accel * period &&
          std::abs(command.wz) < 0.5 * dwa_options_.angular_accel * period);
}

bool Navigator::InSight(const Eigen::Vector2d& from, const Eigen::Vector2d& p) const {
  const int n = static_cast<int>(std::ceil((p - from).norm() / (0.5 * map_.resolution)));
  for (int k = 1; k < n; ++k) {
    const Eigen::Vector2d q = from + (p - from) * (static_cast<double>(k) / n);
    const auto cell = map_.CellAt(q.x(), q.y());
    if (!cell || costmap_->StaticData()[costmap_->Index(*cell)] >= nav::kLethalCost) return false;
  }
  return true;
}

bool Navigator::InLasersView(const Eigen::Vector3d& pose, const Eigen::Vector2d& p) const {
  const double half_field = 0.5 * sdk::kLaserSegments * sensor_spec_.segment_width_rad;
  for (const sdk::SensorMount& laser : sensor_spec_.lasers) {
    const Eigen::Vector2d origin = InMap(pose, Eigen::Vector2d(laser.x_m, laser.y_m));
    const Eigen::Vector2d to = p - origin;
    const double range = to.norm();
    if (range < sensor_spec_.laser_min_range_m || range > sensor_spec_.laser_max_range_m) continue;
    if (std::abs(geometry::WrapAngle(std::atan2(to.y(), to.x()) - pose.z() - laser.yaw_rad)) >
        half_field)
      continue;
    if (InSight(origin, p)) return true;
  }
  return false;
}

std::vector<Eigen::Vector2d> Navigator::UnseenPoints(double now_s) const {
  std::vector<Eigen::Vector2d> points =
      tracks_->Phantoms(now_s, nav::ObstacleTracks::Which::kUnseen);
  for (const nav::Cell& c : blind_cells_) points.push_back(map_.CellCenter(c));
  return points;
}

std::vector<Eigen::Vector2d> Navigator::SeenPoints(double now_s) const {
  std::vector<Eigen::Vector2d> points = last_returns_;
  points.insert(points.end(), edge_points_.begin(), edge_points_.end());
  const std::vector<Eigen::Vector2d> walls = RememberedWallReturns();
  points.insert(points.end(), walls.begin(), walls.end());
  const auto bodies = tracks_->Phantoms(now_s, nav::ObstacleTracks::Which::kSeen);
  points.insert(points.end(), bodies.begin(), bodies.end());
  return points;
}

std::vector<Eigen::Vector2d> Navigator::SensedPoints(double now_s) const {
  std::vector<Eigen::Vector2d> points = SeenPoints(now_s);
  const std::vector<Eigen::Vector2d> unseen = UnseenPoints(now_s);
  points.insert(points.end(), unseen.begin(), unseen.end());
  return points;
}

void Navigator::AddMesh(const geometry::TriangleMesh& mesh_in_world,
                        const Eigen::Isometry3d& map_T_world,
                        const Eigen::Vector4d& floor_plane_in_world,
                        const Eigen::Vector2d& robot_in_map, double now_s) {
  // Sample each triangle near the robot at about half a cell and keep the samples between the
  // heights (a wall's quad is 2.5 m tall with no vertex in the band; its samples are).
  const double spacing = 0.5 * map_.resolution;
  const double radius = options_.surface_radius_m;
  if (radius <= 0.0) return;  // the mesh is not a source
  const Eigen::Vector3d n = floor_plane_in_world.head<3>();
  const double d = floor_plane_in_world.w();
  std::vector<Eigen::Vector2d> points;
  for (const auto& t : mesh_in_world.triangles) {
    const Eigen::Vector3d& a = mesh_in_world.vertices[t[0]];
    const Eigen::Vector3d& b = mesh_in_world.vertices[t[1]];
    const Eigen::Vector3d& c = mesh_in_world.vertices[t[2]];
    const Eigen::Vector3d centroid_in_map = map_T_world * ((a + b + c) / 3.0);
    const double extent = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()});
    if ((centroid_in_map.head<2>() - robot_in_map).norm() > radius + extent) continue;
    auto height = [&](const Eigen::Vector3d& p) { return n.dot(p) + d; };
    const double h_lo = std::min({height(a), height(b), height(c)});
    const double h_hi = std::max({height(a), height(b), height(c)});
    if (h_hi < options_.surface_min_height_m || h_lo > options_.surface_max_height_m) continue;
    const int steps = std::max(1, static_cast<int>(std::ceil(extent / spacing)));
    for (int i = 0; i <= steps; ++i) {
      for (int j = 0; i + j <= steps; ++j) {
        const Eigen::Vector3d p = a + (b - a) * (double(i) / steps) + (c - a) * (double(j) / steps);
        const double h = height(p);
        if (h < options_.surface_min_height_m || h > options_.surface_max_height_m) continue;
        const Eigen::Vector3d p_in_map = map_T_world * p;
        points.push_back(p_in_map.head<2>());
      }
    }
  }
  layer_->SetSurfaces(points, robot_in_map, radius, now_s);
}

std::size_t Navigator::UpdateLayer(double now_s) {
  planner_->Finish();  // the planner's thread reads the costmap while it searches
  return layer_->Apply(now_s);
}

std::vector<Eigen::Vector2d> Navigator::ObstacleCells() const {
  std::vector<Eigen::Vector2d> centres;
  for (const nav::Cell& c : layer_->MarkedCells()) centres.push_back(map_.CellCenter(c));
  return centres;
}

Navigator::PathCheck Navigator::CheckPath(const Eigen::Vector2d& robot) const {
  PathCheck check;
  if (path_.size() < 2) return check;
  // Along the path from the robot's projection on it.
  const OnPath on = Project(robot);
  const std::size_t nearest = on.segment;
  const double best_t = on.t;
  const double skip = costmap_->Options().inscribed_radius_m;
  const double step = 0.5 * map_.resolution;
  bool free_so_far = costmap_->CostAt(robot.x(), robot.y()) < nav::kInscribedCost;
  double travelled = 0.0;
  for (std::size_t i = nearest; i + 1 < path_.size(); ++i) {
    const Eigen::Vector2d ab = path_[i + 1] - path_[i];
    const double length = ab.norm();
    for (double s = (i == nearest ? best_t * length : 0.0); s <= length; s += step) {
      const Eigen::Vector2d p = path_[i] + (length > 0 ? ab * (s / length) : ab);
      travelled += step;
      const bool blocked = costmap_->CostAt(p.x(), p.y()) >= nav::kInscribedCost;
      if (blocked) free_so_far = false;
      if (free_so_far) check.free_m = travelled;
      if (blocked && travelled >= skip) {
        check.closed_at = p;
        return check;
      }
    }
  }
  return check;
}

std::optional<Eigen::Vector2d> Navigator::BackAway(const Eigen::Vector3d& pose,
                                                   const Eigen::Vector2d& from) const {
  const Eigen::Vector2d robot = pose.head<2>();
  if ((from - robot).norm() <= 0.0) return std::nullopt;  // no way is away from it
  // Straight away from it, or (a wall behind the robot) up to 90 deg to either side of that:
  // the first direction BackingStepOpen.
  const double away_yaw = std::atan2(robot.y() - from.y(), robot.x() - from.x());
  for (const double turn : {0.0, 0.5, -0.5, 1.0, -1.0, 1.5, -1.5}) {  // rad
    const Eigen::Vector2d away(std::cos(away_yaw + turn), std::sin(away_yaw + turn));
    if (BackingStepOpen(robot, away)) return BackingVelocity(pose, away, dwa_options_.max_speed);
  }
  return std::nullopt;
}

std::optional<Eigen::Vector2d> Navigator::NearestLiveCell(const Eigen::Vector2d& robot,
                                                          double reach_m) const {
  const auto here = map_.CellAt(robot.x(), robot.y());
  if (!here) return std::nullopt;
  const int reach = static_cast<int>(std::ceil(reach_m / map_.resolution));
  double nearest = INFINITY;
  Eigen::Vector2d at = robot;
  for (int dy = -reach; dy <= reach; ++dy) {
    for (int dx = -reach; dx <= reach; ++dx) {
      const nav::Cell c{here->x + dx, here->y + dy};
      if (!costmap_->Contains(c) || !costmap_->Live(c)) continue;
      const double d = (map_.CellCenter(c) - robot).norm();
      if (d < nearest && d <= reach_m) {
        nearest = d;
        at = map_.CellCenter(c);
      }
    }
  }
  if (!std::isfinite(nearest)) return std::nullopt;
  return at;
}

bool Navigator::BackingStepOpen(const Eigen::Vector2d& robot,
                                const Eigen::Vector2d& direction) const {
  const double required = dwa_options_.robot_radius_m + dwa_options_.clearance_m;
  const auto here = map_.CellAt(robot.x(), robot.y());
  const bool in_walls_margin =
      !here || costmap_->StaticData()[costmap_->Index(*here)] >= nav::kInscribedCost;
  double previous = costmap_->ClearanceAt(robot.x(), robot.y());
  for (double d = 0.05; d <= 0.2 + 1e-9; d += 0.05) {
    const Eigen::Vector2d p = robot + d * direction;
    const auto cell = map_.CellAt(p.x(), p.y());
    if (!cell) return false;
    const std::uint8_t wall = costmap_->StaticData()[costmap_->Index(*cell)];
    const double clearance = costmap_->ClearanceAt(p.x(), p.y());
    if (wall >= nav::kLethalCost || (wall >= nav::kInscribedCost && !in_walls_margin) ||
        (clearance < required && clearance < previous - 1e-6))
      return false;
    previous = clearance;
  }
  return true;
}

std::optional<Eigen::Vector2d> Navigator::BackOff(const Eigen::Vector3d& pose, double reach_m) {
  const Eigen::Vector2d robot = pose.head<2>();
  const auto nearest = NearestLiveCell(robot, reach_m);
  if (!nearest) return std::nullopt;  // nothing the map lacks near
  // Back along the trail: towards its newest point 1.5 kTrailStepM or more away (those nearer
  // are where the robot is now).
  while (!trail_.empty() && (trail_.back() - robot).norm() < 1.5 * kTrailStepM) trail_.pop_back();
  if (!trail_.empty()) {
    const Eigen::Vector2d back = (trail_.back() - robot).normalized();
    if (BackingStepOpen(robot, back)) return BackingVelocity(pose, back, dwa_options_.max_speed);
  }
  return BackAway(pose, *nearest);
}

void Navigator::RecordTrail(const Eigen::Vector2d& robot) {
  if (!trail_.empty() && (trail_.back() - robot).norm() < kTrailStepM) return;
  trail_.push_back(robot);
  while (trail_.size() > static_cast<std::size_t>(kTrailLengthM / kTrailStepM) + 1)
    trail_.pop_front();
}

Navigator::OnPath Navigator::Project(const Eigen::Vector2d& robot) const {
  OnPath best;
  for (std::size_t i = 0; i + 1 < path_.size(); ++i) {
    const Eigen::Vector2d ab = path_[i + 1] - path_[i];
    const double t = ab.squaredNorm() > 0
                         ? std::clamp((robot - path_[i]).dot(ab) / ab.squaredNorm(), 0.0, 1.0)
                         : 0.0;
    const double distance = (path_[i] + t * ab - robot).norm();
    if (distance < best.distance) best = {i, t, distance};
  }
  return best;
}

double Navigator::RemainingLength(const Eigen::Vector2d& robot) const {
  // From the projection, not the nearest vertex: a smoothed path's vertices are metres apart,
  // and the nearest one may lie behind the robot (or a leg ahead), which made a detour look
  // short enough to take at once.
  if (path_.size() < 2) return INFINITY;
  const OnPath on = Project(robot);
  double length = on.distance + (1.0 - on.t) * (path_[on.segment + 1] - path_[on.segment]).norm();
  for (std::size_t i = on.segment + 1; i + 1 < path_.size(); ++i)
    length += (path_[i + 1] - path_[i]).norm();
  return length;
}

void Navigator::RequestPlan(const Eigen::Vector2d& from, double now_s) {
  planner_->Request(from, goal_.head<2>());
  next_replan_s_ = now_s + options_.replan_period_s;
}

nav::DwaCommand Navigator::Capped(nav::DwaCommand command, double max_speed_mps) {
  const double speed = std::hypot(command.vx, command.vy);
  if (speed > max_speed_mps && speed > 0.0) {
    const double f = std::max(0.0, max_speed_mps) / speed;  // same path, slower
    command.vx *= f;
    command.vy *= f;
    command.wz *= f;
  }
  return command;
}

Navigator::Cycle Navigator::Step(const Eigen::Vector3d& pose, const Eigen::Vector3d& velocity,
                                 double now_s, double max_speed_mps) {
  Cycle cycle;
  const Eigen::Vector2d robot = pose.head<2>();
  // The plan asked for in the previous cycle (on the planner's thread), if any: used below if
  // the way is still closed, dropped if it opened meanwhile.
  std::optional<nav::Plan> planned = planner_->Take();
  if (planned) {
    ++replans_;
    last_plan_s_ = 1e-3 * planned->plan_ms;
  }
  // Is the way open? Something on the rest of the path, DWA finding no admissible velocity, or
  // no path at all (a goal taken while the way was closed: Start) closes it.
  if (!waiting_since_ || gave_way_in_wait_ != waiting_since_) RecordTrail(robot);
  if (stalled_since_ && RemainingLength(robot) < remaining_when_stalled_ - kStallProgressM)
    stalled_since_.reset();  // it got on (the way open or closed): not standing
  const PathCheck check = CheckPath(robot);
  bool dwa_blocked = false;
  if (!check.closed_at && !path_.empty()) {
    cycle.command = dwa_->Compute(pose, velocity, true);
    switch (cycle.command.status) {
      case nav::DwaCommand::Status::kGoalReached:
        cycle.kind = Cycle::Kind::kGoalReached;
        cycle.reason = "goal reached";
        waiting_since_.reset();
        return cycle;
      case nav::DwaCommand::Status::kMoving: {
        const bool stands = Stands(cycle.command);
        if (stands) {
          if (const auto look = Look(pose, velocity, now_s))
            return WaitingMove(*look, kLookingReason);
          if (!standing_since_) standing_since_ = now_s;
        } else {
          looking_since_.reset();
          standing_since_.reset();
        }
        if (stands && now_s - *standing_since_ >= options_.standing_closes_after_s) {
          dwa_blocked = true;  // no motion worth the name for a while: as if DWA found none
          break;
        }
        cycle.kind = Cycle::Kind::kMove;  // open (again: the person stepped aside): go on
        cycle.command = Capped(cycle.command, max_speed_mps);
        waiting_since_.reset();
        // The wait for a way round counts on until the robot has got on while the way is open
        // (one that opens for a moment and closes before the robot is through has not opened).
        if (closed_since_ && RemainingLength(robot) < remaining_when_closed_ - kProgressM)
          closed_since_.reset();
        return cycle;
      }
      case nav::DwaCommand::Status::kStopped:
        cycle.kind = Cycle::Kind::kWait;
        cycle.waiting = waiting_since_.has_value();
        if (cycle.waiting) cycle.reason = "waiting: the way is closed at " + Where(closed_at_);
        return cycle;
      case nav::DwaCommand::Status::kBlocked:
        // Kept off where the lasers have not looked lately: look there first.
        if (const auto look = Look(pose, velocity, now_s))
          return WaitingMove(*look, kLookingReason);
        dwa_blocked = true;  // something right at the robot
        break;
    }
  }
  // The way is closed (or was): plan again now (a goal Start took without a path: in a
  // replan period), then every replan_period_s while waiting; each plan is taken a cycle later.
  if (!waiting_since_) {
    waiting_since_ = now_s;
    next_replan_s_ = path_.empty() ? now_s + options_.replan_period_s : now_s;
    wait_reason_.clear();
  }
  if (!closed_since_) closed_since_ = now_s;
  remaining_when_closed_ = RemainingLength(robot);  // where the robot was while it was closed
  if (!stalled_since_) {
    stalled_since_ = now_s;
    remaining_when_stalled_ = remaining_when_closed_;
  }
  if (check.closed_at) closed_at_ = *check.closed_at;
  if (dwa_blocked) closed_at_ = robot;
  cycle.command = nav::DwaCommand{};
  cycle.kind = Cycle::Kind::kWait;
  cycle.waiting = true;
  if (!planned && now_s + 1e-9 >= next_replan_s_) RequestPlan(robot, now_s);
  if (planned) {
    const nav::Plan& plan = *planned;
    const double remaining = RemainingLength(robot);
    // Wait as long as the way round would add (the ski-rental rule, NavigatorOptions).
    const double detour_wait_s =
        plan.found() && std::isfinite(remaining)
            ? std::max(0.0, plan.length - remaining) / std::max(dwa_options_.max_speed, 1e-3)
            : 0.0;
    const bool detour = now_s - *closed_since_ < detour_wait_s;
    bool replanned_in_vain = false;
    if (plan.found() && !detour) {
      dwa_->SetPath(plan.path, goal_.z());
      path_ = plan.path;
      cycle.replanned = true;
      // Both clocks run on until the robot gets on along the new path: it may close as soon
      // (a replan that slips past a person standing in a crossing, who then steps into it,
      // had restarted the wait for the way round: 47 s for one taken after 16 s in a demo run).
      remaining_when_closed_ = remaining_when_stalled_ = RemainingLength(robot);
      // On along the new path at once (stopping for a cycle would make the base jerk).
      const nav::DwaCommand command = dwa_->Compute(pose, velocity, true);
      // Closed by DWA itself (what the lasers see at the robot, not the costmap): the new path
      // opens the way only if DWA goes along it (else every cycle planned again, and none of
      // the waits ran).
      replanned_in_vain = dwa_blocked && Stands(command);
      if (!replanned_in_vain) {
        cycle.waiting = false;
        waiting_since_.reset();
        cycle.reason = "replanned around an obstacle at " + Where(closed_at_);
        if (command.status == nav::DwaCommand::Status::kMoving) {
          cycle.kind = Cycle::Kind::kMove;
          cycle.command = Capped(command, max_speed_mps);
        }
        return cycle;
      }
    }
    if (detour) {
      char text[192];
      std::snprintf(text, sizeof text,
                    "waiting: the way is closed at %s; the way around is %.0f m, not %.0f m "
                    "(taken after %.0f s)",
                    Where(closed_at_).c_str(), plan.length, remaining, detour_wait_s);
      wait_reason_ = text;
    } else {
      wait_reason_.clear();  // no way round (any more): waiting for the way itself
      if (plan.status == nav::PlanStatus::kStartOccupied) {
        // Too close to something the map does not have (a person stepped up to the robot):
        // back away from it, slowly, so that a plan can start again.
        if (auto away = BackOff(pose, kBackAwayReachM)) {
          RequestPlan(robot, now_s);  // plan again as soon as there is room: the next cycle
          return WaitingMove(Velocity(*away),
                             "waiting: backing away from an obstacle next to the robot");
        }
      }
    }
    // Blocked: waited blocked_wait_s since anything moved where it is closed (the option).
    const double still_s = now_s - std::max(*waiting_since_, mover_near_closed_s_);
    // On the ski-rental clock: the moments the way opened and the replans are counted in.
    const bool no_progress = now_s - *closed_since_ >= options_.no_progress_blocked_s;
    if (!detour && (still_s >= options_.blocked_wait_s ||
                    now_s - *waiting_since_ >= options_.mover_blocked_wait_s || no_progress)) {
      cycle.kind = Cycle::Kind::kBlocked;
      cycle.waiting = false;
      char waited[96];
      if (no_progress) {
        std::snprintf(waited, sizeof waited,
                      "%.0f s (no nearer in that time: it kept opening "
                      "for a moment and closing again)",
                      now_s - *closed_since_);
      } else {
        std::snprintf(waited, sizeof waited, "%.0f s", now_s - *waiting_since_);
      }
      cycle.reason = "blocked: no way to the goal for " + std::string(waited) +
                     "; the way is closed at " + Where(closed_at_) + " (" +
                     (replanned_in_vain ? "the lasers see no way past it" : plan.reason) + ")";
      waiting_since_.reset();
      return cycle;
    }
  }
  cycle.reason = !wait_reason_.empty()
                     ? wait_reason_
                     : "waiting: the way is closed at " + Where(closed_at_) +
                           " (an obstacle the map does not have; waiting for it to move)";
  // Waited a while for something that stands near: it may be a person waiting for the robot
  // to make room (in a corridor neither can pass the other): back off to give_way_m from it.
  // Not farther than give_way_m from where it began (a robot that is followed is not making
  // room, it is being herded).
  // Once at a place in give_way_again_after_s: then it is the other's turn, for
  // give_way_turn_s of standing there. Both waits are counted on the stall clock, which a
  // moment's opening does not restart (the person shifting on their feet opens the way for a
  // frame; counted from the wait, the robot stood on, never giving way).
  const bool giving_way = gave_way_in_wait_ == waiting_since_;
  const double stalled_s = now_s - *stalled_since_;
  const bool gave_way_here = !giving_way && now_s - gave_way_s_ < options_.give_way_again_after_s &&
                             (closed_at_ - gave_way_for_).norm() <= options_.mover_near_m &&
                             stalled_s < options_.give_way_turn_s;
  if (options_.give_way_after_s > 0.0 && (giving_way || stalled_s >= options_.give_way_after_s) &&
      !gave_way_here && !(giving_way && (robot - gave_way_from_).norm() >= options_.give_way_m)) {
    if (auto away = BackOff(pose, options_.give_way_m)) {
      stalled_since_.reset();  // the other's turn counts from when the robot stops backing
      if (!giving_way) {
        gave_way_from_ = robot;
        gave_way_for_ = closed_at_;
        gave_way_s_ = now_s;
      }
      gave_way_in_wait_ = *waiting_since_;
      return WaitingMove(Velocity(*away),
                         "waiting: giving way (backing off) at " + Where(closed_at_));
    }
  }
  if (giving_way) return cycle;  // not towards it again in this wait
  // Meanwhile, on along the path towards where it is closed, braking to stop approach_stop_m
  // short of its first blocked point (v^2 = 2 a d, less the distance one control period covers);
  // not when the robot itself stands too near something.
  if (check.closed_at && !path_.empty()) {
    const double room = check.free_m - options_.approach_stop_m -
                        std::hypot(velocity.x(), velocity.y()) * dwa_options_.control_period_s;
    if (room > 0.0) {
      const nav::DwaCommand command = dwa_->Compute(pose, velocity, true);
      const auto look = Stands(command) ? Look(pose, velocity, now_s) : std::nullopt;
      if (look) {
        cycle.kind = Cycle::Kind::kMove;
        cycle.command = *look;
      } else if (command.status == nav::DwaCommand::Status::kMoving) {
        if (!Stands(command)) looking_since_.reset();
        cycle.kind = Cycle::Kind::kMove;
        cycle.command = Capped(
            command, std::min(max_speed_mps, std::sqrt(2.0 * dwa_options_.linear_accel * room)));
      }
    }
  }
  return cycle;
}

}  // namespace holonav::service
