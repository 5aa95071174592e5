#pragma once
// Ceres cost functors of the off-line calibration (method.md §2), one per equation. The
// unknown is X = head_T_device: a unit quaternion q_X (Eigen storage order x, y, z, w, on
// ceres::EigenQuaternionManifold) and a translation t_X (metres, head frame). Every residual
// is divided by the standard deviation of its term, so the summed squares are a chi-square.

#include <ceres/ceres.h>

#include <Eigen/Geometry>

namespace holonav::calibration {

/// Rotation part of AX = XB (its axis part is eq. 7, k_A = R_X k_B):
///     R_A R_X = R_X R_B
/// residual = Log((R_X R_B)^-1 R_A R_X) / sigma, a rotation vector (3). Small-angle form
/// 2 vec(q) is exact to third order in the (small) error angle.
class RotationConsistencyCost {
 public:
  RotationConsistencyCost(const Eigen::Quaterniond& q_A, const Eigen::Quaterniond& q_B,
                          double sigma_rad)
      : q_A_(q_A), q_B_(q_B), inv_sigma_(1.0 / sigma_rad) {}

  template <typename T>
  bool operator()(const T* q_X_ptr, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_X(q_X_ptr);
    Eigen::Quaternion<T> error = (q_X * q_B_.cast<T>()).conjugate() * q_A_.cast<T>() * q_X;
    if (error.w() < T(0)) error.coeffs() = -error.coeffs();
    for (int i = 0; i < 3; ++i) residual[i] = T(2.0 * inv_sigma_) * error.vec()[i];
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Quaterniond& q_A, const Eigen::Quaterniond& q_B,
                                     double sigma_rad) {
    return new ceres::AutoDiffCostFunction<RotationConsistencyCost, 3, 4>(
        new RotationConsistencyCost(q_A, q_B, sigma_rad));
  }

 private:
  Eigen::Quaterniond q_A_, q_B_;
  double inv_sigma_;
};

/// Eq. (8): the device at station 2 seen from head@1 through the robot and through the device:
///     R_A t_X + t_A = R_X t_B + t_X
/// residual = (R_A t_X + t_A - R_X t_B - t_X) / sigma (3, metres / metres).
class TranslationConsistencyCost {
 public:
  TranslationConsistencyCost(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B, double sigma_m)
      : R_A_(A.rotation()),
        t_A_(A.translation()),
        t_B_(B.translation()),
        inv_sigma_(1.0 / sigma_m) {}

  template <typename T>
  bool operator()(const T* q_X_ptr, const T* t_X_ptr, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_X(q_X_ptr);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_X(t_X_ptr);
    const Eigen::Matrix<T, 3, 1> e =
        R_A_.cast<T>() * t_X + t_A_.cast<T>() - q_X * t_B_.cast<T>() - t_X;
    for (int i = 0; i < 3; ++i) residual[i] = T(inv_sigma_) * e[i];
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B,
                                     double sigma_m) {
    return new ceres::AutoDiffCostFunction<TranslationConsistencyCost, 3, 4, 3>(
        new TranslationConsistencyCost(A, B, sigma_m));
  }

 private:
  Eigen::Matrix3d R_A_;
  Eigen::Vector3d t_A_, t_B_;
  double inv_sigma_;
};

/// Eq. (18), per rotation transition:
///     f1 = |k_A x R_X k_B|
/// residual = (k_A x R_X k_B) / sigma (3; its norm is f1, the sine of the axis misalignment).
class AxisAlignmentCost {
 public:
  AxisAlignmentCost(const Eigen::Vector3d& k_A, const Eigen::Vector3d& k_B, double sigma_rad)
      : k_A_(k_A), k_B_(k_B), inv_sigma_(1.0 / sigma_rad) {}

  template <typename T>
  bool operator()(const T* q_X_ptr, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_X(q_X_ptr);
    const Eigen::Matrix<T, 3, 1> e = k_A_.cast<T>().cross(q_X * k_B_.cast<T>());
    for (int i = 0; i < 3; ++i) residual[i] = T(inv_sigma_) * e[i];
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& k_A, const Eigen::Vector3d& k_B,
                                     double sigma_rad) {
    return new ceres::AutoDiffCostFunction<AxisAlignmentCost, 3, 4>(
        new AxisAlignmentCost(k_A, k_B, sigma_rad));
  }

