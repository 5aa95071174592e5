#pragma once
// The re-anchoring experiment on the simulated robot (issue: alignment): Pepper drives a ~59 m
// route through the willow floor map while the simulated HoloLens drifts (1 % of distance,
// docs/simulation.md), and the full localizer runs on its poses. The base is steered by DWA on
// the true pose so that every run follows the same route; what is measured is the localizer's
// error against the truth, with or without re-anchoring.
//   - The initial alignment is done from the whole mesh with a guess 0.5 m and 8° off.
//   - Re-anchoring aligns the mesh the device sees around it now: the true walls through the
//     device's current drift E (docs/simulation.md).

#include <cstdint>
#include <string>

namespace holonav::testing {

struct DriveReport {
  bool completed = false;    ///< every route leg reached
  std::string failure;       ///< why not
  double distance_m = 0.0;   ///< driven (true)
  double max_error_m = 0.0;  ///< localized foot vs the truth, over the route
  double rms_error_m = 0.0;
  double final_drift_m = 0.0;  ///< the HoloLens' own position drift at the end
  int reanchors = 0;
  int reanchor_refusals = 0;
  int collisions = 0;
  double sim_seconds = 0.0;
};

DriveReport DriveWillowRoute(bool reanchoring, std::uint64_t seed, const std::string& shared_data);

}  // namespace holonav::testing
