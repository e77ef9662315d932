// The harness end to end on small scenarios: scoring against analytic ground truth, the
// regression gate catching a degraded variant, sharded runs merging into the unsharded
// report, and the report files (schema, JUnit, HTML links).
#include <cmath>
#include <cstring>
#include <limits>
#include <regex>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <nlohmann/json.hpp>

#include "algorithms/pipelines/pipeline.h"
#include "algorithms/planes/planes.h"
#include "algorithms/registry.h"
#include "algorithms/register/register.h"
#include "apps/evaluate.h"
#include "apps/paths.h"
#include "apps/regress.h"
#include "apps/templates.h"
#include "apps/truth/truth.h"
#include "metrics/metrics.h"
#include "apps/runner.h"
#include "core/atomic_file.h"
#include "core/rng.h"
#include "sim/human.h"
#include "tests/test_util.h"

namespace kinsim::harness {
namespace {

namespace fs = std::filesystem;
using kinsim::testing::TempDir;
using kinsim::testing::WriteText;
using nlohmann::json;

/// A corner of two walls and a floor, `frames` frames, with the given noise model.
std::string CornerScenario(const std::string& name, const std::string& noise, int frames, int seed = 3) {
  return "name: " + name + "\nseed: " + std::to_string(seed) + "\nframes: " + std::to_string(frames) +
         "\nsensors:\n  - name: k0\n    noise: " + noise +
         "\n    pose: {position: [0, 0, 1.0], look_at: [0, 3, 0.7]}\nobjects:\n"
         "  - {name: wall_left, class: background, shape: {box: {size: [3.2, 0.1, 2.5]}}, pose: {position: [-1.13, "
         "2.27, 1.25], rotation: {rpy_deg: [0, 0, 45]}}}\n"
         "  - {name: wall_right, class: background, shape: {box: {size: [3.2, 0.1, 2.5]}}, pose: {position: [1.13, "
         "2.27, 1.25], rotation: {rpy_deg: [0, 0, -45]}}}\n"
         "  - {name: floor, class: background, shape: {plane: {size: [6, 6]}}, pose: {position: [0, 2, 0]}}\n"
         "  - {name: crate, class: stationary, shape: {box: {size: [0.5, 0.5, 0.6]}}, pose: {position: [0.3, 1.9, "
         "0.3]}}\n";
}

RunOptions Options(const std::vector<fs::path>& scenarios, const fs::path& out, const std::string& glob) {
  RunOptions o;
  o.scenarios = scenarios;
  o.suite = "test";
  o.algorithms = glob;
  o.out = out;
  o.quiet = true;
  return o;
}

const reports::Result& Find(const reports::Report& r, const std::string& scenario, const std::string& algorithm,
                            int seed_index = 0) {
  for (const auto& x : r.results)
    if (x.scenario == scenario && x.algorithm == algorithm && x.seed_index == seed_index) return x;
  throw std::runtime_error("no result " + scenario + " " + algorithm);
}

/// One run per glob (a few variants, not every variant of the tasks), the results together.
reports::Report RunEach(RunOptions o, const std::vector<std::string>& globs, const algorithms::Registry& registry) {
  reports::Report all;
  for (const std::string& glob : globs) {
    o.algorithms = glob;
    for (auto& r : RunSuite(o, registry).results) all.results.push_back(std::move(r));
  }
  return all;
}

TEST(Harness, IdealCornerPlanesAreExactAgainstAnalyticTruth) {
  TempDir dir;
  WriteText(dir / "corner.yaml", CornerScenario("corner", "ideal", 1));
  const auto report = RunSuite(Options({dir / "corner.yaml"}, dir / "out", "planes.ransac"), algorithms::GlobalRegistry());
  const auto& r = Find(report, "corner", "planes.ransac");
  EXPECT_EQ(r.metrics.at("hoover_correct"), 3.0);  // two walls and the floor
  EXPECT_EQ(r.metrics.at("hoover_missed"), 0.0);
  EXPECT_LT(r.metrics.at("normal_error_deg"), /*max_deg=*/0.2);
  EXPECT_LT(r.metrics.at("offset_error_m"), /*max_m=*/0.002);
}

TEST(Harness, CrateOnTheFloorIsOneObject) {
  TempDir dir;
  WriteText(dir / "corner.yaml", CornerScenario("corner", "ideal", 1));
  const auto report =
      RunSuite(Options({dir / "corner.yaml"}, dir / "out", "objects.euclidean"), algorithms::GlobalRegistry());
  const auto& r = Find(report, "corner", "objects.euclidean");
  EXPECT_GT(r.metrics.at("iou"), 0.9);
  EXPECT_LT(r.metrics.at("centroid_error_m"), 0.02);
  EXPECT_EQ(r.metrics.at("recall"), 1.0);
}

// Two boxes on the floor 0.6 m apart, ideal depth: each objects variant finds both, whole.
TEST(Harness, TwoSeparatedBoxesAreTwoObjects) {
  TempDir dir;
  WriteText(dir / "two.yaml",
            "name: two\nseed: 5\nframes: 1\nsensors:\n  - name: k0\n    noise: ideal\n"
            "    pose: {position: [0, 0, 1.2], look_at: [0, 2.2, 0.2]}\nobjects:\n"
            "  - {name: floor, class: background, shape: {plane: {size: [6, 6]}}, pose: {position: [0, 2, 0]}}\n"
            "  - {name: wall, class: background, shape: {box: {size: [6, 0.1, 2.5]}}, pose: {position: [0, 3.5, 1.25]}}\n"
            "  - {name: a, class: stationary, shape: {box: {size: [0.4, 0.4, 0.4]}}, pose: {position: [-0.5, 2.0, 0.2]}}\n"
            "  - {name: b, class: stationary, shape: {box: {size: [0.3, 0.3, 0.5]}}, pose: {position: [0.4, 2.3, 0.25], "
            "rotation: {rpy_deg: [0, 0, 30]}}}\n");
  const auto report = RunSuite(Options({dir / "two.yaml"}, dir / "out", "objects.*"), algorithms::GlobalRegistry());
  for (const char* variant : {"objects.euclidean", "objects.region_growing"}) {
    const auto& r = Find(report, "two", variant);
    EXPECT_EQ(r.metrics.at("recall"), 1.0) << variant;
    EXPECT_EQ(r.metrics.at("precision"), 1.0) << variant;
    EXPECT_GT(r.metrics.at("iou"), 0.9) << variant;
    EXPECT_LT(r.metrics.at("centroid_error_m"), 0.02) << variant;
  }
}

// A device calibrated on its own wall captures: on a wall at a depth it was not calibrated at,
// the mean error of each 32 x 32 block (its bias) shrinks at least tenfold, and the planes of
// walls_calibrated meet seed 000's targets (< 1 deg, < 1 cm) that the raw device misses.
TEST(Harness, DepthCalibrationRemovesTheDeviceBias) {
  const auto s = sim::LoadScenario(ResolveScenario("walls_calibrated"));
  ASSERT_EQ(s.depth_calibration, "regional_quadratic");
  const algorithms::DepthCalibration calibration = CalibrateDepth(s.sensors[0], s.depth_calibration);
  ASSERT_TRUE(calibration.fitted());
  sim::Scenario wall = sim::ParseScenario(
      "name: held_out\nsensors:\n  - {name: k, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}\nobjects:\n"
      "  - {name: wall, class: background, shape: {box: {size: [40, 0.1, 30]}}, pose: {position: [0, 2.25, 1]}}\n",
      "held_out.yaml");
  wall.sensors[0].params = s.sensors[0].params;
  sim::Simulator simulator(wall, sim::SimOptions{false});
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> f;
  // Block means over three frames, so that the noise left in a mean is well below the bias.
  std::vector<double> raw_sum(300, 0), cal_sum(300, 0);
  std::vector<int> raw_n(300, 0), cal_n(300, 0);
  for (uint64_t seed = 97; seed < 100; ++seed) {
    simulator.Render(0, seed, &truth, &f);
    Image<float> corrected = f[0].noisy.depth_m;
    calibration.Apply(&corrected);
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u) {
        const int block = (v / 32) * 20 + u / 32;
        const float z = f[0].ideal.depth_m(u, v);
        if (f[0].noisy.depth_m(u, v) > 0) raw_sum[block] += f[0].noisy.depth_m(u, v) - z, ++raw_n[block];
        if (corrected(u, v) > 0) cal_sum[block] += corrected(u, v) - z, ++cal_n[block];
      }
  }
  const auto rms = [](const std::vector<double>& sum, const std::vector<int>& n) {
    double sum2 = 0;
    int blocks = 0;
    for (size_t b = 0; b < sum.size(); ++b)
      if (n[b] > 300) sum2 += (sum[b] / n[b]) * (sum[b] / n[b]), ++blocks;
    return std::sqrt(sum2 / std::max(blocks, 1));
  };
  const double raw = rms(raw_sum, raw_n), calibrated = rms(cal_sum, cal_n);
  EXPECT_GT(raw, 0.003);
  EXPECT_LT(calibrated, 0.15 * raw) << raw << " -> " << calibrated;

