#pragma once
/// Exact nearest-neighbour queries on a fixed cloud without allocation per query (ICP's
/// correspondences and fitness scores in register.upright_icp).

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace kinsim::algorithms {

/// Exact nearest neighbours of a cloud by buckets: cells of `cell` listing their points,
/// searched in growing shells until no unvisited cell can hold a nearer point. Near the
/// surface (ICP after its first steps) that is the 27 cells around the query; no allocation
/// per query, unlike a FLANN search.
class BucketGrid {
 public:
  /// Throws nothing; `cell` > 0 (m).
  void Build(const std::vector<Eigen::Vector3f>& points, float cell) {
    cell_ = cell;
    points_ = points;
    if (points_.empty()) return;
    Eigen::Vector3f lo = points_[0], hi = points_[0];
    for (const auto& p : points_) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    origin_ = lo;
    dims_ = ((hi - lo) / cell).array().floor().cast<int>() + 1;
    std::vector<std::pair<size_t, int>> keyed;
    for (size_t i = 0; i < points_.size(); ++i) keyed.emplace_back(Index(Cell(points_[i])), static_cast<int>(i));
    std::sort(keyed.begin(), keyed.end());
    start_.assign(static_cast<size_t>(dims_.prod()) + 1, 0);
    order_.clear();
    for (const auto& [key, i] : keyed) ++start_[key + 1], order_.push_back(i);
    for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  }

  /// The index of the point nearest to q if it lies within sqrt(limit2), else -1.
  int Nearest(const Eigen::Vector3f& q, float limit2) const {
    return Nearest(q, limit2, [](int) { return true; });
  }
  /// The same among the points i for which keep(i) holds.
  template <class Keep>
  int Nearest(const Eigen::Vector3f& q, float limit2, const Keep& keep) const {
    if (points_.empty()) return -1;
    const Eigen::Vector3i c = Cell(q);
    // A cell at Chebyshev distance k from q's holds points at least (k - 1) cells from q. The
    // grid's cells start k0 away (q off the grid), and none past k_max can be within the limit.
    const Eigen::Vector3i outside = (c.cwiseMax(0).cwiseMin(dims_ - Eigen::Vector3i::Ones()) - c).cwiseAbs();
    const int k0 = outside.maxCoeff();
    const int k_max = 1 + static_cast<int>(std::ceil(std::sqrt(limit2) / cell_));
    int best = -1;
    float best2 = limit2;
    for (int k = k0; k <= k_max; ++k) {
      if (k > 0 && best >= 0 && (k - 1) * cell_ * (k - 1) * cell_ > best2) break;
      const Eigen::Vector3i a = (c - Eigen::Vector3i::Constant(k)).cwiseMax(0);
      const Eigen::Vector3i b = (c + Eigen::Vector3i::Constant(k)).cwiseMin(dims_ - Eigen::Vector3i::Ones());
      for (int z = a.z(); z <= b.z(); ++z)
        for (int y = a.y(); y <= b.y(); ++y) {
          const bool face = std::abs(z - c.z()) == k || std::abs(y - c.y()) == k;
          for (int x = a.x(); x <= b.x(); ++x) {
            if (!face && std::abs(x - c.x()) != k) {  // inside the shell: visited before
              x = std::max(x, c.x() + k - 1);
              continue;
            }
            const size_t i = Index({x, y, z});
            for (int j = start_[i]; j < start_[i + 1]; ++j) {
              const float d2 = (points_[order_[j]] - q).squaredNorm();
              if (d2 <= best2 && keep(order_[j])) best2 = d2, best = order_[j];
            }
          }
        }
    }
    return best;
  }

  /// Calls visit(i, squared distance) for every point i within sqrt(limit2) of q, cell by
  /// cell in a fixed order.
  template <class Visit>
  void ForEachWithin(const Eigen::Vector3f& q, float limit2, const Visit& visit) const {
    if (points_.empty()) return;
    const float r = std::sqrt(limit2);
    const Eigen::Vector3i a = Cell(q - Eigen::Vector3f::Constant(r)).cwiseMax(0);
    const Eigen::Vector3i b = Cell(q + Eigen::Vector3f::Constant(r)).cwiseMin(dims_ - Eigen::Vector3i::Ones());
    for (int z = a.z(); z <= b.z(); ++z)
      for (int y = a.y(); y <= b.y(); ++y)
        for (int x = a.x(); x <= b.x(); ++x) {
          const size_t i = Index({x, y, z});
          for (int j = start_[i]; j < start_[i + 1]; ++j) {
            const float d2 = (points_[order_[j]] - q).squaredNorm();
            if (d2 <= limit2) visit(order_[j], d2);
          }
        }
  }
  const std::vector<Eigen::Vector3f>& points() const { return points_; }

 private:
  Eigen::Vector3i Cell(const Eigen::Vector3f& p) const {
    const Eigen::Vector3f c = ((p - origin_) / cell_).array().floor();
    return c.cwiseMax(-1e6f).cwiseMin(1e6f).cast<int>();
  }
  size_t Index(const Eigen::Vector3i& c) const { return (static_cast<size_t>(c.z()) * dims_.y() + c.y()) * dims_.x() + c.x(); }
  float cell_ = 1;
  Eigen::Vector3f origin_ = Eigen::Vector3f::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<Eigen::Vector3f> points_;
  std::vector<int> start_, order_;  // per cell its range in order_ (CSR)
};

}  // namespace kinsim::algorithms
