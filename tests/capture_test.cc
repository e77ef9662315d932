// Seed 001's capture system (task capture): the segmentation's rule, the backward graph and its
// warp against known answers, point fusion, and the whole system on a rendered rig.
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "algorithms/capture/capture.h"
#include "algorithms/fusion/tsdf.h"
#include "algorithms/nonrigid/deformation_graph.h"
#include "apps/eval/people.h"
#include "apps/truth/symmetry.h"
#include "apps/truth/truth.h"
#include "core/check.h"
#include "tests/rig_util.h"

namespace kinsim {
namespace {

using namespace algorithms;

const Registry& CaptureRegistry() {
  static const Registry r = [] {
    Registry registry;
    RegisterCapture(registry);
    return registry;
  }();
  return r;
}

/// A square of `half` m about the origin at height z, points 1 cm apart, facing `up` or down.
void Square(float half, float z, bool up, std::vector<Eigen::Vector3f>* points, std::vector<Eigen::Vector3f>* normals) {
  const int n = static_cast<int>(std::lround(half / 0.01f));
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j) points->emplace_back(0.01f * i, 0.01f * j, z), normals->emplace_back(0.f, 0.f, up ? 1.f : -1.f);
}

const Eigen::Vector3f kNoChroma = Eigen::Vector3f::Constant(-1.f);

// A pixel 4.9 cm above a tracked surface is a candidate of it, one 5.1 cm above is not (the
// paper's delta); a far pixel's radius grows with its depth noise (3 sigma at 4 m: 7.7 cm).
TEST(Capture, TheSegmentationSplitsAtDelta) {
  std::vector<Eigen::Vector3f> points, normals;
  Square(0.2f, 0, true, &points, &normals);
  SegmentOptions o;
  SurfaceMatcher m;
  m.Build(points, normals, std::vector<uint16_t>(points.size(), kFirstTracked), o);
  const std::vector<Eigen::Vector3f> chroma(points.size(), kNoChroma);
  const float r = CandidateRadius(o, 2.0f);
  EXPECT_FLOAT_EQ(r, 0.05f);
  const int near = m.Match({0, 0, 0.049f}, r, Eigen::Vector3f::UnitZ(), kNoChroma, chroma);
  ASSERT_GE(near, 0);
  EXPECT_EQ(m.label(near), kFirstTracked);
  EXPECT_EQ(points[near], Eigen::Vector3f::Zero());
  EXPECT_EQ(m.Match({0, 0, 0.051f}, r, Eigen::Vector3f::UnitZ(), kNoChroma, chroma), -1);
  EXPECT_NEAR(CandidateRadius(o, 4.0f), 3 * (0.0012 + 0.0019 * 3.6 * 3.6), 1e-6);
  EXPECT_GE(m.Match({0, 0, 0.07f}, CandidateRadius(o, 4.0f), Eigen::Vector3f::UnitZ(), kNoChroma, chroma), 0);
}

// The two sides of a 3 cm slab: a pixel 1.6 cm above the lower one (1.4 cm below the upper)
// goes with the side its normal agrees with, and without a normal with the nearer; where the
// geometry is the same, the chromaticity decides (a difference of 0.03 a channel against 0.4).
TEST(Capture, AMatchAgreesInNormalAndColour) {
  std::vector<Eigen::Vector3f> points, normals;
  Square(0.1f, 0, true, &points, &normals);
  const size_t lower = points.size();
  Square(0.1f, 0.03f, false, &points, &normals);
  std::vector<uint16_t> labels(points.size(), kFirstTracked);
  for (size_t i = lower; i < points.size(); ++i) labels[i] = kFirstTracked + 1;
  SurfaceMatcher m;
  m.Build(points, normals, labels, SegmentOptions{});
  std::vector<Eigen::Vector3f> chroma(points.size(), kNoChroma);
  const Eigen::Vector3f p(0, 0, 0.016f);
  EXPECT_EQ(m.label(m.Match(p, 0.05f, Eigen::Vector3f::UnitZ(), kNoChroma, chroma)), kFirstTracked);
  EXPECT_EQ(m.label(m.Match(p, 0.05f, -Eigen::Vector3f::UnitZ(), kNoChroma, chroma)), kFirstTracked + 1);
  EXPECT_EQ(m.label(m.Match(p, 0.05f, Eigen::Vector3f::Zero(), kNoChroma, chroma)), kFirstTracked + 1);
  // The same points twice, red and green.
  std::vector<Eigen::Vector3f> twice, twice_normals;
  Square(0.1f, 0, true, &twice, &twice_normals);
  const size_t half = twice.size();
  Square(0.1f, 0, true, &twice, &twice_normals);
  std::vector<uint16_t> colour_labels(twice.size(), kFirstTracked);
  std::vector<Eigen::Vector3f> colour_chroma(twice.size(), Eigen::Vector3f(0.6f, 0.2f, 0.2f));
  for (size_t i = half; i < twice.size(); ++i) colour_labels[i] = kFirstTracked + 1, colour_chroma[i] = {0.2f, 0.6f, 0.2f};
  m.Build(twice, twice_normals, colour_labels, SegmentOptions{});
  const Eigen::Vector3f q(0, 0, 0.01f);
  EXPECT_EQ(m.label(m.Match(q, 0.05f, Eigen::Vector3f::UnitZ(), {0.22f, 0.58f, 0.2f}, colour_chroma)), kFirstTracked + 1);
  EXPECT_EQ(m.label(m.Match(q, 0.05f, Eigen::Vector3f::UnitZ(), {0.58f, 0.22f, 0.2f}, colour_chroma)), kFirstTracked);
}

/// A half cylinder of radius 0.3 m about the z axis, 0.6 m tall, vertices 2 cm apart, with its
/// outward normals, and its graph (nodes 8 cm apart).
struct HalfCylinder {
  std::vector<Eigen::Vector3d> vertices, normals;
  DeformationGraph graph;
  HalfCylinder() {
    for (double z = 0; z <= 0.6; z += 0.02)
      for (double a = 0; a <= M_PI + 1e-9; a += 0.02 / 0.3)
        vertices.emplace_back(0.3 * std::cos(a), 0.3 * std::sin(a), z), normals.emplace_back(std::cos(a), std::sin(a), 0);
    GraphOptions g;
    g.node_spacing_m = 0.08;
    graph = BuildDeformationGraph(vertices, g);
  }
};

// Nodes moved 20 cm up, observed only where x < 0 (3 cm above where the graph puts it): a node
// is kept exactly when some observed point lies within delta of where it moved (each kept one
// then sits on its nearest), and the kept ones keep the forward edges between them.
TEST(Capture, BackwardNodesFartherThanDeltaAreDropped) {
  const HalfCylinder cylinder;
  const std::vector<Eigen::Vector3d>& vertices = cylinder.vertices;
  const DeformationGraph& graph = cylinder.graph;
  std::vector<NodeTransform> x(graph.nodes.size());
  for (NodeTransform& t : x) t.t = {0, 0, 0.2};
  std::vector<Eigen::Vector3f> observed;
  for (const Eigen::Vector3d& v : vertices)
    if (v.x() < 0) observed.push_back((v + Eigen::Vector3d(0, 0, 0.23)).cast<float>());
  BucketGrid grid;
  grid.Build(observed, 0.05f);
  const BackwardGraph back = BuildBackwardGraph(graph, x, grid, 0.05);
  std::vector<int> kept(graph.nodes.size(), -1);
  for (size_t b = 0; b < back.forward.size(); ++b) kept[back.forward[b]] = static_cast<int>(b);
  int dropped = 0;
  for (size_t j = 0; j < graph.nodes.size(); ++j) {
    const Eigen::Vector3f moved = (graph.nodes[j] + x[j].t).cast<float>();
    float nearest = 1e9f;
    for (const Eigen::Vector3f& p : observed) nearest = std::min(nearest, (p - moved).norm());
    EXPECT_EQ(kept[j] >= 0, nearest <= 0.05f) << "node " << j << " " << nearest;
    if (kept[j] < 0) {
      ++dropped;
      continue;
    }
    EXPECT_NEAR((back.positions[kept[j]] - moved).norm(), nearest, 1e-6);
    std::vector<int> want;
    for (const int k : graph.neighbours[j])
      if (kept[k] >= 0) want.push_back(kept[k]);
    EXPECT_EQ(back.neighbours[kept[j]], want) << "node " << j;
  }
  EXPECT_GT(dropped, 0);
  EXPECT_GT(back.forward.size(), 0u);
}

// A rigid motion (a 20 degree turn and a shift) given to every node: the forward surface warped
// back lands on the reference within 0.1 mm, by either way of choosing its nodes, normals too.
TEST(Capture, TheBackwardWarpInvertsTheForwardGraph) {
  const HalfCylinder cylinder;
  const std::vector<Eigen::Vector3d>& vertices = cylinder.vertices;
  const std::vector<Eigen::Vector3d>& vertex_normals = cylinder.normals;
  const DeformationGraph& graph = cylinder.graph;
  const Eigen::Matrix3d r = Eigen::AngleAxisd(20 * M_PI / 180, Eigen::Vector3d(0.2, 0.1, 1).normalized()).toRotationMatrix();
  const Eigen::Vector3d shift(0.1, -0.05, 0.2);
  std::vector<NodeTransform> x(graph.nodes.size());
  for (size_t j = 0; j < x.size(); ++j) x[j].a = r, x[j].t = r * graph.nodes[j] + shift - graph.nodes[j];
  std::vector<Eigen::Vector3f> moved, moved_normals;
  for (size_t i = 0; i < vertices.size(); ++i) {
    moved.push_back(Deform(graph, x, static_cast<int>(i), vertices[i]).cast<float>());
    moved_normals.push_back(DeformNormal(graph, x, static_cast<int>(i), vertex_normals[i]).cast<float>());
  }
  BucketGrid grid;
  grid.Build(moved, 0.05f);
  const BackwardWarp warp(graph, x, BuildBackwardGraph(graph, x, grid, 0.05), 0.15);
  EXPECT_EQ(warp.graph().forward.size(), graph.nodes.size());
  for (size_t i = 0; i < vertices.size(); ++i) {
    Eigen::Vector3f p, n;
    ASSERT_TRUE(warp.Warp(moved[i], moved_normals[i], &p, &n));
    EXPECT_LT((p.cast<double>() - vertices[i]).norm(), 1e-4) << "vertex " << i;
    EXPECT_LT((n.cast<double>() - vertex_normals[i]).norm(), 1e-4) << "vertex " << i;
    ASSERT_TRUE(warp.WarpAs(static_cast<int>(i), moved[i], moved_normals[i], &p, &n));
    EXPECT_LT((p.cast<double>() - vertices[i]).norm(), 1e-4) << "vertex " << i;
  }
  // Nowhere near a node: no warp.
  Eigen::Vector3f p, n;
  EXPECT_FALSE(warp.Warp({5, 5, 5}, {0, 0, 1}, &p, &n));
}

// Points on a plane at z = 1 m fused as splats give a surface on that plane (within 1 mm),
// with their colour; mismatched sizes are refused.
TEST(TsdfVolume, IntegratePointsPutsTheSurfaceOnThePoints) {
  TsdfOptions o;
  o.voxel_m = 0.01, o.truncation_m = 0.02;
  TsdfVolume volume(o);
  std::vector<Eigen::Vector3f> points, normals, colors;
  for (float x = -0.2f; x <= 0.2f; x += 0.005f)
    for (float y = -0.2f; y <= 0.2f; y += 0.005f)
      points.emplace_back(x, y, 1.003f), normals.emplace_back(0, 0, 1), colors.emplace_back(0.8f, 0.4f, 0.1f);
  volume.IntegratePoints(points, normals, colors, 0.015);
  const ColoredMesh mesh = volume.ExtractMesh();
  ASSERT_GT(mesh.vertices.size(), 1000u);
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    ASSERT_NEAR(mesh.vertices[i].z(), 1.003f, 1e-3f) << i;
    ASSERT_LT((mesh.colors[i] - Eigen::Vector3f(0.8f, 0.4f, 0.1f)).norm(), 1e-3f) << i;
  }
  normals.pop_back();
  EXPECT_THROW(volume.IntegratePoints(points, normals, colors, 0.015), InputError);
  normals.emplace_back(0, 0, 1);
  EXPECT_THROW(volume.IntegratePoints(points, normals, colors, 0), InputError);
}

