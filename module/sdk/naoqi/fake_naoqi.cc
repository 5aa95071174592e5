#include "sdk/naoqi/fake_naoqi.h"

#include <boost/make_shared.hpp>
#include <qi/anyobject.hpp>
#include <qi/signal.hpp>
#include <stdexcept>

#include "sdk/naoqi/naoqi_robot.h"

namespace holonav::naoqi {

namespace {

/// Thread-safe call log shared by the three services.
class CallLog {
 public:
  void Add(FakeCall call) {
    std::lock_guard<std::mutex> lock(mutex_);
    calls_.push_back(std::move(call));
  }
  std::vector<FakeCall> Get() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return calls_;
  }
  void Clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    calls_.clear();
  }

 private:
  mutable std::mutex mutex_;
  std::vector<FakeCall> calls_;
};

std::string Sig(const qi::AnyValue& v) { return v.signature(true).toString(); }
template <class T>
std::string Sig(const T& v) {
  return qi::AnyValue::from(v).signature(true).toString();
}

/// An ALValue holding a name or a list of names.
std::vector<std::string> Names(const qi::AnyValue& v) {
  if (v.kind() == qi::TypeKind_String) return {v.toString()};
  if (v.kind() != qi::TypeKind_List)
    throw std::invalid_argument("ALMotion: names must be a string or a list of strings, got " +
                                Sig(v));
  std::vector<std::string> names;
  for (const qi::AnyValue& e : v.toList<qi::AnyValue>()) names.push_back(e.toString());
  return names;
}

/// An ALValue holding a number or a list of numbers.
std::vector<double> Numbers(const qi::AnyValue& v) {
  if (v.kind() == qi::TypeKind_Float || v.kind() == qi::TypeKind_Int) return {v.toDouble()};
  if (v.kind() != qi::TypeKind_List)
    throw std::invalid_argument("ALMotion: expected a number or a list of numbers, got " + Sig(v));
  std::vector<double> numbers;
  for (const qi::AnyValue& e : v.toList<qi::AnyValue>()) numbers.push_back(e.toDouble());
  return numbers;
}

/// angleInterpolation's lists: one entry per joint, each a number or a list of numbers.
std::vector<std::vector<double>> NumberLists(const qi::AnyValue& v, std::size_t joints) {
  if (joints == 1 && v.kind() != qi::TypeKind_List) return {Numbers(v)};
  if (v.kind() != qi::TypeKind_List)
    throw std::invalid_argument("ALMotion: expected a list per joint, got " + Sig(v));
  const auto list = v.toList<qi::AnyValue>();
  // One joint given a flat list of numbers: its keyframes.
  if (joints == 1 && !list.empty() && list[0].kind() != qi::TypeKind_List) return {Numbers(v)};
  std::vector<std::vector<double>> lists;
  for (const qi::AnyValue& e : list) lists.push_back(Numbers(e));
  return lists;
}

std::vector<float> Floats(const std::vector<double>& v) { return {v.begin(), v.end()}; }

// ------------------------------------------------------------------------------ ALMotion

