#pragma once
/// Scoring functions of METRICS.md: results against ground truth, nothing else. Keys and
/// directions of every metric the reports use are in MetricDirection().

#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

namespace kinsim::metrics {

// ---------------------------------------------------------------- planes (Hoover et al. 1996)

struct HooverResult {
  int correct = 0, over = 0, under = 0, missed = 0, noise = 0;
  std::vector<std::pair<int, int>> correct_pairs;  // (gt region id, found region id)
};

/// Hoover's region comparison at tolerance T in (0.5, 1]: `gt` and `found` hold a region id
/// per pixel (0 = none), same size. Correct: O >= T|m| and O >= T|n|; then over- and
/// under-segmentations; the rest of the GT regions are missed and of the found ones noise.
HooverResult Hoover(const std::vector<int>& gt, const std::vector<int>& found, double tolerance = 0.8);

/// Angle between two plane normals, sign-agnostic (deg).
double NormalAngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);
/// Offset error of two planes (n, d), n unit: |d_a - d_b| once both normals point the same way (m).
double PlaneOffsetError(const Eigen::Vector4d& a, const Eigen::Vector4d& b);

// ---------------------------------------------------------------- objects (instance segmentation)

struct SegmentationResult {
  std::vector<double> iou_per_gt;  // best IoU of each GT object (gt ids 1..n in order)
  std::vector<int> best_of_gt;     // found id of that best match, 0 = none
  double mean_iou = 0;             // over GT objects; NaN when there is none
  int tp = 0, fp = 0, fn = 0;      // matches at IoU > 0.5
  double pq = 0, sq = 0, rq = 0;   // panoptic quality = sq * rq; 1 when both sides are empty
  double f_os = 0, f_us = 0;       // Richtsfeld over/under-segmentation; 0 without GT
};

/// Instance segmentation scores. `gt` holds 1..num_gt per pixel (0 = not an object),
/// `found` 1..num_found (0 = unassigned), same size.
SegmentationResult ScoreSegmentation(const std::vector<int>& gt,
                                     int num_gt,
                                     const std::vector<int>& found,
                                     int num_found);

// ---------------------------------------------------------------- one object's mask (seed 002)

/// A found mask against the true one (same size, nonzero = in): IoU, the boundary F-measure of
/// the DAVIS benchmark (Perazzi et al. 2016: boundary pixels, those with a 4-neighbour outside
/// the mask or on the image border, matched within `tolerance_px`; F = 2PR / (P + R), 1 when
/// both boundaries are empty), and the seed-002 paper's area error (template area - real area)
/// / real area, split into its over-segmentation (found outside the truth) and
/// under-segmentation (truth not found) shares, both over the real area.
struct MaskResult {
  double iou = 0;
  double boundary_f = 0;
  double area_error = 0;  // signed: over - under
  double over = 0, under = 0;
};
MaskResult ScoreMask(const std::vector<uint8_t>& truth, const std::vector<uint8_t>& found, int width, int height,
                     double tolerance_px);

// ---------------------------------------------------------------- pose

/// Geodesic rotation error arccos((tr(Ra^T Rb) - 1) / 2) (deg).
double RotationErrorDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);
double TranslationError(const Eigen::Vector3d& a, const Eigen::Vector3d& b);
/// ADD: mean |T_est x - T_gt x| over the model points (m); NaN for no points.
double Add(const std::vector<Eigen::Vector3d>& model, const Eigen::Isometry3d& est, const Eigen::Isometry3d& gt);
/// ADD-S: mean distance from each T_est x to the nearest T_gt y (m); NaN for no points.
double Adds(const std::vector<Eigen::Vector3d>& model, const Eigen::Isometry3d& est, const Eigen::Isometry3d& gt);
/// |est - gt| / |gt|; NaN when gt is 0.
double RelativeError(double est, double gt);

// ---------------------------------------------------------------- detection (2D boxes)

struct Box {
  double x = 0, y = 0, width = 0, height = 0;
};
double BoxIou(const Box& a, const Box& b);

struct DetectionResult {
  int tp = 0, fp = 0, fn = 0;
  double mean_iou = 0;  // of the matched pairs; NaN without a match
  double precision = 0, recall = 0;  // 1 when the denominator is 0
};
/// Greedy one-to-one matching by decreasing IoU, a match when IoU >= threshold.
DetectionResult MatchDetections(const std::vector<Box>& gt, const std::vector<Box>& found, double iou_threshold = 0.5);

// ---------------------------------------------------------------- trajectories

/// RMSE of est against gt over the frames where valid[i] (m); NaN when none is valid.
double TrajectoryRmse(const std::vector<Eigen::Vector3d>& est,
                      const std::vector<Eigen::Vector3d>& gt,
                      const std::vector<bool>& valid);
