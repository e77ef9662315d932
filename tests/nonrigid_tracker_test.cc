// Seed 001's tracker (task nonrigid) on rendered people: known motions recovered within bounds.
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "algorithms/nonrigid/tracker.h"
#include "algorithms/registry.h"
#include "apps/truth/symmetry.h"
#include "apps/truth/truth.h"
#include "sim/scenario.h"
#include "sim/simulator.h"
#include "tests/rig_util.h"
#include "tests/test_util.h"

namespace kinsim {
namespace {

using testing::Person;
using testing::RigOf;

const algorithms::Registry& NonrigidRegistry() {
  static const algorithms::Registry r = [] {
    algorithms::Registry registry;
    algorithms::RegisterNonrigid(registry);
    return registry;
  }();
  return r;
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
      tracker->Start({body}, {});
    }
    tracker->Track(RigOf(s, out, truth));
    double sum = 0;
    for (size_t i = 0; i < surface.size(); ++i) sum += (tracker->Vertices(0)[i] - at[surface[i]].cast<double>()).norm();
    errors.push_back(sum / surface.size());
  }
  if (last) *last = tracker->Vertices(0);
  return errors;
}

// A person in the open pose stepping sideways 3 cm a frame (0.9 m/s) for 8 frames: the graph
// follows a motion as large as the observation's 3 cm band (the constant-velocity start), its
// surface vertices within 8 mm on average each frame (measured: nonrigid.unified 2.3 to 7.4 mm,
// the point-to-plane baseline 1.6 to 4.4 mm).
TEST(NonrigidTracker, FollowsAPersonSteppingSideways) {
  const sim::Scenario s = Person("[{t: 0, pose: open}]",
                                 "    motion: {keyframes: [{t: 0, position: [0, -0.12, 0]}, {t: 1, position: [0, 0.78, 0]}]}\n");
  for (const char* variant : {"nonrigid.unified", "nonrigid.point_to_plane"}) {
    const std::vector<double> e = Track(s, variant, 8);
    for (size_t f = 0; f < e.size(); ++f) EXPECT_LT(e[f], 0.008) << variant << " frame " << f;
  }
}

