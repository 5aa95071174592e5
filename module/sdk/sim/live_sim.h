#pragma once
// A simulated site that runs on its own: a thread steps the world in real time (robot time
// follows the wall clock; when the host stalls by more than 10 ms, robot time slows down
// rather than racing to catch up), and the SDK faces below may be called from any thread, as a
// real robot's NAOqi services are. A blocking call (angleInterpolation, moveTo, ...) waits for
// the stepping thread while other calls go on (getAngles during a nod, stopMove during a
// moveTo). This is what the fake NAOqi serves over libqi (sdk/naoqi/fake_naoqi.h).
//   threads: the stepping thread (world listeners, the device sink, run on it); callers' own.

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include "sdk/memory.h"
#include "sdk/motion.h"
#include "sdk/sim/sim_site.h"
#include "sdk/tablet.h"

namespace holonav::sim {

class LiveSim {
 public:
  /// Starts stepping `site` (which must not pace itself: real_time false, time_scale 0).
  explicit LiveSim(std::unique_ptr<SimSite> site);
  /// Stops the thread; blocking calls still waiting return as after stopMove.
  ~LiveSim();

  sdk::Motion& Motion();
  sdk::Memory& Memory() { return site_->World().memory; }  ///< SimMemory is thread-safe itself
  sdk::Tablet& Tablet();
  /// Runs `f(site)` with the world held still (ground truth, the device sink, the mesh).
  template <class F>
  auto WithSite(F&& f) {
    std::lock_guard<std::mutex> lock(mutex_);
    return f(*site_);
  }
  /// Called (without the lock, on the caller's thread) with each URL the tablet is asked to show.
  void OnShowWebview(std::function<void(const std::string&)> callback);
  /// Robot seconds now (any thread).
  double Now() const { return now_; }

 private:
  class LockedMotion;
  class LockedTablet;
  void Loop();

  std::unique_ptr<SimSite> site_;
  std::mutex mutex_;                     // held while the world steps and while a face calls in
  std::condition_variable_any stepped_;  // notified after every step (blocking calls wait on it)
  std::unique_ptr<LockedMotion> motion_;
  std::unique_ptr<LockedTablet> tablet_;
  std::atomic<bool> stop_{false};
  std::atomic<double> now_{0.0};
  std::thread thread_;
};

}  // namespace holonav::sim
