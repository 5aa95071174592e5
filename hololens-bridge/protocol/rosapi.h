#pragma once
// The rosapi services that rosbridge tools call before anything else (roslibjs' getTopics,
// Foxglove's and rqt-style web tools' topic lists), answered from the bridge's own topics: there
// is no ROS graph behind this bridge, so the answers describe exactly what it serves.
//   /rosapi/topics                 {topics: [...], types: [...]}
//   /rosapi/topic_type             {topic} -> {type} ("" for an unknown topic, as rosapi does)
//   /rosapi/topics_and_raw_types   {topics, types, typedefs_full_text}: each type's definition
//                                  with its dependencies, in gendeps' --cat form (the text a
//                                  client parses to decode the messages)
//   /rosapi/services               {services: [...]}: the ones below
//   /rosapi/nodes                  {nodes: ["/holonav"]}
//   /rosapi/get_time               {time: {secs, nsecs}}: the clock the bridge's stamps use
// Types are written the ROS 1 way ("geometry_msgs/PoseStamped"); any other service is an error
// naming it.

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "common/result.h"

namespace holonav::bridge {

/// Every topic the bridge serves, with its type: the companion app's inputs and the outputs.
const std::vector<std::pair<std::string, std::string>>& BridgeTopics();
/// A message type's definition with its dependencies (gendeps --cat), or "" when unknown.
std::string MessageDefinition(const std::string& type);
/// The answer ("values") of a rosapi service; `now_s` is the bridge's clock, for get_time.
Result<nlohmann::json> CallRosapi(const std::string& service, const nlohmann::json& args,
                                  double now_s);

}  // namespace holonav::bridge
