// Accuracy of the calibration task against the simulator's truth, over several seeds (a
// minute: the accuracy label, not the quick set).
#include <cmath>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "algorithms/registry.h"
#include "apps/paths.h"
#include "apps/runner.h"
#include "tests/test_util.h"

namespace kinsim::harness {
namespace {

using kinsim::testing::TempDir;

// Seed 001's Fig. 7 on held-out walls, for every device of a three-Kinect rig and three seeds:
// the regional quadratic removes most of the bias (a fifth of the raw RMS or less, in every
// depth bin), the global fits cannot follow a field that varies across the image and stay
// near the raw device, and the identity is the raw device.
TEST(Calib, RegionalQuadraticBeatsTheGlobalFitsOnHeldOutWalls) {
  TempDir dir;
  RunOptions options;
  options.scenarios = {ResolveScenario("rig_calibrated")};
  options.suite = "test";
  options.algorithms = "calib.*";
  options.out = dir / "out";
  options.quiet = true;
  options.images = false;
  options.seeds = 3;
  const auto report = RunSuite(options, algorithms::GlobalRegistry());
  int results = 0;
  for (int seed = 0; seed < 3; ++seed) {
    std::map<std::string, const reports::Result*> by;
    for (const auto& r : report.results)
      if (r.seed_index == seed) by[r.algorithm] = &r, ++results;
    ASSERT_EQ(by.size(), 4u);
    const auto& none = by.at("calib.none")->metrics;
    const auto& regional = by.at("calib.regional_quadratic")->metrics;
    EXPECT_GT(none.at("bias_rms_mm"), 10) << "the raw device's bias";
    EXPECT_LT(regional.at("bias_rms_mm"), 0.25 * none.at("bias_rms_mm"));
    EXPECT_LT(regional.at("bias_max_mm"), 0.5 * none.at("bias_max_mm"));
    int bins = 0;
    for (const auto& [key, value] : none) {
      if (key.rfind("bias_rms_mm_", 0) != 0 || !std::isfinite(value)) continue;
      ++bins;
      EXPECT_LT(regional.at(key), 0.25 * value) << key;
    }
    EXPECT_GE(bins, 6) << "held-out tiles at 0.5-4 m";
    for (const char* global : {"calib.global_linear", "calib.global_quadratic"}) {
      const double rms = by.at(global)->metrics.at("bias_rms_mm");
      EXPECT_LT(rms, none.at("bias_rms_mm") + 0.5) << global;
      EXPECT_GT(rms, 2 * regional.at("bias_rms_mm")) << global;
    }
  }
  EXPECT_EQ(results, 12);
}

}  // namespace
}  // namespace kinsim::harness
