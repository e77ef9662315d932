// Motion in closed form: keyframes interpolate linearly with slerp; a dropped ball's bounce
// apexes follow h_k = e^(2k) h_0 and its impacts the free-fall times.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "sim/motion.h"
#include "sim/simulator.h"
#include "tests/test_util.h"

namespace kinsim {
namespace {

TEST(Keyframes, InterpolatePositionLinearlyAndRotationBySlerp) {
  const sim::Scenario s = testing::Parse(testing::OneSensorScenario(
      "  - name: a\n    class: dynamic\n    shape: {box: {size: [0.1, 0.1, 0.1]}}\n"
      "    motion: {keyframes: [{t: 0, position: [0, 1, 1], rotation: {rpy_deg: [0, 0, 0]}},\n"
      "                         {t: 2, position: [2, 1, 3], rotation: {rpy_deg: [0, 0, 90]}}]}\n"));
  const auto& o = s.objects[0];
  const Eigen::Isometry3d mid = sim::WorldFromObject(o, 0.5);
  EXPECT_TRUE(mid.translation().isApprox(Eigen::Vector3d(0.5, 1, 1.5), 1e-12));
  const Eigen::AngleAxisd aa(mid.linear());
  EXPECT_NEAR(aa.angle(), M_PI / 8, 1e-12);  // a quarter of the way through 90 degrees
  EXPECT_TRUE(aa.axis().isApprox(Eigen::Vector3d::UnitZ(), 1e-9));
  // Clamped before the first and after the last keyframe.
  EXPECT_TRUE(sim::WorldFromObject(o, -1).translation().isApprox(Eigen::Vector3d(0, 1, 1)));
  EXPECT_TRUE(sim::WorldFromObject(o, 5).translation().isApprox(Eigen::Vector3d(2, 1, 3)));
}

TEST(Ballistic, BounceApexesAndImpactTimesMatchClosedForm) {
  sim::Ballistic b;
  b.position = Eigen::Vector3d(0, 0, 1.11);  // centre 1.11 m: lowest point 1.0 m above the floor
  b.velocity = Eigen::Vector3d(0.3, 0, 0);
  b.restitution = 0.7;
  b.gravity = 9.81;
  const double radius = 0.11, h0 = 1.0, g = 9.81, e = 0.7;
  Eigen::Vector3d p, v;
  // First impact at sqrt(2 h0 / g), on the floor.
  const double t1 = std::sqrt(2 * h0 / g);
  sim::BallisticState(b, radius, t1, &p, &v);
  EXPECT_NEAR(p.z(), radius, 1e-9);
  EXPECT_NEAR(p.x(), 0.3 * t1, 1e-12);
  // Apex k at t1 + (2k - 1) u_k / g with u_k = e^k sqrt(2 g h0): height e^(2k) h0.
  double t = t1, u = e * std::sqrt(2 * g * h0);
  for (int k = 1; k <= 4; ++k) {
    sim::BallisticState(b, radius, t + u / g, &p, &v);
    EXPECT_NEAR(p.z() - radius, std::pow(e, 2 * k) * h0, 1e-9) << "bounce " << k;
    EXPECT_NEAR(v.z(), 0, 1e-9);
    t += 2 * u / g;
    u *= e;
  }
  // Never below the floor, at rest eventually.
  for (double s = 0; s < 10; s += 0.01) {
    sim::BallisticState(b, radius, s, &p, &v);
    EXPECT_GE(p.z(), radius - 1e-12);
  }
  sim::BallisticState(b, radius, 100, &p, &v);
  EXPECT_NEAR(p.z(), radius, 1e-12);
}

TEST(Ballistic, ObjectsUseTheirLowestPointForContact) {
  const sim::Scenario s = testing::Parse(testing::OneSensorScenario(
      "  - {name: a, class: dynamic, shape: {box: {size: [0.2, 0.2, 0.4]}}, motion: {ballistic: {position: [0, 2, 1]}}}\n"));
  EXPECT_NEAR(s.objects[0].contact_height, 0.2, 1e-6);
  EXPECT_NEAR(sim::WorldFromObject(s.objects[0], 50).translation().z(), 0.2, 1e-6);
}

// A handheld sensor: keyframed, it walks from 2 m to 1.5 m before a wall; its depth reads the
// distance of each frame and the frame's truth holds where it was.
// A bar swinging from its top (seed 002's waving arm): 30 degrees about x through the pivot at
// 1 Hz from t = 0.5 s to 2.5 s. A quarter period in, its bottom is where the closed form puts
// it and the pivot has not moved; before the episode and after (two whole cycles) it hangs at
// its pose; a translation swings with the same sine; the truth of every frame is the closed
// form. Bad swings are input errors.
TEST(Oscillate, SwingsInClosedFormAboutItsPivot) {
  const sim::Scenario s = testing::Parse(testing::OneSensorScenario(
      "  - name: bar\n    class: dynamic\n    shape: {box: {size: [0.05, 0.05, 0.6]}}\n    pose: {position: [0, 2, 1]}\n"
      "    motion: {oscillate: [{axis: [2, 0, 0], pivot: [0, 0, 0.3], amplitude_deg: 30, frequency_hz: 1, start: 0.5, stop: 2.5}]}\n"
      "  - name: slider\n    class: dynamic\n    shape: {box: {size: [0.1, 0.1, 0.1]}}\n    pose: {position: [1, 3, 1]}\n"
      "    motion: {oscillate: [{axis: [0, 0, 1], amplitude_deg: 0, frequency_hz: 2, phase_deg: 90, translation: [0.1, 0, 0]}]}\n"));
  const sim::ObjectSpec& bar = s.objects[0];
  const Eigen::Isometry3d quarter = sim::WorldFromObject(bar, 0.75);
  const Eigen::AngleAxisd aa(quarter.linear());
  EXPECT_NEAR(aa.angle(), M_PI / 6, 1e-12);
  EXPECT_TRUE(aa.axis().isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  EXPECT_TRUE((quarter * Eigen::Vector3d(0, 0, 0.3)).isApprox(Eigen::Vector3d(0, 2, 1.3), 1e-12));
  EXPECT_TRUE((quarter * Eigen::Vector3d(0, 0, -0.3)).isApprox(Eigen::Vector3d(0, 2 + 0.6 * 0.5, 1.3 - 0.6 * std::cos(M_PI / 6)), 1e-12));
  for (const double t : {0.0, 0.5, 2.5, 4.0}) EXPECT_TRUE(sim::WorldFromObject(bar, t).isApprox(bar.pose, 1e-12)) << t;
  const sim::ObjectSpec& slider = s.objects[1];  // phase 90: at its extreme at t = 0, back at t = 0.25
  EXPECT_TRUE(sim::WorldFromObject(slider, 0).translation().isApprox(Eigen::Vector3d(1.1, 3, 1), 1e-12));
  EXPECT_TRUE(sim::WorldFromObject(slider, 0.25).translation().isApprox(Eigen::Vector3d(0.9, 3, 1), 1e-12));
  sim::Simulator simulator(s, sim::SimOptions{/*render_rgb=*/false});
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> frames;
  for (const int f : {0, 20, 22, 37, 80}) {
    simulator.Render(f, s.seed, &truth, &frames);
    for (size_t o = 0; o < 2; ++o)
      EXPECT_TRUE(truth.world_from_object[o].isApprox(sim::WorldFromObject(s.objects[o], f / 30.0), 1e-12)) << f;
  }
  for (const char* bad : {"{oscillate: [{axis: [0, 0, 0], amplitude_deg: 10, frequency_hz: 1}]}",
                          "{oscillate: [{axis: [1, 0, 0], frequency_hz: 1}]}",
                          "{oscillate: [{axis: [1, 0, 0], amplitude_deg: 10, frequency_hz: 0}]}",
                          "{oscillate: [{axis: [1, 0, 0], amplitude_deg: 10, frequency_hz: 1, start: 2, stop: 1}]}",
                          "{oscillate: []}", "{oscillate: [{axis: [1, 0, 0], amplitude_deg: 10, frequency_hz: 1, speed: 2}]}"}) {
    const std::string yaml = testing::OneSensorScenario(
        "  - name: bar\n    class: dynamic\n    shape: {box: {size: [0.1, 0.1, 0.1]}}\n    motion: " + std::string(bad) + "\n");
    EXPECT_THROW(testing::Parse(yaml), InputError) << bad;
  }
  EXPECT_THROW(testing::Parse(testing::OneSensorScenario(
                   testing::WallAt(2.0), "    motion: {oscillate: [{axis: [1, 0, 0], amplitude_deg: 10, frequency_hz: 1}]}\n")),
               InputError);
}

// Joints: an upper arm swings from the shoulder (its pivot) and a forearm, its child, swings
// from the elbow in the upper arm's frame, so the hand's end is where the two rotations put it
// in closed form; the child moves although its own motion is only its parent's; the depth
// image sees the forearm where the chain puts it. A parent must come first and exist.
TEST(Joints, AChildMovesInItsParentsFrame) {
  const sim::Scenario s = testing::Parse(testing::OneSensorScenario(
      "  - name: upper\n    class: dynamic\n    shape: {box: {size: [0.08, 0.08, 0.3]}}\n    pose: {position: [0, 2, 1.3]}\n"
      "    motion: {oscillate: [{axis: [0, 1, 0], pivot: [0, 0, 0.15], amplitude_deg: 40, frequency_hz: 1}]}\n"
      "  - name: fore\n    class: dynamic\n    parent: upper\n    shape: {box: {size: [0.06, 0.06, 0.3]}}\n    pose: {position: [0, 0, -0.3]}\n"
      "    motion: {oscillate: [{axis: [0, 1, 0], pivot: [0, 0, 0.15], amplitude_deg: 30, frequency_hz: 2}]}\n"
      "  - name: hand\n    class: dynamic\n    parent: fore\n    shape: {sphere: {radius: 0.05}}\n    pose: {position: [0, 0, -0.2]}\n"));
  ASSERT_EQ(s.objects[1].parent, 0);
  ASSERT_EQ(s.objects[2].parent, 1);
  EXPECT_TRUE(s.Moves(2));
  for (const double t : {0.0, 0.125, 0.25, 0.4, 0.9}) {
    const double a = 40 * M_PI / 180 * std::sin(2 * M_PI * t), b = 30 * M_PI / 180 * std::sin(4 * M_PI * t);
    // Shoulder at (0, 2, 1.45); the elbow 0.3 m down the upper arm, the hand 0.35 m down the forearm.
    const Eigen::Vector3d shoulder(0, 2, 1.45);
    const Eigen::Vector3d elbow = shoulder + Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()) * Eigen::Vector3d(0, 0, -0.3);
    const Eigen::Vector3d hand = elbow + Eigen::AngleAxisd(a + b, Eigen::Vector3d::UnitY()) * Eigen::Vector3d(0, 0, -0.35);
    EXPECT_TRUE(sim::WorldFromObject(s, 2, t).translation().isApprox(hand, 1e-12)) << t;
    EXPECT_TRUE((sim::WorldFromObject(s, 1, t) * Eigen::Vector3d(0, 0, 0.15)).isApprox(elbow, 1e-12)) << t;
  }
  sim::Simulator simulator(s, sim::SimOptions{/*render_rgb=*/false});
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> frames;
  for (const int f : {0, 4, 7, 12}) {
    simulator.Render(f, s.seed, &truth, &frames);
    for (int o = 0; o < 3; ++o)
      EXPECT_TRUE(truth.world_from_object[o].isApprox(sim::WorldFromObject(s, o, f / 30.0), 1e-12)) << f << " " << o;
    // The hand's centre pixel sees the hand's front surface.
    const Eigen::Vector3d centre = truth.world_from_object[2].translation();
    const auto& cam = s.sensors[0].params.depth;
    const Eigen::Vector2d px = cam.Project(s.sensors[0].world_from_depth.inverse() * centre);
    const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
    EXPECT_EQ(frames[0].ideal.label(u, v), 3) << f;
    EXPECT_NEAR(frames[0].ideal.depth_m(u, v), (s.sensors[0].world_from_depth.inverse() * centre).z() - 0.05, 0.003) << f;
  }
  const std::string child = "  - {name: b, class: dynamic, parent: PARENT, shape: {sphere: {radius: 0.1}}}\n";
  auto with_parent = [&](const std::string& parent, bool parent_first) {
    std::string c = child;
    c.replace(c.find("PARENT"), 6, parent);
    const std::string a = "  - {name: a, class: dynamic, shape: {sphere: {radius: 0.1}}, pose: {position: [0, 2, 1]}}\n";
    return testing::OneSensorScenario(parent_first ? a + c : c + a);
  };
  EXPECT_NO_THROW(testing::Parse(with_parent("a", true)));
  EXPECT_THROW(testing::Parse(with_parent("a", false)), InputError);
  EXPECT_THROW(testing::Parse(with_parent("nobody", true)), InputError);
  try {
    testing::Parse(with_parent("a", false));
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("objects[0].parent: the parent must come before its child"), std::string::npos) << e.what();
  }
}

TEST(MovingSensor, DepthAndTruthFollowItsKeyframes) {
  const sim::Scenario s = testing::Parse(testing::OneSensorScenario(
      testing::WallAt(2.0), "    motion: {keyframes: [{t: 0, position: [0, 0, 1]}, {t: 1, position: [0, 0.5, 1]}]}\n"));
  sim::Simulator simulator(s);
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> frames;
  for (const auto& [frame, distance] : {std::pair{0, 2.0}, {15, 1.75}, {30, 1.5}, {45, 1.5}}) {
    simulator.Render(frame, s.seed, &truth, &frames);
    ASSERT_EQ(truth.world_from_depth.size(), 1u);
    EXPECT_NEAR(truth.world_from_depth[0].translation().y(), 2.0 - distance, 1e-12) << frame;
    EXPECT_TRUE(truth.world_from_depth[0].linear().isApprox(s.sensors[0].world_from_depth.linear(), 1e-12));
    EXPECT_NEAR(frames[0].ideal.depth_m(320, 240), distance, 1e-4) << frame;
    EXPECT_NEAR(frames[0].noisy.depth_m(320, 240), distance, 1e-4) << frame;  // ideal noise
  }
  // The speckle model renders its IR image itself: from where the sensor is at the frame too.
  sim::Scenario speckle = s;
  speckle.sensors[0].noise = "speckle";
  sim::Simulator speckled(speckle);
  speckled.Render(30, s.seed, &truth, &frames);
  std::vector<float> centre;
  for (int v = 230; v <= 250; ++v)
    for (int u = 310; u <= 330; ++u)
      if (frames[0].noisy.depth_m(u, v) > 0) centre.push_back(frames[0].noisy.depth_m(u, v));
  ASSERT_GT(centre.size(), 200u);
  std::nth_element(centre.begin(), centre.begin() + centre.size() / 2, centre.end());
  EXPECT_NEAR(centre[centre.size() / 2], 1.5, 0.03);
}

}  // namespace
}  // namespace kinsim
