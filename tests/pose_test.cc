// Scaling Series on noise-free synthetic clouds: exact recovery in 2, 3 and 6 DOF over many
// seeds (failure count bounded), and clear failures on degenerate input.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "algorithms/pose/pose.h"
#include "algorithms/registry.h"
#include "core/check.h"
#include "metrics/metrics.h"

namespace kinsim::algorithms {
namespace {

/// A camera 1.2 m above a table looking straight down: the table is z = 1.2 in the camera.
Eigen::Isometry3d TablePose(double x, double y, double theta) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(x, y, 1.2);
  return pose;
}

/// Points filling the triangle (object frame, z = 0), as the segmented green paper gives.
std::vector<Eigen::Vector3f> TrianglePoints(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                            const Eigen::Vector2d& c, const Eigen::Isometry3d& camera_from_object) {
  std::vector<Eigen::Vector3f> out;
  for (int i = 0; i <= 30; ++i)
    for (int j = 0; j <= 30 - i; ++j) {
      const Eigen::Vector2d p = a + (b - a) * (i / 30.0) + (c - a) * (j / 30.0);
      out.push_back((camera_from_object * Eigen::Vector3d(p.x(), p.y(), 0)).cast<float>());
    }
  return out;
}

/// The faces of a box that a camera at the origin sees, sampled every 1 cm.
std::vector<Eigen::Vector3f> BoxPoints(const Eigen::Vector3d& size, const Eigen::Isometry3d& camera_from_object) {
  std::vector<Eigen::Vector3f> out;
  for (int axis = 0; axis < 3; ++axis)
    for (int side : {-1, 1}) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[axis] = side;
      const Eigen::Vector3d centre = camera_from_object * (n * size[axis] / 2);
      if ((camera_from_object.linear() * n).dot(centre) >= 0) continue;  // faces away
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      for (double u = -size[a] / 2; u <= size[a] / 2 + 1e-9; u += 0.01)
        for (double v = -size[b] / 2; v <= size[b] / 2 + 1e-9; v += 0.01) {
          Eigen::Vector3d p = n * size[axis] / 2;
          p[a] = u, p[b] = v;
          out.push_back((camera_from_object * p).cast<float>());
        }
    }
  return out;
}

// The clouds here are exact: no depth steps for the 6-DOF variants' smoothing to undo (it
// would only blur the box's edges).
const Params kExact = {{"smooth_radius_rad", 0.0}};
// ... and they sample every face turned to the camera, also those seen past the 80 degrees
// at which a Kinect loses them: the outline that ICP matches takes all of them in.
const Params kExactOutline = {{"smooth_radius_rad", 0.0}, {"max_incidence_deg", 90.0}};

/// The pose variants alone: this binary links the pose library only (and is cheap to build
/// under the sanitizers).
Registry& PoseRegistry() {
  static Registry* registry = [] {
    auto* r = new Registry;
    RegisterPose(*r);
    return r;
  }();
  return *registry;
}

std::unique_ptr<PoseEstimator> Estimator() {
  return PoseRegistry().MakeAs<PoseEstimator>("pose.scaling_series.6dof", kExact);
}

const Eigen::Vector2d kA(-0.1, -0.06), kB(0.12, -0.06), kC(0.0, 0.11);

