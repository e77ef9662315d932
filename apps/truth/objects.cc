#include "apps/truth/truth.h"

#include <algorithm>
#include <cmath>

#include "apps/eval/scoring.h"

namespace kinsim::harness {

ObjectTruth TruthFrame::MakeObjects() const {
  ObjectTruth t;
  const auto& ideal = frame_.ideal;
  const int w = ideal.depth_m.width(), h = ideal.depth_m.height();
  std::vector<int> counts(scenario_.objects.size() + 1, 0);
  for (size_t i = 0; i < ideal.label.size(); ++i) {
    const int label = ideal.label.data()[i];
    if (label && ideal.depth_m.data()[i] > 0 && input_.depth_m.data()[i] > 0 &&
        scenario_.objects[label - 1].object_class != sim::ObjectClass::kBackground)
      ++counts[label];
  }
  std::vector<int> id_of_label(counts.size(), 0);
  for (size_t l = 1; l < counts.size(); ++l)
    if (counts[l] >= kMinObjectPx) {
      id_of_label[l] = ++t.count;
      t.object_index.push_back(static_cast<int>(l) - 1);
    }
  t.id.assign(static_cast<size_t>(w) * h, 0);
  std::vector<Eigen::Vector3d> sums(t.count, Eigen::Vector3d::Zero());
  std::vector<int> n(t.count, 0);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const int label = ideal.label(u, v);
      const int id = label ? id_of_label[label] : 0;
      if (!id || !(ideal.depth_m(u, v) > 0) || !(input_.depth_m(u, v) > 0)) continue;
      t.id[static_cast<size_t>(v) * w + u] = id;
      sums[id - 1] += input_.depth_camera.Unproject(u, v, ideal.depth_m(u, v)).cast<double>();
      ++n[id - 1];
    }
  for (int k = 0; k < t.count; ++k) t.centroid_m.push_back(sums[k] / std::max(1, n[k]));
  return t;
}

}  // namespace kinsim::harness
