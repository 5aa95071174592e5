#pragma once
// The navigator: the global plan on the floor map's costmap (grid planner: jump points and
// landmarks, nav/planning/), kept up to date with what the robot's sensors see (the live layer,
// nav/costmap/obstacle_layer.h: the base lasers and sonars, the HoloLens mesh near the robot),
// and the local planner that drives it (DWA, nav/dwa/, on the combined costmap), one goal at a
// time. The service decides when to navigate (localization ok, not calibrating) and how fast
// (a stalled sensor slows the robot); the navigator decides how.
//
// Every control cycle the rest of the global path is checked against the costmap; when
// something now stands on it, the path is planned again from the robot, on the planner's own
// thread (nav/planning/background_planner.h: a search takes up to 16 ms on the warehouse, the
// rest of a cycle 1-2 ms), and the plan is taken in the next cycle. A way round that is
// longer is taken once the robot has waited as long as it adds (NavigatorOptions). When no path
// exists (a person in a doorway, a box across a corridor) the robot waits, replanning every
// replan_period_s, for up to blocked_wait_s (the person may step aside; counted from when
// something last moved where the way is closed, up to mover_blocked_wait_s; or, however often
// the way opened meanwhile, until it has got no nearer for no_progress_blocked_s), then the goal
// ends "blocked: ..." with where the way is closed. While it waits it goes on along the path to
// approach_stop_m short of where the way is closed, and it goes on at once when the path is
// free again. When a person stepped up so close that no plan
// can start, the robot backs away from them at 0.1 m/s while the way out is free. DWA keeps the
// base off the lasers' latest returns as well as off the costmap (a localized pose some
// centimetres off moves the map's walls, not what the lasers see).
// Not thread-safe: its owner serialises calls (the service holds its lock around them), except
// CheckGoal, which reads only the static layer (never written after construction). The
// planner's thread only reads the costmap, and UpdateLayer waits for its search before it
// writes the costmap.

#include <Eigen/Geometry>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/result.h"
#include "costmap/costmap.h"
#include "costmap/obstacle_layer.h"
#include "costmap/obstacle_tracks.h"
#include "dwa/dwa_controller.h"
#include "geometry/triangle_mesh.h"
#include "map/occupancy_grid.h"
#include "planning/background_planner.h"
#include "sdk/base_sensors.h"

