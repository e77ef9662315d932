#pragma once
/// Depth noise models, applied to the ideal render (truth and noise kept apart):
/// `model.Apply(ideal, params, rng, &depth)`. Models are registered by name.

#include <memory>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/rng.h"
#include "sim/kinect.h"
#include "sim/raycaster.h"

namespace kinsim::sim {

class NoiseModel {
 public:
  virtual ~NoiseModel() = default;
  /// The registered name (`ideal`, ...).
  virtual const char* name() const = 0;
  /// Writes the measured depth (m, 0 = no return) for the ideal render `ideal` of a sensor
  /// with `params`, drawing only from `rng`. `depth_m` is resized to the depth image.
  virtual void Apply(const DepthRender& ideal,
                     const KinectParams& params,
                     Rng& rng,
                     Image<float>* depth_m) const = 0;
};

/// The registered noise model names.
std::vector<std::string> NoiseModelNames();

/// The model registered under `name`. Throws InputError for an unknown name.
std::unique_ptr<NoiseModel> MakeNoiseModel(const std::string& name);

}  // namespace kinsim::sim
