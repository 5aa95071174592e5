#include "protocol/session.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "io/json_fields.h"
#include "io/mesh_json.h"
#include "protocol/rosapi.h"

namespace holonav::bridge {

using nlohmann::json;

namespace {

const std::map<std::string, std::string> kInboundTopics = {
    {"/hololens/pose", "geometry_msgs/PoseStamped"},
    {"/hololens/floor", "shape_msgs/Plane"},
    {"/hololens/tracking", "std_msgs/String"},
    {"/hololens/mesh", "shape_msgs/Mesh"}};
const std::map<std::string, std::string> kOutboundTopics = {
    {"/holonav/device_pose", "geometry_msgs/PoseStamped"},
    {"/holonav/foot_pose", "geometry_msgs/PoseStamped"},
    {"/holonav/path", "nav_msgs/Path"},
    {"/holonav/obstacles", "nav_msgs/GridCells"},
    {"/holonav/status", "std_msgs/String"},
    {"/map", "nav_msgs/OccupancyGrid"},
    {"/tf", "tf2_msgs/TFMessage"}};

/// Serialises an outgoing message. Client-supplied strings (a topic, an op name) may hold
/// invalid UTF-8, on which json::dump would throw: such bytes are replaced, never thrown on
/// (found by the fuzzer).
std::string Dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

/// A topic's type may be written "geometry_msgs/PoseStamped" (ROS 1) or
/// "geometry_msgs/msg/PoseStamped" (ROS 2).
bool SameType(const std::string& a, const std::string& b) {
  auto strip = [](std::string t) {
    const auto pos = t.find("/msg/");
    return pos == std::string::npos ? t : t.erase(pos, 4);
  };
  return strip(a) == strip(b);
}

}  // namespace

Session::Session(Access access, bool authorised)
    : access_(std::move(access)), authorised_(authorised) {}

std::size_t Session::MaxMessageBytes(const std::string& topic) {
  return topic == "/hololens/mesh" ? 32u * 1024 * 1024 : 64u * 1024;
}

void Session::NoteDialect(const json& j) {
  if (ros2_) return;
  if (j.contains("type") && j["type"].is_string() &&
      j["type"].get<std::string>().find("/msg/") != std::string::npos) {
    ros2_ = true;
  }
  if (j.contains("msg") && j["msg"].is_object() && j["msg"].contains("header")) {
    const json& header = j["msg"]["header"];
    if (header.is_object() && header.contains("stamp") && header["stamp"].is_object() &&
        header["stamp"].contains("sec"))
      ros2_ = true;
  }
}

std::string Session::CallService(const json& j, const json& id) {
  json response = {{"op", "service_response"}};
  if (!id.is_null()) response["id"] = id;
  if (!j.contains("service") || !j["service"].is_string()) {
    ++counters_.rejected;
    response["result"] = false;
    response["values"] = "call_service: no service";
    return Dump(response);
  }
  std::string service = j["service"].get<std::string>();
  response["service"] = service;
  // Names resolve as in ROS: roslibjs 2 asks for "rosapi/topics", rosbridge answers it as
  // "/rosapi/topics".
  if (service.empty() || service[0] != '/') service = "/" + service;
  const double now =
      access_.ros_time
          ? access_.ros_time()
          : std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
                .count();
  auto values = CallRosapi(service, j.contains("args") ? j["args"] : json::object(), now);
  if (!values) {
    ++counters_.rejected;
    response["result"] = false;
    response["values"] = values.error();
    return Dump(response);
  }
  response["result"] = true;
  response["values"] = ros2_ ? ToRos2Stamps(*values) : *values;
  return Dump(response);
}

std::string Session::Status(const std::string& level, const std::string& message,
                            const json& id) const {
  json status = {{"op", "status"}, {"level", level}, {"msg", message}};
  if (!id.is_null()) status["id"] = id;
  return Dump(status);
}

std::vector<std::string> Session::Handle(const std::string& text, double now) {
  ++counters_.received;
  std::vector<std::string> replies;
  auto reject = [&](const std::string& message, const json& id = nullptr) {
    ++counters_.rejected;
    replies.push_back(Status("error", message, id));
    return replies;
  };
  if (text.size() > MaxMessageBytes("/hololens/mesh")) {
    ++counters_.oversized;
    return reject("message too large (" + std::to_string(text.size()) + " bytes)");
  }
  const json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return reject("malformed message: not a JSON object");
  const json id = j.contains("id") ? j["id"] : json(nullptr);
  if (!j.contains("op") || !j["op"].is_string()) return reject("malformed message: no \"op\"", id);
  const std::string op = j["op"].get<std::string>();
  NoteDialect(j);

  if (op == "auth") {
    if (j.contains("token") && j["token"].is_string() && access_.check_token &&
        access_.check_token(j["token"].get<std::string>())) {
      authorised_ = true;
      replies.push_back(Status("info", "authorised", id));
      return replies;
    }
    if (j.contains("pairing_code") && j["pairing_code"].is_string() && access_.exchange_code) {
      auto token = access_.exchange_code(j["pairing_code"].get<std::string>());
      if (token) {
        authorised_ = true;
        json reply = {{"op", "auth"}, {"token", *token}, {"msg", "paired: keep this token"}};
        if (!id.is_null()) reply["id"] = id;
        replies.push_back(Dump(reply));
        return replies;
      }
      ++counters_.unauthorised;
      return reject("pairing failed: " + token.error(), id);
    }
    ++counters_.unauthorised;
    return reject("authentication failed: wrong token or pairing code (or too many attempts)", id);
  }
  if (!authorised_) {
    ++counters_.unauthorised;
    return reject("not paired: send {\"op\": \"auth\", \"token\": ...} or a pairing code first",
                  id);
  }
  if (op == "call_service") {
    replies.push_back(CallService(j, id));
    return replies;
  }
  auto topic_of = [&](std::string* topic) {
    if (!j.contains("topic") || !j["topic"].is_string()) return false;
    *topic = j["topic"].get<std::string>();
    return true;
  };
  std::string topic;
  if (op == "advertise") {
    if (!topic_of(&topic)) return reject("advertise: no topic", id);
    const auto it = kInboundTopics.find(topic);
    if (it == kInboundTopics.end()) return reject("advertise: unknown topic " + topic, id);
    std::string type = it->second;
    if (j.contains("type") && !j["type"].is_null()) {
      if (!j["type"].is_string()) return reject("advertise: type is not a string", id);
      type = j["type"].get<std::string>();
    }
    if (!SameType(type, it->second))
      return reject("advertise: " + topic + " carries " + it->second + ", not " + type, id);
    advertised_[topic] = it->second;
    return replies;
  }
  if (op == "unadvertise") {
    if (!topic_of(&topic)) return reject("unadvertise: no topic", id);
    advertised_.erase(topic);
    return replies;
  }
  if (op == "subscribe") {
    if (!topic_of(&topic)) return reject("subscribe: no topic", id);
    const auto out = kOutboundTopics.find(topic);
    if (out == kOutboundTopics.end()) return reject("subscribe: unknown topic " + topic, id);
    if (j.contains("type") && !j["type"].is_null() &&
        (!j["type"].is_string() || !SameType(j["type"].get<std::string>(), out->second))) {
      return reject("subscribe: " + topic + " carries " + out->second + ", not " + Dump(j["type"]),
                    id);
    }
    if (j.contains("compression") && !j["compression"].is_null() &&
        j["compression"] != json("none")) {
      return reject(
          "subscribe: compression " + Dump(j["compression"]) + " is not supported (use \"none\")",
          id);
    }
    Subscription s;
    if (j.contains("throttle_rate") && !j["throttle_rate"].is_null()) {
      if (!j["throttle_rate"].is_number() || j["throttle_rate"].get<double>() < 0) {
        return reject("subscribe: throttle_rate must be a number of milliseconds >= 0", id);
      }
      s.throttle_s = j["throttle_rate"].get<double>() / 1000.0;
    }
    if (j.contains("queue_length") && !j["queue_length"].is_null()) {
      if (!j["queue_length"].is_number_integer() || j["queue_length"].get<long long>() < 0) {
        return reject("subscribe: queue_length must be an integer >= 0", id);
      }
      s.queue_length = std::clamp<long long>(j["queue_length"].get<long long>(), 1, 1000);
    }
    subscriptions_[topic] = s;
    if (access_.latched) {  // a latched topic's newest message, at once
      if (auto latched = access_.latched(topic)) {
        subscriptions_[topic].queue.emplace_back(
            offered_++, PublishMessage(topic, ros2_ ? ToRos2Stamps(*latched) : *latched));
      }
    }
    return replies;
  }
  if (op == "unsubscribe") {
    if (!topic_of(&topic)) return reject("unsubscribe: no topic", id);
    subscriptions_.erase(topic);
    return replies;
  }
  if (op == "publish") {
    auto r = Publish(j, id);
    if (!r.empty()) return r;
    (void)now;
    return replies;
  }
  return reject("unknown op \"" + op + "\"", id);
}

std::vector<std::string> Session::Publish(const json& j, const json& id) {
  std::vector<std::string> replies;
  auto reject = [&](const std::string& message) {
    ++counters_.rejected;
    replies.push_back(Status("error", message, id));
    return replies;
  };
  if (!j.contains("topic") || !j["topic"].is_string()) return reject("publish: no topic");
  const std::string topic = j["topic"].get<std::string>();
  if (!kInboundTopics.count(topic)) return reject("publish: unknown topic " + topic);
  if (!j.contains("msg")) return reject("publish: no msg");
  if (topic != "/hololens/mesh" && Dump(j["msg"]).size() > MaxMessageBytes(topic)) {
    ++counters_.oversized;
    return reject("publish: message on " + topic + " larger than " +
                  std::to_string(MaxMessageBytes(topic)) + " bytes");
  }
  // rosbridge does not require advertise before publish; ROS# and roslibjs advertise first.
  if (!device_claimed_) {
    if (access_.claim_device && !access_.claim_device(this)) {
      return reject("another paired device is publishing /hololens/*: only one at a time");
    }
    device_claimed_ = true;
  }
  const json& msg = j["msg"];
  Inbound in;
  if (topic == "/hololens/pose") {
    auto pose = PoseStampedFromJson(msg);
    if (!pose) return reject("publish " + topic + ": " + pose.error());
    if (pose->stamp_s <= last_pose_stamp_) {
      ++counters_.backwards;
      return reject("publish " + topic + ": stamp " + std::to_string(pose->stamp_s) +
                    " is not after the last one");
    }
    last_pose_stamp_ = pose->stamp_s;
    in.kind = Inbound::Kind::kDevicePose;
    in.pose = *pose;
  } else if (topic == "/hololens/floor") {
    auto plane = io::PlaneFromJson(msg);
    if (!plane) return reject("publish " + topic + ": " + plane.error());
    in.kind = Inbound::Kind::kFloor;
    in.floor = *plane;
  } else if (topic == "/hololens/tracking") {
    auto tracking = TrackingFromJson(msg);
    if (!tracking) return reject("publish " + topic + ": " + tracking.error());
    in.kind = Inbound::Kind::kTracking;
    in.tracking = *tracking;
  } else {
    auto mesh = io::MeshFromJson(msg);
    if (!mesh) return reject("publish " + topic + ": " + mesh.error());
    in.kind = Inbound::Kind::kMesh;
    in.mesh = std::move(*mesh);
  }
  ++counters_.accepted;
  inbound_.push_back(std::move(in));
  return replies;
}

std::vector<Inbound> Session::TakeInbound() {
  std::vector<Inbound> out;
  out.swap(inbound_);
  return out;
}

std::string Session::PublishMessage(const std::string& topic, const json& msg) {
  return Dump(json{{"op", "publish"}, {"topic", topic}, {"msg", msg}});
}

void Session::Offer(const std::string& topic, const json& msg, double now) {
  if (!subscriptions_.count(topic)) return;
  OfferSerialised(topic, PublishMessage(topic, msg), now);
}

void Session::OfferSerialised(const std::string& topic, const std::string& publish_message,
                              double now) {
  const auto it = subscriptions_.find(topic);
  if (it == subscriptions_.end()) return;
  Subscription& s = it->second;
  if (now - s.last_sent < s.throttle_s) return;
  s.last_sent = now;
  s.queue.emplace_back(offered_++, publish_message);
  while (s.queue.size() > s.queue_length) {
    s.queue.pop_front();  // a slow subscriber loses old messages, not memory
    ++counters_.dropped_out;
  }
}

std::optional<std::string> Session::TakeNext() {
  Subscription* oldest = nullptr;
  for (auto& [topic, s] : subscriptions_) {
    if (!s.queue.empty() && (!oldest || s.queue.front().first < oldest->queue.front().first))
      oldest = &s;
  }
  if (!oldest) return std::nullopt;
  std::string message = std::move(oldest->queue.front().second);
  oldest->queue.pop_front();
  return message;
}

std::vector<std::string> Session::TakeOutgoing() {
  std::vector<std::string> out;
  while (auto m = TakeNext()) out.push_back(std::move(*m));
  return out;
}

std::size_t Session::Pending() const {
  std::size_t n = 0;
  for (const auto& [topic, s] : subscriptions_) n += s.queue.size();
  return n;
}

}  // namespace holonav::bridge
