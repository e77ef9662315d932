// Seed 001's embedded deformation graph (Sec. 2.2.1, Eqs. 2-3) against known answers.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include <ceres/gradient_checker.h>
#include <ceres/numeric_diff_options.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "algorithms/fusion/tsdf.h"
#include "algorithms/nonrigid/deformation_costs.h"
#include "algorithms/nonrigid/deformation_graph.h"
#include "core/camera.h"
#include "core/check.h"
#include "core/image.h"
#include "sim/human.h"

namespace kinsim {
namespace {

using algorithms::DeformationGraph;
using algorithms::NodeTransform;

/// A cylinder's surface about z: radius r, height h, a ring of `around` points every `step`.
std::vector<Eigen::Vector3d> Cylinder(double r, double h, int around, double step) {
  std::vector<Eigen::Vector3d> v;
  for (double z = 0; z <= h + 1e-9; z += step)
    for (int k = 0; k < around; ++k) {
      const double a = 2 * M_PI * k / around;
      v.emplace_back(r * std::cos(a), r * std::sin(a), z);
    }
  return v;
}

/// The cylinder twisted by `deg_per_m` about z, in proportion to height.
Eigen::Vector3d Twist(const Eigen::Vector3d& p, double deg_per_m) {
  return Eigen::AngleAxisd(deg_per_m * M_PI / 180 * p.z(), Eigen::Vector3d::UnitZ()) * p;
}

// The graph: nodes no closer than the spacing, each vertex's weights summing to 1 on its
// nearest nodes, neighbours symmetric; bad options and inputs rejected.
TEST(DeformationGraph, NodesWeightsAndNeighbours) {
  const auto v = Cylinder(0.1, 1.0, 32, 0.02);
  algorithms::GraphOptions o;
  o.node_spacing_m = 0.08;
  const DeformationGraph g = algorithms::BuildDeformationGraph(v, o);
  ASSERT_GT(g.nodes.size(), 20u);
  for (size_t a = 0; a < g.nodes.size(); ++a)
    for (size_t b = a + 1; b < g.nodes.size(); ++b) ASSERT_GE((g.nodes[a] - g.nodes[b]).norm(), 0.08 - 1e-12);
  for (size_t i = 0; i < v.size(); ++i) {
    double sum = 0;
    for (const double w : g.vertex_weights[i]) {
      ASSERT_GE(w, 0);
      sum += w;
    }
    ASSERT_NEAR(sum, 1, 1e-12);
    ASSERT_GE(g.vertex_nodes[i][0], 0);
  }
  for (size_t j = 0; j < g.nodes.size(); ++j)
    for (const int k : g.neighbours[j]) {
      const auto& back = g.neighbours[k];
      ASSERT_TRUE(std::binary_search(back.begin(), back.end(), static_cast<int>(j)));
    }
  o.node_spacing_m = 0;
  EXPECT_THROW(algorithms::BuildDeformationGraph(v, o), InputError);
  EXPECT_THROW(algorithms::BuildDeformationGraph(std::vector<Eigen::Vector3d>{}, algorithms::GraphOptions{}), InputError);
  o.node_spacing_m = 10;  // one node: nothing to deform against
  EXPECT_THROW(algorithms::BuildDeformationGraph(v, o), InputError);
}

/// A flat sheet of `n` x `n` vertices every `step` in the plane z = `z`, its triangles appended.
void Sheet(int n, double step, double z, std::vector<Eigen::Vector3d>* v, std::vector<Eigen::Vector3i>* t) {
  const int base = static_cast<int>(v->size());
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) v->emplace_back(x * step, y * step, z);
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x + 1 < n; ++x) {
      const int a = base + y * n + x;
      t->emplace_back(a, a + 1, a + n + 1);
      t->emplace_back(a, a + n + 1, a + n);
    }
}

