#include "apps/truth/truth.h"

#include <algorithm>
#include <cmath>

#include "apps/eval/scoring.h"

namespace kinsim::harness {

std::vector<MovingTruth> TruthFrame::MakeMoving() const {
  std::vector<MovingTruth> out;
  std::vector<int> slot(scenario_.objects.size() + 1, -1);
  for (size_t i = 0; i < scenario_.objects.size(); ++i)
    if (IsMoving(scenario_.objects[i])) {
      slot[i + 1] = static_cast<int>(out.size());
      out.emplace_back();
      out.back().object_index = static_cast<int>(i);
    }
  // RGB boxes.
  const auto& rgb_label = frame_.rgb.label;
  std::vector<int> x0(out.size(), 1 << 30), y0(out.size(), 1 << 30), x1(out.size(), -1), y1(out.size(), -1);
  for (int v = 0; v < rgb_label.height(); ++v)
    for (int u = 0; u < rgb_label.width(); ++u) {
      const int s = slot[rgb_label(u, v)];
      if (s < 0) continue;
      ++out[s].rgb_pixels;
      x0[s] = std::min(x0[s], u), y0[s] = std::min(y0[s], v), x1[s] = std::max(x1[s], u), y1[s] = std::max(y1[s], v);
    }
  for (size_t s = 0; s < out.size(); ++s)
    if (out[s].rgb_pixels > 0) out[s].box = {x0[s], y0[s], x1[s] - x0[s] + 1, y1[s] - y0[s] + 1};
  // Depth-camera visible-surface centroids.
  const auto& ideal = frame_.ideal;
  for (int v = 0; v < ideal.label.height(); ++v)
    for (int u = 0; u < ideal.label.width(); ++u) {
      const int s = slot[ideal.label(u, v)];
      if (s < 0 || !(ideal.depth_m(u, v) > 0)) continue;
      ++out[s].depth_pixels;
      out[s].centroid_m += input_.depth_camera.Unproject(u, v, ideal.depth_m(u, v)).cast<double>();
    }
  for (auto& m : out)
    if (m.depth_pixels > 0) m.centroid_m /= m.depth_pixels;
  return out;
}

}  // namespace kinsim::harness