class FakeMotion {
 public:
  FakeMotion(sdk::Motion& motion, CallLog& log) : m_(motion), log_(log) {}
  void wakeUp() {
    Log("wakeUp", {});
    m_.wakeUp();
  }
  void rest() {
    Log("rest", {});
    m_.rest();
  }
  bool robotIsWakeUp() {
    Log("robotIsWakeUp", {});
    return m_.robotIsWakeUp();
  }
  void setStiffnesses(qi::AnyValue names, qi::AnyValue stiffnesses) {
    Log("setStiffnesses", {Sig(names), Sig(stiffnesses)});
    const auto n = Names(names);
    auto s = Numbers(stiffnesses);
    if (s.size() == 1 && n.size() > 1) s.assign(n.size(), s[0]);  // one value for all
    m_.setStiffnesses(n, s);
  }
  void setAngles(qi::AnyValue names, qi::AnyValue angles, float fraction_max_speed) {
    Log("setAngles", {Sig(names), Sig(angles), Sig(fraction_max_speed)});
    m_.setAngles(Names(names), Numbers(angles), fraction_max_speed);
  }
  void angleInterpolation(qi::AnyValue names, qi::AnyValue angle_lists, qi::AnyValue time_lists,
                          bool is_absolute) {
    Log("angleInterpolation", {Sig(names), Sig(angle_lists), Sig(time_lists), Sig(is_absolute)});
    const auto n = Names(names);
    m_.angleInterpolation(n, NumberLists(angle_lists, n.size()), NumberLists(time_lists, n.size()),
                          is_absolute);
  }
  void angleInterpolationWithSpeed(qi::AnyValue names, qi::AnyValue target_angles,
                                   float max_speed_fraction) {
    Log("angleInterpolationWithSpeed", {Sig(names), Sig(target_angles), Sig(max_speed_fraction)});
    m_.angleInterpolationWithSpeed(Names(names), Numbers(target_angles), max_speed_fraction);
  }
  std::vector<float> getAngles(qi::AnyValue names, bool use_sensors) {
    Log("getAngles", {Sig(names), Sig(use_sensors)});
    return Floats(m_.getAngles(Names(names), use_sensors));
  }
  void killTasksUsingResources(std::vector<std::string> resource_names) {
    Log("killTasksUsingResources", {Sig(resource_names)});
    m_.killTasksUsingResources(resource_names);
  }
  void move(float x, float y, float theta) {
    Log("move", {Sig(x), Sig(y), Sig(theta)});
    m_.move(x, y, theta);
  }
  bool moveTo(float x, float y, float theta) {
    Log("moveTo", {Sig(x), Sig(y), Sig(theta)});
    return m_.moveTo(x, y, theta);
  }
  void stopMove() {
    Log("stopMove", {});
    m_.stopMove();
  }
  bool moveIsActive() {
    Log("moveIsActive", {});
    return m_.moveIsActive();
  }
  std::vector<float> getRobotPosition(bool use_sensors) {
    Log("getRobotPosition", {Sig(use_sensors)});
    return Floats(m_.getRobotPosition(use_sensors));
  }
  std::vector<float> getRobotVelocity() {
    Log("getRobotVelocity", {});
    return Floats(m_.getRobotVelocity());
  }
  std::vector<float> getTransform(std::string name, int space, bool use_sensor_values) {
    Log("getTransform", {Sig(name), Sig(space), Sig(use_sensor_values)});
    if (space < 0 || space > 2)
      throw std::invalid_argument("ALMotion.getTransform: space 0, 1 or 2");
    return Floats(m_.getTransform(name, static_cast<sdk::Space>(space), use_sensor_values));
  }

 private:
  void Log(const char* method, std::vector<std::string> arguments) {
    log_.Add({std::string("ALMotion.") + method, std::move(arguments)});
  }
  sdk::Motion& m_;
  CallLog& log_;
};

QI_REGISTER_MT_OBJECT(FakeMotion, wakeUp, rest, robotIsWakeUp, setStiffnesses, setAngles,
                      angleInterpolation, angleInterpolationWithSpeed, getAngles,
                      killTasksUsingResources, move, moveTo, stopMove, moveIsActive,
                      getRobotPosition, getRobotVelocity, getTransform)

// ------------------------------------------------------------------------------ ALMemory

/// What ALMemory.subscriber(name) returns: an object with the signal "signal".
class FakeSubscriber {
 public:
  qi::Signal<qi::AnyValue> signal;
  std::unique_ptr<sdk::Subscriber> backend;  // keeps the backend's subscription alive
};

QI_REGISTER_OBJECT(FakeSubscriber, signal)

