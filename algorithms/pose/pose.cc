// Scaling Series pose estimation (Petrovskaya and Khatib; seed 003, Sec. III-B).
#include "algorithms/pose/pose.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include <Eigen/Eigenvalues>

#include "core/check.h"
#include "core/rng.h"
#include "core/stats.h"

namespace kinsim::algorithms {

PoseModel PoseModel::Polytope(const std::vector<Eigen::Vector4d>& half_spaces) {
  KINSIM_THROW_UNLESS(half_spaces.size() >= 4, "pose model: a polytope needs >= 4 half-spaces, got ",
                      half_spaces.size());
  PoseModel m;
  for (const auto& h : half_spaces) {
    KINSIM_THROW_UNLESS(std::abs(h.head<3>().norm() - 1.0) < 1e-6, "pose model: half-space normal of length ",
                        h.head<3>().norm(), " is not unit");
    m.half_spaces_.push_back(h.cast<float>());
  }
  // The vertices: where three planes meet, inside the others. A face's corners are the
  // vertices on its plane.
  std::vector<Eigen::Vector3d> vertices;
  const size_t n = half_spaces.size();
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      for (size_t k = j + 1; k < n; ++k) {
        Eigen::Matrix3d A;
        A << half_spaces[i].head<3>().transpose(), half_spaces[j].head<3>().transpose(), half_spaces[k].head<3>().transpose();
        if (std::abs(A.determinant()) < 1e-9) continue;
        const Eigen::Vector3d v = A.partialPivLu().solve(-Eigen::Vector3d(half_spaces[i][3], half_spaces[j][3], half_spaces[k][3]));
        if (std::all_of(half_spaces.begin(), half_spaces.end(), [&](const Eigen::Vector4d& h) { return h.head<3>().dot(v) + h[3] < 1e-9; }) &&
            std::none_of(vertices.begin(), vertices.end(), [&](const Eigen::Vector3d& u) { return (u - v).norm() < 1e-9; }))
          vertices.push_back(v);
      }
  for (const auto& h : half_spaces) {
    Face f{h.head<3>().cast<float>(), Eigen::Vector3f::Zero(), static_cast<int>(m.face_corners_.size()), 0};
    for (const auto& v : vertices)
      if (std::abs(h.head<3>().dot(v) + h[3]) < 1e-9) m.face_corners_.push_back(v.cast<float>()), f.centre += v.cast<float>(), ++f.count;
    if (f.count < 3) {
      m.face_corners_.resize(f.first);  // an unbounded or redundant half-space: no face
      continue;
    }
    f.centre /= static_cast<float>(f.count);
    m.faces_.push_back(f);
  }
  return m;
}

PoseModel PoseModel::Box(const Eigen::Vector3d& size) {
  std::vector<Eigen::Vector4d> h;
  for (int axis = 0; axis < 3; ++axis)
    for (int side : {-1, 1}) {
      Eigen::Vector4d p = Eigen::Vector4d::Zero();
      p[axis] = side;
      p[3] = -size[axis] / 2;
      h.push_back(p);
    }
  return Polytope(h);
}

PoseModel PoseModel::Triangle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                              double thickness) {
  std::vector<Eigen::Vector4d> h;
  const Eigen::Vector2d v[3] = {a, b, c};
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector2d e = v[(i + 1) % 3] - v[i];
    const Eigen::Vector2d n = Eigen::Vector2d(e.y(), -e.x()).normalized();  // outward for CCW
    h.emplace_back(n.x(), n.y(), 0, -n.dot(v[i]));
  }
  h.emplace_back(0, 0, 1, -thickness / 2);
  h.emplace_back(0, 0, -1, -thickness / 2);
  return Polytope(h);
}