// Two sheets 2 cm apart that share no triangle (an arm folded on a chest): with distances
// along the mesh each has its own nodes, no vertex is bound to the other's and no graph edge
// joins them, so a fit pulls them 5 cm apart exactly; with straight distances they share nodes
// and cannot part.
TEST(DeformationGraph, GeodesicWeightsKeepTouchingSurfacesApart) {
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> t;
  Sheet(31, 0.01, 0.0, &v, &t);
  Sheet(31, 0.01, 0.02, &v, &t);
  const auto sheet = [&](int i) { return v[i].z() > 0.01; };
  const auto crossings = [&](const DeformationGraph& g) {
    int bound = 0, joined = 0;
    for (size_t i = 0; i < v.size(); ++i)
      for (const int j : g.vertex_nodes[i]) bound += j >= 0 && (g.nodes[j].z() > 0.01) != sheet(static_cast<int>(i));
    for (size_t j = 0; j < g.nodes.size(); ++j)
      for (const int k : g.neighbours[j]) joined += (g.nodes[j].z() > 0.01) != (g.nodes[k].z() > 0.01);
    return std::make_pair(bound, joined);
  };
  const DeformationGraph along = algorithms::BuildDeformationGraph(v, t);
  const DeformationGraph straight = algorithms::BuildDeformationGraph(v);
  EXPECT_EQ(crossings(along), std::make_pair(0, 0));
  EXPECT_GT(crossings(straight).first, 100);
  int upper = 0;
  for (const Eigen::Vector3d& g : along.nodes) upper += g.z() > 0.01;
  EXPECT_GT(upper, 4);  // each sheet sampled on its own
  EXPECT_GT(static_cast<int>(along.nodes.size()) - upper, 4);
  // Pulled 5 cm apart, each sheet follows its own targets exactly.
  std::vector<Eigen::Vector3d> targets(v.size());
  for (size_t i = 0; i < v.size(); ++i) targets[i] = v[i] + Eigen::Vector3d(0, 0, sheet(static_cast<int>(i)) ? 0.05 : 0);
  const auto worst = [&](const DeformationGraph& g) {
    std::vector<NodeTransform> x;
    algorithms::FitToTargets(g, v, targets, {}, &x);
    double e = 0;
    for (size_t i = 0; i < v.size(); ++i) e = std::max(e, (algorithms::Deform(g, x, static_cast<int>(i), v[i]) - targets[i]).norm());
    return e;
  };
  EXPECT_LT(worst(along), 1e-4);
  EXPECT_GT(worst(straight), 0.01);  // straight, the two sheets share nodes and cannot part
  t.push_back({0, 1, 5000});
  EXPECT_THROW(algorithms::BuildDeformationGraph(v, t), InputError);
}

// A rigid motion of every node (A = R, t = R g + t0 - g) moves every vertex rigidly and costs
// nothing in E_rot or E_reg; A = -I is a reflection, penalised by exactly 4c.
TEST(DeformationGraph, ARigidMotionCostsNothingAndAReflectionFourC) {
  const auto v = Cylinder(0.1, 1.0, 32, 0.02);
  const DeformationGraph g = algorithms::BuildDeformationGraph(v);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t0(0.3, -0.2, 0.5);
  std::vector<NodeTransform> x(g.nodes.size());
  for (size_t j = 0; j < x.size(); ++j) x[j].a = r, x[j].t = r * g.nodes[j] + t0 - g.nodes[j];
  EXPECT_NEAR(algorithms::RotationEnergy(x, 100), 0, 1e-20);
  EXPECT_NEAR(algorithms::RegularizationEnergy(g, x), 0, 1e-20);
  for (size_t i = 0; i < v.size(); ++i) ASSERT_LT((algorithms::Deform(g, x, static_cast<int>(i), v[i]) - (r * v[i] + t0)).norm(), 1e-12);
  std::vector<NodeTransform> flip(1);
  flip[0].a = -Eigen::Matrix3d::Identity();
  EXPECT_DOUBLE_EQ(algorithms::RotationEnergy(flip, 100), 400);
}

// Ceres' gradient checker agrees with the analytic Jacobians of every term at a non-rigid state.
TEST(DeformationGraph, AnalyticJacobiansAgreeWithNumericOnes) {
  const auto v = Cylinder(0.1, 0.5, 16, 0.05);
  const DeformationGraph g = algorithms::BuildDeformationGraph(v);
  std::vector<NodeTransform> x(g.nodes.size());
  for (size_t j = 0; j < x.size(); ++j) {
    x[j].a = Eigen::Matrix3d::Identity() + 0.1 * Eigen::Matrix3d::Random();
    x[j].t = 0.05 * Eigen::Vector3d::Random();
  }
  const ceres::NumericDiffOptions numeric;
  const auto check = [&](const ceres::CostFunction& cost, const std::vector<double*>& blocks, double precision = 1e-7) {
    const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
    ceres::GradientChecker checker(&cost, no_manifolds, numeric);
    ceres::GradientChecker::ProbeResults results;
    EXPECT_TRUE(checker.Probe(blocks.data(), precision, &results)) << results.error_log;
  };
  for (size_t j = 0; j < 3; ++j) {
    check(*algorithms::deformation::RotationCost(2, 100), {x[j].a.data()});
    const int k = g.neighbours[j].front();
    check(*algorithms::deformation::RegularizationCost(10, g.nodes[j], g.nodes[k]), {x[j].a.data(), x[j].t.data(), x[k].t.data()});
  }
  for (int i = 0; i < static_cast<int>(v.size()); i += 17)
    check(*algorithms::deformation::TargetCost(3, g, i, v[i], Twist(v[i], 40)), algorithms::deformation::TargetBlocks(g, i, &x));
  for (int i = 0; i < static_cast<int>(v.size()); i += 23)
    check(*algorithms::deformation::PlaneCost(3, g, i, v[i], Twist(v[i], 40), Eigen::Vector3d(0.6, -0.48, 0.64)),
          algorithms::deformation::TargetBlocks(g, i, &x));
  // E_clr through a camera 2 m back, on a chromaticity image linear in u and v (bilinear
  // sampling then has no kinks; its float pixels bound the agreement to 1e-3).
  algorithms::ChromaImage image;
  image.camera_from_world = Eigen::Translation3d(0, 0, 2) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY());
  image.width = 640, image.height = 480;
  for (int y = 0; y < image.height; ++y)
    for (int u = 0; u < image.width; ++u)
      image.chroma.emplace_back(0.2f + 0.0003f * u + 0.0002f * y, 0.3f - 0.0001f * u + 0.00025f * y);
  for (int i = 0; i < static_cast<int>(v.size()); i += 19)
    check(*algorithms::deformation::ColorCost(2, g, i, v[i], image, Eigen::Vector2d(0.35, 0.3)),
          algorithms::deformation::TargetBlocks(g, i, &x), 1e-3);
}

