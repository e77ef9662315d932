#include "algorithms/nonrigid/deformation_graph.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <queue>
#include <string>
#include <tuple>
#include <unordered_map>

#include <ceres/ceres.h>
#include <Eigen/Geometry>

#include "algorithms/buckets.h"
#include "algorithms/nonrigid/deformation_costs.h"
#include "core/check.h"

namespace kinsim::algorithms {

bool ChromaImage::Sample(double u, double v, Eigen::Vector2d* c, Eigen::Matrix2d* dc_duv) const {
  const double x = u - x0, y = v - y0;
  if (!(x >= 0 && y >= 0 && x < width - 1 && y < height - 1)) return false;
  const int ix = static_cast<int>(x), iy = static_cast<int>(y);
  const double fx = x - ix, fy = y - iy;
  const size_t i = static_cast<size_t>(iy) * width + ix;
  const Eigen::Vector2d c00 = chroma[i].cast<double>(), c10 = chroma[i + 1].cast<double>(),
                        c01 = chroma[i + width].cast<double>(), c11 = chroma[i + width + 1].cast<double>();
  *c = (1 - fy) * ((1 - fx) * c00 + fx * c10) + fy * ((1 - fx) * c01 + fx * c11);
  dc_duv->col(0) = (1 - fy) * (c10 - c00) + fy * (c11 - c01);
  dc_duv->col(1) = (1 - fx) * (c01 - c00) + fx * (c11 - c10);
  return true;
}

void GraphOptions::Check() const {
  KINSIM_THROW_UNLESS(std::isfinite(node_spacing_m) && node_spacing_m > 0, "node_spacing_m: expected a positive number (got ",
                      node_spacing_m, ")");
}

void FitOptions::Check() const {
  for (const auto& [name, value] : {std::pair<const char*, double>{"w_rot", w_rot}, {"det_weight", det_weight},
                                    {"w_reg", w_reg}, {"w_data", w_data}})
    KINSIM_THROW_UNLESS(std::isfinite(value) && value >= 0, name, ": expected a number >= 0 (got ", value, ")");
  KINSIM_THROW_UNLESS(iterations >= 1, "iterations: expected an integer >= 1 (got ", iterations, ")");
}

namespace {

/// The mesh's edges, both ways, by vertex; InputError (naming `what`) on a vertex out of range.
std::vector<std::vector<int>> MeshEdges(int nv, const std::vector<Eigen::Vector3i>& triangles, const char* what) {
  std::vector<std::vector<int>> edges(nv);
  for (const Eigen::Vector3i& t : triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      KINSIM_THROW_UNLESS(a >= 0 && a < nv && b >= 0 && b < nv, what, ": a triangle's vertex ", a < 0 || a >= nv ? a : b, " of ",
                          nv);
      edges[a].push_back(b), edges[b].push_back(a);
    }
  return edges;
}

}  // namespace

DeformationGraph BuildDeformationGraph(const std::vector<Eigen::Vector3d>& vertices, const GraphOptions& o) {
  return BuildDeformationGraph(vertices, {}, o);
}

DeformationGraph BuildDeformationGraph(const std::vector<Eigen::Vector3d>& vertices, const std::vector<Eigen::Vector3i>& triangles,
                                       const GraphOptions& o) {
  o.Check();
  KINSIM_THROW_UNLESS(!vertices.empty(), "deformation graph: no vertex");
  constexpr int kK = DeformationGraph::kNodesPerVertex;
  const int nv = static_cast<int>(vertices.size());
  // The mesh's edges (both ways, by vertex) and its connected components.
  const std::vector<std::vector<int>> edges = triangles.empty() ? std::vector<std::vector<int>>{}
                                                                 : MeshEdges(nv, triangles, "deformation graph");
  std::vector<int> component(nv, 0);
  if (!triangles.empty()) {
    std::fill(component.begin(), component.end(), -1);
    for (int start = 0, id = 0; start < nv; ++start) {
      if (component[start] >= 0) continue;
      std::vector<int> stack = {start};
      component[start] = id;
      while (!stack.empty()) {
        const int v = stack.back();
        stack.pop_back();
        for (const int w : edges[v])
          if (component[w] < 0) component[w] = id, stack.push_back(w);
      }
      ++id;
    }
  }
  DeformationGraph g;
  // Greedy sampling on a grid of node_spacing_m cells (a node's rivals lie in the 27 cells
  // around), each connected component on its own.
  const double s = o.node_spacing_m;
  const auto cell = [&](const Eigen::Vector3d& p) { return (p / s).array().floor().cast<int64_t>().matrix().eval(); };
  const auto key = [](int64_t x, int64_t y, int64_t z) {
    return static_cast<uint64_t>((x & 0x1fffff) | (y & 0x1fffff) << 21 | (z & 0x1fffff) << 42);
  };
  std::unordered_map<uint64_t, std::vector<int>> grid;
  std::vector<int> node_component, node_vertex;
  for (int i = 0; i < nv; ++i) {
    const Eigen::Vector3d& v = vertices[i];
    const auto c = cell(v);
    bool near = false;
    for (int64_t dz = -1; dz <= 1 && !near; ++dz)
      for (int64_t dy = -1; dy <= 1 && !near; ++dy)
        for (int64_t dx = -1; dx <= 1 && !near; ++dx) {
          const auto it = grid.find(key(c.x() + dx, c.y() + dy, c.z() + dz));
          if (it == grid.end()) continue;
          for (const int n : it->second)
            if (node_component[n] == component[i] && (g.nodes[n] - v).squaredNorm() < s * s) near = true;
        }
    if (near) continue;
    grid[key(c.x(), c.y(), c.z())].push_back(static_cast<int>(g.nodes.size()));
    g.nodes.push_back(v);
    node_component.push_back(component[i]);
    node_vertex.push_back(i);
  }
  const int nn = static_cast<int>(g.nodes.size());
  KINSIM_THROW_UNLESS(nn >= 2, "deformation graph: ", nn, " node (node_spacing_m ", s, " spans the surface)");
  // Each vertex's kK + 1 nearest nodes: along the mesh's edges (Dijkstra from every node at
  // once, each vertex taking the first kK + 1 nodes to reach it), or straight without triangles.
  using Near = std::array<std::pair<double, int>, kK + 1>;
  Near none;
  none.fill({std::numeric_limits<double>::infinity(), -1});
  std::vector<Near> best(nv, none);
  std::vector<int> found(nv, 0);
  if (triangles.empty()) {
    for (int i = 0; i < nv; ++i)
      for (int n = 0; n < nn; ++n) {
        const double d = (g.nodes[n] - vertices[i]).norm();
        if (d >= best[i][kK].first) continue;
        int at = kK;
        while (at > 0 && best[i][at - 1].first > d) best[i][at] = best[i][at - 1], --at;
        best[i][at] = {d, n};
        found[i] = std::min(found[i] + 1, kK + 1);
      }
  } else {
    using Entry = std::tuple<double, int, int>;  // distance, vertex, node
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
    for (int n = 0; n < nn; ++n) queue.emplace(0.0, node_vertex[n], n);
    while (!queue.empty()) {
      const auto [d, v, n] = queue.top();
      queue.pop();
      if (found[v] > kK) continue;
      bool seen = false;
      for (int k = 0; k < found[v]; ++k) seen |= best[v][k].second == n;
      if (seen) continue;
      best[v][found[v]++] = {d, n};
      for (const int w : edges[v])
        if (found[w] <= kK) queue.emplace(d + (vertices[w] - vertices[v]).norm(), w, n);
    }
  }
  g.vertex_nodes.resize(nv);
  g.vertex_weights.resize(nv);
  g.neighbours.assign(nn, {});
  for (int i = 0; i < nv; ++i) {
    const int used = std::min(kK, found[i]);
    KINSIM_DEMAND(used >= 1);  // every component holds a node
    const double d_max = found[i] > kK ? best[i][kK].first : 1.5 * best[i][used - 1].first + 1e-9;
    double sum = 0;
    for (int k = 0; k < kK; ++k) {
      g.vertex_nodes[i][k] = k < used ? best[i][k].second : -1;
      const double w = k < used ? std::pow(1 - best[i][k].first / std::max(d_max, 1e-12), 2) : 0;
      g.vertex_weights[i][k] = w;
      sum += w;
    }
    if (!(sum > 0)) g.vertex_weights[i] = {1, 0, 0, 0}, sum = 1;  // on the next node's sphere
    for (double& w : g.vertex_weights[i]) w /= sum;
    for (int a = 0; a < used; ++a)
      for (int b = 0; b < used; ++b)
        if (a != b) g.neighbours[best[i][a].second].push_back(best[i][b].second);
  }
  for (auto& n : g.neighbours) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  g.node_vertices = std::move(node_vertex);
  return g;
}

double CrossPartEdgeShare(const DeformationGraph& graph, const std::vector<int>& vertex_part) {
  KINSIM_THROW_UNLESS(vertex_part.size() == graph.vertex_nodes.size() && graph.node_vertices.size() == graph.nodes.size(),
                      "edge share: ", vertex_part.size(), " parts for ", graph.vertex_nodes.size(), " vertices, ",
                      graph.node_vertices.size(), " sampled vertices for ", graph.nodes.size(), " nodes");
  size_t edges = 0, across = 0;
  for (size_t j = 0; j < graph.neighbours.size(); ++j)
    for (const int k : graph.neighbours[j]) {
      if (k <= static_cast<int>(j)) continue;
      ++edges;
      across += vertex_part[graph.node_vertices[j]] != vertex_part[graph.node_vertices[k]];
    }
  return edges ? static_cast<double>(across) / edges : 0.0;
}

Eigen::Vector3d Deform(const DeformationGraph& graph, const std::vector<NodeTransform>& transforms, int i,
                       const Eigen::Vector3d& v) {
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (int k = 0; k < DeformationGraph::kNodesPerVertex; ++k) {
    const int j = graph.vertex_nodes[i][k];
    if (j < 0) break;
    const Eigen::Vector3d& g = graph.nodes[j];
    out += graph.vertex_weights[i][k] * (transforms[j].a * (v - g) + g + transforms[j].t);
  }
  return out;
}

Eigen::Vector3d DeformNormal(const DeformationGraph& graph, const std::vector<NodeTransform>& transforms, int i,
                             const Eigen::Vector3d& n) {
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (int k = 0; k < DeformationGraph::kNodesPerVertex; ++k) {
    const int j = graph.vertex_nodes[i][k];
    if (j < 0) break;
    out += graph.vertex_weights[i][k] * (transforms[j].a * n);
  }
  const double norm = out.norm();
  return norm > 0 ? Eigen::Vector3d(out / norm) : n;
}

double RotationEnergy(const std::vector<NodeTransform>& transforms, double det_weight) {
  double e = 0;
  for (const NodeTransform& x : transforms)
    e += (x.a.transpose() * x.a - Eigen::Matrix3d::Identity()).squaredNorm() + det_weight * std::pow(x.a.determinant() - 1, 2);
  return e;
}

double RegularizationEnergy(const DeformationGraph& graph, const std::vector<NodeTransform>& transforms) {
  double e = 0;
  for (size_t j = 0; j < graph.nodes.size(); ++j)
    for (const int k : graph.neighbours[j])
      e += (transforms[j].a * (graph.nodes[k] - graph.nodes[j]) + graph.nodes[j] + transforms[j].t -
            (graph.nodes[k] + transforms[k].t))
               .squaredNorm();
  return e;
}

namespace deformation {
namespace {

/// sqrt(w) times E_rot's residuals of one A (9 parameters, column-major): the Frobenius norm's
/// six distinct entries (off-diagonal ones counted twice, hence sqrt 2) and sqrt(c)(det A - 1).
class RotationTerm final : public ceres::SizedCostFunction<7, 9> {
 public:
  RotationTerm(double w, double c) : s_(std::sqrt(w)), sc_(std::sqrt(w * c)) {}
  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    const Eigen::Map<const Eigen::Vector3d> c1(p[0]), c2(p[0] + 3), c3(p[0] + 6);
    const double k2 = std::sqrt(2.0);
    r[0] = s_ * k2 * c1.dot(c2), r[1] = s_ * k2 * c1.dot(c3), r[2] = s_ * k2 * c2.dot(c3);
    r[3] = s_ * (c1.squaredNorm() - 1), r[4] = s_ * (c2.squaredNorm() - 1), r[5] = s_ * (c3.squaredNorm() - 1);
    r[6] = sc_ * (c1.dot(c2.cross(c3)) - 1);
    if (jac && jac[0]) {
      Eigen::Map<Eigen::Matrix<double, 7, 9, Eigen::RowMajor>> j(jac[0]);
      j.setZero();
      j.block<1, 3>(0, 0) = s_ * k2 * c2.transpose(), j.block<1, 3>(0, 3) = s_ * k2 * c1.transpose();
      j.block<1, 3>(1, 0) = s_ * k2 * c3.transpose(), j.block<1, 3>(1, 6) = s_ * k2 * c1.transpose();
      j.block<1, 3>(2, 3) = s_ * k2 * c3.transpose(), j.block<1, 3>(2, 6) = s_ * k2 * c2.transpose();
      j.block<1, 3>(3, 0) = 2 * s_ * c1.transpose();
      j.block<1, 3>(4, 3) = 2 * s_ * c2.transpose();
      j.block<1, 3>(5, 6) = 2 * s_ * c3.transpose();
      j.block<1, 3>(6, 0) = sc_ * c2.cross(c3).transpose();
      j.block<1, 3>(6, 3) = sc_ * c3.cross(c1).transpose();
      j.block<1, 3>(6, 6) = sc_ * c1.cross(c2).transpose();
    }
    return true;
  }

