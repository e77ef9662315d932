// Soak: 1500 frames of room_ball rendered, noised and scored in one process; peak resident
// memory may not grow by more than 5 % after the first 250 frames (a leak of about 12 KiB a
// frame fails it; `kinsim bench soak --frames 10000` looks for smaller ones).

#include <gtest/gtest.h>

#include "apps/soak.h"

namespace kinsim {
namespace {

TEST(Soak, PeakMemoryStaysFlatOverThousandsOfFrames) {
  harness::SoakOptions options;
  options.frames = 1500;
  options.sample_every = 250;
  const harness::SoakResult r = harness::RunSoak(options);
  ASSERT_EQ(r.samples.size(), 6u);
  EXPECT_TRUE(r.flat) << "peak grew by " << 100 * r.growth << " %";
  for (const auto& s : r.samples) {
    EXPECT_GT(s.depth_rmse_m, 0.0);   // the noise model ran and was scored
    EXPECT_LT(s.depth_rmse_m, 0.2);   // edges (foreground / background swaps) dominate the RMSE
  }
}

}  // namespace
}  // namespace kinsim
