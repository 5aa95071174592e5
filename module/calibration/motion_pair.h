#pragma once
// Pose transitions for AX = XB (method.md §2.1):
//   A = odom_T_head(1)^-1 odom_T_head(2)      head motion, seen by the robot (head@1 <- head@2)
//   B = world_T_device(1)^-1 world_T_device(2)  device motion, seen by the device
// and X = head_T_device. Whether a transition is a rotation or a translation is decided from
// the data (ClassifyMotion); a log's `kind` is checked against it, never trusted blindly.

#include <Eigen/Geometry>
#include <vector>

#include "calibration/calibration_log.h"
#include "common/result.h"

namespace holonav::calibration {

struct MotionPair {
  Eigen::Isometry3d A = Eigen::Isometry3d::Identity();  ///< head@from <- head@to
  Eigen::Isometry3d B = Eigen::Isometry3d::Identity();  ///< device@from <- device@to
  TransitionKind kind = TransitionKind::kAny;           ///< as classified from the data
  std::size_t from = 0, to = 0;  ///< station indices (or stream sample indices)
};

struct MotionClassOptions {
  double min_rotation_rad = 0.1;               ///< a rotation transition turns at least this much
  double max_translation_rotation_rad = 0.02;  ///< a translation transition turns at most this
  double min_translation_m = 0.05;             ///< and moves the head at least this far
};

/// rotation: |angle(A)| >= min_rotation; translation: |angle(A)| <= max_translation_rotation
/// and |t_A| >= min_translation; otherwise any (mixed or too small to use).
TransitionKind ClassifyMotion(const Eigen::Isometry3d& A, const MotionClassOptions& options);

/// The transitions of a log as motion pairs, classified from the data. A transition whose
/// log kind contradicts the data is an error naming it (e.g. a "rotation" that turned 0.01 rad).
Result<std::vector<MotionPair>> PairsFromLog(const CalibrationLog& log,
                                             const MotionClassOptions& options = {});

/// Rotation angle (rad, [0, pi]) and unit axis of a rotation (axis arbitrary when ~0).
double RotationAngle(const Eigen::Isometry3d& T);
Eigen::Vector3d RotationAxis(const Eigen::Isometry3d& T);

}  // namespace holonav::calibration
