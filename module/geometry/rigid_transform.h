#pragma once
// Rigid transforms named by frames.
//
// Convention (method.md §1, used everywhere in HoloNav): `a_T_b` is the pose of frame b in
// frame a; it maps a point from b to a, `p_a = a_T_b * p_b`, and composes as
// `a_T_c = a_T_b * b_T_c`. Transforms are Eigen::Isometry3d; rotations are unit quaternions
// (Hamilton, as Eigen and ROS). Units: metres, radians, seconds.

#include <Eigen/Geometry>
#include <optional>
#include <vector>

namespace holonav::geometry {

using Eigen::Isometry3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

/// a_T_b from a translation (b's origin in a) and a rotation (b's axes in a).
Isometry3d MakeTransform(const Vector3d& a_t_b, const Quaterniond& a_q_b);

/// A pure translation / a pure rotation.
Isometry3d Translation(double x, double y, double z);
Isometry3d RotationX(double angle_rad);
Isometry3d RotationY(double angle_rad);
Isometry3d RotationZ(double angle_rad);

/// Planar pose (x, y, yaw about z) as a 3D transform; z = 0.
Isometry3d FromPlanar(double x, double y, double yaw_rad);
/// The pose on the floor (x, y, yaw) of a transform of a gravity-aligned frame a: the inverse
/// of FromPlanar for planar transforms. Yaw is YawOnFloor's, 0 when b's x axis is vertical.
Vector3d ToPlanar(const Isometry3d& a_T_b);
/// A transform from ALMotion's layout: a 4x4 matrix as 16 numbers, row-major (the last row is
/// not read). Throws std::out_of_range for fewer than 12 numbers (a programmer error).
Isometry3d FromRowMajor(const std::vector<double>& row_major);

/// The rotation part as a unit quaternion with w >= 0 (a canonical sign).
Quaterniond RotationOf(const Isometry3d& a_T_b);

/// Exponential map: rotation vector (axis * angle, rad) -> unit quaternion. Exact near 0.
Quaterniond FromRotationVector(const Vector3d& axis_angle);

/// Logarithm: unit quaternion -> rotation vector (axis * angle), angle in [0, pi].
Vector3d ToRotationVector(const Quaterniond& q);

/// The angle (rad, [0, pi]) of the rotation taking a to b, i.e. of a^-1 b.
double AngleBetween(const Quaterniond& a, const Quaterniond& b);

/// [v]x: Skew(v) w = v x w.
Eigen::Matrix3d Skew(const Vector3d& v);

/// Interpolates between two poses: lerp on the translation, slerp (shortest arc) on the
/// rotation. s = 0 gives a, s = 1 gives b; s outside [0, 1] extrapolates.
Isometry3d Interpolate(const Isometry3d& a, const Isometry3d& b, double s);

/// A pose with a time stamp (seconds on a named clock; the caller knows which).
struct StampedTransform {
  double stamp = 0.0;
  Isometry3d a_T_b = Isometry3d::Identity();
};

/// The pose at `stamp` between two stamped poses (before.stamp <= after.stamp expected).
/// Equal stamps return `before`.
Isometry3d InterpolateStamped(const StampedTransform& before, const StampedTransform& after,
                              double stamp);

/// The minimal rotation taking unit direction `from` onto `to` (axis from x to, angle
/// between them). Inputs need not be normalised but must be non-zero. Parallel input gives
/// the identity; anti-parallel input gives a half turn about an axis orthogonal to `from`
/// (deterministic: the one orthogonal to the coordinate axis least aligned with `from`).
Quaterniond MinimalRotation(const Vector3d& from, const Vector3d& to);

/// Yaw (rad, (-pi, pi]) of frame b's x axis projected onto the floor plane of frame a (a is
/// gravity-aligned, z up). Empty when the x axis is within 1e-6 of vertical.
std::optional<double> YawOnFloor(const Isometry3d& a_T_b);

/// Wraps an angle to (-pi, pi].
double WrapAngle(double angle_rad);

/// Average of a set of poses of the same frame pair: arithmetic mean of the translations,
/// rotation by the quaternion eigenvector method (Markley et al. 2007: the eigenvector of
/// sum q q^T with the largest eigenvalue, independent of the quaternions' signs).
/// Empty for an empty set.
std::optional<Isometry3d> AveragePoses(const std::vector<Isometry3d>& a_T_b_samples);

}  // namespace holonav::geometry
