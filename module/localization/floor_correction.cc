#include "localization/floor_correction.h"

#include <algorithm>
#include <cmath>

#include "geometry/rigid_transform.h"

namespace holonav::localization {

using Eigen::Isometry3d;
using Eigen::Vector3d;

namespace {
Vector3d PredictedUp(const Isometry3d& device_T_head, const Isometry3d& head_T_foot) {
  return device_T_head.rotation() * head_T_foot.rotation() * Vector3d::UnitZ();
}
}  // namespace

Isometry3d FloorCorrectedDeviceTFoot(const Isometry3d& device_T_head, const Isometry3d& head_T_foot,
                                     const Vector3d& up_in_device,
                                     const std::optional<Vector3d>& pivot_in_foot) {
  const Eigen::Matrix3d R_add =
      geometry::MinimalRotation(PredictedUp(device_T_head, head_T_foot), up_in_device)
          .toRotationMatrix();
  const Isometry3d uncorrected = device_T_head * head_T_foot;
  Isometry3d device_T_foot = Isometry3d::Identity();
  device_T_foot.linear() = R_add * uncorrected.rotation();
  if (!pivot_in_foot) {
    // Method.md §3 step 4: p_foot_device = t_device_head + R_add R_device_head t_head_foot.
    device_T_foot.translation() =
        device_T_head.translation() + R_add * device_T_head.rotation() * head_T_foot.translation();
  } else {
    // The same rotation about the pivot: p_foot = p_pivot + R_add (p_foot - p_pivot).
    const Vector3d pivot_device = uncorrected * *pivot_in_foot;
    device_T_foot.translation() = pivot_device + R_add * (uncorrected.translation() - pivot_device);
  }
  return device_T_foot;
}

double FloorCorrectionAngle(const Isometry3d& device_T_head, const Isometry3d& head_T_foot,
                            const Vector3d& up_in_device) {
  const Vector3d a = PredictedUp(device_T_head, head_T_foot).normalized();
  return std::acos(std::clamp(a.dot(up_in_device.normalized()), -1.0, 1.0));
}

}  // namespace holonav::localization
