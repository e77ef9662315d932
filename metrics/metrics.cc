#include "metrics/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "algorithms/buckets.h"
#include "core/check.h"
#include "core/vertex_normals.h"

namespace kinsim::metrics {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRadToDeg = 180.0 / M_PI;

/// Region sizes and pairwise overlaps of two label images.
struct Overlaps {
  std::map<int, long> gt_size, found_size;
  std::map<std::pair<int, int>, long> overlap;  // (gt, found), both non-zero
};
Overlaps CountOverlaps(const std::vector<int>& gt, const std::vector<int>& found) {
  KINSIM_DEMAND(gt.size() == found.size());
  Overlaps o;
  for (size_t i = 0; i < gt.size(); ++i) {
    if (gt[i]) ++o.gt_size[gt[i]];
    if (found[i]) ++o.found_size[found[i]];
    if (gt[i] && found[i]) ++o.overlap[{gt[i], found[i]}];
  }
  return o;
}
}  // namespace

HooverResult Hoover(const std::vector<int>& gt, const std::vector<int>& found, double tolerance) {
  KINSIM_DEMAND(tolerance > 0.5 && tolerance <= 1.0);
  const Overlaps o = CountOverlaps(gt, found);
  HooverResult r;
  std::set<int> gt_used, found_used;
  for (const auto& [key, count] : o.overlap) {
    const auto [m, n] = key;
    if (count >= tolerance * o.gt_size.at(m) && count >= tolerance * o.found_size.at(n)) {
      ++r.correct;
      r.correct_pairs.push_back({m, n});
      gt_used.insert(m);
      found_used.insert(n);
    }
  }
  // Over-segmentation: GT region m covered by several found regions each mostly inside m.
  for (const auto& [m, size_m] : o.gt_size) {
    if (gt_used.count(m)) continue;
    long sum = 0;
    std::vector<int> parts;
    for (const auto& [key, count] : o.overlap)
      if (key.first == m && !found_used.count(key.second) && count >= tolerance * o.found_size.at(key.second))
        sum += count, parts.push_back(key.second);
    if (parts.size() >= 2 && sum >= tolerance * size_m) {
      ++r.over;
      gt_used.insert(m);
      found_used.insert(parts.begin(), parts.end());
    }
  }
  // Under-segmentation: found region n covering several GT regions each mostly inside n.
  for (const auto& [n, size_n] : o.found_size) {
    if (found_used.count(n)) continue;
    long sum = 0;
    std::vector<int> parts;
    for (const auto& [key, count] : o.overlap)
      if (key.second == n && !gt_used.count(key.first) && count >= tolerance * o.gt_size.at(key.first))
        sum += count, parts.push_back(key.first);
    if (parts.size() >= 2 && sum >= tolerance * size_n) {
      ++r.under;
      found_used.insert(n);
      gt_used.insert(parts.begin(), parts.end());
    }
  }
  r.missed = static_cast<int>(o.gt_size.size() - gt_used.size());
  r.noise = static_cast<int>(o.found_size.size() - found_used.size());
  return r;
}

double NormalAngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = std::abs(a.normalized().dot(b.normalized()));
  return std::acos(std::min(1.0, c)) * kRadToDeg;
}

double PlaneOffsetError(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  const double sign = a.head<3>().dot(b.head<3>()) >= 0 ? 1.0 : -1.0;
  return std::abs(a[3] - sign * b[3]);
}