TEST(ScalingSeries, RecoversPlanarPoseIn2And3DofOverManySeeds) {
  const PoseModel model = PoseModel::Triangle(kA, kB, kC, /*thickness=*/0.002);
  auto estimator = Estimator();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  int failures_2 = 0, failures_3 = 0;
  for (int k = 0; k < 20; ++k) {
    const Eigen::Isometry3d truth = TablePose(0.2 * u(rng), 0.2 * u(rng), 0.4 * u(rng));
    const auto points = TrianglePoints(kA, kB, kC, truth);
    PoseRegion region;
    region.translation_radius_m = {0.08, 0.08, 0};
    region.rotation_radius_rad = 0.5;
    // 3 DOF: the initial state within 70 % of the radii of the truth.
    region.dof = PoseRegion::Dof::k3;
    region.center = TablePose(truth.translation().x() + 0.05 * u(rng), truth.translation().y() + 0.05 * u(rng),
                              std::atan2(truth.linear()(1, 0), truth.linear()(0, 0)) + 0.3 * u(rng));
    PoseEstimate e = estimator->Estimate(points, model, region, /*seed=*/k);
    ASSERT_TRUE(e.success) << e.message;
    failures_3 += !(metrics::TranslationError(e.camera_from_object.translation(), truth.translation()) < 0.003 &&
                    metrics::RotationErrorDeg(e.camera_from_object.linear(), truth.linear()) < 1.0);
    // 2 DOF: rotation known.
    region.dof = PoseRegion::Dof::k2;
    region.center.linear() = truth.linear();
    e = estimator->Estimate(points, model, region, /*seed=*/k);
    ASSERT_TRUE(e.success) << e.message;
    failures_2 += !(metrics::TranslationError(e.camera_from_object.translation(), truth.translation()) < 0.002);
    EXPECT_LT(e.spread.head<2>().maxCoeff(), 0.01);
  }
  EXPECT_LE(failures_2, 1) << "of 20";
  EXPECT_LE(failures_3, 2) << "of 20";
}

TEST(PoseIcp, RecoversABoxFromNearbyStarts) {
  // A box seen from the camera, noise-free: ICP from 1 cm / 3 degrees and from 5 cm / 15
  // degrees off.
  const Eigen::Vector3d size(0.3, 0.2, 0.15);
  const PoseModel model = PoseModel::Box(size);
  auto icp = PoseRegistry().MakeAs<PoseEstimator>("pose.icp.6dof", kExact);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  int near_failures = 0, far_failures = 0;
  for (int k = 0; k < 10; ++k) {
    Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
    truth.linear() = (Eigen::AngleAxisd(0.6 * u(rng), Eigen::Vector3d::UnitY()) *
                      Eigen::AngleAxisd(0.5 + 0.3 * u(rng), Eigen::Vector3d::UnitX())).toRotationMatrix();
    truth.translation() = Eigen::Vector3d(0.1 * u(rng), 0.1 * u(rng), 1.0);
    const auto points = BoxPoints(size, truth);
    const auto ok = [&](const PoseEstimate& e) {
      return e.success && metrics::TranslationError(e.camera_from_object.translation(), truth.translation()) < 0.002 &&
             metrics::RotationErrorDeg(e.camera_from_object.linear(), truth.linear()) < 1.0;
    };
    for (double scale : {1.0, 5.0}) {
      PoseRegion region;
      region.center = truth;
      region.center.translation() += Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized() * 0.01 * scale;
      region.center.linear() = Eigen::AngleAxisd(scale * 3 * M_PI / 180, Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized())
                                   .toRotationMatrix() * truth.linear();
      region.translation_radius_m = Eigen::Vector3d::Constant(0.08);
      region.rotation_radius_rad = 0.5;
      if (scale == 1.0) {
        near_failures += !ok(icp->Estimate(points, model, region, k));
      } else {
        far_failures += !ok(icp->Estimate(points, model, region, k));
      }
    }
  }
  EXPECT_LE(near_failures, 1) << "of 10";
  EXPECT_LE(far_failures, 3) << "of 10";
}

// A box 1.1-1.5 m in front of the camera, tilted towards it and turned at random.
Eigen::Isometry3d RandomBoxPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.linear() = (Eigen::AngleAxisd(0.5 + 0.3 * u(rng), Eigen::Vector3d::UnitX()) *
                    Eigen::AngleAxisd(0.6 * u(rng), Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd(0.8 * u(rng), Eigen::Vector3d::UnitZ()))
                       .toRotationMatrix();
  truth.translation() = Eigen::Vector3d(0.2 * u(rng), 0.1 * u(rng), 1.3 + 0.2 * u(rng));
  return truth;
}

