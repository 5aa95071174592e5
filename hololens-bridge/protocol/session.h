#pragma once
// One rosbridge v2 client, as the server sees it, without the socket: text in, text out.
// Ops: auth, advertise, unadvertise, publish, subscribe (throttle_rate ms, queue_length),
// unsubscribe, call_service (the rosapi services in rosapi.h: a service_response with result
// true, or false and a reason, never silence). Every field value rosbridge v2 allows is taken
// with rosbridge's meaning: queue_length and throttle_rate 0, compression "none", latch and
// queue_size on advertise, fragment_size (messages are never fragmented: a websocket message
// carries any size), ids, extra keys, integers for floats. Anything else gets {"op": "status",
// "level": "error", "msg": ...} and the session goes on. Unpaired clients may not publish,
// subscribe or call services.
// Dialect: a client that sends ROS 2 stamps (sec, nanosec) or ROS 2 type names
// ("pkg/msg/Type") gets ROS 2 stamps back (Ros2()); otherwise ROS 1 (secs, nsecs).
// Topics in: /hololens/pose (geometry_msgs/PoseStamped), /hololens/floor (shape_msgs/Plane),
// /hololens/tracking (std_msgs/String), /hololens/mesh (shape_msgs/Mesh). Topics out:
// /holonav/device_pose, /holonav/foot_pose, /holonav/path, /holonav/obstacles (nav_msgs/GridCells:
// what the robot's sensors see that the map does not have), /holonav/status, /map (latched:
// the newest message is sent on subscribe), /tf.
// Limits: per-topic message size (poses 64 KiB, mesh 32 MiB); stamps going backwards and
// non-finite or non-unit poses are dropped and counted.
// Outgoing messages wait in their subscription's queue until the socket can take one
// (TakeNext); a subscription keeps at most queue_length of them, the oldest dropped first
// (rosbridge's meaning). queue_length 0, rosbridge's default ("no buffering"), keeps only the
// newest message.

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "geometry/triangle_mesh.h"
#include "protocol/messages.h"

namespace holonav::bridge {

/// What a session hands to the rest of the robot.
struct Inbound {
  enum class Kind { kDevicePose, kFloor, kTracking, kMesh } kind;
  PoseStamped pose;                                     ///< kDevicePose
  Eigen::Vector4d floor = Eigen::Vector4d(0, 0, 1, 0);  ///< kFloor: a, b, c, d (unit normal)
  TrackingState tracking = TrackingState::kUnavailable;
  geometry::TriangleMesh mesh;
  /// When the server finished reading the frame (steady clock, seconds; 0 outside a server).
  double frame_received_s = 0.0;
};

struct SessionCounters {
  std::size_t received = 0, accepted = 0, rejected = 0, oversized = 0, backwards = 0,
              unauthorised = 0, dropped_out = 0;
};

/// Checks a token or pairing code for a session (the server's Pairing behind it).
struct Access {
  std::function<bool(const std::string& token)> check_token;
  /// The token for a pairing code, or why not ("wrong pairing code", "no pairing code is valid
  /// now: ...", "too many failed attempts ...").
  std::function<Result<std::string>(const std::string& code)> exchange_code;
  /// Asked before a session may publish /hololens/*: true when no other session does.
  std::function<bool(const void* session)> claim_device;
  /// A latched topic's newest message body (sent at once to a new subscriber), if any.
  std::function<std::optional<nlohmann::json>(const std::string& topic)> latched;
  /// The clock of the bridge's stamps (seconds), for /rosapi/get_time; unset: the wall clock.
  std::function<double()> ros_time;
};

class Session {
 public:
  Session(Access access, bool authorised);

  /// One message from the client; returns the replies to send it at once.
  std::vector<std::string> Handle(const std::string& text, double now);
  /// Inbound data accepted since the last call.
  std::vector<Inbound> TakeInbound();
  /// Offers an outgoing message on a topic; queued if the client subscribes (and throttling
  /// allows). `msg` is the message body.
  void Offer(const std::string& topic, const nlohmann::json& msg, double now);
  /// The same with the whole publish message already serialised (PublishMessage): a broadcast
  /// to many sessions serialises once.
  void OfferSerialised(const std::string& topic, const std::string& publish_message, double now);
  static std::string PublishMessage(const std::string& topic, const nlohmann::json& msg);
  /// The oldest outgoing publish message waiting in any subscription, removed from its queue;
  /// none when nothing waits. The server calls it each time the socket is free.
  std::optional<std::string> TakeNext();
  /// Every waiting message, oldest first (TakeNext until none).
  std::vector<std::string> TakeOutgoing();
  /// Messages waiting in all subscriptions.
  std::size_t Pending() const;

  bool Authorised() const { return authorised_; }
  /// The client speaks ROS 2 (see above): give it ToRos2Stamps of every message.
  bool Ros2() const { return ros2_; }
  bool PublishesDevice() const { return device_claimed_; }
  const SessionCounters& Counters() const { return counters_; }

  static std::size_t MaxMessageBytes(const std::string& topic);

 private:
  struct Subscription {
    double throttle_s = 0.0;
    std::size_t queue_length = 1;  ///< at least 1 (0 asked: the newest only)
    double last_sent = -1e300;
    std::deque<std::pair<std::uint64_t, std::string>> queue;  ///< (order offered, message)
  };
  std::string Status(const std::string& level, const std::string& message,
                     const nlohmann::json& id) const;
  std::vector<std::string> Publish(const nlohmann::json& j, const nlohmann::json& id);
  std::string CallService(const nlohmann::json& j, const nlohmann::json& id);
  void NoteDialect(const nlohmann::json& j);

  Access access_;
  bool authorised_;
  bool device_claimed_ = false;
  bool ros2_ = false;
  std::map<std::string, std::string> advertised_;  ///< topic -> type
  std::map<std::string, Subscription> subscriptions_;
  std::vector<Inbound> inbound_;
  double last_pose_stamp_ = -1e300;
  std::uint64_t offered_ = 0;  ///< messages offered so far: their order across subscriptions
  SessionCounters counters_;
};

}  // namespace holonav::bridge
