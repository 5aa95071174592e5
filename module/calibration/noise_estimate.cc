#include "calibration/noise_estimate.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace holonav::calibration {

std::vector<NoiseComponentSums> ComponentSums(const Eigen::MatrixXd& jacobian,
                                              const Eigen::VectorXd& residuals,
                                              const std::vector<NoiseBlock>& blocks,
                                              int components) {
  std::vector<NoiseComponentSums> sums(static_cast<std::size_t>(std::max(components, 0)));
  if (jacobian.rows() == 0 || jacobian.cols() == 0) return sums;
  // The hat matrix H = U U^T over the left singular vectors of the determined directions.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(jacobian, Eigen::ComputeThinU);
  const Eigen::VectorXd& s = svd.singularValues();
  Eigen::Index rank = 0;
  while (rank < s.size() && s[rank] > 1e-9 * s[0]) ++rank;
  const Eigen::MatrixXd U = svd.matrixU().leftCols(rank);
  for (const NoiseBlock& b : blocks) {
    if (b.first_row < 0 || b.rows <= 0 || b.first_row + b.rows > jacobian.rows()) continue;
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

double UpdatedSigma(const NoiseComponentSums& sums, double current_sigma, double prior_sigma,
                    double prior_dof) {
  const double squares_in_units = sums.squares * current_sigma * current_sigma;
  const double redundancy = std::max(0.0, sums.redundancy);
  if (redundancy + prior_dof <= 0.0) return current_sigma;
  return std::sqrt((squares_in_units + prior_dof * prior_sigma * prior_sigma) /
                   (redundancy + prior_dof));
}

}  // namespace holonav::calibration
