#include "apps/eval/mesh_io.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace kinsim::harness {

std::string MeshPly(const algorithms::ColoredMesh& m) {
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment kinsim mesh, world frame, m\nelement vertex " +
                    std::to_string(m.vertices.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
                    "property uchar blue\nelement face " +
                    std::to_string(m.triangles.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  const auto put = [&](const void* p, size_t n) { out.append(static_cast<const char*>(p), n); };
  for (size_t i = 0; i < m.vertices.size(); ++i) {
    put(m.vertices[i].data(), 12);
    for (int c = 0; c < 3; ++c) {
      const uint8_t b = static_cast<uint8_t>(std::clamp(std::lround(255.0 * m.colors[i][c]), 0L, 255L));
      put(&b, 1);
    }
  }
  for (const Eigen::Vector3i& t : m.triangles) {
    const uint8_t three = 3;
    put(&three, 1);
    put(t.data(), 12);
  }
  return out;
}

algorithms::ColoredMesh SubMesh(const algorithms::ColoredMesh& mesh, const std::vector<char>& keep) {
  algorithms::ColoredMesh out;
  std::vector<int> index(mesh.vertices.size(), -1);
  for (size_t i = 0; i < mesh.vertices.size(); ++i)
    if (keep[i]) {
      index[i] = static_cast<int>(out.vertices.size());
      out.vertices.push_back(mesh.vertices[i]);
      out.colors.push_back(mesh.colors[i]);
      if (!mesh.weights.empty()) out.weights.push_back(mesh.weights[i]);
    }
  for (const Eigen::Vector3i& t : mesh.triangles)
    if (keep[t[0]] && keep[t[1]] && keep[t[2]]) out.triangles.emplace_back(index[t[0]], index[t[1]], index[t[2]]);
  return out;
}

}  // namespace kinsim::harness
