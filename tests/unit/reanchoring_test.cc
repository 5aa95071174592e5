// Re-anchoring on the simulated 66 m willow drive keeps the localization error bounded.
#include <gtest/gtest.h>

#include "support/willow_drive.h"

namespace holonav::testing {
namespace {

TEST(Reanchoring, KeepsTheErrorBoundOnADriftingDrive) {
  const DriveReport with = DriveWillowRoute(true, 3, HOLONAV_SHARED_DATA);
  ASSERT_TRUE(with.completed) << with.failure;
  EXPECT_GT(with.distance_m, 55.0);
  EXPECT_EQ(with.collisions, 0);
  EXPECT_GE(with.reanchors, 8);
  EXPECT_LT(with.max_error_m, 0.15);
  EXPECT_LT(with.mount_error_mm, 3.0);  // the calibration behavior's mount, not the truth
  // Without re-anchoring the drift is real: steering on the drifting pose, the robot does not
  // complete the route, or its error is more than twice as large.
  const DriveReport without = DriveWillowRoute(false, 3, HOLONAV_SHARED_DATA);
  EXPECT_TRUE(!without.completed || without.max_error_m > 2.0 * with.max_error_m)
      << without.failure << " " << without.max_error_m;
}

}  // namespace
}  // namespace holonav::testing