 private:
  double s_, sc_;
};

/// sqrt(w) (A_j d + g_j + t_j - g_k - t_k), d = g_k - g_j: parameters A_j, t_j, t_k.
class RegularizationTerm final : public ceres::SizedCostFunction<3, 9, 3, 3> {
 public:
  RegularizationTerm(double w, const Eigen::Vector3d& gj, const Eigen::Vector3d& gk) : s_(std::sqrt(w)), gj_(gj), gk_(gk) {}
  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    const Eigen::Map<const Eigen::Matrix3d> a(p[0]);
    const Eigen::Map<const Eigen::Vector3d> tj(p[1]), tk(p[2]);
    const Eigen::Vector3d d = gk_ - gj_;
    Eigen::Map<Eigen::Vector3d> residual(r);
    residual = s_ * (a * d + gj_ + tj - gk_ - tk);
    if (jac) {
      if (jac[0]) {
        Eigen::Map<Eigen::Matrix<double, 3, 9, Eigen::RowMajor>> j(jac[0]);
        j.setZero();
        for (int c = 0; c < 3; ++c)
          for (int i = 0; i < 3; ++i) j(i, c * 3 + i) = s_ * d[c];
      }
      for (int b = 1; b <= 2; ++b)
        if (jac[b]) {
          Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> j(jac[b]);
          j = (b == 1 ? s_ : -s_) * Eigen::Matrix3d::Identity();
        }
    }
    return true;
  }