  TempDir dir;
  const auto report = RunSuite(Options({ResolveScenario("walls"), ResolveScenario("walls_calibrated")}, dir / "out", "planes.msac"),
                               algorithms::GlobalRegistry());
  const auto& before = Find(report, "walls", "planes.msac");
  const auto& after = Find(report, "walls_calibrated", "planes.msac");
  EXPECT_GT(before.metrics.at("normal_error_deg"), 1.0);
  EXPECT_LT(after.metrics.at("normal_error_deg"), 1.0);
  EXPECT_LT(after.metrics.at("offset_error_m"), 0.01);
  EXPECT_EQ(after.metrics.at("hoover_correct"), 3.0);
}

// What a sensor reports of its pose: the truth, or with pose_error the truth turned by exactly
// that angle and moved by exactly that distance, a different error each frame, the same for the
// same seed; the accelerometer stays exact.
TEST(Rig, ReportedPosesAreOffByThePoseError) {
  auto s = testing::Parse(testing::OneSensorScenario(testing::WallAt(2.0), "    pose_error: {rotation_deg: 2, translation_m: 0.05}\n"));
  sim::Simulator simulator(s);
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> frames;
  std::vector<Eigen::Isometry3d> reported;
  for (int f = 0; f < 3; ++f) {
    simulator.Render(f, 7, &truth, &frames);
    algorithms::RigFrame rig = RigOf(s);
    TakeFrames(s, truth, 7, std::vector<algorithms::DepthCalibration>(1), &frames, &rig);
    const Eigen::Isometry3d error = truth.world_from_depth[0].inverse() * rig.sensors[0].world_from_depth;
    EXPECT_NEAR(Eigen::AngleAxisd(error.linear()).angle() * 180 / M_PI, 2, 1e-9);
    EXPECT_NEAR(error.translation().norm(), 0.05, 1e-12);
    // Level, looking along +y: gravity is the camera's +y, read within the accelerometer's
    // 1 degree bias and 0.1 degree noise.
    EXPECT_LT(std::acos(std::min(1.f, rig.sensors[0].down.dot(Eigen::Vector3f(0, 1, 0)))) * 180 / M_PI, 1.5);
    reported.push_back(rig.sensors[0].world_from_depth);
  }
  EXPECT_FALSE(reported[0].isApprox(reported[1]));
  {  // the same seed and frame: the same error
    algorithms::RigFrame again = RigOf(s);
    simulator.Render(0, 7, &truth, &frames);
    TakeFrames(s, truth, 7, std::vector<algorithms::DepthCalibration>(1), &frames, &again);
    EXPECT_TRUE(again.sensors[0].world_from_depth.isApprox(reported[0], 0));
  }
  s.sensors[0].pose_error = {};
  algorithms::RigFrame rig = RigOf(s);
  simulator.Render(0, 7, &truth, &frames);
  TakeFrames(s, truth, 7, std::vector<algorithms::DepthCalibration>(1), &frames, &rig);
  EXPECT_TRUE(rig.sensors[0].world_from_depth.isApprox(truth.world_from_depth[0], 0));
}

// The rig: every sensor's frame, with its own extrinsics. Each sensor's floor pixels, moved by
// its world_from_depth, lie on the world floor (z = 0) within the depth noise, and the depth is
// the sensor's own (a rig with sensors' images or poses swapped fails).
// The accelerometer reads gravity tilted by its device's bias, the same on every run and frame,
// and by a noise that differs from frame to frame with the configured spread; `exact` reads it
// exactly.
TEST(Rig, TheAccelerometerReadsGravityOffByItsDevicesBiasAndItsNoise) {
  auto s = testing::Parse(testing::OneSensorScenario(testing::WallAt(2.0), "    accelerometer: {bias_deg: 1.5, noise_deg: 0}\n"));
  const sim::SensorSpec& sensor = s.sensors[0];
  const Eigen::Vector3d truth(0, 1, 0);  // level, looking along +y
  const auto angle_deg = [&](const Eigen::Vector3f& down) {
    return std::acos(std::min(1.0, down.cast<double>().normalized().dot(truth))) * 180 / M_PI;
  };
  const Eigen::Vector3f biased = AccelerometerDown(sensor, sensor.world_from_depth, 1);
  EXPECT_NEAR(angle_deg(biased), 1.5, 1e-3);  // atan of the angle
  EXPECT_NEAR(biased.y(), std::cos(1.5 * M_PI / 180), 1e-6);
  EXPECT_TRUE(AccelerometerDown(sensor, sensor.world_from_depth, 2).isApprox(biased, 0));  // the device's own
  sim::SensorSpec other = sensor;
  other.params.device_seed += 2;
  EXPECT_NEAR(angle_deg(AccelerometerDown(other, other.world_from_depth, 1)), 1.5, 1e-3);
  EXPECT_FALSE(AccelerometerDown(other, other.world_from_depth, 1).isApprox(biased, 1e-4));  // another device's
  // Noise: about the device's x and z axes, zero mean, 0.2 degrees each, over 4000 frames.
  sim::SensorSpec noisy = sensor;
  noisy.accelerometer = {0, 0.2};
  double sx = 0, sz = 0, sxx = 0, szz = 0;
  const int n = 4000;
  for (int f = 0; f < n; ++f) {
    const Eigen::Vector3f d = AccelerometerDown(noisy, noisy.world_from_depth, SubSeed(9, "frame", f));
    const double ax = std::atan2(d.z(), d.y()) * 180 / M_PI, az = std::atan2(-d.x(), d.y()) * 180 / M_PI;
    sx += ax, sz += az, sxx += ax * ax, szz += az * az;
  }
  EXPECT_NEAR(sx / n, 0, 0.02);
  EXPECT_NEAR(sz / n, 0, 0.02);
  EXPECT_NEAR(std::sqrt(sxx / n), 0.2, 0.01);
  EXPECT_NEAR(std::sqrt(szz / n), 0.2, 0.01);
  sim::SensorSpec exact = sensor;
  exact.accelerometer = {0, 0};
  EXPECT_TRUE(AccelerometerDown(exact, exact.world_from_depth, 1).isApprox(truth.cast<float>(), 1e-7));
  EXPECT_TRUE(testing::Parse(testing::OneSensorScenario(testing::WallAt(2.0), "    accelerometer: exact\n"))
                  .sensors[0]
                  .accelerometer.exact());
}

TEST(Rig, EverySensorsDepthLandsOnTheWorldFloorThroughItsOwnExtrinsics) {
  const auto s = sim::LoadScenario(ResolveScenario("rig_calibrated"));
  ASSERT_EQ(s.sensors.size(), 3u);
  sim::Simulator simulator(s);
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> frames;
  simulator.Render(0, s.seed, &truth, &frames);
  std::vector<Image<float>> noisy;
  for (const auto& f : frames) noisy.push_back(f.noisy.depth_m);
  algorithms::RigFrame rig = RigOf(s);
  ASSERT_EQ(rig.sensors.size(), 3u);
  TakeFrames(s, truth, s.seed, std::vector<algorithms::DepthCalibration>(3), &frames, &rig);
  int floor_index = -1;
  for (size_t o = 0; o < s.objects.size(); ++o)
    if (s.objects[o].name == "floor") floor_index = static_cast<int>(o);
  ASSERT_GE(floor_index, 0);
  for (size_t k = 0; k < 3; ++k) {
    const algorithms::RgbdFrame& in = rig.sensors[k];
    EXPECT_TRUE(in.world_from_depth.isApprox(s.sensors[k].world_from_depth)) << k;
    EXPECT_EQ(std::memcmp(in.depth_m.data(), noisy[k].data(), noisy[k].size() * sizeof(float)), 0) << k;
    int on = 0, floor = 0;
    for (int v = 0; v < in.depth_m.height(); ++v)
      for (int u = 0; u < in.depth_m.width(); ++u) {
        const float z = in.depth_m(u, v);
        if (z <= 0 || frames[k].ideal.label(u, v) != floor_index + 1) continue;
        ++floor;
        const Eigen::Vector3d p = in.world_from_depth * in.depth_camera.Unproject(u, v, z).cast<double>();
        on += std::abs(p.z()) < 0.05;
      }
    EXPECT_GT(floor, 10000) << "sensor " << k << " sees the floor";
    EXPECT_GT(on, 0.97 * floor) << "sensor " << k;
  }
}

// Pose at random placements: a crate alone on the floor at 20 random poses, ideal depth, one
// initial state each; the refined series finds nearly every one within 2 deg / 5 mm.
TEST(Harness, PoseIsScoredAtRandomPlacements) {
  TempDir dir;
  WriteText(dir / "crate.yaml",
            "name: crate\nseed: 9\nframes: 1\nrandom_poses: 20\ntasks: [pose]\nsensors:\n  - name: k0\n    noise: ideal\n"
            "    pose: {position: [0, 0, 1.3], look_at: [0, 2.2, 0.3]}\nobjects:\n"
            "  - {name: floor, class: background, shape: {plane: {size: [6, 6]}}, pose: {position: [0, 2, 0]}}\n"
            "  - {name: crate, class: stationary, template: true, shape: {box: {size: [0.4, 0.3, 0.3]}}, "
            "pose: {position: [0, 2.0, 0.15], rotation: {rpy_deg: [0, 0, 25]}}}\n");
  const auto report =
      RunSuite(Options({dir / "crate.yaml"}, dir / "out", "pose.scaling_series_icp.6dof"), algorithms::GlobalRegistry());
  const auto& r = Find(report, "crate", "pose.scaling_series_icp.6dof");
  EXPECT_GE(r.metrics.at("random_success_rate"), 0.9);
  EXPECT_LT(r.metrics.at("random_translation_error_m"), 0.003);
  EXPECT_LT(r.metrics.at("random_rotation_error_deg"), 1.0);
}

TEST(Harness, GreenTriangleIsSegmentedByColourAndItsPoseFound) {
  TempDir dir;
  const auto report = RunSuite(Options({ResolveScenario("triangle_planar")}, dir / "out", "*"),
                               algorithms::GlobalRegistry());
  const auto& lab = Find(report, "triangle_planar", "colorseg.lab76");
  EXPECT_GT(lab.metrics.at("iou"), 0.85);
  EXPECT_GT(lab.metrics.at("precision"), 0.9);
  const auto& pose = Find(report, "triangle_planar", "pose.scaling_series.3dof");
  EXPECT_LT(pose.metrics.at("abs_error_x"), 0.003);  // m
  EXPECT_LT(pose.metrics.at("abs_error_y"), 0.003);
  EXPECT_LT(pose.metrics.at("abs_error_theta"), 1.5);  // deg
  EXPECT_GT(pose.metrics.at("success_rate"), 0.9);
  // ADD and ADD-S over the triangle's surface: millimetres, and ADD-S never above ADD.
  EXPECT_LT(pose.metrics.at("add_m"), 0.005);
  EXPECT_LE(pose.metrics.at("adds_m"), pose.metrics.at("add_m"));
  EXPECT_GT(pose.metrics.at("adds_recall"), 0.99);
  EXPECT_GE(pose.metrics.at("adds_recall"), pose.metrics.at("add_recall"));
}

TEST(Harness, RunsOnlyTasksWithGroundTruth) {
  TempDir dir;
  WriteText(dir / "corner.yaml", CornerScenario("corner", "ideal", 1));
  const auto report = RunSuite(Options({dir / "corner.yaml"}, dir / "out", "*"), algorithms::GlobalRegistry());
  std::set<std::string> tasks;
  for (const auto& r : report.results) tasks.insert(r.task);
  EXPECT_EQ(tasks, (std::set<std::string>{"planes", "objects"}));  // one frame, nothing moves
}

TEST(Harness, ScenarioTasksLimitWhatIsScored) {
  TempDir dir;
  std::string corner = CornerScenario("corner", "ideal", 1);
  corner.insert(corner.find("sensors:"), "tasks: [objects]\n");
  WriteText(dir / "corner.yaml", corner);
  const auto report = RunSuite(Options({dir / "corner.yaml"}, dir / "out", "*"), algorithms::GlobalRegistry());
  std::set<std::string> tasks;
  for (const auto& r : report.results) tasks.insert(r.task);
  EXPECT_EQ(tasks, (std::set<std::string>{"objects"}));  // planes have truth here but are not listed
}

TEST(Harness, TemplateAtRandomPosesIsRegisteredUpToItsSymmetry) {
  TempDir dir;
  std::string corner = CornerScenario("corner", "ideal", 1);
  corner.insert(corner.find("sensors:"), "random_poses: 12\n");
  corner.insert(corner.find("0.3]}}\n", corner.find("name: crate")) + 5, ", template: true");
  WriteText(dir / "corner.yaml", corner);
  const auto report =
      RunSuite(Options({dir / "corner.yaml"}, dir / "out", "register.upright_icp"), algorithms::GlobalRegistry());
  const auto& r = Find(report, "corner", "register.upright_icp");
  // A square crate: 90-degree turns are symmetries, so any of its four yaws is right.
  EXPECT_GE(r.metrics.at("random_success_rate"), 11.0 / 12);
  EXPECT_EQ(r.metrics.at("random_template_accuracy"), 1.0);
  EXPECT_LT(r.metrics.at("random_translation_error_m"), 0.01);
  EXPECT_EQ(r.metrics.at("success_rate"), 1.0);
}

TEST(Harness, WholePipelineFindsThePlanesAndRegistersTheCrate) {
  TempDir dir;
  std::string corner = CornerScenario("corner", "ideal", 1);
  corner.insert(corner.find("0.3]}}\n", corner.find("name: crate")) + 5, ", template: true");
  WriteText(dir / "corner.yaml", corner);
  const auto report =
      RunSuite(Options({dir / "corner.yaml"}, dir / "out", "pipeline.envcap.best"), algorithms::GlobalRegistry());
  const auto& r = Find(report, "corner", "pipeline.envcap.best");
  EXPECT_EQ(r.metrics.at("hoover_correct"), 3.0);  // two walls and the floor
  EXPECT_EQ(r.metrics.at("success_rate"), 1.0);    // the crate, its template, within 5 deg / 5 cm
  EXPECT_EQ(r.metrics.at("precision"), 1.0);       // and nothing else registered
  const json scene = json::parse(ReadFile(dir / "out/scenes/corner/pipeline.envcap.best.scene.json"));
  EXPECT_EQ(scene.at("planes").size(), 3u);
}

// Seed 000 Fig. 6: a box lying on the floor is the template, and the same box stands on its
// end beside it, statistical depth. The box top, a plane at 0.3 m, and the band across the
// standing box at that height are together larger than min_area_m2, but each alone is not:
// they stay objects. Registered upright only, the standing box cannot be; over its stable
// sides, it is (up to the box's own half turns).
TEST(Harness, ABoxStoodOnItsEndRegistersAgainstItsLyingTemplate) {
  TempDir dir;
  WriteText(dir / "fig6.yaml",
            "name: fig6\nseed: 31\nframes: 1\ntasks: [objects, register, pipeline]\nsensors:\n"
            "  - name: k0\n    noise: statistical\n    pose: {position: [0, -0.2, 1.2], look_at: [0, 2.0, 0.3]}\n"
            "objects:\n"
            "  - {name: floor, class: background, shape: {plane: {size: [6, 6]}}, pose: {position: [0, 1.5, 0]}}\n"
            "  - {name: wall, class: background, shape: {box: {size: [5, 0.1, 3]}}, pose: {position: [0, 3.3, 1.5]}}\n"
            "  - {name: crate, class: stationary, template: true, shape: {box: {size: [0.6, 0.35, 0.3]}},\n"
            "     pose: {position: [-0.45, 1.9, 0.15], rotation: {rpy_deg: [0, 0, 20]}}}\n"
            "  - {name: crate_on_end, class: stationary, shape: {box: {size: [0.6, 0.35, 0.3]}},\n"
            "     pose: {position: [0.5, 2.1, 0.3], rotation: {rpy_deg: [0, 90, 35]}}}\n");
  RunOptions o = Options({dir / "fig6.yaml"}, dir / "out", "");
  o.images = false;
  const auto report =
      RunEach(o, {"objects.euclidean", "register.*t_icp", "pipeline.envcap.best"}, algorithms::GlobalRegistry());
  EXPECT_GT(Find(report, "fig6", "objects.euclidean").metrics.at("iou"), 0.88);  // 0.64 for the lying box with the plane
  EXPECT_EQ(Find(report, "fig6", "register.upright_icp").metrics.at("success_rate"), 0.5);  // the lying one only
  EXPECT_EQ(Find(report, "fig6", "register.rest_icp").metrics.at("success_rate"), 1.0);
  const auto& best = Find(report, "fig6", "pipeline.envcap.best");
  EXPECT_EQ(best.metrics.at("success_rate"), 1.0);
  EXPECT_EQ(best.metrics.at("precision"), 1.0);
  EXPECT_GT(best.metrics.at("iou"), 0.88);
  for (const char* crate : {"crate", "crate_on_end"}) {  // METRICS.md's per_object values
    EXPECT_EQ(best.per_object.at(crate).at("success_rate"), 1.0) << crate;
    EXPECT_GT(best.per_object.at(crate).at("iou"), 0.88) << crate;
  }
}

// room_ball's floor lamp, 3.4 m away behind the box: its pole stands 15 cm behind its
// shade's front, so they are two clusters, and neither is a registration alone (the shade
// spans too little of the lamp; the pole fits it at several heights, and the wall shows
// through where that lamp would be). Registered together, they are the lamp.
/// A bundled scenario copied into `dir` with the best-case inputs the pipeline's mechanism tests
/// were written on (an exact accelerometer, noise-free templates): each compares a mechanism
/// with its ablation, which the realistic inputs' own errors would blur. The gate scores the
/// realistic case.
fs::path BestCaseCopy(const TempDir& dir, const std::string& name) {
  std::string yaml = ReadFile(ResolveScenario(name));
  const std::string noise = "    noise: statistical\n";
  const size_t at = yaml.find(noise);
  if (at == std::string::npos) throw std::runtime_error(name + ": no statistical sensor to make exact");
  yaml.insert(at + noise.size(), "    accelerometer: exact\n");
  yaml += "template_capture: ideal\n";
  fs::copy(fs::path(KINSIM_SOURCE_DIR) / "scenarios/meshes", dir / "meshes", fs::copy_options::recursive);
  WriteText(dir / (name + ".yaml"), yaml);
  return dir / (name + ".yaml");
}

TEST(Harness, ALampSeenAsShadeAndPoleIsOneRegisteredObject) {
  TempDir dir;
  algorithms::Registry registry = algorithms::GlobalRegistry();
  registry.Replace({"pipeline.ungrouped", "pipeline", "test: pipeline.envcap.best without grouping", {}, {}},
                   [](const algorithms::Params&) {
                     return algorithms::GlobalRegistry().Make("pipeline.envcap.best", {{"group_distance_m", 0.0}});
                   });
  registry.Replace({"pipeline.untrimmed", "pipeline", "test: pipeline.envcap.best keeping fattened edges", {}, {}},
                   [](const algorithms::Params&) {
                     return algorithms::GlobalRegistry().Make("pipeline.envcap.best", {{"trim_edge_px", 0.0}});
                   });
  registry.Replace({"pipeline.unaligned", "pipeline", "test: pipeline.envcap.best, poses as registered", {}, {}},
                   [](const algorithms::Params&) {
                     return algorithms::GlobalRegistry().Make("pipeline.envcap.best", {{"align_px", 0.0}});
                   });
  RunOptions o = Options({BestCaseCopy(dir, "room_ball")}, dir / "out", "");
  o.frames = 1;
  o.images = false;
  const auto report = RunEach(o, {"pipeline.envcap.best", "pipeline.u*"}, registry);
  const auto& best = Find(report, "room_ball", "pipeline.envcap.best");
  EXPECT_EQ(best.metrics.at("success_rate"), 1.0);  // the chair and the lamp, within 5 deg / 5 cm
  EXPECT_EQ(best.metrics.at("precision"), 1.0);
  EXPECT_GT(best.metrics.at("iou"), 0.88);
  const auto& ungrouped = Find(report, "room_ball", "pipeline.ungrouped");
  EXPECT_EQ(ungrouped.metrics.at("success_rate"), 0.5);  // the chair only
  EXPECT_LT(ungrouped.metrics.at("iou"), 0.87);
  // The edges the sensor fattened, off the registered templates, are trimmed.
  const auto& untrimmed = Find(report, "room_ball", "pipeline.untrimmed");
  for (const char* object : {"chair", "lamp"})
    EXPECT_GT(best.per_object.at(object).at("iou"), untrimmed.per_object.at(object).at("iou") + 0.01) << object;
  // The depth's bias moves the lamp's conical shade along the rays and the registered lamp
  // 1-2 cm down its slope; moved onto its pixels, the lamp reaches the issue's IoU, and the
  // chair gains too.
  const auto& unaligned = Find(report, "room_ball", "pipeline.unaligned");
  EXPECT_GE(best.per_object.at("lamp").at("iou"), 0.9);
  EXPECT_GT(best.per_object.at("lamp").at("iou"), unaligned.per_object.at("lamp").at("iou") + 0.03);
  EXPECT_GT(best.per_object.at("chair").at("iou"), unaligned.per_object.at("chair").at("iou") + 0.01);
}

// room_ball's first frame through the best pipeline: every depth pixel belongs to at most one
// background plane or scene object, once. The lamp's pole, once joined with its shade, was
// joined a second time and held twice; and the object segmenter's own background planes
// (RANSAC) left the box pixels that the pipeline's planes (MSAC) had taken.
TEST(Harness, EveryPixelOfTheSceneIsInOnePlaneOrObjectOnce) {
  TempDir dir;
  const sim::Scenario scenario = LoadNamedScenario("room_ball");
  sim::Simulator simulator(scenario, sim::SimOptions{false});
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> frames;
  simulator.Render(0, scenario.seed, &truth, &frames);
  algorithms::RgbdFrame input = InputFrameOf(scenario.sensors[0]);
  input.depth_m = frames[0].noisy.depth_m;
  auto pipeline = algorithms::GlobalRegistry().MakeAs<algorithms::ScenePipeline>("pipeline.envcap.best");
  pipeline->SetTemplates(BuildTemplates(scenario, dir / "templates"));
  const algorithms::SceneDescription& scene = pipeline->Frame(input);
  std::vector<int> owners(input.depth_m.size(), 0);
  const auto claim = [&](const std::vector<int>& pixels, const std::string& what) {
    EXPECT_TRUE(std::adjacent_find(pixels.begin(), pixels.end(), std::greater_equal<int>()) == pixels.end())
        << what << ": pixels not strictly ascending";
    for (int i : pixels) ++owners[i];
  };
  for (size_t k = 0; k < scene.planes.size(); ++k) claim(scene.planes[k].pixels, "plane " + std::to_string(k));
  int registered = 0;
  for (size_t k = 0; k < scene.objects.size(); ++k) {
    claim(scene.objects[k].pixels, "object " + std::to_string(k));
    registered += scene.objects[k].template_index >= 0;
  }
  EXPECT_EQ(registered, 2);  // the chair and the lamp
  EXPECT_EQ(*std::max_element(owners.begin(), owners.end()), 1);
}

// The floor lamp alone, 3.4 m away, in full view: its pole lines up with strips of the floor
// in a plane through the camera, which the sensor could not see as a surface (every point at
// grazing incidence); that is no background plane, and the shade and pole stay objects. The
// shade registers alone; the pole, 15 cm behind it, joins it registered together.
TEST(Harness, ALampInFullViewIsNotCutByAPlaneThroughTheCamera) {
  TempDir dir;
  fs::copy(fs::path(KINSIM_SOURCE_DIR) / "scenarios/meshes", dir / "meshes", fs::copy_options::recursive);
  WriteText(dir / "lamp.yaml",
            "name: lamp\nseed: 7\nframes: 1\ntasks: [planes, objects, register, pipeline]\n"
            "template_capture: ideal\nsensors:\n"  // the best case, as BestCaseCopy's
            "  - name: k0\n    noise: statistical\n    accelerometer: exact\n"
            "    pose: {position: [0, -0.5, 1.0], look_at: [0, 3, 0.8]}\n"
            "objects:\n"
            "  - {name: floor, class: background, shape: {plane: {size: [6, 8]}}, pose: {position: [0, 1.5, 0]}}\n"
            "  - {name: wall, class: background, shape: {box: {size: [5, 0.1, 3]}}, pose: {position: [0, 3.5, 1.5]}}\n"
            "  - {name: lamp, class: stationary, template: true, shape: {mesh: {file: meshes/lamp.obj}},\n"
            "     pose: {position: [-0.9, 2.8, 0]}}\n");
  algorithms::Registry registry = algorithms::GlobalRegistry();
  registry.Replace({"pipeline.ungrouped", "pipeline", "test: pipeline.envcap.best without grouping", {}, {}},
                   [](const algorithms::Params&) {
                     return algorithms::GlobalRegistry().Make("pipeline.envcap.best", {{"group_distance_m", 0.0}});
                   });
  RunOptions o = Options({dir / "lamp.yaml"}, dir / "out", "");
  o.images = false;
  const auto report =
      RunEach(o, {"planes.ransac", "objects.euclidean", "pipeline.envcap.best", "pipeline.ungrouped"}, registry);
  EXPECT_EQ(Find(report, "lamp", "planes.ransac").metrics.at("hoover_noise"), 0.0);
  EXPECT_GT(Find(report, "lamp", "objects.euclidean").metrics.at("iou"), 0.5);  // 0.25 with the plane
  const auto& best = Find(report, "lamp", "pipeline.envcap.best");
  EXPECT_EQ(best.metrics.at("success_rate"), 1.0);
  EXPECT_GT(best.metrics.at("iou"), 0.75);
  EXPECT_LT(Find(report, "lamp", "pipeline.ungrouped").metrics.at("iou"), 0.65);  // the shade only
}

// actor_chair's second seed: the chair's back and its legs on one side lie in one plane,
// 0.35 m^2 of it, with the wall seen behind it all around: a surface with that much behind it
// is not background, and the chair stays whole.
TEST(Harness, AChairsBackIsNotAWall) {
  TempDir dir;
  RunOptions o = Options({ResolveScenario("actor_chair")}, dir / "out", "objects.euclidean");
  o.frames = 1;
  o.seeds = 2;
  o.images = false;
  const auto report = RunSuite(o, algorithms::GlobalRegistry());
  for (int seed = 0; seed < 2; ++seed)
    EXPECT_GT(Find(report, "actor_chair", "objects.euclidean", seed).per_object.at("chair").at("iou"), 0.8) << seed;
}

TEST(Harness, SeedsRepeatWithDifferentNoiseAndSpread) {
  TempDir dir;
  WriteText(dir / "corner.yaml", CornerScenario("corner", "statistical", 2));
  RunOptions o = Options({dir / "corner.yaml"}, dir / "out", "planes.ransac");
  o.seeds = 3;
  const auto report = RunSuite(o, algorithms::GlobalRegistry());
  ASSERT_EQ(report.results.size(), 3u);
  EXPECT_EQ(report.results[1].seed, report.results[0].seed + 1);
  EXPECT_NE(report.results[0].metrics.at("normal_error_deg"), report.results[1].metrics.at("normal_error_deg"));
  const auto aggregates = reports::Aggregates(report);
  ASSERT_EQ(aggregates.size(), 1u);
  EXPECT_EQ(aggregates[0].metrics.at("normal_error_deg").n, 3);
  EXPECT_GT(aggregates[0].metrics.at("normal_error_deg").std, 0.0);
}

std::string MetricsOnly(const reports::Report& r) {
  json out = json::array();
  for (const auto& x : r.results) {
    json m = json::object(), pf = json::object(), params = json::object();
    for (const auto& [k, v] : x.metrics) m[k] = std::isfinite(v) ? json(v) : json(nullptr);
    for (const auto& [k, v] : x.params) params[k] = algorithms::ParamText(v);
    for (const auto& [k, v] : x.per_frame) {
      json a = json::array();
      for (double e : v) a.push_back(std::isfinite(e) ? json(e) : json(nullptr));
      pf[k] = a;
    }
    out.push_back({{"scenario", x.scenario}, {"seed", x.seed}, {"algorithm", x.algorithm}, {"metrics", m},
                   {"per_frame", pf}, {"params", params}});
  }
  return out.dump();
}

TEST(Harness, ShardedRunMergesIntoTheUnshardedReport) {
  TempDir dir;
  WriteText(dir / "a.yaml", CornerScenario("a", "statistical", 2, 5));
  WriteText(dir / "b.yaml", CornerScenario("b", "statistical", 2, 9));
  const std::vector<fs::path> files = {dir / "a.yaml", dir / "b.yaml"};
  RunOptions whole = Options(files, dir / "whole", "planes.*");
  whole.seeds = 2;
  const auto unsharded = RunAndWrite(whole, algorithms::GlobalRegistry());
  std::vector<fs::path> shard_dirs;
  for (int i = 1; i <= 3; ++i) {
    RunOptions o = whole;
    o.out = dir / ("shard" + std::to_string(i));
    o.shard_index = i;
    o.shard_count = 3;
    RunAndWrite(o, algorithms::GlobalRegistry());
    shard_dirs.push_back(o.out);
  }
  const auto merged = MergeShards(shard_dirs, dir / "merged");
  EXPECT_EQ(MetricsOnly(merged), MetricsOnly(unsharded));
  const auto reread = reports::FromJson(ReadFile(dir / "merged" / "report.json"), "merged");
  EXPECT_EQ(MetricsOnly(reread), MetricsOnly(unsharded));
  // The Markdown tables are the same too (timings aside, which differ run to run).
  EXPECT_EQ(reports::Aggregates(merged).size(), reports::Aggregates(unsharded).size());
  // A missing shard is refused.
  EXPECT_THROW(MergeShards({shard_dirs[0], shard_dirs[2]}, dir / "bad"), InputError);
  EXPECT_FALSE(fs::exists(dir / "bad"));
  // So is a shard whose report holds a key its task does not write.
  const fs::path shard1 = shard_dirs[0] / "report.json";
  std::string text = ReadFile(shard1);
  ASSERT_NE(text.find("\"hoover_correct\""), std::string::npos);
  for (size_t at; (at = text.find("\"hoover_correct\"")) != std::string::npos;)
    text.replace(at, 16, "\"hoover_correkt\"");
  WriteText(shard1, text);
  try {
    MergeShards(shard_dirs, dir / "bad");
    ADD_FAILURE() << "merged a shard with an unknown metric";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("'hoover_correkt' is not a metric of task planes"));
  }
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

// Jobs (scenario x seed) run in parallel on the worker threads, and so do the variants of a
// frame, which share the frame's derived truth: the report's metrics, per-frame series and
// figures are the same with one worker and with three (timings aside), whichever job or
// variant finishes first.
TEST(Harness, ParallelJobsGiveTheReportOfOneThread) {
  TempDir dir;
  WriteText(dir / "a.yaml", CornerScenario("a", "statistical", 3, 5));
  WriteText(dir / "b.yaml", CornerScenario("b", "statistical", 2, 9));
  RunOptions o = Options({dir / "a.yaml", dir / "b.yaml"}, dir / "one", "*");  // planes and objects
  o.seeds = 2;
  const auto run = [&](int threads, const fs::path& out) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    o.out = out;
    return RunSuite(o, algorithms::GlobalRegistry());
  };
  const auto one = run(1, dir / "one");
  const auto three = run(3, dir / "three");
  std::set<std::string> tasks;
  for (const auto& r : one.results) tasks.insert(r.task);
  EXPECT_EQ(tasks, (std::set<std::string>{"objects", "planes"}));
  ASSERT_EQ(one.results.size(), 16u);  // 2 scenarios x 2 seeds x 4 variants
  EXPECT_EQ(MetricsOnly(three), MetricsOnly(one));
  ASSERT_EQ(three.figures.size(), one.figures.size());
  for (size_t i = 0; i < one.figures.size(); ++i) EXPECT_EQ(three.figures[i].path, one.figures[i].path);
  EXPECT_EQ(three.frames, one.frames);
}

