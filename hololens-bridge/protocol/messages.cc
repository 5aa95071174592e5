#include "protocol/messages.h"

#include <cmath>

#include "io/json_fields.h"
#include "io/pose_json.h"

namespace holonav::bridge {

using nlohmann::json;

Eigen::Vector3d UnityToRos(const Eigen::Vector3d& u) { return {u.z(), -u.x(), u.y()}; }

Eigen::Quaterniond UnityToRos(const Eigen::Quaterniond& u) {
  // (x, y, z, w) -> (-qz, qx, -qy, qw); Eigen's constructor takes w first.
  return Eigen::Quaterniond(u.w(), -u.z(), u.x(), -u.y());
}

Eigen::Vector3d RosToUnity(const Eigen::Vector3d& r) { return {-r.y(), r.z(), r.x()}; }

Eigen::Quaterniond RosToUnity(const Eigen::Quaterniond& r) {
  // The inverse of (x, y, z, w) -> (-z, x, -y, w): (x, y, z, w) -> (y, -z, -x, w).
  return Eigen::Quaterniond(r.w(), r.y(), -r.z(), -r.x());
}

Result<double> StampFromJson(const json& stamp, const std::string& where) {
  if (!stamp.is_object()) return Error{where + ": not an object"};
  const bool ros1 = stamp.contains("secs");
  const char* seconds_key = ros1 ? "secs" : "sec";
  const char* nanos_key = ros1 ? "nsecs" : "nanosec";
  auto seconds = io::FiniteNumber(stamp, seconds_key, where);
  if (!seconds) return Error{seconds.error()};
  double nanos = 0.0;
  if (stamp.contains(nanos_key)) {
    auto n = io::FiniteNumber(stamp, nanos_key, where);
    if (!n) return Error{n.error()};
    if (*n < 0.0 || *n >= 1e9) return Error{io::FieldPath(where, nanos_key) + ": not in [0, 1e9)"};
    nanos = *n;
  }
  if (*seconds < 0.0) return Error{io::FieldPath(where, seconds_key) + ": negative"};
  return *seconds + 1e-9 * nanos;
}

Result<PoseStamped> PoseStampedFromJson(const json& msg) {
  if (!msg.is_object()) return Error{"msg: not a geometry_msgs/PoseStamped object"};
  PoseStamped out;
  if (!msg.contains("header") || !msg["header"].is_object()) return Error{"msg.header: missing"};
  const json& header = msg["header"];
  if (!header.contains("stamp")) return Error{"msg.header.stamp: missing"};
  auto stamp = StampFromJson(header["stamp"], "msg.header.stamp");
  if (!stamp) return Error{stamp.error()};
  out.stamp_s = *stamp;
  if (header.contains("frame_id")) {
    if (!header["frame_id"].is_string()) return Error{"msg.header.frame_id: not a string"};
    out.frame_id = header["frame_id"].get<std::string>();
  }
  if (!msg.contains("pose")) return Error{"msg.pose: missing"};
  auto pose = io::PoseFromJson(msg["pose"], "msg.pose");
  if (!pose) return Error{pose.error()};
  if (out.frame_id == kUnityRawFrame) {
    Eigen::Isometry3d ros = Eigen::Isometry3d::Identity();
    ros.linear() = UnityToRos(Eigen::Quaterniond(pose->rotation())).toRotationMatrix();
    ros.translation() = UnityToRos(Eigen::Vector3d(pose->translation()));
    out.world_T_device = ros;
  } else {
    out.world_T_device = *pose;
  }
  return out;
}

json PoseStampedToJson(const PoseStamped& pose) {
  const double secs = std::floor(pose.stamp_s);
  return {{"header",
           {{"stamp",
             {{"secs", static_cast<long long>(secs)},
              {"nsecs", static_cast<long long>((pose.stamp_s - secs) * 1e9)}}},
            {"frame_id",
             pose.frame_id == kUnityRawFrame || pose.frame_id.empty() ? "world" : pose.frame_id}}},
          {"pose", io::PoseToJson(pose.world_T_device)}};
}

json HeaderJson(double stamp_s, const std::string& frame_id) {
  const double secs = std::floor(stamp_s);
  return {{"stamp",
           {{"secs", static_cast<long long>(secs)},
            {"nsecs", static_cast<long long>((stamp_s - secs) * 1e9)}}},
          {"frame_id", frame_id}};
}

json ToRos2Stamps(const json& msg) {
  if (msg.is_array()) {
    json out = json::array();
    for (const json& item : msg) out.push_back(ToRos2Stamps(item));
    return out;
  }
  if (!msg.is_object()) return msg;
  if (msg.size() == 2 && msg.contains("secs") && msg.contains("nsecs"))
    return {{"sec", msg["secs"]}, {"nanosec", msg["nsecs"]}};
  json out = json::object();
  for (auto it = msg.begin(); it != msg.end(); ++it) {
    if (it.key() == "seq" && msg.contains("stamp") && msg.contains("frame_id")) continue;
    out[it.key()] = ToRos2Stamps(it.value());
  }
  return out;
}

json PathToJson(double stamp_s, const std::vector<Eigen::Vector2d>& path_in_map) {
  json poses = json::array();
  for (const Eigen::Vector2d& p : path_in_map) {
    poses.push_back({{"header", HeaderJson(stamp_s, "map")},
                     {"pose",
                      {{"position", {{"x", p.x()}, {"y", p.y()}, {"z", 0.0}}},
                       {"orientation", {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}, {"w", 1.0}}}}}});
  }
  return {{"header", HeaderJson(stamp_s, "map")}, {"poses", poses}};
}