// A 6-DOF search region centred up to 3 cm and 0.2 rad off `truth`.
PoseRegion RegionNear(const Eigen::Isometry3d& truth, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  PoseRegion region;
  region.dof = PoseRegion::Dof::k6;
  region.center = truth;
  region.center.translation() += Eigen::Vector3d(0.03 * u(rng), 0.03 * u(rng), 0.03 * u(rng));
  region.center.linear() =
      Eigen::AngleAxisd(0.2, Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix() * truth.linear();
  region.translation_radius_m = {0.06, 0.06, 0.06};
  region.rotation_radius_rad = 0.35;
  return region;
}

TEST(ScalingSeries, RecoversABoxIn6DofOverManySeeds) {
  const Eigen::Vector3d size(0.3, 0.2, 0.15);
  const PoseModel model = PoseModel::Box(size);
  auto estimator = Estimator();
  std::mt19937_64 rng(11);
  int failures = 0;
  for (int k = 0; k < 12; ++k) {
    const Eigen::Isometry3d truth = RandomBoxPose(rng);
    const auto points = BoxPoints(size, truth);
    const PoseRegion region = RegionNear(truth, rng);
    const PoseEstimate e = estimator->Estimate(points, model, region, /*seed=*/k);
    ASSERT_TRUE(e.success) << e.message;
    const double rot = metrics::RotationErrorDeg(e.camera_from_object.linear(), truth.linear());
    const double trans = metrics::TranslationError(e.camera_from_object.translation(), truth.translation());
    failures += !(rot < 2.0 && trans < 0.005);
  }
  EXPECT_LE(failures, 1) << "of 12";
}

// ICP after the series lands on the least-squares optimum: on noise-free boxes from the same
// starts, within 0.5 deg and 2 mm, and never worse than the series alone on average.
TEST(ScalingSeriesIcp, RefinesTheSeriesToTheExactPoseIn6Dof) {
  const Eigen::Vector3d size(0.3, 0.2, 0.15);
  const PoseModel model = PoseModel::Box(size);
  auto series = PoseRegistry().MakeAs<PoseEstimator>("pose.scaling_series.6dof", kExact);
  auto refined = PoseRegistry().MakeAs<PoseEstimator>("pose.scaling_series_icp.6dof", kExactOutline);
  std::mt19937_64 rng(17);
  int failures = 0;
  double series_rot = 0, refined_rot = 0;
  for (int k = 0; k < 12; ++k) {
    const Eigen::Isometry3d truth = RandomBoxPose(rng);
    const auto points = BoxPoints(size, truth);
    const PoseRegion region = RegionNear(truth, rng);
    const PoseEstimate a = series->Estimate(points, model, region, k), b = refined->Estimate(points, model, region, k);
    ASSERT_TRUE(a.success && b.success) << a.message << b.message;
    series_rot += metrics::RotationErrorDeg(a.camera_from_object.linear(), truth.linear());
    const double rot = metrics::RotationErrorDeg(b.camera_from_object.linear(), truth.linear());
    refined_rot += rot;
    failures += !(rot < 0.5 && metrics::TranslationError(b.camera_from_object.translation(), truth.translation()) < 0.002);
  }
  EXPECT_LE(failures, 1) << "of 12";
  EXPECT_LE(refined_rot, series_rot);
}

// Mixed pixels and other surfaces in a segment: with 8 % of the points 10-30 cm behind the box,
// the robust likelihood (outlier_distance_m) still recovers it; a plain Gaussian one is pulled
// off by them.
TEST(ScalingSeries, OutliersDoNotPullTheRobustLikelihoodOff) {
  const Eigen::Vector3d size(0.3, 0.2, 0.15);
  const PoseModel model = PoseModel::Box(size);
  auto robust = Estimator();
  auto plain = PoseRegistry().MakeAs<PoseEstimator>("pose.scaling_series.6dof",
                                                      {{"outlier_distance_m", 100.0}, {"smooth_radius_rad", 0.0}});
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-1, 1);
  int robust_failures = 0, plain_failures = 0;
  for (int k = 0; k < 12; ++k) {
    Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
    truth.linear() = (Eigen::AngleAxisd(0.5 + 0.3 * u(rng), Eigen::Vector3d::UnitX()) *
                      Eigen::AngleAxisd(0.6 * u(rng), Eigen::Vector3d::UnitY())).toRotationMatrix();
    truth.translation() = Eigen::Vector3d(0.2 * u(rng), 0.1 * u(rng), 1.3);
    auto points = BoxPoints(size, truth);
    const size_t n = points.size();
    for (size_t i = 0; i < n; i += 12) points.push_back(points[i] * static_cast<float>(1.0 + (0.2 + 0.1 * u(rng)) / 1.3));
    PoseRegion region;
    region.center = truth;
    region.center.translation() += Eigen::Vector3d(0.03 * u(rng), 0.03 * u(rng), 0.03 * u(rng));
    region.translation_radius_m = {0.06, 0.06, 0.06};
    region.rotation_radius_rad = 0.35;
    const auto fails = [&](const PoseEstimate& e) {
      return !e.success || metrics::RotationErrorDeg(e.camera_from_object.linear(), truth.linear()) >= 2.0 ||
             metrics::TranslationError(e.camera_from_object.translation(), truth.translation()) >= 0.005;
    };
    robust_failures += fails(robust->Estimate(points, model, region, k));
    plain_failures += fails(plain->Estimate(points, model, region, k));
  }
  EXPECT_LE(robust_failures, 1) << "of 12";
  EXPECT_GE(plain_failures, 6) << "of 12";
}