 private:
  double s_;
  Eigen::Vector3d gj_, gk_;
};

/// A term on one vertex's deformed position p = sum_j w_j (A_j (v - g_j) + g_j + t_j): its
/// parameter blocks (A_j, t_j per node, in order), p, and the blocks' Jacobians from dr/dp.
template <int kResiduals>
class VertexTerm : public ceres::CostFunction {
 protected:
  VertexTerm(const DeformationGraph& graph, int vertex, const Eigen::Vector3d& v) {
    set_num_residuals(kResiduals);
    for (int k = 0; k < DeformationGraph::kNodesPerVertex; ++k) {
      const int j = graph.vertex_nodes[vertex][k];
      if (j < 0) break;
      weight_[used_] = graph.vertex_weights[vertex][k], g_[used_] = graph.nodes[j], offset_[used_] = v - graph.nodes[j];
      ++used_;
      mutable_parameter_block_sizes()->push_back(9);
      mutable_parameter_block_sizes()->push_back(3);
    }
  }
  /// The deformed position, and the normal `n` moved by the same blend of the A_j when given.
  Eigen::Vector3d Position(double const* const* p, const Eigen::Vector3d* n = nullptr, Eigen::Vector3d* moved = nullptr) const {
    Eigen::Vector3d at = Eigen::Vector3d::Zero();
    if (moved) moved->setZero();
    for (int k = 0; k < used_; ++k) {
      const Eigen::Map<const Eigen::Matrix3d> a(p[2 * k]);
      const Eigen::Map<const Eigen::Vector3d> t(p[2 * k + 1]);
      at += weight_[k] * (a * offset_[k] + g_[k] + t);
      if (moved) *moved += weight_[k] * (a * *n);
    }
    return at;
  }
  /// dr/dA_j (column-major A) = dr/dp w_j (v - g_j)^T, dr/dt_j = dr/dp w_j.
  void Jacobians(const Eigen::Matrix<double, kResiduals, 3>& dr_dp, double** jac) const {
    for (int k = 0; k < used_; ++k) {
      if (jac[2 * k]) {
        Eigen::Map<Eigen::Matrix<double, kResiduals, 9, Eigen::RowMajor>> j(jac[2 * k]);
        for (int c = 0; c < 3; ++c) j.template middleCols<3>(3 * c) = dr_dp * (weight_[k] * offset_[k][c]);
      }
      if (jac[2 * k + 1]) {
        Eigen::Map<Eigen::Matrix<double, kResiduals, 3, Eigen::RowMajor>> j(jac[2 * k + 1]);
        j = dr_dp * weight_[k];
      }
    }
  }

