#include "calibration/calibrate.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <memory>

#include "calibration/cost_functors.h"
#include "geometry/rigid_transform.h"

namespace holonav::calibration {

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

namespace {

bool Positive(double v) { return std::isfinite(v) && v > 0.0; }

/// The solver's state: q_X in Eigen storage order (x, y, z, w), t_X.
struct MountParameters {
  explicit MountParameters(const Isometry3d& X) {
    const Quaterniond q = geometry::RotationOf(X);
    std::copy(q.coeffs().data(), q.coeffs().data() + 4, quaternion);
    for (int i = 0; i < 3; ++i) translation[i] = X.translation()[i];
  }
  Isometry3d ToTransform() const {
    return geometry::MakeTransform(
        Vector3d(translation[0], translation[1], translation[2]),
        Quaterniond(quaternion[3], quaternion[0], quaternion[1], quaternion[2]));
  }
  double quaternion[4];
  double translation[3];
};

/// One residual block, remembered for the per-term statistics after solving.
struct Term {
  std::string name;           ///< residual_rms key, e.g. "translation_m"
  double sigma;               ///< to turn whitened residuals back into units
  std::size_t pair;           ///< the transition it belongs to (SIZE_MAX: a height sample)
  ceres::CostFunction* cost;  ///< owned by the problem
  std::vector<double*> blocks;
};

class MountProblem {
 public:
  MountProblem(const Isometry3d& initial, const CalibrationOptions& options)
      : x_(initial), options_(options) {
    problem_.AddParameterBlock(x_.quaternion, 4, new ceres::EigenQuaternionManifold);
    problem_.AddParameterBlock(x_.translation, 3);
  }

  void AddRotationTerm(const std::string& name, double sigma, std::size_t pair,
                       ceres::CostFunction* cost) {
    Add(name, sigma, pair, cost, {x_.quaternion});
  }
  void AddMountTerm(const std::string& name, double sigma, std::size_t pair,
                    ceres::CostFunction* cost) {
    Add(name, sigma, pair, cost, {x_.quaternion, x_.translation});
  }
  /// A second unknown pose (a nuisance such as world_T_odom), and terms on it and X.
  void AddNuisancePose(const Isometry3d& initial) {
    y_ = std::make_unique<MountParameters>(initial);
    problem_.AddParameterBlock(y_->quaternion, 4, new ceres::EigenQuaternionManifold);
    problem_.AddParameterBlock(y_->translation, 3);
  }
  void AddNuisanceTerm(const std::string& name, double sigma, std::size_t group,
                       ceres::CostFunction* cost) {
    Add(name, sigma, group, cost, {y_->quaternion, y_->translation, x_.quaternion, x_.translation});
  }
  /// Groups of the outlier check are stations instead of transitions.
  void GroupsAreStations() { groups_are_stations_ = true; }

  CalibrationOutcome Solve(Method method, std::size_t transitions, std::size_t heights,
                           const Isometry3d& linear) {
    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::DENSE_QR;
    solver.max_num_iterations = options_.max_iterations;
    solver.function_tolerance = 1e-15;
    solver.gradient_tolerance = 1e-15;
    solver.parameter_tolerance = 1e-15;
    solver.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem_, &summary);
    if (!summary.IsSolutionUsable()) {
      return CalibrationOutcome::Failure(FailureKind::kSolverFailed,
                                         "the solver failed: " + summary.message);
    }
    CalibrationResult result;
    result.method = method;
    result.head_T_device = x_.ToTransform();
    result.linear_head_T_device = linear;
    result.initial_cost = summary.initial_cost;
    result.final_cost = summary.final_cost;
    result.iterations = static_cast<int>(summary.iterations.size());
    result.transitions = transitions;
    result.height_samples = heights;
    if (summary.termination_type == ceres::NO_CONVERGENCE) {
      result.warnings.push_back("the solver stopped at its iteration limit (" +
                                std::to_string(options_.max_iterations) + ")");
    }
    result.station_formulation = groups_are_stations_;
    Statistics(groups_, &result);
    Uncertainty(summary.num_residuals_reduced, &result);
    return CalibrationOutcome{result, FailureKind::kSolverFailed, ""};
  }

