// Seed 001's tracker (task nonrigid) on rendered people: known motions recovered within bounds.
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "algorithms/nonrigid/tracker.h"
#include "algorithms/registry.h"
#include "apps/truth/truth.h"
#include "sim/scenario.h"
#include "sim/simulator.h"

namespace kinsim {
namespace {

const algorithms::Registry& NonrigidRegistry() {
  static const algorithms::Registry r = [] {
    algorithms::Registry registry;
    algorithms::RegisterNonrigid(registry);
    return registry;
  }();
  return r;
}

/// Four ideal Kinects about the origin and a person doing `keys` while moving by `motion`.
sim::Scenario Person(const std::string& keys, const std::string& motion) {
  std::string yaml = "name: t\nfps: 30\nsensors:\n";
  const char* at[] = {"[1.6, -1.6, 2.2]", "[-1.6, -1.6, 2.2]", "[1.6, 1.6, 1.2]", "[-1.6, 1.6, 1.2]"};
  for (int k = 0; k < 4; ++k)
    yaml += "  - {name: k" + std::to_string(k) + ", noise: ideal, pose: {position: " + at[k] + ", look_at: [0, 0, 1]}}\n";
  yaml += "objects:\n  - {name: floor, class: background, shape: {plane: {size: [4, 4]}}, pose: {position: [0, 0, 0]}}\n"
          "  - name: person\n    class: human\n    shape: {human: {height: 1.75, keyframes: " + keys + "}}\n" + motion;
  return sim::ParseScenario(yaml, "t.yaml");
}

/// Tracks the scenario's person (object 1) over `frames` with `variant`, started on its true
/// surface vertices; the mean vertex error of each frame (m).
std::vector<double> Track(const sim::Scenario& s, const std::string& variant, int frames, const algorithms::Params& params = {},
                          std::vector<Eigen::Vector3d>* last = nullptr) {
  sim::Simulator simulator(s, sim::SimOptions{/*render_rgb=*/false});
  std::unique_ptr<algorithms::NonrigidTracker> tracker = NonrigidRegistry().MakeAs<algorithms::NonrigidTracker>(variant, params);
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> out;
  std::vector<double> errors;
  const std::vector<int> surface = harness::TopologyOf(*s.objects[1].mesh).surface;
  std::vector<Eigen::Vector3f> at, normals;
  for (int f = 0; f < frames; ++f) {
    simulator.Render(f, 3, &truth, &out);
    harness::PosedVertices(truth, 1, &at, &normals);
    if (f == 0) {
      algorithms::BodyReference body;
      for (const int i : surface) body.vertices.push_back(at[i].cast<double>()), body.normals.push_back(normals[i].cast<double>());
      tracker->Start({body});
    }
    algorithms::RigFrame rig;
    for (size_t k = 0; k < s.sensors.size(); ++k) {
      algorithms::RgbdFrame frame;
      frame.depth_m = out[k].noisy.depth_m;
      frame.depth_camera = s.sensors[k].params.depth;
      frame.world_from_depth = truth.world_from_depth[k];
      rig.sensors.push_back(std::move(frame));
    }
    tracker->Track(rig);
    double sum = 0;
    for (size_t i = 0; i < surface.size(); ++i) sum += (tracker->Vertices(0)[i] - at[surface[i]].cast<double>()).norm();
    errors.push_back(sum / surface.size());
  }
  if (last) *last = tracker->Vertices(0);
  return errors;
}

// A person in the open pose stepping sideways 3 cm a frame (0.9 m/s) for 8 frames: the graph
// follows a motion as large as the observation's 3 cm band (the constant-velocity start), its
// surface vertices within 8 mm on average each frame (1.9 mm at frame 0 to 4.4 mm at frame 7,
// measured).
TEST(NonrigidTracker, FollowsAPersonSteppingSideways) {
  const sim::Scenario s = Person("[{t: 0, pose: open}]",
                                 "    motion: {keyframes: [{t: 0, position: [0, -0.12, 0]}, {t: 1, position: [0, 0.78, 0]}]}\n");
  const std::vector<double> e = Track(s, "nonrigid.unified", 8);
  for (size_t f = 0; f < e.size(); ++f) EXPECT_LT(e[f], 0.008) << "frame " << f;
}

// The same vertices to the bit whatever the thread count (the observation is fused on TBB's
// threads; the fit runs on one).
TEST(NonrigidTracker, TheSameWhateverTheThreadCount) {
  const sim::Scenario s = Person("[{t: 0, pose: open}, {t: 0.5, pose: fold_arms}]", "");
  std::vector<Eigen::Vector3d> one, two;
  {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    Track(s, "nonrigid.unified", 3, {}, &one);
  }
  {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    Track(s, "nonrigid.unified", 3, {}, &two);
  }
  ASSERT_EQ(one.size(), two.size());
  for (size_t i = 0; i < one.size(); ++i) ASSERT_EQ(one[i], two[i]) << "vertex " << i;
}

// Bad references are refused with the body named.
TEST(NonrigidTracker, RefusesABodyWithoutNormals) {
  std::unique_ptr<algorithms::NonrigidTracker> tracker = NonrigidRegistry().MakeAs<algorithms::NonrigidTracker>("nonrigid.unified");
  algorithms::BodyReference body;
  body.vertices = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()};
  EXPECT_THROW(tracker->Start({body}), InputError);
}

}  // namespace
}  // namespace kinsim