 private:
  int used_ = 0;
  std::array<double, DeformationGraph::kNodesPerVertex> weight_{};
  std::array<Eigen::Vector3d, DeformationGraph::kNodesPerVertex> g_, offset_;
};

/// sqrt(w) (p - target).
class TargetTerm final : public VertexTerm<3> {
 public:
  TargetTerm(double w, const DeformationGraph& graph, int vertex, const Eigen::Vector3d& v, const Eigen::Vector3d& target)
      : VertexTerm(graph, vertex, v), s_(std::sqrt(w)), target_(target) {}
  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    Eigen::Map<Eigen::Vector3d> residual(r);
    residual = s_ * (Position(p) - target_);
    if (jac) Jacobians(s_ * Eigen::Matrix3d::Identity(), jac);
    return true;
  }

 private:
  double s_;
  Eigen::Vector3d target_;
};

/// sqrt(w) n . (p - q): the vertex onto the tangent plane of its corresponding point q.
class PlaneTerm final : public VertexTerm<1> {
 public:
  PlaneTerm(double w, const DeformationGraph& graph, int vertex, const Eigen::Vector3d& v, const Eigen::Vector3d& q,
            const Eigen::Vector3d& n)
      : VertexTerm(graph, vertex, v), s_(std::sqrt(w)), q_(q), n_(n) {}
  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    r[0] = s_ * n_.dot(Position(p) - q_);
    if (jac) Jacobians(s_ * n_.transpose(), jac);
    return true;
  }

 private:
  double s_;
  Eigen::Vector3d q_, n_;
};

/// sqrt(w) D(p); the truncation with no pull where the field has no value.
class DistanceTerm final : public VertexTerm<1> {
 public:
  DistanceTerm(double w, const DeformationGraph& graph, int vertex, const Eigen::Vector3d& v, const TsdfVolume& field)
      : VertexTerm(graph, vertex, v), s_(std::sqrt(w)), field_(field) {}
  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    double d = 0;
    Eigen::Vector3d grad = Eigen::Vector3d::Zero();
    // Where nothing was observed, the truncation (as far as the field tells) with no pull: a
    // vertex gains nothing by leaving the observation.
    if (!field_.Sample(Position(p), &d, &grad)) d = field_.options().truncation_m, grad.setZero();
    r[0] = s_ * d;
    if (jac) Jacobians(s_ * grad.transpose(), jac);
    return true;
  }

 private:
  double s_;
  const TsdfVolume& field_;
};

/// sqrt(w) (C(pi(R p + t)) - chroma): the vertex's chromaticity in one Kinect's colour image
/// against its reference's, through the colour camera's projection.
class ColorTerm final : public VertexTerm<2> {
 public:
  ColorTerm(double w, const DeformationGraph& graph, int vertex, const Eigen::Vector3d& v, const ChromaImage& image,
            const Eigen::Vector2d& chroma)
      : VertexTerm(graph, vertex, v), s_(std::sqrt(w)), image_(image), chroma_(chroma) {}
  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    const Eigen::Vector3d q = image_.camera_from_world * Position(p);
    Eigen::Vector2d c;
    Eigen::Matrix2d dc_duv;
    const PinholeCamera& k = image_.camera;
    if (!(q.z() > 0.1) || !image_.Sample(k.fx * q.x() / q.z() + k.cx, k.fy * q.y() / q.z() + k.cy, &c, &dc_duv)) {
      r[0] = r[1] = 0;  // out of view: no pull
      if (jac) Jacobians(Eigen::Matrix<double, 2, 3>::Zero(), jac);
      return true;
    }
    r[0] = s_ * (c.x() - chroma_.x()), r[1] = s_ * (c.y() - chroma_.y());
    if (jac) {
      const double iz = 1 / q.z();
      Eigen::Matrix<double, 2, 3> duv_dq;
      duv_dq << k.fx * iz, 0, -k.fx * q.x() * iz * iz, 0, k.fy * iz, -k.fy * q.y() * iz * iz;
      Jacobians(s_ * dc_duv * duv_dq * image_.camera_from_world.linear(), jac);
    }
    return true;
  }

 private:
  double s_;
  const ChromaImage& image_;
  Eigen::Vector2d chroma_;
};

