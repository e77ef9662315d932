#pragma once
/// A triangle mesh's vertex normals, area-weighted: each vertex the normalized sum of its
/// triangles' cross products (counter-clockwise triangles give outward normals); zero for a
/// vertex no triangle uses. Triangles must index `vertices` (the caller checks).

#include <vector>

#include <Eigen/Core>

namespace kinsim {

inline std::vector<Eigen::Vector3f> VertexNormals(const std::vector<Eigen::Vector3f>& vertices,
                                                  const std::vector<Eigen::Vector3i>& triangles) {
  std::vector<Eigen::Vector3f> normal(vertices.size(), Eigen::Vector3f::Zero());
  for (const Eigen::Vector3i& t : triangles) {
    const Eigen::Vector3f n = (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
    for (int k = 0; k < 3; ++k) normal[t[k]] += n;
  }
  for (auto& n : normal) n = n.squaredNorm() > 0 ? Eigen::Vector3f(n.normalized()) : Eigen::Vector3f::Zero();
  return normal;
}

}  // namespace kinsim