 private:
  void Add(const std::string& name, double sigma, std::size_t group, ceres::CostFunction* cost,
           std::vector<double*> blocks) {
    problem_.AddResidualBlock(cost, new ceres::HuberLoss(options_.huber_scale), blocks);
    terms_.push_back({name, sigma, group, cost, std::move(blocks)});
    if (group != SIZE_MAX) groups_ = std::max(groups_, group + 1);
  }

  /// Per-term RMS (in units) and outlier transitions (whitened residual norm, no robust loss).
  void Statistics(std::size_t transitions, CalibrationResult* result) const {
    std::map<std::string, std::pair<double, int>> sums;
    std::vector<double> pair_norm2(transitions, 0.0);
    std::vector<int> pair_dims(transitions, 0);
    for (const Term& term : terms_) {
      std::vector<double> r(term.cost->num_residuals());
      term.cost->Evaluate(term.blocks.data(), r.data(), nullptr);
      double n2 = 0.0;
      for (double v : r) n2 += v * v;
      auto& [sum, count] = sums[term.name];
      sum += n2 * term.sigma * term.sigma;
      ++count;
      if (term.pair < transitions) {
        pair_norm2[term.pair] += n2;
        pair_dims[term.pair] += static_cast<int>(r.size());
      }
    }
    for (const auto& [name, sc] : sums)
      result->residual_rms[name] = std::sqrt(sc.first / sc.second);
    std::vector<double> norms;
    for (std::size_t i = 0; i < transitions; ++i) norms.push_back(std::sqrt(pair_norm2[i]));
    std::vector<double> sorted = norms;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted.empty() ? 0.0 : sorted[sorted.size() / 2];
    for (std::size_t i = 0; i < transitions; ++i) {
      if (pair_dims[i] == 0) continue;
      if (norms[i] > options_.outlier_sigmas * std::sqrt(pair_dims[i]) && norms[i] > 3.0 * median) {
        (groups_are_stations_ ? result->outlier_stations : result->outliers).push_back(i);
        result->warnings.push_back(std::string(groups_are_stations_ ? "station " : "transition ") +
                                   std::to_string(i) + " is an outlier (residual " +
                                   std::to_string(norms[i]) + " sigma; median " +
                                   std::to_string(median) + "): re-record it");
      }
    }
  }

  /// Standard deviations from the covariance at the solution, scaled by the variance factor
  /// 2 cost / (m - 6). The quaternion's tangent (Ceres: exp(delta) with |delta| half the
  /// angle, applied on the left, i.e. in the head frame) becomes a rotation of 2 delta.
  void Uncertainty(int num_residuals, CalibrationResult* result) {
    ceres::Covariance::Options covariance_options;
    covariance_options.algorithm_type = ceres::DENSE_SVD;
    ceres::Covariance covariance(covariance_options);
    const std::vector<const double*> blocks = {x_.quaternion, x_.translation};
    std::vector<std::pair<const double*, const double*>> pairs;
    for (const double* a : blocks) {
      for (const double* b : blocks) pairs.emplace_back(a, b);
    }
    if (!covariance.Compute(pairs, &problem_)) {
      result->warnings.push_back("covariance unavailable: the problem is rank-deficient");
      return;
    }
    Eigen::Matrix<double, 6, 6, Eigen::RowMajor> c;
    covariance.GetCovarianceMatrixInTangentSpace(blocks, c.data());
    const int dof = num_residuals - (y_ ? 12 : 6);
    double factor = 1.0;
    if (dof > 0) {
      factor = 2.0 * result->final_cost / dof;
    } else {
      result->warnings.push_back("no redundancy (as many residuals as unknowns): std not scaled");
    }
    for (int i = 0; i < 3; ++i) {
      result->stddev_rotation_rad[i] = 2.0 * std::sqrt(std::max(0.0, c(i, i) * factor));
      result->stddev_translation_m[i] = std::sqrt(std::max(0.0, c(3 + i, 3 + i) * factor));
    }
  }