PoseModel PoseModel::Surface(const std::vector<Eigen::Vector3f>& points, double cell_m, double truncation_m) {
  KINSIM_THROW_UNLESS(points.size() >= 4, "pose model: a surface needs >= 4 points, got ", points.size());
  KINSIM_THROW_UNLESS(cell_m > 0 && truncation_m > cell_m, "pose model: cell ", cell_m, " and truncation ", truncation_m,
                      " must satisfy 0 < cell < truncation");
  PoseModel m;
  m.cell_ = static_cast<float>(cell_m);
  m.truncation_ = static_cast<float>(truncation_m);
  Eigen::Vector3f lo = points[0], hi = points[0];
  for (const auto& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  m.origin_ = lo - Eigen::Vector3f::Constant(m.truncation_);
  const Eigen::Vector3f extent = hi - lo + Eigen::Vector3f::Constant(2 * m.truncation_);
  m.dims_ = (extent / m.cell_).array().ceil().cast<int>().max(1);
  KINSIM_THROW_UNLESS(static_cast<double>(m.dims_.prod()) < 64e6, "pose model: the surface's distance grid (",
                      m.dims_.transpose(), " cells) is too large; use a coarser cell");
  m.grid_.assign(static_cast<size_t>(m.dims_.prod()), m.truncation_);
  // One sample per cell is enough at this resolution: dense meshes have many more.
  std::vector<Eigen::Vector3f> unique;
  {
    std::vector<char> seen(m.grid_.size(), 0);
    for (const auto& p : points) {
      const Eigen::Vector3i c = ((p - m.origin_) / m.cell_).cast<int>();
      char& s = seen[(static_cast<size_t>(c.z()) * m.dims_.y() + c.y()) * m.dims_.x() + c.x()];
      if (!s) s = 1, unique.push_back(p);
    }
  }
  const int reach = static_cast<int>(std::ceil(m.truncation_ / m.cell_));
  for (const auto& p : unique) {
    const Eigen::Vector3i c = ((p - m.origin_) / m.cell_).cast<int>();
    for (int z = std::max(0, c.z() - reach); z <= std::min(m.dims_.z() - 1, c.z() + reach); ++z)
      for (int y = std::max(0, c.y() - reach); y <= std::min(m.dims_.y() - 1, c.y() + reach); ++y)
        for (int x = std::max(0, c.x() - reach); x <= std::min(m.dims_.x() - 1, c.x() + reach); ++x) {
          const Eigen::Vector3f centre = m.origin_ + (Eigen::Vector3f(x, y, z) + Eigen::Vector3f::Constant(0.5f)) * m.cell_;
          float& g = m.grid_[(static_cast<size_t>(z) * m.dims_.y() + y) * m.dims_.x() + x];
          g = std::min(g, (centre - p).norm());
        }
  }
  return m;
}

namespace {

/// The point of segment ab nearest to p.
inline Eigen::Vector3f OnSegment(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& p) {
  const Eigen::Vector3f e = b - a;
  return a + std::clamp(e.dot(p - a) / e.squaredNorm(), 0.f, 1.f) * e;
}

/// The point of a triangle nearest to p: its projection when that falls inside, else the
/// nearest point of the edges whose outward planes p is beyond (the nearest is on one).
template <typename T>
inline Eigen::Vector3f NearestOn(const T& t, const Eigen::Vector3f& p) {
  const Eigen::Vector4f s = t.planes.template leftCols<3>() * p + t.planes.col(3);
  if (s[1] <= 0 && s[2] <= 0 && s[3] <= 0) return p - s[0] * t.planes.template block<1, 3>(0, 0).transpose();
  Eigen::Vector3f best = p;
  float best2 = std::numeric_limits<float>::infinity();
  for (int e = 0; e < 3; ++e) {
    if (s[1 + e] <= 0) continue;
    const Eigen::Vector3f q = OnSegment(t.corners[e], t.corners[(e + 1) % 3], p);
    const float d2 = (q - p).squaredNorm();
    if (d2 < best2) best2 = d2, best = q;
  }
  return best;
}

template <typename T>
inline float TriangleDistance2(const T& t, const Eigen::Vector3f& p) {
  return (NearestOn(t, p) - p).squaredNorm();
}

}  // namespace

PoseModel PoseModel::Mesh(const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector3i>& triangles,
                          double cell_m, double truncation_m) {
  KINSIM_THROW_UNLESS(!triangles.empty(), "pose model: a mesh needs >= 1 triangle");
  KINSIM_THROW_UNLESS(cell_m > 0 && truncation_m > cell_m, "pose model: cell ", cell_m, " and truncation ", truncation_m,
                      " must satisfy 0 < cell < truncation");
  PoseModel m;
  m.cell_ = static_cast<float>(cell_m);
  m.truncation_ = static_cast<float>(truncation_m);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity()), hi = -lo;
  std::vector<Eigen::Vector3f> bound_lo, bound_hi;  // per kept triangle
  for (const Eigen::Vector3i& t : triangles) {
    for (int k = 0; k < 3; ++k)
      KINSIM_THROW_UNLESS(t[k] >= 0 && static_cast<size_t>(t[k]) < vertices.size(), "pose model: triangle index ",
                          t[k], " out of range (", vertices.size(), " vertices)");
    const Eigen::Vector3f v[3] = {vertices[t[0]], vertices[t[1]], vertices[t[2]]};
    Eigen::Vector3f n = (v[1] - v[0]).cross(v[2] - v[0]);
    if (!(n.norm() > 1e-12f)) continue;  // degenerate: no area, no plane
    n.normalize();
    Facet tri;
    tri.planes.row(0) << n.transpose(), -n.dot(v[0]);
    for (int e = 0; e < 3; ++e) {
      const Eigen::Vector3f out = (v[(e + 1) % 3] - v[e]).cross(n).normalized();
      tri.planes.row(1 + e) << out.transpose(), -out.dot(v[e]);
      tri.corners[e] = v[e];
    }
    m.triangles_.push_back(tri);
    m.faces_.push_back({n, (v[0] + v[1] + v[2]) / 3, static_cast<int>(m.face_corners_.size()), 3});
    m.face_corners_.insert(m.face_corners_.end(), v, v + 3);
    bound_lo.push_back(v[0].cwiseMin(v[1]).cwiseMin(v[2]));
    bound_hi.push_back(v[0].cwiseMax(v[1]).cwiseMax(v[2]));
    lo = lo.cwiseMin(bound_lo.back()), hi = hi.cwiseMax(bound_hi.back());
  }
  KINSIM_THROW_UNLESS(!m.triangles_.empty(), "pose model: every triangle of the mesh is degenerate");
  const float r = m.cell_ * std::sqrt(3.f) / 2;  // a cell's points are this close to its centre
  m.origin_ = lo - Eigen::Vector3f::Constant(m.truncation_ + r);
  const Eigen::Vector3f extent = hi - lo + Eigen::Vector3f::Constant(2 * (m.truncation_ + r));
  m.dims_ = (extent / m.cell_).array().ceil().cast<int>().max(1);
  KINSIM_THROW_UNLESS(static_cast<double>(m.dims_.prod()) < 64e6, "pose model: the mesh's grid (", m.dims_.transpose(),
                      " cells) is too large; use a coarser cell");
  // Each triangle visits the cells within reach of its bounds: first the nearest distance
  // per cell, then the candidates that may be nearest for some point in the cell (within
  // that distance plus the cell's diameter), the kCandidates nearest kept.
  const int reach = static_cast<int>(std::ceil((m.truncation_ + 2 * r) / m.cell_));
  const auto visit = [&](size_t i, auto&& f) {
    const Eigen::Vector3i a = ((bound_lo[i] - m.origin_) / m.cell_).cast<int>() - Eigen::Vector3i::Constant(reach);
    const Eigen::Vector3i b = ((bound_hi[i] - m.origin_) / m.cell_).cast<int>() + Eigen::Vector3i::Constant(reach);
    for (int z = std::max(0, a.z()); z <= std::min(m.dims_.z() - 1, b.z()); ++z)
      for (int y = std::max(0, a.y()); y <= std::min(m.dims_.y() - 1, b.y()); ++y)
        for (int x = std::max(0, a.x()); x <= std::min(m.dims_.x() - 1, b.x()); ++x) {
          const Eigen::Vector3f centre = m.origin_ + (Eigen::Vector3f(x, y, z) + Eigen::Vector3f::Constant(0.5f)) * m.cell_;
          f((static_cast<size_t>(z) * m.dims_.y() + y) * m.dims_.x() + x, TriangleDistance2(m.triangles_[i], centre));
        }
  };
  std::vector<float> nearest(static_cast<size_t>(m.dims_.prod()), std::numeric_limits<float>::infinity());
  for (size_t i = 0; i < m.triangles_.size(); ++i) visit(i, [&](size_t c, float d2) { nearest[c] = std::min(nearest[c], d2); });
  const float band = (m.truncation_ + r) * (m.truncation_ + r);
  m.grid_.resize(nearest.size());
  for (size_t c = 0; c < nearest.size(); ++c) m.grid_[c] = std::min(std::sqrt(nearest[c]), m.truncation_);
  m.cells_.assign(nearest.size(), -1);
  std::vector<std::array<float, kCandidates>> kept;  // the candidates' squared distances
  for (size_t i = 0; i < m.triangles_.size(); ++i)
    visit(i, [&](size_t c, float d2) {
      if (nearest[c] > band) return;
      const float limit = std::sqrt(nearest[c]) + 2 * r;
      if (d2 > limit * limit) return;
      if (m.cells_[c] < 0) {
        m.cells_[c] = static_cast<int32_t>(m.candidates_.size());
        m.candidates_.emplace_back().fill(-1);
        kept.emplace_back().fill(std::numeric_limits<float>::infinity());
      }
      auto& ids = m.candidates_[m.cells_[c]];
      auto& ds = kept[m.cells_[c]];
      int k = kCandidates - 1;
      if (d2 >= ds[k]) return;
      for (; k > 0 && ds[k - 1] > d2; --k) ds[k] = ds[k - 1], ids[k] = ids[k - 1];  // insertion, nearest first
      ds[k] = d2, ids[k] = static_cast<int32_t>(i);
    });
  return m;
}

