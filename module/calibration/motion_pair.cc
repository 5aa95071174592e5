#include "calibration/motion_pair.h"

#include "geometry/rigid_transform.h"

namespace holonav::calibration {

double RotationAngle(const Eigen::Isometry3d& T) {
  return geometry::ToRotationVector(geometry::RotationOf(T)).norm();
}

Eigen::Vector3d RotationAxis(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d v = geometry::ToRotationVector(geometry::RotationOf(T));
  const double n = v.norm();
  return n > 1e-12 ? Eigen::Vector3d(v / n) : Eigen::Vector3d::UnitZ();
}

TransitionKind ClassifyMotion(const Eigen::Isometry3d& A, const MotionClassOptions& options) {
  const double angle = RotationAngle(A);
  if (angle >= options.min_rotation_rad) return TransitionKind::kRotation;
  if (angle <= options.max_translation_rotation_rad &&
      A.translation().norm() >= options.min_translation_m) {
    return TransitionKind::kTranslation;
  }
  return TransitionKind::kAny;
}

Result<std::vector<MotionPair>> PairsFromLog(const CalibrationLog& log,
                                             const MotionClassOptions& options) {
  std::vector<MotionPair> pairs;
  for (std::size_t k = 0; k < log.transitions.size(); ++k) {
    const Transition& t = log.transitions[k];
    if (t.from >= log.stations.size() || t.to >= log.stations.size()) {
      return Error{"transitions[" + std::to_string(k) + "]: station index out of range"};
    }
    const Station& s1 = log.stations[t.from];
    const Station& s2 = log.stations[t.to];
    MotionPair pair;
    pair.A = s1.odom_T_head.inverse(Eigen::Isometry) * s2.odom_T_head;
    pair.B = s1.world_T_device.inverse(Eigen::Isometry) * s2.world_T_device;
    pair.from = t.from;
    pair.to = t.to;
    pair.kind = ClassifyMotion(pair.A, options);
    if (t.kind != TransitionKind::kAny && t.kind != pair.kind) {
      return Error{"transitions[" + std::to_string(k) + "]: logged as \"" +
                   TransitionKindName(t.kind) + "\" but the head turned " +
                   std::to_string(RotationAngle(pair.A)) + " rad and moved " +
                   std::to_string(pair.A.translation().norm()) + " m"};
    }
    pairs.push_back(pair);
  }
  return pairs;
}

}  // namespace holonav::calibration
