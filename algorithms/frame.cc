#include "algorithms/frame.h"

#include <cmath>
#include <unordered_map>

namespace kinsim::algorithms {

PixelCloud CloudFromDepth(const Image<float>& depth_m, const PinholeCamera& camera) {
  PixelCloud cloud;
  size_t valid = 0;
  for (size_t i = 0; i < depth_m.size(); ++i) valid += depth_m.data()[i] > 0;
  cloud.points.reserve(valid);
  cloud.pixels.reserve(valid);
  for (int v = 0; v < depth_m.height(); ++v) {
    const float* row = depth_m.row(v);
    for (int u = 0; u < depth_m.width(); ++u) {
      if (!(row[u] > 0)) continue;
      cloud.points.push_back(camera.Unproject(u, v, row[u]));
      cloud.pixels.push_back(v * depth_m.width() + u);
    }
  }
  return cloud;
}

VoxelCloud VoxelGridFilter(const PixelCloud& cloud, float voxel_size_m) {
  KINSIM_DEMAND(voxel_size_m > 0);
  VoxelCloud out;
  out.voxel_of_point.resize(cloud.points.size());
  std::unordered_map<uint64_t, int> index;
  index.reserve(cloud.points.size() / 4 + 16);
  std::vector<Eigen::Vector3d> sums;
  std::vector<int> counts;
  const float inv = 1.0f / voxel_size_m;
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    // 21 bits per axis around the origin: +-10 km at 1 cm.
    const auto key_of = [&](float x) { return static_cast<uint64_t>(static_cast<int64_t>(std::floor(x * inv)) + (1 << 20)) & 0x1fffff; };
    const uint64_t key = key_of(p.x()) | (key_of(p.y()) << 21) | (key_of(p.z()) << 42);
    auto [it, inserted] = index.try_emplace(key, static_cast<int>(sums.size()));
    if (inserted) {
      sums.emplace_back(Eigen::Vector3d::Zero());
      counts.push_back(0);
    }
    sums[it->second] += p.cast<double>();
    ++counts[it->second];
    out.voxel_of_point[i] = it->second;
  }
  out.centroids.resize(sums.size());
  for (size_t k = 0; k < sums.size(); ++k) out.centroids[k] = (sums[k] / counts[k]).cast<float>();
  return out;
}

}  // namespace kinsim::algorithms
