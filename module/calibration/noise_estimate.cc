#include "calibration/noise_estimate.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace holonav::calibration {

namespace {

/// The hat matrix H = U U^T's U: the left singular vectors of the directions the data
/// determine (singular values above 1e-9 of the largest).
Eigen::MatrixXd DeterminedBasis(const Eigen::MatrixXd& jacobian) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jacobian, Eigen::ComputeThinU);
  const Eigen::VectorXd& s = svd.singularValues();
  Eigen::Index rank = 0;
  while (rank < s.size() && s[rank] > 1e-9 * s[0]) ++rank;
  return svd.matrixU().leftCols(rank);
}

bool InRange(const NoiseBlock& b, const Eigen::MatrixXd& jacobian) {
  return b.first_row >= 0 && b.rows > 0 && b.first_row + b.rows <= jacobian.rows();
}

}  // namespace

std::vector<NoiseComponentSums> ComponentSums(const Eigen::MatrixXd& jacobian,
                                              const Eigen::VectorXd& residuals,
                                              const std::vector<NoiseBlock>& blocks,
                                              int components) {
  std::vector<NoiseComponentSums> sums(static_cast<std::size_t>(std::max(components, 0)));
  if (jacobian.rows() == 0 || jacobian.cols() == 0) return sums;
  const Eigen::MatrixXd U = DeterminedBasis(jacobian);
  for (const NoiseBlock& b : blocks) {
    if (!InRange(b, jacobian)) continue;
    const Eigen::MatrixXd U_b = U.middleRows(b.first_row, b.rows);
    const Eigen::MatrixXd R_b = Eigen::MatrixXd::Identity(b.rows, b.rows) - U_b * U_b.transpose();
    const Eigen::VectorXd e = residuals.segment(b.first_row, b.rows);
    for (const auto& [k, M] : b.components) {
      if (k < 0 || k >= components || M.rows() != b.rows || M.cols() != b.rows) continue;
      sums[static_cast<std::size_t>(k)].squares += e.dot(M * e);
      sums[static_cast<std::size_t>(k)].redundancy += (M * R_b).trace();
    }
  }
  return sums;
}

Eigen::MatrixXd ComponentInformation(const Eigen::MatrixXd& jacobian,
                                     const std::vector<NoiseBlock>& blocks, int components) {
  const int K = std::max(components, 0);
  Eigen::MatrixXd information = Eigen::MatrixXd::Zero(K, K);
  if (jacobian.rows() == 0 || jacobian.cols() == 0 || K == 0) return information;
  const Eigen::MatrixXd U = DeterminedBasis(jacobian);
  const Eigen::Index m = jacobian.rows();
  const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(m, m) - U * U.transpose();
  // R~ M_k: M_k is block-diagonal, so each block fills the block's columns of the product.
  std::vector<Eigen::MatrixXd> RM(static_cast<std::size_t>(K), Eigen::MatrixXd::Zero(m, m));
  for (const NoiseBlock& b : blocks) {
    if (!InRange(b, jacobian)) continue;
    for (const auto& [k, M] : b.components) {
      if (k < 0 || k >= K || M.rows() != b.rows || M.cols() != b.rows) continue;
      RM[static_cast<std::size_t>(k)].middleCols(b.first_row, b.rows) +=
          R.middleCols(b.first_row, b.rows) * M;
    }
  }
  for (int k = 0; k < K; ++k) {
    for (int l = k; l < K; ++l) {  // tr(A B) = sum of A .* B^T
      const double t = 0.5 * (RM[static_cast<std::size_t>(k)].array() *
                              RM[static_cast<std::size_t>(l)].transpose().array())
                                 .sum();
      information(k, l) = information(l, k) = t;
    }
  }
  return information;
}

std::vector<double> RelativeSigmaBounds(const Eigen::MatrixXd& information,
                                        const std::vector<bool>& estimated) {
  const int K = static_cast<int>(information.rows());
  std::vector<double> bounds(static_cast<std::size_t>(K), std::nan(""));
  std::vector<int> index;
  for (int k = 0; k < K && k < static_cast<int>(estimated.size()); ++k)
    if (estimated[static_cast<std::size_t>(k)]) index.push_back(k);
  const int n = static_cast<int>(index.size());
  if (n == 0) return bounds;
  Eigen::MatrixXd sub(n, n);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) sub(a, b) = information(index[a], index[b]);
  // Singular (or a component without information): those sigmas are not determined. The
  // eigen-decomposition tells which: a component with weight on a (near) null direction.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(sub);
  const Eigen::VectorXd& values = eig.eigenvalues();
  const double largest = std::max(values.maxCoeff(), 0.0);
  for (int a = 0; a < n; ++a) {
    double variance = 0.0;  // [I^-1]_aa over the determined directions
    bool undetermined = false;
    for (int e = 0; e < n; ++e) {
      const double w = eig.eigenvectors()(a, e) * eig.eigenvectors()(a, e);
      if (values[e] <= 1e-12 * largest || values[e] <= 0.0) {
        undetermined |= w > 1e-12;
        continue;
      }
      variance += w / values[e];
    }
    bounds[static_cast<std::size_t>(index[a])] =
        undetermined ? INFINITY : 0.5 * std::sqrt(variance);
  }
  return bounds;
}

double UpdatedSigma(const NoiseComponentSums& sums, double current_sigma, double prior_sigma,
                    double prior_dof) {
  const double squares_in_units = sums.squares * current_sigma * current_sigma;
  const double redundancy = std::max(0.0, sums.redundancy);
  if (redundancy + prior_dof <= 0.0) return current_sigma;
  return std::sqrt((squares_in_units + prior_dof * prior_sigma * prior_sigma) /
                   (redundancy + prior_dof));
}

}  // namespace holonav::calibration
