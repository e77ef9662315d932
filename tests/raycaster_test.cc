// The Embree depth camera against analytic values: walls read exactly z, spheres the
// ray-sphere intersection, the projector shadow has width f b (1/z1 - 1/z2), range limits cut.

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>

#include "sim/raycaster.h"
#include "tests/test_util.h"

namespace kinsim {
namespace {

using testing::OneSensorScenario;
using testing::Parse;
using testing::WallAt;

sim::DepthRender RenderFirst(const sim::Scenario& s, sim::MotionMode mode = sim::MotionMode::kInstances) {
  sim::RayScene scene(s, mode);
  sim::DepthRender out;
  scene.Render(s.sensors[0], &out);
  return out;
}

TEST(IdealDepth, FrontoParallelWallsReadExactlyZ) {
  for (double z : {0.85, 1.0, 1.5, 2.0, 2.7, 3.3, 3.95}) {
    SCOPED_TRACE(z);
    const auto s = Parse(OneSensorScenario(WallAt(z)));
    const sim::DepthRender d = RenderFirst(s);
    size_t valid = 0;
    for (size_t i = 0; i < d.depth_m.size(); ++i) {
      if (d.depth_m.data()[i] == 0.f) continue;
      ++valid;
      ASSERT_NEAR(d.depth_m.data()[i], z, /*max_error_m=*/0.0005);
    }
    EXPECT_EQ(valid, d.depth_m.size());  // the wall fills the view
    EXPECT_EQ(d.label(320, 240), 1);
    EXPECT_TRUE(d.normal_camera(320, 240).isApprox(Eigen::Vector3f(0, 0, -1), 1e-5f));
  }
}

TEST(IdealDepth, SphereMatchesRaySphereIntersection) {
  const Eigen::Vector3d centre(0.2, 2.0, 1.1);  // world
  const double r = 0.3;
  const auto s = Parse(OneSensorScenario("  - {name: s, class: dynamic, shape: {sphere: {radius: 0.3}}, pose: "
                                         "{position: [0.2, 2.0, 1.1]}}\n",
                                         "    params: {shadow: false}\n"));
  const sim::DepthRender d = RenderFirst(s);
  const auto& k = s.sensors[0].params.depth;
  const Eigen::Isometry3d cam_from_world = s.sensors[0].world_from_depth.inverse();
  const Eigen::Vector3d c = cam_from_world * centre;
  int hits = 0, misses_inside = 0;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d dir((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);  // z = 1: t is depth
      const double a = dir.squaredNorm(), b = -2 * dir.dot(c), cc = c.squaredNorm() - r * r;
      const double disc = b * b - 4 * a * cc;
      if (disc < a * 1e-4) continue;  // skip the silhouette's grazing rays
      const double t = (-b - std::sqrt(disc)) / (2 * a);
      if (d.depth_m(u, v) == 0.f) {
        ++misses_inside;
        continue;
      }
      ++hits;
      ASSERT_NEAR(d.depth_m(u, v), t, 0.0005) << u << "," << v;
      EXPECT_EQ(d.label(u, v), 1);
    }
  EXPECT_GT(hits, 10000);
  EXPECT_EQ(misses_inside, 0);
}

TEST(IdealDepth, LabelsAtKnownPixels) {
  const auto s = testing::Parse(OneSensorScenario(
      WallAt(2.5) + "  - {name: box, class: stationary, shape: {box: {size: [0.3, 0.3, 0.3]}}, pose: {position: "
                    "[0, 1.65, 1]}}\n"));
  const sim::DepthRender d = RenderFirst(s);
  EXPECT_EQ(d.label(320, 240), 2);  // box in the centre
  EXPECT_NEAR(d.depth_m(320, 240), 1.5, 1e-4);
  EXPECT_EQ(d.label(5, 5), 1);  // wall in the corner
  EXPECT_NEAR(d.depth_m(5, 5), 2.5, 1e-4);
  // The box spans 0.3 m at 1.5 m: 580 * 0.3 / 1.5 = 116 px wide.
  int width = 0;
  for (int u = 0; u < 640; ++u) width += d.label(u, 240) == 2;
  EXPECT_NEAR(width, 116, 1);
}

// The band of zeros left of the box on the centre row, in px.
int ShadowBand(const sim::DepthRender& d, int row) {
  int left_edge = -1;
  for (int u = 0; u < d.label.width(); ++u)
    if (d.label(u, row) == 2) {
      left_edge = u;
      break;
    }
  int band = 0;
  for (int u = left_edge - 1; u >= 0 && d.depth_m(u, row) == 0.f; --u) ++band;
  return band;
}

TEST(ProjectorShadow, BandLeftOfTheBoxHasTheDisparityWidth) {
  for (auto [z1, z2] : {std::pair{1.5, 2.5}, std::pair{1.0, 3.0}, std::pair{2.0, 2.6}}) {
    SCOPED_TRACE(z1);
    const auto s = Parse(OneSensorScenario(
        WallAt(z2) + "  - {name: box, class: stationary, shape: {box: {size: [0.3, 0.3, 0.3]}}, pose: {position: [0, " +
        std::to_string(z1 + 0.15) + ", 1]}}\n"));
    const sim::DepthRender d = RenderFirst(s);
    const double expected = 580.0 * 0.075 * (1 / z1 - 1 / z2);
    EXPECT_NEAR(ShadowBand(d, 240), expected, /*px=*/1.0);
    // No shadow to the right: the pixel right of the box returns the wall.
    int right = 639;
    while (d.label(right, 240) != 2) --right;
    EXPECT_NEAR(d.depth_m(right + 1, 240), z2, 1e-4);
  }
}

TEST(ProjectorShadow, CanBeSwitchedOff) {
  const auto s = Parse(OneSensorScenario(
      WallAt(2.5) + "  - {name: box, class: stationary, shape: {box: {size: [0.3, 0.3, 0.3]}}, pose: {position: "
                    "[0, 1.65, 1]}}\n",
      "    params: {shadow: false}\n"));
  const sim::DepthRender d = RenderFirst(s);
  EXPECT_EQ(ShadowBand(d, 240), 0);
}

TEST(RangeLimits, DepthOutsideTheRangeReturnsZero) {
  auto count_valid = [](const sim::DepthRender& d) {
    size_t n = 0;
    for (size_t i = 0; i < d.depth_m.size(); ++i) n += d.depth_m.data()[i] > 0.f;
    return n;
  };
  EXPECT_EQ(count_valid(RenderFirst(Parse(OneSensorScenario(WallAt(4.2))))), 0u);
  EXPECT_EQ(count_valid(RenderFirst(Parse(OneSensorScenario(WallAt(0.6))))), 0u);
  const auto near = RenderFirst(Parse(OneSensorScenario(WallAt(0.6), "    params: {near_mode: true}\n")));
  EXPECT_EQ(count_valid(near), near.depth_m.size());
  const auto limited = RenderFirst(Parse(OneSensorScenario(WallAt(3.0), "    params: {depth_max: 2.5}\n")));
  EXPECT_EQ(count_valid(limited), 0u);
  // Labels still name the surface the ray met.
  EXPECT_EQ(limited.label(320, 240), 1);
}

TEST(MotionModes, InstancesAndGeometryUpdatesRenderTheSameDepth) {
  const auto s = sim::LoadScenario(testing::SourceDir() / "scenarios" / "room_ball.yaml");
  sim::RayScene a(s, sim::MotionMode::kInstances), b(s, sim::MotionMode::kGeometryUpdates);
  sim::DepthRender da, db;
  for (double t : {0.0, 0.3, 0.61, 1.2}) {
    a.SetTime(t);
    b.SetTime(t);
    a.Render(s.sensors[0], &da);
    b.Render(s.sensors[0], &db);
    size_t differ = 0;
    for (size_t i = 0; i < da.depth_m.size(); ++i) {
      differ += da.label.data()[i] != db.label.data()[i];
      differ += std::abs(da.depth_m.data()[i] - db.depth_m.data()[i]) > 1e-4f;
    }
    EXPECT_LT(differ, da.depth_m.size() / 1000) << "t = " << t;  // float rounding at edges only
  }
}

TEST(Determinism, SameDepthWithOneAndTwoThreads) {
  const auto s = sim::LoadScenario(testing::SourceDir() / "scenarios" / "room_ball.yaml");
  sim::DepthRender one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    sim::RayScene scene(s);
    scene.SetTime(0.4);
    scene.Render(s.sensors[0], &one);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    sim::RayScene scene(s);
    scene.SetTime(0.4);
    scene.Render(s.sensors[0], &two);
  }
  EXPECT_EQ(0, std::memcmp(one.depth_m.data(), two.depth_m.data(), one.depth_m.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(one.label.data(), two.label.data(), one.label.size() * sizeof(uint16_t)));
}

}  // namespace
}  // namespace kinsim