/// Jitter: RMS of the second difference of (est - gt) over consecutive valid triples
/// (m/frame^2); NaN when there is no such triple.
double Jitter(const std::vector<Eigen::Vector3d>& est,
              const std::vector<Eigen::Vector3d>& gt,
              const std::vector<bool>& valid);

// ---------------------------------------------------------------- multi-object tracking

struct MotFrame {
  std::vector<int> gt_ids;
  std::vector<Eigen::Vector3d> gt;
  std::vector<int> est_ids;
  std::vector<Eigen::Vector3d> est;
};

struct MotResult {
  int gt = 0, fn = 0, fp = 0, idsw = 0, matches = 0;
  double mota = 0;    // 1 - (FN + FP + IDSW) / GT; NaN without GT
  double motp_m = 0;  // mean matched distance; NaN without a match
  double idf1 = 0;    // 2 IDTP / (2 IDTP + IDFP + IDFN); 1 when both sides are empty
  double hota = 0;    // mean over alpha = 0.05..0.95 of sqrt(DetA AssA), similarity 1 - d / max_distance
};

/// CLEAR MOT (matches kept from frame to frame while within max_distance_m, the rest by
/// minimum-distance assignment), IDF1 (global track assignment) and HOTA.
MotResult ScoreMot(const std::vector<MotFrame>& frames, double max_distance_m);

/// Minimum-cost assignment of rows to columns (Hungarian); cost[r][c], rows and columns may
/// differ in number. Returns the column of each row or -1.
std::vector<int> AssignMinCost(const std::vector<std::vector<double>>& cost);

// ---------------------------------------------------------------- surfaces (seed 001)

struct SurfaceResult {
  double accuracy_m = 0;      // mean distance from a reconstructed point to the true surface
  double completeness_m = 0;  // mean distance from a true point to the reconstruction
  double chamfer_l1_m = 0;    // (accuracy + completeness) / 2
  double precision = 0;       // share of reconstructed points within tau of the true surface
  double recall = 0;          // share of true points within tau of the reconstruction
  double fscore = 0;          // 2 P R / (P + R), 0 when both are 0 (Tanks and Temples)
};

/// Each side's distances to the other: what SurfaceResult summarises at a threshold.
struct SurfaceDistances {
  std::vector<double> to_truth;           // per reconstructed point (a mesh's vertices)
  std::vector<double> to_reconstruction;  // per true point
  std::vector<int> nearest_truth;         // per reconstructed point: its nearest true point
  /// Mean |cos| between a point's normal and its nearest counterpart's, over both sides' points
  /// (1 = every normal agrees; NaN without normals or with a side empty).
  double normal_consistency = std::numeric_limits<double>::quiet_NaN();
};

/// The summary at distance threshold tau (m, > 0). With either side empty: distances NaN, rates 0.
SurfaceResult ScoreDistances(const SurfaceDistances& distances, double tau);

/// A reconstruction against the true surface, both as points sampled on them (the truth
/// restricted to what the sensors could see), at distance threshold tau (m, > 0): distances to
/// the exact nearest point.
SurfaceResult ScoreSurface(const std::vector<Eigen::Vector3f>& reconstructed, const std::vector<Eigen::Vector3f>& truth,
                           double tau);

/// The true surface as oriented samples (the ideal depth pixels the sensors saw, thinned to one
/// per cell of `spacing`): each stands for a disk of that radius in its tangent plane.
struct SurfaceSamples {
  std::vector<Eigen::Vector3f> points, normals;  // normals unit
  float spacing = 0.005f;
};

/// The closest point to p on triangle (a, b, c) (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3f ClosestOnTriangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                                  const Eigen::Vector3f& c);

/// A triangle mesh against the true surface. A vertex's distance is to the nearest sample's
/// disk: its distance to the sample's tangent plane, plus how far it lies beyond the disk's rim
/// along it (exact for flat parts however sparse the samples; a point-to-point distance would
/// add up to the spacing). A sample's distance is to the mesh: the nearest of the triangles
/// around its nearest vertex. Normals: the samples', and the mesh's area-weighted vertex
/// normals. A vertex no triangle uses is scored by its distance alone.
SurfaceDistances MeshDistances(const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector3i>& triangles,
                               const SurfaceSamples& truth);

// ---------------------------------------------------------------- keys

/// Which way a metric improves. Each task's keys, with their direction, unit and whether the
/// regression gate compares them, are in its spec (apps/tasks.h, `kinsim list metrics`).
enum class Direction { kLower, kHigher };

}  // namespace kinsim::metrics
