#pragma once
// Pepper's kinematic chain from its URDF (pepper_description, the facts quoted in the
// foundation issue). torso = base_link; foot = base_footprint, on the floor, x forward, z up.
//
//   torso_T_head = T(-0.038, 0, 0.1699) · Rz(HeadYaw) · Ry(HeadPitch)      (Neck at HeadYaw)
//   torso_T_foot = T(0, 0, -0.139) · Rx(HipRoll) · T(0, 0, -0.079) · Ry(HipPitch)
//                  · T(0, 0, -0.268) · Ry(KneePitch) · T(0, 0, -0.334)
//
// At zero angles the torso is 0.820 m and the head origin 0.9899 m above the floor.

#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>

namespace holonav::sim {

enum Joint : int { kHeadYaw = 0, kHeadPitch, kHipRoll, kHipPitch, kKneePitch, kNumJoints };

struct JointSpec {
  const char* name;
  double min_rad;
  double max_rad;
  double max_speed_rad_s;
};

/// Limits from the URDF. The leg joints' speeds are not given in the issue; 2.0 rad/s is
/// below Pepper's documented leg joint speeds and only matters for leg commands.
inline constexpr std::array<JointSpec, kNumJoints> kJointSpecs = {{
    {"HeadYaw", -2.08567, 2.08567, 7.33998},
    {"HeadPitch", -0.706858, 0.637045, 9.22756},
    {"HipRoll", -0.514872, 0.514872, 2.0},
    {"HipPitch", -1.03847, 1.03847, 2.0},
    {"KneePitch", -0.514872, 0.514872, 2.0},
}};

using JointAngles = std::array<double, kNumJoints>;

/// The joint index for a NAOqi joint name; empty for an unknown name.
std::optional<Joint> JointFromName(const std::string& name);

/// Clamps each angle to its joint's limits.
JointAngles ClampToLimits(const JointAngles& q);

Eigen::Isometry3d TorsoTHead(const JointAngles& q);
Eigen::Isometry3d TorsoTFoot(const JointAngles& q);
/// head_T_foot = torso_T_head^-1 · torso_T_foot.
Eigen::Isometry3d HeadTFoot(const JointAngles& q);

}  // namespace holonav::sim
