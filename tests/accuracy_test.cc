// Accuracy of the calibration task against the simulator's truth, over several seeds (a
// minute: the accuracy label, not the quick set).
#include <cmath>
#include <map>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "algorithms/calib/calib.h"
#include "algorithms/registry.h"
#include "apps/paths.h"
#include "apps/runner.h"
#include "sim/simulator.h"
#include "tests/test_util.h"

namespace kinsim::harness {
namespace {

using kinsim::testing::TempDir;

/// Every calib variant on a bundled scenario, over `seeds` seeds (and `frames` frames if given).
reports::Report RunCalib(const TempDir& dir, const std::string& scenario, int seeds, std::optional<int> frames = {}) {
  RunOptions options;
  options.scenarios = {ResolveScenario(scenario)};
  options.suite = "test";
  options.algorithms = "calib.*";
  options.out = dir / "out";
  options.quiet = true;
  options.images = false;
  options.seeds = seeds;
  options.frames = frames;
  return RunSuite(options, algorithms::GlobalRegistry());
}

// Seed 001's Fig. 7 on held-out walls, for every device of a three-Kinect rig and three seeds:
// the regional quadratic removes most of the bias (a fifth of the raw RMS or less, in every
// depth bin), the global fits cannot follow a field that varies across the image and stay
// near the raw device, and the identity is the raw device.
TEST(Calib, RegionalQuadraticBeatsTheGlobalFitsOnHeldOutWalls) {
  TempDir dir;
  const auto report = RunCalib(dir, "rig_calibrated", 3);
  int results = 0;
  for (int seed = 0; seed < 3; ++seed) {
    std::map<std::string, const reports::Result*> by;
    for (const auto& r : report.results)
      if (r.seed_index == seed) by[r.algorithm] = &r, ++results;
    ASSERT_EQ(by.size(), 5u);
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
    // No checkerboard in this scene: the board procedure has nothing to fit on and corrects nothing.
    EXPECT_EQ(by.at("calib.regional_quadratic_checkerboard")->metrics.at("bias_rms_mm"), none.at("bias_rms_mm"));
  }
  EXPECT_EQ(results, 15);
}

// Seed 001's procedure finds the board: OpenCV finds every inner corner of at least 95 % of
// the views of calib_checkerboard's first sweep at 0.8-3.5 m in which the whole board is in
// sight (ideal noise), each within half a pixel of the truth (in order or reversed).
TEST(Calib, FindsTheCheckerboardInNearlyEveryViewInSight) {
  sim::Scenario scenario = sim::LoadScenario(ResolveScenario("calib_checkerboard"));
  scenario.sensors[0].noise = "ideal";
  const sim::SensorSpec& sensor = scenario.sensors[0];
  const Checkerboard board = scenario.objects[0].shape.board;
  sim::Simulator simulator(scenario);
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> frames;
  int in_sight = 0, found = 0;
  double worst_px = 0;
  for (int f = 0; f < scenario.frames / 2; ++f) {
    simulator.Render(f, scenario.seed, &truth, &frames);
    const Eigen::Isometry3d rgb_from_board =
        sensor.params.WorldFromRgb(sensor.world_from_depth).inverse() * truth.world_from_object[0];
    if (rgb_from_board.translation().z() > 3.5) continue;
    std::vector<Eigen::Vector2d> expected;
    bool inside = true;
    for (const Eigen::Vector3d& c : board.InnerCorners()) {
      expected.push_back(sensor.params.rgb.Project(rgb_from_board * c));
      inside = inside && expected.back().x() >= 0 && expected.back().y() >= 0 &&
               expected.back().x() < sensor.params.rgb.width - 1 && expected.back().y() < sensor.params.rgb.height - 1;
    }
    if (!inside) continue;
    ++in_sight;
    const std::vector<Eigen::Vector2f> corners = algorithms::FindBoardCorners(frames[0].rgb.rgb, board);
    if (corners.size() != expected.size()) continue;
    ++found;
    // OpenCV starts at either end of the board; rows and columns may also come mirrored.
    const int cols = board.cols - 1, rows = board.rows - 1;
    double best = 1e9;
    for (int order = 0; order < 4; ++order) {
      double worst = 0;
      for (int j = 0; j < rows; ++j)
        for (int i = 0; i < cols; ++i) {
          const int jj = order & 1 ? rows - 1 - j : j, ii = order & 2 ? cols - 1 - i : i;
          worst = std::max(worst, (corners[j * cols + i].cast<double>() - expected[jj * cols + ii]).norm());
        }
      best = std::min(best, worst);
    }
    worst_px = std::max(worst_px, best);
  }
  EXPECT_GE(in_sight, 60);
  EXPECT_GE(found, 0.95 * in_sight) << found << " of " << in_sight;
  EXPECT_LT(worst_px, 0.5);
}

// Fig. 7 by the board: on calib_checkerboard's first sweep (half its views) the checkerboard
// fit removes most of the device's bias on the held-out walls, as the global quadratic cannot,
// and comes within twice the dense wall fit.
TEST(Calib, CheckerboardProcedureRemovesMostOfTheBias) {
  TempDir dir;
  const auto report = RunCalib(dir, "calib_checkerboard", 1, sim::LoadScenario(ResolveScenario("calib_checkerboard")).frames / 2);
  std::map<std::string, double> rms;
  for (const auto& r : report.results) rms[r.algorithm] = r.metrics.at("bias_rms_mm");
  ASSERT_EQ(rms.size(), 5u);
  EXPECT_GT(rms.at("calib.none"), 10);
  EXPECT_LT(rms.at("calib.regional_quadratic_checkerboard"), 0.5 * rms.at("calib.global_quadratic"));
  EXPECT_LT(rms.at("calib.regional_quadratic_checkerboard"), 2.0 * rms.at("calib.regional_quadratic"));
}

}  // namespace
}  // namespace kinsim::harness
