#include "apps/truth/truth.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/rng.h"
#include "sim/simulator.h"

#include "apps/eval/scoring.h"

namespace kinsim::harness {

std::vector<PoseView> RandomPoseViews(const sim::Scenario& scenario, int o, int count, uint64_t seed) {
  sim::Scenario alone = scenario;
  alone.name = scenario.name + "_" + scenario.objects[o].name + "_poses";
  alone.objects.clear();
  for (const auto& object : scenario.objects)
    if (object.object_class == sim::ObjectClass::kBackground) alone.objects.push_back(object);
  alone.objects.push_back(scenario.objects[o]);
  const int index = static_cast<int>(alone.objects.size()) - 1;
  sim::ObjectSpec& object = alone.objects.back();
  object.object_class = sim::ObjectClass::kDynamic;  // it moves between the "sessions"
  object.motion = sim::Motion{};
  object.motion.kind = sim::Motion::Kind::kKeyframes;
  alone.fps = 1;
  alone.frames = count;
  alone.sensors.resize(1);
  alone.sensors[0].motion = sim::Motion{};  // a moving sensor's views are from its `pose`
  Rng rng(SubSeed(seed, "random_poses", static_cast<uint64_t>(o)));
  std::uniform_real_distribution<double> yaw(0, 2 * M_PI), shift(-0.4, 0.4);
  const Eigen::Isometry3d& rest = scenario.objects[o].pose;
  for (int i = 0; i < count; ++i) {
    sim::Keyframe k;
    k.t = i;
    k.position = rest.translation() + Eigen::Vector3d(shift(rng), shift(rng), 0);
    k.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                    rest.linear());
    object.motion.keyframes.push_back(k);
  }
  sim::SimOptions options;
  options.render_rgb = false;
  sim::Simulator simulator(alone, options);
  const Eigen::Isometry3d camera_from_world = alone.sensors[0].world_from_depth.inverse();
  std::vector<PoseView> views;
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> frames;
  algorithms::RgbdFrame input = InputFrameOf(alone.sensors[0]);
  const algorithms::DepthCalibration calibration =
      CalibrateDepth(alone.sensors[0], scenario.depth_calibration);
  for (int i = 0; i < count; ++i) {
    simulator.Render(i, seed, &truth, &frames);
    std::swap(input.depth_m, frames[0].noisy.depth_m);
    calibration.Apply(&input.depth_m);
    PoseView view;
    view.points = TruthFrame(alone, truth, frames[0], input).MeasuredPoints(index);
    view.camera_from_object = camera_from_world * truth.world_from_object[index];
    if (view.points.size() >= 50) views.push_back(std::move(view));
  }
  return views;
}

}  // namespace kinsim::harness
