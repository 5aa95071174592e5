#pragma once
// What stands on the simulated site's floor that its floor map does not have: boxes (a trolley,
// a new cabinet) and people walking between waypoints. One model for everything that senses or
// touches them: the base lasers and sonars (ray casting), the collision check of the base, and
// the spatial mesh (their boxes at the time of each mesh update). A walker's position is a pure
// function of its own clock; the clock runs with the world's except while the walker would step
// closer than keep_clear_m to the robot (people do not walk into a robot: they wait for it, and
// step back the way they came when it comes closer still; after waiting kWalkerPatienceS they
// give way, walking back the way they came until they are kWalkerGiveWayM farther than
// keep_clear_m from it, then go on), which StepWalkers decides. A walker whose way back does not
// take them that far (pinned: it leads towards the robot too, as at the end of their way with
// the robot beside it), or who has given way once and finds the robot still in the way, or
// whose way back closes while they give way, steps round it instead: sideways off their line,
// away from the robot, until they pass it keep_clear_m + kWalkerRoundMarginM to the side, then
// back onto their line once it is behind them (what people do with a robot that stands). Without
// StepWalkers the walkers' clocks are the time asked for and nobody steps round.
// Map frame, metres, seconds. Thread-safe (a lock around the walkers' clocks).

#include <Eigen/Geometry>
#include <functional>
#include <mutex>
#include <utility>
#include <vector>

#include "common/result.h"
#include "geometry/triangle_mesh.h"
#include "map/occupancy_grid.h"

namespace holonav::sim {

/// An upright box standing on the floor.
struct BoxObstacle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double length_m = 0.6, width_m = 0.4;  ///< along and across `yaw`
  double yaw_rad = 0.0;
  double height_m = 1.0;
};

/// A person walking the waypoints in order at `speed_mps`, standing `pause_s` at each, then
/// back again (and so on); standing still from the start until `start_s`. Their body is a
/// 0.45 x 0.3 m box (shoulders across the way they walk), 1.75 m tall; the lasers see their legs
/// and feet, which fill the same footprint closely enough at 0.05 m cells.
struct Walker {
  std::vector<Eigen::Vector2d> waypoints;
  double speed_mps = 1.0;
  double pause_s = 0.0;
  double start_s = 0.0;
  double width_m = 0.45, depth_m = 0.3, height_m = 1.75;
};

struct SiteObstaclesOptions {
  std::vector<BoxObstacle> boxes;
  std::vector<Walker> walkers;
  /// Names the first bad entry (sizes in (0, 5] m, speeds in [0.1, 2] m/s, finite points, a
  /// walker with at least one waypoint).
  Status Validate() const;
  bool Empty() const { return boxes.empty() && walkers.empty(); }
};

/// How long a walker waits for the robot before giving way, and how far beyond keep_clear_m
/// from it they then step back (people in a corridor step aside or back within seconds).
inline constexpr double kWalkerPatienceS = 3.0;
inline constexpr double kWalkerGiveWayM = 1.0;
/// Stepping round the robot: how far beyond keep_clear_m to its side they pass it, and how far
/// off their line they go at most.
inline constexpr double kWalkerRoundMarginM = 0.1;
inline constexpr double kWalkerMaxSidestepM = 2.0;

class SiteObstacles {
 public:
  /// Options must be valid.
  explicit SiteObstacles(const SiteObstaclesOptions& options);

  /// Every obstacle's box at time t (the boxes, then one per walker).
  std::vector<BoxObstacle> BoxesAt(double t) const;
  /// A walker's position and heading (x, y, yaw) at time t.
  Eigen::Vector3d WalkerPose(std::size_t walker, double t) const;
  /// True when the map point lies inside an obstacle (at height `z_m`: a box lower than that
  /// does not count) at time t.
  bool Occupied(const Eigen::Vector2d& p, double t, double z_m = 0.0) const;
  /// Distance along the unit direction `dir` from `origin` to the first obstacle at height z_m,
  /// at time t; +infinity when none within max_range_m.
  double RayCast(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, double max_range_m,
                 double t, double z_m) const;
  const SiteObstaclesOptions& Options() const { return options_; }
  /// Where a person may stand (map frame): the floor map's free floor, say.
  using Walkable = std::function<bool(const Eigen::Vector2d&)>;
  /// Advances each walker's clock by dt unless that would bring them closer to `robot` than
  /// keep_clear_m (and closer than they are), and steps them round it (see above) on `walkable`
  /// floor (none given: anywhere): from then on the walkers' positions are those of their
  /// clocks and sidesteps, whatever time is asked for.
  void StepWalkers(double dt, const Eigen::Vector2d& robot, double keep_clear_m,
                   const Walkable& walkable = nullptr);

 private:
  /// Walker i's clock for the asked time t, and how far they stand off their line.
  std::pair<double, Eigen::Vector2d> WalkerClock(std::size_t i, double t) const;
  /// Walker i's position on their own clock, sidestep included (StepWalkers' state; lock held).
  Eigen::Vector2d Position(std::size_t i, double clock) const;
  /// One step of walker i stepping round the robot (lock held); false when they cannot (no
  /// walkable floor to either side within kWalkerMaxSidestepM).
  bool StepRound(std::size_t i, double dt, const Eigen::Vector2d& robot, double keep_clear_m,
                 const Walkable& walkable);
  /// The farthest from `robot` walker i gets walking back the way they came (pauses skipped),
  /// up to where that way would bring them nearer than keep_clear_m or twice the give-way
  /// distance (lock held).
  double FarthestBack(std::size_t i, const Eigen::Vector2d& robot, double keep_clear_m) const;
  /// Walker i starts stepping round the robot, the side not chosen yet (lock held).
  void BeginRound(std::size_t i);
  /// Whether a person may stand at p: walkable floor (none given: any) and in no box.
  bool MayStand(const Eigen::Vector2d& p, const Walkable& walkable) const;
  SiteObstaclesOptions options_;
  mutable std::mutex mutex_;
  std::vector<double> clocks_;                     ///< empty until StepWalkers
  std::vector<double> waited_s_;                   ///< how long each has waited for the robot
  std::vector<char> giving_way_;                   ///< walking back to let the robot pass
  std::vector<int> gave_way_n_;                    ///< times given way in this encounter
  std::vector<char> rounding_;                     ///< stepping round the robot
  std::vector<Eigen::Vector2d> round_away_;        ///< the side they step to (unit; 0: not yet)
  std::vector<char> round_flipped_;                ///< the first side had no room
  std::vector<Eigen::Vector2d> sidestep_m_;        ///< off their line (map frame)
  std::vector<std::vector<double>> cumulative_m_;  ///< per walker: path length to each waypoint
};

/// Walkable floor for SiteObstacles::StepWalkers: a person's body (0.3 m square about p) on free
/// cells of `map` (which must outlive the function).
SiteObstacles::Walkable OnFreeFloor(const nav::OccupancyGrid& map);

/// Ray-box intersection: distance along `dir` (unit) from `origin` to the box's outline, or
/// +infinity; an origin inside the box gives 0.
double RayBoxDistance(const BoxObstacle& box, const Eigen::Vector2d& origin,
                      const Eigen::Vector2d& dir);

/// Appends the box's four sides and its top to `mesh`, placed by `out_T_map`.
void AppendBoxMesh(const BoxObstacle& box, const Eigen::Isometry3d& out_T_map,
                   geometry::TriangleMesh& mesh);

}  // namespace holonav::sim
