#pragma once
// The ROS messages the companion app sends over rosbridge v2, decoded and validated, and the
// frame conversion ROS# applies to Unity's left-handed, y-up frame.
//   The frame rule (docs/formats.md): geometry_msgs/PoseStamped with frame_id kUnityRawFrame
//   ("holonav_unity", what HoloNav's companion app sends: Unity's raw values) is converted to
//   REP-103, position (z, -x, y) and quaternion (-qz, qx, -qy, qw); any other frame_id (stock
//   ROS#'s "Unity", which converts before sending; "world"; "map") is already REP-103.
//   std_msgs/Header stamps in ROS 1 (secs, nsecs) or ROS 2 (sec, nanosec) form.
// Decoding never throws: bad input is an error naming the field.

#include <Eigen/Geometry>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/result.h"
#include "geometry/triangle_mesh.h"

namespace holonav::bridge {

/// The frame_id of raw Unity values (HoloNav's companion app); see the frame rule above.
inline constexpr const char* kUnityRawFrame = "holonav_unity";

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
/// nav_msgs/GridCells in the map frame: the centres of square cells of `cell_size_m`.
nlohmann::json GridCellsToJson(double stamp_s, double cell_size_m,
                               const std::vector<Eigen::Vector2d>& centres_in_map);
/// nav_msgs/OccupancyGrid in the map frame: row-major cells from the lower-left one (ROS's
/// order), values 0..100 or -1 unknown; `origin` is the lower-left cell's corner (x, y, yaw).
nlohmann::json OccupancyGridToJson(double stamp_s, int width, int height, double resolution,
                                   const Eigen::Vector3d& origin,
                                   const std::vector<std::int8_t>& cells);
/// tf2_msgs/TFMessage with map -> odom -> base_footprint (REP-105): map_T_odom and
/// odom_T_base_footprint, stamped `stamp_s`.
nlohmann::json TfToJson(double stamp_s, const Eigen::Isometry3d& map_T_odom,
                        const Eigen::Isometry3d& odom_T_base_footprint);
/// A std_msgs/Header in ROS 1 form (secs, nsecs; no seq).
nlohmann::json HeaderJson(double stamp_s, const std::string& frame_id);
/// The same message with ROS 2 stamps: every {"secs", "nsecs"} object becomes
/// {"sec", "nanosec"}, and headers lose ROS 1's "seq" (the dialect of a ROS 2 client).
nlohmann::json ToRos2Stamps(const nlohmann::json& msg);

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
