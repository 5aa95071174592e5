#include "planning/background_planner.h"

#include <chrono>
#include <exception>
#include <string>

namespace holonav::nav {

BackgroundPlanner::BackgroundPlanner(const Costmap& costmap, const GridPlannerOptions& options)
    : planner_(costmap, options), worker_([this] { Work(); }) {}

BackgroundPlanner::~BackgroundPlanner() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;  // a request not begun is not run; a search that runs finishes
  }
  wake_.notify_one();
  worker_.join();
}

void BackgroundPlanner::Work() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || requested_; });
    if (stop_) return;
    requested_ = false;
    running_ = true;
    const Eigen::Vector2d start = start_, goal = goal_;
    lock.unlock();
    Plan plan;
    try {
      plan = planner_.PlanPath(start, goal);
    } catch (const std::exception& e) {  // out of memory: a plan not found, with the reason
      plan = Plan{};
      plan.reason = std::string("the planner failed: ") + e.what();
    }
    lock.lock();
    result_ = std::move(plan);
    running_ = false;
    done_.notify_all();
  }
}

void BackgroundPlanner::Request(const Eigen::Vector2d& start, const Eigen::Vector2d& goal) {
  Drop();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    start_ = start;
    goal_ = goal;
    requested_ = true;
  }
  pending_ = true;
  wake_.notify_one();
}

double BackgroundPlanner::Finish() {
  const auto begin = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mutex_);
  if (!requested_ && !running_) return 0.0;
  done_.wait(lock, [this] { return !requested_ && !running_; });
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
}

std::optional<Plan> BackgroundPlanner::Take() {
  if (!pending_) return std::nullopt;
  Finish();
  pending_ = false;
  std::lock_guard<std::mutex> lock(mutex_);
  return std::move(result_);
}

void BackgroundPlanner::Drop() {
  Finish();
  pending_ = false;
}

Plan BackgroundPlanner::PlanNow(const Eigen::Vector2d& start, const Eigen::Vector2d& goal) {
  Drop();  // the worker is idle now and stays so: only this thread requests
  return planner_.PlanPath(start, goal);
}

}  // namespace holonav::nav
