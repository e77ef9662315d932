#pragma once
/// Depth noise models, applied to the ideal render (truth and noise kept apart):
/// `model.Apply(ideal, rng, &noisy)`. Models are registered by name; each is made for one
/// sensor (its params, its device seed, the scene's IR reflectances).

#include <memory>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/rng.h"
#include "sim/kinect.h"
#include "sim/raycaster.h"

namespace kinsim::sim {

/// What a noise model makes of one ideal frame.
struct NoisyDepth {
  Image<float> depth_m;  // measured depth (m), 0 = no return; IR camera
  /// 1 where the pixel dropped out because of other Kinects' projectors (ground truth of
  /// multi-sensor interference); empty when the model has none.
  Image<uint8_t> interference_dropout;
  /// 16-bit IR image (speckle mode); empty otherwise.
  Image<uint16_t> ir;
};

/// What a model may know of the scene: the IR reflectance of each label (index = label).
struct NoiseContext {
  KinectParams params;
  std::vector<float> ir_reflectance;  // [0] unused (no surface)
  uint64_t device_seed = 1;           // seeds per-device fields (depth bias)
  const RayScene* scene = nullptr;    // for models that cast rays of their own (speckle)
  const SensorSpec* sensor = nullptr;
};

class NoiseModel {
 public:
  virtual ~NoiseModel() = default;
  /// The registered name (`ideal`, `statistical`, `speckle`).
  virtual const char* name() const = 0;
  /// Whether Apply reads DepthRender::ir_other (the simulator then fills it).
  virtual bool NeedsOtherProjectors() const { return false; }
  /// Writes the measured depth for the ideal render `ideal`, drawing only from `rng`.
  virtual void Apply(const DepthRender& ideal, Rng& rng, NoisyDepth* out) const = 0;
  /// Adds the colour camera's sensor noise to `rgb`; none by default.
  virtual void ApplyRgb(Rng& rng, Image<Rgb8>* rgb, double gain = 1.0) const {}
};

/// The registered noise model names.
std::vector<std::string> NoiseModelNames();

/// The model registered under `name` for one sensor. Throws InputError for an unknown name.
std::unique_ptr<NoiseModel> MakeNoiseModel(const std::string& name, const NoiseContext& context);

/// Nguyen et al.'s axial standard deviation sigma_z(z, theta) (m) with `params`' coefficients.
double AxialSigma(const KinectParams& params, double z_m, double theta_rad);

/// A device's systematic depth error (KinectParams, `bias`): the smooth field
/// beta(u, v, z) = a z^2 + b z + c, deterministic in `device_seed` and scaled so that the RMS of
/// beta(u, v, 4 m) / 4 m over the image is params.bias_scale; and Herrera et al.'s disparity
/// distortion, the pattern `distortion` (px of disparity at 2 m; empty when off) that grows
/// as exp(kappa (d - d_ref)) with the disparity d in px (kappa = 8 alpha1, d_ref = d at 2 m).
struct DepthBias {
  Image<float> a, b, c;
  Image<float> distortion;  // empty without the distortion
  float kappa = 0, d_ref_px = 0;
  static DepthBias Make(const KinectParams& params, uint64_t device_seed);
  /// Make's field, made once per device (seed, image size, scales) in the process and shared:
  /// a device's calibration session builds a simulator per wall.
  static std::shared_ptr<const DepthBias> Shared(const KinectParams& params, uint64_t device_seed);
  float At(int u, int v, float z) const { return (a(u, v) * z + b(u, v)) * z + c(u, v); }
  /// The measured disparity (px) of true disparity `d` (px) with the distortion at (u, v).
  float Distort(int u, int v, float d) const;
};

namespace internal {
/// Counter-based random numbers: the same (key, stream, index) always gives the same draw,
/// whichever thread asks, so per-pixel noise is independent of the thread count.
inline float Uniform(uint64_t key, uint64_t stream, uint64_t index) {
  // SplitMix64: one finalizer over a Weyl sequence, offset per stream.
  const uint64_t h = Mix64((key ^ (stream * 0xd1b54a32d192ed03ULL)) + index * 0x9e3779b97f4a7c15ULL);
  // The top 24 bits through int32 (exact): AVX2 has no vector conversion from 64-bit integers.
  return (static_cast<float>(static_cast<int32_t>(h >> 40)) + 0.5f) * (1.0f / 16777216.0f);  // (0, 1)
}
/// A standard normal draw by Box-Muller from two counter-based uniforms.
float Normal(uint64_t key, uint64_t stream, uint64_t index);
}  // namespace internal

}  // namespace kinsim::sim
