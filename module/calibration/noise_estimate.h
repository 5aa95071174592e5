#pragma once
// Noise levels from the data: variance component estimation (Förstner 1979; Koch, "Parameter
// Estimation and Hypothesis Testing in Linear Models", §3.6). The residuals' covariance is a
// sum of components with unknown variances sigma_k^2,
//     Sigma = sum_k sigma_k^2 Q_k,
// (device rotation, device position, head encoders, leg encoders, floor normal, floor height:
// calibrate.cc). The problem is solved whitened with the current sigma_k; then, at the solution,
//     sigma_k^2 <- sigma_k^2 (e~^T M_k e~) / tr(M_k R~),    M_k = W sigma_k^2 Q_k W^T
// with e~ the whitened residuals, W the whitening (W Sigma W^T = I), R~ = I - J~ (J~^T J~)^+ J~^T
// the redundancy matrix of the whitened Jacobian J~; the traces sum to m - n over the
// components. For a component that owns residuals alone (Q_k a selector) this is
// sum e_i^2 / sum (1 - H_ii). Iterated to a fixed point it is the REML estimate. With few
// residuals a component's estimate is noisy (relative standard error ~ sqrt(2 / r_k)), so each
// carries its prior sigma as `prior_dof` pseudo-observations (a conjugate inverse-gamma prior):
//     sigma_k^2 <- (sigma_k^2 e~^T M_k e~ + prior_dof sigma_prior^2) / (tr(M_k R~) + prior_dof).
// The Jacobian is taken block-diagonal in the noise: residual blocks are independent.

#include <Eigen/Core>
#include <utility>
#include <vector>

namespace holonav::calibration {

/// Rows [first_row, first_row + rows) of the whitened residual vector whose noise is
/// sum_k components[k].second (each M_k, rows x rows; they sum to the identity on the rows
/// that carry noise, zero on rows that are identically zero).
struct NoiseBlock {
  int first_row = 0;
  int rows = 0;
  std::vector<std::pair<int, Eigen::MatrixXd>> components;  ///< (component index, M_k)
};

struct NoiseComponentSums {
  double squares = 0.0;     ///< e~^T M_k e~ over the blocks
  double redundancy = 0.0;  ///< tr(M_k R~) over the blocks: the component's share of m - n
};

/// Per component, the sums above. `jacobian` is m x n (whitened, at the solution), `residuals`
/// m (whitened). Directions the data do not determine (singular values below 1e-9 of the
/// largest) are left out of the hat matrix.
std::vector<NoiseComponentSums> ComponentSums(const Eigen::MatrixXd& jacobian,
                                              const Eigen::VectorXd& residuals,
                                              const std::vector<NoiseBlock>& blocks,
                                              int components);

/// The REML Fisher information of the components' log variances at the solution,
///     I_kl = 1/2 tr(R~ M_k R~ M_l)    (components x components),
/// with M_k embedded block-diagonally in the m x m whitened residuals (same arguments as
/// ComponentSums). Its inverse bounds the variance of any unbiased estimate of log sigma_k^2
/// (Cramér-Rao) from these residuals alone, the prior not counted.
Eigen::MatrixXd ComponentInformation(const Eigen::MatrixXd& jacobian,
                                     const std::vector<NoiseBlock>& blocks, int components);

/// From ComponentInformation: per component, the Cramér-Rao bound of an estimate of its sigma
/// as a fraction of it (1/2 sqrt([I^-1]_kk), the estimated components jointly; the others are
/// known and left out). +infinity where the data do not determine it (the information of the
/// components that are estimated is singular, or the component has none); NaN for a component
/// that is not estimated.
std::vector<double> RelativeSigmaBounds(const Eigen::MatrixXd& information,
                                        const std::vector<bool>& estimated);

/// One update of a component's sigma (units of the prior) from its sums at `current_sigma`.
double UpdatedSigma(const NoiseComponentSums& sums, double current_sigma, double prior_sigma,
                    double prior_dof);

}  // namespace holonav::calibration
