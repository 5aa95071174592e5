#include "calibration/calibrate.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <memory>

#include "calibration/cost_functors.h"
#include "calibration/noise_estimate.h"
#include "geometry/rigid_transform.h"

namespace holonav::calibration {

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

namespace {

bool Positive(double v) { return std::isfinite(v) && v > 0.0; }

/// The median of whitened residual norms, and whether one is an outlier against it: beyond
/// `sigmas` sqrt(dims) and 3x the median (the noise estimate leaves such terms out, the
/// statistics flag them).
double MedianNorm(std::vector<double> norms) {
  if (norms.empty()) return 0.0;
  std::nth_element(norms.begin(), norms.begin() + norms.size() / 2, norms.end());
  return norms[norms.size() / 2];
}
bool IsOutlier(double norm, int dims, double median, double sigmas) {
  return norm > sigmas * std::sqrt(static_cast<double>(dims)) && norm > 3.0 * median;
}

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

/// One noise component (noise_estimate.h): residuals that carry it alone (a group, whitened by
/// ScaledCost) or a source inside correlated station blocks (StationNoise).
struct NoiseComponent {
  std::string name;             ///< CalibrationResult::noise_sigma key, e.g. "device_rotation_rad"
  double prior_sigma;           ///< the option's value (baked into a group's functors)
  bool estimate;                ///< false: stays at the prior
  double sigma;                 ///< current
  bool at_least_prior = false;  ///< an estimate below prior_sigma is raised to it
};

/// A cost whose residuals (and Jacobian rows) are multiplied by their group's current
/// prior_sigma / sigma (group -1: by 1), so that the noise estimate can re-weight groups
/// without rebuilding the problem.
class ScaledCost : public ceres::CostFunction {
 public:
  ScaledCost(ceres::CostFunction* inner, std::vector<int> group_of_residual,
             const std::vector<NoiseComponent>* components)
      : inner_(inner), group_of_residual_(std::move(group_of_residual)), components_(components) {
    set_num_residuals(inner->num_residuals());
    *mutable_parameter_block_sizes() = inner->parameter_block_sizes();
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (!inner_->Evaluate(parameters, residuals, jacobians)) return false;
    const std::vector<int32_t>& sizes = parameter_block_sizes();
    for (int i = 0; i < num_residuals(); ++i) {
      const double k = Scale(group_of_residual_[i]);
      residuals[i] *= k;
      if (jacobians == nullptr) continue;
      for (std::size_t b = 0; b < sizes.size(); ++b) {
        if (jacobians[b] == nullptr) continue;
        for (int c = 0; c < sizes[b]; ++c) jacobians[b][i * sizes[b] + c] *= k;
      }
    }
    return true;
  }
  const ceres::CostFunction& inner() const { return *inner_; }
  const std::vector<int>& groups() const { return group_of_residual_; }

 private:
  double Scale(int group) const {
    if (group < 0) return 1.0;
    const NoiseComponent& c = (*components_)[static_cast<std::size_t>(group)];
    return c.prior_sigma / c.sigma;
  }
  std::unique_ptr<ceres::CostFunction> inner_;
  std::vector<int> group_of_residual_;
  const std::vector<NoiseComponent>* components_;
};

/// One residual block, remembered for the per-term statistics after solving.
struct Term {
  std::string name;  ///< residual_rms key, e.g. "translation_m"
  double sigma;      ///< the functor's baked sigma, to turn its residuals back into units
  std::size_t pair;  ///< the transition or station it belongs to (SIZE_MAX: none)
  ScaledCost* cost;  ///< owned by the problem
  std::vector<double*> blocks;
  ceres::ResidualBlockId id;
};

/// The component indices of a station's noise sources (StationNoise).
struct StationComponents {
  int device_rotation, device_translation, encoders, floor_normal;
};

/// The noise of one station's raw residual (StationCost, 8 rows) as a sum of independent
/// sources, Sigma = sum_k sigma_k^2 J_k J_k^T, each mapped into the residual by J_k at the
/// current X (E = X^-1 dA X for a head error dA; rows: rotation, position, floor):
///   device_rotation_rad (3):  the device's station pose turned in its frame by phi; the floor's
///                             normal reaches the device frame through the same pose (the app
///                             sends the plane in its world frame), so it turns too: [I; 0; -U^T
///                             R_X]
///   device_translation_m (3): its position: [0; I; 0]
///   encoders_rad (5, one sigma per joint: the same encoders): each joint's error turns the head
///                             about the joint's axis a through a point p on it (head frame),
///                             [R_X^T; -R_X^T [t_X - p]x; -U^T] a, for HeadYaw (a: the vertical,
///                             the torso's taken as the foot's; p: the head's origin), HeadPitch
///                             (the head's y; its origin), KneePitch, HipPitch (the foot's y)
///                             and HipRoll (the foot's x) at their heights above the foot
///                             (CalibrationOptions::*_height_m, Pepper's URDF)
///   floor_normal_rad (2):     the floor plane's tilt: [0; 0; I]  (floor stations only)
/// where U = (u1, u2) is the floor rows' basis. Without a floor sample the floor rows are zero
/// and left out of Sigma. W = L^-1 (Sigma = L L^T).
struct StationNoise {
  StationComponents components;
  std::vector<std::pair<Vector3d, Vector3d>> joints;  ///< (axis, point) in the head frame
  bool floor = false;
  Eigen::Matrix<double, 3, 2> U;
  StationCost::Matrix8 W = StationCost::Matrix8::Identity();
  std::size_t term = 0;  ///< index in terms_