namespace holonav::service {

struct NavigatorOptions {
  nav::ObstacleLayerOptions obstacles;
  /// Movers followed into the lasers' gaps (nav/costmap/obstacle_tracks.h); false: not.
  bool follow_movers = true;
  nav::ObstacleTrackOptions tracks;
  /// Returns this close to the map's walls are not followed: with the pose some cm off, the
  /// wall's own returns fall off the map's wall, and their blob slides along it as the robot
  /// drives (a mover at its speed). A person's side facing the robot is farther out.
  double track_wall_margin_m = 0.3;
  /// A goal whose way stays closed this long with no way round ends "blocked" (a person may
  /// step aside first), counted from when something was last seen moving within
  /// mover_near_m of where the way is closed: people walking about a doorway are no blockage, a
  /// box is. Up to mover_blocked_wait_s in all. (In the demo three people who crossed the way
  /// at one place kept stepping up to the robot and back for 20 s, and the goal ended
  /// "blocked" while they milled.)
  double blocked_wait_s = 20.0;
  double mover_blocked_wait_s = 60.0;
  /// With no way round, a goal ends "blocked" too when its way has stayed closed this long on
  /// the way round's clock (closed_since_: the moments it opened and the replans counted in,
  /// until the robot has got kProgressM nearer with the way open): each moment it opens (a
  /// person stepping out of the way for a laser frame and back) restarts the waits above,
  /// which then never end. Twice mover_blocked_wait_s.
  double no_progress_blocked_s = 120.0;
  double mover_near_m = 1.5;
  double replan_period_s = 1.0;  ///< while waiting, plan again this often
  // A way round that is longer than the rest of the closed path is taken only once the robot
  // has waited as long as it would add (its extra length at DWA's max_speed; a way round no
  // longer is taken at once). That is the ski-rental rule: whenever the way opens (a person
  // crossing a corridor is gone in seconds, a crowd in a minute, a cabinet never), the robot
  // arrives at most twice as late as the better of waiting and going round would have had it.
  // (Before, a way round up to 1.5x + 5 m longer was taken at once and a longer one after 8 s:
  // the robot circled a block among people who would have stepped aside, and went 70 m round
  // the building for three people who stood in a corridor for 20 s.)
  /// While the way is closed ahead, the robot goes on along the path and stops this far (path
  /// length) before the first point where its centre would be within the inscribed radius of
  /// the obstacle: with a 0.5 m person and the 0.10 m mark padding, about 1 m from the person's
  /// centre, outside the 0.8 m a person keeps from the robot. Waiting near the obstacle rather
  /// than where it was first seen (up to the lasers' 3 m) makes the wait end sooner: the robot
  /// goes on as soon as the path is free again, braking at DWA's linear_accel towards this point.
  double approach_stop_m = 0.3;
  /// A frame seen new at a read was taken since the previous read (one control period, 0.1 s):
  /// placed at the pose this long before the read (the mean age), from the base's velocity.
  double sensor_latency_s = 0.05;
  /// ALMemory gives no stamp: a frame's age is known to +-sensor_latency_s, which while the base
  /// turns at w moves a return at range r by up to w * latency * r. Returns are used only out
  /// to where that stays under turn_tolerance_m (1 m at 1 rad/s; all of them below 0.33 rad/s);
  /// beyond, the ray only clears up to there. (Leaving turning frames out instead left the
  /// robot blind while it turned, and it met a person who had stepped in meanwhile.)
  double turn_tolerance_m = 0.05;
  /// DWA keeps the base off the lasers' latest returns and off the earlier ones the layer took
  /// for the map's walls while no laser sees where they are (this frame's returns speak for
  /// what is in view): the three lasers' 60 deg fields leave gaps (30-70 deg to either side, and
  /// behind), and a wall corner or a lone post the robot turned into a gap stays checked where
  /// the lasers saw it (not where the map has it: the pose may be some cm off), for at most this
  /// long and while DWA can reach it. Returns off what the map lacks are left out: the layer
  /// tracks those, and a person's trail would close the way behind them. (Before, every
  /// frame's returns were kept 2 s: a robot that stood 3 s looking beside an inner corner, then
  /// drove past it, had only the corner's returns its lasers took edge-on, a few cm beyond the
  /// vertex, and touched it. 20 s: the pose's error changes slowly, by a few cm. The cost: in
  /// a gap that the map's walls, placed by a pose 0.10 m off, and the remembered returns leave
  /// DWA too narrow, the robot stands until it forgets them; at 2 s it had forgotten them.)
  double wall_return_memory_s = 20.0;
  /// What the lasers have not seen for blind_after_s within blind_reach_m of a live mark (where
  /// a person or box was last seen), in sight of the robot on the floor map, DWA keeps off as it
  /// does off a return: a person can step there unseen in the lasers' gaps (30-70 deg to either
  /// side, and behind). In demo runs a person seen ahead stood in the gap on the inside of a
  /// bend as the robot came round it, 0.35 m from where the front laser had last seen them,
  /// and the robot turned into them. 0.5 m: a step; 1.0 s: longer than the 0.5-0.8 s a cell
  /// beside the robot's way spends in a gap at 0.35 m/s (so that driving past what was seen
  /// stays free), shorter than a person takes for a step. 0: off.
  double blind_reach_m = 0.5;
  double blind_after_s = 1.0;
  /// The same for what the base would sweep along the path ahead within one roll-out (farther
  /// than twice its radius): a person can stand there unseen, having walked into the lasers'
  /// gap while still beyond their 3 m (in the demo one stood by a door's jamb on the way round
  /// it, was never seen, and the robot drove into them at 0.35 m/s). false: off.
  bool unseen_path = true;
  /// When DWA stands and would move without the unseen places (these cells, and the phantoms
  /// of movers followed into the gaps), the base turns on the spot towards the nearest (at up to
  /// DWA's max_wz) until a laser has seen them: at most look_s, after which what it still cannot
  /// see counts as seen for the layer's decay_s (a look brings the gap's 40 deg into the front
  /// laser's field in about a second).
  double look_s = 3.0;
  /// DWA choosing, for this long, a motion too slow to go anywhere (under half of what one
  /// control period's acceleration adds) with nothing unseen to look at closes the way at the
  /// robot, as DWA finding no motion does: the robot then waits, gives way, goes round or ends
  /// "blocked". (In a demo run it crept at under 1.5 cm/s for 46 s beside a person standing
  /// 0.7 m away, the path clear on the costmap, and none of those waits ran.) 2 s: more than
  /// a start from rest or the last centimetres to a goal spend that slow.
  double standing_closes_after_s = 2.0;
  /// A return at a laser field's edge segment may be the side of something that goes on into
  /// the gap beside the field: DWA keeps off this much of it beyond the edge too (a person is
  /// 0.45 m wide; in the demo one seen only at the field's edge was hit with the part the lasers
  /// did not see). 0: not.
  double edge_extension_m = 0.45;
  /// After standing this long at a way that something the map lacks closes (a moment the way
  /// opens does not count as going on: only getting 0.5 m nearer the goal does), the robot backs
  /// off until the nearest such thing is give_way_m away, or it has backed give_way_m (then
  /// waits there): a person facing the robot in a corridor may be waiting for it to make room
  /// (in the demo two people and the robot stood 0.6-0.8 m apart for good). 3 s: the patience
  /// the simulated people have (an assumption there too); 1.2 m: room to pass. The travel bound
  /// keeps a robot that is followed from being herded back (in one demo run people who crossed
  /// the way at one place kept walking towards where it backed: 30 s of giving way). 0: never.
  double give_way_after_s = 3.0;
  double give_way_m = 1.2;
  /// It gives way at one place (within mover_near_m of where the way was closed) once in this
  /// long: the next time there, it is the other's turn. (In the demo a person who stops in
  /// the middle of a crossing and the robot gave way to each other at once, came back, and did
  /// it again, three times in 45 s.)
  double give_way_again_after_s = 60.0;
  /// Except when the robot has stood there this long since it came back: the other had their
  /// turn and did not take it (a person pinned between the robot and what stands behind them
  /// cannot step back; in a demo run the robot stood 24 s 0.3 m from one, till the minute was
  /// over). Three times the simulated people's 3 s patience.
  double give_way_turn_s = 9.0;
  /// A sonar echo marks only when it is this close and nearer than the floor map explains by
  /// sonar_explained_m (the nearest wall in the cone), and no laser return of the same frame
  /// explains it: a 60 deg cone cannot say where in the cone the echo came from, and a wall at
  /// 30 deg would otherwise block the corridor ahead.
  double sonar_mark_range_m = 1.0;
  double sonar_explained_m = 0.2;
  /// The HoloLens mesh marks what it has between these heights above the floor (Pepper is
  /// 1.21 m tall) within surface_radius_m of the robot; 0 (the default): the mesh is not a
  /// source. Off by default because the simulated site cannot test it honestly yet: its mesh has
  /// furniture and people (sim::SiteChanges) that are not in its lasers or its collision check,
  /// so the mesh would block routes with things the robot could drive through (3.0 m is the
  /// radius the unit tests use; docs/benchmarks.md).
  double surface_min_height_m = 0.05;
  double surface_max_height_m = 1.25;
  double surface_radius_m = 0.0;
  Status Validate() const;
};

class Navigator {
 public:
  /// `map` outlives the navigator; options must be valid.
  Navigator(const nav::OccupancyGrid& map, const nav::CostmapOptions& costmap,
            const nav::DwaOptions& dwa, const NavigatorOptions& options = {});