// The chromaticity image's sample is bilinear with its exact derivative, and false outside.
TEST(DeformationGraph, TheChromaticityImageSamplesBilinearly) {
  algorithms::ChromaImage image;
  image.x0 = 10, image.y0 = 20, image.width = 4, image.height = 3;
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 4; ++x) image.chroma.emplace_back(0.1f * x + 0.02f * y, 0.3f - 0.05f * y);
  Eigen::Vector2d c;
  Eigen::Matrix2d d;
  ASSERT_TRUE(image.Sample(11.25, 21.5, &c, &d));
  EXPECT_NEAR(c.x(), 0.1 * 1.25 + 0.02 * 1.5, 1e-6);
  EXPECT_NEAR(c.y(), 0.3 - 0.05 * 1.5, 1e-6);
  EXPECT_NEAR(d(0, 0), 0.1, 1e-6);
  EXPECT_NEAR(d(0, 1), 0.02, 1e-6);
  EXPECT_NEAR(d(1, 0), 0.0, 1e-6);
  EXPECT_NEAR(d(1, 1), -0.05, 1e-6);
  EXPECT_FALSE(image.Sample(9.9, 21, &c, &d));
  EXPECT_FALSE(image.Sample(13.0, 21, &c, &d));  // the last column has no right neighbour
  EXPECT_FALSE(image.Sample(11, 22.5, &c, &d));
}

// Fitted to a twisted cylinder's exact points from the identity, every vertex lands within
// 2 mm of its twisted place (45 degrees over the metre; 1.07 mm measured, 5 cm nodes); a rigid
// motion is recovered exactly.
TEST(DeformationGraph, RecoversATwistedCylinderAndARigidMotion) {
  const auto v = Cylinder(0.1, 1.0, 32, 0.02);
  const DeformationGraph g = algorithms::BuildDeformationGraph(v);
  std::vector<Eigen::Vector3d> twisted(v.size());
  for (size_t i = 0; i < v.size(); ++i) twisted[i] = Twist(v[i], 45);
  std::vector<NodeTransform> x;
  const algorithms::FitReport report = algorithms::FitToTargets(g, v, twisted, {}, &x);
  EXPECT_LT(report.final_cost, 0.01 * report.initial_cost);
  double worst = 0;
  for (size_t i = 0; i < v.size(); ++i) worst = std::max(worst, (algorithms::Deform(g, x, static_cast<int>(i), v[i]) - twisted[i]).norm());
  EXPECT_LT(worst, 0.002);
  std::printf("twisted cylinder: worst vertex %.2f mm\n", 1000 * worst);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  std::vector<Eigen::Vector3d> moved(v.size());
  for (size_t i = 0; i < v.size(); ++i) moved[i] = r * v[i] + Eigen::Vector3d(0.1, 0, -0.05);
  std::vector<NodeTransform> y;
  algorithms::FitToTargets(g, v, moved, {}, &y);
  worst = 0;
  for (size_t i = 0; i < v.size(); ++i) worst = std::max(worst, (algorithms::Deform(g, y, static_cast<int>(i), v[i]) - moved[i]).norm());
  EXPECT_LT(worst, 1e-5);
  EXPECT_LT(algorithms::RotationEnergy(y, 100), 1e-8);
  // Mismatched inputs are input errors.
  EXPECT_THROW(algorithms::FitToTargets(g, v, {}, {}, &y), InputError);
  algorithms::FitOptions bad;
  bad.w_reg = -1;
  EXPECT_THROW(algorithms::FitToTargets(g, v, moved, bad, &y), InputError);
}