SegmentationResult ScoreSegmentation(const std::vector<int>& gt, int num_gt, const std::vector<int>& found,
                                     int num_found) {
  const Overlaps o = CountOverlaps(gt, found);
  SegmentationResult r;
  r.iou_per_gt.assign(num_gt, 0.0);
  r.best_of_gt.assign(num_gt, 0);
  std::vector<int> largest_overlap_of_gt(num_gt, 0);
  std::vector<long> largest_count(num_gt, 0);
  std::vector<char> found_matched(num_found + 1, 0);
  double iou_tp = 0;
  for (const auto& [key, count] : o.overlap) {
    const auto [m, n] = key;
    KINSIM_DEMAND(m >= 1 && m <= num_gt && n >= 1 && n <= num_found);
    const double iou = static_cast<double>(count) / (o.gt_size.at(m) + o.found_size.at(n) - count);
    if (iou > r.iou_per_gt[m - 1]) r.iou_per_gt[m - 1] = iou, r.best_of_gt[m - 1] = n;
    if (count > largest_count[m - 1]) largest_count[m - 1] = count, largest_overlap_of_gt[m - 1] = n;
    if (iou > 0.5) {  // at most one such pair per region
      ++r.tp;
      iou_tp += iou;
      found_matched[n] = 1;
    }
  }
  r.fn = num_gt - r.tp;
  r.fp = num_found - r.tp;
  double sum_iou = 0;
  long sum_gt = 0, sum_best = 0, sum_extra = 0;
  for (int m = 1; m <= num_gt; ++m) {
    sum_iou += r.iou_per_gt[m - 1];
    const auto it = o.gt_size.find(m);
    const long size = it == o.gt_size.end() ? 0 : it->second;
    sum_gt += size;
    sum_best += largest_count[m - 1];
    if (largest_overlap_of_gt[m - 1]) sum_extra += o.found_size.at(largest_overlap_of_gt[m - 1]) - largest_count[m - 1];
  }
  r.mean_iou = num_gt > 0 ? sum_iou / num_gt : kNaN;
  const double denominator = r.tp + 0.5 * r.fp + 0.5 * r.fn;
  r.sq = r.tp > 0 ? iou_tp / r.tp : 0.0;
  r.rq = denominator > 0 ? r.tp / denominator : 1.0;
  r.pq = denominator > 0 ? iou_tp / denominator : 1.0;
  if (denominator == 0) r.sq = 1.0;
  r.f_os = sum_gt > 0 ? 1.0 - static_cast<double>(sum_best) / sum_gt : 0.0;
  r.f_us = sum_gt > 0 ? static_cast<double>(sum_extra) / sum_gt : 0.0;
  return r;
}

double RotationErrorDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = std::clamp(((a.transpose() * b).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * kRadToDeg;
}

double TranslationError(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (a - b).norm(); }

double Add(const std::vector<Eigen::Vector3d>& model, const Eigen::Isometry3d& est, const Eigen::Isometry3d& gt) {
  if (model.empty()) return kNaN;
  double sum = 0;
  for (const auto& x : model) sum += (est * x - gt * x).norm();
  return sum / model.size();
}

double Adds(const std::vector<Eigen::Vector3d>& model, const Eigen::Isometry3d& est, const Eigen::Isometry3d& gt) {
  if (model.empty()) return kNaN;
  std::vector<Eigen::Vector3d> target(model.size());
  for (size_t i = 0; i < model.size(); ++i) target[i] = gt * model[i];
  double sum = 0;
  for (const auto& x : model) {
    const Eigen::Vector3d p = est * x;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& y : target) best = std::min(best, (p - y).squaredNorm());
    sum += std::sqrt(best);
  }
  return sum / model.size();
}

double RelativeError(double est, double gt) { return gt == 0 ? kNaN : std::abs(est - gt) / std::abs(gt); }

double BoxIou(const Box& a, const Box& b) {
  const double x0 = std::max(a.x, b.x), y0 = std::max(a.y, b.y);
  const double x1 = std::min(a.x + a.width, b.x + b.width), y1 = std::min(a.y + a.height, b.y + b.height);
  const double inter = std::max(0.0, x1 - x0) * std::max(0.0, y1 - y0);
  const double uni = a.width * a.height + b.width * b.height - inter;
  return uni > 0 ? inter / uni : 0.0;
}