  const nav::Costmap& CostmapInUse() const { return *costmap_; }
  /// Is (x, y) (map metres) a goal the robot can stand on, on the floor map (a person standing
  /// there now does not make it invalid: the robot waits)? The reason when not.
  Status CheckGoal(double x, double y) const;

  /// Plans from `start` (map x, y) to `goal` (x, y, final yaw) on the combined costmap and hands
  /// the path to a fresh local planner. When only the live layer can be what closes the way,
  /// the goal is taken without a path (plan not found, its reason) and Step waits as for a way
  /// that closed. Error: the planner's reason (the floor map has no way).
  Result<nav::Plan> Start(const Eigen::Vector2d& start, const Eigen::Vector3d& goal);

  // --- the live layer ---
  /// One frame of the base sensors (foot frame) taken with the robot at `map_pose_at_read`
  /// (x, y, yaw) moving at `velocity` (robot frame), read at `now_s`.
  void AddBaseScan(const sdk::BaseScan& scan, const Eigen::Vector3d& map_pose_at_read,
                   const Eigen::Vector3d& velocity, double now_s);
  /// A spatial mesh update (HoloLens world frame) placed by `map_T_world`, the floor plane
  /// (world frame, unit normal up: n.p + d = 0) giving heights, the robot at `robot_in_map`.
  void AddMesh(const geometry::TriangleMesh& mesh_in_world, const Eigen::Isometry3d& map_T_world,
               const Eigen::Vector4d& floor_plane_in_world, const Eigen::Vector2d& robot_in_map,
               double now_s);
  /// Decays and applies the layer's changes to the costmap (at most once per control cycle).
  /// Returns the cells re-costed.
  std::size_t UpdateLayer(double now_s);
  /// The live layer's marked cells' centres (map frame).
  std::vector<Eigen::Vector2d> ObstacleCells() const;
  /// The laser returns of the last scan (map frame), for the page.
  const std::vector<Eigen::Vector2d>& LastReturns() const { return last_returns_; }
  /// The returns near the map's walls DWA keeps off besides the last scan's
  /// (NavigatorOptions::wall_return_memory_s), map frame.
  std::vector<Eigen::Vector2d> RememberedWallReturns() const;