// Seed 001's Fig. 4: a graph built on the procedural human with its arms folded joins the arms
// to the chest where they lie on it (4C); built in the open pose (the seed's reference) only
// the shoulders, hips and thighs join the regions (torso and head, each arm, each leg): a
// third fewer edges cross them. With distances along the mesh (each capsule a surface of its
// own) none does.
TEST(DeformationGraph, AGraphBuiltWithTheArmsFoldedJoinsArmAndChest) {
  const auto share = [](const std::string& pose, bool geodesic) {
    sim::HumanSpec spec;
    spec.keys = {{0, pose, {}}};
    sim::Mesh mesh;
    const sim::Skin skin = sim::MakeHuman(spec, &mesh);
    std::vector<Eigen::Vector3d> v;
    std::vector<Eigen::Vector3i> t;
    for (const Eigen::Vector3f& p : mesh.parts[0].positions) v.push_back(p.cast<double>());
    for (const auto& tri : mesh.parts[0].triangles) t.push_back(tri.cast<int>());
    // Regions: the torso with the head, each arm, each leg (the parts within one are joined in
    // any pose).
    std::vector<int> parts;
    for (const uint8_t p : skin.vertex_part[0]) {
      const std::string& name = skin.part_names[p];
      const bool left = name.rfind("l_", 0) == 0, right = name.rfind("r_", 0) == 0;
      const bool arm = name.find("arm") != std::string::npos || name.find("hand") != std::string::npos;
      parts.push_back(!left && !right ? 0 : (arm ? 1 : 3) + right);
    }
    const DeformationGraph g = geodesic ? algorithms::BuildDeformationGraph(v, t) : algorithms::BuildDeformationGraph(v);
    return algorithms::CrossPartEdgeShare(g, parts);
  };
  const double folded = share("fold_arms", false), open = share("open", false);
  std::printf("edges across body parts: %.1f %% folded, %.1f %% open; along the mesh %.1f %%\n", 100 * folded, 100 * open,
              100 * share("fold_arms", true));
  EXPECT_GT(folded, 1.25 * open);  // 13.6 % against 10.0 % measured
  EXPECT_EQ(share("fold_arms", true), 0.0);
  EXPECT_THROW(algorithms::CrossPartEdgeShare(algorithms::BuildDeformationGraph(std::vector<Eigen::Vector3d>{{0, 0, 0}, {1, 0, 0}}), {0}),
               InputError);
}

/// The cost's analytic Jacobian at `blocks` against central differences of `step` in each
/// parameter of each block; a cost that reads nothing there (residual 0) fails.
void ExpectCentralDifferences(const ceres::CostFunction& cost, std::vector<double*> blocks, double step) {
  const std::vector<int32_t>& sizes = cost.parameter_block_sizes();
  ASSERT_EQ(sizes.size(), blocks.size());
  ASSERT_EQ(cost.num_residuals(), 1);
  std::vector<std::vector<double>> jac(blocks.size());
  std::vector<double*> jac_ptr;
  for (size_t b = 0; b < blocks.size(); ++b) jac[b].resize(sizes[b]), jac_ptr.push_back(jac[b].data());
  double r = 0;
  ASSERT_TRUE(cost.Evaluate(blocks.data(), &r, jac_ptr.data()));
  ASSERT_GT(std::abs(r), 0);
  for (size_t b = 0; b < blocks.size(); ++b)
    for (int k = 0; k < sizes[b]; ++k) {
      const double keep = blocks[b][k];
      double lo = 0, hi = 0;
      blocks[b][k] = keep - step;
      cost.Evaluate(blocks.data(), &lo, nullptr);
      blocks[b][k] = keep + step;
      cost.Evaluate(blocks.data(), &hi, nullptr);
      blocks[b][k] = keep;
      ASSERT_NEAR(jac[b][k], (hi - lo) / (2 * step), 1e-4 + 1e-3 * std::abs(jac[b][k])) << "block " << b << " entry " << k;
    }
}

/// A wall 2 m before a camera at the origin looking down +z, fused once (ideal depth).
algorithms::TsdfVolume WallField() {
  const PinholeCamera k;
  Image<float> depth(k.width, k.height);
  depth.Fill(2.f);
  algorithms::TsdfVolume volume;
  volume.Integrate(depth, k, Eigen::Isometry3d::Identity());
  return volume;
}

// The field's trilinear sample: 2 cm before the wall on the optical axis it reads 2 cm, its
// gradient pointing back at the camera; nothing beyond the observed voxels. The distance
// term's Jacobian agrees with central differences near the wall.
TEST(DeformationGraph, TheDistanceFieldAndItsTerm) {
  const algorithms::TsdfVolume wall = WallField();
  double d = 0;
  Eigen::Vector3d grad;
  ASSERT_TRUE(wall.Sample({0.003, -0.002, 1.98}, &d, &grad));
  EXPECT_NEAR(d, 0.02, 2e-4);
  EXPECT_NEAR(grad.z(), -1, 0.02);
  EXPECT_NEAR(grad.head<2>().norm(), 0, 0.02);
  EXPECT_FALSE(wall.Sample({0, 0, 2.5}, &d, &grad));  // behind the truncation: never observed
  std::vector<Eigen::Vector3d> patch;
  for (double x = -0.15; x <= 0.15 + 1e-9; x += 0.01)
    for (double y = -0.15; y <= 0.15 + 1e-9; y += 0.01) patch.emplace_back(x, y, 1.975 + 0.01 * std::exp(-(x * x + y * y) / 0.005));
  const DeformationGraph g = algorithms::BuildDeformationGraph(patch);
  std::vector<NodeTransform> x(g.nodes.size());
  for (size_t j = 0; j < x.size(); ++j) {
    x[j].a = Eigen::Matrix3d::Identity() + 0.02 * Eigen::Matrix3d::Random();
    x[j].t = 0.005 * Eigen::Vector3d::Random();
  }
  // 1 um steps: the field is piecewise trilinear, so they stay well inside one cell.
  for (int i = 0; i < static_cast<int>(patch.size()); i += 37)
    ExpectCentralDifferences(*algorithms::deformation::DistanceCost(5, g, i, patch[i], wall),
                             algorithms::deformation::TargetBlocks(g, i, &x), 1e-6);
}

