#include "sdk/sim/site_obstacles.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace holonav::sim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

bool Size(double v) { return std::isfinite(v) && v > 0.0 && v <= 5.0; }

/// The box's frame: p in box coordinates (along, across).
Eigen::Vector2d InBox(const BoxObstacle& b, const Eigen::Vector2d& p) {
  const double c = std::cos(b.yaw_rad), s = std::sin(b.yaw_rad);
  const Eigen::Vector2d d = p - b.centre;
  return Eigen::Vector2d(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
}
}  // namespace

Status SiteObstaclesOptions::Validate() const {
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const BoxObstacle& b = boxes[i];
    const std::string where = "obstacles box " + std::to_string(i);
    if (!b.centre.allFinite() || !std::isfinite(b.yaw_rad))
      return Status::Failure(where + ": centre and yaw must be finite");
    if (!Size(b.length_m) || !Size(b.width_m) || !Size(b.height_m))
      return Status::Failure(where + ": sizes must be in (0, 5] m");
  }
  for (std::size_t i = 0; i < walkers.size(); ++i) {
    const Walker& w = walkers[i];
    const std::string where = "obstacles person " + std::to_string(i);
    if (w.waypoints.empty()) return Status::Failure(where + ": needs at least one waypoint");
    for (const auto& p : w.waypoints)
      if (!p.allFinite()) return Status::Failure(where + ": waypoints must be finite");
    if (!(std::isfinite(w.speed_mps) && w.speed_mps >= 0.1 && w.speed_mps <= 2.0))
      return Status::Failure(where + ": speed must be in [0.1, 2] m/s");
    if (!(std::isfinite(w.pause_s) && w.pause_s >= 0.0) ||
        !(std::isfinite(w.start_s) && w.start_s >= 0.0))
      return Status::Failure(where + ": pause_s and start_s must be >= 0");
    if (!Size(w.width_m) || !Size(w.depth_m) || !Size(w.height_m))
      return Status::Failure(where + ": sizes must be in (0, 5] m");
  }
  return Status::Ok();
}

SiteObstacles::SiteObstacles(const SiteObstaclesOptions& options) : options_(options) {
  for (const Walker& w : options_.walkers) {
    std::vector<double> c{0.0};
    for (std::size_t k = 1; k < w.waypoints.size(); ++k)
      c.push_back(c.back() + (w.waypoints[k] - w.waypoints[k - 1]).norm());
    cumulative_m_.push_back(std::move(c));
  }
}

Eigen::Vector3d SiteObstacles::WalkerPose(std::size_t index, double t) const {
  const Walker& w = options_.walkers[index];
  const std::vector<double>& c = cumulative_m_[index];
  const std::size_t n = w.waypoints.size();
  auto heading = [&](std::size_t from, std::size_t to) {
    const Eigen::Vector2d d = w.waypoints[to] - w.waypoints[from];
    return std::atan2(d.y(), d.x());
  };
  if (n == 1 || c.back() <= 0.0) return Eigen::Vector3d(w.waypoints[0].x(), w.waypoints[0].y(), 0);
  // One leg between two waypoints takes (length / speed) + the pause at its end; a cycle goes
  // out and back.
  std::vector<double> leg_end;  // time at the end of each leg's pause, out then back
  double time = 0.0;
  for (int direction = 0; direction < 2; ++direction) {
    for (std::size_t k = 0; k + 1 < n; ++k) {
      const std::size_t a = direction == 0 ? k : n - 1 - k;
      const std::size_t b = direction == 0 ? k + 1 : n - 2 - k;
      time += std::abs(c[b] - c[a]) / w.speed_mps + w.pause_s;
      leg_end.push_back(time);
    }
  }
  double local = std::fmod(std::max(0.0, t - w.start_s), time);
  double leg_start = 0.0;
  for (std::size_t leg = 0; leg < leg_end.size(); ++leg) {
    if (local <= leg_end[leg]) {
      const bool out = leg < n - 1;
      const std::size_t k = out ? leg : leg - (n - 1);
      const std::size_t a = out ? k : n - 1 - k;
      const std::size_t b = out ? k + 1 : n - 2 - k;
      const double length = std::abs(c[b] - c[a]);
      const double walked = std::min(length, (local - leg_start) * w.speed_mps);
      const double f = length > 0.0 ? walked / length : 1.0;
      const Eigen::Vector2d p = w.waypoints[a] + f * (w.waypoints[b] - w.waypoints[a]);
      return Eigen::Vector3d(p.x(), p.y(), heading(a, b));
    }
    leg_start = leg_end[leg];
  }
  return Eigen::Vector3d(w.waypoints[0].x(), w.waypoints[0].y(), heading(0, 1));
}