DetectionResult MatchDetections(const std::vector<Box>& gt, const std::vector<Box>& found, double iou_threshold) {
  struct Pair {
    double iou;
    int g, f;
  };
  std::vector<Pair> pairs;
  for (size_t g = 0; g < gt.size(); ++g)
    for (size_t f = 0; f < found.size(); ++f) {
      const double iou = BoxIou(gt[g], found[f]);
      if (iou >= iou_threshold && iou > 0) pairs.push_back({iou, static_cast<int>(g), static_cast<int>(f)});
    }
  std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.iou > b.iou; });
  std::vector<char> g_used(gt.size(), 0), f_used(found.size(), 0);
  DetectionResult r;
  double sum = 0;
  for (const auto& p : pairs) {
    if (g_used[p.g] || f_used[p.f]) continue;
    g_used[p.g] = f_used[p.f] = 1;
    ++r.tp;
    sum += p.iou;
  }
  r.fp = static_cast<int>(found.size()) - r.tp;
  r.fn = static_cast<int>(gt.size()) - r.tp;
  r.mean_iou = r.tp > 0 ? sum / r.tp : kNaN;
  r.precision = found.empty() ? 1.0 : static_cast<double>(r.tp) / found.size();
  r.recall = gt.empty() ? 1.0 : static_cast<double>(r.tp) / gt.size();
  return r;
}

double TrajectoryRmse(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& gt,
                      const std::vector<bool>& valid) {
  KINSIM_DEMAND(est.size() == gt.size() && gt.size() == valid.size());
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < est.size(); ++i)
    if (valid[i]) sum += (est[i] - gt[i]).squaredNorm(), ++n;
  return n > 0 ? std::sqrt(sum / n) : kNaN;
}

double Jitter(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& gt,
              const std::vector<bool>& valid) {
  KINSIM_DEMAND(est.size() == gt.size() && gt.size() == valid.size());
  double sum = 0;
  int n = 0;
  for (size_t i = 1; i + 1 < est.size(); ++i) {
    if (!valid[i - 1] || !valid[i] || !valid[i + 1]) continue;
    const Eigen::Vector3d e0 = est[i - 1] - gt[i - 1], e1 = est[i] - gt[i], e2 = est[i + 1] - gt[i + 1];
    sum += (e2 - 2 * e1 + e0).squaredNorm();
    ++n;
  }
  return n > 0 ? std::sqrt(sum / n) : kNaN;
}

std::vector<int> AssignMinCost(const std::vector<std::vector<double>>& cost) {
  const int rows = static_cast<int>(cost.size());
  if (rows == 0) return {};
  const int cols = static_cast<int>(cost[0].size());
  if (cols == 0) return std::vector<int>(rows, -1);
  // Square it with zero-cost dummies; Jonker-Volgenant style Hungarian with potentials.
  const int n = std::max(rows, cols);
  const double inf = std::numeric_limits<double>::infinity();
  auto c = [&](int r, int k) { return r < rows && k < cols ? cost[r][k] : 0.0; };
  std::vector<double> u(n + 1, 0), v(n + 1, 0);
  std::vector<int> p(n + 1, 0), way(n + 1, 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(n + 1, inf);
    std::vector<char> used(n + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double cur = c(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) minv[j] = cur, way[j] = j0;
        if (minv[j] < delta) delta = minv[j], j1 = j;
      }
      for (int j = 0; j <= n; ++j) {
        if (used[j]) u[p[j]] += delta, v[j] -= delta;
        else minv[j] -= delta;
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0);
  }
  std::vector<int> out(rows, -1);
  for (int j = 1; j <= n; ++j)
    if (p[j] >= 1 && p[j] <= rows && j <= cols) out[p[j] - 1] = j - 1;
  return out;
}

