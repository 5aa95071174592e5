#pragma once
// The re-anchoring experiment on the simulated robot, closed loop (issue 16): Pepper drives a
// ~59 m route through the willow floor map while the simulated HoloLens drifts (1 % of
// distance, docs/simulation.md), and the full localizer runs on its poses. Nothing is given
// the truth:
//   - the mount is the one the calibration behavior measures on this robot first (two-rotation,
//     the app's floor plane with its documented error);
//   - the initial alignment is the aligner's, from the mesh within 8 m of the device, a guess
//     0.6 m and 12 degrees off at the device, turning about the device's reported position,
//     which is also the anchor;
//   - the site changed since the map was drawn (furniture, people, glass, open doors:
//     sim::SiteChanges) and re-anchoring aligns the mesh the device sees around it now (the
//     changed walls through the device's current drift E);
//   - DWA steers on the localized pose (the latest `ok` one), so a drifting localization drives
//     the robot off its path: the route may not be completed, or collide.
// What is measured is the localizer's error against the truth, with or without re-anchoring.

#include <cmath>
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
  double mount_error_mm = NAN, mount_error_mrad = NAN;  ///< the calibrated mount vs the truth
  double initial_alignment_error_m = NAN;               ///< at the device
};

DriveReport DriveWillowRoute(bool reanchoring, std::uint64_t seed, const std::string& shared_data);

}  // namespace holonav::testing
