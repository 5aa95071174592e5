#include "protocol/rosapi.h"

#include <cmath>
#include <map>

namespace holonav::bridge {

using nlohmann::json;

namespace {

/// The ROS 1 definitions (field lines only) of the types the bridge carries.
const std::map<std::string, std::pair<std::string, std::vector<std::string>>>& Definitions() {
  // type -> (its fields, the types it uses, in the order gendeps lists them)
  static const std::map<std::string, std::pair<std::string, std::vector<std::string>>> kDefs = {
      {"std_msgs/Header", {"uint32 seq\ntime stamp\nstring frame_id", {}}},
      {"std_msgs/String", {"string data", {}}},
      {"geometry_msgs/Point", {"float64 x\nfloat64 y\nfloat64 z", {}}},
      {"geometry_msgs/Vector3", {"float64 x\nfloat64 y\nfloat64 z", {}}},
      {"geometry_msgs/Quaternion", {"float64 x\nfloat64 y\nfloat64 z\nfloat64 w", {}}},
      {"geometry_msgs/Pose",
       {"geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation",
        {"geometry_msgs/Point", "geometry_msgs/Quaternion"}}},
      {"geometry_msgs/PoseStamped",
       {"std_msgs/Header header\ngeometry_msgs/Pose pose",
        {"std_msgs/Header", "geometry_msgs/Pose", "geometry_msgs/Point",
         "geometry_msgs/Quaternion"}}},
      {"geometry_msgs/Transform",
       {"geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation",
        {"geometry_msgs/Vector3", "geometry_msgs/Quaternion"}}},
      {"geometry_msgs/TransformStamped",
       {"std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform",
        {"std_msgs/Header", "geometry_msgs/Transform", "geometry_msgs/Vector3",
         "geometry_msgs/Quaternion"}}},
      {"tf2_msgs/TFMessage",
       {"geometry_msgs/TransformStamped[] transforms",
        {"geometry_msgs/TransformStamped", "std_msgs/Header", "geometry_msgs/Transform",
         "geometry_msgs/Vector3", "geometry_msgs/Quaternion"}}},
      {"shape_msgs/Plane", {"float64[4] coef", {}}},
      {"shape_msgs/MeshTriangle", {"uint32[3] vertex_indices", {}}},
      {"shape_msgs/Mesh",
       {"shape_msgs/MeshTriangle[] triangles\ngeometry_msgs/Point[] vertices",
        {"shape_msgs/MeshTriangle", "geometry_msgs/Point"}}},
      {"nav_msgs/Path",
       {"std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses",
        {"std_msgs/Header", "geometry_msgs/PoseStamped", "geometry_msgs/Pose",
         "geometry_msgs/Point", "geometry_msgs/Quaternion"}}},
      {"nav_msgs/GridCells",
       {"std_msgs/Header header\nfloat32 cell_width\nfloat32 cell_height\ngeometry_msgs/Point[] "
        "cells",
        {"std_msgs/Header", "geometry_msgs/Point"}}},
      {"nav_msgs/MapMetaData",
       {"time map_load_time\nfloat32 resolution\nuint32 width\nuint32 height\n"
        "geometry_msgs/Pose origin",
        {"geometry_msgs/Pose", "geometry_msgs/Point", "geometry_msgs/Quaternion"}}},
      {"nav_msgs/OccupancyGrid",
       {"std_msgs/Header header\nnav_msgs/MapMetaData info\nint8[] data",
        {"std_msgs/Header", "nav_msgs/MapMetaData", "geometry_msgs/Pose", "geometry_msgs/Point",
         "geometry_msgs/Quaternion"}}},
  };
  return kDefs;
}

const char* const kServices[] = {
    "/rosapi/topics",   "/rosapi/topic_type", "/rosapi/topics_and_raw_types",
    "/rosapi/services", "/rosapi/nodes",      "/rosapi/get_time"};

}  // namespace

const std::vector<std::pair<std::string, std::string>>& BridgeTopics() {
  static const std::vector<std::pair<std::string, std::string>> kTopics = {
      {"/hololens/pose", "geometry_msgs/PoseStamped"},
      {"/hololens/floor", "shape_msgs/Plane"},
      {"/hololens/tracking", "std_msgs/String"},
      {"/hololens/mesh", "shape_msgs/Mesh"},
      {"/holonav/device_pose", "geometry_msgs/PoseStamped"},
      {"/holonav/foot_pose", "geometry_msgs/PoseStamped"},
      {"/holonav/path", "nav_msgs/Path"},
      {"/holonav/obstacles", "nav_msgs/GridCells"},
      {"/holonav/status", "std_msgs/String"},
      {"/map", "nav_msgs/OccupancyGrid"},
      {"/tf", "tf2_msgs/TFMessage"},
  };
  return kTopics;
}

std::string MessageDefinition(const std::string& type) {
  const auto& defs = Definitions();
  const auto it = defs.find(type);
  if (it == defs.end()) return "";
  std::string text = it->second.first + "\n";
  for (const std::string& dep : it->second.second) {
    text += "================================================================================\n";
    text += "MSG: " + dep + "\n" + defs.at(dep).first + "\n";
  }
  return text;
}

Result<json> CallRosapi(const std::string& service, const json& args, double now_s) {
  json topics = json::array(), types = json::array();
  for (const auto& [topic, type] : BridgeTopics()) {
    topics.push_back(topic);
    types.push_back(type);
  }
  if (service == "/rosapi/topics") return json{{"topics", topics}, {"types", types}};
  if (service == "/rosapi/topic_type") {
    if (!args.is_object() || !args.contains("topic") || !args["topic"].is_string())
      return Error{"/rosapi/topic_type: args.topic must be a string"};
    for (const auto& [topic, type] : BridgeTopics()) {
      if (topic == args["topic"]) return json{{"type", type}};
    }
    return json{{"type", ""}};
  }
  if (service == "/rosapi/topics_and_raw_types") {
    json full = json::array();
    for (const auto& [topic, type] : BridgeTopics()) full.push_back(MessageDefinition(type));
    return json{{"topics", topics}, {"types", types}, {"typedefs_full_text", full}};
  }
  if (service == "/rosapi/services") {
    json list = json::array();
    for (const char* s : kServices) list.push_back(s);
    return json{{"services", list}};
  }
  if (service == "/rosapi/nodes") return json{{"nodes", json::array({"/holonav"})}};
  if (service == "/rosapi/get_time") {
    const double secs = std::floor(now_s);
    return json{{"time",
                 {{"secs", static_cast<long long>(secs)},
                  {"nsecs", static_cast<long long>((now_s - secs) * 1e9)}}}};
  }
  return Error{"no service " + service +
               " on this bridge (it answers /rosapi/topics, "
               "/rosapi/topic_type, /rosapi/topics_and_raw_types, /rosapi/services, "
               "/rosapi/nodes and /rosapi/get_time)"};
}

}  // namespace holonav::bridge