// Arms swung down from the open pose in 0.3 s (the hands at 3.6 m/s, 12 cm a frame) that then
// stop: each node keeps its last motion only where that fits the observation better than
// staying, so the arms are not thrown past their surface (the mean vertex error stays under
// 2 cm: 1.25 cm measured after the stop; carrying every node's motion on, it climbs to 6.7 cm
// within five frames).
TEST(NonrigidTracker, FollowsLimbsThatStop) {
  const sim::Scenario s = Person("[{t: 0, pose: open}, {t: 0.05, pose: open}, {t: 0.35, pose: stand}]", "");
  const std::vector<double> e = Track(s, "nonrigid.unified", 16);
  for (size_t f = 0; f < e.size(); ++f) EXPECT_LT(e[f], 0.02) << "frame " << f;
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

// A chair sliding 1.5 cm and turning 1.5 degrees a frame beside a person standing still: its
// rigid motion is followed within 3 mm (at the chair's centre) and 0.5 degrees each frame, and
// the person is not dragged along (its vertices within 5 mm). Measured: 0.4 mm, 0.16 degrees
// (frame 1, falling to 0.07), 4.1 mm.
TEST(NonrigidTracker, FollowsASemiStaticModel) {
  const sim::Scenario s =
      Person("[{t: 0, pose: open}]", "    pose: {position: [0, 0.45, 0], rotation: {rpy_deg: [0, 0, -90]}}\n",
             "  - name: chair\n    class: dynamic\n    shape: {mesh: {file: meshes/chair.obj}}\n"
             "    motion: {keyframes: [{t: 0, position: [-0.2, -0.3, 0]}, {t: 1, position: [0.25, -0.3, 0], rotation: {rpy_deg: [0, 0, 45]}}]}\n");
  sim::Simulator simulator(s, sim::SimOptions{/*render_rgb=*/false});
  auto tracker = NonrigidRegistry().MakeAs<algorithms::NonrigidTracker>("nonrigid.unified");
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> out;
  const std::vector<int> surface = harness::TopologyOf(*s.objects[1].mesh).surface;
  std::vector<Eigen::Vector3f> normals;
  const std::vector<Eigen::Vector3f> samples = harness::SurfaceSamples(s.objects[2], 0.02f, &normals);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3f> at, at_normals;
  Eigen::Isometry3d start;
  for (int f = 0; f < 8; ++f) {
    simulator.Render(f, 3, &truth, &out);
    harness::PosedVertices(truth, 1, &at, &at_normals);
    if (f == 0) {
      algorithms::BodyReference body;
      for (const int i : surface) body.vertices.push_back(at[i].cast<double>()), body.normals.push_back(at_normals[i].cast<double>());
      algorithms::RigidReference chair;
      start = truth.world_from_object[2];
      for (size_t i = 0; i < samples.size(); ++i) {
        chair.points.push_back(start * samples[i].cast<double>()), chair.normals.push_back(start.linear() * normals[i].cast<double>());
        centre += chair.points.back() / static_cast<double>(samples.size());
      }
      tracker->Start({body}, {chair});
    }
    tracker->Track(RigOf(s, out, truth));
    const Eigen::Isometry3d motion = truth.world_from_object[2] * start.inverse();
    const algorithms::RigidMotion& est = tracker->Motion(0);
    EXPECT_LT((est.rotation * centre + est.translation - motion * centre).norm(), 0.003) << "frame " << f;
    EXPECT_LT(est.rotation.angularDistance(Eigen::Quaterniond(motion.linear())) * 180 / M_PI, 0.5) << "frame " << f;
    double sum = 0;
    for (size_t i = 0; i < surface.size(); ++i) sum += (tracker->Vertices(0)[i] - at[surface[i]].cast<double>()).norm();
    EXPECT_LT(sum / surface.size(), 0.005) << "frame " << f;
  }
}

// A person standing still whose left hand starts 2 cm deep inside a semi-static model that no
// sensor sees (a box given to the tracker only, so nothing moves it): in three frames
// nonrigid.unified pushes a third of the hand's vertices inside out onto the box's faces
// (37 -> 25 measured: E_insct acts on those that face into the box, Eq. 6's condition, against
// the data term that holds the hand where it is seen); nonrigid.separate, which tracks each
// alone, leaves all 37 inside.
TEST(NonrigidTracker, APersonIsPushedOutOfAModelOnlyWhenTrackedJointly) {
  const sim::Scenario s = Person("[{t: 0, pose: open}]", "    pose: {rotation: {rpy_deg: [0, 0, -90]}}\n");
  sim::Simulator simulator(s, sim::SimOptions{/*render_rgb=*/false});
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> out;
  simulator.Render(0, 3, &truth, &out);
  std::vector<Eigen::Vector3f> at, at_normals;
  harness::PosedVertices(truth, 1, &at, &at_normals);
  const std::vector<int> surface = harness::TopologyOf(*s.objects[1].mesh).surface;
  algorithms::BodyReference body;
  for (const int i : surface) body.vertices.push_back(at[i].cast<double>()), body.normals.push_back(at_normals[i].cast<double>());
  // The hand: the surface vertex farthest along -x (the person faces -y, arms spread along x).
  Eigen::Vector3d hand = body.vertices[0];
  for (const Eigen::Vector3d& v : body.vertices)
    if (v.x() < hand.x()) hand = v;
  // A 20 cm box whose +x face lies 2 cm inside the hand's tip, sampled 1 cm apart.
  const Eigen::Vector3d lo = hand + Eigen::Vector3d(-0.18, -0.10, -0.10), hi = hand + Eigen::Vector3d(0.02, 0.10, 0.10);
  algorithms::RigidReference box;
  for (int axis = 0; axis < 3; ++axis)
    for (const double side : {0.0, 1.0})
      for (double a = 0; a <= 1.0001; a += 0.05)
        for (double b = 0; b <= 1.0001; b += 0.05) {
          Eigen::Vector3d p, n = Eigen::Vector3d::Zero();
          const int i = (axis + 1) % 3, j = (axis + 2) % 3;
          p[axis] = side ? hi[axis] : lo[axis];
          p[i] = lo[i] + a * (hi[i] - lo[i]), p[j] = lo[j] + b * (hi[j] - lo[j]);
          n[axis] = side ? 1 : -1;
          box.points.push_back(p), box.normals.push_back(n);
        }
  const auto inside = [&](const std::vector<Eigen::Vector3d>& vertices) {
    int n = 0;
    for (const Eigen::Vector3d& v : vertices) n += (v.array() > lo.array() + 0.005).all() && (v.array() < hi.array() - 0.005).all();
    return n;
  };
  ASSERT_GT(inside(body.vertices), 10);
  std::map<std::string, int> left;
  for (const char* variant : {"nonrigid.unified", "nonrigid.separate"}) {
    auto tracker = NonrigidRegistry().MakeAs<algorithms::NonrigidTracker>(variant);
    tracker->Start({body}, {box});
    for (int f = 0; f < 3; ++f) tracker->Track(RigOf(s, out, truth));
    left[variant] = inside(tracker->Vertices(0));
  }
  EXPECT_LT(left["nonrigid.unified"], 0.8 * left["nonrigid.separate"]);
  EXPECT_GT(left["nonrigid.separate"], 10);
}

/// A closed cylinder (radius r, from z0 to z1, `around` vertices a ring, rings `step` apart) as
/// an ascii PLY with vertex normals and colours: its side in eight sectors, red and blue in
/// turn, its caps grey.
std::string StripedCylinderPly(double r, double z0, double z1, int around, double step) {
  const int rings = static_cast<int>(std::ceil((z1 - z0) / step)) + 1;
  std::string v, f;
  int nv = 0, nf = 0;
  const auto vertex = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& n, const char* rgb) {
    char line[160];
    std::snprintf(line, sizeof line, "%.6f %.6f %.6f %.6f %.6f %.6f %s\n", p.x(), p.y(), p.z(), n.x(), n.y(), n.z(), rgb);
    v += line;
    return nv++;
  };
  const auto face = [&](int a, int b, int c) { f += "3 " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(c) + "\n", ++nf; };
  for (int k = 0; k < rings; ++k)
    for (int j = 0; j < around; ++j) {
      const double a = 2 * M_PI * j / around, z = z0 + (z1 - z0) * k / (rings - 1);
      vertex({r * std::cos(a), r * std::sin(a), z}, {std::cos(a), std::sin(a), 0}, (8 * j / around) % 2 ? "50 75 205" : "205 50 50");
    }
  for (int k = 0; k + 1 < rings; ++k)
    for (int j = 0; j < around; ++j) {
      const int a = k * around + j, b = k * around + (j + 1) % around;
      face(a, b, b + around), face(a, b + around, a + around);
    }
  for (const int cap : {0, 1}) {  // a fan of its own vertices, facing out
    const double z = cap ? z1 : z0, nz = cap ? 1 : -1;
    const int first = nv;
    for (int j = 0; j < around; ++j) {
      const double a = 2 * M_PI * j / around;
      vertex({r * std::cos(a), r * std::sin(a), z}, {0, 0, nz}, "128 128 128");
    }
    const int centre = vertex({0, 0, z}, {0, 0, nz}, "128 128 128");
    for (int j = 0; j < around; ++j) {
      const int a = first + j, b = first + (j + 1) % around;
      cap ? face(centre, a, b) : face(centre, b, a);
    }
  }
  return "ply\nformat ascii 1.0\nelement vertex " + std::to_string(nv) +
         "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
         "property uchar red\nproperty uchar green\nproperty uchar blue\nelement face " + std::to_string(nf) +
         "\nproperty list uchar int vertex_indices\nend_header\n" + v + f;
}

