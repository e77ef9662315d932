#include "sim/noise.h"

#include <functional>
#include <utility>

#include "core/check.h"

namespace kinsim::sim {
namespace {

/// `noise: ideal`: the exact ray-cast depth with range limits and projector shadow, as rendered.
class IdealNoise final : public NoiseModel {
 public:
  const char* name() const override { return "ideal"; }
  void Apply(const DepthRender& ideal, const KinectParams&, Rng&, Image<float>* depth_m) const override {
    *depth_m = ideal.depth_m;
  }
};

using Factory = std::function<std::unique_ptr<NoiseModel>()>;

const std::vector<std::pair<std::string, Factory>>& Registry() {
  static const std::vector<std::pair<std::string, Factory>> registry = {
      {"ideal", [] { return std::make_unique<IdealNoise>(); }},
  };
  return registry;
}

}  // namespace

std::vector<std::string> NoiseModelNames() {
  std::vector<std::string> names;
  for (const auto& entry : Registry()) names.push_back(entry.first);
  return names;
}

std::unique_ptr<NoiseModel> MakeNoiseModel(const std::string& name) {
  for (const auto& entry : Registry())
    if (entry.first == name) return entry.second();
  throw InputError("unknown noise model '" + name + "'");
}

}  // namespace kinsim::sim
