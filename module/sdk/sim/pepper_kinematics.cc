#include "sdk/sim/pepper_kinematics.h"

#include <algorithm>

#include "geometry/rigid_transform.h"

namespace holonav::sim {

using geometry::RotationX;
using geometry::RotationY;
using geometry::RotationZ;
using geometry::Translation;

std::optional<Joint> JointFromName(const std::string& name) {
  for (int i = 0; i < kNumJoints; ++i) {
    if (name == kJointSpecs[i].name) return static_cast<Joint>(i);
  }
  return std::nullopt;
}

JointAngles ClampToLimits(const JointAngles& q) {
  JointAngles clamped = q;
  for (int i = 0; i < kNumJoints; ++i) {
    clamped[i] = std::clamp(q[i], kJointSpecs[i].min_rad, kJointSpecs[i].max_rad);
  }
  return clamped;
}

Eigen::Isometry3d TorsoTHead(const JointAngles& q) {
  return Translation(-0.038, 0.0, 0.1699) * RotationZ(q[kHeadYaw]) * RotationY(q[kHeadPitch]);
}

Eigen::Isometry3d TorsoTFoot(const JointAngles& q) {
  return Translation(0.0, 0.0, -0.139) * RotationX(q[kHipRoll]) * Translation(0.0, 0.0, -0.079) *
         RotationY(q[kHipPitch]) * Translation(0.0, 0.0, -0.268) * RotationY(q[kKneePitch]) *
         Translation(0.0, 0.0, -0.334);
}

Eigen::Isometry3d HeadTFoot(const JointAngles& q) {
  return TorsoTHead(q).inverse(Eigen::Isometry) * TorsoTFoot(q);
}

}  // namespace holonav::sim