class FakeMemory {
 public:
  FakeMemory(sdk::Memory& memory, CallLog& log) : m_(memory), log_(log) {}
  void insertData(std::string key, qi::AnyValue value) {
    Log("insertData", {Sig(key), Sig(value)});
    m_.insertData(key, FromAnyValue(value));
  }
  qi::AnyValue getData(std::string key) {
    Log("getData", {Sig(key)});
    try {
      return ToAnyValue(m_.getData(key));
    } catch (const std::out_of_range&) {
      throw std::runtime_error("ALMemory::getData: there is no data for key \"" + key + "\"");
    }
  }
  qi::AnyValue getListData(std::vector<std::string> keys) {
    Log("getListData", {std::to_string(keys.size()) + " keys"});
    try {
      return ToAnyValue(m_.getListData(keys));
    } catch (const std::out_of_range& e) {
      throw std::runtime_error(std::string("ALMemory::getListData: ") + e.what());
    }
  }
  void raiseEvent(std::string name, qi::AnyValue value) {
    Log("raiseEvent", {Sig(name), Sig(value)});
    m_.raiseEvent(name, FromAnyValue(value));
  }
  qi::AnyObject subscriber(std::string name) {
    Log("subscriber", {Sig(name)});
    auto sub = boost::make_shared<FakeSubscriber>();
    FakeSubscriber* raw = sub.get();
    sub->backend = m_.subscriber(
        name, [raw](const sdk::MemoryValue& value) { raw->signal(ToAnyValue(value)); });
    return qi::AnyObject(sub);
  }

 private:
  void Log(const char* method, std::vector<std::string> arguments) {
    log_.Add({std::string("ALMemory.") + method, std::move(arguments)});
  }
  sdk::Memory& m_;
  CallLog& log_;
};

QI_REGISTER_MT_OBJECT(FakeMemory, insertData, getData, getListData, raiseEvent, subscriber)

// ----------------------------------------------------------------------- ALTabletService

class FakeTablet {
 public:
  FakeTablet(sdk::Tablet& tablet, CallLog& log) : t_(tablet), log_(log) {}
  bool showWebview(std::string url) {
    log_.Add({"ALTabletService.showWebview", {Sig(url)}});
    return t_.showWebview(url);
  }
  bool hideWebview() {
    log_.Add({"ALTabletService.hideWebview", {}});
    return t_.hideWebview();
  }
  std::string robotIp() {
    log_.Add({"ALTabletService.robotIp", {}});
    return t_.robotIp();
  }

 private:
  sdk::Tablet& t_;
  CallLog& log_;
};

QI_REGISTER_MT_OBJECT(FakeTablet, showWebview, hideWebview, robotIp)

}  // namespace

struct FakeNaoqi::Impl {
  CallLog log;
  qi::SessionPtr session;
  boost::shared_ptr<FakeMotion> motion;
  boost::shared_ptr<FakeMemory> memory;
  boost::shared_ptr<FakeTablet> tablet;
};

FakeNaoqi::FakeNaoqi(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FakeNaoqi::~FakeNaoqi() { Close(); }

Result<std::unique_ptr<FakeNaoqi>> FakeNaoqi::Start(Backend backend,
                                                    const std::string& listen_url) {
  auto impl = std::make_unique<Impl>();
  impl->motion = boost::make_shared<FakeMotion>(backend.motion, impl->log);
  impl->memory = boost::make_shared<FakeMemory>(backend.memory, impl->log);
  impl->tablet = boost::make_shared<FakeTablet>(backend.tablet, impl->log);
  impl->session = qi::makeSession();
  try {
    impl->session->listenStandalone(listen_url).value(5000);
    impl->session->registerService("ALMotion", qi::AnyObject(impl->motion)).value(5000);
    impl->session->registerService("ALMemory", qi::AnyObject(impl->memory)).value(5000);
    impl->session->registerService("ALTabletService", qi::AnyObject(impl->tablet)).value(5000);
  } catch (const std::exception& e) {
    impl->session->close();
    return Error{"fake NAOqi: cannot listen on " + listen_url + ": " + e.what()};
  }
  return std::unique_ptr<FakeNaoqi>(new FakeNaoqi(std::move(impl)));
}

std::string FakeNaoqi::Url() const {
  for (const qi::Url& url : impl_->session->endpoints()) {
    if (url.host() == "127.0.0.1") return url.str();
  }
  const auto endpoints = impl_->session->endpoints();
  return endpoints.empty() ? "" : endpoints.front().str();
}

std::vector<FakeCall> FakeNaoqi::Calls() const { return impl_->log.Get(); }
void FakeNaoqi::ClearCalls() { impl_->log.Clear(); }

void FakeNaoqi::Close() {
  if (impl_ && impl_->session) {
    impl_->session->close().wait(2000);
    impl_->session.reset();
  }
}

}  // namespace holonav::naoqi