 private:
  Eigen::Vector3d k_A_, k_B_;
  double inv_sigma_;
};

/// Eq. (19), per height sample (eq. 11: the foot is on the floor, the device h above it):
///     f2 = n_head . (t_X - p_foot_head) - h,   n_head = R_X n_device
/// residual = f2 / sigma (1).
class FloorHeightCost {
 public:
  FloorHeightCost(const Eigen::Vector3d& normal_in_device, const Eigen::Vector3d& p_foot_head,
                  double height_m, double sigma_m)
      : n_device_(normal_in_device),
        p_foot_head_(p_foot_head),
        height_(height_m),
        inv_sigma_(1.0 / sigma_m) {}

  template <typename T>
  bool operator()(const T* q_X_ptr, const T* t_X_ptr, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_X(q_X_ptr);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_X(t_X_ptr);
    const Eigen::Matrix<T, 3, 1> n_head = q_X * n_device_.cast<T>();
    residual[0] = T(inv_sigma_) * (n_head.dot(t_X - p_foot_head_.cast<T>()) - T(height_));
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& normal_in_device,
                                     const Eigen::Vector3d& p_foot_head, double height_m,
                                     double sigma_m) {
    return new ceres::AutoDiffCostFunction<FloorHeightCost, 1, 4, 3>(
        new FloorHeightCost(normal_in_device, p_foot_head, height_m, sigma_m));
  }

 private:
  Eigen::Vector3d n_device_, p_foot_head_;
  double height_;
  double inv_sigma_;
};

/// Eq. (20), per transition: the angle between the two sides of eq. (8), insensitive to a
/// scale mismatch between odometry and SLAM:
///     f3 = |(R_A t_X + t_A) x (R_X t_B + t_X)| / (|R_A t_X + t_A| |R_X t_B + t_X|)
/// residual = the cross product over the norms, / sigma (3; its norm is f3).
class SideAngleCost {
 public:
  SideAngleCost(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B, double sigma_rad)
      : R_A_(A.rotation()),
        t_A_(A.translation()),
        t_B_(B.translation()),
        inv_sigma_(1.0 / sigma_rad) {}

  template <typename T>
  bool operator()(const T* q_X_ptr, const T* t_X_ptr, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_X(q_X_ptr);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_X(t_X_ptr);
    const Eigen::Matrix<T, 3, 1> robot_side = R_A_.cast<T>() * t_X + t_A_.cast<T>();
    const Eigen::Matrix<T, 3, 1> device_side = q_X * t_B_.cast<T>() + t_X;
    const Eigen::Matrix<T, 3, 1> e =
        robot_side.cross(device_side) / (robot_side.norm() * device_side.norm());
    for (int i = 0; i < 3; ++i) residual[i] = T(inv_sigma_) * e[i];
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B,
                                     double sigma_rad) {
    return new ceres::AutoDiffCostFunction<SideAngleCost, 3, 4, 3>(
        new SideAngleCost(A, B, sigma_rad));
  }

 private:
  Eigen::Matrix3d R_A_;
  Eigen::Vector3d t_A_, t_B_;
  double inv_sigma_;
};

}  // namespace holonav::calibration

