// METRICS.md's definitions against hand-computed values on small cases, degenerate ones included.
#include <cmath>

#include <gtest/gtest.h>

#include <Eigen/Core>

#include "core/check.h"
#include "core/numerics.h"
#include "metrics/metrics.h"

namespace kinsim::metrics {
namespace {

TEST(Hoover, CorrectAndOverSegmentation) {
  // GT: region 1 on pixels 0-4, region 2 on 5-9. Found: 1 exact, 2 split into two pieces.
  const std::vector<int> gt = {1, 1, 1, 1, 1, 2, 2, 2, 2, 2};
  const std::vector<int> found = {1, 1, 1, 1, 1, 2, 2, 3, 3, 3};
  const HooverResult r = Hoover(gt, found, 0.8);
  EXPECT_EQ(r.correct, 1);
  EXPECT_EQ(r.over, 1);
  EXPECT_EQ(r.under, 0);
  EXPECT_EQ(r.missed, 0);
  EXPECT_EQ(r.noise, 0);
  ASSERT_EQ(r.correct_pairs.size(), 1u);
  EXPECT_EQ(r.correct_pairs[0], std::make_pair(1, 1));
}

TEST(Hoover, UnderSegmentationMissedAndNoise) {
  // Found 4 covers both GT regions 1 and 2; GT 3 is not found; found 5 lies on no GT region.
  const std::vector<int> gt = {1, 1, 1, 2, 2, 2, 3, 3, 0, 0};
  const std::vector<int> found = {4, 4, 4, 4, 4, 4, 0, 0, 5, 5};
  const HooverResult r = Hoover(gt, found, 0.8);
  EXPECT_EQ(r.correct, 0);
  EXPECT_EQ(r.under, 1);
  EXPECT_EQ(r.missed, 1);
  EXPECT_EQ(r.noise, 1);
}

TEST(Hoover, ToleranceDecidesCorrectness) {
  // Found region overlaps 7 of GT's 10 pixels and has 8 pixels: correct at 0.7, missed at 0.8.
  std::vector<int> gt(12, 0), found(12, 0);
  for (int i = 0; i < 10; ++i) gt[i] = 1;
  for (int i = 3; i < 11; ++i) found[i] = 1;
  EXPECT_EQ(Hoover(gt, found, 0.7).correct, 1);
  const HooverResult strict = Hoover(gt, found, 0.8);
  EXPECT_EQ(strict.correct, 0);
  EXPECT_EQ(strict.missed, 1);
  EXPECT_EQ(strict.noise, 1);
}

TEST(Hoover, EmptyImages) {
  const HooverResult r = Hoover({}, {}, 0.8);
  EXPECT_EQ(r.correct + r.over + r.under + r.missed + r.noise, 0);
  const HooverResult none_found = Hoover({1, 1, 2}, {0, 0, 0}, 0.8);
  EXPECT_EQ(none_found.missed, 2);
}

TEST(PlaneErrors, AngleAndOffsetAreSignAgnostic) {
  EXPECT_NEAR(NormalAngleDeg({0, 0, 1}, {0, 0, -1}), 0.0, 1e-9);
  EXPECT_NEAR(NormalAngleDeg({0, 0, 1}, {0, std::sin(0.1), std::cos(0.1)}), 0.1 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(PlaneOffsetError({0, 0, 1, 2.0}, {0, 0, -1, -2.03}), 0.03, 1e-12);
  EXPECT_NEAR(PlaneOffsetError({0, 0, 1, 2.0}, {0, 0, 1, 1.9}), 0.1, 1e-12);
}

TEST(Segmentation, IouPqAndOverUnder) {
  // GT 1 on 0-3, GT 2 on 4-7. Found 1 exact; found 2 covers 4-5 and 8-9.
  const std::vector<int> gt = {1, 1, 1, 1, 2, 2, 2, 2, 0, 0};
  const std::vector<int> found = {1, 1, 1, 1, 2, 2, 0, 0, 2, 2};
  const SegmentationResult r = ScoreSegmentation(gt, 2, found, 2);
  EXPECT_DOUBLE_EQ(r.iou_per_gt[0], 1.0);
  EXPECT_DOUBLE_EQ(r.iou_per_gt[1], 2.0 / 6.0);
  EXPECT_DOUBLE_EQ(r.mean_iou, (1.0 + 1.0 / 3.0) / 2);
  EXPECT_EQ(r.tp, 1);
  EXPECT_EQ(r.fp, 1);
  EXPECT_EQ(r.fn, 1);
  EXPECT_DOUBLE_EQ(r.pq, 1.0 / 2.0);
  EXPECT_DOUBLE_EQ(r.sq * r.rq, r.pq);
  EXPECT_DOUBLE_EQ(r.f_os, 1.0 - 6.0 / 8.0);
  EXPECT_DOUBLE_EQ(r.f_us, 2.0 / 8.0);
}

TEST(Segmentation, DegenerateCases) {
  const SegmentationResult nothing = ScoreSegmentation({0, 0, 0}, 0, {0, 0, 0}, 0);
  EXPECT_TRUE(std::isnan(nothing.mean_iou));
  EXPECT_DOUBLE_EQ(nothing.pq, 1.0);
  EXPECT_DOUBLE_EQ(nothing.f_os, 0.0);
  const SegmentationResult no_detection = ScoreSegmentation({1, 1, 0}, 1, {0, 0, 0}, 0);
  EXPECT_DOUBLE_EQ(no_detection.mean_iou, 0.0);
  EXPECT_EQ(no_detection.fn, 1);
  EXPECT_DOUBLE_EQ(no_detection.pq, 0.0);
  EXPECT_DOUBLE_EQ(no_detection.f_os, 1.0);
  const SegmentationResult no_gt = ScoreSegmentation({0, 0, 0}, 0, {1, 1, 0}, 1);
  EXPECT_EQ(no_gt.fp, 1);
  EXPECT_DOUBLE_EQ(no_gt.pq, 0.0);
}

TEST(Pose, RotationTranslationAddAdds) {
  const Eigen::Matrix3d rz90 = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(RotationErrorDeg(Eigen::Matrix3d::Identity(), rz90), 90.0, 1e-9);
  EXPECT_NEAR(RotationErrorDeg(rz90, rz90), 0.0, 1e-6);
  EXPECT_NEAR(TranslationError({1, 2, 3}, {1, 2, 3.5}), 0.5, 1e-12);

  // A model symmetric under a half turn about z: ADD sees the turn, ADD-S does not.
  const std::vector<Eigen::Vector3d> model = {{0.1, 0, 0}, {-0.1, 0, 0}};
  Eigen::Isometry3d gt = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d est = Eigen::Isometry3d::Identity();
  est.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(Add(model, est, gt), 0.2, 1e-12);
  EXPECT_NEAR(Adds(model, est, gt), 0.0, 1e-12);
  est = Eigen::Isometry3d::Identity();
  est.translation() = Eigen::Vector3d(0, 0.03, 0.04);
  EXPECT_NEAR(Add(model, est, gt), 0.05, 1e-12);
  EXPECT_TRUE(std::isnan(Add({}, est, gt)));
  EXPECT_TRUE(std::isnan(Adds({}, est, gt)));
  EXPECT_NEAR(RelativeError(1.1, 1.0), 0.1, 1e-12);
  EXPECT_TRUE(std::isnan(RelativeError(1.0, 0.0)));
}

TEST(Detection, IouAndMatching) {
  EXPECT_DOUBLE_EQ(BoxIou({0, 0, 10, 10}, {5, 0, 10, 10}), 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(BoxIou({0, 0, 10, 10}, {20, 20, 5, 5}), 0.0);
  const DetectionResult miss = MatchDetections({{0, 0, 10, 10}}, {{5, 0, 10, 10}});
  EXPECT_EQ(miss.tp, 0);
  EXPECT_EQ(miss.fp, 1);
  EXPECT_EQ(miss.fn, 1);
  EXPECT_DOUBLE_EQ(miss.precision, 0.0);
  EXPECT_TRUE(std::isnan(miss.mean_iou));
  // Two GT boxes, three found: one exact, one at IoU 0.6, one spurious.
  const DetectionResult r =
      MatchDetections({{0, 0, 10, 10}, {50, 50, 10, 10}}, {{0, 0, 10, 10}, {50, 50, 10, 6}, {100, 0, 4, 4}});
  EXPECT_EQ(r.tp, 2);
  EXPECT_EQ(r.fp, 1);
  EXPECT_EQ(r.fn, 0);
  EXPECT_DOUBLE_EQ(r.precision, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(r.recall, 1.0);
  EXPECT_DOUBLE_EQ(r.mean_iou, (1.0 + 0.6) / 2);
  const DetectionResult empty = MatchDetections({}, {});
  EXPECT_DOUBLE_EQ(empty.precision, 1.0);
  EXPECT_DOUBLE_EQ(empty.recall, 1.0);
  EXPECT_DOUBLE_EQ(MatchDetections({{0, 0, 1, 1}}, {}).recall, 0.0);
}

TEST(Trajectory, RmseAndJitter) {
  std::vector<Eigen::Vector3d> gt, offset, alternating;
  for (int i = 0; i < 6; ++i) {
    gt.emplace_back(0.1 * i, 0, 1);
    offset.push_back(gt.back() + Eigen::Vector3d(0.03, 0.04, 0));
    alternating.push_back(gt.back() + Eigen::Vector3d(0, 0, (i % 2 ? -0.01 : 0.01)));
  }
  const std::vector<bool> all(6, true);
  EXPECT_NEAR(TrajectoryRmse(offset, gt, all), 0.05, 1e-12);
  EXPECT_NEAR(Jitter(offset, gt, all), 0.0, 1e-12);
  EXPECT_NEAR(TrajectoryRmse(alternating, gt, all), 0.01, 1e-12);
  EXPECT_NEAR(Jitter(alternating, gt, all), 0.04, 1e-12);
  std::vector<bool> gaps = {true, false, true, false, true, false};
  EXPECT_TRUE(std::isnan(Jitter(alternating, gt, gaps)));
  EXPECT_TRUE(std::isnan(TrajectoryRmse(offset, gt, std::vector<bool>(6, false))));
}

TEST(Assignment, HungarianFindsTheMinimum) {
  const auto a = AssignMinCost({{4, 1, 3}, {2, 0, 5}, {3, 2, 2}});
  EXPECT_EQ(a, (std::vector<int>{1, 0, 2}));
  const auto wide = AssignMinCost({{5, 1, 9}, {1, 5, 9}});
  EXPECT_EQ(wide, (std::vector<int>{1, 0}));
  const auto tall = AssignMinCost({{5}, {1}, {3}});
  EXPECT_EQ(tall, (std::vector<int>{-1, 0, -1}));
  EXPECT_TRUE(AssignMinCost({}).empty());
}

std::vector<MotFrame> TwoTracks(bool swap_from_frame_2) {
  std::vector<MotFrame> frames;
  for (int i = 0; i < 4; ++i) {
    MotFrame f;
    f.gt_ids = {1, 2};
    f.gt = {{0, 0, 0}, {5, 0, 0}};
    f.est = f.gt;
    f.est_ids = (swap_from_frame_2 && i >= 2) ? std::vector<int>{8, 7} : std::vector<int>{7, 8};
    frames.push_back(f);
  }
  return frames;
}

TEST(Mot, PerfectTracking) {
  const MotResult r = ScoreMot(TwoTracks(false), 0.5);
  EXPECT_DOUBLE_EQ(r.mota, 1.0);
  EXPECT_DOUBLE_EQ(r.motp_m, 0.0);
  EXPECT_DOUBLE_EQ(r.idf1, 1.0);
  EXPECT_NEAR(r.hota, 1.0, 1e-12);
  EXPECT_EQ(r.idsw, 0);
}

TEST(Mot, IdentitySwapCostsMotaIdf1AndHota) {
  const MotResult r = ScoreMot(TwoTracks(true), 0.5);
  EXPECT_EQ(r.idsw, 2);
  EXPECT_DOUBLE_EQ(r.mota, 1.0 - 2.0 / 8.0);
  EXPECT_DOUBLE_EQ(r.idf1, 8.0 / 16.0);  // IDTP 4 of 8 on each side
  EXPECT_NEAR(r.hota, std::sqrt(1.0 / 3.0), 1e-12);  // DetA 1, AssA 2 / (4 + 4 - 2)
}

TEST(Mot, DegenerateCases) {
  const MotResult none = ScoreMot({}, 0.5);
  EXPECT_TRUE(std::isnan(none.mota));
  EXPECT_TRUE(std::isnan(none.motp_m));
  auto frames = TwoTracks(false);
  for (auto& f : frames) f.est.clear(), f.est_ids.clear();
  const MotResult missed = ScoreMot(frames, 0.5);
  EXPECT_DOUBLE_EQ(missed.mota, 0.0);
  EXPECT_DOUBLE_EQ(missed.idf1, 0.0);
  EXPECT_DOUBLE_EQ(missed.hota, 0.0);
  EXPECT_EQ(missed.fn, 8);
  // Estimates 0.25 m off: matched (within 0.5), similarity 0.5 -> HOTA counts alphas <= 0.5.
  frames = TwoTracks(false);
  for (auto& f : frames)
    for (auto& p : f.est) p.x() += 0.25;
  const MotResult half = ScoreMot(frames, 0.5);
  EXPECT_DOUBLE_EQ(half.mota, 1.0);
  EXPECT_NEAR(half.motp_m, 0.25, 1e-12);
  EXPECT_NEAR(half.hota, 10.0 / 19.0, 1e-12);
}

}  // namespace
}  // namespace kinsim::metrics

namespace kinsim {
namespace {

// Eigen splits a long product into partial sums by the CPU's L1 size, which it reads at run
// time: PCL's Umeyama fit (3 x N by N x 3) summed differently on a 48 KiB-L1 CPU than on a
// 32 KiB one, and every point-to-point ICP moved. The tests' main pins the sizes as kinsim's does.
TEST(Numerics, EigenBlocksLongProductsByThePinnedCacheSizes) {
  EXPECT_EQ(Eigen::l1CacheSize(), 32 << 10);
  EXPECT_EQ(Eigen::l2CacheSize(), 1 << 20);
  EXPECT_EQ(Eigen::l3CacheSize(), 32 << 20);
  Eigen::MatrixXd a(3, 20000), b(20000, 3);
  uint64_t x = 88172645463325252ull;
  auto next = [&x] {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return static_cast<double>(x >> 11) / 9007199254740992.0 - 0.5;
  };
  for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = next();
  for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = next();
  const Eigen::Matrix3d pinned = a * b;
  Eigen::setCpuCacheSizes(48 << 10, 1 << 20, 32 << 20);  // an AMD Zen 5 / Intel Ice Lake L1
  const Eigen::Matrix3d other = a * b;
  PinNumerics();
  const Eigen::Matrix3d again = a * b;
  EXPECT_TRUE((pinned.array() == again.array()).all());
  EXPECT_FALSE((pinned.array() == other.array()).all()) << "the product no longer depends on the L1 size";
  EXPECT_TRUE(pinned.isApprox(other, 1e-12));
}

}  // namespace
}  // namespace kinsim

namespace kinsim {
namespace {

/// Points on a 1 cm grid of the plane z = `z`, x in [0, nx) cm and y in [0, 100) cm.
std::vector<Eigen::Vector3f> PlaneGrid(int nx, float z) {
  std::vector<Eigen::Vector3f> p;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < 100; ++j) p.emplace_back(0.01f * i, 0.01f * j, z);
  return p;
}

// A plane shifted by 5 mm: every distance is 5 mm, all within 1 cm, none within 2 mm.
TEST(SurfaceScore, APlaneShiftedByFiveMillimetres) {
  const auto truth = PlaneGrid(100, 0.f), shifted = PlaneGrid(100, 0.005f);
  const metrics::SurfaceResult at_1cm = metrics::ScoreSurface(shifted, truth, 0.01);
  EXPECT_NEAR(at_1cm.accuracy_m, 0.005, 1e-6);
  EXPECT_NEAR(at_1cm.completeness_m, 0.005, 1e-6);
  EXPECT_NEAR(at_1cm.chamfer_l1_m, 0.005, 1e-6);
  EXPECT_EQ(at_1cm.precision, 1.0);
  EXPECT_EQ(at_1cm.recall, 1.0);
  EXPECT_EQ(at_1cm.fscore, 1.0);
  const metrics::SurfaceResult at_2mm = metrics::ScoreSurface(shifted, truth, 0.002);
  EXPECT_EQ(at_2mm.precision, 0.0);
  EXPECT_EQ(at_2mm.recall, 0.0);
  EXPECT_EQ(at_2mm.fscore, 0.0);
}

// Half the plane reconstructed, 5 mm off: precision 1, recall 1/2 (the next true column is
// sqrt(10^2 + 5^2) = 11.2 mm from the reconstruction), F = 2/3; completeness by hand.
TEST(SurfaceScore, HalfThePlaneByHand) {
  const auto truth = PlaneGrid(100, 0.f), half = PlaneGrid(50, 0.005f);
  const metrics::SurfaceResult r = metrics::ScoreSurface(half, truth, 0.01);
  EXPECT_EQ(r.precision, 1.0);
  EXPECT_DOUBLE_EQ(r.recall, 0.5);
  EXPECT_NEAR(r.fscore, 2.0 / 3.0, 1e-12);
  double completeness = 50 * 0.005;  // the covered columns, then the k-th column beyond
  for (int k = 1; k <= 50; ++k) completeness += std::sqrt(0.01 * k * 0.01 * k + 0.005 * 0.005);
  EXPECT_NEAR(r.completeness_m, completeness / 100, 1e-6);
  EXPECT_NEAR(r.accuracy_m, 0.005, 1e-6);
}

TEST(SurfaceScore, EmptySidesAndBadTau) {
  const auto truth = PlaneGrid(10, 0.f);
  const metrics::SurfaceResult r = metrics::ScoreSurface({}, truth, 0.01);
  EXPECT_TRUE(std::isnan(r.accuracy_m));
  EXPECT_TRUE(std::isnan(r.completeness_m));
  EXPECT_EQ(r.fscore, 0.0);
  EXPECT_THROW(metrics::ScoreSurface(truth, truth, 0.0), InputError);
}

/// A square of side `n` cm in the plane z = `z` from (0, 0), two triangles per 1 cm cell,
/// counter-clockwise seen from +z.
void SquareMesh(int n, float z, std::vector<Eigen::Vector3f>* v, std::vector<Eigen::Vector3i>* t) {
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) v->emplace_back(0.01f * i, 0.01f * j, z);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      t->emplace_back(a, b, d), t->emplace_back(a, d, c);
    }
}

/// Samples of the plane z = 0 every `step` m over [x0, x1) x [0, 0.5], normals `normal`.
metrics::SurfaceSamples PlaneSamples(float x0, float x1, float step, const Eigen::Vector3f& normal) {
  metrics::SurfaceSamples s;
  s.spacing = step;
  for (float x = x0; x < x1 - 1e-6f; x += step)
    for (float y = 0; y < 0.5f + step / 2; y += step) s.points.emplace_back(x, y, 0.f), s.normals.push_back(normal);
  return s;
}

// A mesh 5 mm above sparse samples of its plane: every vertex is 5 mm from the samples' disks
// (a point-to-point distance would add the spacing), every sample 5 mm from the triangles
// (though the vertices are 1 cm apart), normals agree.
TEST(MeshScore, AMeshFiveMillimetresAboveSparseSamples) {
  std::vector<Eigen::Vector3f> v;
  std::vector<Eigen::Vector3i> t;
  SquareMesh(50, 0.005f, &v, &t);
  metrics::SurfaceSamples truth = PlaneSamples(0.0035f, 0.5f, 0.007f, Eigen::Vector3f::UnitZ());
  truth.spacing = 0.008f;  // disks reaching the mesh's corners (7.2 mm from the nearest sample)
  const metrics::SurfaceDistances d = metrics::MeshDistances(v, t, truth);
  ASSERT_EQ(d.to_truth.size(), v.size());
  ASSERT_EQ(d.to_reconstruction.size(), truth.points.size());
  for (const double x : d.to_truth) ASSERT_NEAR(x, 0.005, 1e-6);
  for (const double x : d.to_reconstruction) ASSERT_NEAR(x, 0.005, 1e-6);
  EXPECT_NEAR(d.normal_consistency, 1.0, 1e-6);
  const metrics::SurfaceResult r = metrics::ScoreDistances(d, 0.01);
  EXPECT_NEAR(r.accuracy_m, 0.005, 1e-6);
  EXPECT_EQ(r.fscore, 1.0);
  EXPECT_EQ(metrics::ScoreDistances(d, 0.004).fscore, 0.0);
}

// Samples reaching 10 cm beyond the mesh's edge: a sample k mm past it is k mm from the mesh
// (its nearest vertex's triangles); vertices over the samples score 0, and a sample's normal
// turned 60 degrees halves its consistency.
TEST(MeshScore, SamplesBeyondTheEdgeAndTurnedNormals) {
  std::vector<Eigen::Vector3f> v;
  std::vector<Eigen::Vector3i> t;
  SquareMesh(50, 0.f, &v, &t);  // x in [0, 0.5]
  const metrics::SurfaceSamples truth = PlaneSamples(0.4f, 0.6f, 0.005f, Eigen::Vector3f::UnitZ());
  const metrics::SurfaceDistances d = metrics::MeshDistances(v, t, truth);
  for (size_t i = 0; i < truth.points.size(); ++i)
    ASSERT_NEAR(d.to_reconstruction[i], std::max(0.f, truth.points[i].x() - 0.5f), 1e-6) << truth.points[i].transpose();
  // Vertices at x <= 0.4 lie beyond the samples' first column (x = 0.4, disks of 5 mm): a
  // vertex at x = 0.4 - k cm is k cm - 5 mm off.
  for (size_t i = 0; i < v.size(); ++i)
    ASSERT_NEAR(d.to_truth[i], std::max(0.f, 0.4f - v[i].x() - 0.005f), 1e-5) << v[i].transpose();
  const Eigen::Vector3f turned(std::sin(M_PI / 3), 0, std::cos(M_PI / 3));
  const metrics::SurfaceSamples tilted = PlaneSamples(0.4f, 0.6f, 0.005f, turned);
  const metrics::SurfaceDistances e = metrics::MeshDistances(v, t, tilted);
  EXPECT_NEAR(e.normal_consistency, 0.5, 1e-6);
  EXPECT_THROW(metrics::MeshDistances(v, {{0, 1, static_cast<int>(v.size())}}, truth), InputError);
  EXPECT_TRUE(std::isnan(metrics::MeshDistances({}, {}, truth).normal_consistency));
}

// One object's mask: identical masks score IoU 1 and boundary F 1; a 10 x 10 square shifted
// 2 px sideways, at a 1 px tolerance: of its 36 boundary pixels the 9 of its top row and the 9
// of its bottom row on (or 1 px from) the truth's, and the two of its left side next to those
// rows, are matched: P = R = 20 / 36, F = 5 / 9; IoU 80 / 120;
// 20 % over and 20 % under, area error 0. A mask twice the truth's area is +100 %.
TEST(Mask, IouBoundaryFAndTheAreaErrorByHand) {
  const int w = 30, h = 30;
  auto square = [&](int x0, int y0, int side_x, int side_y) {
    std::vector<uint8_t> m(w * h, 0);
    for (int v = y0; v < y0 + side_y; ++v)
      for (int u = x0; u < x0 + side_x; ++u) m[v * w + u] = 1;
    return m;
  };
  const auto truth = square(5, 5, 10, 10);
  using metrics::MaskResult;
  using metrics::ScoreMask;
  const MaskResult same = ScoreMask(truth, truth, w, h, 1.0);
  EXPECT_DOUBLE_EQ(same.iou, 1);
  EXPECT_DOUBLE_EQ(same.boundary_f, 1);
  EXPECT_DOUBLE_EQ(same.area_error, 0);
  const MaskResult shifted = ScoreMask(truth, square(7, 5, 10, 10), w, h, 1.0);
  EXPECT_DOUBLE_EQ(shifted.boundary_f, 20.0 / 36.0);
  EXPECT_DOUBLE_EQ(shifted.iou, 80.0 / 120.0);
  EXPECT_DOUBLE_EQ(shifted.over, 0.2);
  EXPECT_DOUBLE_EQ(shifted.under, 0.2);
  EXPECT_DOUBLE_EQ(shifted.area_error, 0);
  EXPECT_GT(ScoreMask(truth, square(7, 5, 10, 10), w, h, 2.0).boundary_f, 0.9);  // within 2 px: matched
  const MaskResult twice = ScoreMask(truth, square(5, 5, 20, 10), w, h, 1.0);
  EXPECT_DOUBLE_EQ(twice.area_error, 1.0);
  EXPECT_DOUBLE_EQ(twice.over, 1.0);
  EXPECT_DOUBLE_EQ(twice.under, 0.0);
  EXPECT_DOUBLE_EQ(ScoreMask(truth, std::vector<uint8_t>(w * h, 0), w, h, 1.0).boundary_f, 0);
}

}  // namespace
}  // namespace kinsim