TEST(ScalingSeries, SurfaceModelMatchesThePolytope) {
  const Eigen::Vector3d size(0.3, 0.2, 0.15);
  const auto surface = BoxPoints(size, Eigen::Isometry3d::Identity());  // only faces seen from the origin
  const PoseModel box = PoseModel::Box(size);
  // A point on the +z face and one 2 cm above it.
  EXPECT_NEAR(box.Distance({0.05f, 0.02f, 0.075f}), 0.0, 1e-6);
  EXPECT_NEAR(box.Distance({0.05f, 0.02f, 0.095f}), 0.02, 1e-6);
  EXPECT_NEAR(box.Distance({0.0f, 0.0f, 0.0f}), 0.075, 1e-6);  // the nearest face from the centre
  std::vector<Eigen::Vector3f> all = BoxPoints(size, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 5)));
  for (auto& p : all) p.z() -= 5;
  const PoseModel grid = PoseModel::Surface(all, 0.004, 0.05);
  EXPECT_NEAR(grid.Distance({0.05f, 0.02f, -0.095f}), 0.02, 0.006);
  EXPECT_NEAR(grid.Distance({1.0f, 1.0f, 1.0f}), 0.05, 1e-6);  // truncated far away
}

// An L of two boxes side by side (non-convex, so not a polytope): a 0.3 x 0.1 x 0.1 m bar
// along x and a 0.1 x 0.2 x 0.1 m one along y at its end, as 12 triangles each.
struct LShape {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
  const Eigen::Vector3d size_a{0.3, 0.1, 0.1}, centre_a{0.15, 0.05, 0.05};
  const Eigen::Vector3d size_b{0.1, 0.2, 0.1}, centre_b{0.05, 0.2, 0.05};
  LShape() {
    for (const auto& [size, centre] : {std::pair{size_a, centre_a}, std::pair{size_b, centre_b}}) {
      const int base = static_cast<int>(vertices.size());
      for (int i = 0; i < 8; ++i)
        vertices.push_back((centre + Eigen::Vector3d((i & 1) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.5 : -0.5)
                                         .cwiseProduct(size))
                               .cast<float>());
      // Each face as two triangles over its four corners (bit `axis` fixed to `side`).
      for (int axis = 0; axis < 3; ++axis)
        for (int side : {0, 1}) {
          std::vector<int> c;
          for (int i = 0; i < 8; ++i)
            if (((i >> axis) & 1) == side) c.push_back(base + i);
          triangles.emplace_back(c[0], c[1], c[3]);
          triangles.emplace_back(c[0], c[3], c[2]);
        }
    }
  }
  /// The faces the camera sees, 1 cm apart.
  std::vector<Eigen::Vector3f> Points(const Eigen::Isometry3d& camera_from_object) const {
    std::vector<Eigen::Vector3f> out = BoxPoints(size_a, camera_from_object * Eigen::Translation3d(centre_a));
    const auto b = BoxPoints(size_b, camera_from_object * Eigen::Translation3d(centre_b));
    out.insert(out.end(), b.begin(), b.end());
    return out;
  }
};