  /// What one control cycle decided.
  struct Cycle {
    enum class Kind {
      kMove,         ///< send `command`
      kWait,         ///< stop this cycle (DWA stopped, a new plan starts next cycle, or the way
                     ///< is closed and the robot waits: `reason` says why)
      kGoalReached,  ///< within tolerance: done
      kBlocked,      ///< no path for blocked_wait_s: done, `reason` says why and where
    } kind = Kind::kWait;
    nav::DwaCommand command;
    std::string reason;
    /// The way is closed and the robot waits for it (reason says why and where), whether it
    /// stands still (kWait) or moves meanwhile (kMove: towards the obstacle, or backing away).
    bool waiting = false;
    bool replanned = false;  ///< Path() changed this cycle
  };
  /// One control cycle at `pose` (map x, y, yaw) with the base's `velocity` (vx, vy, wz, robot
  /// frame) at `now_s`; the command's speed at most `max_speed_mps` (its direction and
  /// curvature kept).
  Cycle Step(const Eigen::Vector3d& pose, const Eigen::Vector3d& velocity, double now_s,
             double max_speed_mps);

  /// The global path in use (map frame).
  const std::vector<Eigen::Vector2d>& Path() const { return path_; }
  /// Plans made for Step (replans), and the time the last one took (s, on the planner's thread).
  int Replans() const { return replans_; }
  double LastPlanSeconds() const { return last_plan_s_; }
  /// Waits for a replan in flight to finish (UpdateLayer does so before it writes the costmap);
  /// the seconds waited. Replans run on a thread of their own (nav/planning/
  /// background_planner.h): Step asks for one and takes its plan in the next cycle, 0.1 s
  /// later, so that no control cycle waits for a search.
  double FinishPlanning() { return planner_->Finish(); }

