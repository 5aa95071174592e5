#pragma once
// The SDK interface on NAOqi (libqi): ALMotion, ALMemory and ALTabletService proxies over a
// session that reconnects. Built with -DHOLONAV_WITH_NAOQI=ON against libqi 4.0.5 (built here
// from source: sdk/naoqi/libqi/libqi.cmake) and checked with -fsyntax-only against libqi
// 2.5.7.1's headers (Pepper's NAOqi 2.5); tested against fake NAOqi services in a real qi
// session (tests/naoqi/). Keep it mechanical: every method is the ALMotion / ALMemory /
// ALTabletService call of the same name (NAOqi 2.5 API reference), with HoloNav's types
// converted (std::vector<double> <-> the float lists NAOqi uses, nlohmann::json <->
// qi::AnyValue). A failing call throws (qi's error, as ALMotion does); so does any call while
// NAOqi is not connected (NaoqiUnavailable), which the service takes as the robot lost.
// Files that include this need GNU extensions (gnu++17) and libqi/boost_std_placeholders.h.

#include <functional>
#include <mutex>
#include <qi/anyobject.hpp>
#include <qi/session.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "behavior/device_feed.h"
#include "common/result.h"
#include "sdk/memory.h"
#include "sdk/motion.h"
#include "sdk/tablet.h"

namespace holonav::naoqi {

/// JSON <-> qi values. Integers become qi int (int64 when they do not fit 32 bits), reals
/// double, strings, lists (of AnyValue), objects maps string -> AnyValue, null the empty value.
/// From qi: bools (qi's int type of size 0) stay bools, dynamic values are unwrapped, unsigned
/// stays unsigned, float lists become number lists; other kinds (raw buffers, objects) null.
qi::AnyValue ToAnyValue(const nlohmann::json& j);
nlohmann::json FromAnyValue(const qi::AnyValue& v);

/// A call made while NAOqi is not connected (or its session just dropped).
class NaoqiUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The session to NAOqi at one URL (tcp://host:9559). Connect() makes one attempt; when the
/// session drops, the callback is told and Service() throws NaoqiUnavailable until the next
/// successful Connect(). Thread-safe.
class NaoqiLink {
 public:
  explicit NaoqiLink(std::string url) : url_(std::move(url)) {}
  ~NaoqiLink();
  NaoqiLink(const NaoqiLink&) = delete;
  NaoqiLink& operator=(const NaoqiLink&) = delete;

  /// Connects and fetches ALMotion, ALMemory and ALTabletService, each within timeout_s.
  /// Errors name what failed ("cannot connect to NAOqi at URL: ...", "NAOqi has no ALMotion").
  Status Connect(double timeout_s = 5.0);
  bool Connected() const;
  /// The service on the current session. Throws NaoqiUnavailable when not connected.
  qi::AnyObject Service(const std::string& name) const;
  /// The current session (null when not connected): to register our own service on it.
  qi::SessionPtr Session() const;
  /// Called once per lost session, from qi's thread, with qi's reason.
  void SetOnDisconnected(std::function<void(const std::string&)> callback);
  /// Connected once more (after Connect() succeeded), from the caller's thread.
  void SetOnConnected(std::function<void()> callback);
  /// Closes the session (no disconnect callback).
  void Close();
  const std::string& Url() const { return url_; }

 private:
  void Lost(const qi::SessionPtr& session, const std::string& reason);

  const std::string url_;
  mutable std::mutex mutex_;  // guards session_, services_, callbacks
  qi::SessionPtr session_;
  std::vector<std::pair<std::string, qi::AnyObject>> services_;
  std::function<void(const std::string&)> on_disconnected_;
  std::function<void()> on_connected_;
};

class NaoqiMotion : public sdk::Motion {
 public:
  explicit NaoqiMotion(NaoqiLink& link) : link_(link) {}
  void wakeUp() override;
  void rest() override;
  bool robotIsWakeUp() override;
  void setStiffnesses(const std::vector<std::string>& names,
                      const std::vector<double>& stiffnesses) override;
  void setAngles(const std::vector<std::string>& names, const std::vector<double>& angles,
                 double fraction_max_speed) override;
  void angleInterpolation(const std::vector<std::string>& names,
                          const std::vector<std::vector<double>>& angles,
                          const std::vector<std::vector<double>>& times, bool is_absolute) override;
  void angleInterpolationWithSpeed(const std::vector<std::string>& names,
                                   const std::vector<double>& target_angles,
                                   double max_speed_fraction) override;
  std::vector<double> getAngles(const std::vector<std::string>& names, bool use_sensors) override;
  void killTasksUsingResources(const std::vector<std::string>& names) override;
  void move(double vx, double vy, double wz) override;
  bool moveTo(double x, double y, double theta) override;
  void stopMove() override;
  bool moveIsActive() override;
  std::vector<double> getRobotPosition(bool use_sensors) override;
  std::vector<double> getRobotVelocity() override;
  std::vector<double> getTransform(const std::string& name, sdk::Space space,
                                   bool use_sensors) override;

 private:
  qi::AnyObject Motion() const { return link_.Service("ALMotion"); }
  NaoqiLink& link_;
};

/// ALMemory. Subscriptions survive a reconnection: each is made again on the new session.
class NaoqiMemory : public sdk::Memory {
 public:
  explicit NaoqiMemory(NaoqiLink& link);
  ~NaoqiMemory() override;
  void insertData(const std::string& key, const sdk::MemoryValue& value) override;
  sdk::MemoryValue getData(const std::string& key) override;
  sdk::MemoryValue getListData(const std::vector<std::string>& keys) override;
  void raiseEvent(const std::string& name, const sdk::MemoryValue& value) override;
  std::unique_ptr<sdk::Subscriber> subscriber(
      const std::string& event, std::function<void(const sdk::MemoryValue&)> callback) override;
  /// Subscribes every live subscription on the current session (after a reconnection).
  void Resubscribe();

  struct Subscription;  // one event's callback and its qi subscriber and link

 private:
  qi::AnyObject Memory() const { return link_.Service("ALMemory"); }
  void Subscribe(const std::shared_ptr<Subscription>& s);
  NaoqiLink& link_;
  std::mutex mutex_;  // guards subscriptions_
  std::vector<std::weak_ptr<Subscription>> subscriptions_;
};

class NaoqiTablet : public sdk::Tablet {
 public:
  explicit NaoqiTablet(NaoqiLink& link) : link_(link) {}
  bool showWebview(const std::string& url) override;
  bool hideWebview() override;
  std::string robotIp() override;

 private:
  qi::AnyObject Tablet() const { return link_.Service("ALTabletService"); }
  NaoqiLink& link_;
};

/// The robot's clock: steady seconds since start; Sleep sleeps.
class SteadyRobotClock : public behavior::RobotClock {
 public:
  double Now() override;
  void Sleep(double seconds) override;
};

}  // namespace holonav::naoqi