TEST(MeshModel, DistancesAreExactOutsideANonConvexShape) {
  const LShape l;
  const PoseModel mesh = PoseModel::Mesh(l.vertices, l.triangles, 0.005, 0.03);
  const PoseModel a = PoseModel::Box(l.size_a), b = PoseModel::Box(l.size_b);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> u(-0.03f, 0.33f), w(-0.03f, 0.13f);
  int checked = 0;
  for (int k = 0; k < 20000 && checked < 2000; ++k) {
    const Eigen::Vector3f p(u(rng), u(rng), w(rng));
    const float da = a.Distance(p - l.centre_a.cast<float>()), db = b.Distance(p - l.centre_b.cast<float>());
    const bool inside_a = ((p - l.centre_a.cast<float>()).cwiseAbs().array() <= (l.size_a.cast<float>() / 2).array()).all();
    const bool inside_b = ((p - l.centre_b.cast<float>()).cwiseAbs().array() <= (l.size_b.cast<float>() / 2).array()).all();
    const float truth = std::min(da, db);
    if (inside_a || inside_b || truth > 0.025f) continue;
    ++checked;
    ASSERT_NEAR(mesh.Distance(p), truth, 1e-5) << p.transpose();
    // The nearest surface point is on the surface and as far from p as the distance says.
    const Eigen::Vector3f c = mesh.Closest(p);
    EXPECT_NEAR((c - p).norm(), truth, 1e-5);
    EXPECT_NEAR(mesh.Distance(c), 0, 1e-5);
  }
  EXPECT_EQ(checked, 2000);
  EXPECT_NEAR(mesh.Distance({2, 2, 2}), 0.03, 1e-6);  // truncated far away
  EXPECT_THROW(PoseModel::Mesh(l.vertices, {{0, 1, 99}}), InputError);
  EXPECT_THROW(PoseModel::Mesh(l.vertices, {{0, 0, 0}}), InputError);  // no area
}

// On a non-convex object the exact mesh model lets Scaling Series + ICP land on the pose
// (0.5 deg, 2 mm) from the same starts as the box tests; the sampled distance grid (5 mm
// cells, the old model of meshes) is off by millimetres.
TEST(MeshModel, SeriesAndIcpRecoverANonConvexObjectIn6Dof) {
  const LShape l;
  const PoseModel mesh = PoseModel::Mesh(l.vertices, l.triangles, 0.005, 0.03);
  std::vector<Eigen::Vector3f> samples = l.Points(Eigen::Isometry3d::Identity());
  for (const auto& p : l.Points(Eigen::Isometry3d(Eigen::Translation3d(0, 0, 5)) * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())))
    samples.push_back((Eigen::AngleAxisf(M_PI, Eigen::Vector3f::UnitX()) * (p - Eigen::Vector3f(0, 0, 5))));
  const PoseModel grid = PoseModel::Surface(samples, 0.005, 0.03);
  auto estimator = PoseRegistry().MakeAs<PoseEstimator>("pose.scaling_series_icp.6dof", kExactOutline);
  std::mt19937_64 rng(23);
  int failures = 0;
  double mesh_error = 0, grid_error = 0;
  for (int k = 0; k < 12; ++k) {
    const Eigen::Isometry3d truth = RandomBoxPose(rng);
    const auto points = l.Points(truth);
    const PoseRegion region = RegionNear(truth, rng);
    const PoseEstimate e = estimator->Estimate(points, mesh, region, k), g = estimator->Estimate(points, grid, region, k);
    ASSERT_TRUE(e.success && g.success) << e.message << g.message;
    const double rot = metrics::RotationErrorDeg(e.camera_from_object.linear(), truth.linear());
    const double trans = metrics::TranslationError(e.camera_from_object.translation(), truth.translation());
    mesh_error += trans;
    grid_error += metrics::TranslationError(g.camera_from_object.translation(), truth.translation());
    failures += !(rot < 0.5 && trans < 0.002);
  }
  EXPECT_LE(failures, 1) << "of 12";
  EXPECT_LT(mesh_error, 0.5 * grid_error) << "mean translation error, mesh " << mesh_error / 12 << " grid " << grid_error / 12;
}