  /// J_k for each source at X, (component, 8 x dim).
  std::vector<std::pair<int, Eigen::MatrixXd>> Sources(const Isometry3d& X) const {
    const Eigen::Matrix3d Rt = X.rotation().transpose();
    auto turn_about = [&](const Vector3d& p) {
      Eigen::Matrix<double, 8, 3> J = Eigen::Matrix<double, 8, 3>::Zero();
      J.topRows<3>() = Rt;
      J.middleRows<3>(3) = -Rt * geometry::Skew(Vector3d(X.translation() - p));
      if (floor) J.bottomRows<2>() = -U.transpose();
      return J;
    };
    std::vector<std::pair<int, Eigen::MatrixXd>> sources;
    Eigen::Matrix<double, 8, 3> rotation = Eigen::Matrix<double, 8, 3>::Zero();
    rotation.topRows<3>().setIdentity();
    if (floor) rotation.bottomRows<2>() = -U.transpose() * X.rotation();
    Eigen::Matrix<double, 8, 3> translation = Eigen::Matrix<double, 8, 3>::Zero();
    translation.middleRows<3>(3).setIdentity();
    sources.emplace_back(components.device_rotation, rotation);
    sources.emplace_back(components.device_translation, translation);
    Eigen::MatrixXd encoders(8, static_cast<Eigen::Index>(joints.size()));
    for (std::size_t j = 0; j < joints.size(); ++j) {
      encoders.col(static_cast<Eigen::Index>(j)) = turn_about(joints[j].second) * joints[j].first;
    }
    sources.emplace_back(components.encoders, encoders);
    if (floor) {
      Eigen::Matrix<double, 8, 2> plane = Eigen::Matrix<double, 8, 2>::Zero();
      plane.bottomRows<2>().setIdentity();
      sources.emplace_back(components.floor_normal, plane);
    }
    return sources;
  }

  /// Sigma at X with the components' current sigmas (rows 6-7 zero without a floor sample).
  StationCost::Matrix8 Covariance(const Isometry3d& X,
                                  const std::vector<NoiseComponent>& sigmas) const {
    StationCost::Matrix8 sigma = StationCost::Matrix8::Zero();
    for (const auto& [k, J] : Sources(X)) {
      const double s = sigmas[static_cast<std::size_t>(k)].sigma;
      sigma += s * s * J * J.transpose();
    }
    return sigma;
  }

  /// W from Sigma at X (on the rows that carry noise).
  void UpdateWhitening(const Isometry3d& X, const std::vector<NoiseComponent>& sigmas) {
    const StationCost::Matrix8 sigma = Covariance(X, sigmas);
    const int n = floor ? 8 : 6;
    const Eigen::MatrixXd L = sigma.topLeftCorner(n, n).llt().matrixL();
    W.setZero();
    W.topLeftCorner(n, n) = L.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(n, n));
  }

  /// M_k = W sigma_k^2 J_k J_k^T W^T per source (noise_estimate.h).
  std::vector<std::pair<int, Eigen::MatrixXd>> Components(
      const Isometry3d& X, const std::vector<NoiseComponent>& sigmas) const {
    std::vector<std::pair<int, Eigen::MatrixXd>> m;
    for (const auto& [k, J] : Sources(X)) {
      const double s = sigmas[static_cast<std::size_t>(k)].sigma;
      const Eigen::MatrixXd WJ = W * J;
      m.emplace_back(k, s * s * WJ * WJ.transpose());
    }
    return m;
  }
};

class MountProblem {
 public:
  MountProblem(const Isometry3d& initial, const CalibrationOptions& options)
      : x_(initial), options_(options) {
    problem_.AddParameterBlock(x_.quaternion, 4, new ceres::EigenQuaternionManifold);
    problem_.AddParameterBlock(x_.translation, 3);
  }

