#pragma once
// Off-line head <-> device calibration: X = head_T_device in AX = XB (method.md §2).
//   two-rotation (§2.2): linear initial value (Kabsch on the rotation axes, eq. 7; t_X from
//     stacked eq. 9 by least squares), then Ceres over all transitions on eq. 7-8.
//   horizontal (§2.3): the paper's four linear steps, then Ceres on f1, f2, f3 (eq. 18-20).
//   auto: two-rotation when the rotation axes are spread, else horizontal (observability.h).
// Degenerate data is refused before solving, naming the free parameters and the fix.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "calibration/calibration_log.h"
#include "calibration/motion_pair.h"
#include "calibration/observability.h"
#include "common/result.h"

namespace holonav::calibration {

/// A floor sample with the head_T_foot of its station (eq. 11).
struct HeightSample {
  Eigen::Vector3d normal_in_device = Eigen::Vector3d::UnitZ();  ///< unit, up
  Eigen::Vector3d p_foot_head = Eigen::Vector3d::Zero();        ///< foot origin in head frame
  double height_m = 0.0;                                        ///< device above the floor
};

struct CalibrationOptions {
  // Standard deviations of the terms (the residuals are divided by them). Defaults match
  // station averages of about one second (docs/simulation.md noise model).
  double sigma_rotation_rad = 1e-3;   ///< two-rotation: R_A R_X = R_X R_B
  double sigma_translation_m = 1e-3;  ///< two-rotation: eq. 8
  double sigma_axis_rad = 2e-3;       ///< horizontal: f1, eq. 18
  double sigma_height_m = 1e-3;       ///< horizontal: f2, eq. 19
  /// Horizontal, f3 (eq. 20) per kind of transition. A spin's robot side carries the odometry's
  /// rotation slip over the head's lever (2 % of 1.5 rad x 0.038 m over |u| ~ 0.15 m: ~8 mrad);
  /// a drive's device side carries the HoloLens drift (1 % over a 0.5 m drive: ~5 mrad).
  double sigma_angle_rad = 5e-3;           ///< translation (and mixed) transitions
  double sigma_angle_rotation_rad = 8e-3;  ///< rotation transitions
  /// Two-rotation with the base still (the station formulation): each station's noise is a sum
  /// of sources whose sigmas are estimated from the log (estimate_noise); these are the priors,
  /// per station average (about a second of samples):
  double sigma_device_rotation_rad = 0.3e-3;   ///< HoloLens orientation, 2 mrad / sqrt(60) ~ 0.26
  double sigma_device_translation_m = 0.3e-3;  ///< HoloLens position, 1.5 mm / sqrt(60) ~ 0.2
  /// Per joint (HeadYaw, HeadPitch, KneePitch, HipPitch, HipRoll: the same encoders), a station
  /// average; Pepper's 12-bit magnetic encoders resolve 1.5 mrad, averaged over ~100 readings.
  double sigma_encoder_rad = 0.5e-3;
  /// Where the leg joints' axes cross the body, above the foot (Pepper's URDF): their errors
  /// turn the head about these points. The head joints turn it about its own origin.
  double knee_pitch_height_m = 0.334;
  double hip_pitch_height_m = 0.602;
  double hip_roll_height_m = 0.681;
  bool use_floor_in_two_rotation = true;  ///< add the floor samples' f2 (eq. 19) and normal terms
  /// The app's floor plane (documented: 3 mm, 3 mrad), which a station does not average down:
  /// the plane is refitted every ~2 s, a station records for ~1 s.
  double sigma_floor_normal_rad = 3e-3;  ///< floor normal vs the encoders' vertical
  double sigma_floor_height_m = 3e-3;    ///< f2 (eq. 19) in the station formulation
  /// The floor sigmas' estimates are never below the two above. The plane's error is shared by
  /// the stations recorded before the app refits it, so the residuals' spread reads it low (on
  /// the independent logs of tests/support/hand_eye_log, 5-6 stations, half of them sharing the
  /// previous one's plane: median 2.5 for a true 3 mrad), and a floor weighed above its
  /// documented accuracy bends the rotation (docs/benchmarks.md). A worse plane is still
  /// estimated upwards.
  bool floor_sigmas_at_least_prior = true;
  double base_still_m = 0.002;    ///< stations whose odom_T_foot agree within this and
  double base_still_rad = 0.002;  ///< this share one odometry frame (see below)
  /// Noise from the data (noise_estimate.h): the two-rotation solvers estimate each group's
  /// sigma (station rotation, station position, floor height, floor normal; or transition
  /// rotation, translation) from the residuals, starting from the sigmas above, which act as
  /// the prior. The horizontal method keeps the sigmas above.
  bool estimate_noise = true;
  double noise_prior_dof = 2.0;   ///< the prior sigma counts as this many residuals
  int max_noise_rounds = 20;      ///< solve / re-weight rounds at most
  double noise_tolerance = 0.01;  ///< stop when no sigma moves by more than this fraction
  double huber_scale = 3.0;       ///< robust loss beyond this many sigmas
  double outlier_sigmas = 4.0;    ///< a transition whose residual exceeds this is flagged
  int max_iterations = 200;
  MotionClassOptions motion;
  ObservabilityOptions observability;
  Status Validate() const;
};

struct CalibrationResult {
  Method method = Method::kTwoRotation;
  Eigen::Isometry3d head_T_device = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d linear_head_T_device = Eigen::Isometry3d::Identity();  ///< initial value
  /// One standard deviation per parameter from the solver's covariance, scaled by the
  /// a-posteriori variance factor: translation in head-frame metres, rotation as a small
  /// rotation (head frame) in radians. NaN where the covariance is unavailable.
  Eigen::Vector3d stddev_translation_m = Eigen::Vector3d::Constant(NAN);
  Eigen::Vector3d stddev_rotation_rad = Eigen::Vector3d::Constant(NAN);
  std::map<std::string, double> residual_rms;  ///< per term, in the term's own unit
  /// The sigma each noise group was weighted with at the end (estimated or the option's).
  std::map<std::string, double> noise_sigma;
  /// For each sigma estimated from the log: the Cramér-Rao bound of that estimate from the log
  /// alone, as a fraction of it (noise_estimate.h, RelativeSigmaBounds; the prior not counted).
  /// Large or +infinity: the log does not determine it and it stays near its prior (five
  /// stations do not tell the device's rotation noise from the encoders', docs/benchmarks.md).
  std::map<std::string, double> noise_sigma_bound;
  int noise_rounds = 0;                       ///< solves made (1 without noise estimation)
  std::vector<std::size_t> outliers;          ///< indices of flagged transitions
  std::vector<std::size_t> outlier_stations;  ///< flagged stations (station formulation)
  bool station_formulation = false;           ///< solved per station (B_i = Y A_i X)
  std::vector<std::string> warnings;
  double initial_cost = 0.0;  ///< Ceres cost at the linear initial value, with the final weights
  double final_cost = 0.0;
  int iterations = 0;
  std::size_t transitions = 0;
  std::size_t height_samples = 0;
};

enum class FailureKind { kDegenerate, kInvalidInput, kSolverFailed };

/// The outcome of a calibration: a result, or a failure of a kind (the tool maps kDegenerate
/// to exit status 2) with a message a person can act on.
struct CalibrationOutcome {
  std::optional<CalibrationResult> result;
  FailureKind failure = FailureKind::kSolverFailed;
  std::string message;
  bool ok() const { return result.has_value(); }
  static CalibrationOutcome Failure(FailureKind kind, std::string message) {
    return CalibrationOutcome{std::nullopt, kind, std::move(message)};
  }
};

/// Linear two-rotation estimate. Needs two rotations about non-parallel axes.
Eigen::Isometry3d LinearTwoRotation(const std::vector<MotionPair>& pairs);

/// The paper's four linear steps (method.md §2.3). Needs a rotation, a translation and a
/// height sample.
Eigen::Isometry3d LinearHorizontal(const std::vector<MotionPair>& pairs,
                                   const std::vector<HeightSample>& heights);

/// Solves from motion pairs (classified: MotionPair::kind), checking observability first.
CalibrationOutcome SolveTwoRotation(const std::vector<MotionPair>& pairs,
                                    const CalibrationOptions& options = {});
CalibrationOutcome SolveHorizontal(const std::vector<MotionPair>& pairs,
                                   const std::vector<HeightSample>& heights,
                                   const CalibrationOptions& options = {});

/// Two-rotation from the stations of a log whose base did not move (every station then shares
/// one odometry frame): Ceres on B_i = Y A_i X with Y = world_T_odom a nuisance, which uses
/// every transition between the stations with each station's noise counted once. `pairs` are
/// the log's transitions (observability and the linear initial value). Stations with a floor
/// sample add eq. 19 (height) and the floor-normal term when use_floor_in_two_rotation.
CalibrationOutcome SolveTwoRotationStations(const std::vector<Station>& stations,
                                            const std::vector<MotionPair>& pairs,
                                            const CalibrationOptions& options = {});

/// True when every station's odom_T_foot (= odom_T_head head_T_foot) agrees with the first
/// within base_still_m and base_still_rad: the base did not move during the calibration.
bool BaseStill(const CalibrationLog& log, const CalibrationOptions& options = {});

/// From a log: classify the transitions, check observability, pick the method, solve.
/// Two-rotation uses the station formulation when the base did not move, transitions otherwise.
CalibrationOutcome Calibrate(const CalibrationLog& log, Method method,
                             const CalibrationOptions& options = {});

/// The floor samples of a log's stations.
std::vector<HeightSample> HeightSamplesFromLog(const CalibrationLog& log);

}  // namespace holonav::calibration