/// sqrt(w) delta (n_o . (p - o)), delta Eq. 6's check at the current deformation (the vertex's
/// normal moved by the same blend of its nodes' A), held as a constant in the Jacobian.
class ContactTerm final : public VertexTerm<1> {
 public:
  ContactTerm(double w, const DeformationGraph& graph, int vertex, const Eigen::Vector3d& v, const Eigen::Vector3d& n,
              const Contact& contact)
      : VertexTerm(graph, vertex, v), s_(std::sqrt(w)), n_(n), contact_(contact) {}
  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    Eigen::Vector3d n;
    const Eigen::Vector3d d = Position(p, &n_, &n) - contact_.point;
    const double depth = contact_.normal.dot(d);
    const double on = n.dot(d) > 0 && depth < 0 ? s_ : 0.0;
    r[0] = on * depth;
    if (jac) Jacobians(on * contact_.normal.transpose(), jac);
    return true;
  }

 private:
  double s_;
  Eigen::Vector3d n_;
  Contact contact_;
};

/// sqrt(w) D(R(q) p + t) for a rigid model's point p: parameters q (Eigen's x, y, z, w) and t.
/// R(q) p = p + 2w (v x p) + 2 v x (v x p) with v = (x, y, z): its derivative in q on unit
/// quaternions is what Ceres' manifold projects.
class RigidDistanceTerm final : public ceres::SizedCostFunction<1, 4, 3> {
 public:
  RigidDistanceTerm(double w, const Eigen::Vector3d& p, const TsdfVolume& field) : s_(std::sqrt(w)), p_(p), field_(field) {}
  bool Evaluate(double const* const* x, double* r, double** jac) const override {
    const Eigen::Map<const Eigen::Vector3d> v(x[0]), t(x[1]);
    const double qw = x[0][3];
    const Eigen::Vector3d vp = v.cross(p_);
    const Eigen::Vector3d at = p_ + 2 * qw * vp + 2 * v.cross(vp) + t;
    double d = 0;
    Eigen::Vector3d grad = Eigen::Vector3d::Zero();
    if (!field_.Sample(at, &d, &grad)) d = field_.options().truncation_m, grad.setZero();  // as DistanceTerm
    r[0] = s_ * d;
    if (!jac) return true;
    if (jac[0]) {
      Eigen::Matrix3d cross_p;
      cross_p << 0, -p_.z(), p_.y(), p_.z(), 0, -p_.x(), -p_.y(), p_.x(), 0;
      const Eigen::Matrix3d d_dv = -2 * qw * cross_p +
                                   2 * (v.dot(p_) * Eigen::Matrix3d::Identity() + v * p_.transpose() - 2 * p_ * v.transpose());
      const Eigen::RowVector3d g = s_ * grad.transpose();
      const Eigen::RowVector3d dv = g * d_dv;
      jac[0][0] = dv[0], jac[0][1] = dv[1], jac[0][2] = dv[2], jac[0][3] = g.dot(2 * vp);
    }
    if (jac[1])
      for (int i = 0; i < 3; ++i) jac[1][i] = s_ * grad[i];
    return true;
  }

 private:
  double s_;
  Eigen::Vector3d p_;
  const TsdfVolume& field_;
};

}  // namespace

std::unique_ptr<ceres::CostFunction> RotationCost(double w, double det_weight) {
  return std::make_unique<RotationTerm>(w, det_weight);
}
std::unique_ptr<ceres::CostFunction> RegularizationCost(double w, const Eigen::Vector3d& gj, const Eigen::Vector3d& gk) {
  return std::make_unique<RegularizationTerm>(w, gj, gk);
}
std::unique_ptr<ceres::CostFunction> TargetCost(double w, const DeformationGraph& graph, int vertex, const Eigen::Vector3d& v,
                                                const Eigen::Vector3d& target) {
  return std::make_unique<TargetTerm>(w, graph, vertex, v, target);
}
std::unique_ptr<ceres::CostFunction> DistanceCost(double w, const DeformationGraph& graph, int vertex, const Eigen::Vector3d& v,
                                                  const TsdfVolume& field) {
  return std::make_unique<DistanceTerm>(w, graph, vertex, v, field);
}
std::unique_ptr<ceres::CostFunction> PlaneCost(double w, const DeformationGraph& graph, int vertex, const Eigen::Vector3d& v,
                                               const Eigen::Vector3d& q, const Eigen::Vector3d& n) {
  return std::make_unique<PlaneTerm>(w, graph, vertex, v, q, n);
}
std::unique_ptr<ceres::CostFunction> RigidDistanceCost(double w, const Eigen::Vector3d& p, const TsdfVolume& field) {
  return std::make_unique<RigidDistanceTerm>(w, p, field);
}
std::unique_ptr<ceres::CostFunction> ColorCost(double w, const DeformationGraph& graph, int vertex, const Eigen::Vector3d& v,
                                               const ChromaImage& image, const Eigen::Vector2d& chroma) {
  return std::make_unique<ColorTerm>(w, graph, vertex, v, image, chroma);
}
std::vector<double*> TargetBlocks(const DeformationGraph& graph, int vertex, std::vector<NodeTransform>* x) {
  std::vector<double*> blocks;
  for (const int j : graph.vertex_nodes[vertex]) {
    if (j < 0) break;
    blocks.push_back((*x)[j].a.data());
    blocks.push_back((*x)[j].t.data());
  }
  return blocks;
}

}  // namespace deformation