  MountParameters x_;
  std::unique_ptr<MountParameters> y_;
  CalibrationOptions options_;
  ceres::Problem problem_;
  std::vector<Term> terms_;
  std::size_t groups_ = 0;
  bool groups_are_stations_ = false;
};

/// The pairs classified as rotations.
std::vector<const MotionPair*> RotationPairs(const std::vector<MotionPair>& pairs) {
  std::vector<const MotionPair*> rotations;
  for (const MotionPair& p : pairs) {
    if (p.kind == TransitionKind::kRotation) rotations.push_back(&p);
  }
  return rotations;
}

/// Unit rotation axes of A and B with the same sign convention (angles in [0, pi]).
std::pair<Vector3d, Vector3d> Axes(const MotionPair& p) {
  return {RotationAxis(p.A), RotationAxis(p.B)};
}

/// The checks every solver makes before it starts: the options are valid (else kInvalidInput)
/// and the motions observe the mount with `method` (else kDegenerate). ok() when both pass.
CalibrationOutcome CheckInputs(const std::vector<MotionPair>& pairs, std::size_t heights,
                               Method method, const CalibrationOptions& options) {
  if (Status s = options.Validate(); !s.ok) {
    return CalibrationOutcome::Failure(FailureKind::kInvalidInput, s.message);
  }
  const Observability o = AnalyzeObservability(pairs, heights, options.observability);
  auto chosen = ChooseMethod(o, method);
  if (!chosen) return CalibrationOutcome::Failure(FailureKind::kDegenerate, chosen.error());
  return CalibrationOutcome{CalibrationResult{}, FailureKind::kSolverFailed, ""};
}

}  // namespace

Status CalibrationOptions::Validate() const {
  for (auto [name, v] :
       {std::pair{"sigma_rotation_rad", sigma_rotation_rad},
        std::pair{"sigma_station_rotation_rad", sigma_station_rotation_rad},
        std::pair{"sigma_station_translation_m", sigma_station_translation_m},
        std::pair{"base_still_m", base_still_m}, std::pair{"base_still_rad", base_still_rad},
        std::pair{"sigma_translation_m", sigma_translation_m},
        std::pair{"sigma_axis_rad", sigma_axis_rad}, std::pair{"sigma_height_m", sigma_height_m},
        std::pair{"sigma_angle_rad", sigma_angle_rad},
        std::pair{"sigma_angle_rotation_rad", sigma_angle_rotation_rad},
        std::pair{"huber_scale", huber_scale}, std::pair{"outlier_sigmas", outlier_sigmas}}) {
    if (!Positive(v))
      return Status::Failure(std::string("calibration option ") + name + " must be > 0");
  }
  if (max_iterations < 1) return Status::Failure("calibration option max_iterations must be >= 1");
  return Status::Ok();
}

Isometry3d LinearTwoRotation(const std::vector<MotionPair>& pairs) {
  // Rotation: Kabsch on k_A = R_X k_B (eq. 7), each pair weighted by its angle.
  Matrix3d H = Matrix3d::Zero();
  for (const MotionPair& p : pairs) {
    if (p.kind != TransitionKind::kRotation) continue;
    const auto [k_A, k_B] = Axes(p);
    H += RotationAngle(p.A) * k_B * k_A.transpose();
  }
  Eigen::JacobiSVD<Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Matrix3d D = Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  const Matrix3d R_X = svd.matrixV() * D * svd.matrixU().transpose();
  // Translation: stacked (I - R_A) t_X = t_A - R_X t_B (eq. 9), least squares.
  const std::vector<const MotionPair*> rotations = RotationPairs(pairs);
  Eigen::MatrixXd M(3 * rotations.size(), 3);
  Eigen::VectorXd rhs(3 * rotations.size());
  for (std::size_t i = 0; i < rotations.size(); ++i) {
    const MotionPair& p = *rotations[i];
    M.block<3, 3>(3 * i, 0) = Matrix3d::Identity() - p.A.rotation();
    rhs.segment<3>(3 * i) = p.A.translation() - R_X * p.B.translation();
  }
  const Vector3d t_X = M.colPivHouseholderQr().solve(rhs);
  Isometry3d X = Isometry3d::Identity();
  X.linear() = R_X;
  X.translation() = t_X;
  return X;
}