std::pair<double, Eigen::Vector2d> SiteObstacles::WalkerClock(std::size_t i, double t) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (clocks_.empty()) return {t, Eigen::Vector2d::Zero()};
  return {clocks_[i], sidestep_m_[i]};
}

Eigen::Vector2d SiteObstacles::Position(std::size_t i, double clock) const {
  return WalkerPose(i, clock).head<2>() + sidestep_m_[i];
}

double SiteObstacles::FarthestBack(std::size_t i, const Eigen::Vector2d& robot,
                                   double keep_clear_m) const {
  const Eigen::Vector2d from = Position(i, clocks_[i]);
  double clock = clocks_[i], farthest = (from - robot).norm();
  const double step = 0.05 / options_.walkers[i].speed_mps;  // 5 cm of walking
  const double reach = 2.0 * (keep_clear_m + kWalkerGiveWayM);
  for (int k = 0; k < 20000 && clock > 0.0; ++k) {  // pauses skipped (at most 100x the walk)
    clock = std::max(0.0, clock - step);
    const Eigen::Vector2d p = Position(i, clock);
    const double d = (p - robot).norm();
    if (d < keep_clear_m && d < farthest) break;  // that way leads into the robot
    farthest = std::max(farthest, d);
    if ((p - from).norm() >= reach) break;
  }
  return farthest;
}

bool SiteObstacles::MayStand(const Eigen::Vector2d& p, const Walkable& walkable) const {
  if (walkable && !walkable(p)) return false;
  for (const BoxObstacle& b : options_.boxes) {
    const Eigen::Vector2d q = InBox(b, p);
    if (std::abs(q.x()) <= 0.5 * b.length_m + 0.25 && std::abs(q.y()) <= 0.5 * b.width_m + 0.25)
      return false;
  }
  return true;
}

bool SiteObstacles::StepRound(std::size_t i, double dt, const Eigen::Vector2d& robot,
                              double keep_clear_m, const Walkable& walkable) {
  const double speed = options_.walkers[i].speed_mps;
  const Eigen::Vector2d lane = WalkerPose(i, clocks_[i]).head<2>();
  // Their heading: where their way goes next (standing at a waypoint: the leg after the pause).
  Eigen::Vector2d ahead = lane;
  const double until = clocks_[i] + options_.walkers[i].pause_s + 1.0;
  for (double c = clocks_[i]; c < until && (ahead - lane).norm() < 1e-3; c += 0.05)
    ahead = WalkerPose(i, c).head<2>();
  if ((ahead - lane).norm() < 1e-3) return false;  // they stand for good
  const Eigen::Vector2d heading = (ahead - lane).normalized();
  const Eigen::Vector2d left(-heading.y(), heading.x());
  const Eigen::Vector2d to_robot = robot - lane;
  if (to_robot.dot(heading) < -keep_clear_m) {  // it is behind them: back onto their line
    rounding_[i] = 0;
    return true;
  }
  // The side away from the robot, chosen once in the map frame (their heading turns round at
  // the end of their way).
  if (round_away_[i].squaredNorm() == 0.0) round_away_[i] = to_robot.dot(left) > 0.0 ? -left : left;
  const double away = round_away_[i].dot(left) >= 0.0 ? 1.0 : -1.0;  // +1: to their left
  const Eigen::Vector2d at = lane + sidestep_m_[i];
  const double now = (at - robot).norm();
  const double side = sidestep_m_[i].dot(left);
  const double target = to_robot.dot(left) + away * (keep_clear_m + kWalkerRoundMarginM);
  if (away * (target - side) > 1e-6) {  // out to the side first
    const double step = away * std::min(speed * dt, std::abs(target - side));
    const Eigen::Vector2d sidestep = (side + step) * left;
    const double d = (lane + sidestep - robot).norm();
    if (std::abs(target) <= kWalkerMaxSidestepM && MayStand(lane + sidestep, walkable) &&
        (d >= keep_clear_m || d >= now)) {
      sidestep_m_[i] = sidestep;
      return true;
    }
    if (round_flipped_[i]) return false;  // no room to either side
    round_flipped_[i] = 1;
    round_away_[i] = -round_away_[i];
    return true;
  }
  // Far enough to the side: on along their way, as long as that keeps clear of the robot.
  const Eigen::Vector2d next = WalkerPose(i, clocks_[i] + dt).head<2>() + sidestep_m_[i];
  if (!MayStand(next, walkable)) return false;
  const double d = (next - robot).norm();
  if (d >= keep_clear_m || d >= now) clocks_[i] += dt;  // else the robot came at them: wait
  return true;
}