 private:
  /// The velocity (robot frame, 0.1 m/s) away from `from` (map frame: the nearest live
  /// obstacle cell's centre; straight away, else turned by up to 90 deg) when such a way out is
  /// open (BackingStepOpen); nullopt otherwise.
  std::optional<Eigen::Vector2d> BackAway(const Eigen::Vector3d& pose,
                                          const Eigen::Vector2d& from) const;
  static constexpr double kBackAwayReachM = 0.6;  ///< a start hemmed in: live cells this near
  /// The centre of the live cell nearest `robot` (map frame) within reach_m; none when none.
  std::optional<Eigen::Vector2d> NearestLiveCell(const Eigen::Vector2d& robot,
                                                 double reach_m) const;
  /// Is the way from `robot` along the unit `direction` (map frame) open for a backing step:
  /// every point 0.05-0.2 m out keeps DWA's footprint and clearance from every obstacle cell's
  /// square (the walls', the person's), or, while it is nearer than that, no nearer than the
  /// point before, and keeps the robot's centre out of the map's inscribed cells (where a plan
  /// cannot start) unless it stands in them already (DWA may take it 0.3 m from a wall; then
  /// the clearance rule lets it out, not deeper in)?
  bool BackingStepOpen(const Eigen::Vector2d& robot, const Eigen::Vector2d& direction) const;
  /// The robot-frame velocity (0.1 m/s) of backing off from what the live layer has within
  /// reach_m (giving way, or a start hemmed in): back along the trail (the way the robot came,
  /// which was free as it passed and leads out of whatever crossing it drove into; backing
  /// straight away from the nearest mark can take it along a crossing person's way, who then
  /// follows it), else BackAway's. Nullopt when no live cell is within reach (it has made room)
  /// or when no way back is open. Consumes the trail points it reaches.
  std::optional<Eigen::Vector2d> BackOff(const Eigen::Vector3d& pose, double reach_m);
  /// Adds the robot's position to the trail once it is kTrailStepM from the last point, and
  /// keeps the newest kTrailLengthM of it.
  void RecordTrail(const Eigen::Vector2d& robot);
  static constexpr double kTrailStepM = 0.1;
  static constexpr double kTrailLengthM = 3.0;  ///< give_way_m at its largest (Validate)
  /// The robot's nearest point on the path: segment i (from path_[i] to path_[i + 1]) at
  /// fraction t, and its distance from the robot. The path has at least two points.
  struct OnPath {
    std::size_t segment = 0;
    double t = 0.0;
    double distance = INFINITY;
  };
  OnPath Project(const Eigen::Vector2d& robot) const;
  /// The length of the path from the robot's nearest point on it to its end, plus the distance
  /// to that point (infinite without a path).
  double RemainingLength(const Eigen::Vector2d& robot) const;
  /// The rest of the path against the costmap, from the robot's projection on it.
  struct PathCheck {
    /// The first point the costmap blocks beyond the robot's inscribed radius (nearer, a person
    /// beside the robot inflates its own cell: DWA's to judge); none when the way is open.
    std::optional<Eigen::Vector2d> closed_at;
    /// How far along the path (m) it is free from the robot on, the robot's own cell included
    /// (0 when the robot stands in an inscribed cell).
    double free_m = 0.0;
  };
  PathCheck CheckPath(const Eigen::Vector2d& robot) const;
  /// The command capped at `max_speed_mps` (direction and curvature kept).
  static nav::DwaCommand Capped(nav::DwaCommand command, double max_speed_mps);
  /// Asks the planner's thread for a plan from `from` to the goal (taken in the next Step), and
  /// the next one replan_period_s after `now_s`.
  void RequestPlan(const Eigen::Vector2d& from, double now_s);
  /// Does the floor map explain a sonar echo at `range` from `origin` along `yaw`?
  bool MapExplainsEcho(const Eigen::Vector2d& origin, double yaw, double range) const;
  /// Does a laser return of the same frame, in the sonar's cone, explain the echo (within
  /// sonar_explained_m of its range)? Then it is what the lasers already mark, where they say.
  bool LasersExplainEcho(const Eigen::Vector2d& origin, double yaw, double range) const;