float PoseModel::MeshDistance2(const Eigen::Vector3f& p, int* nearest) const {
  *nearest = -1;
  float best = truncation_ * truncation_;
  const Eigen::Vector3f q = (p - origin_) / cell_;
  const int x = static_cast<int>(std::floor(q.x())), y = static_cast<int>(std::floor(q.y())),
            z = static_cast<int>(std::floor(q.z()));
  if (x < 0 || y < 0 || z < 0 || x >= dims_.x() || y >= dims_.y() || z >= dims_.z()) return best;
  const int32_t c = cells_[(static_cast<size_t>(z) * dims_.y() + y) * dims_.x() + x];
  if (c < 0) return best;
  for (int32_t i : candidates_[c]) {
    if (i < 0) break;
    const float d2 = TriangleDistance2(triangles_[i], p);
    if (d2 < best) best = d2, *nearest = i;
  }
  return best;
}

float PoseModel::Distance(const Eigen::Vector3f& p) const {
  if (!cells_.empty()) {
    int nearest;
    return std::sqrt(MeshDistance2(p, &nearest));
  }
  if (!half_spaces_.empty()) {
    // Outside: the violated half-spaces add in quadrature (exact next to a face or an edge),
    // so that an offset across one face does not hide an offset across another. Inside: the
    // distance to the nearest face.
    float worst = -std::numeric_limits<float>::infinity(), outside = 0;
    for (const auto& h : half_spaces_) {
      const float s = h.head<3>().dot(p) + h[3];
      worst = std::max(worst, s);
      if (s > 0) outside += s * s;
    }
    return worst > 0 ? std::sqrt(outside) : -worst;
  }
  return GridDistance(p);
}

float PoseModel::GridDistance(const Eigen::Vector3f& p) const {
  const Eigen::Vector3f q = (p - origin_) / cell_;
  const int x = static_cast<int>(std::floor(q.x())), y = static_cast<int>(std::floor(q.y())),
            z = static_cast<int>(std::floor(q.z()));
  if (x < 0 || y < 0 || z < 0 || x >= dims_.x() || y >= dims_.y() || z >= dims_.z()) return truncation_;
  return grid_[(static_cast<size_t>(z) * dims_.y() + y) * dims_.x() + x];
}

double PoseModel::SumSquaredDistance(const Eigen::MatrixX3f& points, const Eigen::Isometry3f& camera_from_object,
                                     Eigen::ArrayX3f* scratch, float cap_m) const {
  const float cap2 = cap_m * cap_m;
  const Eigen::Index n = points.rows();
  if (half_spaces_.empty()) {
    // Surface and mesh models alike: the distance at the cell's centre, one load per point.
    const Eigen::Isometry3f object_from_camera = camera_from_object.inverse();
    double sum = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const float d = GridDistance(object_from_camera * Eigen::Vector3f(points.row(i).transpose()));
      sum += std::min(d * d, cap2);
    }
    return sum;
  }
  if (scratch->rows() != n) scratch->resize(n, 3);
  auto worst = scratch->col(0), outside = scratch->col(1), s = scratch->col(2);
  worst.setConstant(-std::numeric_limits<float>::infinity());
  outside.setZero();
  const Eigen::Matrix3f& R = camera_from_object.linear();
  const Eigen::Vector3f& t = camera_from_object.translation();
  for (const auto& h : half_spaces_) {
    // n . R^T (p - t) + d = (R n) . p + d - (R n) . t
    const Eigen::Vector3f nc = R * h.head<3>();
    const float dc = h[3] - nc.dot(t);
    s = points.col(0).array() * nc.x() + points.col(1).array() * nc.y() + points.col(2).array() * nc.z() + dc;
    worst = worst.max(s);
    outside += s.max(0.f).square();
  }
  // Squared distance: the quadrature sum outside, the nearest face's squared depth inside.
  return (worst > 0.f).select(outside, worst.square()).min(cap2).template cast<double>().sum();
}

