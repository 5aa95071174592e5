// holonav-bench-reanchoring: the ~66 m willow drive with 1 % HoloLens drift (tests/support/
// willow_drive.h), with and without re-anchoring, over seeds.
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
      "HoloLens drift at the end (cm) | re-anchors (refused) | collisions |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (int seed = 1; seed <= seeds; ++seed) {
    for (bool reanchoring : {false, true}) {
      const auto r = holonav::testing::DriveWillowRoute(reanchoring, seed, HOLONAV_SHARED_DATA);
      std::printf("| %d | %s | %s | %.1f | %.1f | %.1f | %.1f | %d (%d) | %d |\n", seed,
                  reanchoring ? "on" : "off", r.completed ? "yes" : r.failure.c_str(), r.distance_m,
                  100 * r.max_error_m, 100 * r.rms_error_m, 100 * r.final_drift_m, r.reanchors,
                  r.reanchor_refusals, r.collisions);
      std::fflush(stdout);
    }
  }
  return 0;
}