namespace {

/// Levenberg-Marquardt on `problem`, one thread (the same result whatever the machine's cores).
FitReport Solve(ceres::Problem* problem, int iterations, ceres::LinearSolverType solver, const char* what) {
  ceres::Solver::Options so;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = solver;
  // Eigen's simplicial Cholesky: one thread, the same factor whatever the machine (CHOLMOD's
  // supernodal factor runs on threaded BLAS, whose spinning threads cost more than they gain on
  // a few thousand unknowns).
  if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE))
    so.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  if (solver == ceres::CGNR) {
    // Each step's normal equations solved by Jacobi-preconditioned conjugate gradients, to a
    // residual a thousandth of the start's: the graph's thousands of unknowns factor in tens
    // of ms, and a warm-started step needs a few dozen products with J.
    so.preconditioner_type = ceres::JACOBI;
    so.max_linear_solver_iterations = 100;
    so.eta = 1e-3;
  }
  so.max_num_iterations = iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem, &summary);
  if (!summary.IsSolutionUsable()) throw RuntimeError(std::string(what) + ": Ceres: " + summary.message);
  return {summary.initial_cost, summary.final_cost, static_cast<int>(summary.iterations.size()),
          summary.termination_type == ceres::CONVERGENCE};
}

/// The fit of Eq. 3's E_rot and E_reg plus the data terms `add_data` puts in the problem.
template <class AddData>
FitReport Fit(const DeformationGraph& graph, size_t vertices, const FitOptions& o, std::vector<NodeTransform>* x,
              const AddData& add_data) {
  o.Check();
  KINSIM_THROW_UNLESS(vertices == graph.vertex_nodes.size(), "deformation fit: ", vertices, " vertices for a graph of ",
                      graph.vertex_nodes.size());
  if (x->empty()) x->resize(graph.nodes.size());
  KINSIM_THROW_UNLESS(x->size() == graph.nodes.size(), "deformation fit: ", x->size(), " transforms for ", graph.nodes.size(),
                      " nodes");
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  for (NodeTransform& n : *x) {
    problem.AddParameterBlock(n.a.data(), 9);
    problem.AddParameterBlock(n.t.data(), 3);
  }
  if (o.w_rot > 0)
    for (NodeTransform& n : *x) problem.AddResidualBlock(deformation::RotationCost(o.w_rot, o.det_weight).release(), nullptr, n.a.data());
  if (o.w_reg > 0)
    for (size_t j = 0; j < graph.nodes.size(); ++j)
      for (const int k : graph.neighbours[j])
        problem.AddResidualBlock(deformation::RegularizationCost(o.w_reg, graph.nodes[j], graph.nodes[k]).release(), nullptr,
                                 (*x)[j].a.data(), (*x)[j].t.data(), (*x)[k].t.data());
  if (o.w_data > 0) add_data(&problem);
  return Solve(&problem, o.iterations, o.conjugate_gradients ? ceres::CGNR : ceres::SPARSE_NORMAL_CHOLESKY, "deformation fit");
}

}  // namespace

FitReport FitToTargets(const DeformationGraph& graph, const std::vector<Eigen::Vector3d>& vertices,
                       const std::vector<Eigen::Vector3d>& targets, const FitOptions& o, std::vector<NodeTransform>* x) {
  KINSIM_THROW_UNLESS(targets.size() == vertices.size(), "deformation fit: ", vertices.size(), " vertices and ", targets.size(),
                      " targets");
  return Fit(graph, vertices.size(), o, x, [&](ceres::Problem* problem) {
    for (size_t i = 0; i < vertices.size(); ++i) {
      if (!targets[i].allFinite()) continue;
      const int vi = static_cast<int>(i);
      problem->AddResidualBlock(deformation::TargetCost(o.w_data, graph, vi, vertices[i], targets[i]).release(), nullptr,
                                deformation::TargetBlocks(graph, vi, x));
    }
  });
}

double IntersectionTerm(const Eigen::Vector3d& v, const Eigen::Vector3d& n, const Eigen::Vector3d& other,
                        const Eigen::Vector3d& other_normal) {
  const Eigen::Vector3d d = v - other;
  return n.dot(d) > 0 && other_normal.dot(d) < 0 ? std::pow(other_normal.dot(d), 2) : 0.0;
}

std::vector<Contact> FindContacts(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                                  const std::vector<Eigen::Vector3d>& others, const std::vector<Eigen::Vector3d>& other_normals,
                                  double reach) {
  KINSIM_THROW_UNLESS(points.size() == normals.size() && others.size() == other_normals.size(),
                      "contacts: a normal per point expected");
  std::vector<Contact> out;
  if (others.empty()) return out;
  std::vector<Eigen::Vector3f> cloud;
  for (const Eigen::Vector3d& p : others) cloud.push_back(p.cast<float>());
  BucketGrid grid;
  grid.Build(cloud, static_cast<float>(reach / 4));
  const float reach2 = static_cast<float>(reach * reach);
  for (size_t i = 0; i < points.size(); ++i) {
    const int j = grid.Nearest(points[i].cast<float>(), reach2);
    if (j < 0 || IntersectionTerm(points[i], normals[i], others[j], other_normals[j]) == 0) continue;
    out.push_back({static_cast<int>(i), others[j], other_normals[j]});
  }
  return out;
}

bool SurfaceNeighbourhoods::Contains(int i, int j) const {
  return std::binary_search(vertices.begin() + start[i], vertices.begin() + start[i + 1], j);
}