// The template database reads back as written. (Each register variant's accuracy at known
// poses of this template is accuracy_test's Register.EveryVariantRecoversKnownPosesOfItsTemplate.)
TEST(Templates, TheDatabaseReadsBackAsWritten) {
  TempDir dir;
  const sim::Scenario scenario = LoadNamedScenario("room_ball");
  const algorithms::TemplateDatabase db = BuildTemplates(scenario, dir / "templates");
  ASSERT_EQ(db.templates.size(), 2u);  // chair and lamp
  EXPECT_TRUE(fs::is_regular_file(dir / "templates" / "chair.pcd"));
  const algorithms::TemplateDatabase reread = algorithms::LoadTemplateDatabase(dir / "templates");
  ASSERT_EQ(reread.templates.size(), 2u);
  for (size_t t = 0; t < 2; ++t) {
    EXPECT_EQ(reread.templates[t].name, db.templates[t].name);
    EXPECT_EQ(reread.templates[t].points.size(), db.templates[t].points.size());
  }
  EXPECT_GT(db.Find("chair")->diameter_m, 0.8);
}

// A template captured through the scenario's sensor (the default) is noisy but on the object's
// surface, its normals estimated from the points; `template_capture: ideal` is exact.
TEST(Templates, ACapturedTemplateIsNoisyButOnTheSurface) {
  const Eigen::Vector3f half(0.25f, 0.25f, 0.3f);  // the corner scene's crate, 0.5 x 0.5 x 0.6 m
  const auto score = [&](const algorithms::Template& t, double* mean_distance, double* normals_right) {
    double sum = 0;
    int right = 0;
    for (size_t i = 0; i < t.points.size(); ++i) {
      const Eigen::Vector3f excess = t.points[i].cwiseAbs() - half;  // > 0 outside along that axis
      const bool outside = (excess.array() > 0).any();
      sum += outside ? excess.cwiseMax(0).norm() : -excess.maxCoeff();
      int axis = 0;
      excess.maxCoeff(&axis);
      const Eigen::Vector3f face = Eigen::Vector3f::Unit(axis) * (t.points[i][axis] < 0 ? -1.f : 1.f);
      right += t.normals[i].dot(face) > std::cos(25 * M_PI / 180);
    }
    *mean_distance = sum / t.points.size();
    *normals_right = static_cast<double>(right) / t.points.size();
  };
  for (const std::string capture : {"sensor", "ideal"}) {
    SCOPED_TRACE(capture);
    TempDir dir;
    std::string yaml = CornerScenario("corner", "statistical", 1);
    yaml.insert(yaml.find("0.3]}}\n", yaml.find("name: crate")) + 5, ", template: true");
    if (capture == "ideal") yaml += "template_capture: ideal\n";
    WriteText(dir / "corner.yaml", yaml);
    const sim::Scenario scenario = sim::LoadScenario(dir / "corner.yaml");
    const algorithms::TemplateDatabase db = BuildTemplates(scenario, dir / "templates");
    ASSERT_EQ(db.templates.size(), 1u);
    const algorithms::Template& t = db.templates[0];
    double distance = 0, right = 0;
    score(t, &distance, &right);
    if (capture == "ideal") {
      EXPECT_LT(distance, 0.0005);  // the 5 mm voxels' centroids on the faces
      EXPECT_GT(right, 0.98);
    } else {
      EXPECT_LT(distance, 0.006);  // the sensor's axial noise at 1.3-2 m is 2-6 mm (measured: 3.5 mm)
      EXPECT_GT(distance, 0.001);
      EXPECT_GT(right, 0.9);       // estimated over 2 cm: near the edges they are blended (measured: 0.95)
    }
  }
}