// A plane turned 50 deg about the vertical, 3 m away, seen by a 580 px camera whose depth comes
// in Kinect steps (disparity in 1/8 px, 7.5 cm baseline): a staircase of 30 mm treads. Smoothed
// over 0.006 rad, the points lie 2.5x closer to the plane (RMS: 4.9 -> 1.8 mm), on their rays.
TEST(RaySmoother, TurnsADepthStaircaseBackIntoASlope) {
  const Eigen::Vector3d n = Eigen::Vector3d(std::sin(0.87), 0, -std::cos(0.87));  // plane n . p = d
  const double d = n.dot(Eigen::Vector3d(0, 0, 3));
  const double fb = 580 * 0.075;
  std::vector<Eigen::Vector3f> points;
  for (int v = -40; v <= 40; ++v)
    for (int u = -40; u <= 40; ++u) {
      const Eigen::Vector3d ray(u / 580.0, v / 580.0, 1);
      const double z = d / n.dot(ray);
      const double zq = fb / (std::round(fb / z * 8) / 8);
      points.push_back((ray * zq).cast<float>());
    }
  const auto rms = [&](const std::vector<Eigen::Vector3f>& p) {
    double sum = 0;
    for (const auto& q : p) sum += std::pow(n.dot(q.cast<double>()) - d, 2);
    return std::sqrt(sum / p.size());
  };
  RaySmoother smoother;
  std::vector<Eigen::Vector3f> raw, smooth;
  smoother.Subsample(points, 400, 0, &raw);
  smoother.Subsample(points, 400, 0.006, &smooth);
  ASSERT_EQ(raw.size(), smooth.size());
  EXPECT_GT(rms(raw), 0.004);
  EXPECT_LT(rms(smooth), rms(raw) / 2.5) << rms(raw) << " m raw";
  for (size_t i = 0; i < raw.size(); ++i) EXPECT_LT(raw[i].normalized().cross(smooth[i].normalized()).norm(), 1e-6);
}