namespace {

/// Pairs (gt index, est index) of one frame matched by minimum distance within max_d,
/// keeping the pairs in `keep` (gt id -> est id) that are still within max_d.
std::vector<std::pair<int, int>> MatchFrame(const MotFrame& f, double max_d, const std::map<int, int>& keep) {
  std::vector<std::pair<int, int>> pairs;
  std::vector<char> g_used(f.gt.size(), 0), e_used(f.est.size(), 0);
  for (size_t g = 0; g < f.gt.size(); ++g) {
    const auto it = keep.find(f.gt_ids[g]);
    if (it == keep.end()) continue;
    for (size_t e = 0; e < f.est.size(); ++e)
      if (!e_used[e] && f.est_ids[e] == it->second && (f.gt[g] - f.est[e]).norm() <= max_d) {
        pairs.push_back({static_cast<int>(g), static_cast<int>(e)});
        g_used[g] = e_used[e] = 1;
      }
  }
  std::vector<int> gi, ei;
  for (size_t g = 0; g < f.gt.size(); ++g)
    if (!g_used[g]) gi.push_back(static_cast<int>(g));
  for (size_t e = 0; e < f.est.size(); ++e)
    if (!e_used[e]) ei.push_back(static_cast<int>(e));
  if (gi.empty() || ei.empty()) return pairs;
  const double big = 1e6;
  std::vector<std::vector<double>> cost(gi.size(), std::vector<double>(ei.size()));
  for (size_t a = 0; a < gi.size(); ++a)
    for (size_t b = 0; b < ei.size(); ++b) {
      const double d = (f.gt[gi[a]] - f.est[ei[b]]).norm();
      cost[a][b] = d <= max_d ? d : big;
    }
  const std::vector<int> assign = AssignMinCost(cost);
  for (size_t a = 0; a < gi.size(); ++a)
    if (assign[a] >= 0 && cost[a][assign[a]] < big) pairs.push_back({gi[a], ei[assign[a]]});
  return pairs;
}

}  // namespace

MotResult ScoreMot(const std::vector<MotFrame>& frames, double max_distance_m) {
  KINSIM_DEMAND(max_distance_m > 0);
  MotResult r;
  int est_total = 0;
  double dist_sum = 0;
  std::map<int, int> last_match;  // gt id -> est id
  std::map<std::pair<int, int>, int> co_matched;  // IDF1: frames (gt id, est id) are within max_d
  std::map<int, int> gt_count, est_count;
  for (const auto& f : frames) {
    KINSIM_DEMAND(f.gt.size() == f.gt_ids.size() && f.est.size() == f.est_ids.size());
    r.gt += static_cast<int>(f.gt.size());
    est_total += static_cast<int>(f.est.size());
    for (int id : f.gt_ids) ++gt_count[id];
    for (int id : f.est_ids) ++est_count[id];
    for (size_t g = 0; g < f.gt.size(); ++g)
      for (size_t e = 0; e < f.est.size(); ++e)
        if ((f.gt[g] - f.est[e]).norm() <= max_distance_m) ++co_matched[{f.gt_ids[g], f.est_ids[e]}];
    const auto pairs = MatchFrame(f, max_distance_m, last_match);
    for (const auto& [g, e] : pairs) {
      const int gid = f.gt_ids[g], eid = f.est_ids[e];
      const auto it = last_match.find(gid);
      if (it != last_match.end() && it->second != eid) ++r.idsw;
      last_match[gid] = eid;
      dist_sum += (f.gt[g] - f.est[e]).norm();
    }
    r.matches += static_cast<int>(pairs.size());
  }
  r.fn = r.gt - r.matches;
  r.fp = est_total - r.matches;
  r.mota = r.gt > 0 ? 1.0 - static_cast<double>(r.fn + r.fp + r.idsw) / r.gt : kNaN;
  r.motp_m = r.matches > 0 ? dist_sum / r.matches : kNaN;

  // IDF1: one-to-one assignment of GT tracks to estimated tracks maximizing IDTP.
  std::vector<int> gids, eids;
  for (const auto& [id, n] : gt_count) gids.push_back(id);
  for (const auto& [id, n] : est_count) eids.push_back(id);
  double idtp = 0;
  if (!gids.empty() && !eids.empty()) {
    std::vector<std::vector<double>> cost(gids.size(), std::vector<double>(eids.size(), 0));
    for (size_t a = 0; a < gids.size(); ++a)
      for (size_t b = 0; b < eids.size(); ++b) {
        const auto it = co_matched.find({gids[a], eids[b]});
        cost[a][b] = it == co_matched.end() ? 0 : -it->second;
      }
    const auto assign = AssignMinCost(cost);
    for (size_t a = 0; a < gids.size(); ++a)
      if (assign[a] >= 0) idtp -= cost[a][assign[a]];
  }
  const double idfn = r.gt - idtp, idfp = est_total - idtp;
  r.idf1 = (2 * idtp + idfp + idfn) > 0 ? 2 * idtp / (2 * idtp + idfp + idfn) : 1.0;

  // HOTA with similarity S = 1 - d / max_d, per-frame assignment maximizing S.
  double hota_sum = 0;
  int alphas = 0;
  for (int k = 1; k <= 19; ++k, ++alphas) {
    const double alpha = 0.05 * k;
    int tp = 0;
    std::map<std::pair<int, int>, int> tpa;
    std::vector<std::pair<int, int>> tp_pairs;
    for (const auto& f : frames) {
      if (f.gt.empty() || f.est.empty()) continue;
      std::vector<std::vector<double>> cost(f.gt.size(), std::vector<double>(f.est.size()));
      for (size_t g = 0; g < f.gt.size(); ++g)
        for (size_t e = 0; e < f.est.size(); ++e)
          cost[g][e] = -std::max(0.0, 1.0 - (f.gt[g] - f.est[e]).norm() / max_distance_m);
      const auto assign = AssignMinCost(cost);
      for (size_t g = 0; g < f.gt.size(); ++g)
        if (assign[g] >= 0 && -cost[g][assign[g]] >= alpha - 1e-12) {
          ++tp;
          const std::pair<int, int> key{f.gt_ids[g], f.est_ids[assign[g]]};
          ++tpa[key];
          tp_pairs.push_back(key);
        }
    }
    const int fn = r.gt - tp, fp = est_total - tp;
    const double det_a = (tp + fn + fp) > 0 ? static_cast<double>(tp) / (tp + fn + fp) : 1.0;
    double ass_sum = 0;
    for (const auto& key : tp_pairs) {
      const int t = tpa[key];
      ass_sum += static_cast<double>(t) / (gt_count[key.first] + est_count[key.second] - t);
    }
    const double ass_a = tp > 0 ? ass_sum / tp : (r.gt == 0 && est_total == 0 ? 1.0 : 0.0);
    hota_sum += std::sqrt(det_a * ass_a);
  }
  r.hota = hota_sum / alphas;
  return r;
}

