#pragma once
// The simulated Pepper's base lasers and sonars: ray casting from each sensor's mount
// (sdk/base_sensors.h) against the world's true obstacles, the floor map's walls (every cell
// that is not free, as the base's collision check) and the site's boxes and people
// (SiteObstacles) at the sensor's height, written into ALMemory as the robot's DCM does.
// Rates, ranges and noise: SimBaseSensorsOptions (numbers and sources in docs/simulation.md).
// What it leaves out: the lasers' blind zones between the three fields, specular surfaces and
// glass (the lasers here see every wall of the map), sonar side lobes and cross-talk.
// Runs from the simulated Pepper's step listener; one thread.

#include <atomic>
#include <functional>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include "common/result.h"
#include "map/occupancy_grid.h"
#include "sdk/base_sensors.h"
#include "sdk/sim/sim_memory.h"
#include "sdk/sim/sim_pepper.h"
#include "sdk/sim/site_obstacles.h"

namespace holonav::sim {

struct SimBaseSensorsOptions {
  std::uint64_t seed = 11;
  double laser_rate_hz = 6.66;    ///< Aldebaran: 6.66 Hz per laser
  double laser_noise_m = 0.02;    ///< range sigma (assumed: the datasheet gives none)
  int rays_per_segment = 3;       ///< a segment reports the nearest of this many rays
  double sonar_rate_hz = 10.0;    ///< assumed (NAO's sonars: 10 Hz)
  double sonar_noise_m = 0.01;    ///< then quantised to the 0.03 m resolution
  double sonar_no_echo_m = 6.45;  ///< written when nothing echoes (the detection range)
  /// Time intervals [t0, t1) during which the lasers and sonars stop updating (their last values
  /// stay in ALMemory, as when the robot's sensor driver stalls).
  std::vector<std::pair<double, double>> stalls;
  Status Validate() const;
};

class SimBaseSensors {
 public:
  /// `map` and `obstacles` (may be null: none) outlive this; options must be valid. Writes the
  /// first frame at once.
  SimBaseSensors(const SimBaseSensorsOptions& options, const sdk::BaseSensorSpec& spec,
                 const nav::OccupancyGrid& map, const SiteObstacles* obstacles, SimPepper& pepper,
                 SimMemory& memory);
  /// Call after every physics step: writes a laser and a sonar frame when theirs is due.
  void OnStep(double now_s);
  /// Frames written so far.
  int LaserFrames() const { return laser_frames_; }
  /// Stops (true) or restarts the updates from now on, as `stalls` does by the clock. Any thread.
  void SetStalled(bool stalled) { stalled_ = stalled; }

  /// The true distance from a point along a unit direction to the first obstacle at height
  /// z_m (walls, boxes, people) at time t; +infinity when none within max_range_m.
  double TrueRange(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, double max_range_m,
                   double t, double z_m) const;

 private:
  void WriteLasers(double now_s);
  void WriteSonars(double now_s);
  bool Stalled(double now_s) const;

  SimBaseSensorsOptions options_;
  sdk::BaseSensorSpec spec_;
  const nav::OccupancyGrid& map_;
  const SiteObstacles* obstacles_;
  SimPepper& pepper_;
  SimMemory& memory_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  double next_laser_s_ = 0.0, next_sonar_s_ = 0.0;
  int laser_frames_ = 0;
  std::atomic<bool> stalled_{false};
};

}  // namespace holonav::sim