// A bumped patch 1.5-2.5 cm before the wall, fitted to the wall's distance field (E_dns_pts
// with E_rot and E_reg), lies on the wall within a millimetre; so does one 2 cm behind it.
TEST(DeformationGraph, APatchIsPulledOntoTheFusedSurface) {
  const algorithms::TsdfVolume wall = WallField();
  for (const double z0 : {1.975, 2.02}) {
    std::vector<Eigen::Vector3d> patch;
    for (double x = -0.2; x <= 0.2 + 1e-9; x += 0.01)
      for (double y = -0.2; y <= 0.2 + 1e-9; y += 0.01) patch.emplace_back(x, y, z0 + 0.01 * std::exp(-(x * x + y * y) / 0.005));
    const DeformationGraph g = algorithms::BuildDeformationGraph(patch);
    std::vector<NodeTransform> x;
    algorithms::FitToDistanceField(g, patch, wall, {}, &x);
    double worst = 0;
    for (size_t i = 0; i < patch.size(); ++i)
      worst = std::max(worst, std::abs(algorithms::Deform(g, x, static_cast<int>(i), patch[i]).z() - 2.0));
    EXPECT_LT(worst, 0.001) << "from z = " << z0;
    std::printf("patch from z = %.3f: worst %.2f mm off the wall\n", z0, 1000 * worst);
  }
}

// Eq. 6 on Fig. 3's cases against the floor (z = 0, outward +z): (a) a sole 1 cm into it,
// facing down, intersects and costs (1 cm)^2; (b) the same sole 1 cm above does not; a vertex
// 1 cm under the floor facing up fails the first condition and costs nothing. Fig. 3(d), two
// points of one part that pass the check falsely, cannot arise here: FindContacts looks on
// another surface only (the self-contact rule, geodesic distance > 10 cm, comes with the
// tracker).
TEST(DeformationGraph, TheIntersectionTermOnFigureThreesCases) {
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  EXPECT_DOUBLE_EQ(algorithms::IntersectionTerm({0, 0, -0.01}, -up, Eigen::Vector3d::Zero(), up), 1e-4);  // (a)
  EXPECT_DOUBLE_EQ(algorithms::IntersectionTerm({0, 0, 0.01}, -up, Eigen::Vector3d::Zero(), up), 0);     // (b)
  EXPECT_DOUBLE_EQ(algorithms::IntersectionTerm({0, 0, -0.01}, up, Eigen::Vector3d::Zero(), up), 0);
}

/// A sphere's vertices and outward normals (latitude and longitude every `deg` degrees).
void Sphere(const Eigen::Vector3d& c, double r, double deg, std::vector<Eigen::Vector3d>* v, std::vector<Eigen::Vector3d>* n) {
  for (double lat = -90 + deg / 2; lat < 90; lat += deg)
    for (double lon = 0; lon < 360; lon += deg / std::cos(lat * M_PI / 180)) {
      const Eigen::Vector3d d(std::cos(lat * M_PI / 180) * std::cos(lon * M_PI / 180),
                              std::cos(lat * M_PI / 180) * std::sin(lon * M_PI / 180), std::sin(lat * M_PI / 180));
      v->push_back(c + r * d);
      n->push_back(d);
    }
}

// Two 10 cm spheres overlapping by 5 cm: E_insct (contacts refound each round, as ICP refinds
// correspondences) with E_rot and E_reg pushes the deformable one out of the other, every
// vertex within 1 mm of outside; without the term nothing moves.
TEST(DeformationGraph, TwoOverlappingSpheresArePushedApart) {
  std::vector<Eigen::Vector3d> a, na, b, nb;
  Sphere(Eigen::Vector3d::Zero(), 0.1, 6, &a, &na);
  const Eigen::Vector3d cb(0.15, 0, 0);
  Sphere(cb, 0.1, 6, &b, &nb);
  const DeformationGraph g = algorithms::BuildDeformationGraph(a, algorithms::GraphOptions{0.04});
  std::vector<NodeTransform> x(g.nodes.size());
  const auto deformed = [&](std::vector<Eigen::Vector3d>* p, std::vector<Eigen::Vector3d>* n) {
    p->clear(), n->clear();
    for (size_t i = 0; i < a.size(); ++i) {
      p->push_back(algorithms::Deform(g, x, static_cast<int>(i), a[i]));
      Eigen::Vector3d m = Eigen::Vector3d::Zero();
      for (int k = 0; k < DeformationGraph::kNodesPerVertex && g.vertex_nodes[i][k] >= 0; ++k)
        m += g.vertex_weights[i][k] * (x[g.vertex_nodes[i][k]].a * na[i]);
      n->push_back(m.normalized());
    }
  };
  const auto deepest = [&](const std::vector<Eigen::Vector3d>& p) {
    double depth = 0;
    for (const Eigen::Vector3d& q : p) depth = std::max(depth, 0.1 - (q - cb).norm());
    return depth;
  };
  std::vector<Eigen::Vector3d> p, n;
  deformed(&p, &n);
  EXPECT_GT(deepest(p), 0.04);
  const size_t first = algorithms::FindContacts(p, n, b, nb).size();
  EXPECT_GT(first, 10u);
  for (int round = 0; round < 8; ++round) {
    const auto contacts = algorithms::FindContacts(p, n, b, nb);
    if (contacts.empty()) break;
    algorithms::FitApart(g, a, na, contacts, {}, &x);
    deformed(&p, &n);
  }
  std::printf("spheres: deepest vertex %.2f mm inside (was 50 mm), %zu contacts at first\n", 1000 * deepest(p), first);
  EXPECT_LT(deepest(p), 0.001);
  std::vector<NodeTransform> still(g.nodes.size());
  algorithms::FitApart(g, a, na, {}, {}, &still);
  for (size_t i = 0; i < a.size(); ++i) ASSERT_LT((algorithms::Deform(g, still, static_cast<int>(i), a[i]) - a[i]).norm(), 1e-9);
}