/// The capture of `frames` frames of a person in the open pose at y = 0.45 with a visitor it is
/// not started on, standing beside it at y = -0.6: per frame the person's segmentation IoU over
/// every sensor, the visitor's against the label showing most of them (a new object's or, once
/// referenced, its body's), whether anything else is labelled a new object or a new body, and
/// the bodies; the labels of the last frame and the model's vertices.
struct CaptureRun {
  std::vector<double> iou, visitor_iou;
  std::vector<bool> no_false_object;
  std::vector<int> bodies;
  std::vector<uint16_t> labels;
  std::vector<Eigen::Vector3f> model;
  double model_on_surface = 0;  // the share of the model's vertices within 1 cm of the true surface
};

CaptureRun Capture(int frames, const Params& params = {{"reference_frames", 3.0}}) {
  const sim::Scenario s = testing::Person(
      "[{t: 0, pose: open}]", "    pose: {position: [0, 0.45, 0], rotation: {rpy_deg: [0, 0, -90]}}\n",
      "  - name: visitor\n    class: human\n    shape: {human: {height: 1.7, keyframes: [{t: 0, pose: stand}]}}\n"
      "    pose: {position: [0, -0.6, 0], rotation: {rpy_deg: [0, 0, 90]}}\n    material: {color: [0.2, 0.3, 0.6]}\n");
  sim::Simulator simulator(s, sim::SimOptions{/*render_rgb=*/true});
  auto capture = CaptureRegistry().MakeAs<algorithms::Capture>("capture.dou_fuchs", params);
  const harness::BodyTopology topology = harness::TopologyOf(*s.objects[1].mesh);
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> out;
  std::vector<Eigen::Vector3f> at, normals;
  CaptureRun run;
  for (int f = 0; f < frames; ++f) {
    simulator.Render(f, 5, &truth, &out);
    if (f == 0) {
      harness::PosedVertices(truth, 1, &at, &normals);
      capture->Start({harness::BodyReferenceOf(at, normals, topology)}, {},
                     harness::SurfaceReferenceOf(s.objects[0], truth.world_from_object[0], 0.02f));
    }
    capture->Frame(testing::RigOf(s, out, truth));
    int64_t inter = 0, uni = 0, visitor = 0;
    std::map<uint16_t, std::map<int, int>> shown;  // per label after the person's, its pixels' true labels
    run.labels.clear();
    for (size_t k = 0; k < s.sensors.size(); ++k) {
      const Image<uint16_t>& labels = capture->Labels(static_cast<int>(k));
      for (int v = 0; v < labels.height(); ++v)
        for (int u = 0; u < labels.width(); ++u) {
          if (!(out[k].noisy.depth_m(u, v) > 0)) continue;
          const bool want = out[k].ideal.label(u, v) == 2, got = labels(u, v) == kFirstTracked;
          inter += want && got, uni += want || got, visitor += out[k].ideal.label(u, v) == 3;
          if (labels(u, v) > kFirstTracked) ++shown[labels(u, v)][out[k].ideal.label(u, v)];
          if (k == 0) run.labels.push_back(labels(u, v));
        }
    }
    run.iou.push_back(static_cast<double>(inter) / uni);
    double best = 0;
    bool other = false;
    for (const auto& [label, counts] : shown) {
      int total = 0;
      for (const auto& [l, c] : counts) total += c;
      const int of_visitor = counts.count(3) ? counts.at(3) : 0;
      best = std::max(best, static_cast<double>(of_visitor) / (visitor + total - of_visitor));
      other |= of_visitor < 0.9 * total;
    }
    run.visitor_iou.push_back(best), run.no_false_object.push_back(!other), run.bodies.push_back(capture->BodyCount());
  }
  const ColoredMesh model = capture->Model(0);
  run.model = model.vertices;
  const metrics::SurfaceSamples surface = harness::BodySurface(at, topology, 0.005f);
  const metrics::SurfaceResult score =
      metrics::ScoreDistances(metrics::MeshDistances(model.vertices, model.triangles, surface), 0.01);
  run.model_on_surface = score.precision;
  return run;
}

