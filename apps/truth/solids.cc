// The solids of skinned bodies: which vertices are surface, and how deep a point lies inside.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "apps/truth/truth.h"

namespace kinsim::harness {

// Moller-Trumbore crossings along one ray, then the nearest triangle.
double DepthInside(const Eigen::Vector3f& p, const std::vector<Eigen::Vector3f>& at, const std::vector<Eigen::Vector3i>& tris) {
  const Eigen::Vector3f dir = Eigen::Vector3f(0.5773f, 0.5776f, 0.5771f).normalized();  // off every axis and diagonal
  int crossings = 0;
  for (const Eigen::Vector3i& t : tris) {
    const Eigen::Vector3f& a = at[t[0]];
    const Eigen::Vector3f e1 = at[t[1]] - a, e2 = at[t[2]] - a, q = dir.cross(e2);
    const float det = e1.dot(q);
    if (std::abs(det) < 1e-12f) continue;
    const Eigen::Vector3f sv = p - a, r = sv.cross(e1);
    const float u = sv.dot(q) / det, v = dir.dot(r) / det;
    if (u >= 0 && v >= 0 && u + v <= 1 && e2.dot(r) / det > 0) ++crossings;
  }
  if (crossings % 2 == 0) return 0;
  float best2 = std::numeric_limits<float>::infinity();
  for (const Eigen::Vector3i& t : tris)
    best2 = std::min(best2, (p - metrics::ClosestOnTriangle(p, at[t[0]], at[t[1]], at[t[2]])).squaredNorm());
  return std::sqrt(best2);
}

BodyTopology TopologyOf(const sim::Mesh& mesh) {
  BodyTopology out;
  std::vector<Eigen::Vector3f> at;
  std::vector<Eigen::Vector3i> tris;
  for (const sim::MeshPart& part : mesh.parts) {
    const int offset = static_cast<int>(at.size());
    at.insert(at.end(), part.positions.begin(), part.positions.end());
    for (const auto& t : part.triangles) tris.push_back(t.cast<int>() + Eigen::Vector3i::Constant(offset));
  }
  const int nv = static_cast<int>(at.size());
  std::vector<int> parent(nv);
  for (int i = 0; i < nv; ++i) parent[i] = i;
  const auto root = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (const Eigen::Vector3i& t : tris) parent[root(t[1])] = root(t[0]), parent[root(t[2])] = root(t[0]);
  std::map<int, int> index;  // root -> component, in order of first vertex
  out.component.resize(nv);
  for (int i = 0; i < nv; ++i) out.component[i] = index.emplace(root(i), static_cast<int>(index.size())).first->second;
  out.triangles.resize(index.size());
  for (const Eigen::Vector3i& t : tris) out.triangles[out.component[t[0]]].push_back(t);
  for (int i = 0; i < nv; ++i) {
    bool inside = false;
    for (size_t c = 0; c < out.triangles.size() && !inside; ++c)
      inside = static_cast<int>(c) != out.component[i] && DepthInside(at[i], at, out.triangles[c]) > 0;
    if (!inside) out.surface.push_back(i);
  }
  return out;
}

BodyTopology SolidTopology(const sim::Mesh& mesh) {
  BodyTopology out;
  out.triangles.resize(1);
  for (const sim::MeshPart& part : mesh.parts) {
    const int offset = static_cast<int>(out.component.size());
    for (const auto& t : part.triangles) out.triangles[0].push_back(t.cast<int>() + Eigen::Vector3i::Constant(offset));
    out.component.resize(out.component.size() + part.positions.size(), 0);
  }
  for (size_t i = 0; i < out.component.size(); ++i) out.surface.push_back(static_cast<int>(i));
  return out;
}

void PosedVertices(const sim::FrameTruth& truth, int o, std::vector<Eigen::Vector3f>* points, std::vector<Eigen::Vector3f>* normals) {
  points->clear(), normals->clear();
  const Eigen::Isometry3f pose = truth.world_from_object[o].cast<float>();
  const sim::PosedMesh& posed = truth.posed[o];
  for (size_t part = 0; part < posed.positions.size(); ++part)
    for (size_t i = 0; i < posed.positions[part].size(); ++i) {
      points->push_back(pose * posed.positions[part][i]);
      normals->push_back((pose.linear() * posed.normals[part][i]).normalized());
    }
}

}  // namespace kinsim::harness