namespace {

/// A grid over `to` for nearest-neighbour queries: cells of tau, but no more than about 200
/// along the longest side (a room at 1 cm would need 1e8 cells); and the squared reach within
/// which every query from `from` finds its nearest (the diagonal of both clouds' bounds).
float BuildGrid(const std::vector<Eigen::Vector3f>& from, const std::vector<Eigen::Vector3f>& to, double tau,
                algorithms::BucketGrid* grid) {
  Eigen::Vector3f lo = to[0], hi = to[0];
  for (const auto& p : to) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const float cell = std::max(static_cast<float>(tau), (hi - lo).maxCoeff() / 200.f);
  grid->Build(to, std::max(cell, 1e-6f));
  for (const auto& p : from) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return 1.01f * (hi - lo).squaredNorm() + 1e-6f;
}

/// For each of `from`, the index of the nearest of `to` (exact, by buckets; in parallel).
std::vector<int> NearestIndices(const std::vector<Eigen::Vector3f>& from, const std::vector<Eigen::Vector3f>& to, double cell) {
  algorithms::BucketGrid grid;
  const float reach2 = BuildGrid(from, to, cell, &grid);
  std::vector<int> out(from.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, from.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) out[i] = grid.Nearest(from[i], reach2);
  });
  return out;
}


}  // namespace