Isometry3d LinearHorizontal(const std::vector<MotionPair>& pairs,
                            const std::vector<HeightSample>& heights) {
  // Step 1: R1, the minimal rotation taking the mean k_B onto the mean k_A (rotations only;
  // both axes of a pair flipped together so that all point the same way).
  Vector3d k_A_sum = Vector3d::Zero(), k_B_sum = Vector3d::Zero();
  for (const MotionPair& p : pairs) {
    if (p.kind != TransitionKind::kRotation) continue;
    auto [k_A, k_B] = Axes(p);
    if (k_A_sum.norm() > 0.0 && k_A.dot(k_A_sum) < 0.0) {
      k_A = -k_A;
      k_B = -k_B;
    }
    const double w = RotationAngle(p.A);
    k_A_sum += w * k_A;
    k_B_sum += w * k_B;
  }
  const Vector3d k_A = k_A_sum.normalized();
  const Matrix3d R1 = geometry::MinimalRotation(k_B_sum, k_A_sum).toRotationMatrix();
  // Step 3: R2, the remaining rotation about k_A from translation-only transitions: the angle
  // (about k_A) from R1 t_B onto t_A, averaged with weight |t_A|. The paper takes the minimal
  // rotation between the two directions; for horizontal drives they are the same rotation, and
  // turning about k_A keeps step 1's roll and pitch exact.
  double sin_sum = 0.0, cos_sum = 0.0;
  for (const MotionPair& p : pairs) {
    if (p.kind != TransitionKind::kTranslation) continue;
    const Vector3d a = p.A.translation() - k_A.dot(p.A.translation()) * k_A;
    const Vector3d b_full = R1 * p.B.translation();
    const Vector3d b = b_full - k_A.dot(b_full) * k_A;
    const double w = p.A.translation().norm();
    sin_sum += w * k_A.dot(b.normalized().cross(a.normalized()));
    cos_sum += w * b.normalized().dot(a.normalized());
  }
  const Matrix3d R2 = Eigen::AngleAxisd(std::atan2(sin_sum, cos_sum), k_A).toRotationMatrix();
  const Matrix3d R_X = R2 * R1;
  // Step 2: the normal component of t_X from the height samples (eq. 11):
  // n_head . t_X = h + n_head . p_foot_head, n_head = R_X n_device.
  Vector3d n_sum = Vector3d::Zero();
  double offset_sum = 0.0;
  for (const HeightSample& s : heights) {
    const Vector3d n_head = R_X * s.normal_in_device;
    n_sum += n_head;
    offset_sum += s.height_m + n_head.dot(s.p_foot_head);
  }
  const Vector3d n = n_sum.normalized();
  const Vector3d t_n = (offset_sum / static_cast<double>(heights.size())) * n;
  // Step 4: the in-plane components a u + b v from the rotations:
  // (I - R_A)(a u + b v) = t_A - R_X t_B - (I - R_A) t_n.
  const Vector3d u = n.unitOrthogonal();
  const Vector3d v = n.cross(u);
  const std::vector<const MotionPair*> rotations = RotationPairs(pairs);
  Eigen::MatrixXd M(3 * rotations.size(), 2);
  Eigen::VectorXd rhs(3 * rotations.size());
  for (std::size_t i = 0; i < rotations.size(); ++i) {
    const MotionPair& p = *rotations[i];
    const Matrix3d I_minus_R = Matrix3d::Identity() - p.A.rotation();
    M.block<3, 1>(3 * i, 0) = I_minus_R * u;
    M.block<3, 1>(3 * i, 1) = I_minus_R * v;
    rhs.segment<3>(3 * i) = p.A.translation() - R_X * p.B.translation() - I_minus_R * t_n;
  }
  const Eigen::Vector2d ab = M.colPivHouseholderQr().solve(rhs);
  Isometry3d X = Isometry3d::Identity();
  X.linear() = R_X;
  X.translation() = t_n + ab[0] * u + ab[1] * v;
  return X;
}

