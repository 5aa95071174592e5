#pragma once
// The ROS messages the companion app sends over rosbridge v2, decoded and validated, and the
// frame conversion ROS# applies to Unity's left-handed, y-up frame.
//   geometry_msgs/PoseStamped with frame_id "unity": REP-103 position (z, -x, y) and
//   quaternion (-qz, qx, -qy, qw); any other frame_id is already REP-103.
//   std_msgs/Header stamps in ROS 1 (secs, nsecs) or ROS 2 (sec, nanosec) form.
// Decoding never throws: bad input is an error naming the field.

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/result.h"
#include "geometry/triangle_mesh.h"

namespace holonav::bridge {

struct PoseStamped {
  double stamp_s = 0.0;  ///< the header's stamp, seconds (device clock)
  std::string frame_id;
  Eigen::Isometry3d world_T_device = Eigen::Isometry3d::Identity();  ///< REP-103
};

/// Unity (left-handed, y up) to REP-103 (right-handed, z up), as ROS# does, and back.
Eigen::Vector3d UnityToRos(const Eigen::Vector3d& unity);
Eigen::Quaterniond UnityToRos(const Eigen::Quaterniond& unity);
Eigen::Vector3d RosToUnity(const Eigen::Vector3d& ros);
Eigen::Quaterniond RosToUnity(const Eigen::Quaterniond& ros);

/// A std_msgs/Header stamp (ROS 1 or ROS 2 keys) in seconds.
Result<double> StampFromJson(const nlohmann::json& stamp, const std::string& where);

Result<PoseStamped> PoseStampedFromJson(const nlohmann::json& msg);
nlohmann::json PoseStampedToJson(const PoseStamped& pose);  ///< REP-103, ROS 1 stamp
/// nav_msgs/Path in the map frame (orientations identity: a holonomic base's waypoints).
nlohmann::json PathToJson(double stamp_s, const std::vector<Eigen::Vector2d>& path_in_map);
/// std_msgs/String.
nlohmann::json StringToJson(const std::string& data);

/// Windows SpatialLocatability names.
enum class TrackingState {
  kPositionalTrackingActive,
  kPositionalTrackingActivating,
  kPositionalTrackingInhibited,
  kOrientationOnly,
  kUnavailable
};
Result<TrackingState> TrackingFromJson(const nlohmann::json& msg);  ///< std_msgs/String
bool PositionalTracking(TrackingState state);
/// The SpatialLocatability name ("PositionalTrackingActive", ...).
const char* TrackingStateName(TrackingState state);

}  // namespace holonav::bridge