  /// The index of the noise component `name` (made on first use with `prior_sigma`). Its sigma
  /// is estimated from the residuals when `estimate` and options.estimate_noise, and never below
  /// the prior when `at_least_prior`.
  int Component(const std::string& name, double prior_sigma, bool estimate,
                bool at_least_prior = false) {
    for (std::size_t k = 0; k < components_.size(); ++k) {
      if (components_[k].name == name) return static_cast<int>(k);
    }
    components_.push_back(
        {name, prior_sigma, estimate && options_.estimate_noise, prior_sigma, at_least_prior});
    return static_cast<int>(components_.size()) - 1;
  }

  /// Terms on X's rotation, on X, and on a nuisance pose and X; `groups` gives each residual's
  /// noise component (one entry: all of them; -1: already whitened).
  void AddRotationTerm(const std::string& name, double sigma, std::size_t pair,
                       ceres::CostFunction* cost, std::vector<int> groups) {
    Add(name, sigma, pair, cost, {x_.quaternion}, std::move(groups));
  }
  void AddMountTerm(const std::string& name, double sigma, std::size_t pair,
                    ceres::CostFunction* cost, std::vector<int> groups) {
    Add(name, sigma, pair, cost, {x_.quaternion, x_.translation}, std::move(groups));
  }
  /// A second unknown pose (a nuisance such as world_T_odom), and terms on it and X.
  void AddNuisancePose(const Isometry3d& initial) {
    y_ = std::make_unique<MountParameters>(initial);
    problem_.AddParameterBlock(y_->quaternion, 4, new ceres::EigenQuaternionManifold);
    problem_.AddParameterBlock(y_->translation, 3);
  }
  /// A station (StationCost on Y and X) whitened by its own StationNoise.
  void AddStation(std::size_t index, const Station& s, const StationComponents& components) {
    auto noise = std::make_unique<StationNoise>();
    noise->components = components;
    const Vector3d up_in_head = s.head_T_foot.rotation() * Vector3d::UnitZ();
    const Eigen::Matrix3d R_head_foot = s.head_T_foot.rotation();
    auto above_foot = [&](double h) { return s.head_T_foot * Vector3d(0.0, 0.0, h); };
    noise->joints = {{up_in_head, Vector3d::Zero()},
                     {Vector3d::UnitY(), Vector3d::Zero()},
                     {R_head_foot * Vector3d::UnitY(), above_foot(options_.knee_pitch_height_m)},
                     {R_head_foot * Vector3d::UnitY(), above_foot(options_.hip_pitch_height_m)},
                     {R_head_foot * Vector3d::UnitX(), above_foot(options_.hip_roll_height_m)}};
    noise->floor = s.floor.has_value() && options_.use_floor_in_two_rotation;
    noise->U = StationCost::FloorBasis(up_in_head);
    noise->UpdateWhitening(x_.ToTransform(), components_);
    noise->term = terms_.size();
    dead_rows_ += noise->floor ? 0 : 2;
    Add("station", 1.0, index,
        StationCost::Create(s.odom_T_head, s.world_T_device,
                            noise->floor ? &s.floor->normal_in_device : nullptr, up_in_head,
                            &noise->W),
        {y_->quaternion, y_->translation, x_.quaternion, x_.translation}, {-1});
    stations_.push_back(std::move(noise));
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
    const MountParameters x_initial = x_;
    const std::optional<MountParameters> y_initial =
        y_ ? std::optional<MountParameters>(*y_) : std::nullopt;
    int iterations = 0, noise_rounds = 0;
    for (;;) {
      ceres::Solve(solver, &problem_, &summary);
      if (!summary.IsSolutionUsable()) {
        return CalibrationOutcome::Failure(FailureKind::kSolverFailed,
                                           "the solver failed: " + summary.message);
      }
      iterations += static_cast<int>(summary.iterations.size());
      ++noise_rounds;
      const bool moved = UpdateNoise(noise_rounds >= options_.max_noise_rounds);
      // The stations' whitening follows X even when no sigma is estimated.
      for (auto& station : stations_) station->UpdateWhitening(x_.ToTransform(), components_);
      if (!moved || noise_rounds >= options_.max_noise_rounds) break;
    }
    CalibrationResult result;
    result.method = method;
    result.head_T_device = x_.ToTransform();
    result.linear_head_T_device = linear;
    result.initial_cost = CostAt(x_initial, y_initial);
    result.final_cost = summary.final_cost;
    result.iterations = iterations;
    result.noise_rounds = noise_rounds;
    result.transitions = transitions;
    result.height_samples = heights;
    for (const NoiseComponent& c : components_) result.noise_sigma[c.name] = c.sigma;
    if (information_.rows() == static_cast<Eigen::Index>(components_.size())) {
      std::vector<bool> estimated;
      for (const NoiseComponent& c : components_) estimated.push_back(c.estimate);
      const std::vector<double> bounds = RelativeSigmaBounds(information_, estimated);
      for (std::size_t k = 0; k < components_.size(); ++k)
        if (components_[k].estimate) result.noise_sigma_bound[components_[k].name] = bounds[k];
    }
    if (summary.termination_type == ceres::NO_CONVERGENCE) {
      result.warnings.push_back("the solver stopped at its iteration limit (" +
                                std::to_string(options_.max_iterations) + ")");
    }
    result.station_formulation = groups_are_stations_;
    Statistics(outlier_groups_, &result);
    Uncertainty(summary.num_residuals_reduced - dead_rows_, &result);
    return CalibrationOutcome{result, FailureKind::kSolverFailed, ""};
  }