namespace holonav::calibration {

/// Every station of a calibration whose base did not move shares one odometry frame, so with
/// Y = world_T_odom (constant, unknown) each station satisfies
///     world_T_device_i = Y · odom_T_head_i · X          (B_i = Y A_i X)
/// and every transition (i, j) is AX = XB with A = A_i^-1 A_j, B = B_i^-1 B_j. Each station
/// enters once, so its noise is counted once (the maximum-likelihood form of AX = XB for
/// independent stations). A station with a floor sample also says that the floor normal seen
/// by the device is the head's vertical from the joint encoders (method.md §3, steps 1-2, used
/// off-line: the foot stands on a level floor):
///     R_X n_device = R_head_foot e_z
/// raw residual (8) = [Log(E) (rad), t_E (m), u1 . e, u2 . e (rad)] with E = (Y A_i X)^-1 B_i
/// in the device frame, e = (R_head_foot e_z) x (R_X n_device) and u1, u2 a basis of the plane
/// perpendicular to the head's vertical (e lies in it; 0, 0 without a floor sample).
/// residual = W raw, W the station's square-root information (8 x 8, StationNoise in
/// calibrate.cc): the eight are correlated (an encoder error turns the head, which moves the
/// device's rotation, its position through the lever and the head's vertical together), so they
/// are whitened together. W is read at every evaluation; the solver updates it between rounds.
class StationCost {
 public:
  using Matrix8 = Eigen::Matrix<double, 8, 8>;
  StationCost(const Eigen::Isometry3d& odom_T_head, const Eigen::Isometry3d& world_T_device,
              const Eigen::Vector3d* normal_in_device, const Eigen::Vector3d& up_in_head,
              const Matrix8* sqrt_information)
      : q_A_(odom_T_head.rotation()),
        t_A_(odom_T_head.translation()),
        q_B_(world_T_device.rotation()),
        t_B_(world_T_device.translation()),
        has_floor_(normal_in_device != nullptr),
        n_device_(has_floor_ ? *normal_in_device : Eigen::Vector3d::UnitZ()),
        up_head_(up_in_head.normalized()),
        u_(FloorBasis(up_head_)),
        W_(sqrt_information) {}

  /// u1, u2 (columns): the basis of the floor rows for the head's vertical `up_in_head`.
  static Eigen::Matrix<double, 3, 2> FloorBasis(const Eigen::Vector3d& up_in_head) {
    const Eigen::Vector3d up = up_in_head.normalized();
    Eigen::Matrix<double, 3, 2> U;
    U.col(0) = up.unitOrthogonal();
    U.col(1) = up.cross(U.col(0));
    return U;
  }

  template <typename T>
  bool operator()(const T* q_Y_ptr, const T* t_Y_ptr, const T* q_X_ptr, const T* t_X_ptr,
                  T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_Y(q_Y_ptr), q_X(q_X_ptr);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_Y(t_Y_ptr), t_X(t_X_ptr);
    // Predicted world_T_device = Y A X.
    const Eigen::Quaternion<T> q_pred = q_Y * q_A_.cast<T>() * q_X;
    const Eigen::Matrix<T, 3, 1> t_pred = q_Y * (q_A_.cast<T>() * t_X + t_A_.cast<T>()) + t_Y;
    // E = pred^-1 B.
    Eigen::Quaternion<T> q_E = q_pred.conjugate() * q_B_.cast<T>();
    const Eigen::Matrix<T, 3, 1> t_E = q_pred.conjugate() * (t_B_.cast<T>() - t_pred);
    if (q_E.w() < T(0)) q_E.coeffs() = -q_E.coeffs();
    Eigen::Matrix<T, 8, 1> raw;
    raw.template head<3>() = T(2.0) * q_E.vec();
    raw.template segment<3>(3) = t_E;
    if (has_floor_) {
      const Eigen::Matrix<T, 3, 1> e = up_head_.cast<T>().cross(q_X * n_device_.cast<T>());
      raw[6] = u_.col(0).cast<T>().dot(e);
      raw[7] = u_.col(1).cast<T>().dot(e);
    } else {
      raw[6] = raw[7] = T(0);
    }
    const Eigen::Matrix<T, 8, 1> r = W_->cast<T>() * raw;
    for (int i = 0; i < 8; ++i) residual[i] = r[i];
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Isometry3d& odom_T_head,
                                     const Eigen::Isometry3d& world_T_device,
                                     const Eigen::Vector3d* normal_in_device,
                                     const Eigen::Vector3d& up_in_head,
                                     const Matrix8* sqrt_information) {
    return new ceres::AutoDiffCostFunction<StationCost, 8, 4, 3, 4, 3>(new StationCost(
        odom_T_head, world_T_device, normal_in_device, up_in_head, sqrt_information));
  }

 private:
  Eigen::Quaterniond q_A_;
  Eigen::Vector3d t_A_;
  Eigen::Quaterniond q_B_;
  Eigen::Vector3d t_B_;
  bool has_floor_;
  Eigen::Vector3d n_device_, up_head_;
  Eigen::Matrix<double, 3, 2> u_;
  const Matrix8* W_;
};

}  // namespace holonav::calibration