/// A welded dumbbell about z: two bulbs of radius 0.1 m centred at z = 0 and z = 0.4, joined
/// by a neck of radius 2 cm; rings every 5 mm of height with `around` vertices, a pole at each
/// end; outward normals from the profile.
void Dumbbell(int around, std::vector<Eigen::Vector3d>* v, std::vector<Eigen::Vector3d>* n, std::vector<Eigen::Vector3i>* t) {
  const auto radius = [](double z) {
    double r = z >= 0 && z <= 0.4 ? 0.02 : 0;
    for (const double c : {0.0, 0.4})
      if (std::abs(z - c) < 0.1) r = std::max(r, std::sqrt(0.01 - (z - c) * (z - c)));
    return r;
  };
  const double step = 0.005;
  const int rings = static_cast<int>(std::lround(0.6 / step)) - 1;  // z = -0.1 + step ... 0.5 - step
  v->push_back({0, 0, -0.1}), n->push_back(-Eigen::Vector3d::UnitZ());
  for (int k = 1; k <= rings; ++k) {
    const double z = -0.1 + k * step, r = radius(z), slope = (radius(z + 1e-4) - radius(z - 1e-4)) / 2e-4;
    for (int a = 0; a < around; ++a) {
      const double phi = 2 * M_PI * a / around;
      const Eigen::Vector3d out(std::cos(phi), std::sin(phi), 0);
      v->push_back(r * out + Eigen::Vector3d(0, 0, z));
      n->push_back((out - slope * Eigen::Vector3d::UnitZ()).normalized());
    }
  }
  v->push_back({0, 0, 0.5}), n->push_back(Eigen::Vector3d::UnitZ());
  const auto at = [&](int k, int a) { return 1 + (k - 1) * around + (a % around); };
  const int top = static_cast<int>(v->size()) - 1;
  for (int a = 0; a < around; ++a) {
    t->push_back({0, at(1, a + 1), at(1, a)});
    t->push_back({top, at(rings, a), at(rings, a + 1)});
    for (int k = 1; k < rings; ++k) {
      t->push_back({at(k, a), at(k, a + 1), at(k + 1, a + 1)});
      t->push_back({at(k, a), at(k + 1, a + 1), at(k + 1, a)});
    }
  }
}

// Seed 001's self-contact rule (Eq. 6: only points more than 10 cm apart along the surface).
// A welded dumbbell whose neck is bent at its middle until the upper bulb sinks 2 cm into the
// lower one: every upper-bulb vertex more than 2 mm inside the lower bulb is a contact (85 of
// 85), each contact pairs the two bulbs, and none joins points within 10 cm along the surface.
// Without the rule (a neighbourhood of the vertex alone) the inner side of the bent neck, whose
// two halves overlap at the kink, adds contacts between points a few centimetres apart along
// it (8).
// Straight-distance neighbourhoods (the tracker's, on an open-pose reference): points 4 cm
// apart on a line, each with those within 10 cm (two either side) and itself, ascending; a
// negative radius refused.
TEST(DeformationGraph, EuclideanNeighbourhoodsHoldThePointsWithinTheRadius) {
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 12; ++i) line.emplace_back(0.04 * i, 0.3, -0.2);
  const algorithms::SurfaceNeighbourhoods near = algorithms::EuclideanNeighbourhoods(line, 0.10);
  ASSERT_EQ(near.start.size(), line.size() + 1);
  for (int i = 0; i < 12; ++i) {
    std::vector<int> expected;
    for (int j = std::max(0, i - 2); j <= std::min(11, i + 2); ++j) expected.push_back(j);
    EXPECT_EQ(std::vector<int>(near.vertices.begin() + near.start[i], near.vertices.begin() + near.start[i + 1]), expected) << i;
    EXPECT_TRUE(near.Contains(i, i));
    EXPECT_FALSE(near.Contains(i, (i + 3) % 12));
  }
  EXPECT_THROW(algorithms::EuclideanNeighbourhoods(line, -0.1), InputError);
}

