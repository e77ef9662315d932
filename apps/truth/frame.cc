#include "apps/truth/truth.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <tbb/task_arena.h>

#include "core/check.h"
#include "core/rng.h"

namespace kinsim::harness {

Eigen::Vector3f AccelerometerDown(const sim::SensorSpec& sensor, const Eigen::Isometry3d& world_from_depth,
                                  uint64_t frame_seed) {
  const Eigen::Vector3d down = world_from_depth.linear().transpose() * -Eigen::Vector3d::UnitZ();
  const sim::Accelerometer& a = sensor.accelerometer;
  if (a.exact()) return down.cast<float>();
  // Only +, *, / and sqrt, which every x86-64 CPU rounds alike (glibc's sin, cos and log do
  // not: their FMA and non-FMA versions differ in the last bit). A tilt by the small angle t
  // (rad) about a unit axis is down + t (axis x down), normalised: atan(t), within 2e-6 rad
  // of t at a degree.
  const auto uniform = [](uint64_t& state) {  // in [0, 1)
    state = Mix64(state + 0x9e3779b97f4a7c15ull);
    return static_cast<double>(state >> 11) * 0x1p-53;
  };
  uint64_t device = sensor.params.device_seed ^ 0xacce1e7ull;
  Eigen::Vector3d bias_axis;  // horizontal in the device: its x-z plane, fixed by its seed
  do bias_axis = Eigen::Vector3d(2 * uniform(device) - 1, 0, 2 * uniform(device) - 1);
  while (bias_axis.squaredNorm() > 1 || bias_axis.squaredNorm() < 1e-6);
  bias_axis.normalize();
  uint64_t frame = frame_seed;
  const auto normal = [&] {  // Irwin-Hall: the sum of 12 uniforms, less 6 (unit variance)
    double sum = -6;
    for (int i = 0; i < 12; ++i) sum += uniform(frame);
    return sum;
  };
  const double deg = M_PI / 180;
  const Eigen::Vector3d tilt = a.bias_deg * deg * bias_axis + a.noise_deg * deg * Eigen::Vector3d(normal(), 0, normal());
  return (down + tilt.cross(down)).normalized().cast<float>();
}

algorithms::RgbdFrame InputFrameOf(const sim::SensorSpec& sensor) {
  algorithms::RgbdFrame input;
  input.depth_camera = sensor.params.depth;
  input.rgb_camera = sensor.params.rgb;
  input.rgb_from_depth = sensor.params.WorldFromRgb(sensor.world_from_depth).inverse() * sensor.world_from_depth;
  input.down = AccelerometerDown(sensor, sensor.world_from_depth, Mix64(sensor.params.device_seed));
  input.world_from_depth = sensor.world_from_depth;
  return input;
}

algorithms::RigFrame RigOf(const sim::Scenario& scenario, size_t sensors) {
  algorithms::RigFrame rig;
  for (size_t k = 0; k < std::min(sensors, scenario.sensors.size()); ++k) rig.sensors.push_back(InputFrameOf(scenario.sensors[k]));
  return rig;
}

namespace {

/// The pose a sensor reports: `truth` turned by `e.rotation_deg` about a random axis and moved
/// by `e.translation_m` in a random direction (in the depth camera's frame).
Eigen::Isometry3d Reported(const Eigen::Isometry3d& truth, const sim::PoseError& e, uint64_t seed) {
  if (e.rotation_deg == 0 && e.translation_m == 0) return truth;
  Rng rng(seed);
  std::normal_distribution<double> n(0, 1);
  const auto direction = [&] {
    Eigen::Vector3d d(n(rng), n(rng), n(rng));
    return d.norm() > 1e-12 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::UnitX();
  };
  Eigen::Isometry3d error = Eigen::Isometry3d::Identity();
  error.linear() = Eigen::AngleAxisd(e.rotation_deg * M_PI / 180, direction()).toRotationMatrix();
  error.translation() = e.translation_m * direction();
  return truth * error;
}

}  // namespace

void TakeFrames(const sim::Scenario& scenario, const sim::FrameTruth& truth, uint64_t seed,
                const std::vector<algorithms::DepthCalibration>& calibrations, std::vector<sim::SensorFrame>* frames,
                algorithms::RigFrame* rig) {
  KINSIM_DEMAND(calibrations.size() == rig->sensors.size() && frames->size() >= rig->sensors.size() &&
                truth.world_from_depth.size() >= rig->sensors.size());
  for (size_t k = 0; k < rig->sensors.size(); ++k) {
    algorithms::RgbdFrame& in = rig->sensors[k];
    const sim::SensorSpec& sensor = scenario.sensors[k];
    in.index = truth.index;
    in.time_s = truth.time_s;
    const Eigen::Isometry3d& world_from_depth = truth.world_from_depth[k];
    in.down = AccelerometerDown(sensor, world_from_depth,
                                SubSeed(seed, "accelerometer", static_cast<uint64_t>(k) << 32 | static_cast<uint32_t>(truth.index)));
    in.world_from_depth = Reported(world_from_depth, sensor.pose_error,
                                   SubSeed(seed, "pose_error", static_cast<uint64_t>(k) << 32 | static_cast<uint32_t>(truth.index)));
    std::swap(in.depth_m, (*frames)[k].noisy.depth_m);
    calibrations[k].Apply(&in.depth_m);
    std::swap(in.rgb, (*frames)[k].rgb.rgb);
  }
}

TruthFrame::TruthFrame(const sim::Scenario& scenario, const sim::FrameTruth& truth, const sim::SensorFrame& frame,
                       const algorithms::RgbdFrame& input, uint64_t seed, const std::vector<sim::SensorFrame>* rig_frames)
    : scenario_(scenario), truth_(truth), frame_(frame), input_(input), seed_(seed), rig_frames_(rig_frames) {}

const sim::SensorFrame& TruthFrame::sensor_frame(size_t k) const {
  if (rig_frames_) {
    KINSIM_DEMAND(k < rig_frames_->size());
    return (*rig_frames_)[k];
  }
  KINSIM_DEMAND(k == 0);
  return frame_;
}

namespace {

/// Runs `make` once per `once`, whichever evaluator asks first; the others wait for it. The
/// work is isolated: a thread waiting inside it for its own parallel loops does not pick up
/// another evaluator, which could ask for the same truth and wait on itself.
template <class Make>
void Once(std::once_flag& once, const Make& make) {
  std::call_once(once, [&] { tbb::this_task_arena::isolate(make); });
}

}  // namespace

const PlaneTruth& TruthFrame::planes() {
  Once(planes_once_, [&] { planes_ = MakePlanes(); });
  return *planes_;
}

const ObjectTruth& TruthFrame::objects() {
  Once(objects_once_, [&] { objects_ = MakeObjects(); });
  return *objects_;
}

const std::vector<MovingTruth>& TruthFrame::moving() {
  Once(moving_once_, [&] { moving_ = MakeMoving(); });
  return *moving_;
}

template <class T>
typename TruthFrame::Slot<T>& TruthFrame::SlotOf(std::map<int, Slot<T>>& slots, int key) {
  const std::lock_guard<std::mutex> lock(slots_mutex_);
  return slots[key];  // std::map: the address stays
}

const std::vector<PoseView>& TruthFrame::RandomViews(int object_index) {
  Slot<std::vector<PoseView>>& slot = SlotOf(random_views_, object_index);
  Once(slot.once, [&] { slot.value = RandomPoseViews(scenario_, object_index, scenario_.random_poses, seed_); });
  return slot.value;
}

const CalibrationSession& TruthFrame::Calibration(int sensor) {
  Slot<CalibrationSession>& slot = SlotOf(calibrations_, sensor);
  Once(slot.once, [&] {
    const sim::SensorSpec& spec = scenario_.sensors.at(static_cast<size_t>(sensor));
    slot.value = {TrainingWalls(spec), HeldOutWalls(spec, seed_)};
  });
  return slot.value;
}

std::vector<Eigen::Vector3f> TruthFrame::MeasuredPoints(int object_index) const {
  std::vector<Eigen::Vector3f> points;
  const auto& label = frame_.ideal.label;
  for (int v = 0; v < label.height(); ++v)
    for (int u = 0; u < label.width(); ++u)
      if (label(u, v) == object_index + 1 && input_.depth_m(u, v) > 0)
        points.push_back(input_.depth_camera.Unproject(u, v, input_.depth_m(u, v)));
  return points;
}

}  // namespace kinsim::harness