// Ideal depth: the person's segment matches its true pixels (IoU >= 0.97 each frame; measured
// 0.9995); the visitor is a new object from the first frame and, seen three frames running
// without growing, a body from the fourth (reference_frames 3; IoU >= 0.9 of its pixels with
// the label showing them each frame; measured 0.970 as a new object, 0.996 as a body), and
// nothing else is labelled new; the accumulated model lies on the person's true surface (95 %
// of its vertices within 1 cm; measured 0.987 of 24,643).
TEST(Capture, SegmentsThePersonReferencesTheVisitorAndAccumulatesTheModel) {
  const CaptureRun run = Capture(5);
  for (size_t f = 0; f < run.iou.size(); ++f) {
    EXPECT_GT(run.iou[f], 0.97) << "frame " << f;
    EXPECT_GT(run.visitor_iou[f], 0.9) << "frame " << f;
    EXPECT_TRUE(run.no_false_object[f]) << "frame " << f;
    EXPECT_EQ(run.bodies[f], f < 2 ? 1 : 2) << "frame " << f;
  }
  EXPECT_GT(run.model.size(), 5000u);
  EXPECT_GT(run.model_on_surface, 0.95);
}

// The same labels and model to the bit whatever the thread count (sensors segmented and people
// accumulated on TBB's threads).
TEST(Capture, TheSameWhateverTheThreadCount) {
  CaptureRun one, two;
  {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = Capture(2);
  }
  {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = Capture(2);
  }
  EXPECT_EQ(one.labels, two.labels);
  ASSERT_EQ(one.model.size(), two.model.size());
  for (size_t i = 0; i < one.model.size(); ++i) ASSERT_EQ(one.model[i], two.model[i]) << "vertex " << i;
}

