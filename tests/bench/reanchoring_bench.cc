// holonav-bench-reanchoring: the ~59 m willow drive with 1 % HoloLens drift, closed loop (the
// calibrated mount, the aligner's anchor, a changed site, steering on the localized pose:
// tests/support/willow_drive.h), with and without re-anchoring, over seeds.
//   holonav-bench-reanchoring [--seeds N]

#include <cstdio>
#include <cstring>

#include "support/willow_drive.h"

int main(int argc, char** argv) {
  int seeds = 5;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--seeds") == 0) seeds = std::max(1, std::atoi(argv[i + 1]));
  }
  std::printf("## Re-anchoring (holonav-bench-reanchoring --seeds %d)\n\n", seeds);
  std::printf(
      "| seed | re-anchoring | completed | distance (m) | max error (cm) | RMS error (cm) | "
      "HoloLens drift at the end (cm) | re-anchors (refused) | collisions | calibrated mount "
      "error (mm, mrad) | initial alignment error at the device (cm) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (int seed = 1; seed <= seeds; ++seed) {
    for (bool reanchoring : {false, true}) {
      const auto r = holonav::testing::DriveWillowRoute(reanchoring, seed, HOLONAV_SHARED_DATA);
      std::printf(
          "| %d | %s | %s | %.1f | %.1f | %.1f | %.1f | %d (%d) | %d | %.2f, %.2f | %.1f |\n", seed,
          reanchoring ? "on" : "off", r.completed ? "yes" : r.failure.c_str(), r.distance_m,
          100 * r.max_error_m, 100 * r.rms_error_m, 100 * r.final_drift_m, r.reanchors,
          r.reanchor_refusals, r.collisions, r.mount_error_mm, r.mount_error_mrad,
          100 * r.initial_alignment_error_m);
      std::fflush(stdout);
    }
  }
  return 0;
}