SurfaceResult ScoreDistances(const SurfaceDistances& d, double tau) {
  KINSIM_THROW_UNLESS(std::isfinite(tau) && tau > 0, "surface score: tau must be a positive number (got ", tau, ")");
  SurfaceResult r;
  if (d.to_truth.empty() || d.to_reconstruction.empty()) {
    r.accuracy_m = r.completeness_m = r.chamfer_l1_m = kNaN;
    return r;
  }
  double sum = 0;
  size_t within = 0;
  for (const double x : d.to_truth) sum += x, within += x <= tau;
  r.accuracy_m = sum / d.to_truth.size();
  r.precision = static_cast<double>(within) / d.to_truth.size();
  sum = 0, within = 0;
  for (const double x : d.to_reconstruction) sum += x, within += x <= tau;
  r.completeness_m = sum / d.to_reconstruction.size();
  r.recall = static_cast<double>(within) / d.to_reconstruction.size();
  r.chamfer_l1_m = 0.5 * (r.accuracy_m + r.completeness_m);
  r.fscore = r.precision + r.recall > 0 ? 2 * r.precision * r.recall / (r.precision + r.recall) : 0;
  return r;
}

SurfaceResult ScoreSurface(const std::vector<Eigen::Vector3f>& reconstructed, const std::vector<Eigen::Vector3f>& truth,
                           double tau) {
  KINSIM_THROW_UNLESS(std::isfinite(tau) && tau > 0, "surface score: tau must be a positive number (got ", tau, ")");
  SurfaceDistances d;
  if (!reconstructed.empty() && !truth.empty()) {
    const auto distances = [&](const std::vector<Eigen::Vector3f>& from, const std::vector<Eigen::Vector3f>& to) {
      const std::vector<int> nearest = NearestIndices(from, to, tau);
      std::vector<double> out(from.size());
      for (size_t i = 0; i < from.size(); ++i) out[i] = (from[i] - to[nearest[i]]).cast<double>().norm();
      return out;
    };
    d.to_truth = distances(reconstructed, truth);
    d.to_reconstruction = distances(truth, reconstructed);
  }
  return ScoreDistances(d, tau);
}

SurfaceDistances MeshDistances(const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector3i>& triangles,
                               const SurfaceSamples& truth) {
  KINSIM_THROW_UNLESS(truth.normals.size() == truth.points.size(), "surface score: ", truth.points.size(), " samples with ",
                      truth.normals.size(), " normals");
  KINSIM_THROW_UNLESS(std::isfinite(truth.spacing) && truth.spacing > 0, "surface score: the samples' spacing must be positive");
  SurfaceDistances d;
  if (vertices.empty() || truth.points.empty()) return d;
  const size_t nv = vertices.size();
  // Each vertex's triangles (CSR) and its area-weighted normal.
  std::vector<int> start(nv + 1, 0), around(3 * triangles.size());
  for (const Eigen::Vector3i& t : triangles)
    for (int k = 0; k < 3; ++k) {
      KINSIM_THROW_UNLESS(t[k] >= 0 && static_cast<size_t>(t[k]) < nv, "surface score: a triangle's vertex ", t[k], " of ", nv);
      ++start[t[k] + 1];
    }
  for (size_t i = 0; i < nv; ++i) start[i + 1] += start[i];
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (size_t i = 0; i < triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) around[fill[triangles[i][k]]++] = static_cast<int>(i);
  }
  const std::vector<Eigen::Vector3f> normal = VertexNormals(vertices, triangles);

  const float r = truth.spacing;
  d.nearest_truth = NearestIndices(vertices, truth.points, 4 * r);
  d.to_truth.resize(nv);
  std::vector<double> cos_v(nv);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nv, 4096), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t i = range.begin(); i < range.end(); ++i) {
      const int j = d.nearest_truth[i];
      const Eigen::Vector3f diff = vertices[i] - truth.points[j];
      const float plane = std::abs(truth.normals[j].dot(diff));
      const float beyond = std::max(0.f, std::sqrt(std::max(0.f, diff.squaredNorm() - plane * plane)) - r);
      d.to_truth[i] = std::sqrt(static_cast<double>(plane) * plane + static_cast<double>(beyond) * beyond);
      cos_v[i] = std::abs(normal[i].dot(truth.normals[j]));
    }
  });
  const std::vector<int> nearest_vertex = NearestIndices(truth.points, vertices, 4 * r);
  const size_t nt = truth.points.size();
  d.to_reconstruction.resize(nt);
  std::vector<double> cos_t(nt);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nt, 4096), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t i = range.begin(); i < range.end(); ++i) {
      const Eigen::Vector3f& p = truth.points[i];
      const int v = nearest_vertex[i];
      float best2 = (p - vertices[v]).squaredNorm();
      for (int k = start[v]; k < start[v + 1]; ++k) {
        const Eigen::Vector3i& t = triangles[around[k]];
        best2 = std::min(best2, (p - ClosestOnTriangle(p, vertices[t[0]], vertices[t[1]], vertices[t[2]])).squaredNorm());
      }
      d.to_reconstruction[i] = std::sqrt(static_cast<double>(best2));
      cos_t[i] = std::abs(normal[v].dot(truth.normals[i]));
    }
  });
  double sum = 0;
  for (const double c : cos_v) sum += c;
  for (const double c : cos_t) sum += c;
  d.normal_consistency = sum / (nv + nt);
  return d;
}

