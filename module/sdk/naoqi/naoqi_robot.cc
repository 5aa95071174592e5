#include "sdk/naoqi/naoqi_robot.h"

#include <boost/function.hpp>
#include <boost/weak_ptr.hpp>
#include <chrono>
#include <cstdint>
#include <limits>
#include <map>
#include <thread>

namespace holonav::naoqi {

namespace {

std::vector<float> ToFloats(const std::vector<double>& v) { return {v.begin(), v.end()}; }
std::vector<double> ToDoubles(const std::vector<float>& v) { return {v.begin(), v.end()}; }

int Milliseconds(double seconds) { return static_cast<int>(seconds * 1000.0); }

}  // namespace

// ----------------------------------------------------------------------------- values

qi::AnyValue ToAnyValue(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::boolean:
      return qi::AnyValue::from(j.get<bool>());
    case nlohmann::json::value_t::number_integer: {
      const auto n = j.get<std::int64_t>();
      if (n >= std::numeric_limits<int>::min() && n <= std::numeric_limits<int>::max())
        return qi::AnyValue::from(static_cast<int>(n));
      return qi::AnyValue::from(n);
    }
    case nlohmann::json::value_t::number_unsigned: {
      const auto n = j.get<std::uint64_t>();
      if (n <= static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
        return qi::AnyValue::from(static_cast<int>(n));
      return qi::AnyValue::from(n);
    }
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
      return qi::AnyValue::makeVoid();  // null: qi's void value (an invalid AnyValue cannot be
                                        // sent)
  }
}

nlohmann::json FromAnyValue(const qi::AnyValue& v) {
  if (!v.isValid()) return nullptr;
  switch (v.kind()) {
    case qi::TypeKind_Int: {
      // qi's bool is an int type of size 0 (TypeBoolImpl).
      auto* type = static_cast<qi::IntTypeInterface*>(v.type());
      if (type->size() == 0) return v.toInt() != 0;
      if (!type->isSigned()) return v.toUInt();
      return v.toInt();
    }
    case qi::TypeKind_Float:
      return v.toDouble();
    case qi::TypeKind_String:
      return v.toString();
    case qi::TypeKind_List:
    case qi::TypeKind_VarArgs: {
      nlohmann::json a = nlohmann::json::array();
      for (const qi::AnyValue& e : v.toList<qi::AnyValue>()) a.push_back(FromAnyValue(e));
      return a;
    }
    case qi::TypeKind_Map: {
      nlohmann::json o = nlohmann::json::object();
      for (const auto& [k, e] : v.toMap<std::string, qi::AnyValue>()) o[k] = FromAnyValue(e);
      return o;
    }
    case qi::TypeKind_Dynamic: {
      // An AnyValue holding an AnyValue ("m"): unwrap what it holds (content() is a reference
      // into v; AnyValue(ref) copies it).
      const qi::AnyReference content = v.content();
      if (!content.type()) return nullptr;
      return FromAnyValue(qi::AnyValue(content));
    }
    default:
      return nullptr;
  }
}

// ------------------------------------------------------------------------------- link

NaoqiLink::~NaoqiLink() { Close(); }

Status NaoqiLink::Connect(double timeout_s) {
  qi::SessionPtr session = qi::makeSession();
  qi::Future<void> connecting = session->connect(url_);
  if (connecting.wait(Milliseconds(timeout_s)) != qi::FutureState_FinishedWithValue) {
    const std::string why = connecting.hasError(0) ? connecting.error(0) : "no answer in time";
    session->close();
    return Status::Failure("cannot connect to NAOqi at " + url_ + ": " + why);
  }
  std::vector<std::pair<std::string, qi::AnyObject>> services;
  for (const char* name : {"ALMotion", "ALMemory", "ALTabletService"}) {
    qi::Future<qi::AnyObject> found = session->service(name);
    if (found.wait(Milliseconds(timeout_s)) != qi::FutureState_FinishedWithValue) {
      session->close();
      return Status::Failure(std::string("NAOqi at ") + url_ + " has no " + name + " (" +
                             (found.hasError(0) ? found.error(0) : "no answer in time") + ")");
    }
    services.emplace_back(name, found.value());
  }
  boost::weak_ptr<qi::Session> weak = session;
  session->disconnected.connect(boost::function<void(std::string)>(
      [this, weak](std::string reason) { Lost(weak.lock(), reason); }));
  std::function<void()> connected;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    session_ = session;
    services_ = std::move(services);
    connected = on_connected_;
  }
  if (connected) connected();
  return Status::Ok();
}

