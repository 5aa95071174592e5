#pragma once
// The on-line position adjustment of method.md §3. The robot stands upright on a level floor,
// so the foot's z axis and the world's vertical agree; the rotation that makes them agree in
// the device frame is inserted between the device and the robot, every cycle:
//   1. n'_device = R_device_head R_head_foot e_z          (predicted up, from the robot chain)
//   2. n_device  = R_world_device^-1 e_z                   (measured up, gravity-aligned world)
//   3. R_add     = the minimal rotation taking n'_device onto n_device
//   4. R_device_foot = R_add R_device_head R_head_foot,
//      p_foot_device = t_device_head + R_add R_device_head t_head_foot
// Only the tilt is corrected; a rotation error about the vertical remains (it acts on the short
// horizontal head-to-foot offset, and on the heading).

#include <Eigen/Geometry>
#include <optional>

namespace holonav::localization {

/// device_T_foot corrected by R_add. `up_in_device` is the measured up direction (unit).
/// When the two directions already agree (or are opposite: a broken input), the minimal
/// rotation is guarded and never NaN.
/// The paper turns the chain about the head origin (step 4 above): right when the tilt error
/// is in the mount or the head joints. `pivot_in_foot`, when given, turns it about that point
/// of the robot instead (foot frame): for a robot whose compliance is lower down (Pepper's
/// torso sways at the hip, 0.602 m above the footprint), the part of the chain above the pivot
/// is kept as the encoders say and only the part below it is turned.
Eigen::Isometry3d FloorCorrectedDeviceTFoot(
    const Eigen::Isometry3d& device_T_head, const Eigen::Isometry3d& head_T_foot,
    const Eigen::Vector3d& up_in_device,
    const std::optional<Eigen::Vector3d>& pivot_in_foot = std::nullopt);

/// The angle (rad) of R_add: how much tilt the correction removed.
double FloorCorrectionAngle(const Eigen::Isometry3d& device_T_head,
                            const Eigen::Isometry3d& head_T_foot,
                            const Eigen::Vector3d& up_in_device);

}  // namespace holonav::localization
