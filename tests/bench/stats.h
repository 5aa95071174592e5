#pragma once
// Summary statistics for the benchmarks.

#include <algorithm>
#include <cmath>
#include <vector>

namespace holonav::bench {

/// The p-quantile (p in [0, 1]) with linear interpolation; NaN entries are ignored; NaN when
/// nothing is left.
inline double Percentile(std::vector<double> v, double p) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = p * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  return i + 1 < v.size() ? v[i] + (pos - i) * (v[i + 1] - v[i]) : v[i];
}

}  // namespace holonav::bench
