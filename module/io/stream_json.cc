#include "io/stream_json.h"

#include "io/json_fields.h"
#include "io/pose_json.h"

namespace holonav::io {

using localization::DeviceSample;
using localization::RobotSample;

Result<StreamRecord> ParseStreamLine(const std::string& line) {
  auto parsed = ParseJson(line, "stream line");
  if (!parsed) return Error{parsed.error()};
  const json& j = *parsed;
  auto type = String(j, "type", "");
  if (!type) return Error{type.error()};
  if (*type == "device") {
    DeviceSample sample;
    auto stamp = FiniteNumber(j, "stamp", "device");
    if (!stamp) return Error{stamp.error()};
    auto received = FiniteNumber(j, "received", "device");
    if (!received) return Error{received.error()};
    if (!j.contains("world_T_device")) return Error{"device.world_T_device: missing"};
    auto pose = PoseFromJson(j["world_T_device"], "device.world_T_device");
    if (!pose) return Error{pose.error()};
    auto tracking = String(j, "tracking", "device");
    if (!tracking) return Error{tracking.error()};
    if (*tracking != "ok" && *tracking != "lost") {
      return Error{"device.tracking: \"" + *tracking + "\" is neither \"ok\" nor \"lost\""};
    }
    sample.stamp = *stamp;
    sample.received = *received;
    sample.world_T_device = *pose;
    sample.tracking_ok = *tracking == "ok";
    return StreamRecord{sample};
  }
  if (*type == "robot") {
    RobotSample sample;
    auto stamp = FiniteNumber(j, "stamp", "robot");
    if (!stamp) return Error{stamp.error()};
    for (auto [key, target] : {std::pair{"head_T_foot", &sample.head_T_foot},
                               std::pair{"odom_T_foot", &sample.odom_T_foot}}) {
      const std::string where = std::string("robot.") + key;
      if (!j.contains(key)) return Error{where + ": missing"};
      auto pose = PoseFromJson(j[key], where);
      if (!pose) return Error{pose.error()};
      *target = *pose;
    }
    sample.stamp = *stamp;
    return StreamRecord{sample};
  }
  return Error{"type: unknown record type \"" + *type + "\" (device or robot)"};
}

std::string StreamLine(const DeviceSample& sample) {
  return json{{"type", "device"},
              {"stamp", sample.stamp},
              {"received", sample.received},
              {"world_T_device", PoseToJson(sample.world_T_device)},
              {"tracking", sample.tracking_ok ? "ok" : "lost"}}
      .dump();
}

std::string StreamLine(const RobotSample& sample) {
  return json{{"type", "robot"},
              {"stamp", sample.stamp},
              {"head_T_foot", PoseToJson(sample.head_T_foot)},
              {"odom_T_foot", PoseToJson(sample.odom_T_foot)}}
      .dump();
}

}  // namespace holonav::io