Eigen::Vector3f PoseModel::Closest(const Eigen::Vector3f& p) const {
  if (!half_spaces_.empty()) {
    // Outside: back along the violated normals; inside: out through the nearest face.
    Eigen::Vector3f step = Eigen::Vector3f::Zero();
    float worst = -std::numeric_limits<float>::infinity();
    Eigen::Vector3f nearest_face = Eigen::Vector3f::Zero();
    for (const auto& h : half_spaces_) {
      const float s = h.head<3>().dot(p) + h[3];
      if (s > 0) step -= s * h.head<3>();
      if (s > worst) worst = s, nearest_face = h.head<3>();
    }
    return worst > 0 ? Eigen::Vector3f(p + step) : Eigen::Vector3f(p - worst * nearest_face);
  }
  if (!cells_.empty()) {
    // Mesh: the nearest point of the nearest triangle.
    int i;
    MeshDistance2(p, &i);
    return i < 0 ? p : NearestOn(triangles_[i], p);
  }
  // Surface grid: down the distance's central-difference gradient.
  const float d = Distance(p);
  Eigen::Vector3f g;
  for (int a = 0; a < 3; ++a) {
    Eigen::Vector3f e = Eigen::Vector3f::Zero();
    e[a] = cell_;
    g[a] = Distance(p + e) - Distance(p - e);
  }
  return g.norm() > 0 ? Eigen::Vector3f(p - d * g.normalized()) : p;
}

void PoseModel::Outline(const Eigen::Isometry3f& camera_from_object, float min_cos,
                        std::vector<Eigen::Vector2f>* rays) const {
  const Eigen::Matrix3f R = camera_from_object.linear();
  for (const Face& f : faces_) {
    const Eigen::Vector3f c = camera_from_object * f.centre;
    // Seen from the front, at most at the incidence cut-off: -n . c >= min_cos |c|.
    if (!(-(R * f.normal).dot(c) >= min_cos * c.norm())) continue;
    for (int k = f.first; k < f.first + f.count; ++k) {
      const Eigen::Vector3f q = camera_from_object * face_corners_[k];
      if (q.z() > 1e-3f) rays->emplace_back(q.x() / q.z(), q.y() / q.z());
    }
  }
}

void RaySmoother::Subsample(const std::vector<Eigen::Vector3f>& points, int max_points, double radius_rad,
                            std::vector<Eigen::Vector3f>* out) {
  out->clear();
  const size_t stride = std::max<size_t>(1, (points.size() + max_points - 1) / max_points);
  for (size_t i = 0; i < points.size(); i += stride) out->push_back(points[i]);
  if (!(radius_rad > 0)) return;
  const float r = static_cast<float>(radius_rad);
  const auto cell = [r](const Eigen::Vector3f& p) {
    return Eigen::Vector2i(static_cast<int>(std::floor(p.x() / p.z() / r)), static_cast<int>(std::floor(p.y() / p.z() / r)));
  };
  const auto key = [](const Eigen::Vector2i& c) {  // the two cell indices' bits side by side
    return (static_cast<uint64_t>(static_cast<uint32_t>(c.y())) << 32) | static_cast<uint32_t>(c.x());
  };
  cells_.clear();
  for (size_t i = 0; i < points.size(); ++i)
    if (points[i].z() > 0) cells_.emplace_back(key(cell(points[i])), static_cast<int>(i));
  std::sort(cells_.begin(), cells_.end());
  for (Eigen::Vector3f& p : *out) {
    if (!(p.z() > 0)) continue;
    const Eigen::Vector2f ray(p.x() / p.z(), p.y() / p.z());
    const Eigen::Vector2i c = cell(p);
    // Disparity 1/z is linear in the ray's direction over a plane: fit it so (least squares
    // over the neighbours) and read the fit at this ray. A mean would be biased on slopes and
    // at a surface's border, where the neighbours lie on one side.
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const uint64_t k = key(c + Eigen::Vector2i(dx, dy));
        for (auto it = std::lower_bound(cells_.begin(), cells_.end(), std::make_pair(k, -1));
             it != cells_.end() && it->first == k; ++it) {
          const Eigen::Vector3f& q = points[it->second];
          const Eigen::Vector2f offset = (Eigen::Vector2f(q.x() / q.z(), q.y() / q.z()) - ray) / r;
          if (offset.squaredNorm() > 1 || !(std::abs(q.z() - p.z()) < 0.05f)) continue;
          const Eigen::Vector3d a(1.0, offset.x(), offset.y());
          normal.selfadjointView<Eigen::Lower>().rankUpdate(a);
          rhs += a / q.z();
        }
      }
    if (normal(0, 0) < 1) continue;
    normal = normal.selfadjointView<Eigen::Lower>();
    double inverse_depth = rhs(0) / normal(0, 0);  // the mean, where the slope is not determined
    if (normal(0, 0) >= 6) {
      const Eigen::LDLT<Eigen::Matrix3d> ldlt(normal);
      if (ldlt.info() == Eigen::Success && ldlt.rcond() > 1e-3) inverse_depth = ldlt.solve(rhs)(0);
    }
    if (inverse_depth > 0) p *= static_cast<float>(1.0 / inverse_depth) / p.z();
  }
}

std::vector<ParamField> ScalingSeriesOptions::Fields() {
  return {{"particles_per_region", &particles_per_region, "samples around each surviving particle", AtLeast(1)},
          {"max_particles", &max_particles, "particles per round at most", AtLeast(1)},
          {"zoom", &zoom, "radius factor per round", InOpen(0, 1)},
          {"final_translation_m", &final_translation_m, "final translation resolution (m)", Above(0)},
          {"final_rotation_rad", &final_rotation_rad, "final rotation resolution (rad)", Above(0)},
          {"sigma_m", &sigma_m, "measurement noise at the final resolution (m)", Above(0)},
          {"outlier_distance_m", &outlier_distance_m, "farther points count as this far (robust likelihood, m)", Above(0)},
          {"prune_fraction", &prune_fraction, "keep particles within this fraction of the best weight", InOpenClosed(0, 1)},
          {"max_points", &max_points, "measured points used (even subsample)", AtLeast(3)},
          {"smooth_radius_rad", &smooth_radius_rad, "depth smoothed (a plane fitted in disparity) over points this near each ray (rad; 0 off)", AtLeast(0)}};
}

void ScalingSeriesOptions::Check() const {}

namespace {

using State = Eigen::Matrix<double, 6, 1>;  // translation offset (3), rotation vector (3)

/// camera_from_object of a state offset from the region's centre.
Eigen::Isometry3d PoseOf(const State& s, const PoseRegion& region) {
  const Eigen::Matrix3d& A = region.plane_axes;
  Eigen::Isometry3d pose = region.center;
  pose.translation() += A * s.head<3>();
  const Eigen::Vector3d w = A * s.tail<3>();
  const double angle = w.norm();
  if (angle > 0) pose.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix() * region.center.linear();
  return pose;
}

class ScalingSeries final : public PoseEstimator {
 public:
  explicit ScalingSeries(const ScalingSeriesOptions& o) : o_(o) {}