CalibrationOutcome SolveTwoRotation(const std::vector<MotionPair>& pairs,
                                    const CalibrationOptions& options) {
  if (auto check = CheckInputs(pairs, 0, Method::kTwoRotation, options); !check.ok()) return check;
  const Isometry3d linear = LinearTwoRotation(pairs);
  MountProblem problem(linear, options);
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const MotionPair& p = pairs[i];
    problem.AddRotationTerm(
        "rotation_rad", options.sigma_rotation_rad, i,
        RotationConsistencyCost::Create(geometry::RotationOf(p.A), geometry::RotationOf(p.B),
                                        options.sigma_rotation_rad));
    problem.AddMountTerm("translation_m", options.sigma_translation_m, i,
                         TranslationConsistencyCost::Create(p.A, p.B, options.sigma_translation_m));
  }
  return problem.Solve(Method::kTwoRotation, pairs.size(), 0, linear);
}

CalibrationOutcome SolveHorizontal(const std::vector<MotionPair>& pairs,
                                   const std::vector<HeightSample>& heights,
                                   const CalibrationOptions& options) {
  if (auto check = CheckInputs(pairs, heights.size(), Method::kHorizontal, options); !check.ok()) {
    return check;
  }
  const Isometry3d linear = LinearHorizontal(pairs, heights);
  MountProblem problem(linear, options);
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const MotionPair& p = pairs[i];
    if (p.kind == TransitionKind::kRotation) {
      const auto [k_A, k_B] = Axes(p);
      problem.AddRotationTerm("axis_f1_rad", options.sigma_axis_rad, i,
                              AxisAlignmentCost::Create(k_A, k_B, options.sigma_axis_rad));
    }
    const double sigma = p.kind == TransitionKind::kRotation ? options.sigma_angle_rotation_rad
                                                             : options.sigma_angle_rad;
    problem.AddMountTerm("angle_f3_rad", sigma, i, SideAngleCost::Create(p.A, p.B, sigma));
  }
  for (const HeightSample& s : heights) {
    problem.AddMountTerm("height_f2_m", options.sigma_height_m, SIZE_MAX,
                         FloorHeightCost::Create(s.normal_in_device, s.p_foot_head, s.height_m,
                                                 options.sigma_height_m));
  }
  return problem.Solve(Method::kHorizontal, pairs.size(), heights.size(), linear);
}

