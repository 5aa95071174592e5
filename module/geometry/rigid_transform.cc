#include "geometry/rigid_transform.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>

namespace holonav::geometry {

Isometry3d MakeTransform(const Vector3d& a_t_b, const Quaterniond& a_q_b) {
  Isometry3d a_T_b = Isometry3d::Identity();
  a_T_b.linear() = a_q_b.normalized().toRotationMatrix();
  a_T_b.translation() = a_t_b;
  return a_T_b;
}

Isometry3d Translation(double x, double y, double z) {
  return MakeTransform(Vector3d(x, y, z), Quaterniond::Identity());
}

Isometry3d RotationX(double angle_rad) {
  return MakeTransform(Vector3d::Zero(),
                       Quaterniond(Eigen::AngleAxisd(angle_rad, Vector3d::UnitX())));
}

Isometry3d RotationY(double angle_rad) {
  return MakeTransform(Vector3d::Zero(),
                       Quaterniond(Eigen::AngleAxisd(angle_rad, Vector3d::UnitY())));
}

Isometry3d RotationZ(double angle_rad) {
  return MakeTransform(Vector3d::Zero(),
                       Quaterniond(Eigen::AngleAxisd(angle_rad, Vector3d::UnitZ())));
}

Isometry3d FromPlanar(double x, double y, double yaw_rad) {
  Isometry3d a_T_b = RotationZ(yaw_rad);
  a_T_b.translation() = Vector3d(x, y, 0.0);
  return a_T_b;
}

Vector3d ToPlanar(const Isometry3d& a_T_b) {
  return Vector3d(a_T_b.translation().x(), a_T_b.translation().y(),
                  YawOnFloor(a_T_b).value_or(0.0));
}

Isometry3d FromRowMajor(const std::vector<double>& row_major) {
  Isometry3d a_T_b = Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) a_T_b.matrix()(r, c) = row_major.at(4 * r + c);
  }
  return a_T_b;
}

Quaterniond RotationOf(const Isometry3d& a_T_b) {
  Quaterniond q(a_T_b.rotation());
  q.normalize();
  if (q.w() < 0.0) q.coeffs() *= -1.0;
  return q;
}

Quaterniond FromRotationVector(const Vector3d& axis_angle) {
  const double angle = axis_angle.norm();
  if (angle < 1e-12) {
    // First-order expansion; exact to machine precision at this size.
    return Quaterniond(1.0, 0.5 * axis_angle.x(), 0.5 * axis_angle.y(), 0.5 * axis_angle.z())
        .normalized();
  }
  return Quaterniond(Eigen::AngleAxisd(angle, axis_angle / angle));
}

Vector3d ToRotationVector(const Quaterniond& q_in) {
  Quaterniond q = q_in.normalized();
  if (q.w() < 0.0) q.coeffs() *= -1.0;  // angle in [0, pi]
  const double sin_half = q.vec().norm();
  if (sin_half < 1e-12) return 2.0 * q.vec();  // small angle: 2 * vec
  const double angle = 2.0 * std::atan2(sin_half, q.w());
  return q.vec() * (angle / sin_half);
}

Eigen::Matrix3d Skew(const Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

double AngleBetween(const Quaterniond& a, const Quaterniond& b) {
  return ToRotationVector(a.conjugate() * b).norm();
}

Isometry3d Interpolate(const Isometry3d& a, const Isometry3d& b, double s) {
  const Quaterniond qa = RotationOf(a);
  Quaterniond qb = RotationOf(b);
  if (qa.dot(qb) < 0.0) qb.coeffs() *= -1.0;  // shortest arc
  // Slerp via the rotation vector so that s outside [0, 1] extrapolates correctly.
  const Quaterniond delta = qa.conjugate() * qb;
  const Quaterniond q = qa * FromRotationVector(s * ToRotationVector(delta));
  const Vector3d t = (1.0 - s) * a.translation() + s * b.translation();
  return MakeTransform(t, q);
}

Isometry3d InterpolateStamped(const StampedTransform& before, const StampedTransform& after,
                              double stamp) {
  const double span = after.stamp - before.stamp;
  if (!(std::abs(span) > 0.0)) return before.a_T_b;
  return Interpolate(before.a_T_b, after.a_T_b, (stamp - before.stamp) / span);
}

Quaterniond MinimalRotation(const Vector3d& from, const Vector3d& to) {
  assert(from.norm() > 0.0 && to.norm() > 0.0);
  const Vector3d a = from.normalized();
  const Vector3d b = to.normalized();
  const double cos_angle = std::clamp(a.dot(b), -1.0, 1.0);
  const Vector3d axis = a.cross(b);
  const double sin_angle = axis.norm();
  if (sin_angle < 1e-12) {
    if (cos_angle > 0.0) return Quaterniond::Identity();
    // Anti-parallel: half turn about an axis orthogonal to a.
    Eigen::Index least = 0;
    a.cwiseAbs().minCoeff(&least);
    const Vector3d ortho = a.cross(Vector3d::Unit(least)).normalized();
    return Quaterniond(Eigen::AngleAxisd(M_PI, ortho));
  }
  return Quaterniond(Eigen::AngleAxisd(std::atan2(sin_angle, cos_angle), axis / sin_angle));
}

std::optional<double> YawOnFloor(const Isometry3d& a_T_b) {
  const Vector3d x_axis = a_T_b.linear().col(0);
  if (std::hypot(x_axis.x(), x_axis.y()) < 1e-6) return std::nullopt;
  return std::atan2(x_axis.y(), x_axis.x());
}

double WrapAngle(double angle_rad) {
  double wrapped = std::remainder(angle_rad, 2.0 * M_PI);  // [-pi, pi]
  if (wrapped <= -M_PI) wrapped += 2.0 * M_PI;
  return wrapped;
}

std::optional<Isometry3d> AveragePoses(const std::vector<Isometry3d>& a_T_b_samples) {
  if (a_T_b_samples.empty()) return std::nullopt;
  Vector3d t_sum = Vector3d::Zero();
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  for (const Isometry3d& a_T_b : a_T_b_samples) {
    t_sum += a_T_b.translation();
    const Eigen::Vector4d q = RotationOf(a_T_b).coeffs();
    m += q * q.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(m);
  const Eigen::Vector4d q_mean = solver.eigenvectors().col(3);  // largest eigenvalue last
  const Quaterniond rotation(q_mean(3), q_mean(0), q_mean(1), q_mean(2));  // coeffs are xyzw
  return MakeTransform(t_sum / static_cast<double>(a_T_b_samples.size()), rotation);
}

}  // namespace holonav::geometry