// ------------------------------------------------------------------ the regression gate

/// planes.gate_probe: planes.ransac whose inlier threshold the test changes between runs.
double g_probe_threshold = 0.03;

algorithms::Registry ProbeRegistry() {
  algorithms::Registry r = algorithms::GlobalRegistry();
  algorithms::PlanesOptions defaults;
  algorithms::VariantInfo info{"planes.gate_probe", "planes", "test probe", {}, {}};
  r.Replace(info, [](const algorithms::Params&) {
    algorithms::PlanesOptions o;
    o.distance_threshold_m = g_probe_threshold;
    o.min_area_m2 = 0.05;
    return algorithms::GlobalRegistry().Make("planes.ransac",
                                             {{"distance_threshold_m", o.distance_threshold_m},
                                              {"min_area_m2", o.min_area_m2}});
  });
  return r;
}

/// Regress with its table captured (gtest's own failure messages also go to stdout).
int Quiet(const RegressOptions& o, const algorithms::Registry& registry, std::string* table) {
  ::testing::internal::CaptureStdout();
  const int code = Regress(o, registry);
  *table = ::testing::internal::GetCapturedStdout();
  return code;
}

TEST(Regress, CatchesADegradedVariantAndPassesAgainstItsOwnBaseline) {
  TempDir dir;
  WriteText(dir / "corner.yaml", CornerScenario("corner", "statistical", 2));
  RegressOptions o;
  o.run = Options({dir / "corner.yaml"}, dir / "out", "planes.gate_probe");
  o.run.seeds = 3;
  o.baseline = dir / "baseline.json";
  const algorithms::Registry registry = ProbeRegistry();

  g_probe_threshold = 0.03;
  o.update = true;
  std::string out;
  ASSERT_EQ(Quiet(o, registry, &out), 0) << out;
  ASSERT_TRUE(fs::exists(o.baseline));
  EXPECT_FALSE(LoadBaseline(o.baseline).empty());

  o.update = false;
  std::string table;
  EXPECT_EQ(Quiet(o, registry, &table), 0) << table;  // the same code against its own baseline

  // The mutation check: an inlier threshold 1.5 times tighter (fewer inliers per plane, a
  // noisier fit), a small real degradation, fails the gate. (1.5 times looser fits this
  // scene's planes better: the gate reports that as improved.)
  g_probe_threshold = 0.02;
  EXPECT_EQ(Quiet(o, registry, &table), 1) << table;
  EXPECT_THAT(table, ::testing::ContainsRegex("corner +planes.gate_probe +[a-z_]+ .*REGRESSED\n +seed [123]: "));

  g_probe_threshold = 0.25;  // a loose threshold: walls swallow the crate and each other
  EXPECT_EQ(Quiet(o, registry, &table), 1) << table;
  EXPECT_THAT(table, ::testing::ContainsRegex("corner +planes.gate_probe +[a-z_]+ .*REGRESSED"));
  const std::string junit = ReadFile(dir / "out" / "junit.xml");
  EXPECT_THAT(junit, ::testing::HasSubstr("<failure message=\"REGRESSED"));
  EXPECT_THAT(ReadFile(dir / "out" / "regress.md"), ::testing::HasSubstr("**REGRESSED**"));

  o.update = true;  // accept the new behaviour
  ASSERT_EQ(Quiet(o, registry, &table), 0);
  o.update = false;
  EXPECT_EQ(Quiet(o, registry, &table), 0) << table;

  g_probe_threshold = 0.03;  // better than the degraded baseline: improvements are reported
  Quiet(o, registry, &table);
  EXPECT_THAT(table, ::testing::ContainsRegex("normal_error_deg .* improved"));
}