  PoseEstimate Estimate(const std::vector<Eigen::Vector3f>& points, const PoseModel& model, const PoseRegion& region,
                        uint64_t seed) override {
    PoseEstimate out;
    if (model.empty()) return out.message = "empty model", out;
    // Free dimensions and their radii.
    std::vector<int> free;
    State radius = State::Zero();
    const bool six = region.dof == PoseRegion::Dof::k6;
    for (int i = 0; i < 3; ++i)
      if (six || i < 2) free.push_back(i), radius[i] = region.translation_radius_m[i];
    if (six) {
      for (int i = 3; i < 6; ++i) free.push_back(i), radius[i] = region.rotation_radius_rad;
    } else if (region.dof == PoseRegion::Dof::k3) {
      free.push_back(5), radius[5] = region.rotation_radius_rad;
    }
    for (int i : free)
      if (!(radius[i] > 0)) return out.message = "a free parameter has no search radius", out;
    // An even subsample of the points, and whether they span more than a line.
    smoother_.Subsample(points, o_.max_points, o_.smooth_radius_rad, &used_);
    const Eigen::Index count = static_cast<Eigen::Index>(used_.size());
    if (count < 3) return out.message = "too few points", out;
    pts_.resize(count, 3);
    for (Eigen::Index i = 0; i < count; ++i) pts_.row(i) = used_[static_cast<size_t>(i)].transpose();
    const Eigen::Vector3d mean = pts_.cast<double>().colwise().mean().transpose();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    double extent = 0;
    for (Eigen::Index i = 0; i < count; ++i) {
      const Eigen::Vector3d q = pts_.row(i).transpose().cast<double>() - mean;
      cov += q * q.transpose();
      extent = std::max(extent, q.norm());
    }
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov / count).eigenvalues();
    if (ev[1] < 1e-8) return out.message = "degenerate points (collinear)", out;

    Rng rng(seed);
    std::normal_distribution<double> normal;
    std::uniform_real_distribution<double> uniform;
    const int dims = static_cast<int>(free.size());
    const auto sample_in_ball = [&](const State& around, const State& r) {
      State u = State::Zero();
      double norm = 0;
      for (int i : free) u[i] = normal(rng), norm += u[i] * u[i];
      const double scale = std::pow(uniform(rng), 1.0 / dims) / std::sqrt(std::max(norm, 1e-300));
      State s = around;
      for (int i : free) s[i] += u[i] * scale * r[i];
      return s;
    };

    // Fewer particles for fewer free parameters: the cap scales with the dimension.
    const size_t cap = std::max<size_t>(1, static_cast<size_t>(o_.max_particles) * dims / 6);
    std::vector<State> particles(cap);
    for (auto& p : particles) p = sample_in_ball(State::Zero(), radius);
    particles[0].setZero();
    State r = radius;
    std::vector<double> log_weight;
    std::vector<State> survivors;
    std::vector<double> survivor_lw;
    for (int round = 0;; ++round) {
      // The likelihood is smoothed to the current resolution (annealing).
      const double t_res = std::max({r[0], r[1], six ? r[2] : 0.0});
      const double r_res = std::max({r[3], r[4], r[5]}) * extent;
      const double sigma2 = o_.sigma_m * o_.sigma_m + std::pow(std::max(t_res, r_res), 2);
      log_weight.resize(particles.size());
      for (size_t k = 0; k < particles.size(); ++k) log_weight[k] = LogLikelihood(PoseOf(particles[k], region), model, sigma2);
      out.evaluations += static_cast<int>(particles.size());
      const double best = *std::max_element(log_weight.begin(), log_weight.end());
      const double keep = best + std::log(o_.prune_fraction);
      survivors.clear();
      survivor_lw.clear();
      std::vector<size_t> order(particles.size());
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return log_weight[a] > log_weight[b]; });
      for (size_t k : order) {
        if (log_weight[k] < keep) break;
        survivors.push_back(particles[k]);
        survivor_lw.push_back(log_weight[k]);
      }
      const bool done = std::all_of(free.begin(), free.end(), [&](int i) {
        return r[i] <= (i < 3 ? o_.final_translation_m : o_.final_rotation_rad);
      });
      if (done || round > 60) break;
      r *= o_.zoom;
      // Resample around the survivors, the best first, up to the cap.
      particles.clear();
      const size_t per = static_cast<size_t>(o_.particles_per_region);
      for (size_t s = 0; s < survivors.size() && particles.size() < cap; ++s) {
        particles.push_back(survivors[s]);
        for (size_t j = 1; j < per && particles.size() < cap; ++j)
          particles.push_back(sample_in_ball(survivors[s], r));
      }
    }
    // The best state and the weighted spread of the survivors.
    const State& best = survivors.front();
    double wsum = 0;
    State m = State::Zero(), var = State::Zero();
    for (size_t k = 0; k < survivors.size(); ++k) {
      const double w = std::exp(survivor_lw[k] - survivor_lw.front());
      wsum += w, m += w * survivors[k];
    }
    m /= wsum;
    for (size_t k = 0; k < survivors.size(); ++k)
      var += std::exp(survivor_lw[k] - survivor_lw.front()) * (survivors[k] - m).cwiseAbs2();
    out.spread = (var / wsum).cwiseSqrt();
    out.camera_from_object = PoseOf(best, region);
    double dist = 0;
    const Eigen::Isometry3f object_from_camera = out.camera_from_object.inverse().cast<float>();
    for (Eigen::Index i = 0; i < pts_.rows(); ++i)
      dist += model.Distance(object_from_camera * Eigen::Vector3f(pts_.row(i).transpose()));
    out.mean_distance_m = dist / pts_.rows();
    out.success = true;
    return out;
  }

 private:
  double LogLikelihood(const Eigen::Isometry3d& camera_from_object, const PoseModel& model, double sigma2) {
    return -model.SumSquaredDistance(pts_, camera_from_object.cast<float>(), &scratch_,
                                     static_cast<float>(o_.outlier_distance_m)) /
           (2 * sigma2);
  }

  ScalingSeriesOptions o_;
  RaySmoother smoother_;
  std::vector<Eigen::Vector3f> used_;
  Eigen::MatrixX3f pts_;     // the subsample, one point per row
  Eigen::ArrayX3f scratch_;  // of the batched distances
};

}  // namespace

