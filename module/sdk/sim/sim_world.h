#pragma once
// One simulated world: Pepper (motion, memory, tablet) with a HoloLens on its head, on one
// simulated clock. The device's measurements are delivered into a behavior::DeviceFeed as
// the robot would receive them. This is what tests, tools and `holonav --sim` run on.

#include <memory>

#include "behavior/device_feed.h"
#include "sdk/sim/sim_hololens.h"
#include "sdk/sim/sim_memory.h"
#include "sdk/sim/sim_pepper.h"
#include "sdk/sim/sim_tablet.h"
#include "sdk/sim/spatial_mesh.h"

namespace holonav::sim {

struct SimWorldOptions {
  SimPepperOptions pepper;
  SimHoloLensOptions hololens;
  /// The site's mesh: changed since its map was drawn (ChangedSite(), docs/simulation.md).
  SpatialMeshOptions mesh = [] {
    SpatialMeshOptions m;
    m.changes = ChangedSite();
    return m;
  }();
  /// Derives every component's seed from one: pepper = seed, hololens = seed + 1000003,
  /// mesh = seed + 2000003.
  void SetSeed(std::uint64_t seed);
  Status Validate() const;
};

/// The simulated clock as behaviors see it: Sleep() steps the world.
class SimClock : public behavior::RobotClock {
 public:
  explicit SimClock(SimPepper& robot) : robot_(robot) {}
  double Now() override { return robot_.Now(); }
  void Sleep(double seconds) override { robot_.Advance(seconds); }

 private:
  SimPepper& robot_;
};

class SimWorld {
 public:
  /// Options must be valid.
  explicit SimWorld(const SimWorldOptions& options);

  SimMemory memory;
  SimTablet tablet;
  SimPepper pepper;
  SimHoloLens hololens;
  SimClock clock;
  behavior::DeviceFeed feed;

 private:
  SimWorldOptions options_;
};

}  // namespace holonav::sim