CalibrationOutcome SolveTwoRotationStations(const std::vector<Station>& stations,
                                            const std::vector<MotionPair>& pairs,
                                            const CalibrationOptions& options) {
  if (auto check = CheckInputs(pairs, 0, Method::kTwoRotation, options); !check.ok()) return check;
  const Isometry3d linear = LinearTwoRotation(pairs);
  // Initial Y = world_T_odom: the average over the stations of B_i X^-1 A_i^-1.
  std::vector<Isometry3d> world_T_odom;
  for (const Station& s : stations) {
    world_T_odom.push_back(s.world_T_device * linear.inverse(Eigen::Isometry) *
                           s.odom_T_head.inverse(Eigen::Isometry));
  }
  MountProblem problem(linear, options);
  problem.AddNuisancePose(*geometry::AveragePoses(world_T_odom));
  problem.GroupsAreStations();
  for (std::size_t i = 0; i < stations.size(); ++i) {
    problem.AddNuisanceTerm(
        "station_rotation_rad+translation_m", 1.0, i,
        StationConsistencyCost::Create(stations[i].odom_T_head, stations[i].world_T_device,
                                       options.sigma_station_rotation_rad,
                                       options.sigma_station_translation_m));
  }
  std::size_t floor_samples = 0;
  if (options.use_floor_in_two_rotation) {
    for (std::size_t i = 0; i < stations.size(); ++i) {
      const Station& s = stations[i];
      if (!s.floor) continue;
      ++floor_samples;
      problem.AddMountTerm(
          "height_f2_m", options.sigma_height_m, i,
          FloorHeightCost::Create(s.floor->normal_in_device, s.head_T_foot.translation(),
                                  s.floor->height_m, options.sigma_height_m));
      problem.AddRotationTerm("floor_normal_rad", options.sigma_floor_normal_rad, i,
                              FloorNormalCost::Create(s.floor->normal_in_device,
                                                      s.head_T_foot.rotation() * Vector3d::UnitZ(),
                                                      options.sigma_floor_normal_rad));
    }
  }
  CalibrationOutcome outcome =
      problem.Solve(Method::kTwoRotation, pairs.size(), floor_samples, linear);
  if (outcome.ok()) {
    // Per-term RMS in units: evaluate the AX = XB errors of the log's transitions.
    CalibrationResult& r = *outcome.result;
    r.residual_rms.erase("station_rotation_rad+translation_m");
    double rotation = 0.0, translation = 0.0;
    for (const MotionPair& p : pairs) {
      const Isometry3d E =
          (p.A * r.head_T_device).inverse(Eigen::Isometry) * (r.head_T_device * p.B);
      rotation += std::pow(RotationAngle(E), 2);
      translation += E.translation().squaredNorm();
    }
    r.residual_rms["rotation_rad"] = std::sqrt(rotation / pairs.size());
    r.residual_rms["translation_m"] = std::sqrt(translation / pairs.size());
  }
  return outcome;
}

bool BaseStill(const CalibrationLog& log, const CalibrationOptions& options) {
  if (log.stations.empty()) return false;
  const Isometry3d first = log.stations.front().odom_T_head * log.stations.front().head_T_foot;
  for (const Station& s : log.stations) {
    const Isometry3d odom_T_foot = s.odom_T_head * s.head_T_foot;
    if ((odom_T_foot.translation() - first.translation()).norm() > options.base_still_m ||
        geometry::AngleBetween(geometry::RotationOf(odom_T_foot), geometry::RotationOf(first)) >
            options.base_still_rad) {
      return false;
    }
  }
  return true;
}

std::vector<HeightSample> HeightSamplesFromLog(const CalibrationLog& log) {
  std::vector<HeightSample> samples;
  for (const Station& s : log.stations) {
    if (s.floor) {
      samples.push_back(
          {s.floor->normal_in_device, s.head_T_foot.translation(), s.floor->height_m});
    }
  }
  return samples;
}

CalibrationOutcome Calibrate(const CalibrationLog& log, Method method,
                             const CalibrationOptions& options) {
  if (log.stations.size() < 2) {
    return CalibrationOutcome::Failure(
        FailureKind::kInvalidInput,
        "stations: " + std::to_string(log.stations.size()) +
            " station(s); at least 2 are needed, and 3 for the two transitions AX = XB needs");
  }
  auto pairs = PairsFromLog(log, options.motion);
  if (!pairs) return CalibrationOutcome::Failure(FailureKind::kInvalidInput, pairs.error());
  const std::vector<HeightSample> heights = HeightSamplesFromLog(log);
  const Observability o = AnalyzeObservability(*pairs, heights.size(), options.observability);
  auto chosen = ChooseMethod(o, method);
  if (!chosen) return CalibrationOutcome::Failure(FailureKind::kDegenerate, chosen.error());
  if (*chosen == Method::kHorizontal) return SolveHorizontal(*pairs, heights, options);
  if (BaseStill(log, options)) {
    // Only the stations that some transition uses.
    std::vector<bool> used(log.stations.size(), false);
    for (const Transition& t : log.transitions) used[t.from] = used[t.to] = true;
    std::vector<Station> stations;
    for (std::size_t i = 0; i < log.stations.size(); ++i) {
      if (used[i]) stations.push_back(log.stations[i]);
    }
    return SolveTwoRotationStations(stations, *pairs, options);
  }
  return SolveTwoRotation(*pairs, options);
}

}  // namespace holonav::calibration