TEST(Regress, MalformedBaselinesAreInputErrors) {
  TempDir dir;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"not json", "not valid JSON"},
      {"{}", "a JSON list"},
      {"[{\"scenario\": \"a\"}]", "[0].algorithm: expected a non-empty string"},
      {"[{\"scenario\": \"a\", \"algorithm\": \"b\", \"metric\": \"iou\", \"value\": \"x\", \"direction\": \"higher\", "
       "\"tolerance\": 0}]",
       "[0].value: expected a finite number"},
      {"[{\"scenario\": \"a\", \"algorithm\": \"b\", \"metric\": \"iou\", \"value\": 1, \"direction\": \"up\", "
       "\"tolerance\": 0}]",
       "[0].direction: 'up' must be lower or higher"},
      {"[{\"scenario\": \"a\", \"algorithm\": \"b\", \"metric\": \"iou\", \"value\": 1, \"direction\": \"higher\", "
       "\"tolerance\": -1}]",
       "[0].tolerance: -1 must be >= 0"},
      {"[{\"scenario\": \"a\", \"algorithm\": \"b\", \"metric\": \"iou\", \"value\": 1, \"direction\": \"higher\", "
       "\"tolerance\": 0}]",
       "[0].seeds: expected a list of each seed's value"},
      {"[{\"scenario\": \"a\", \"algorithm\": \"b\", \"metric\": \"iou\", \"value\": 1, \"direction\": \"higher\", "
       "\"tolerance\": 0, \"seeds\": [1, \"x\"]}]",
       "[0].seeds[1]: expected a finite number or null"},
  };
  for (const auto& [text, message] : cases) {
    WriteText(dir / "b.json", text);
    try {
      LoadBaseline(dir / "b.json");
      ADD_FAILURE() << "accepted " << text;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr(message)) << text;
      EXPECT_THAT(e.what(), ::testing::HasSubstr("b.json"));
    }
  }
}

