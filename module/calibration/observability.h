#pragma once
// Which of the mount's 6 parameters the data constrain (method.md §2.1-2.3), decided before
// solving so that degenerate data is refused with a reason instead of a silent wrong answer.
//   - Each rotation transition fixes R_X up to a rotation about its axis (eq. 7) and t_X up to
//     a shift along its axis (eq. 9). Two rotations about non-parallel axes fix all six.
//   - When every axis is parallel to k: the rotation about k and the translation along k are
//     free. A translation transition not parallel to k fixes the rotation (eq. 8 with R_A = I);
//     a floor height sample fixes the translation along the floor normal (eq. 11).

#include <string>
#include <vector>

#include "calibration/motion_pair.h"

namespace holonav::calibration {

enum class Method { kTwoRotation, kHorizontal, kAuto };
const char* MethodName(Method method);

struct ObservabilityOptions {
  double min_axis_spread_rad = 0.2;  ///< two axes count as non-parallel beyond this (11.5°)
  double min_translation_to_axis_rad = 0.5;  ///< a translation this far from k fixes the yaw
};

struct Observability {
  std::size_t rotations = 0;     ///< transitions turning >= min_rotation_rad
  std::size_t translations = 0;  ///< translation-only transitions
  std::size_t height_samples = 0;
  double largest_rotation_rad = 0.0;
  double axis_spread_rad = 0.0;  ///< largest angle between two rotation axes (<= pi/2)
  Eigen::Vector3d common_axis = Eigen::Vector3d::UnitZ();  ///< mean rotation axis, head frame
  bool two_rotation_ok = false;                            ///< all six fixed by rotations alone
  bool horizontal_ok = false;  ///< fixed by rotations + translations + height
  /// What is free and how to fix it, for each method; empty when that method is possible.
  std::string two_rotation_problem;
  std::string horizontal_problem;
};

/// `height_samples` is the number of stations with a floor sample.
Observability AnalyzeObservability(const std::vector<MotionPair>& pairs, std::size_t height_samples,
                                   const ObservabilityOptions& options = {});

/// The method `requested` resolves to, or the explanation why the data cannot support it.
Result<Method> ChooseMethod(const Observability& observability, Method requested);

}  // namespace holonav::calibration