void NaoqiLink::Lost(const qi::SessionPtr& session, const std::string& reason) {
  std::function<void(const std::string&)> callback;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!session || session != session_) return;  // an old session, or closed on purpose
    session_.reset();
    services_.clear();
    callback = on_disconnected_;
  }
  if (callback) callback(reason);
}

bool NaoqiLink::Connected() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return session_ != nullptr;
}

qi::AnyObject NaoqiLink::Service(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [n, object] : services_) {
    if (n == name) return object;
  }
  throw NaoqiUnavailable("NAOqi at " + url_ + " is not connected (" + name + ")");
}

qi::SessionPtr NaoqiLink::Session() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return session_;
}

void NaoqiLink::SetOnDisconnected(std::function<void(const std::string&)> callback) {
  std::lock_guard<std::mutex> lock(mutex_);
  on_disconnected_ = std::move(callback);
}

void NaoqiLink::SetOnConnected(std::function<void()> callback) {
  std::lock_guard<std::mutex> lock(mutex_);
  on_connected_ = std::move(callback);
}

void NaoqiLink::Close() {
  qi::SessionPtr session;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::swap(session, session_);
    services_.clear();
  }
  if (session) session->close().wait(1000);
}

// ----------------------------------------------------------------------------- ALMotion

void NaoqiMotion::wakeUp() { Motion().call<void>("wakeUp"); }
void NaoqiMotion::rest() { Motion().call<void>("rest"); }
bool NaoqiMotion::robotIsWakeUp() { return Motion().call<bool>("robotIsWakeUp"); }

void NaoqiMotion::setStiffnesses(const std::vector<std::string>& names,
                                 const std::vector<double>& stiffnesses) {
  Motion().call<void>("setStiffnesses", names, ToFloats(stiffnesses));
}

void NaoqiMotion::setAngles(const std::vector<std::string>& names,
                            const std::vector<double>& angles, double fraction_max_speed) {
  Motion().call<void>("setAngles", names, ToFloats(angles), static_cast<float>(fraction_max_speed));
}

void NaoqiMotion::angleInterpolation(const std::vector<std::string>& names,
                                     const std::vector<std::vector<double>>& angles,
                                     const std::vector<std::vector<double>>& times,
                                     bool is_absolute) {
  std::vector<std::vector<float>> a, t;
  for (const auto& v : angles) a.push_back(ToFloats(v));
  for (const auto& v : times) t.push_back(ToFloats(v));
  Motion().call<void>("angleInterpolation", names, a, t, is_absolute);
}

void NaoqiMotion::angleInterpolationWithSpeed(const std::vector<std::string>& names,
                                              const std::vector<double>& target_angles,
                                              double max_speed_fraction) {
  Motion().call<void>("angleInterpolationWithSpeed", names, ToFloats(target_angles),
                      static_cast<float>(max_speed_fraction));
}

std::vector<double> NaoqiMotion::getAngles(const std::vector<std::string>& names,
                                           bool use_sensors) {
  return ToDoubles(Motion().call<std::vector<float>>("getAngles", names, use_sensors));
}

void NaoqiMotion::killTasksUsingResources(const std::vector<std::string>& names) {
  Motion().call<void>("killTasksUsingResources", names);
}

void NaoqiMotion::move(double vx, double vy, double wz) {
  Motion().call<void>("move", static_cast<float>(vx), static_cast<float>(vy),
                      static_cast<float>(wz));
}

bool NaoqiMotion::moveTo(double x, double y, double theta) {
  // NAOqi 2.5's moveTo returns whether the move went to its end.
  return Motion().call<bool>("moveTo", static_cast<float>(x), static_cast<float>(y),
                             static_cast<float>(theta));
}

void NaoqiMotion::stopMove() { Motion().call<void>("stopMove"); }
bool NaoqiMotion::moveIsActive() { return Motion().call<bool>("moveIsActive"); }

std::vector<double> NaoqiMotion::getRobotPosition(bool use_sensors) {
  return ToDoubles(Motion().call<std::vector<float>>("getRobotPosition", use_sensors));
}

std::vector<double> NaoqiMotion::getRobotVelocity() {
  return ToDoubles(Motion().call<std::vector<float>>("getRobotVelocity"));
}

std::vector<double> NaoqiMotion::getTransform(const std::string& name, sdk::Space space,
                                              bool use_sensors) {
  return ToDoubles(Motion().call<std::vector<float>>("getTransform", name, static_cast<int>(space),
                                                     use_sensors));
}

// ----------------------------------------------------------------------------- ALMemory

