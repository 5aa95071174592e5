#pragma once
// geometry_msgs/Pose as JSON:
//   {"position": {"x": .., "y": .., "z": ..}, "orientation": {"x": .., "y": .., "z": .., "w": ..}}
// Rules: every number finite; the quaternion's norm within 1e-3 of 1 (then normalised), else
// an error. Extra keys are ignored, integers are accepted where floats are expected.

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <string>

#include "common/result.h"

namespace holonav::io {

/// Maximum |‖q‖ − 1| accepted; smaller deviations are normalised away.
inline constexpr double kQuaternionNormTolerance = 1e-3;

/// Parses a Pose; `where` names it in error messages ("stations[2].world_T_device").
Result<Eigen::Isometry3d> PoseFromJson(const nlohmann::json& j, const std::string& where);

/// A Pose with a canonical quaternion sign (w >= 0).
nlohmann::json PoseToJson(const Eigen::Isometry3d& a_T_b);

/// A 3-vector as a JSON array [x, y, z], and back (finite, exactly 3 numbers).
nlohmann::json VectorToJson(const Eigen::Vector3d& v);
Result<Eigen::Vector3d> VectorFromJson(const nlohmann::json& j, const std::string& where);

}  // namespace holonav::io