TEST(Regress, ABaselineMustAgreeWithTheTaskSpecs) {
  reports::Report report;
  reports::Result r;
  r.scenario = "a";
  r.algorithm = "planes.ransac";
  r.task = "planes";
  r.metrics["hoover_correct"] = 3;
  report.results.push_back(r);
  const auto entry = [](const std::string& metric, metrics::Direction d) {
    return BaselineEntry{"a", "planes.ransac", metric, 3.0, d, 0.1};
  };
  EXPECT_EQ(Compare({entry("hoover_correct", metrics::Direction::kHigher)}, report)[0].kind, Verdict::Kind::kOk);
  EXPECT_THROW(
      {
        try {
          Compare({entry("hoover_correct", metrics::Direction::kLower)}, report);
        } catch (const InputError& e) {
          EXPECT_THAT(e.what(), ::testing::HasSubstr("hoover_correct: direction 'lower' disagrees with the metric's spec"));
          throw;
        }
      },
      InputError);
  EXPECT_THROW(Compare({entry("iou", metrics::Direction::kHigher)}, report), InputError);  // not a planes metric
}

// Each seed is gated, not the mean: a change worse on one seed and better on another fails,
// and a seed that loses its value (coverage) is MISSING.
// The floor of a higher-is-better metric comes from its spec: a success rate of 0 can only
// improve, a MOTA of 0 can still fall (it goes negative), a lower-is-better 0 is no floor.
TEST(Regress, AnEntryIsAtItsFloorByItsMetricSpec) {
  const auto entry = [](const std::string& algorithm, const std::string& metric, double value, metrics::Direction d) {
    BaselineEntry e;
    e.scenario = "s", e.algorithm = algorithm, e.metric = metric, e.value = value, e.direction = d;
    e.seeds = {value};
    e.tolerance = DriftTolerance(e.seeds);
    return e;
  };
  using metrics::Direction;
  EXPECT_TRUE(AtItsFloor(entry("register.upright_icp", "success_rate", 0, Direction::kHigher)));
  EXPECT_FALSE(AtItsFloor(entry("register.upright_icp", "success_rate", 0.5, Direction::kHigher)));
  EXPECT_FALSE(AtItsFloor(entry("track.meanshift", "mota", 0, Direction::kHigher)));
  EXPECT_FALSE(AtItsFloor(entry("track.meanshift", "rmse_m", 0, Direction::kLower)));
  EXPECT_FALSE(AtItsFloor(entry("nosuch.variant", "success_rate", 0, Direction::kHigher)));
  // A baseline leaves out what cannot regress: a success rate of 0 on every seed.
  reports::Report report;
  report.seeds = 2;
  for (int k = 0; k < 2; ++k) {
    reports::Result r;
    r.scenario = "s", r.algorithm = "register.upright_icp", r.task = "register", r.seed_index = k;
    r.metrics["success_rate"] = 0.0;
    r.metrics["template_accuracy"] = k ? 0.0 : 0.5;
    report.results.push_back(r);
  }
  const auto baseline = BaselineFromReport(report);
  ASSERT_EQ(baseline.size(), 1u);
  EXPECT_EQ(baseline[0].metric, "template_accuracy");
}

