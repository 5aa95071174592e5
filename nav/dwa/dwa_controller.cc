#include "dwa/dwa_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace holonav::nav {

namespace {

double Wrap(double a) {
  if (a > -M_PI && a <= M_PI) return a;  // what remainder returns (it took 8 % of Compute)
  a = std::remainder(a, 2.0 * M_PI);
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double s = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

/// A lower bound (m) on the distance from any point of a cell of cost 0 to the nearest obstacle
/// cell's square. Cost 0 puts the cell's centre beyond the inflation radius from the nearest
/// obstacle centre, or where 252 exp(-k (d - r_inscribed)) rounds down to 0, whichever is
/// nearer; a point in the cell is at least that less sqrt(2) cells from the nearest obstacle
/// square (half a diagonal each way).
double FreeCellClearance(const Costmap& costmap) {
  const CostmapOptions& o = costmap.Options();
  const double zero_cost_beyond = std::min(
      o.inflation_radius_m, o.inscribed_radius_m + std::log(252.0) / o.cost_scaling_factor);
  return zero_cost_beyond - std::sqrt(2.0) * costmap.Resolution();
}

}  // namespace

Status DwaOptions::Validate() const {
  if (vx_samples < 2 || vy_samples < 1 || wz_samples < 2)
    return Status::Failure("DWA needs >= 2 samples per axis");
  if (!(sim_time_s > 0 && sim_step_s > 0 && sim_step_s <= sim_time_s))
    return Status::Failure("DWA sim times must be > 0");
  if (!(control_period_s > 0)) return Status::Failure("DWA control_period_s must be > 0");
  if (!(max_speed > 0 && max_wz > 0 && linear_accel > 0 && angular_accel > 0)) {
    return Status::Failure("DWA velocity and acceleration limits must be > 0");
  }
  if (!(goal_tolerance_m > 0 && goal_tolerance_rad > 0))
    return Status::Failure("DWA goal tolerances must be > 0");
  if (!(stop_margin_m >= 0)) return Status::Failure("DWA stop_margin_m must be >= 0");
  if (!(robot_radius_m > 0 && clearance_m >= 0 && std::isfinite(robot_radius_m + clearance_m)))
    return Status::Failure("DWA robot_radius_m must be > 0 and clearance_m >= 0");
  return Status::Ok();
}

DwaController::DwaController(const Costmap& costmap, const DwaOptions& options)
    : costmap_(costmap),
      options_(options),
      axis_aligned_(costmap.Map().origin.z() == 0.0),
      cells_per_m_(1.0 / costmap.Map().resolution),
      free_is_clear_(FreeCellClearance(costmap) >= options.robot_radius_m + options.clearance_m) {}

bool DwaController::Touches(double x, double y, std::uint8_t cost, double floor_m,
                            double sensed_floor_m) const {
  if (cost >= kLethalCost) return true;  // lethal, or unknown space that is not an obstacle
  if (sensed_grid_.size > 0 && SensedDistance(x, y) < sensed_floor_m) return true;
  if (cost == kFreeCost && free_is_clear_) return false;
  return costmap_.ClearanceBelow(x, y, floor_m);
}

void DwaController::SetSensedPoints(std::vector<Eigen::Vector2d> points_in_map) {
  sensed_ = std::move(points_in_map);
}

void DwaController::BuildSensedGrid(const Eigen::Vector2d& robot) {
  SensedGrid& g = sensed_grid_;
  g.size = 0;
  // A roll-out's centre stays within reach of the robot; a point farther than reach + the
  // footprint and clearance from it cannot touch any of them.
  const double reach = options_.max_speed * options_.sim_time_s + options_.robot_radius_m +
                       options_.clearance_m + 2.0 * g.resolution;
  std::vector<Eigen::Vector2d> near;
  for (const Eigen::Vector2d& p : sensed_) {
    if ((p - robot).squaredNorm() <= reach * reach) near.push_back(p);
  }
  if (near.empty()) return;
  // Cells on a lattice fixed in the map frame, not centred on the robot: distances that move
  // with the robot from cycle to cycle would let "no nearer than the start" creep closer.
  g.size = 2 * static_cast<int>(std::ceil(reach / g.resolution)) + 2;
  const Eigen::Vector2d low = robot - Eigen::Vector2d::Constant(0.5 * g.size * g.resolution);
  g.corner = (low / g.resolution).array().floor() * g.resolution;
  cv::Mat free_mask(g.size, g.size, CV_8UC1, cv::Scalar(255));
  for (const Eigen::Vector2d& p : near) {
    const int i = static_cast<int>(std::floor((p.x() - g.corner.x()) / g.resolution));
    const int j = static_cast<int>(std::floor((p.y() - g.corner.y()) / g.resolution));
    if (i >= 0 && j >= 0 && i < g.size && j < g.size) free_mask.at<std::uint8_t>(j, i) = 0;
  }
  cv::Mat distance;
  cv::distanceTransform(free_mask, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  g.distance_m.resize(static_cast<std::size_t>(g.size) * g.size);
  const float* d = distance.ptr<float>();
  const double cell_diagonal_m = std::sqrt(2.0) * g.resolution;
  for (std::size_t k = 0; k < g.distance_m.size(); ++k) {
    g.distance_m[k] = static_cast<float>(d[k] * g.resolution - cell_diagonal_m);
  }
}

double DwaController::SensedDistance(double x, double y) const {
  const SensedGrid& g = sensed_grid_;
  const int i = static_cast<int>(std::floor((x - g.corner.x()) * g.cells_per_m));
  const int j = static_cast<int>(std::floor((y - g.corner.y()) * g.cells_per_m));
  if (i < 0 || j < 0 || i >= g.size || j >= g.size) return INFINITY;
  // Between the cells' centres, less half a cell's diagonal at each end (the roll-out's centre
  // and the point may be anywhere in their cells): distance_m holds it so.
  return g.distance_m[static_cast<std::size_t>(j) * g.size + i];
}

void DwaController::SetPath(const std::vector<Eigen::Vector2d>& path, double goal_yaw) {
  path_ = path;
  goal_yaw_ = goal_yaw;
  progress_ = 0;
}

std::uint8_t DwaController::CostAt(double x, double y) const {
  if (!axis_aligned_) return costmap_.CostAt(x, y);
  const OccupancyGrid& map = costmap_.Map();
  // A product, not a quotient: this runs at every step of every roll-out.
  const double u = (x - map.origin.x()) * cells_per_m_;
  const double v = (y - map.origin.y()) * cells_per_m_;
  if (!(u >= 0.0 && v >= 0.0 && u < map.width && v < map.height)) return kLethalCost;
  return costmap_.Data()[static_cast<std::size_t>(v) * map.width + static_cast<std::size_t>(u)];
}

double DwaController::DistanceToPath(const Eigen::Vector2d& p, std::size_t from,
                                     std::size_t to) const {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = from; i + 1 <= to && i + 1 < path_.size(); ++i) {
    best = std::min(best, SegmentDistance(p, path_[i], path_[i + 1]));
  }
  return path_.size() == 1 ? (p - path_[0]).norm() : best;
}

DwaCommand DwaController::Compute(const Eigen::Vector3d& pose, const Eigen::Vector3d& velocity,
                                  bool localization_ok) {
  DwaCommand command;
  if (!localization_ok) {
    command.status = DwaCommand::Status::kStopped;
    command.reason = "localization is not ok: stopped";
    return command;
  }
  if (path_.empty()) {
    command.status = DwaCommand::Status::kStopped;
    command.reason = "no path";
    return command;
  }
  const Eigen::Vector2d position = pose.head<2>();
  const Eigen::Vector2d& goal = path_.back();
  const double goal_distance = (goal - position).norm();
  if (goal_distance <= options_.goal_tolerance_m &&
      std::abs(Wrap(goal_yaw_ - pose.z())) <= options_.goal_tolerance_rad) {
    command.status = DwaCommand::Status::kGoalReached;
    command.reason = "goal reached";
    return command;
  }
  // Progress along the path: the nearest segment, searched forward from the last one.
  double nearest = std::numeric_limits<double>::infinity();
  for (std::size_t i = progress_; i + 1 < path_.size() && i < progress_ + 20; ++i) {
    const double d = SegmentDistance(position, path_[i], path_[i + 1]);
    if (d < nearest - 1e-9) {
      nearest = d;
      progress_ = i;
    }
  }
  // The local goal: lookahead_m along the path from the projection of the robot.
  Eigen::Vector2d carrot = goal;
  std::size_t carrot_segment = path_.size() > 1 ? path_.size() - 2 : 0;
  {
    double remaining = options_.lookahead_m;
    Eigen::Vector2d from = position;
    if (path_.size() > 1) {
      const Eigen::Vector2d a = path_[progress_], b = path_[progress_ + 1];
      const double l2 = (b - a).squaredNorm();
      from =
          l2 > 0
              ? Eigen::Vector2d(a + std::clamp((position - a).dot(b - a) / l2, 0.0, 1.0) * (b - a))
              : a;
    }
    for (std::size_t i = progress_; i + 1 < path_.size(); ++i) {
      const double segment = (path_[i + 1] - from).norm();
      if (segment >= remaining) {
        carrot = from + (path_[i + 1] - from).normalized() * remaining;
        carrot_segment = i;
        break;
      }
      remaining -= segment;
      from = path_[i + 1];
    }
  }
  const bool near_goal = goal_distance < options_.lookahead_m;
  const double wanted_heading =
      near_goal ? goal_yaw_ : std::atan2(carrot.y() - position.y(), carrot.x() - position.x());

  // The dynamic window.
  const double T = options_.control_period_s;
  const double dv = options_.linear_accel * T;
  const double dw = options_.angular_accel * T;
  // Never faster than the base can still stop before the goal.
  const double stop_speed = std::sqrt(2.0 * options_.linear_accel * std::max(0.0, goal_distance));
  const double speed_cap = std::min(options_.max_speed, stop_speed + dv);
  const double vx_lo = std::max(options_.min_vx, velocity.x() - dv),
               vx_hi = std::min(speed_cap, velocity.x() + dv);
  const double vy_lo = std::max(-options_.max_vy, velocity.y() - dv),
               vy_hi = std::min(options_.max_vy, velocity.y() + dv);
  const double wz_lo = std::max(-options_.max_wz, velocity.z() - dw),
               wz_hi = std::min(options_.max_wz, velocity.z() + dw);
  const int steps = static_cast<int>(std::round(options_.sim_time_s / options_.sim_step_s));
  const double dt = options_.sim_step_s;
  // Headings along the roll-out depend on wz only: precompute their cos/sin.
  std::vector<double> cos_table(static_cast<std::size_t>(options_.wz_samples) * steps);
  std::vector<double> sin_table(cos_table.size());
  auto sample = [](double lo, double hi, int i, int n) {
    return n == 1 ? 0.5 * (lo + hi) : lo + (hi - lo) * i / (n - 1);
  };
  for (int k = 0; k < options_.wz_samples; ++k) {
    const double wz = sample(wz_lo, wz_hi, k, options_.wz_samples);
    for (int s = 0; s < steps; ++s) {
      const double yaw = pose.z() + wz * (s + 0.5) * dt;
      cos_table[k * steps + s] = std::cos(yaw);
      sin_table[k * steps + s] = std::sin(yaw);
    }
  }
  // A roll-out touches where it comes nearer an obstacle than the footprint and clearance allow
  // or, from a start already nearer than that (a localization correction), nearer than the start.
  const double required_m = options_.robot_radius_m + options_.clearance_m;
  const double floor_m = std::min(required_m, costmap_.ClearanceAt(position.x(), position.y()));
  BuildSensedGrid(position);
  const double sensed_floor_m =
      sensed_grid_.size > 0 ? std::min(required_m, SensedDistance(position.x(), position.y()))
                            : 0.0;
  double best_score = std::numeric_limits<double>::infinity();
  const std::size_t path_to = std::min(path_.size() - 1, carrot_segment + 1);
  // The costliest cell the global path itself crosses up to the carrot: following the path
  // through a doorway is not penalised, only going closer to the walls than it does. (Scoring
  // the absolute cost made a doorway's first inflated cell a local minimum: every move forward
  // from standstill cost more than it gained, and the robot stopped in front of the door.)
  std::uint8_t path_cost = CostAt(position.x(), position.y());
  for (std::size_t i = progress_; i < path_to; ++i) {
    const double length = (path_[i + 1] - path_[i]).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(length / costmap_.Resolution())));
    for (int k = 0; k <= n; ++k) {
      const Eigen::Vector2d p = path_[i] + (path_[i + 1] - path_[i]) * (static_cast<double>(k) / n);
      path_cost = std::max(path_cost, std::min(CostAt(p.x(), p.y()), kInscribedCost));
    }
  }
  for (int i = 0; i < options_.vx_samples; ++i) {
    const double vx = sample(vx_lo, vx_hi, i, options_.vx_samples);
    for (int j = 0; j < options_.vy_samples; ++j) {
      const double vy = sample(vy_lo, vy_hi, j, options_.vy_samples);
      if (std::hypot(vx, vy) > options_.max_speed + 1e-9) continue;
      for (int k = 0; k < options_.wz_samples; ++k) {
        const double wz = sample(wz_lo, wz_hi, k, options_.wz_samples);
        ++command.evaluated;
        double x = pose.x(), y = pose.y();
        std::uint8_t worst = 0;
        int free_steps = steps;  // steps before the roll-out would touch an obstacle
        for (int s = 0; s < steps; ++s) {
          const double c = cos_table[k * steps + s], sn = sin_table[k * steps + s];
          const double nx = x + (c * vx - sn * vy) * dt, ny = y + (sn * vx + c * vy) * dt;
          const std::uint8_t cost = CostAt(nx, ny);
          if (Touches(nx, ny, cost, floor_m, sensed_floor_m)) {
            free_steps = s;
            break;
          }
          x = nx;
          y = ny;
          worst = std::max(worst, cost);
        }
        if (free_steps < steps) {
          // Fox et al.'s admissible velocities: a roll-out that would touch an obstacle later
          // is still allowed when the base can stop before it (the next cycle chooses again).
          // Through a doorway every constant-velocity arc hits a wall within 1.5 s; requiring
          // them all to be free stalled the robot in front of the door.
          const double speed = std::hypot(vx, vy);
          const double free_distance = speed * free_steps * dt;
          const double braking = speed * speed / (2.0 * options_.linear_accel);
          if (free_steps == 0 || free_distance < braking + options_.stop_margin_m) continue;
          worst = std::max<std::uint8_t>(worst, kInscribedCost - 1);  // as the costliest free cell
        }
        const Eigen::Vector2d end(x, y);
        const double yaw_end = pose.z() + wz * options_.sim_time_s;
        const double score = options_.path_weight * DistanceToPath(end, progress_, path_to) +
                             options_.goal_weight * (end - carrot).norm() +
                             options_.obstacle_weight * std::max(0, worst - path_cost) / 252.0 +
                             options_.heading_weight * std::abs(Wrap(wanted_heading - yaw_end));
        if (score < best_score) {
          best_score = score;
          command.vx = vx;
          command.vy = vy;
          command.wz = wz;
        }
      }
    }
  }
  if (!std::isfinite(best_score)) {
    command = DwaCommand{};
    command.status = DwaCommand::Status::kBlocked;
    command.reason = "blocked: every reachable motion hits an obstacle within 1.5 s; replan";
    command.evaluated = options_.vx_samples * options_.vy_samples * options_.wz_samples;
    return command;
  }
  command.status = DwaCommand::Status::kMoving;
  return command;
}

}  // namespace holonav::nav