struct NaoqiMemory::Subscription {
  std::string event;
  std::function<void(const sdk::MemoryValue&)> callback;
  std::mutex mutex;          // guards the members below
  qi::AnyObject subscriber;  // ALMemory's subscriber object on the current session
  qi::SignalLink link = qi::SignalBase::invalidSignalLink;
  bool alive = true;
};

namespace {

/// What subscriber() returns: the callback stops when it is destroyed.
class NaoqiSubscriber : public sdk::Subscriber {
 public:
  explicit NaoqiSubscriber(std::shared_ptr<NaoqiMemory::Subscription> s) : s_(std::move(s)) {}
  ~NaoqiSubscriber() override {
    std::lock_guard<std::mutex> lock(s_->mutex);
    s_->alive = false;
    if (s_->subscriber && s_->link != qi::SignalBase::invalidSignalLink) {
      try {
        s_->subscriber.disconnect(s_->link).wait(1000);
      } catch (const std::exception&) {  // the session is gone: nothing left to disconnect
      }
    }
  }

 private:
  std::shared_ptr<NaoqiMemory::Subscription> s_;
};

}  // namespace

NaoqiMemory::NaoqiMemory(NaoqiLink& link) : link_(link) {}
NaoqiMemory::~NaoqiMemory() = default;

void NaoqiMemory::insertData(const std::string& key, const sdk::MemoryValue& value) {
  Memory().call<void>("insertData", key, ToAnyValue(value));
}

sdk::MemoryValue NaoqiMemory::getData(const std::string& key) {
  qi::AnyObject memory = Memory();
  try {
    return FromAnyValue(memory.call<qi::AnyValue>("getData", key));
  } catch (const std::exception& e) {  // ALMemory throws for an unknown key
    throw std::out_of_range("ALMemory.getData(" + key + "): " + e.what());
  }
}

sdk::MemoryValue NaoqiMemory::getListData(const std::vector<std::string>& keys) {
  qi::AnyObject memory = Memory();
  try {
    return FromAnyValue(memory.call<qi::AnyValue>("getListData", keys));
  } catch (const std::exception& e) {
    throw std::out_of_range(std::string("ALMemory.getListData: ") + e.what());
  }
}

void NaoqiMemory::raiseEvent(const std::string& name, const sdk::MemoryValue& value) {
  Memory().call<void>("raiseEvent", name, ToAnyValue(value));
}

void NaoqiMemory::Subscribe(const std::shared_ptr<Subscription>& s) {
  // ALMemory.subscriber(name) returns an object whose signal "signal" carries each value.
  qi::AnyObject sub = Memory().call<qi::AnyObject>("subscriber", s->event);
  std::weak_ptr<Subscription> weak = s;
  const qi::SignalLink link =
      sub.connect("signal", boost::function<void(qi::AnyValue)>([weak](qi::AnyValue v) {
                    auto p = weak.lock();
                    if (!p) return;
                    {
                      std::lock_guard<std::mutex> lock(p->mutex);
                      if (!p->alive) return;
                    }
                    p->callback(FromAnyValue(v));
                  }))
          .value();
  std::lock_guard<std::mutex> lock(s->mutex);
  s->subscriber = sub;
  s->link = link;
}

std::unique_ptr<sdk::Subscriber> NaoqiMemory::subscriber(
    const std::string& event, std::function<void(const sdk::MemoryValue&)> callback) {
  auto s = std::make_shared<Subscription>();
  s->event = event;
  s->callback = std::move(callback);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    subscriptions_.push_back(s);
  }
  Subscribe(s);
  return std::make_unique<NaoqiSubscriber>(s);
}

void NaoqiMemory::Resubscribe() {
  std::vector<std::shared_ptr<Subscription>> live;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::weak_ptr<Subscription>> kept;
    for (const auto& w : subscriptions_) {
      if (auto p = w.lock()) {
        live.push_back(p);
        kept.push_back(w);
      }
    }
    subscriptions_ = std::move(kept);
  }
  for (const auto& s : live) Subscribe(s);
}

// ---------------------------------------------------------------------- ALTabletService

bool NaoqiTablet::showWebview(const std::string& url) {
  return Tablet().call<bool>("showWebview", url);
}
bool NaoqiTablet::hideWebview() { return Tablet().call<bool>("hideWebview"); }
std::string NaoqiTablet::robotIp() { return Tablet().call<std::string>("robotIp"); }

// -------------------------------------------------------------------------------- clock

double SteadyRobotClock::Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void SteadyRobotClock::Sleep(double seconds) {
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
}

}  // namespace holonav::naoqi