 private:
  void Add(const std::string& name, double sigma, std::size_t group, ceres::CostFunction* cost,
           std::vector<double*> blocks, std::vector<int> groups) {
    if (groups.size() == 1) {
      groups.assign(static_cast<std::size_t>(cost->num_residuals()), groups[0]);
    }
    auto* scaled = new ScaledCost(cost, std::move(groups), &components_);
    const ceres::ResidualBlockId id =
        problem_.AddResidualBlock(scaled, new ceres::HuberLoss(options_.huber_scale), blocks);
    terms_.push_back({name, sigma, group, scaled, std::move(blocks), id});
    if (group != SIZE_MAX) outlier_groups_ = std::max(outlier_groups_, group + 1);
  }

  /// The cost with the current weights at other parameter values (the problem is left as it
  /// was).
  double CostAt(const MountParameters& x, const std::optional<MountParameters>& y) {
    const MountParameters x_now = x_;
    const std::optional<MountParameters> y_now =
        y_ ? std::optional<MountParameters>(*y_) : std::nullopt;
    x_ = x;
    if (y_ && y) *y_ = *y;
    double cost = NAN;
    problem_.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
    x_ = x_now;
    if (y_ && y_now) *y_ = *y_now;
    return cost;
  }

  /// One round of variance component estimation (noise_estimate.h) at the current solution:
  /// new sigmas for the estimated components; true when one moved by more than the tolerance
  /// (the problem is then solved again with the new weights). The round that ends the loop
  /// (none moved, or `last_round`) also keeps the components' information (information_).
  bool UpdateNoise(bool last_round) {
    bool any = false;
    for (const NoiseComponent& c : components_) any |= c.estimate;
    if (!any) return false;
    ceres::Problem::EvaluateOptions evaluate;
    evaluate.apply_loss_function = false;
    for (const Term& term : terms_) evaluate.residual_blocks.push_back(term.id);
    double cost = 0.0;
    std::vector<double> residuals;
    ceres::CRSMatrix crs;
    if (!problem_.Evaluate(evaluate, &cost, &residuals, nullptr, &crs)) return false;
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
    for (int r = 0; r < crs.num_rows; ++r) {
      for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
    }
    // Rows follow evaluate.residual_blocks, the order of terms_: a group's residual is a block
    // of one row (M = 1); a station is a block of eight (StationNoise::Components). A term that
    // the outlier check would flag (its whitened norm beyond outlier_sigmas sqrt(dims) and 3x
    // the median) is left out, so that one glitch does not inflate its component's sigma.
    std::vector<std::size_t> first_row(terms_.size(), 0);
    std::vector<double> norms;
    int row = 0;
    for (std::size_t t = 0; t < terms_.size(); ++t) {
      first_row[t] = static_cast<std::size_t>(row);
      const int dims = terms_[t].cost->num_residuals();
      double n2 = 0.0;
      for (int i = 0; i < dims; ++i)
        n2 += residuals[static_cast<std::size_t>(row + i)] *
              residuals[static_cast<std::size_t>(row + i)];
      norms.push_back(std::sqrt(n2));
      row += dims;
    }
    const double median = MedianNorm(norms);
    auto outlier = [&](std::size_t t) {
      return IsOutlier(norms[t], terms_[t].cost->num_residuals(), median, options_.outlier_sigmas);
    };
    std::vector<NoiseBlock> blocks;
    for (std::size_t t = 0; t < terms_.size(); ++t) {
      if (outlier(t)) continue;
      const std::vector<int>& groups = terms_[t].cost->groups();
      for (std::size_t i = 0; i < groups.size(); ++i) {
        if (groups[i] < 0) continue;
        blocks.push_back({static_cast<int>(first_row[t] + i),
                          1,
                          {{groups[i], Eigen::MatrixXd::Identity(1, 1)}}});
      }
    }
    const Isometry3d X = x_.ToTransform();
    for (const auto& station : stations_) {
      if (outlier(station->term)) continue;
      blocks.push_back(
          {static_cast<int>(first_row[station->term]), 8, station->Components(X, components_)});
    }
    const Eigen::VectorXd r = Eigen::Map<const Eigen::VectorXd>(residuals.data(), residuals.size());
    const std::vector<NoiseComponentSums> sums =
        ComponentSums(J, r, blocks, static_cast<int>(components_.size()));
    bool moved = false;
    for (std::size_t k = 0; k < components_.size(); ++k) {
      NoiseComponent& c = components_[k];
      if (!c.estimate) continue;
      double updated = UpdatedSigma(sums[k], c.sigma, c.prior_sigma, options_.noise_prior_dof);
      if (c.at_least_prior) updated = std::max(updated, c.prior_sigma);
      moved |= std::abs(updated / c.sigma - 1.0) > options_.noise_tolerance;
      c.sigma = updated;
    }
    // At the sigmas this round weighed with (the last solve's), as the sums above.
    if (!moved || last_round)
      information_ = ComponentInformation(J, blocks, static_cast<int>(components_.size()));
    return moved;
  }

