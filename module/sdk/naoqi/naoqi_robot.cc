#include "sdk/naoqi/naoqi_robot.h"

#include <chrono>
#include <map>
#include <thread>

namespace holonav::naoqi {

namespace {

std::vector<float> ToFloats(const std::vector<double>& v) { return {v.begin(), v.end()}; }
std::vector<double> ToDoubles(const std::vector<float>& v) { return {v.begin(), v.end()}; }

/// A memory subscriber: the qi signal link lives as long as this object.
class NaoqiSubscriber : public sdk::Subscriber {
 public:
  NaoqiSubscriber(qi::AnyObject subscriber, qi::SignalLink link)
      : subscriber_(std::move(subscriber)), link_(link) {}
  ~NaoqiSubscriber() override { subscriber_.disconnect(link_); }

 private:
  qi::AnyObject subscriber_;
  qi::SignalLink link_;
};

}  // namespace

qi::AnyValue ToAnyValue(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::boolean:
      return qi::AnyValue::from(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
      return qi::AnyValue::from(j.get<int>());
    case nlohmann::json::value_t::number_float:
      return qi::AnyValue::from(j.get<double>());
    case nlohmann::json::value_t::string:
      return qi::AnyValue::from(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      std::vector<qi::AnyValue> list;
      for (const auto& e : j) list.push_back(ToAnyValue(e));
      return qi::AnyValue::from(list);
    }
    case nlohmann::json::value_t::object: {
      std::map<std::string, qi::AnyValue> map;
      for (const auto& [k, v] : j.items()) map[k] = ToAnyValue(v);
      return qi::AnyValue::from(map);
    }
    default:
      return qi::AnyValue();  // null
  }
}

nlohmann::json FromAnyValue(const qi::AnyValue& v) {
  switch (v.kind()) {
    case qi::TypeKind_Int:
      return v.toInt();
    case qi::TypeKind_Float:
      return v.toDouble();
    case qi::TypeKind_String:
      return v.toString();
    case qi::TypeKind_List: {
      nlohmann::json a = nlohmann::json::array();
      for (const qi::AnyValue& e : v.toList<qi::AnyValue>()) a.push_back(FromAnyValue(e));
      return a;
    }
    case qi::TypeKind_Map: {
      nlohmann::json o = nlohmann::json::object();
      for (const auto& [k, e] : v.toMap<std::string, qi::AnyValue>()) o[k] = FromAnyValue(e);
      return o;
    }
    case qi::TypeKind_Dynamic:
      return FromAnyValue(v.content());
    default:
      return nullptr;
  }
}

// ----------------------------------------------------------------------------- ALMotion

NaoqiMotion::NaoqiMotion(const qi::SessionPtr& session)
    : motion_(session->service("ALMotion").value()) {}

void NaoqiMotion::wakeUp() { motion_.call<void>("wakeUp"); }
void NaoqiMotion::rest() { motion_.call<void>("rest"); }
bool NaoqiMotion::robotIsWakeUp() { return motion_.call<bool>("robotIsWakeUp"); }

void NaoqiMotion::setStiffnesses(const std::vector<std::string>& names,
                                 const std::vector<double>& stiffnesses) {
  motion_.call<void>("setStiffnesses", names, ToFloats(stiffnesses));
}

void NaoqiMotion::setAngles(const std::vector<std::string>& names,
                            const std::vector<double>& angles, double fraction_max_speed) {
  motion_.call<void>("setAngles", names, ToFloats(angles), static_cast<float>(fraction_max_speed));
}

void NaoqiMotion::angleInterpolation(const std::vector<std::string>& names,
                                     const std::vector<std::vector<double>>& angles,
                                     const std::vector<std::vector<double>>& times,
                                     bool is_absolute) {
  std::vector<std::vector<float>> a, t;
  for (const auto& v : angles) a.push_back(ToFloats(v));
  for (const auto& v : times) t.push_back(ToFloats(v));
  motion_.call<void>("angleInterpolation", names, a, t, is_absolute);
}

void NaoqiMotion::angleInterpolationWithSpeed(const std::vector<std::string>& names,
                                              const std::vector<double>& target_angles,
                                              double max_speed_fraction) {
  motion_.call<void>("angleInterpolationWithSpeed", names, ToFloats(target_angles),
                     static_cast<float>(max_speed_fraction));
}

std::vector<double> NaoqiMotion::getAngles(const std::vector<std::string>& names,
                                           bool use_sensors) {
  return ToDoubles(motion_.call<std::vector<float>>("getAngles", names, use_sensors));
}

void NaoqiMotion::killTasksUsingResources(const std::vector<std::string>& names) {
  motion_.call<void>("killTasksUsingResources", names);
}

void NaoqiMotion::move(double vx, double vy, double wz) {
  motion_.call<void>("move", static_cast<float>(vx), static_cast<float>(vy),
                     static_cast<float>(wz));
}

bool NaoqiMotion::moveTo(double x, double y, double theta) {
  // NAOqi 2.5's moveTo returns whether the move went to its end.
  return motion_.call<bool>("moveTo", static_cast<float>(x), static_cast<float>(y),
                            static_cast<float>(theta));
}

void NaoqiMotion::stopMove() { motion_.call<void>("stopMove"); }
bool NaoqiMotion::moveIsActive() { return motion_.call<bool>("moveIsActive"); }

std::vector<double> NaoqiMotion::getRobotPosition(bool use_sensors) {
  return ToDoubles(motion_.call<std::vector<float>>("getRobotPosition", use_sensors));
}

std::vector<double> NaoqiMotion::getRobotVelocity() {
  return ToDoubles(motion_.call<std::vector<float>>("getRobotVelocity"));
}

std::vector<double> NaoqiMotion::getTransform(const std::string& name, sdk::Space space,
                                              bool use_sensors) {
  return ToDoubles(
      motion_.call<std::vector<float>>("getTransform", name, static_cast<int>(space), use_sensors));
}

// ----------------------------------------------------------------------------- ALMemory

NaoqiMemory::NaoqiMemory(const qi::SessionPtr& session)
    : memory_(session->service("ALMemory").value()) {}

void NaoqiMemory::insertData(const std::string& key, const sdk::MemoryValue& value) {
  memory_.call<void>("insertData", key, ToAnyValue(value));
}

sdk::MemoryValue NaoqiMemory::getData(const std::string& key) {
  return FromAnyValue(memory_.call<qi::AnyValue>("getData", key));
}

void NaoqiMemory::raiseEvent(const std::string& name, const sdk::MemoryValue& value) {
  memory_.call<void>("raiseEvent", name, ToAnyValue(value));
}

std::unique_ptr<sdk::Subscriber> NaoqiMemory::subscriber(
    const std::string& event, std::function<void(const sdk::MemoryValue&)> callback) {
  qi::AnyObject sub = memory_.call<qi::AnyObject>("subscriber", event);
  const qi::SignalLink link =
      sub.connect("signal", boost::function<void(qi::AnyValue)>(
                                [callback](qi::AnyValue v) { callback(FromAnyValue(v)); }));
  return std::make_unique<NaoqiSubscriber>(sub, link);
}

// ---------------------------------------------------------------------- ALTabletService

NaoqiTablet::NaoqiTablet(const qi::SessionPtr& session)
    : tablet_(session->service("ALTabletService").value()) {}

bool NaoqiTablet::showWebview(const std::string& url) {
  return tablet_.call<bool>("showWebview", url);
}
bool NaoqiTablet::hideWebview() { return tablet_.call<bool>("hideWebview"); }
std::string NaoqiTablet::robotIp() { return tablet_.call<std::string>("robotIp"); }

// -------------------------------------------------------------------------------- clock

double SteadyRobotClock::Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void SteadyRobotClock::Sleep(double seconds) {
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
}

}  // namespace holonav::naoqi