SurfaceNeighbourhoods GeodesicNeighbourhoods(const std::vector<Eigen::Vector3d>& vertices,
                                             const std::vector<Eigen::Vector3i>& triangles, double radius) {
  KINSIM_THROW_UNLESS(std::isfinite(radius) && radius >= 0, "surface neighbourhoods: radius ", radius, " m");
  const int nv = static_cast<int>(vertices.size());
  const std::vector<std::vector<int>> edges = MeshEdges(nv, triangles, "surface neighbourhoods");
  SurfaceNeighbourhoods out;
  out.start.reserve(nv + 1);
  out.start.push_back(0);
  // Dijkstra from each vertex, cut at the radius; the distances and the queue are reused.
  std::vector<double> distance(nv, std::numeric_limits<double>::infinity());
  std::vector<int> reached;
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  for (int i = 0; i < nv; ++i) {
    distance[i] = 0, reached.assign(1, i), queue.emplace(0.0, i);
    while (!queue.empty()) {
      const auto [d, v] = queue.top();
      queue.pop();
      if (d > distance[v]) continue;
      for (const int w : edges[v]) {
        const double dw = d + (vertices[w] - vertices[v]).norm();
        if (dw > radius || dw >= distance[w]) continue;
        if (distance[w] == std::numeric_limits<double>::infinity()) reached.push_back(w);
        distance[w] = dw, queue.emplace(dw, w);
      }
    }
    std::sort(reached.begin(), reached.end());
    out.vertices.insert(out.vertices.end(), reached.begin(), reached.end());
    out.start.push_back(static_cast<int>(out.vertices.size()));
    for (const int v : reached) distance[v] = std::numeric_limits<double>::infinity();
  }
  return out;
}

SurfaceNeighbourhoods EuclideanNeighbourhoods(const std::vector<Eigen::Vector3d>& vertices, double radius) {
  KINSIM_THROW_UNLESS(std::isfinite(radius) && radius >= 0, "surface neighbourhoods: radius ", radius, " m");
  SurfaceNeighbourhoods out;
  out.start.reserve(vertices.size() + 1);
  out.start.push_back(0);
  if (vertices.empty()) return out;
  // Cells of the radius: a vertex's neighbours lie in the 27 cells around its own.
  const double cell = std::max(radius, 1e-6);
  Eigen::Vector3d lo = vertices[0];
  for (const Eigen::Vector3d& v : vertices) lo = lo.cwiseMin(v);
  std::unordered_map<uint64_t, std::vector<int>> cells;
  const auto key = [](const Eigen::Vector3i& c) {
    return (static_cast<uint64_t>(c.x() & 0x1fffff) << 42) | (static_cast<uint64_t>(c.y() & 0x1fffff) << 21) |
           static_cast<uint64_t>(c.z() & 0x1fffff);
  };
  std::vector<Eigen::Vector3i> cell_of(vertices.size());
  for (size_t i = 0; i < vertices.size(); ++i) {
    cell_of[i] = ((vertices[i] - lo) / cell).array().floor().cast<int>();
    cells[key(cell_of[i])].push_back(static_cast<int>(i));
  }
  const double radius2 = radius * radius;
  std::vector<int> near;
  for (size_t i = 0; i < vertices.size(); ++i) {
    near.clear();
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells.find(key(cell_of[i] + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells.end()) continue;
          for (const int j : it->second)
            if ((vertices[j] - vertices[i]).squaredNorm() <= radius2) near.push_back(j);
        }
    std::sort(near.begin(), near.end());
    out.vertices.insert(out.vertices.end(), near.begin(), near.end());
    out.start.push_back(static_cast<int>(out.vertices.size()));
  }
  return out;
}

std::vector<Contact> FindSelfContacts(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                                      const SurfaceNeighbourhoods& near, double depth, const std::vector<uint8_t>* use) {
  KINSIM_THROW_UNLESS(std::isfinite(depth) && depth > 0, "self-contacts: depth ", depth, " m");
  KINSIM_THROW_UNLESS(points.size() == normals.size() && near.start.size() == points.size() + 1 &&
                          (!use || use->size() == points.size()),
                      "self-contacts: ", normals.size(), " normals and ", near.start.size() - 1, " neighbourhoods for ",
                      points.size(), " points");
  std::vector<Contact> out;
  std::vector<Eigen::Vector3f> cloud;
  cloud.reserve(points.size());
  for (const Eigen::Vector3d& p : points) cloud.push_back(p.cast<float>());
  BucketGrid grid;
  grid.Build(cloud, static_cast<float>(depth));
  const float depth2 = static_cast<float>(depth * depth);
  for (size_t i = 0; i < points.size(); ++i) {
    if (use && !(*use)[i]) continue;
    const int self = static_cast<int>(i);
    const int j = grid.Nearest(cloud[i], depth2, [&](int k) { return (!use || (*use)[k]) && !near.Contains(self, k); });
    if (j < 0) continue;
    // On one surface the nearest vertex outside the neighbourhood need not be a closest point:
    // on any convex part IntersectionTerm's condition holds for every chord, and a thin part's
    // far side (a neck seen from under the head) has the near side behind its tangent plane. A
    // side of the body pressed into another lies behind it, within 60 degrees of its inward
    // normal, and the two face each other (their normals oppose).
    const Eigen::Vector3d d = points[i] - points[j];
    if (normals[i].dot(normals[j]) >= 0 || normals[j].dot(d) > -0.5 * d.norm() ||
        IntersectionTerm(points[i], normals[i], points[j], normals[j]) == 0)
      continue;
    out.push_back({self, points[j], normals[j]});
  }
  return out;
}