  const nav::OccupancyGrid& map_;
  nav::DwaOptions dwa_options_;
  NavigatorOptions options_;
  sdk::BaseSensorSpec sensor_spec_;
  std::unique_ptr<nav::Costmap> costmap_;
  std::unique_ptr<nav::ObstacleLayer> layer_;
  std::unique_ptr<nav::BackgroundPlanner> planner_;
  std::unique_ptr<nav::DwaController> dwa_;
  Eigen::Vector3d goal_ = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector2d> path_;
  std::vector<Eigen::Vector2d> last_returns_;
  /// Beyond the returns at a laser field's edge (off what the map has), edge_extension_m on
  /// into the gap: what DWA keeps off as well.
  std::vector<Eigen::Vector2d> edge_points_;
  /// Returns near the map's walls (map frame) DWA keeps off (wall_return_memory_s), one per
  /// kWallReturnSpacingM, the newest kept.
  struct WallReturn {
    Eigen::Vector2d at;
    double seen_s;
  };
  std::vector<WallReturn> wall_returns_;
  /// Forgets the remembered walls' returns that a laser of this frame (`rays`, map frame)
  /// sees (it reached where they are), that are older than wall_return_memory_s or that DWA
  /// cannot reach from `robot`; adds this frame's `near_walls`.
  void KeepWallReturns(const std::vector<nav::ObstacleRay>& rays,
                       const std::vector<Eigen::Vector2d>& near_walls, const Eigen::Vector2d& robot,
                       double now_s);
  /// A laser that stops this much short of a remembered return did not see it (something
  /// nearer): 3.5 sigma of the difference of two readings with the lasers' 2 cm noise.
  static constexpr double kWallOccludedM = 0.1;
  static constexpr double kWallReturnSpacingM = 0.02;
  /// How far from the robot's centre DWA's footprint can reach in one roll-out (m).
  double RollOutReachM() const;
  /// The cells near live marks the lasers have not seen lately (blind_*) that DWA could reach
  /// in one roll-out from the robot at `robot` (map frame) at `now_s`, in its sight on the map.
  std::vector<nav::Cell> BlindCells(const Eigen::Vector2d& robot, double now_s) const;
  std::vector<nav::Cell> blind_cells_;
  /// BlindCells' stamps (which lattice cells a call took), one per cell of the map.
  mutable std::vector<std::uint32_t> blind_stamp_;
  mutable std::uint32_t blind_call_ = 0;
  /// A turn on the spot towards the nearest unseen point (NavigatorOptions::look_s); none when
  /// there is none, when they are not what holds DWA, or when the look is over (its cells then
  /// count as seen and the tracks are dropped).
  std::optional<nav::DwaCommand> Look(const Eigen::Vector3d& pose, const Eigen::Vector3d& velocity,
                                      double now_s);
  /// DWA found no motion, or one slower than half of what a control period can add (it stands).
  bool Stands(const nav::DwaCommand& command) const;
  std::optional<double> looking_since_;
  /// Since when DWA's commands have been too slow to go anywhere (Stands) with nothing to look
  /// at (NavigatorOptions::standing_closes_after_s).
  std::optional<double> standing_since_;
  /// Movers followed into the lasers' gaps (nav/costmap/obstacle_tracks.h).
  std::unique_ptr<nav::ObstacleTracks> tracks_;
  std::vector<Eigen::Vector2d> last_laser_ends_;  ///< the last laser frame (foot frame)
  double last_scan_s_ = 0.0;                      ///< when the last base scan was taken
  /// Is `p` in sight of `from` on the floor map (no static obstacle between)?
  bool InSight(const Eigen::Vector2d& from, const Eigen::Vector2d& p) const;
  /// Would a laser see map point `p` with the robot at `pose` (a field, its range, in sight)?
  bool InLasersView(const Eigen::Vector3d& pose, const Eigen::Vector2d& p) const;
  /// Where something may be that no laser sees now: the unseen tracks' phantoms, the blind
  /// cells.
  std::vector<Eigen::Vector2d> UnseenPoints(double now_s) const;
  /// What the lasers see now: last_returns_, wall_returns_, the followed obstacles' bodies.
  std::vector<Eigen::Vector2d> SeenPoints(double now_s) const;
  /// What DWA keeps off: SeenPoints and UnseenPoints.
  std::vector<Eigen::Vector2d> SensedPoints(double now_s) const;
  /// Where the robot has driven, newest last (map frame), not while it gives way.
  std::deque<Eigen::Vector2d> trail_;
  std::optional<double> waiting_since_;     ///< the way has been closed since
  double mover_near_closed_s_ = -INFINITY;  ///< when a mover was last seen near closed_at_
  /// The wait (its waiting_since_) in which the robot gave way: it does not go on towards the
  /// obstacle again until the way opens.
  std::optional<double> gave_way_in_wait_;
  Eigen::Vector2d gave_way_from_ = Eigen::Vector2d::Zero();  ///< where that give-way began
  Eigen::Vector2d gave_way_for_ = Eigen::Vector2d::Zero();   ///< its closed_at_
  double gave_way_s_ = -INFINITY;                            ///< when it began
  /// The ski-rental clock: since the way closed, kept through moments it opens and through
  /// replans until the robot, with the way open, has got kProgressM nearer the goal (along the
  /// path it has then) than it was while it was closed. Also no_progress_blocked_s's.
  std::optional<double> closed_since_;
  double remaining_when_closed_ = INFINITY;  ///< RemainingLength at the last closed cycle
  static constexpr double kProgressM = 1.0;
  /// The give-way clock: since the way closed and the robot has not got kStallProgressM nearer
  /// the goal than it was then (the way open or closed: a moment the way opens does not restart
  /// it; a new path only moves where it is measured from). Restarted by each give-way step (the
  /// other's turn counts from when the robot stops backing). kStallProgressM: less than the
  /// give-way's 1.2 m (coming back after it is going on), more than the centimetres the robot
  /// creeps in a moment's opening.
  std::optional<double> stalled_since_;
  double remaining_when_stalled_ = INFINITY;  ///< RemainingLength when stalled_since_ was set
  static constexpr double kStallProgressM = 0.5;
  double next_replan_s_ = 0.0;
  Eigen::Vector2d closed_at_ = Eigen::Vector2d::Zero();  ///< where the way was closed
  std::string wait_reason_;  ///< why it waits, when more is known than where (a long detour)
  int replans_ = 0;
  double last_plan_s_ = 0.0;
};

}  // namespace holonav::service