TEST(DeformationGraph, SelfContactsOnlyBetweenPointsFarApartAlongTheSurface) {
  std::vector<Eigen::Vector3d> v, n;
  std::vector<Eigen::Vector3i> t;
  Dumbbell(48, &v, &n, &t);
  const algorithms::SurfaceNeighbourhoods near = algorithms::GeodesicNeighbourhoods(v, t);
  const algorithms::SurfaceNeighbourhoods alone = algorithms::GeodesicNeighbourhoods(v, t, 0);
  // Known neighbourhoods: the south pole reaches the first ring (0.5 cm below the bulb's
  // bottom, 3 mm along the surface) but not the neck (0.1 m up is about 0.16 m along it).
  EXPECT_TRUE(near.Contains(0, 1));
  EXPECT_FALSE(near.Contains(0, static_cast<int>(v.size()) / 2));
  EXPECT_TRUE(alone.Contains(5, 5));
  EXPECT_FALSE(alone.Contains(5, 6));
  for (int i = 0; i < static_cast<int>(v.size()); i += 97)
    for (int k = near.start[i]; k < near.start[i + 1]; ++k) ASSERT_LE((v[near.vertices[k]] - v[i]).norm(), 0.1 + 1e-12);
  // Bend: the half above the neck's middle turned about x through the pivot (0, 0, 0.2), so
  // that the bulbs' centres end 0.18 m apart.
  const Eigen::Vector3d pivot(0, 0, 0.2);
  const double bend = M_PI - 2 * std::asin(0.18 / 0.4);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(bend, Eigen::Vector3d::UnitX()).toRotationMatrix();
  std::vector<Eigen::Vector3d> p = v, m = n;
  for (size_t i = 0; i < v.size(); ++i)
    if (v[i].z() > pivot.z()) p[i] = pivot + r * (v[i] - pivot), m[i] = r * n[i];
  const Eigen::Vector3d upper_centre = pivot + r * Eigen::Vector3d(0, 0, 0.2);
  ASSERT_NEAR(upper_centre.norm(), 0.18, 1e-12);
  const auto contacts = algorithms::FindSelfContacts(p, m, near);
  int upper_inside = 0, upper_found = 0;
  std::vector<bool> contact(v.size(), false);
  for (const auto& c : contacts) {
    contact[c.vertex] = true;
    // No pair within 10 cm along the surface: the other point lies outside the vertex's neighbourhood.
    const int other = static_cast<int>(std::find(p.begin(), p.end(), c.point) - p.begin());
    ASSERT_LT(other, static_cast<int>(p.size()));
    EXPECT_FALSE(near.Contains(c.vertex, other));
    // An upper-bulb vertex meets the lower bulb and the reverse.
    EXPECT_TRUE((v[c.vertex].z() > 0.3 && v[other].z() < 0.1) || (v[c.vertex].z() < 0.1 && v[other].z() > 0.3))
        << "contact " << c.vertex << " (z " << v[c.vertex].z() << ") with " << other << " (z " << v[other].z() << ")";
  }
  for (size_t i = 0; i < v.size(); ++i)
    if (v[i].z() > 0.3 && p[i].norm() < 0.1 - 0.002) ++upper_inside, upper_found += contact[i];
  std::printf("self-contacts: %zu; upper-bulb vertices inside the lower bulb %d, found %d\n", contacts.size(), upper_inside,
              upper_found);
  EXPECT_GT(upper_inside, 20);
  EXPECT_GE(upper_found, 0.9 * upper_inside);
  const auto everything = algorithms::FindSelfContacts(p, m, alone);
  int crease = 0;
  for (const auto& c : everything) {
    if (v[c.vertex].z() < 0.1 || v[c.vertex].z() > 0.3) continue;
    ++crease;
    const int other = static_cast<int>(std::find(p.begin(), p.end(), c.point) - p.begin());
    EXPECT_TRUE(near.Contains(c.vertex, other)) << "a crease contact within 10 cm along the neck";
  }
  std::printf("without the rule: %zu contacts, %d on the bent neck\n", everything.size(), crease);
  EXPECT_GT(crease, 0);
  EXPECT_THROW(algorithms::GeodesicNeighbourhoods(v, t, -1), InputError);
  EXPECT_THROW(algorithms::GeodesicNeighbourhoods(v, {{0, 1, static_cast<int>(v.size())}}), InputError);
  EXPECT_THROW(algorithms::FindSelfContacts(p, m, algorithms::SurfaceNeighbourhoods{{0}, {}}), InputError);
  EXPECT_THROW(algorithms::FindSelfContacts(p, m, near, 0), InputError);
}