// A striped cylinder turning about its own axis, 3 degrees a frame: its depth does not change,
// so depth alone (nonrigid.unified.no_color) leaves the surface where it was, while E_clr
// follows the stripes' edges in the colour images. After 12 frames (36 degrees, 9.4 cm of arc
// on the side) the mean vertex error stays under 1.5 cm with E_clr and exceeds 4 cm without
// (measured: 9.2 mm and 92.8 mm at the chosen w_clr = 30; 3.2 mm at w_clr = 1).
TEST(NonrigidTracker, TheColourTermFollowsATurnDepthCannotSee) {
  const testing::TempDir dir;
  testing::WriteText(dir / "cylinder.ply", StripedCylinderPly(0.15, 0.3, 1.5, 48, 0.03));
  const sim::Scenario s = testing::Parse(
      "name: t\nfps: 30\nsensors:\n"
      "  - {name: k0, noise: ideal, pose: {position: [1.6, -1.6, 2.0], look_at: [0, 0, 0.9]}}\n"
      "  - {name: k1, noise: ideal, pose: {position: [-1.6, -1.6, 2.0], look_at: [0, 0, 0.9]}}\n"
      "  - {name: k2, noise: ideal, pose: {position: [1.6, 1.6, 1.2], look_at: [0, 0, 0.9]}}\n"
      "  - {name: k3, noise: ideal, pose: {position: [-1.6, 1.6, 1.2], look_at: [0, 0, 0.9]}}\n"
      "objects:\n  - {name: floor, class: background, shape: {plane: {size: [4, 4]}}, pose: {position: [0, 0, 0]}}\n"
      "  - name: cylinder\n    class: dynamic\n    shape: {mesh: {file: cylinder.ply}}\n"
      "    motion: {keyframes: [{t: 0, position: [0, 0, 0]}, {t: 1, position: [0, 0, 0], rotation: {rpy_deg: [0, 0, 90]}}]}\n",
      dir.path());
  const std::vector<Eigen::Vector3f>& positions = s.objects[1].mesh->parts[0].positions;
  const std::vector<Eigen::Vector3f>& normals = s.objects[1].mesh->parts[0].normals;
  std::map<std::string, double> last;
  for (const char* variant : {"nonrigid.unified", "nonrigid.unified.no_color"}) {
    sim::Simulator simulator(s);
    auto tracker = NonrigidRegistry().MakeAs<algorithms::NonrigidTracker>(variant);
    sim::FrameTruth truth;
    std::vector<sim::SensorFrame> out;
    for (int f = 0; f <= 12; ++f) {
      simulator.Render(f, 3, &truth, &out);
      const Eigen::Isometry3d world = truth.world_from_object[1];
      if (f == 0) {
        algorithms::BodyReference body;
        for (size_t i = 0; i < positions.size(); ++i)
          body.vertices.push_back(world * positions[i].cast<double>()), body.normals.push_back(world.linear() * normals[i].cast<double>());
        tracker->Start({body}, {});
      }
      tracker->Track(RigOf(s, out, truth));
      double sum = 0;
      for (size_t i = 0; i < positions.size(); ++i) sum += (tracker->Vertices(0)[i] - world * positions[i].cast<double>()).norm();
      last[variant] = sum / positions.size();
    }
    std::printf("%s: mean vertex error after 36 degrees %.1f mm\n", variant, 1000 * last[variant]);
  }
  EXPECT_LT(last["nonrigid.unified"], 0.015);
  EXPECT_GT(last["nonrigid.unified.no_color"], 0.04);
}

// Bad references are refused with the body named.
TEST(NonrigidTracker, RefusesABodyWithoutNormals) {
  std::unique_ptr<algorithms::NonrigidTracker> tracker = NonrigidRegistry().MakeAs<algorithms::NonrigidTracker>("nonrigid.unified");
  algorithms::BodyReference body;
  body.vertices = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()};
  EXPECT_THROW(tracker->Start({body}, {}), InputError);
  algorithms::RigidReference model;
  model.points = {Eigen::Vector3d::Zero()};
  EXPECT_THROW(tracker->Start({}, {model}), InputError);
}

}  // namespace
}  // namespace kinsim