namespace {
/// E_insct's residuals over `contacts`, w times.
void AddContacts(const DeformationGraph& graph, const std::vector<Eigen::Vector3d>& vertices,
                 const std::vector<Eigen::Vector3d>& normals, const std::vector<Contact>& contacts, double w,
                 std::vector<NodeTransform>* x, ceres::Problem* problem) {
  for (const Contact& c : contacts) {
    KINSIM_THROW_UNLESS(c.vertex >= 0 && static_cast<size_t>(c.vertex) < vertices.size(), "deformation fit: contact vertex ",
                        c.vertex, " of ", vertices.size());
    problem->AddResidualBlock(new deformation::ContactTerm(w, graph, c.vertex, vertices[c.vertex], normals[c.vertex], c), nullptr,
                              deformation::TargetBlocks(graph, c.vertex, x));
  }
}
}  // namespace

FitReport FitApart(const DeformationGraph& graph, const std::vector<Eigen::Vector3d>& vertices,
                   const std::vector<Eigen::Vector3d>& normals, const std::vector<Contact>& contacts, const FitOptions& o,
                   std::vector<NodeTransform>* x) {
  KINSIM_THROW_UNLESS(normals.size() == vertices.size(), "deformation fit: ", normals.size(), " normals for ", vertices.size(),
                      " vertices");
  return Fit(graph, vertices.size(), o, x, [&](ceres::Problem* problem) {
    AddContacts(graph, vertices, normals, contacts, o.w_data, x, problem);
  });
}

FitReport FitRigidToDistanceField(const std::vector<Eigen::Vector3d>& points, const TsdfVolume& field, const FitOptions& o,
                                  RigidMotion* motion) {
  o.Check();
  KINSIM_THROW_UNLESS(!points.empty(), "rigid fit: no point");
  motion->rotation.normalize();
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  double* q = motion->rotation.coeffs().data();
  double* t = motion->translation.data();
  problem.AddParameterBlock(q, 4, new ceres::EigenQuaternionManifold);
  problem.AddParameterBlock(t, 3);
  for (const Eigen::Vector3d& p : points) problem.AddResidualBlock(deformation::RigidDistanceCost(o.w_data, p, field).release(), nullptr, q, t);
  return Solve(&problem, o.iterations, ceres::DENSE_QR, "rigid fit");
}

FitReport FitToDistanceField(const DeformationGraph& graph, const std::vector<Eigen::Vector3d>& vertices, const TsdfVolume& field,
                             const FitOptions& o, std::vector<NodeTransform>* x, const ExtraTerms& extra) {
  const bool contacts = extra.contacts && !extra.contacts->empty() && extra.weight > 0;
  if (contacts)
    KINSIM_THROW_UNLESS(extra.normals && extra.normals->size() == vertices.size(), "deformation fit: ",
                        extra.normals ? extra.normals->size() : 0, " normals for ", vertices.size(), " vertices");
  KINSIM_THROW_UNLESS(!extra.observed || extra.observed->size() == vertices.size(), "deformation fit: ",
                      extra.observed ? extra.observed->size() : 0, " observed flags for ", vertices.size(), " vertices");
  const bool targets = extra.targets && extra.target_weight > 0;
  if (targets)
    KINSIM_THROW_UNLESS(extra.targets->size() == vertices.size(), "deformation fit: ", extra.targets->size(), " targets for ",
                        vertices.size(), " vertices");
  KINSIM_THROW_UNLESS(!extra.target_normals || (extra.targets && extra.target_normals->size() == extra.targets->size()),
                      "deformation fit: target normals without a target each");
  const bool colors = extra.colors && !extra.colors->empty() && extra.color_weight > 0;
  if (colors)
    for (const ColorObservation& c : *extra.colors)
      KINSIM_THROW_UNLESS(extra.images && c.image >= 0 && static_cast<size_t>(c.image) < extra.images->size() && c.vertex >= 0 &&
                              static_cast<size_t>(c.vertex) < vertices.size(),
                          "deformation fit: colour pair of vertex ", c.vertex, " and image ", c.image, " out of range");
  return Fit(graph, vertices.size(), o, x, [&](ceres::Problem* problem) {
    for (size_t i = 0; i < vertices.size(); ++i) {
      if (!extra.field || (extra.observed && !(*extra.observed)[i])) continue;
      const int vi = static_cast<int>(i);
      problem->AddResidualBlock(deformation::DistanceCost(o.w_data, graph, vi, vertices[i], field).release(), nullptr,
                                deformation::TargetBlocks(graph, vi, x));
    }
    if (contacts) AddContacts(graph, vertices, *extra.normals, *extra.contacts, extra.weight, x, problem);
    if (colors) {
      // One loss for every pair (the problem counts its uses and deletes it once).
      ceres::LossFunction* loss = new ceres::HuberLoss(std::sqrt(extra.color_weight) * extra.color_huber);
      for (const ColorObservation& c : *extra.colors)
        problem->AddResidualBlock(deformation::ColorCost(extra.color_weight, graph, c.vertex, vertices[c.vertex],
                                                         (*extra.images)[c.image], c.chroma)
                                      .release(),
                                  loss, deformation::TargetBlocks(graph, c.vertex, x));
    }
    if (targets)
      for (size_t i = 0; i < vertices.size(); ++i) {
        if (!(*extra.targets)[i].allFinite()) continue;
        const int vi = static_cast<int>(i);
        const Eigen::Vector3d& q = (*extra.targets)[i];
        problem->AddResidualBlock(
            (extra.target_normals ? deformation::PlaneCost(extra.target_weight, graph, vi, vertices[i], q, (*extra.target_normals)[i])
                                  : deformation::TargetCost(extra.target_weight, graph, vi, vertices[i], q))
                .release(),
            nullptr, deformation::TargetBlocks(graph, vi, x));
      }
  });
}

}  // namespace kinsim::algorithms
