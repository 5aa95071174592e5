#pragma once
// Normalised cross-correlation of two sampled signals at a lag, skipping missing (NaN) samples:
// used to find a time offset (hand-eye streams) and the encoder lag (localization).

#include <cmath>
#include <cstddef>
#include <optional>
#include <vector>

namespace holonav {

/// The Pearson correlation of x[k] and y[k + lag] over the k where both exist and are not NaN,
/// in [-1, 1]. `count` (optional) gets how many pairs were used. Empty when fewer than
/// `min_count` pairs exist or a signal is constant over them.
inline std::optional<double> LaggedCorrelation(const std::vector<double>& x,
                                               const std::vector<double>& y, long lag,
                                               std::size_t min_count,
                                               std::size_t* count = nullptr) {
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const long j = static_cast<long>(k) + lag;
    if (j < 0 || j >= static_cast<long>(y.size())) continue;
    const double a = x[k], b = y[static_cast<std::size_t>(j)];
    if (std::isnan(a) || std::isnan(b)) continue;
    sx += a;
    sy += b;
    sxx += a * a;
    syy += b * b;
    sxy += a * b;
    ++n;
  }
  if (count) *count = n;
  if (n < min_count || n == 0) return std::nullopt;
  const double vx = sxx - sx * sx / n, vy = syy - sy * sy / n;
  if (vx <= 1e-12 || vy <= 1e-12) return std::nullopt;
  return (sxy - sx * sy / n) / std::sqrt(vx * vy);
}

}  // namespace holonav