void SiteObstacles::BeginRound(std::size_t i) {
  rounding_[i] = 1;
  round_away_[i].setZero();
  round_flipped_[i] = 0;
}

void SiteObstacles::StepWalkers(double dt, const Eigen::Vector2d& robot, double keep_clear_m,
                                const Walkable& walkable) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (clocks_.empty()) {
    const std::size_t n = options_.walkers.size();
    clocks_.assign(n, 0.0);
    waited_s_.assign(n, 0.0);
    giving_way_.assign(n, 0);
    gave_way_n_.assign(n, 0);
    rounding_.assign(n, 0);
    round_away_.assign(n, Eigen::Vector2d::Zero());
    round_flipped_.assign(n, 0);
    sidestep_m_.assign(n, Eigen::Vector2d::Zero());
  }
  for (std::size_t i = 0; i < clocks_.size(); ++i) {
    double now = (Position(i, clocks_[i]) - robot).norm();
    if (now > keep_clear_m + kWalkerGiveWayM + 1.0) {  // that encounter is over
      gave_way_n_[i] = 0;
      rounding_[i] = 0;
    }
    if (rounding_[i]) {
      if (StepRound(i, dt, robot, keep_clear_m, walkable)) continue;
      rounding_[i] = 0;  // no way round: as if they had not tried
    }
    if (sidestep_m_[i].squaredNorm() > 0.0) {  // back onto their line where that keeps clear
      const double off = sidestep_m_[i].norm();
      const Eigen::Vector2d sidestep =
          sidestep_m_[i] * (std::max(0.0, off - options_.walkers[i].speed_mps * dt) / off);
      const Eigen::Vector2d p = WalkerPose(i, clocks_[i]).head<2>() + sidestep;
      const double d = (p - robot).norm();
      if ((d >= keep_clear_m || d >= now) && MayStand(p, walkable)) {
        sidestep_m_[i] = sidestep;
        now = d;
      }
    }
    const double back = (Position(i, std::max(0.0, clocks_[i] - dt)) - robot).norm();
    if (giving_way_[i]) {  // back the way they came, until well clear of the robot
      if (now >= keep_clear_m + kWalkerGiveWayM || clocks_[i] <= 0.0) {
        giving_way_[i] = 0;
        waited_s_[i] = 0.0;
      } else if (back >= now || back >= keep_clear_m) {  // never into the robot either
        clocks_[i] = std::max(0.0, clocks_[i] - dt);
      } else if ((waited_s_[i] += dt) >= kWalkerPatienceS) {  // that way is closed too: round it
        giving_way_[i] = 0;
        waited_s_[i] = 0.0;
        BeginRound(i);
      }
      continue;
    }
    const double next = (Position(i, clocks_[i] + dt) - robot).norm();
    if (next >= keep_clear_m || next >= now) {
      clocks_[i] += dt;
      waited_s_[i] = 0.0;
      continue;
    }
    // In the robot's way: wait, and step back the way they came if it comes closer still; after
    // kWalkerPatienceS, give way (back the way they came) or, pinned or having given way once
    // already, step round it.
    waited_s_[i] += dt;
    if (waited_s_[i] >= kWalkerPatienceS) {
      waited_s_[i] = 0.0;
      // Pinned: the way they came does not take them clear of it (it leads towards it too).
      const bool pinned = FarthestBack(i, robot, keep_clear_m) < keep_clear_m + kWalkerGiveWayM;
      if (pinned || gave_way_n_[i] > 0) {
        BeginRound(i);
      } else {
        giving_way_[i] = 1;
        ++gave_way_n_[i];
      }
    } else if (now < keep_clear_m && back > now) {
      clocks_[i] = std::max(0.0, clocks_[i] - dt);
    }
  }
}