TEST(Regress, EachSeedIsGatedAndCoverageMustHold) {
  const auto report_of = [](std::vector<double> values) {
    reports::Report report;
    report.seeds = static_cast<int>(values.size());
    for (size_t k = 0; k < values.size(); ++k) {
      reports::Result r;
      r.scenario = "a";
      r.algorithm = "planes.ransac";
      r.task = "planes";
      r.seed_index = static_cast<int>(k);
      r.metrics["normal_error_deg"] = values[k];
      report.results.push_back(r);
    }
    return report;
  };
  const std::vector<BaselineEntry> baseline = BaselineFromReport(report_of({1.0, 3.0}));
  ASSERT_EQ(baseline.size(), 1u);
  EXPECT_EQ(baseline[0].value, 2.0);
  EXPECT_EQ(baseline[0].seeds, (std::vector<double>{1.0, 3.0}));
  EXPECT_NEAR(baseline[0].tolerance, 3e-6, 1e-8);
  // The JSON round trip keeps every seed exactly.
  TempDir dir;
  WriteText(dir / "b.json", BaselineToJson(baseline));
  EXPECT_EQ(LoadBaseline(dir / "b.json")[0].seeds, baseline[0].seeds);

  EXPECT_EQ(Compare(baseline, report_of({1.0, 3.0}))[0].kind, Verdict::Kind::kOk);
  EXPECT_EQ(Compare(baseline, report_of({1.0, 3.0 + 2e-6}))[0].kind, Verdict::Kind::kOk);  // within the drift margin
  const Verdict same_mean = Compare(baseline, report_of({2.0, 2.0}))[0];
  EXPECT_EQ(same_mean.kind, Verdict::Kind::kRegressed);
  EXPECT_EQ(same_mean.delta, 0.0);
  EXPECT_EQ(same_mean.why, "seed 1: 1 -> 2");
  EXPECT_EQ(Compare(baseline, report_of({0.5, 3.0}))[0].kind, Verdict::Kind::kImproved);
  const Verdict lost = Compare(baseline, report_of({1.0, std::numeric_limits<double>::quiet_NaN()}))[0];
  EXPECT_EQ(lost.kind, Verdict::Kind::kMissing);
  EXPECT_EQ(lost.why, "seed 2 of 2 no longer has a value");
  // A metric undefined on a seed in the baseline is gated on the others.
  const auto partial = BaselineFromReport(report_of({std::numeric_limits<double>::quiet_NaN(), 3.0}));
  EXPECT_EQ(Compare(partial, report_of({std::numeric_limits<double>::quiet_NaN(), 3.0}))[0].kind, Verdict::Kind::kOk);
  EXPECT_EQ(Compare(partial, report_of({5.0, 3.5}))[0].kind, Verdict::Kind::kRegressed);

  // Another build's spread widens the tolerances it exceeds, and says so in the entry's note;
  // the widened entry still fails a change beyond that spread.
  std::vector<BaselineEntry> widened = baseline;
  EXPECT_EQ(WidenBySpread(&widened, report_of({1.0, 3.0 + 1e-7}), "same"), 0);  // within the drift: unchanged
  EXPECT_EQ(widened[0].tolerance, baseline[0].tolerance);
  reports::Report sse = report_of({1.0 - 0.01, 3.0});
  sse.machine = "cpu X; embree sse4.2";
  EXPECT_EQ(WidenBySpread(&widened, sse, sse.machine), 1);
  EXPECT_NEAR(widened[0].tolerance, 3e-6 + 1e-9 + 0.02, 1e-12);  // the drift, plus twice 0.01
  EXPECT_THAT(widened[0].note, ::testing::HasSubstr("0.01 measured against cpu X; embree sse4.2"));
  WriteText(dir / "w.json", BaselineToJson(widened));
  EXPECT_EQ(LoadBaseline(dir / "w.json")[0].note, widened[0].note);
  EXPECT_TRUE(LoadBaseline(dir / "b.json")[0].note.empty());
  EXPECT_EQ(Compare(widened, report_of({1.015, 3.0}))[0].kind, Verdict::Kind::kOk);
  EXPECT_EQ(Compare(widened, report_of({1.03, 3.0}))[0].kind, Verdict::Kind::kRegressed);
  // Coverage that depends on the build, or another number of seeds, cannot be widened over.
  EXPECT_THROW(WidenBySpread(&widened, report_of({1.0, std::numeric_limits<double>::quiet_NaN()}), "x"), InputError);
  EXPECT_THROW(WidenBySpread(&widened, report_of({1.0, 3.0, 2.0}), "x"), InputError);
}

// ------------------------------------------------------------------ report files

/// A small JSON-schema check: type, required, properties, additionalProperties, items.
void Validate(const json& value, const json& schema, const std::string& where, std::vector<std::string>* errors) {
  if (schema.contains("type")) {
    std::vector<std::string> types;
    if (schema["type"].is_array()) for (const auto& t : schema["type"]) types.push_back(t);
    else types.push_back(schema["type"]);
    bool ok = false;
    for (const auto& t : types)
      ok |= (t == "object" && value.is_object()) || (t == "array" && value.is_array()) ||
            (t == "string" && value.is_string()) || (t == "number" && value.is_number()) ||
            (t == "integer" && value.is_number_integer()) || (t == "null" && value.is_null()) ||
            (t == "boolean" && value.is_boolean());
    if (!ok) {
      errors->push_back(where + ": type " + value.type_name() + " not in " + schema["type"].dump());
      return;
    }
  }
  if (value.is_object()) {
    if (schema.contains("required"))
      for (const auto& k : schema["required"])
        if (!value.contains(k.get<std::string>())) errors->push_back(where + ": missing " + k.get<std::string>());
    for (const auto& [k, v] : value.items()) {
      if (schema.contains("properties") && schema["properties"].contains(k)) {
        Validate(v, schema["properties"][k], where + "." + k, errors);
      } else if (schema.contains("additionalProperties")) {
        const json& extra = schema["additionalProperties"];
        if (extra.is_boolean() && !extra.get<bool>()) errors->push_back(where + ": unexpected key " + k);
        else if (extra.is_object()) Validate(v, extra, where + "." + k, errors);
      }
    }
  }
  if (value.is_array() && schema.contains("items"))
    for (size_t i = 0; i < value.size(); ++i) Validate(value[i], schema["items"], where + "[" + std::to_string(i) + "]", errors);
}

/// Well-formed XML as far as tags go: every element closed in order, attributes quoted.
bool WellFormedXml(const std::string& xml, std::string* error) {
  std::vector<std::string> stack;
  const std::regex tag(R"(<(/?)([A-Za-z_][\w.-]*)((?:\s+[\w:.-]+="[^"<]*")*)\s*(/?)>)");
  std::string rest = xml.substr(xml.find("?>") + 2);
  size_t pos = 0;
  for (std::sregex_iterator it(rest.begin(), rest.end(), tag), end; it != end; ++it) {
    const std::string between = rest.substr(pos, it->position() - pos);
    if (between.find('<') != std::string::npos) return *error = "stray '<' before " + it->str(), false;
    pos = it->position() + it->length();
    if ((*it)[1] == "/") {
      if (stack.empty() || stack.back() != (*it)[2]) return *error = "unbalanced " + it->str(), false;
      stack.pop_back();
    } else if ((*it)[4] != "/") {
      stack.push_back((*it)[2]);
    }
  }
  if (!stack.empty()) return *error = "unclosed <" + stack.back() + ">", false;
  return true;
}

// Every bundled scenario loads and is named after its file, and every suite names bundled
// scenarios (a description with ": " in it once broke one that no test loaded).
TEST(Bundled, EveryScenarioLoadsAndEverySuiteResolves) {
  const auto files = ListScenarioFiles();
  ASSERT_GT(files.size(), 10u);
  for (const auto& f : files) {
    sim::Scenario s;
    ASSERT_NO_THROW(s = sim::LoadScenario(f.string())) << f;
    EXPECT_EQ(s.name, f.stem().string()) << f;
  }
  for (const std::string suite : {"ci", "full", "heldout"}) {
    std::vector<std::filesystem::path> listed;
    ASSERT_NO_THROW(listed = SuiteScenarios(suite)) << suite;
    EXPECT_FALSE(listed.empty()) << suite;
    for (const auto& p : listed) EXPECT_TRUE(std::filesystem::exists(p)) << suite << ": " << p;
  }
}

