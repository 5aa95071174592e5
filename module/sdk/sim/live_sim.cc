#include "sdk/sim/live_sim.h"

#include <chrono>

namespace holonav::sim {

namespace {
/// How far (wall seconds) the world may fall behind the wall clock before robot time slows.
constexpr double kMaxLagS = 0.01;

double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

/// sdk::Motion over the shared SimPepper: every call holds the world still.
class LiveSim::LockedMotion : public sdk::Motion {
 public:
  LockedMotion(SimPepper& pepper, std::mutex& mutex) : pepper_(pepper), mutex_(mutex) {}

 private:
  template <class F>
  auto Locked(F&& f) {
    std::lock_guard<std::mutex> lock(mutex_);
    return f();
  }

 public:
  void wakeUp() override {
    Locked([&] { pepper_.wakeUp(); });
  }
  void rest() override {
    Locked([&] { pepper_.rest(); });
  }
  bool robotIsWakeUp() override {
    return Locked([&] { return pepper_.robotIsWakeUp(); });
  }
  void setStiffnesses(const std::vector<std::string>& names,
                      const std::vector<double>& stiffnesses) override {
    Locked([&] { pepper_.setStiffnesses(names, stiffnesses); });
  }
  void setAngles(const std::vector<std::string>& names, const std::vector<double>& angles,
                 double fraction_max_speed) override {
    Locked([&] { pepper_.setAngles(names, angles, fraction_max_speed); });
  }
  // The blocking calls: SimPepper waits for the stepping thread (SetStepWaiter), which
  // releases the lock meanwhile.
  void angleInterpolation(const std::vector<std::string>& names,
                          const std::vector<std::vector<double>>& angles,
                          const std::vector<std::vector<double>>& times,
                          bool is_absolute) override {
    Locked([&] { pepper_.angleInterpolation(names, angles, times, is_absolute); });
  }
  void angleInterpolationWithSpeed(const std::vector<std::string>& names,
                                   const std::vector<double>& target_angles,
                                   double max_speed_fraction) override {
    Locked([&] { pepper_.angleInterpolationWithSpeed(names, target_angles, max_speed_fraction); });
  }
  std::vector<double> getAngles(const std::vector<std::string>& names, bool use_sensors) override {
    return Locked([&] { return pepper_.getAngles(names, use_sensors); });
  }
  void killTasksUsingResources(const std::vector<std::string>& names) override {
    Locked([&] { pepper_.killTasksUsingResources(names); });
  }
  void move(double vx, double vy, double wz) override {
    Locked([&] { pepper_.move(vx, vy, wz); });
  }
  bool moveTo(double x, double y, double theta) override {
    return Locked([&] { return pepper_.moveTo(x, y, theta); });
  }
  void stopMove() override {
    Locked([&] { pepper_.stopMove(); });
  }
  bool moveIsActive() override {
    return Locked([&] { return pepper_.moveIsActive(); });
  }
  std::vector<double> getRobotPosition(bool use_sensors) override {
    return Locked([&] { return pepper_.getRobotPosition(use_sensors); });
  }
  std::vector<double> getRobotVelocity() override {
    return Locked([&] { return pepper_.getRobotVelocity(); });
  }
  std::vector<double> getTransform(const std::string& name, sdk::Space space,
                                   bool use_sensors) override {
    return Locked([&] { return pepper_.getTransform(name, space, use_sensors); });
  }

 private:
  SimPepper& pepper_;
  std::mutex& mutex_;
};

class LiveSim::LockedTablet : public sdk::Tablet {
 public:
  LockedTablet(SimTablet& tablet, std::mutex& mutex) : tablet_(tablet), mutex_(mutex) {}
  bool showWebview(const std::string& url) override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      tablet_.showWebview(url);
    }
    std::function<void(const std::string&)> callback;
    {
      std::lock_guard<std::mutex> lock(callback_mutex_);
      callback = on_show_;
    }
    if (callback) callback(url);
    return true;
  }
  bool hideWebview() override {
    std::lock_guard<std::mutex> lock(mutex_);
    return tablet_.hideWebview();
  }
  std::string robotIp() override {
    std::lock_guard<std::mutex> lock(mutex_);
    return tablet_.robotIp();
  }
  void SetOnShow(std::function<void(const std::string&)> callback) {
    std::lock_guard<std::mutex> lock(callback_mutex_);
    on_show_ = std::move(callback);
  }

 private:
  SimTablet& tablet_;
  std::mutex& mutex_;
  std::mutex callback_mutex_;
  std::function<void(const std::string&)> on_show_;
};

LiveSim::LiveSim(std::unique_ptr<SimSite> site) : site_(std::move(site)) {
  SimPepper& pepper = site_->World().pepper;
  motion_ = std::make_unique<LockedMotion>(pepper, mutex_);
  tablet_ = std::make_unique<LockedTablet>(site_->World().tablet, mutex_);
  // A blocking call holds mutex_ (LockedMotion); waiting releases it for the stepping thread.
  pepper.SetStepWaiter([this] {
    const double before = now_;
    stepped_.wait(mutex_, [&] { return now_ != before || stop_; });
  });
  pepper.SetInterruptCheck([this] { return stop_.load(); });
  now_ = pepper.Now();
  thread_ = std::thread([this] { Loop(); });
}

LiveSim::~LiveSim() {
  stop_ = true;
  stepped_.notify_all();
  thread_.join();
}

sdk::Motion& LiveSim::Motion() { return *motion_; }
sdk::Tablet& LiveSim::Tablet() { return *tablet_; }

void LiveSim::OnShowWebview(std::function<void(const std::string&)> callback) {
  tablet_->SetOnShow(std::move(callback));
}

void LiveSim::Loop() {
  SimPepper& pepper = site_->World().pepper;
  double wall_start = WallSeconds() - pepper.Now();
  while (!stop_) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      pepper.Step();
      now_ = pepper.Now();
    }
    stepped_.notify_all();
    const double ahead = wall_start + now_ - WallSeconds();
    if (ahead > 0.0) {
      std::this_thread::sleep_for(std::chrono::duration<double>(ahead));
    } else if (ahead < -kMaxLagS) {
      wall_start = WallSeconds() - now_;  // a stalled host: robot time slows down
    }
  }
}

}  // namespace holonav::sim