json StringToJson(const std::string& data) { return {{"data", data}}; }

json GridCellsToJson(double stamp_s, double cell_size_m,
                     const std::vector<Eigen::Vector2d>& centres_in_map) {
  json cells = json::array();
  for (const Eigen::Vector2d& c : centres_in_map)
    cells.push_back({{"x", c.x()}, {"y", c.y()}, {"z", 0.0}});
  return {{"header", HeaderJson(stamp_s, "map")},
          {"cell_width", cell_size_m},
          {"cell_height", cell_size_m},
          {"cells", cells}};
}

json OccupancyGridToJson(double stamp_s, int width, int height, double resolution,
                         const Eigen::Vector3d& origin, const std::vector<std::int8_t>& cells) {
  Eigen::Isometry3d origin_pose = Eigen::Isometry3d::Identity();
  origin_pose.translation() = Eigen::Vector3d(origin.x(), origin.y(), 0.0);
  origin_pose.linear() = Eigen::AngleAxisd(origin.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  json data = json::array();
  for (std::int8_t c : cells) data.push_back(static_cast<int>(c));
  json header = HeaderJson(stamp_s, "map");
  return {{"header", header},
          {"info",
           {{"map_load_time", header["stamp"]},
            {"resolution", resolution},
            {"width", width},
            {"height", height},
            {"origin", io::PoseToJson(origin_pose)}}},
          {"data", std::move(data)}};
}

json TfToJson(double stamp_s, const Eigen::Isometry3d& map_T_odom,
              const Eigen::Isometry3d& odom_T_base_footprint) {
  auto transform = [&](const std::string& parent, const std::string& child,
                       const Eigen::Isometry3d& parent_T_child) {
    const Eigen::Vector3d t = parent_T_child.translation();
    const Eigen::Quaterniond q(parent_T_child.rotation());
    return json{{"header", HeaderJson(stamp_s, parent)},
                {"child_frame_id", child},
                {"transform",
                 {{"translation", {{"x", t.x()}, {"y", t.y()}, {"z", t.z()}}},
                  {"rotation", {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}}}}};
  };
  return {
      {"transforms", json::array({transform("map", "odom", map_T_odom),
                                  transform("odom", "base_footprint", odom_T_base_footprint)})}};
}

namespace {
constexpr std::pair<TrackingState, const char*> kTrackingNames[] = {
    {TrackingState::kPositionalTrackingActive, "PositionalTrackingActive"},
    {TrackingState::kPositionalTrackingActivating, "PositionalTrackingActivating"},
    {TrackingState::kPositionalTrackingInhibited, "PositionalTrackingInhibited"},
    {TrackingState::kOrientationOnly, "OrientationOnly"},
    {TrackingState::kUnavailable, "Unavailable"}};
}  // namespace

Result<TrackingState> TrackingFromJson(const json& msg) {
  auto data = io::String(msg, "data", "msg");
  if (!data) return Error{data.error()};
  for (const auto& [state, name] : kTrackingNames) {
    if (*data == name) return state;
  }
  return Error{"msg.data: unknown tracking state \"" + *data + "\""};
}

const char* TrackingStateName(TrackingState state) {
  for (const auto& [s, name] : kTrackingNames) {
    if (s == state) return name;
  }
  return "Unavailable";
}

bool PositionalTracking(TrackingState state) {
  return state == TrackingState::kPositionalTrackingActive;
}

}  // namespace holonav::bridge
