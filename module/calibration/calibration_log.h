#pragma once
// What the off-line calibration consumes (method.md §2.1): stations (poses averaged over a
// still period) and the transitions between them. Plain data; the JSON codec is in
// io/calibration_log_json.h.

#include <Eigen/Geometry>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace holonav::calibration {

/// The device's view of the floor at a station (method.md eq. 11).
struct FloorSample {
  double height_m = 0.0;                                        ///< device above the floor, metres
  Eigen::Vector3d normal_in_device = Eigen::Vector3d::UnitZ();  ///< unit, pointing up
};

struct Station {
  double stamp = 0.0;                                                ///< robot clock, seconds
  Eigen::Isometry3d odom_T_head = Eigen::Isometry3d::Identity();     ///< robot (odom + joints)
  Eigen::Isometry3d world_T_device = Eigen::Isometry3d::Identity();  ///< device SLAM
  Eigen::Isometry3d head_T_foot = Eigen::Isometry3d::Identity();     ///< joint encoders
  std::optional<FloorSample> floor;
};

enum class TransitionKind { kRotation, kTranslation, kAny };

/// "rotation" | "translation" | "any", and back (empty for an unknown name).
const char* TransitionKindName(TransitionKind kind);
std::optional<TransitionKind> TransitionKindFromName(const std::string& name);

struct Transition {
  std::size_t from = 0;  ///< station index
  std::size_t to = 0;    ///< station index
  TransitionKind kind = TransitionKind::kAny;
};

/// The joint encoders' lag behind the device, measured during the calibration's head moves
/// (localization::EncoderLagEstimator on the moves' samples; no prior).
struct EncoderLagMeasurement {
  double lag_s = 0.0;
  double sigma_s = 0.0;
  std::size_t windows = 0;  ///< correlation windows accepted
};

struct CalibrationLog {
  std::vector<Station> stations;
  std::vector<Transition> transitions;  ///< never empty after parsing (consecutive default)
  std::optional<EncoderLagMeasurement> encoder_lag;
};

inline const char* TransitionKindName(TransitionKind kind) {
  switch (kind) {
    case TransitionKind::kRotation:
      return "rotation";
    case TransitionKind::kTranslation:
      return "translation";
    case TransitionKind::kAny:
      return "any";
  }
  return "any";
}

inline std::optional<TransitionKind> TransitionKindFromName(const std::string& name) {
  if (name == "rotation") return TransitionKind::kRotation;
  if (name == "translation") return TransitionKind::kTranslation;
  if (name == "any") return TransitionKind::kAny;
  return std::nullopt;
}

}  // namespace holonav::calibration