std::vector<ParamField> PoseIcpOptions::Fields() {
  return {{"iterations", &iterations, "ICP iterations", AtLeast(1)},
          {"max_distance_m", &max_distance_m, "correspondences farther are dropped (m)", Above(0)},
          {"max_points", &max_points, "measured points used (even subsample)", AtLeast(3)},
          {"smooth_radius_rad", &smooth_radius_rad, "depth smoothed (a plane fitted in disparity) over points this near each ray (rad; 0 off)", AtLeast(0)},
          {"silhouette_weight", &silhouette_weight, "weight of the outline's residuals (0 off)", AtLeast(0)},
          {"max_incidence_deg", &max_incidence_deg, "faces seen more obliquely leave the outline (deg)", InOpenClosed(0, 90)}};
}

void PoseIcpOptions::Check() const {}

std::vector<ParamField> ScalingSeriesIcpOptions::Fields() {
  std::vector<ParamField> f = series.Fields();
  f.push_back({"icp_iterations", &icp_iterations, "ICP iterations after the series", AtLeast(1)});
  f.push_back({"icp_max_distance_m", &icp_max_distance_m, "ICP correspondences farther are dropped (m)", Above(0)});
  f.push_back({"silhouette_weight", &silhouette_weight, "weight of the outline's residuals in ICP (0 off)", AtLeast(0)});
  f.push_back({"max_incidence_deg", &max_incidence_deg, "faces seen more obliquely leave the outline (deg)", InOpenClosed(0, 90)});
  return f;
}

void ScalingSeriesIcpOptions::Check() const { series.Check(); }

