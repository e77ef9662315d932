// Accuracy of every variant against the simulator's truth, over several seeds (a minute or two:
// the accuracy label, not the quick set). Besides the calibration figures, each variant is run
// on a scene of its own: none is in a suite, and no default was chosen on them.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "algorithms/calib/calib.h"
#include "algorithms/fusion/fusion.h"
#include "algorithms/register/register.h"
#include "algorithms/registry.h"
#include "apps/open3d_reference.h"
#include "apps/paths.h"
#include "apps/runner.h"
#include "apps/templates.h"
#include "metrics/metrics.h"
#include "sim/simulator.h"
#include "tests/test_util.h"

namespace kinsim::harness {
namespace {

using kinsim::testing::TempDir;

/// `glob`'s variants on a bundled scenario, over `seeds` seeds (and its first `frames` frames
/// if given).
reports::Report RunBundled(const TempDir& dir, const std::string& scenario, const std::string& glob, int seeds,
                           std::optional<int> frames = {}, const algorithms::Registry& registry = algorithms::GlobalRegistry()) {
  RunOptions options;
  options.scenarios = {ResolveScenario(scenario)};
  options.suite = "test";
  options.algorithms = glob;
  options.out = dir / "out";
  options.quiet = true;
  options.images = false;
  options.seeds = seeds;
  options.frames = frames;
  return RunSuite(options, registry);
}

/// Every calib variant on a bundled scenario.
reports::Report RunCalib(const TempDir& dir, const std::string& scenario, int seeds, std::optional<int> frames = {}) {
  return RunBundled(dir, scenario, "calib.*", seeds, frames);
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
    ASSERT_EQ(by.size(), 6u);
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
    for (const char* board : {"calib.regional_quadratic_checkerboard", "calib.regional_quadratic_checkerboard.squares"})
      EXPECT_EQ(by.at(board)->metrics.at("bias_rms_mm"), none.at("bias_rms_mm")) << board;
  }
  EXPECT_EQ(results, 18);
}

// The score is of bias, not of noise: a device without bias or distortion, uncorrected, has
// about 0 bias RMS (each tile's squared bias from pairs of its wall's frames, whose noise is
// independent), though the mean of its 4 frames still strays by millimetres (the max).
TEST(Calib, ADeviceWithoutBiasScoresNoBiasThoughItsFramesAreNoisy) {
  TempDir dir;
  std::ifstream in(ResolveScenario("walls_calibrated"));
  std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  yaml.replace(yaml.find("name: walls_calibrated"), 22, "name: unbiased");
  const size_t noise = yaml.find("    noise: statistical\n");
  ASSERT_NE(noise, std::string::npos);
  yaml.insert(noise + 23, "    params: {bias: none}\n");
  const std::string path = (dir / "unbiased.yaml").string();
  std::ofstream(path) << yaml;
  const auto report = RunBundled(dir, path, "calib.none", 2);
  ASSERT_EQ(report.results.size(), 2u);
  for (const auto& r : report.results) {
    EXPECT_LT(r.metrics.at("bias_rms_mm"), 1.0);  // 0.0 measured
    EXPECT_GT(r.metrics.at("bias_max_mm"), 5.0);  // 13 mm measured: the noise a one-frame score took for bias
  }
}

// Seed 001's pre-scan against the true surface the handheld Kinect saw (issue 19's targets).
// Fusion with ideal depth: vertices within 1.5 mm of it on average and F-score at 1 cm of at
// least 0.98 (0.25 mm and 0.9969 measured; Open3D's ScalableTSDFVolume on the same frames
// 0.69 mm and 0.9968); with the device's noise and its depth calibration, F-score at 2 cm of
// at least 0.90 (0.914; Open3D 0.9135). Colour within 0.02 per channel of the noise-free
// render (0.006). The room model (the issue asks planes within 0.5 degrees and 1 cm,
// furniture PQ 0.9): all six room planes found, within 0.5 degrees (0.19-0.29 measured) and
// 1 cm (2.6-5.8 mm; fitted on vertices of 3 observations or more, not the far walls' single
// noisy views); the furniture's PQ at least 0.9 (0.94 measured on seeds 31-33, 0.93 on the
// 96-frame walk) and the room frame's IoU above 0.99 (0.998).
/// room_10k_prescan with ideal depth and no depth calibration, written to `dir`.
std::string IdealPrescan(const TempDir& dir) {
  std::ifstream in(ResolveScenario("room_10k_prescan"));
  std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  yaml.replace(yaml.find("name: room_10k_prescan"), 22, "name: prescan_ideal");
  yaml.replace(yaml.find("noise: statistical"), 18, "noise: ideal");
  yaml.erase(yaml.find("depth_calibration: regional_quadratic\n"), 38);
  // Its meshes are bundled beside the scenarios: name them by absolute path.
  const std::string meshes = (std::filesystem::path(ResolveScenario("room_10k_prescan")).parent_path() / "meshes/").string();
  for (size_t at = yaml.find("file: meshes/"); at != std::string::npos; at = yaml.find("file: meshes/", at + 1))
    yaml.replace(at + 6, 7, meshes);
  const std::string path = (dir / "prescan_ideal.yaml").string();
  std::ofstream(path) << yaml;
  return path;
}

TEST(Fusion, ThePrescanMeetsItsAccuracyTargets) {
  TempDir dir;
  const std::string ideal_path = IdealPrescan(dir);
  const auto ideal = RunBundled(dir, ideal_path, "fusion.tsdf", 1);
  ASSERT_EQ(ideal.results.size(), 1u);
  const auto& m = ideal.results[0].metrics;
  EXPECT_LT(m.at("accuracy_m"), 0.0015);
  EXPECT_GE(m.at("fscore_1cm"), 0.98);
  EXPECT_LT(m.at("color_error"), 0.02);
  // The shipped scenario: fusion and the room model in one run.
  const auto noisy = RunBundled(dir, "room_10k_prescan", "*", 1);
  std::map<std::string, const reports::Result*> by;
  for (const auto& r : noisy.results) by[r.algorithm] = &r;
  ASSERT_TRUE(by.count("fusion.tsdf") && by.count("prescan.room"));
  EXPECT_GE(by["fusion.tsdf"]->metrics.at("fscore_2cm"), 0.90);
  EXPECT_LT(by["fusion.tsdf"]->metrics.at("color_error"), 0.02);
  const auto& room = by["prescan.room"]->metrics;
  EXPECT_EQ(room.at("planes_found"), 6);
  EXPECT_LT(room.at("plane_normal_error_deg"), 0.5);
  EXPECT_LT(room.at("plane_offset_error_m"), 0.01);
  EXPECT_GE(room.at("pq"), 0.9);
  EXPECT_GT(room.at("room_iou"), 0.99);
}

// Issue 19's comparison, on the same frames of room_10k_prescan (ideal depth, then the
// device's noise with its depth calibration): fusion.tsdf's vertices are as near the true
// surface as Open3D's ScalableTSDFVolume's on average or nearer, and its F-scores at 1 and 2 cm
// at least as high (measured: ideal 0.25 vs 0.69 mm, F@1cm 0.9969 vs 0.9968; noisy 10.38 vs
// 10.57 mm, F@1cm 0.756 vs 0.753, F@2cm 0.914 vs 0.9135). Skipped where Open3D is not
// installed (CI's machines).
TEST(Fusion, AtLeastAsAccurateAsOpen3dOnTheSameFrames) {
  if (!Open3dTsdf::Available()) GTEST_SKIP() << "Open3D is not built in (libopen3d-dev)";
  algorithms::Registry registry;
  algorithms::RegisterFusion(registry);
  RegisterOpen3dFusion(registry);
  TempDir dir;
  for (const std::string& scenario : {IdealPrescan(dir), std::string("room_10k_prescan")}) {
    const auto report = RunBundled(dir, scenario, "fusion.*", 1, {}, registry);
    std::map<std::string, const reports::Result*> by;
    for (const auto& r : report.results) by[r.algorithm] = &r;
    ASSERT_TRUE(by.count("fusion.tsdf") && by.count("fusion.open3d")) << scenario;
    const auto& ours = by["fusion.tsdf"]->metrics;
    const auto& open3d = by["fusion.open3d"]->metrics;
    std::printf("%s: fusion.tsdf %.2f mm, F@1cm %.4f, F@2cm %.4f; fusion.open3d %.2f mm, F@1cm %.4f, F@2cm %.4f\n",
                std::filesystem::path(scenario).stem().c_str(), 1000 * ours.at("accuracy_m"), ours.at("fscore_1cm"),
                ours.at("fscore_2cm"), 1000 * open3d.at("accuracy_m"), open3d.at("fscore_1cm"), open3d.at("fscore_2cm"));
    EXPECT_LE(ours.at("accuracy_m"), open3d.at("accuracy_m")) << scenario;
    EXPECT_GE(ours.at("fscore_1cm"), open3d.at("fscore_1cm")) << scenario;
    EXPECT_GE(ours.at("fscore_2cm"), open3d.at("fscore_2cm")) << scenario;
  }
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

// Fig. 7 by the board (issue 18's targets), in the best case: a device whose bias is of the
// form the variants fit (`bias: smooth`; the default device's in-block distortion no block fit
// removes), on seed 24, which no option was chosen on. The seed's procedure (the depth pixels
// around the corners) comes within 1.5x of the dense wall fit and leaves at most a tenth of
// the injected bias (1.47x and 9.8 % measured on this seed), the board's squares within 1.35x
// and 9 % (1.28x, 8.5 %); the global quadratic cannot follow the field (it leaves 99 %).
TEST(Calib, CheckerboardProcedureComesWithinOneAndAHalfTimesTheWallFit) {
  TempDir dir;
  std::ifstream in(ResolveScenario("calib_checkerboard"));
  std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  yaml.replace(yaml.find("name: calib_checkerboard"), 24, "name: board_best_case");
  yaml.replace(yaml.find("seed: 23"), 8, "seed: 24");
  const size_t params = yaml.find("params: {rgb_supersample: 3}");
  ASSERT_NE(params, std::string::npos);
  yaml.replace(params, 28, "params: {rgb_supersample: 3, bias: smooth}");
  const std::string path = (dir / "board_best_case.yaml").string();
  std::ofstream(path) << yaml;
  const auto report = RunCalib(dir, path, 1);
  std::map<std::string, double> rms;
  for (const auto& r : report.results) rms[r.algorithm] = r.metrics.at("bias_rms_mm");
  ASSERT_EQ(rms.size(), 6u);
  const double none = rms.at("calib.none"), wall = rms.at("calib.regional_quadratic");
  EXPECT_GT(none, 10);
  EXPECT_GT(rms.at("calib.global_quadratic"), 0.9 * none);
  EXPECT_LT(rms.at("calib.regional_quadratic_checkerboard"), 1.5 * wall);
  EXPECT_LT(rms.at("calib.regional_quadratic_checkerboard"), 0.1 * none);
  EXPECT_LT(rms.at("calib.regional_quadratic_checkerboard.squares"), 1.35 * wall);
  EXPECT_LT(rms.at("calib.regional_quadratic_checkerboard.squares"), 0.09 * none);
}

// ------------------------------------------------------------------ each variant, a scene of its own

/// RunBundled's metrics by variant, one map per seed.
std::map<std::string, std::vector<std::map<std::string, double>>> RunScene(const TempDir& dir, const std::string& scenario,
                                                                           const std::string& glob, int seeds,
                                                                           std::optional<int> frames = {}) {
  std::map<std::string, std::vector<std::map<std::string, double>>> by_variant;
  for (const auto& r : RunBundled(dir, scenario, glob, seeds, frames).results) by_variant[r.algorithm].push_back(r.metrics);
  return by_variant;
}

// The scenes below are the held-out suite's (scenarios/suites/heldout.yaml): no default was
// chosen on them. heldout_study: a crate turned on the floor of a room, and a blue ball (a hue
// no ci scene has) thrown across in front of the wall, bouncing once.

// Background subtraction finds the ball in every seed. A frame difference marks where the ball
// was as well as where it is, so it holds about two thirds of the ball's box; the mixture
// model learns the background and holds most of it.
TEST(Dynamic, EachDetectorFindsAThrownBall) {
  TempDir dir;
  const auto runs = RunScene(dir, "heldout_study", "dynamic.*", 3);
  ASSERT_EQ(runs.size(), 2u);
  for (const auto& m : runs.at("dynamic.framediff")) {
    EXPECT_GT(m.at("iou"), 0.55);
    EXPECT_GT(m.at("recall"), 0.7);
  }
  for (size_t seed = 0; seed < 3; ++seed) {
    const auto& m = runs.at("dynamic.mog2").at(seed);
    EXPECT_GT(m.at("iou"), 0.8);
    EXPECT_GT(m.at("recall"), 0.9);
    EXPECT_GT(m.at("iou"), runs.at("dynamic.framediff").at(seed).at("iou") + 0.1);
  }
}

// Each tracker, started on the ball, follows it through its flight and bounce: never lost,
// its centre within 3 px of the truth's on average and 2 cm in 3D.
TEST(Track, EachTrackerFollowsAThrownBall) {
  TempDir dir;
  const auto runs = RunScene(dir, "heldout_study", "track.*", 3);
  ASSERT_EQ(runs.size(), 3u);
  for (const auto& [variant, seeds] : runs)
    for (const auto& m : seeds) {
      SCOPED_TRACE(variant);
      EXPECT_EQ(m.at("lost_frames"), 0);
      EXPECT_EQ(m.at("mota"), 1.0);
      EXPECT_LT(m.at("center_error_px"), 3.0);
      EXPECT_LT(m.at("rmse_m"), 0.02);
    }
}

// Hue and saturation thresholds around the crate's median colour take its lit and its shaded
// faces alike.
TEST(Colorseg, HsvSegmentsAGreenCrate) {
  TempDir dir;
  const auto runs = RunScene(dir, "heldout_study", "colorseg.hsv", 3, 1);  // scored on the first frame
  for (const auto& m : runs.at("colorseg.hsv")) {
    EXPECT_GT(m.at("iou"), 0.95);
    EXPECT_GT(m.at("precision"), 0.98);
  }
}

// Seed 000's whole system on a room with a crate and a thrown ball, from frames alone: both
// planes, the crate registered in every seed with our stages, and the ball followed by one
// track (a second track on it would be a false positive in every frame). The seed's FPFH +
// SAC-IA registers the crate in none of three seeds against templates captured through the
// sensor (in one with noise-free templates): a box's flat faces and right angles look alike
// to FPFH, and the capture's noise blurs what tells them apart. Its rate is the gate's to
// watch, not a bound here.
TEST(Pipeline, EnvcapFindsTheRoomRegistersTheCrateAndFollowsTheBall) {
  TempDir dir;
  const auto runs = RunScene(dir, "heldout_study", "pipeline.*", 3);
  ASSERT_EQ(runs.size(), 2u);
  for (const auto& [variant, seeds] : runs) {
    SCOPED_TRACE(variant);
    for (const auto& m : seeds) {
      EXPECT_EQ(m.at("hoover_correct"), 2);
      EXPECT_GT(m.at("iou"), 0.9);
      EXPECT_GT(m.at("mota"), 0.8);
      EXPECT_LT(m.at("motp_m"), 0.03);
      if (variant == "pipeline.envcap.best") EXPECT_EQ(m.at("success_rate"), 1.0);
    }
  }
}

// Every registration variant, on one view of its own template at 12 known poses: the chair
// upright on the floor, turned by 80k degrees, 2.2 m in front of a camera at 1 m height.
// A pose counts when it is the chair within 2 degrees and 1 cm. The template is captured
// through the scene's sensor, the view is its own points, and gravity is given exactly. The
// bounds are the failures measured with noise-free or captured templates, whichever is more,
// plus one for the feature variants, whose draws are random: SAC-IA puts 3 of 12 in a wrong
// basin (89 and 180 degrees off, or 3 cm along the chair's back; 2 with point-to-plane ICP,
// 3 or none with PFH), and SampleConsensusPrerejective, which keeps the lowest-error
// hypothesis over a quarter of inliers at the 5 cm alignment distance, fails 10 (most at 90-180
// degrees, two just outside the bound). The upright searches fail on none.
TEST(Register, EveryVariantRecoversKnownPosesOfItsTemplate) {
  TempDir dir;
  const sim::Scenario scenario = LoadNamedScenario("room_ball");
  const algorithms::TemplateDatabase db = BuildTemplates(scenario, dir / "templates");
  const algorithms::Template& chair = *db.Find("chair");
  const std::map<std::string, int> max_failures = {
      {"register.fpfh_sacia_icp", 4},        {"register.pfh_sacia_icp", 4},  {"register.fpfh_sacia_icp_plane", 4},
      {"register.fpfh_prerejective_icp", 11}, {"register.upright_icp", 0},   {"register.rest_icp", 0}};
  ASSERT_EQ(algorithms::GlobalRegistry().Match("register.*").size(), max_failures.size()) << "a variant without a bound";
  for (const auto& [variant, bound] : max_failures) {
    SCOPED_TRACE(variant);
    auto registrar = algorithms::GlobalRegistry().MakeAs<algorithms::Registrar>(variant);
    registrar->SetTemplates(db);
    int failures = 0;
    for (int k = 0; k < 12; ++k) {
      // Camera x right, y down, z forward.
      Eigen::Isometry3d camera_from_world = Eigen::Isometry3d::Identity();
      camera_from_world.linear() << 1, 0, 0, 0, 0, -1, 0, 1, 0;
      camera_from_world.translation() = Eigen::Vector3d(0, 1.0, 0);
      Eigen::Isometry3d world_from_object = Eigen::Isometry3d::Identity();
      world_from_object.linear() = Eigen::AngleAxisd(80.0 * k * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      world_from_object.translation() = Eigen::Vector3d(0.2 * (k % 4) - 0.3, 2.2, 0);
      const Eigen::Isometry3d camera_from_object = camera_from_world * world_from_object;
      std::vector<Eigen::Vector3f> cluster;  // the side facing the camera, as one view sees it
      for (size_t i = 0; i < chair.points.size(); ++i) {
        const Eigen::Vector3d p = camera_from_object * chair.points[i].cast<double>();
        const Eigen::Vector3d n = camera_from_object.linear() * chair.normals[i].cast<double>();
        if (n.dot(p) < 0) cluster.push_back(p.cast<float>());
      }
      const Eigen::Vector3f down = (camera_from_world.linear() * -Eigen::Vector3d::UnitZ()).cast<float>();
      const algorithms::RegistrationResult r = registrar->Register(cluster, down);
      ASSERT_TRUE(r.success) << r.message;
      const double rot = metrics::RotationErrorDeg(r.camera_from_object.linear(), camera_from_object.linear());
      const double trans = (r.camera_from_object.translation() - camera_from_object.translation()).norm();
      failures += !(db.templates[r.template_index].name == "chair" && rot < 2.0 && trans < 0.01);
    }
    EXPECT_LE(failures, bound) << "of 12 poses";
    // Too few points is a clear failure, not a crash.
    const auto none = registrar->Register({Eigen::Vector3f(0, 0, 2)}, Eigen::Vector3f::UnitY());
    EXPECT_FALSE(none.success);
    EXPECT_EQ(none.message, "too few points");
  }
}

}  // namespace
}  // namespace kinsim::harness
