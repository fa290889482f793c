// The progress line's ETA: at the recent rate, so a run whose cost per interval grows (a string
// spinning up) is not promised a fraction of its remaining time. Exact arithmetic (1e-12).
#include <gtest/gtest.h>

#include <vector>

#include "annulus/coupling/simulation.hpp"

using annulus::progressEta_s;

TEST(SimulationProgress, EtaOfAnEvenRunIsItsRateTimesTheIntervalsLeft) {
  const std::vector<double> wall{0.0, 2.0, 4.0, 6.0, 8.0};  // 2 s per interval, 4 of 10 done
  EXPECT_NEAR(progressEta_s(wall, 10), 12.0, 1e-12);
}

TEST(SimulationProgress, EtaFollowsTheLastQuarterWhenTheCostGrows) {
  // 8 intervals done: six at 1 s, then two at 4 s (the ramp's end); 12 left. The last quarter
  // (2 intervals) runs at 4 s each: 48 s, where the mean since the start (2 s) would say 24 s.
  const std::vector<double> wall{0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 10.0, 14.0};
  EXPECT_NEAR(progressEta_s(wall, 20), 48.0, 1e-12);
}

TEST(SimulationProgress, EtaIsZeroAtTheEndAndBeforeTheFirstInterval) {
  EXPECT_EQ(progressEta_s({0.0}, 5), 0.0);
  EXPECT_EQ(progressEta_s({0.0, 1.0, 2.0}, 2), 0.0);
  EXPECT_NEAR(progressEta_s({0.0, 3.0}, 3), 6.0, 1e-12);  // one interval done: its own rate
}
