#pragma once
// A grid planner's searches on a thread of their own, one at a time, so that a control cycle
// does not wait for them (Nav2 runs its planner server apart from its controller for the same
// reason). A replan takes up to 4 ms on willow and 16 ms on the warehouse (docs/benchmarks.md);
// the rest of a control cycle 1-2 ms. Request starts a search; Take, in a later cycle, returns its
// plan, waiting for it only if it still runs (at 10 Hz it has the cycle's 100 ms, on another core).
//
// Contract: the costmap the planner reads is not written from Request until the search has
// finished (Finish or Take): its owner calls Finish before it writes the costmap. Reads of the
// costmap meanwhile (DWA, path checks) are safe. Request, Take, Finish, Drop and PlanNow are
// called from one thread (or serialised by the caller); the worker touches the planner only
// while a search runs.

#include <Eigen/Core>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>

#include "planning/grid_planner.h"
#include "planning/plan.h"

namespace holonav::nav {

class BackgroundPlanner {
 public:
  /// Starts the worker thread. `costmap` outlives this object (see the contract above).
  explicit BackgroundPlanner(const Costmap& costmap, const GridPlannerOptions& options = {});
  /// Waits for a search in flight, then stops the thread.
  ~BackgroundPlanner();
  BackgroundPlanner(const BackgroundPlanner&) = delete;
  BackgroundPlanner& operator=(const BackgroundPlanner&) = delete;

  /// Starts a search from `start` to `goal` (map metres) on the worker. A search requested and
  /// not taken is dropped first (after waiting for it).
  void Request(const Eigen::Vector2d& start, const Eigen::Vector2d& goal);
  /// A search was requested and its plan not yet taken (it may have finished).
  bool Pending() const { return pending_; }
  /// Waits until no search runs: the costmap may be written after. Returns the seconds spent
  /// waiting (0 when none ran).
  double Finish();
  /// The plan of the search requested (waiting for it if it runs); nullopt when none is
  /// pending. Its plan_ms is the search's own time on the worker.
  std::optional<Plan> Take();
  /// Forgets a pending search (waits for it if it runs).
  void Drop();
  /// A search on the caller's thread (a pending one is dropped first).
  Plan PlanNow(const Eigen::Vector2d& start, const Eigen::Vector2d& goal);

 private:
  void Work();

  GridPlanner planner_;
  bool pending_ = false;  ///< the caller's: requested, not taken
  std::mutex mutex_;
  std::condition_variable wake_;  ///< a request, or stop
  std::condition_variable done_;  ///< a search finished
  // Guarded by mutex_:
  bool requested_ = false;  ///< a request the worker has not begun
  bool running_ = false;    ///< the worker searches
  bool stop_ = false;
  Eigen::Vector2d start_ = Eigen::Vector2d::Zero(), goal_ = Eigen::Vector2d::Zero();
  Plan result_;
  std::thread worker_;  ///< last: started once the rest is built
};

}  // namespace holonav::nav