namespace {

/// Convex hull of 2D points, counter-clockwise (Andrew's monotone chain); sorts `points`.
void ConvexHull(std::vector<Eigen::Vector2f>* points, std::vector<Eigen::Vector2f>* hull) {
  auto& p = *points;
  hull->clear();
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  // Points closer than this (rad) are one: a hull edge between them would have no direction.
  p.erase(std::unique(p.begin(), p.end(), [](const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
            return (a - b).cwiseAbs().maxCoeff() < 1e-6f;
          }),
          p.end());
  if (p.size() < 3) return;
  const auto cross = [](const Eigen::Vector2f& o, const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  auto& h = *hull;
  h.resize(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {  // lower chain
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {  // upper chain
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);  // the last point is the first
  if (h.size() < 3) h.clear();
}

/// Cuts a convex counter-clockwise polygon to the rectangle `bounds` (x from, to, y from, to;
/// Sutherland-Hodgman); empty when nothing is left.
void ClipToBounds(const Eigen::Vector4d& bounds, std::vector<Eigen::Vector2f>* polygon, std::vector<Eigen::Vector2f>* scratch) {
  for (int side = 0; side < 4 && !polygon->empty(); ++side) {
    const int axis = side / 2;
    const float edge = static_cast<float>(bounds[side]), sign = side % 2 == 0 ? 1.f : -1.f;  // inside: sign (v - edge) >= 0
    if (!std::isfinite(edge)) continue;
    scratch->clear();
    const auto& in = *polygon;
    for (size_t i = 0; i < in.size(); ++i) {
      const Eigen::Vector2f& a = in[i];
      const Eigen::Vector2f& b = in[(i + 1) % in.size()];
      const float da = sign * (a[axis] - edge), db = sign * (b[axis] - edge);
      if (da >= 0) scratch->push_back(a);
      if ((da >= 0) != (db >= 0)) scratch->push_back(a + (b - a) * (da / (da - db)));
    }
    polygon->swap(*scratch);
  }
  if (polygon->size() < 3) polygon->clear();
}

/// A convex counter-clockwise polygon and its edges' lines, for distances to its boundary.
class ConvexPolygon {
 public:
  /// Corners closer than 1e-6 (a clipped corner next to its cut) are merged.
  void Set(const std::vector<Eigen::Vector2f>& corners) {
    corners_.clear();
    for (const auto& c : corners)
      if (corners_.empty() || (c - corners_.back()).cwiseAbs().maxCoeff() >= 1e-6f) corners_.push_back(c);
    while (corners_.size() > 1 && (corners_.front() - corners_.back()).cwiseAbs().maxCoeff() < 1e-6f) corners_.pop_back();
    lines_.clear();
    if (corners_.size() < 3) return corners_.clear();
    for (size_t i = 0; i < corners_.size(); ++i) {
      const Eigen::Vector2f e = corners_[(i + 1) % corners_.size()] - corners_[i];
      const Eigen::Vector2f inward = Eigen::Vector2f(-e.y(), e.x()).normalized();
      lines_.emplace_back(inward.x(), inward.y(), inward.dot(corners_[i]));
    }
  }
  bool empty() const { return corners_.size() < 3; }
  /// How far q lies inside every edge's line: >= 0 inside, the distance to the boundary.
  float Inside(const Eigen::Vector2f& q) const {
    float inside = std::numeric_limits<float>::infinity();
    for (const Eigen::Vector3f& l : lines_) inside = std::min(inside, l.x() * q.x() + l.y() * q.y() - l.z());
    return inside;
  }
  /// Signed distance of q to the boundary: > 0 outside.
  float Distance(const Eigen::Vector2f& q) const {
    const float inside = Inside(q);
    if (inside >= 0) return -inside;
    float best = std::numeric_limits<float>::infinity();
    for (size_t i = 0; i < corners_.size(); ++i) {
      const Eigen::Vector2f& a = corners_[i];
      const Eigen::Vector2f e = corners_[(i + 1) % corners_.size()] - a;
      const float t = std::clamp(e.dot(q - a) / e.squaredNorm(), 0.f, 1.f);
      best = std::min(best, (a + t * e - q).squaredNorm());
    }
    return std::sqrt(best);
  }

 private:
  std::vector<Eigen::Vector2f> corners_;
  std::vector<Eigen::Vector3f> lines_;  // inward unit normal and offset: n . q - c >= 0 inside
};

/// The outline of an object's measured points: its rim, the points within a width of the
/// convex hull of their rays, as (x/z, y/z, z); and the inset, half the pixel pitch: the
/// outermost pixels' centres lie that far inside the true outline, on average.
struct Rim {
  std::vector<Eigen::Vector3f> points;
  float inset = 0;
};

/// The Rim of `points`, `width` (rad) wide, an even subsample of at most `max_points`. The
/// pixel pitch is the median gap between distinct ray columns (x/z).
void MeasureRim(const std::vector<Eigen::Vector3f>& points, float width, int max_points,
                std::vector<Eigen::Vector2f>* rays, std::vector<Eigen::Vector2f>* hull, ConvexPolygon* polygon, Rim* rim) {
  rim->points.clear();
  rim->inset = 0;
  rays->clear();
  for (const auto& p : points)
    if (p.z() > 0) rays->emplace_back(p.x() / p.z(), p.y() / p.z());
  ConvexHull(rays, hull);  // sorts the rays by x
  if (hull->empty()) return;
  std::vector<float> gaps;
  for (size_t i = 1; i < rays->size(); ++i) {
    const float gap = (*rays)[i].x() - (*rays)[i - 1].x();
    if (gap > 1e-5f) gaps.push_back(gap);
  }
  if (!gaps.empty()) rim->inset = MedianInPlace(gaps) / 2;
  polygon->Set(*hull);
  auto& out = rim->points;
  for (const auto& p : points)
    if (p.z() > 0 && polygon->Inside(Eigen::Vector2f(p.x() / p.z(), p.y() / p.z())) < width)
      out.emplace_back(p.x() / p.z(), p.y() / p.z(), p.z());
  const size_t stride = std::max<size_t>(1, (out.size() + max_points - 1) / std::max(1, max_points));
  size_t k = 0;
  for (size_t i = 0; i < out.size(); i += stride) out[k++] = out[i];
  out.resize(k);
}

class PoseIcp final : public PoseEstimator {
 public:
  explicit PoseIcp(const PoseIcpOptions& o) : o_(o) {}

  PoseEstimate Estimate(const std::vector<Eigen::Vector3f>& points, const PoseModel& model, const PoseRegion& region,
                        uint64_t) override {
    smoother_.Subsample(points, o_.max_points, o_.smooth_radius_rad, &pts_);
    Outline(points);
    return Refine(pts_, rim_, model, region);
  }

  /// The measured outline (MeasureRim) of `points`, for Refine; none without silhouettes.
  const Rim& Outline(const std::vector<Eigen::Vector3f>& points) {
    rim_.points.clear();
    if (o_.silhouette_weight > 0) MeasureRim(points, kRimRad, o_.max_points, &rays_, &hull_, &outline_, &rim_);
    return rim_;
  }

  /// ICP from the region's centre over `pts` (used as they are) and, with silhouettes, the
  /// measured outline `rim`.
  PoseEstimate Refine(const std::vector<Eigen::Vector3f>& pts, const Rim& measured, const PoseModel& model,
                      const PoseRegion& region) {
    const std::vector<Eigen::Vector3f>& rim = measured.points;
    PoseEstimate out;
    if (model.empty()) return out.message = "empty model", out;
    if (pts.size() < 3) return out.message = "too few points", out;
    const bool six = region.dof == PoseRegion::Dof::k6;
    std::vector<int> free = six ? std::vector<int>{0, 1, 2, 3, 4, 5}
                                : (region.dof == PoseRegion::Dof::k3 ? std::vector<int>{0, 1, 5} : std::vector<int>{0, 1});
    State s = State::Zero();
    const float limit = static_cast<float>(o_.max_distance_m);
    const int n = static_cast<int>(free.size());
    const double weight = o_.silhouette_weight;
    const float min_cos = static_cast<float>(std::cos(o_.max_incidence_deg * M_PI / 180));
    // The model's outline with the object at camera_from_object (empty: none seen).
    const auto outline = [&](const Eigen::Isometry3d& camera_from_object) {
      rays_.clear();
      model.Outline(camera_from_object.cast<float>(), min_cos, &rays_);
      ConvexHull(&rays_, &hull_);
      ClipToBounds(region.view_bounds, &hull_, &rays_);
      outline_.Set(hull_);
    };
    // A rim point's residual (m): its ray's distance to the outline, at its depth.
    const auto rim_residual = [&](const Eigen::Vector3f& q) {
      return weight * (outline_.Distance(q.head<2>()) + measured.inset) * q.z();
    };
    // What the steps minimize, correspondences re-found and distances capped at the limit.
    const auto objective = [&](const State& x) {
      const Eigen::Isometry3f object_from_camera = PoseOf(x, region).inverse().cast<float>();
      double sum = 0;
      for (const auto& p : pts) sum += std::pow(std::min(model.Distance(object_from_camera * p), limit), 2);
      if (weight > 0 && !rim.empty()) {
        outline(PoseOf(x, region));
        for (const auto& q : rim) sum += outline_.empty() ? limit * limit : std::pow(std::min<double>(std::abs(rim_residual(q)), limit), 2);
      }
      return sum;
    };
    const double start = weight > 0 ? objective(s) : 0;
    for (int it = 0; it < o_.iterations; ++it) {
      // Correspondences on the model surface at the current state, fixed for this step.
      const Eigen::Isometry3f object_from_camera = PoseOf(s, region).inverse().cast<float>();
      src_.clear(), dst_.clear(), rim_used_.clear();
      for (const auto& p : pts) {
        const Eigen::Vector3f q = object_from_camera * p;
        const float d = model.Distance(q);
        if (d <= limit && d < model.Reach()) src_.push_back(p), dst_.push_back(model.Closest(q));
      }
      if (weight > 0 && !rim.empty()) {
        outline(PoseOf(s, region));
        if (!outline_.empty())
          for (const auto& q : rim)
            if (std::abs(rim_residual(q)) <= limit) rim_used_.push_back(q);
      }
      ++out.evaluations;
      if (src_.size() < 3) return out.message = "no correspondences", out;
      // One Gauss-Newton step on the free parameters (numeric Jacobian).
      const auto residuals = [&](const State& x, Eigen::VectorXd* r) {
        const Eigen::Isometry3d camera_from_object = PoseOf(x, region);
        const Eigen::Isometry3f t = camera_from_object.inverse().cast<float>();
        const Eigen::Index n3 = 3 * static_cast<Eigen::Index>(src_.size());
        r->resize(n3 + static_cast<Eigen::Index>(rim_used_.size()));
        for (size_t i = 0; i < src_.size(); ++i) r->segment<3>(3 * i) = (t * src_[i] - dst_[i]).cast<double>();
        if (rim_used_.empty()) return;
        outline(camera_from_object);
        for (size_t i = 0; i < rim_used_.size(); ++i) (*r)[n3 + i] = outline_.empty() ? 0.0 : rim_residual(rim_used_[i]);
      };
      Eigen::VectorXd r0, r1;
      residuals(s, &r0);
      Eigen::MatrixXd J(r0.size(), n);
      for (int k = 0; k < n; ++k) {
        State x = s;
        const double h = 1e-4;  // m or rad
        x[free[k]] += h;
        residuals(x, &r1);
        J.col(k) = (r1 - r0) / h;
      }
      const Eigen::VectorXd delta = (J.transpose() * J).ldlt().solve(-J.transpose() * r0);
      if (!delta.allFinite()) return out.message = "degenerate points", out;
      for (int k = 0; k < n; ++k) s[free[k]] += delta[k];
      if (delta.norm() < 1e-6) break;
    }
    if (weight > 0 && objective(s) > start) s = State::Zero();  // the steps must not make it worse
    out.camera_from_object = PoseOf(s, region);
    double dist = 0;
    const Eigen::Isometry3f object_from_camera = out.camera_from_object.inverse().cast<float>();
    for (const auto& p : pts) dist += model.Distance(object_from_camera * p);
    out.mean_distance_m = dist / pts.size();
    out.success = true;
    return out;
  }

 private:
  static constexpr float kRimRad = 0.003f;  // the rim's width: about 1.7 Kinect pixels
  PoseIcpOptions o_;
  RaySmoother smoother_;
  std::vector<Eigen::Vector3f> pts_, src_, dst_, rim_used_;
  Rim rim_;
  std::vector<Eigen::Vector2f> rays_, hull_;
  ConvexPolygon outline_;
};

class ScalingSeriesIcp final : public PoseEstimator {
 public:
  explicit ScalingSeriesIcp(const ScalingSeriesIcpOptions& o)
      : max_points_(o.series.max_points), smooth_radius_rad_(o.series.smooth_radius_rad),
        silhouettes_(o.silhouette_weight > 0), series_(SeriesOf(o)), icp_(IcpOf(o)) {}

  PoseEstimate Estimate(const std::vector<Eigen::Vector3f>& points, const PoseModel& model, const PoseRegion& region,
                        uint64_t seed) override {
    // The points subsampled and smoothed once, for both stages.
    smoother_.Subsample(points, max_points_, smooth_radius_rad_, &used_);
    const PoseEstimate coarse = series_.Estimate(used_, model, region, seed);
    if (!coarse.success) return coarse;
    PoseRegion local = region;
    local.center = coarse.camera_from_object;
    PoseEstimate fine = icp_.Refine(used_, icp_.Outline(points), model, local);
    // ICP must not make it worse. With silhouettes it checks its own objective: the outline
    // may move the points' mean distance up a little, on purpose.
    if (!fine.success || (!silhouettes_ && fine.mean_distance_m > coarse.mean_distance_m)) return coarse;
    fine.spread = coarse.spread;
    fine.evaluations += coarse.evaluations;
    return fine;
  }

 private:
  static ScalingSeriesOptions SeriesOf(const ScalingSeriesIcpOptions& o) {
    ScalingSeriesOptions series = o.series;
    series.smooth_radius_rad = 0;  // done above
    return series;
  }
  static PoseIcpOptions IcpOf(const ScalingSeriesIcpOptions& o) {
    PoseIcpOptions icp;
    icp.iterations = o.icp_iterations;
    icp.max_distance_m = o.icp_max_distance_m;
    icp.max_points = o.series.max_points;
    icp.silhouette_weight = o.silhouette_weight;
    icp.max_incidence_deg = o.max_incidence_deg;
    return icp;
  }
  int max_points_;
  double smooth_radius_rad_;
  bool silhouettes_;
  RaySmoother smoother_;
  std::vector<Eigen::Vector3f> used_;
  ScalingSeries series_;
  PoseIcp icp_;
};

}  // namespace

void RegisterPose(Registry& registry) {
  // The 6-DOF variants smooth the depth over ~3.5 Kinect pixels: their objects stand metres
  // away, where the depth steps are centimetres. At 2 and 3 DOF (seed 003's table top at
  // 1.2 m, steps of 4 mm) smoothing only blurs the edges.
  const double smooth = 0.006;
  for (int dof : {2, 3, 6}) {
    ScalingSeriesOptions o;
    if (dof == 6) o.smooth_radius_rad = smooth;
    const std::string d = std::to_string(dof);
    const Params problem = {{"dof", static_cast<double>(dof)}};  // the harness poses it; the region carries it
    AddVariant<PoseEstimator, ScalingSeries>(registry, "pose.scaling_series." + d + "dof",
                                             "Scaling Series (Petrovskaya): annealed particle rounds in a shrinking "
                                             "region, " + d + " DOF (seed 003)",
                                             o, problem);
    PoseIcpOptions icp;
    icp.smooth_radius_rad = o.smooth_radius_rad;
    AddVariant<PoseEstimator, PoseIcp>(registry, "pose.icp." + d + "dof",
                                       "ICP from the initial state, point-to-surface, " + d +
                                           " DOF (the baseline beside Scaling Series)",
                                       icp, problem);
    ScalingSeriesIcpOptions both;
    both.series = o;
    if (dof == 6) both.silhouette_weight = 1;
    AddVariant<PoseEstimator, ScalingSeriesIcp>(registry, "pose.scaling_series_icp." + d + "dof",
                                                "Scaling Series, then ICP from its estimate, " + d + " DOF", both, problem);
  }
}

}  // namespace kinsim::algorithms
