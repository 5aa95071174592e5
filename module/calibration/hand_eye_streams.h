#pragma once
// Hand-eye calibration from two continuous pose streams (the format of common hand-eye
// datasets: t, x, y, z, qx, qy, qz, qw), e.g. a robot's hand (odom_T_head) and a tracked
// camera or headset. Unlike stations, the streams are not aligned in time and never still:
//   1. time offset: the rotation angle of a motion is the same seen by hand and eye
//      (AX = XB), whatever X is, so the angular speeds |w_hand(t)| and |w_eye(t + offset)|
//      are cross-correlated over a search window and the peak refined by a parabola;
//   2. the eye is interpolated at the hand's stamps (+ offset);
//   3. motion pairs: from each anchor sample, the first later sample whose hand rotation
//      reaches min_pair_rotation_rad (within max_pair_span_s); pairs whose hand and eye angles
//      disagree by more than max_angle_mismatch_rad are dropped (they cannot satisfy AX = XB);
//   4. solve two-rotation (calibrate.h), drop pairs whose residual exceeds
//      outlier_factor x the median, solve again.
// Eye poses are either the eye in a fixed world (world_T_eye) or a fixed target in the eye
// (eye_T_target, as a camera tracking a marker reports): kAuto solves both and keeps the one
// with the smaller rotation residual.

#include <Eigen/Geometry>
#include <vector>

#include "calibration/calibrate.h"

namespace holonav::calibration {

struct StampedPose {
  double t = 0.0;  ///< seconds, the stream's own clock
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};
using PoseStream = std::vector<StampedPose>;  ///< strictly increasing t

enum class EyeConvention { kAuto, kEyeInWorld, kTargetInEye };

struct StreamCalibrationOptions {
  double max_time_offset_s = 5.0;  ///< search window for the offset
  double speed_rate_hz = 50.0;     ///< grid of the angular-speed signals
  double speed_window_s = 0.1;     ///< central difference span for the angular speed
  double anchor_rate_hz = 5.0;     ///< pair anchors per second
  double min_pair_rotation_rad = 0.25;
  double max_pair_span_s = 4.0;
  double max_angle_mismatch_rad = 0.05;
  double max_interpolation_gap_s = 0.2;  ///< eye samples further apart are not interpolated
  std::size_t max_pairs = 400;
  double outlier_factor = 3.0;
  EyeConvention eye_convention = EyeConvention::kAuto;
  CalibrationOptions calibration = [] {
    CalibrationOptions o;  // streams are noisier than averaged stations
    o.sigma_rotation_rad = 5e-3;
    o.sigma_translation_m = 5e-3;
    return o;
  }();
};

struct TimeOffset {
  double offset_s = 0.0;     ///< eye clock minus hand clock at the same instant
  double correlation = 0.0;  ///< normalised cross-correlation at the peak, [-1, 1]
};

/// Estimates the clock offset; an error when the streams do not overlap or never rotate.
Result<TimeOffset> EstimateTimeOffset(const PoseStream& hand, const PoseStream& eye,
                                      const StreamCalibrationOptions& options = {});

/// The pose at t by slerp/lerp between the neighbouring samples; empty outside the stream or
/// across a gap longer than max_gap_s.
std::optional<Eigen::Isometry3d> PoseAt(const PoseStream& stream, double t, double max_gap_s);

struct StreamCalibration {
  CalibrationOutcome calibration;
  double time_offset_s = 0.0;
  double correlation = 0.0;
  EyeConvention eye_convention = EyeConvention::kEyeInWorld;
  std::size_t pairs_used = 0;
  std::size_t pairs_rejected = 0;
};

StreamCalibration CalibrateFromStreams(const PoseStream& hand, const PoseStream& eye,
                                       const StreamCalibrationOptions& options = {});

/// A pose stream as read from a file, with what had to be tidied.
struct PoseStreamFile {
  PoseStream poses;
  std::size_t out_of_order = 0;  ///< lines whose stamp was earlier than the line before
  std::size_t repeated = 0;      ///< lines whose stamp was already present (the first is kept)
};

/// Reads a CSV pose stream (no header; t, x, y, z, qx, qy, qz, qw a line; '#' comments).
/// Lines are sorted by stamp (real recordings republish samples late) and a repeated stamp
/// keeps its first sample; both are counted. Non-finite numbers, short lines and non-unit
/// quaternions (off by more than 1e-3) are errors naming the line.
Result<PoseStreamFile> ReadPoseStreamCsv(const std::string& path);

}  // namespace holonav::calibration