TEST(PoseModel, ABoxsOutlineIsTheProjectionOfTheFacesTheCameraSees) {
  // Face-on at 2 m: only the front face is turned to the camera, so the outline is its
  // rectangle. Turned 60 degrees about the vertical, a side comes into view at 30 degrees
  // and widens the outline; turned 85 degrees, the side that shows is past the cut-off and
  // only the face-on end remains.
  const PoseModel model = PoseModel::Box({0.4, 0.3, 0.3});
  const float min_cos = static_cast<float>(std::cos(80 * M_PI / 180));
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  pose.translation() = Eigen::Vector3f(0, 0, 2);
  std::vector<Eigen::Vector2f> rays;
  model.Outline(pose, min_cos, &rays);
  ASSERT_EQ(rays.size(), 4u);
  for (const auto& r : rays) {
    EXPECT_NEAR(std::abs(r.x()), 0.2 / 1.85, 1e-6);
    EXPECT_NEAR(std::abs(r.y()), 0.15 / 1.85, 1e-6);
  }
  // The outline's extent in x/z, and that of the given corners (object frame).
  const auto turned = [&](double turn_deg) {
    Eigen::Isometry3f p = pose;
    p.linear() = Eigen::AngleAxisf(static_cast<float>(turn_deg * M_PI / 180), Eigen::Vector3f::UnitY()).toRotationMatrix();
    return p;
  };
  const auto extent = [](const std::vector<Eigen::Vector2f>& r) {
    float lo = r[0].x(), hi = r[0].x();
    for (const auto& q : r) lo = std::min(lo, q.x()), hi = std::max(hi, q.x());
    return hi - lo;
  };
  const auto projected = [](const Eigen::Isometry3f& p, double x_from, double x_to) {
    std::vector<Eigen::Vector2f> r;
    for (double x : {x_from, x_to})
      for (double y : {-0.15, 0.15})
        for (double z : {-0.15, 0.15}) {
          const Eigen::Vector3f q = p * Eigen::Vector3f(x, y, z);
          r.emplace_back(q.x() / q.z(), q.y() / q.z());
        }
    return r;
  };
  rays.clear();
  model.Outline(turned(60), min_cos, &rays);
  EXPECT_EQ(rays.size(), 8u);  // the end face and the side: all of the box's corners
  EXPECT_NEAR(extent(rays), extent(projected(turned(60), -0.2, 0.2)), 1e-6);
  rays.clear();
  model.Outline(turned(85), min_cos, &rays);
  EXPECT_EQ(rays.size(), 4u);  // the end face alone
  EXPECT_NEAR(extent(rays), extent(projected(turned(85), 0.2, 0.2)), 1e-6);
  EXPECT_GT(extent(projected(turned(85), -0.2, 0.2)) - extent(rays), 0.002);  // the side's strip, 1.5 px, left out
  rays.clear();
  PoseModel::Surface(BoxPoints({0.4, 0.3, 0.3}, pose.cast<double>())).Outline(pose, min_cos, &rays);
  EXPECT_TRUE(rays.empty());  // a surface model has no faces
}

/// A box as the Kinect sees it at `camera_from_object`: one point per pixel ray (580 px focal
/// length) that hits it at under 80 degrees' incidence, its depth in 1/8-px disparity steps
/// with 0.5 px of disparity noise, and only rays inside the image (x/z from `bounds`).
std::vector<Eigen::Vector3f> KinectBox(const Eigen::Vector3d& size, const Eigen::Isometry3d& camera_from_object,
                                       const Eigen::Vector4d& bounds, std::mt19937_64& rng) {
  const double f = 580, fb = 580 * 0.075;
  std::normal_distribution<double> noise(0, 0.05);  // px
  const Eigen::Isometry3d object_from_camera = camera_from_object.inverse();
  const Eigen::Vector3d origin = object_from_camera.translation(), half = size / 2;
  std::vector<Eigen::Vector3f> out;
  for (int v = -240; v < 240; ++v)
    for (int u = -320; u < 320; ++u) {
      const Eigen::Vector3d ray((u + 0.5) / f, (v + 0.5) / f, 1);
      if (ray.x() < bounds[0] || ray.x() > bounds[1] || ray.y() < bounds[2] || ray.y() > bounds[3]) continue;
      const Eigen::Vector3d d = object_from_camera.linear() * ray;
      double near = -1e9, far = 1e9;
      int face = 0;
      for (int a = 0; a < 3; ++a) {
        const double t1 = (-half[a] - origin[a]) / d[a], t2 = (half[a] - origin[a]) / d[a];
        if (std::min(t1, t2) > near) near = std::min(t1, t2), face = a;
        far = std::min(far, std::max(t1, t2));
      }
      if (near > far || near <= 0) continue;
      if (std::abs(d.normalized()[face]) < std::cos(80 * M_PI / 180)) continue;  // grazing: no return
      const double disparity = std::round((fb / near + noise(rng)) * 8) / 8;
      out.push_back((ray * (fb / disparity)).cast<float>());
    }
  return out;
}