TEST(Capture, RefusesABackgroundWithoutNormals) {
  auto capture = CaptureRegistry().MakeAs<algorithms::Capture>("capture.dou_fuchs");
  RigidReference background;
  background.points.push_back(Eigen::Vector3d::Zero());
  EXPECT_THROW(capture->Start({}, {}, background), InputError);
  EXPECT_THROW(capture->Frame(RigFrame{}), InputError);
  EXPECT_THROW(CaptureRegistry().MakeAs<algorithms::Capture>("capture.dou_fuchs", {{"tracker", std::string("nonrigid.nope")}}),
               InputError);
  // The tracker's own options: set through tracker_options, refused when malformed, unknown or
  // out of the tracker's range.
  EXPECT_NO_THROW(CaptureRegistry().MakeAs<algorithms::Capture>("capture.dou_fuchs",
                                                                 {{"tracker_options", std::string("w_clr=0,w_insct=50")}}));
  for (const char* bad : {"w_clr", "=3", "w_clr=", "no_such_option=1", "w_clr=-1", "w_clr=1,,w_insct=2"})
    EXPECT_THROW(CaptureRegistry().MakeAs<algorithms::Capture>("capture.dou_fuchs", {{"tracker_options", std::string(bad)}}),
                 InputError)
        << bad;
}

}  // namespace
}  // namespace kinsim