  /// Per-term RMS (in units) and outlier transitions (whitened residual norm, no robust loss).
  void Statistics(std::size_t transitions, CalibrationResult* result) const {
    std::map<std::string, std::pair<double, int>> sums;
    std::vector<double> pair_norm2(transitions, 0.0);
    std::vector<int> pair_dims(transitions, 0);
    for (const Term& term : terms_) {
      // Units from the functor's own sigma; the outlier check on the current weights.
      std::vector<double> r(term.cost->num_residuals());
      term.cost->inner().Evaluate(term.blocks.data(), r.data(), nullptr);
      double units2 = 0.0;
      for (double v : r) units2 += v * v * term.sigma * term.sigma;
      term.cost->Evaluate(term.blocks.data(), r.data(), nullptr);
      double n2 = 0.0;
      for (double v : r) n2 += v * v;
      auto& [sum, count] = sums[term.name];
      sum += units2;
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
    const double median = MedianNorm(norms);
    for (std::size_t i = 0; i < transitions; ++i) {
      if (pair_dims[i] == 0) continue;
      if (IsOutlier(norms[i], pair_dims[i], median, options_.outlier_sigmas)) {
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
  std::vector<NoiseComponent> components_;
  /// ComponentInformation at the last noise round (empty without one).
  Eigen::MatrixXd information_;
  std::vector<std::unique_ptr<StationNoise>> stations_;
  int dead_rows_ = 0;  ///< StationCost's floor rows of stations without a floor sample
  std::size_t outlier_groups_ = 0;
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
        std::pair{"sigma_device_rotation_rad", sigma_device_rotation_rad},
        std::pair{"sigma_device_translation_m", sigma_device_translation_m},
        std::pair{"sigma_encoder_rad", sigma_encoder_rad},
        std::pair{"sigma_floor_normal_rad", sigma_floor_normal_rad},
        std::pair{"sigma_floor_height_m", sigma_floor_height_m},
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
  if (!(std::isfinite(noise_prior_dof) && noise_prior_dof >= 0.0))
    return Status::Failure("calibration option noise_prior_dof must be >= 0");
  for (auto [name, v] : {std::pair{"knee_pitch_height_m", knee_pitch_height_m},
                         std::pair{"hip_pitch_height_m", hip_pitch_height_m},
                         std::pair{"hip_roll_height_m", hip_roll_height_m}}) {
    if (!(std::isfinite(v) && v >= 0.0))
      return Status::Failure(std::string("calibration option ") + name + " must be >= 0");
  }
  if (max_noise_rounds < 1)
    return Status::Failure("calibration option max_noise_rounds must be >= 1");
  if (!Positive(noise_tolerance))
    return Status::Failure("calibration option noise_tolerance must be > 0");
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
  const int rotation = problem.Component("rotation_rad", options.sigma_rotation_rad, true);
  const int translation = problem.Component("translation_m", options.sigma_translation_m, true);
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const MotionPair& p = pairs[i];
    problem.AddRotationTerm(
        "rotation_rad", options.sigma_rotation_rad, i,
        RotationConsistencyCost::Create(geometry::RotationOf(p.A), geometry::RotationOf(p.B),
                                        options.sigma_rotation_rad),
        {rotation});
    problem.AddMountTerm("translation_m", options.sigma_translation_m, i,
                         TranslationConsistencyCost::Create(p.A, p.B, options.sigma_translation_m),
                         {translation});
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
  // The horizontal terms keep their option sigmas: f1 and f3 are cross products (3 residuals,
  // 2 degrees of freedom), which the redundancy count of the noise estimate does not handle.
  MountProblem problem(linear, options);
  const int axis = problem.Component("axis_f1_rad", options.sigma_axis_rad, false);
  const int angle = problem.Component("angle_f3_rad", options.sigma_angle_rad, false);
  const int angle_rotation =
      problem.Component("angle_f3_rotation_rad", options.sigma_angle_rotation_rad, false);
  const int height = problem.Component("height_f2_m", options.sigma_height_m, false);
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const MotionPair& p = pairs[i];
    if (p.kind == TransitionKind::kRotation) {
      const auto [k_A, k_B] = Axes(p);
      problem.AddRotationTerm("axis_f1_rad", options.sigma_axis_rad, i,
                              AxisAlignmentCost::Create(k_A, k_B, options.sigma_axis_rad), {axis});
    }
    const bool spin = p.kind == TransitionKind::kRotation;
    const double sigma = spin ? options.sigma_angle_rotation_rad : options.sigma_angle_rad;
    problem.AddMountTerm("angle_f3_rad", sigma, i, SideAngleCost::Create(p.A, p.B, sigma),
                         {spin ? angle_rotation : angle});
  }
  for (const HeightSample& s : heights) {
    problem.AddMountTerm("height_f2_m", options.sigma_height_m, SIZE_MAX,
                         FloorHeightCost::Create(s.normal_in_device, s.p_foot_head, s.height_m,
                                                 options.sigma_height_m),
                         {height});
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
  const StationComponents components{
      problem.Component("device_rotation_rad", options.sigma_device_rotation_rad, true),
      problem.Component("device_translation_m", options.sigma_device_translation_m, true),
      problem.Component("encoders_rad", options.sigma_encoder_rad, true),
      problem.Component("floor_normal_rad", options.sigma_floor_normal_rad, true,
                        options.floor_sigmas_at_least_prior)};
  const int height = problem.Component("floor_height_m", options.sigma_floor_height_m, true,
                                       options.floor_sigmas_at_least_prior);
  std::size_t floor_samples = 0;
  for (std::size_t i = 0; i < stations.size(); ++i) {
    const Station& s = stations[i];
    problem.AddStation(i, s, components);
    if (!s.floor || !options.use_floor_in_two_rotation) continue;
    ++floor_samples;
    problem.AddMountTerm(
        "height_f2_m", options.sigma_floor_height_m, i,
        FloorHeightCost::Create(s.floor->normal_in_device, s.head_T_foot.translation(),
                                s.floor->height_m, options.sigma_floor_height_m),
        {height});
  }
  CalibrationOutcome outcome =
      problem.Solve(Method::kTwoRotation, pairs.size(), floor_samples, linear);
  if (outcome.ok()) {
    // Per-term RMS in units: evaluate the AX = XB errors of the log's transitions.
    CalibrationResult& r = *outcome.result;
    r.residual_rms.erase("station");
    double rotation = 0.0, translation = 0.0, normal = 0.0;
    for (const Station& s : stations) {
      if (!s.floor || !options.use_floor_in_two_rotation) continue;
      const Vector3d up_in_head = s.head_T_foot.rotation() * Vector3d::UnitZ();
      normal += std::pow(
          std::asin(std::min(
              1.0,
              up_in_head.cross(r.head_T_device.rotation() * s.floor->normal_in_device).norm())),
          2);
    }
    if (floor_samples > 0) r.residual_rms["floor_normal_rad"] = std::sqrt(normal / floor_samples);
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