std::vector<BoxObstacle> SiteObstacles::BoxesAt(double t) const {
  std::vector<BoxObstacle> boxes = options_.boxes;
  for (std::size_t i = 0; i < options_.walkers.size(); ++i) {
    const Walker& w = options_.walkers[i];
    const auto [clock, sidestep] = WalkerClock(i, t);
    const Eigen::Vector3d pose = WalkerPose(i, clock);
    BoxObstacle b;
    b.centre = pose.head<2>() + sidestep;
    b.yaw_rad = pose.z();
    b.length_m = w.depth_m;  // the way they walk
    b.width_m = w.width_m;
    b.height_m = w.height_m;
    boxes.push_back(b);
  }
  return boxes;
}

bool SiteObstacles::Occupied(const Eigen::Vector2d& p, double t, double z_m) const {
  for (const BoxObstacle& b : BoxesAt(t)) {
    if (b.height_m < z_m) continue;
    const Eigen::Vector2d q = InBox(b, p);
    if (std::abs(q.x()) <= 0.5 * b.length_m && std::abs(q.y()) <= 0.5 * b.width_m) return true;
  }
  return false;
}

double RayBoxDistance(const BoxObstacle& box, const Eigen::Vector2d& origin,
                      const Eigen::Vector2d& dir) {
  // Slabs in the box's frame.
  const Eigen::Vector2d o = InBox(box, origin);
  const double c = std::cos(box.yaw_rad), s = std::sin(box.yaw_rad);
  const Eigen::Vector2d d(c * dir.x() + s * dir.y(), -s * dir.x() + c * dir.y());
  const double half[2] = {0.5 * box.length_m, 0.5 * box.width_m};
  double t0 = -kInf, t1 = kInf;
  for (int k = 0; k < 2; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      if (std::abs(o[k]) > half[k]) return kInf;
      continue;
    }
    double a = (-half[k] - o[k]) / d[k], b = (half[k] - o[k]) / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  if (t0 > t1 || t1 < 0.0) return kInf;
  return std::max(0.0, t0);
}

double SiteObstacles::RayCast(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir,
                              double max_range_m, double t, double z_m) const {
  double best = kInf;
  for (const BoxObstacle& b : BoxesAt(t)) {
    if (b.height_m < z_m) continue;
    const double d = RayBoxDistance(b, origin, dir);
    if (d <= max_range_m) best = std::min(best, d);
  }
  return best;
}

SiteObstacles::Walkable OnFreeFloor(const nav::OccupancyGrid& map) {
  return [&map](const Eigen::Vector2d& p) {
    for (const double dx : {-0.15, 0.15}) {
      for (const double dy : {-0.15, 0.15}) {
        const auto c = map.CellAt(p.x() + dx, p.y() + dy);
        if (!c || map.At(*c) != nav::kFree) return false;
      }
    }
    return true;
  };
}

void AppendBoxMesh(const BoxObstacle& box, const Eigen::Isometry3d& out_T_map,
                   geometry::TriangleMesh& mesh) {
  const Eigen::Vector2d u(std::cos(box.yaw_rad), std::sin(box.yaw_rad));
  const Eigen::Vector2d v(-u.y(), u.x());
  const Eigen::Vector2d corner[4] = {box.centre + 0.5 * box.length_m * u + 0.5 * box.width_m * v,
                                     box.centre - 0.5 * box.length_m * u + 0.5 * box.width_m * v,
                                     box.centre - 0.5 * box.length_m * u - 0.5 * box.width_m * v,
                                     box.centre + 0.5 * box.length_m * u - 0.5 * box.width_m * v};
  auto quad = [&](const Eigen::Vector3d(&q)[4]) {
    const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
    for (const Eigen::Vector3d& p : q) mesh.vertices.push_back(out_T_map * p);
    mesh.triangles.push_back({base, base + 1, base + 2});
    mesh.triangles.push_back({base, base + 2, base + 3});
  };
  auto at = [](const Eigen::Vector2d& p, double z) { return Eigen::Vector3d(p.x(), p.y(), z); };
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d& a = corner[k];
    const Eigen::Vector2d& b = corner[(k + 1) % 4];
    quad({at(a, 0.0), at(b, 0.0), at(b, box.height_m), at(a, box.height_m)});
  }
  quad({at(corner[0], box.height_m), at(corner[1], box.height_m), at(corner[2], box.height_m),
        at(corner[3], box.height_m)});
}

}  // namespace holonav::sim