// The non-rigid task's true solids: a point's depth inside a closed cube (the distance to its
// nearest face; 0 outside), and the procedural human's surface: one closed component per
// capsule, the capsule ends inside a neighbour left out, every vertex kept outside the others.
TEST(Solids, DepthInsideAClosedMeshAndTheHumansSurface) {
  std::vector<Eigen::Vector3f> cube;
  for (int i = 0; i < 8; ++i) cube.emplace_back(i & 1 ? 1.f : -1.f, i & 2 ? 1.f : -1.f, i & 4 ? 1.f : -1.f);
  const std::vector<Eigen::Vector3i> faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                                              {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  EXPECT_NEAR(DepthInside({0, 0, 0.5f}, cube, faces), 0.5, 1e-6);
  EXPECT_NEAR(DepthInside({0.9f, 0.2f, -0.1f}, cube, faces), 0.1, 1e-6);
  EXPECT_EQ(DepthInside({0, 0, 1.5f}, cube, faces), 0.0);
  EXPECT_EQ(DepthInside({3, -2, 0.3f}, cube, faces), 0.0);

  sim::HumanSpec spec;
  spec.keys = {sim::HumanKey{0.0, "open", {}}};
  sim::Mesh mesh;
  sim::MakeHuman(spec, &mesh);
  const BodyTopology t = TopologyOf(mesh);
  const std::vector<Eigen::Vector3f>& at = mesh.parts[0].positions;
  EXPECT_EQ(t.triangles.size(), sim::HumanJointNames().size());  // a capsule per joint
  EXPECT_LT(t.surface.size(), at.size());
  EXPECT_GT(t.surface.size(), at.size() / 2);  // 2373 of 3682: the torso's capsules overlap deeply
  std::vector<bool> on(at.size(), false);
  for (const int i : t.surface) on[i] = true;
  int hidden = 0;
  for (size_t i = 0; i < at.size(); ++i) {
    double deepest = 0;
    for (size_t c = 0; c < t.triangles.size(); ++c)
      if (static_cast<int>(c) != t.component[i]) deepest = std::max(deepest, DepthInside(at[i], at, t.triangles[c]));
    if (on[i]) {
      EXPECT_EQ(deepest, 0.0) << "surface vertex " << i;
    } else {
      EXPECT_GT(deepest, 0.0) << "hidden vertex " << i;
      ++hidden;
    }
  }
  EXPECT_EQ(hidden, static_cast<int>(at.size() - t.surface.size()));
}

TEST(TaskSpecs, EveryKeyARunWritesIsListedWithItsSpec) {
  // A scene with ground truth for every task: planes, a template crate (objects, register,
  // pose, colour, pipeline) and a ball in flight (dynamic, track); 2 random poses so that the
  // random_* keys are written too; a calibrated device (calib); a person (nonrigid, capture); every task
  // listed (fusion and nonrigid are scored only where a scenario asks for them); the person's
  // clothes give it skin (skin), a swinging flag periodicity, and the crate is waved over
  // (figureground).
  TempDir dir;
  std::string scene = CornerScenario("all", "statistical", 3);
  scene.replace(scene.find("{name: crate, class: stationary,"), 32, "{name: crate, class: stationary, template: true,");
  WriteText(dir / "all.yaml", scene +
                                  "  - {name: ball, class: dynamic, shape: {sphere: {radius: 0.11}}, material: {color: "
                                  "[1.0, 0.35, 0.0]}, motion: {ballistic: {position: [-0.3, 2.0, 1.2], velocity: [0.3, "
                                  "0, 0]}}}\n  - {name: person, class: human, shape: {human: {height: 1.6, keyframes: [{t: 0, "
                                  "pose: open}, {t: 0.1, pose: fold_arms}], clothes: {skin: [0.8, 0.6, 0.5]}}}, pose: {position: [-0.7, 2.3, 0]}}\n"
                                  "  - {name: flag, class: dynamic, identity: flag, shape: {box: {size: [0.1, 0.02, 0.2]}}, pose: {position: [0.6, 2.5, 1.6]}, "
                                  "material: {color: [0.8, 0.6, 0.5], skin: true}, motion: {oscillate: [{axis: [0, 1, 0], amplitude_deg: 20, frequency_hz: 2}]}}\n"
                                  "random_poses: 2\ndepth_calibration: global_linear\nwaved_over: crate\n"
                                  "tasks: [planes, objects, dynamic, track, register, pose, colorseg, skin, periodicity, figureground, pipeline, calib, fusion, prescan, "
                                  "nonrigid, capture]\n");
  // One fast variant per task is enough to see its keys (a task's variants share its evaluator;
  // pose at 3 DOF writes the most).
  const std::map<std::string, std::string> variant_of = {
      {"planes", "planes.ransac"},     {"objects", "objects.euclidean"}, {"dynamic", "dynamic.framediff"},
      {"track", "track.meanshift"},    {"register", "register.upright_icp"}, {"pose", "pose.icp.3dof"},
      {"colorseg", "colorseg.lab76"}, {"skin", "skin.hsv"},             {"periodicity", "periodicity.stft"}, {"figureground", "figureground.arm_wave"}, {"pipeline", "pipeline.envcap.best"}, {"calib", "calib.regional_quadratic"},
      {"fusion", "fusion.tsdf"},       {"prescan", "prescan.room"},          {"nonrigid", "nonrigid.unified"},
      {"capture", "capture.dou_fuchs"}};
  std::vector<std::string> globs;
  for (const auto& t : TaskSpecs()) {
    ASSERT_TRUE(variant_of.count(t.name)) << "add a variant of task " << t.name << " to this test";
    globs.push_back(variant_of.at(t.name));
  }
  RunOptions o = Options({dir / "all.yaml"}, dir / "out", "");
  o.images = false;
  const auto report = RunEach(o, globs, algorithms::GlobalRegistry());
  const std::string listed = MetricsListing();  // what `kinsim list metrics` prints
  std::set<std::string> tasks_seen;
  for (const auto& r : report.results) {
    ASSERT_TRUE(r.error.empty()) << r.algorithm << ": " << r.error;
    tasks_seen.insert(r.task);
    const TaskSpec& spec = TaskSpecOf(r.task);
    for (const auto& [key, value] : r.metrics) {
      EXPECT_TRUE(FindMetric(spec, key)) << r.task << " wrote " << key << ", which its spec does not declare";
      EXPECT_THAT(listed, ::testing::HasSubstr("  " + key + " ")) << key;
    }
    // ... and every key the spec declares is written (none is dead).
    for (const auto& m : spec.metrics) EXPECT_TRUE(r.metrics.count(m.key)) << r.algorithm << " did not write " << m.key;
  }
  EXPECT_EQ(tasks_seen.size(), TaskSpecs().size());
}

TEST(Reports, JsonFollowsItsSchemaJunitParsesAndHtmlLinksExist) {
  TempDir dir;
  WriteText(dir / "corner.yaml", CornerScenario("corner", "statistical", 2));
  RunOptions o = Options({dir / "corner.yaml"}, dir / "out", "*");
  o.seeds = 2;
  const auto report = RunAndWrite(o, algorithms::GlobalRegistry());
  const json schema = json::parse(ReadFile(kinsim::testing::SourceDir() / "reports" / "report.schema.json"));
  const json doc = json::parse(ReadFile(dir / "out" / "report.json"));
  std::vector<std::string> errors;
  Validate(doc, schema, "report", &errors);
  EXPECT_TRUE(errors.empty()) << ::testing::PrintToString(errors);
  ASSERT_FALSE(doc["results"].empty());
  EXPECT_EQ(doc["results"][0]["metrics"].size(), report.results[0].metrics.size());

  std::string error;
  const std::string junit = ReadFile(dir / "out" / "junit.xml");
  EXPECT_TRUE(WellFormedXml(junit, &error)) << error;
  EXPECT_THAT(junit, ::testing::HasSubstr("classname=\"corner.planes.ransac\" name=\"normal_error_deg\""));

  const std::string html = ReadFile(dir / "out" / "report.html");
  const std::regex src("src=\"([^\"]+)\"");
  int images = 0;
  for (std::sregex_iterator it(html.begin(), html.end(), src), end; it != end; ++it, ++images)
    EXPECT_TRUE(fs::is_regular_file(dir / "out" / (*it)[1].str())) << (*it)[1];
  EXPECT_GE(images, 3 + 3);  // RGB, depth, error map and one overlay per variant
  EXPECT_THAT(ReadFile(dir / "out" / "report.md"), ::testing::HasSubstr("| corner | planes.ransac |"));
  // What the algorithms were given, the best cases marked: here the exact sensor poses and the
  // device bias of the fitted form; the accelerometer is the realistic default.
  const auto inputs = doc["inputs"]["corner"].get<std::vector<std::string>>();
  EXPECT_THAT(inputs, ::testing::Contains("accelerometer: bias 1 deg, noise 0.1 deg"));
  EXPECT_THAT(inputs, ::testing::Contains("sensor poses: exact (best case)"));
  EXPECT_EQ(reports::FromJson(ReadFile(dir / "out" / "report.json"), "report.json").inputs, report.inputs);
  EXPECT_THAT(ReadFile(dir / "out" / "report.md"), ::testing::HasSubstr("- **corner**: depth: statistical noise;"));
  EXPECT_THAT(html, ::testing::HasSubstr("<li><b>corner</b>: depth: statistical noise;"));
}

}  // namespace
}  // namespace kinsim::harness