// The self-contacts drive E_insct as the contacts with another surface do: the bent dumbbell's
// graph (geodesic, 4 cm nodes) starts in the bent pose, and rounds of FindSelfContacts and
// FitApart lift the upper bulb out of the lower one (2 cm deep at first) to within 1 mm.
TEST(DeformationGraph, SelfContactsPushABentBodyOutOfItself) {
  std::vector<Eigen::Vector3d> v, n;
  std::vector<Eigen::Vector3i> t;
  Dumbbell(48, &v, &n, &t);
  const algorithms::SurfaceNeighbourhoods near = algorithms::GeodesicNeighbourhoods(v, t);
  const DeformationGraph g = algorithms::BuildDeformationGraph(v, t, algorithms::GraphOptions{0.04});
  const Eigen::Vector3d pivot(0, 0, 0.2);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(M_PI - 2 * std::asin(0.18 / 0.4), Eigen::Vector3d::UnitX()).toRotationMatrix();
  std::vector<NodeTransform> x(g.nodes.size());
  for (size_t j = 0; j < g.nodes.size(); ++j)
    if (g.nodes[j].z() > pivot.z()) x[j].a = r, x[j].t = pivot + r * (g.nodes[j] - pivot) - g.nodes[j];
  std::vector<Eigen::Vector3d> p(v.size()), m(v.size());
  const auto deform = [&] {
    for (size_t i = 0; i < v.size(); ++i) {
      p[i] = algorithms::Deform(g, x, static_cast<int>(i), v[i]);
      Eigen::Vector3d k = Eigen::Vector3d::Zero();
      for (int q = 0; q < DeformationGraph::kNodesPerVertex && g.vertex_nodes[i][q] >= 0; ++q)
        k += g.vertex_weights[i][q] * (x[g.vertex_nodes[i][q]].a * n[i]);
      m[i] = k.normalized();
    }
  };
  // How deep the upper bulb is in the lower one: 0.1 m less the upper vertices' nearest
  // distance to the lower bulb's centre (each lower-bulb vertex less 0.1 m along its normal,
  // averaged).
  const auto deepest = [&] {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    int count = 0;
    for (size_t i = 0; i < v.size(); ++i)
      if (v[i].z() < 0.1) c += p[i] - 0.1 * m[i], ++count;
    c /= count;
    double depth = 0;
    for (size_t i = 0; i < v.size(); ++i)
      if (v[i].z() > 0.3) depth = std::max(depth, 0.1 - (p[i] - c).norm());
    return depth;
  };
  deform();
  const double before = deepest();
  EXPECT_GT(before, 0.015);
  const size_t first = algorithms::FindSelfContacts(p, m, near).size();
  EXPECT_GT(first, 50u);
  size_t last = first;
  for (int round = 0; round < 10 && last > 0; ++round) {
    algorithms::FitApart(g, v, n, algorithms::FindSelfContacts(p, m, near), {}, &x);
    deform();
    last = algorithms::FindSelfContacts(p, m, near).size();
  }
  const double after = deepest();
  std::printf("self-contacts: %zu at first, %zu after; upper bulb %.2f mm inside the lower (was %.2f mm)\n", first, last,
              1000 * after, 1000 * before);
  EXPECT_EQ(last, 0u);
  EXPECT_LT(after, 0.001);
}

// A semi-static model's rigid motion (Eq. 1) against the fused inside of a box room seen from
// its end (walls x = +-0.5, y = +-0.4, the back z = 2, ideal depth): points on three of its
// walls, started 0.5 degrees and 1.2 cm off (within the truncation, as the previous frame's
// pose starts a tracker), come back within 0.05 degrees and 1 mm; the term's Jacobian agrees
// with central differences.
TEST(DeformationGraph, ARigidModelIsFittedToTheFusedSurface) {
  const PinholeCamera k;
  Image<float> depth(k.width, k.height);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d ray = k.Unproject3d(u, v, 1.0);
      double t = 2;
      if (std::abs(ray.x()) > 1e-12) t = std::min(t, 0.5 / std::abs(ray.x()));
      if (std::abs(ray.y()) > 1e-12) t = std::min(t, 0.4 / std::abs(ray.y()));
      depth(u, v) = static_cast<float>(t);
    }
  algorithms::TsdfVolume room;
  room.Integrate(depth, k, Eigen::Isometry3d::Identity());
  std::vector<Eigen::Vector3d> points;
  for (double a = -0.3; a <= 0.3 + 1e-9; a += 0.02)
    for (double b = 1.3; b <= 1.9 + 1e-9; b += 0.02) {
      points.emplace_back(a, 0.25 * (b - 1.6) / 0.3, 2.0);  // the back wall
      points.emplace_back(0.5, 0.25 * a / 0.3, b);          // the right wall
      points.emplace_back(a, 0.4, b);                        // the top wall
    }
  algorithms::RigidMotion motion;
  motion.rotation = Eigen::AngleAxisd(0.5 * M_PI / 180, Eigen::Vector3d(1, 1, 0).normalized());
  motion.translation = Eigen::Vector3d(0.008, -0.006, 0.007);
  // The term's Jacobian against central differences at the start (on the raw coefficients:
  // the formula's own derivative, which the manifold projects).
  for (size_t i = 0; i < points.size(); i += 97)
    ExpectCentralDifferences(*algorithms::deformation::RigidDistanceCost(4, points[i], room),
                             {motion.rotation.coeffs().data(), motion.translation.data()}, 1e-7);
  algorithms::FitRigidToDistanceField(points, room, {}, &motion);
  const double deg = Eigen::AngleAxisd(motion.rotation).angle() * 180 / M_PI;
  std::printf("rigid: %.4f deg, %.3f mm off\n", deg, 1000 * motion.translation.norm());
  EXPECT_LT(deg, 0.05);
  EXPECT_LT(motion.translation.norm(), 0.001);
  EXPECT_THROW(algorithms::FitRigidToDistanceField({}, room, {}, &motion), InputError);
}

}  // namespace
}  // namespace kinsim
