#pragma once
// The SDK interface on NAOqi 2.5 (libqi): ALMotion, ALMemory and ALTabletService proxies.
// Built only with -DHOLONAV_WITH_NAOQI=ON against the NAOqi C++ SDK, which these PCs do not
// have: nothing here is compiled or tested on them. Keep it mechanical: every method is the
// ALMotion / ALMemory / ALTabletService call of the same name (NAOqi 2.5 API reference),
// with HoloNav's types converted (std::vector<double> <-> the float lists NAOqi uses,
// nlohmann::json <-> qi::AnyValue). A failing call throws (qi's error), as ALMotion does.

#include <qi/anyobject.hpp>
#include <qi/session.hpp>

#include "behavior/device_feed.h"
#include "sdk/memory.h"
#include "sdk/motion.h"
#include "sdk/tablet.h"

namespace holonav::naoqi {

qi::AnyValue ToAnyValue(const nlohmann::json& j);
nlohmann::json FromAnyValue(const qi::AnyValue& v);

class NaoqiMotion : public sdk::Motion {
 public:
  explicit NaoqiMotion(const qi::SessionPtr& session);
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
  qi::AnyObject motion_;
};

class NaoqiMemory : public sdk::Memory {
 public:
  explicit NaoqiMemory(const qi::SessionPtr& session);
  void insertData(const std::string& key, const sdk::MemoryValue& value) override;
  sdk::MemoryValue getData(const std::string& key) override;
  void raiseEvent(const std::string& name, const sdk::MemoryValue& value) override;
  std::unique_ptr<sdk::Subscriber> subscriber(
      const std::string& event, std::function<void(const sdk::MemoryValue&)> callback) override;

 private:
  qi::AnyObject memory_;
};

class NaoqiTablet : public sdk::Tablet {
 public:
  explicit NaoqiTablet(const qi::SessionPtr& session);
  bool showWebview(const std::string& url) override;
  bool hideWebview() override;
  std::string robotIp() override;

 private:
  qi::AnyObject tablet_;
};

/// The robot's clock: steady seconds since start; Sleep sleeps.
class SteadyRobotClock : public behavior::RobotClock {
 public:
  double Now() override;
  void Sleep(double seconds) override;
};

}  // namespace holonav::naoqi