TEST(ScalingSeriesIcp, TheOutlinePinsABoxWhoseSideIsEdgeOn) {
  // The crate of pose_objects at 2.3 m, looked down on at 25 degrees, its front face-on and its
  // side edge-on (lost past 80 degrees): the points leave the box free to slide sideways but
  // for their edges. Matching the outline pins it: 12 starts, mean sideways error with the
  // outline under half of that without and under 1.5 mm; and with the image's edge cutting
  // off the box's side, the outline cut there too.
  const Eigen::Vector3d size(0.3, 0.4, 0.3);
  const PoseModel model = PoseModel::Box(size);
  const auto with = PoseRegistry().MakeAs<PoseEstimator>("pose.scaling_series_icp.6dof", {});
  const auto without = PoseRegistry().MakeAs<PoseEstimator>("pose.scaling_series_icp.6dof", {{"silhouette_weight", 0.0}});
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Vector4d full(-1, 1, -1, 1);
  double lateral_with = 0, lateral_without = 0, lateral_cut = 0, lateral_uncut = 0;
  const int n = 12;
  for (int k = 0; k < n; ++k) {
    Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
    truth.linear() = (Eigen::AngleAxisd(-25 * M_PI / 180, Eigen::Vector3d::UnitX()) *
                      Eigen::AngleAxisd((88 + 2 * u(rng)) * M_PI / 180, Eigen::Vector3d::UnitY()))
                         .toRotationMatrix();
    truth.translation() = Eigen::Vector3d(0.1 * u(rng), 0.05 * u(rng), 2.3);
    PoseRegion region = RegionNear(truth, rng);
    region.translation_radius_m = {0.02, 0.02, 0.02};
    region.rotation_radius_rad = 0.1;
    const auto lateral = [&](const PoseEstimate& e) {
      EXPECT_TRUE(e.success) << e.message;
      return std::abs(e.camera_from_object.translation().x() - truth.translation().x());
    };
    const auto points = KinectBox(size, truth, full, rng);
    lateral_with += lateral(with->Estimate(points, model, region, k)) / n;
    lateral_without += lateral(without->Estimate(points, model, region, k)) / n;
    // The image ends 1.5 cm short of the box's right edge (its front face 15 cm nearer than its centre).
    region.view_bounds << -1, (truth.translation().x() + 0.135) / (truth.translation().z() - 0.15), -1, 1;
    const auto cut = KinectBox(size, truth, region.view_bounds, rng);
    lateral_cut += lateral(with->Estimate(cut, model, region, k)) / n;
    region.view_bounds << -1, 1, -1, 1;  // not told where the image ends
    lateral_uncut += lateral(with->Estimate(cut, model, region, k)) / n;
  }
  EXPECT_LT(lateral_with, 0.5 * lateral_without) << lateral_without << " m without";
  EXPECT_LT(lateral_with, 0.0015);
  EXPECT_LT(lateral_cut, 0.0025);
  EXPECT_LT(lateral_cut, 0.5 * lateral_uncut) << lateral_uncut << " m with the outline left whole";
}

TEST(ScalingSeries, DegenerateInputIsAClearFailure) {
  const PoseModel model = PoseModel::Box({0.3, 0.2, 0.15});
  auto estimator = Estimator();
  PoseRegion region;
  region.center.translation() = Eigen::Vector3d(0, 0, 1.3);
  PoseEstimate e = estimator->Estimate({{0, 0, 1.2f}, {0.1f, 0, 1.2f}}, model, region, 1);
  EXPECT_FALSE(e.success);
  EXPECT_EQ(e.message, "too few points");
  std::vector<Eigen::Vector3f> line;
  for (int i = 0; i < 50; ++i) line.emplace_back(0.01f * i, 0, 1.2f);
  e = estimator->Estimate(line, model, region, 1);
  EXPECT_FALSE(e.success);
  EXPECT_EQ(e.message, "degenerate points (collinear)");
  EXPECT_THROW(PoseModel::Polytope({{1, 0, 0, 0}}), InputError);
}

}  // namespace
}  // namespace kinsim::algorithms
