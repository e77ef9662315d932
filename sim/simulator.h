#pragma once
/// The synthetic Kinect rig of a scenario, frame by frame: ideal depth by ray casting, the
/// sensor's noise model, colour by rasterizing, and the ground truth of every frame.

#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "sim/noise.h"
#include "sim/raycaster.h"
#include "sim/rgb_renderer.h"
#include "sim/scenario.h"

namespace kinsim::sim {

struct SimOptions {
  bool render_rgb = true;                     // rasterize the colour camera
  MotionMode motion = MotionMode::kInstances;  // how moving objects are updated in Embree
};

/// What one sensor gives in one frame, plus its ideal render.
struct SensorFrame {
  DepthRender ideal;      // noise-free depth, labels, normals (IR camera)
  NoisyDepth noisy;       // the noise model's depth (m, 0 = no return), IR camera, and its masks
  RgbRender rgb;          // colour, labels and z-buffer depth, RGB camera (when rendered)
  Image<Rgb8> rgb_ideal;  // the colour before the noise model's (when rendered)
  std::vector<int> visible_pixels;      // per object: valid ideal-depth pixels with its label
  std::vector<int> visible_pixels_rgb;  // per object: RGB pixels with its label
};

/// Ground truth of one frame.
struct FrameTruth {
  int index = 0;
  double time_s = 0;
  std::vector<Eigen::Isometry3d> world_from_object;  // objects[i]
  std::vector<Eigen::Isometry3d> world_from_depth;   // sensors[i], where each is at this frame
  /// objects[i]'s vertices and normals (object frame) when it is skinned; empty when rigid.
  std::vector<PosedMesh> posed;
};

class Simulator {
 public:
  /// Builds the ray-casting scene, the GL context and each sensor's noise model.
  Simulator(const Scenario& scenario, const SimOptions& options = {});
  ~Simulator();

  /// Renders frame `index` (time index / fps) for every sensor. The noise of sensor s draws
  /// from an RNG seeded by SubSeed(seed, sensor name, index): the same seed gives the same
  /// frame whatever the thread count.
  void Render(int index, uint64_t seed, FrameTruth* truth, std::vector<SensorFrame>* frames);

  const Scenario& scenario() const { return scenario_; }
  RayScene& ray_scene() { return *rays_; }

 private:
  const Scenario& scenario_;
  SimOptions options_;
  std::unique_ptr<RayScene> rays_;
  std::unique_ptr<RgbRenderer> rgb_;
  std::vector<std::unique_ptr<NoiseModel>> noise_;
  bool has_skins_ = false;
  std::vector<SensorSpec> posed_;  // the sensors at the frame being rendered (fixed size: the noise models point into it)
};

}  // namespace kinsim::sim