Eigen::Vector3f ClosestOnTriangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                                  const Eigen::Vector3f& c) {
  const Eigen::Vector3f ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const float denom = 1.f / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

namespace {

/// The boundary pixels of a mask: in it, with a 4-neighbour outside it or on the image border.
std::vector<uint8_t> Boundary(const std::vector<uint8_t>& m, int w, int h) {
  std::vector<uint8_t> b(m.size(), 0);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const size_t i = static_cast<size_t>(v) * w + u;
      if (!m[i]) continue;
      b[i] = u == 0 || v == 0 || u == w - 1 || v == h - 1 || !m[i - 1] || !m[i + 1] || !m[i - w] || !m[i + w];
    }
  return b;
}

/// The share of `a`'s set pixels within `tol` px (Euclidean) of one of `b`'s; 1 when a is empty.
double WithinOf(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b, int w, int h, double tol) {
  const int r = static_cast<int>(std::floor(tol));
  long n = 0, hit = 0;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      if (!a[static_cast<size_t>(v) * w + u]) continue;
      ++n;
      bool near = false;
      for (int dv = -r; dv <= r && !near; ++dv)
        for (int du = -r; du <= r && !near; ++du) {
          const int x = u + du, y = v + dv;
          near = x >= 0 && y >= 0 && x < w && y < h && du * du + dv * dv <= tol * tol && b[static_cast<size_t>(y) * w + x];
        }
      hit += near;
    }
  return n ? double(hit) / n : 1.0;
}

}  // namespace

MaskResult ScoreMask(const std::vector<uint8_t>& truth, const std::vector<uint8_t>& found, int width, int height,
                     double tolerance_px) {
  KINSIM_DEMAND(truth.size() == found.size() && truth.size() == static_cast<size_t>(width) * height);
  long t = 0, f = 0, both = 0;
  for (size_t i = 0; i < truth.size(); ++i) t += truth[i] != 0, f += found[i] != 0, both += truth[i] && found[i];
  MaskResult r;
  const long uni = t + f - both;
  r.iou = uni ? double(both) / uni : 1.0;
  const std::vector<uint8_t> bt = Boundary(truth, width, height), bf = Boundary(found, width, height);
  const bool none_t = std::none_of(bt.begin(), bt.end(), [](uint8_t x) { return x; });
  const bool none_f = std::none_of(bf.begin(), bf.end(), [](uint8_t x) { return x; });
  if (none_t && none_f) {
    r.boundary_f = 1;
  } else if (none_t || none_f) {
    r.boundary_f = 0;
  } else {
    const double p = WithinOf(bf, bt, width, height, tolerance_px), rec = WithinOf(bt, bf, width, height, tolerance_px);
    r.boundary_f = p + rec > 0 ? 2 * p * rec / (p + rec) : 0;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r.over = t ? double(f - both) / t : nan;
  r.under = t ? double(t - both) / t : nan;
  r.area_error = t ? double(f - t) / t : nan;
  return r;
}

}  // namespace kinsim::metrics
