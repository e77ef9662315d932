#pragma once
/// Ground truth derived from the simulator, one file per kind: background planes
/// (planes.cc), stationary objects (objects.cc), moving objects (moving.cc), an object alone at
/// random poses (random_views.cc), object symmetries (symmetry.h), and a device's own depth
/// calibration captures (calibration.cc). What counts as a true plane or object is scoring
/// policy: apps/eval/scoring.h.

#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

#include "algorithms/calib/calib.h"
#include "algorithms/frame.h"
#include "metrics/metrics.h"
#include "sim/scenario.h"
#include "sim/simulator.h"

namespace kinsim::harness {

/// What `sensor`'s accelerometer reads of gravity at `world_from_depth`, in its depth camera's
/// frame (sim::Accelerometer): the true down tilted by the device's fixed bias and by the
/// frame's noise, drawn from `frame_seed`. Exact when the sensor's accelerometer is.
Eigen::Vector3f AccelerometerDown(const sim::SensorSpec& sensor, const Eigen::Isometry3d& world_from_depth,
                                  uint64_t frame_seed);

/// The calibration of an algorithm's input from `sensor`: both intrinsics and
/// rgb_from_depth, and its accelerometer's reading at its static pose; the images are left
/// empty.
algorithms::RgbdFrame InputFrameOf(const sim::SensorSpec& sensor);
/// The rig of a scenario's first `sensors` sensors (all of them by default), calibrated, its
/// images empty.
algorithms::RigFrame RigOf(const sim::Scenario& scenario, size_t sensors = SIZE_MAX);
/// Hands the rendered frames of a rig's sensors on to it, as calibrated devices would: each
/// sensor's noisy depth, corrected by its calibration, and its colour, with where the sensor is
/// (`truth`'s pose, off by the sensor's pose_error drawn from `seed`) and its accelerometer
/// (exact). The buffers are swapped (`frames` gets the rig's old ones back).
void TakeFrames(const sim::Scenario& scenario, const sim::FrameTruth& truth, uint64_t seed,
                const std::vector<algorithms::DepthCalibration>& calibrations, std::vector<sim::SensorFrame>* frames,
                algorithms::RigFrame* rig);

/// A device's captures of flat walls: its measured depth and the true depth, frame by frame.
struct CalibrationCaptures {
  std::vector<Image<float>> measured, truth;
  int frames_per_target = 1;  // consecutive captures of one target (the same wall)
  std::vector<algorithms::DepthCapture> Captures() const;
};
/// Seed 001's calibration captures of a device (its params: intrinsics, noise, device seed):
/// a flat wall square to it at 0.8, 1.2, ..., 4.0 m, two frames at each, drawn from the
/// device's own seed (a device is calibrated once, whatever the run's seed).
CalibrationCaptures TrainingWalls(const sim::SensorSpec& sensor);
/// Walls the calibration never saw, to score it on: at 1.0, 1.4, ..., 3.8 m on the optical
/// axis, turned by 15 degrees about the vertical, alternately left and right, kHeldOutFrames
/// frames each (so that a score can average the random noise out of the bias), drawn from
/// `seed`.
inline constexpr int kHeldOutFrames = 4;
CalibrationCaptures HeldOutWalls(const sim::SensorSpec& sensor, uint64_t seed);
/// What a device's calibration is fitted on and what it is scored on.
struct CalibrationSession {
  CalibrationCaptures training, held_out;
};
/// The device's correction by `calib.<method>` fitted on its TrainingWalls; the identity for an
/// empty method (a scenario's depth_calibration).
algorithms::DepthCalibration CalibrateDepth(const sim::SensorSpec& sensor, const std::string& method);

/// The true surface the sensors saw (seed 001's reconstruction scores), gathered frame by
/// frame: each sensor's ideal depth pixels as world points at its true pose, with their normals
/// and noise-free colour (where the RGB camera sees the same point, within 1 cm), thinned to
/// the first sample per cell of `spacing` (pixel order, sensor order, frame order). Shadowed
/// pixels return no ideal depth, so the truth holds only what a sensor could measure. A sensor
/// adds its view when it or some object moved since it last did (a static rig: once).
class SurfaceTruth {
 public:
  explicit SurfaceTruth(float spacing = 0.005f);
  /// The view of every sensor of `rig` in this frame (each sensor's colour camera as `rig`
  /// calibrates it).
  void Add(const class TruthFrame& frame, const algorithms::RigFrame& rig);
  const metrics::SurfaceSamples& samples() const { return samples_; }
  /// Per sample: its colour in [0, 1], or -1 in each channel where no colour camera saw it.
  const std::vector<Eigen::Vector3f>& colors() const { return colors_; }
  /// Per sample: the object it lies on (objects[i] is i + 1).
  const std::vector<uint16_t>& labels() const { return labels_; }

 private:
  metrics::SurfaceSamples samples_;
  std::vector<Eigen::Vector3f> colors_;
  std::vector<uint16_t> labels_;
  std::unordered_map<uint64_t, uint32_t> cells_;
  std::vector<Eigen::Isometry3d> last_pose_;            // per sensor, when it last added its view
  std::vector<Eigen::Isometry3d> last_objects_;         // the objects' poses then
  std::vector<int> added_;                              // per sensor: views added
};

/// Background planes visible in a frame: a region id per depth pixel (0 = none) and each
/// region's plane (n, d) in the depth camera frame, d > 0.
struct PlaneTruth {
  std::vector<int> region;
  std::vector<std::pair<int, Eigen::Vector4d>> planes;
};

/// Objects (not background) visible in a frame: id 1..count per depth pixel (0 = none).
struct ObjectTruth {
  std::vector<int> id;
  int count = 0;
  std::vector<int> object_index;               // scenario object of id k + 1
  std::vector<Eigen::Vector3d> centroid_m;     // visible-surface centroid, depth camera frame
};

/// A dynamic object (class dynamic or human) as seen by both cameras in one frame.
struct MovingTruth {
  int object_index = 0;
  algorithms::PixelBox box;   // RGB camera; empty when not visible
  int rgb_pixels = 0;
  int depth_pixels = 0;       // ideal depth pixels with its label
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();  // visible-surface centroid, depth camera
};

/// An object's measured points and its true pose (depth camera frame).
struct PoseView {
  std::vector<Eigen::Vector3f> points;
  Eigen::Isometry3d camera_from_object = Eigen::Isometry3d::Identity();
};

/// Object `o` of the scenario, alone with the background, moved to `count` random poses: its
/// resting tilt and height kept, a uniform yaw and a floor position within 0.4 m of its own,
/// each seen by the first sensor with its noise (and its depth calibration, if any). Poses
/// where fewer than 50 points are measured are left out.
std::vector<PoseView> RandomPoseViews(const sim::Scenario& scenario, int o, int count, uint64_t seed);

/// A skinned body's topology: its mesh parts' vertices in one list (part after part), each
/// vertex's connected component (the procedural human's capsules are closed components that
/// overlap at the joints), each component's triangles, and the surface vertices: those outside
/// every other component of the body at t = 0 (a capsule's end inside its neighbour is no
/// surface anyone can see or fuse).
struct BodyTopology {
  std::vector<int> component;                              // per vertex
  std::vector<std::vector<Eigen::Vector3i>> triangles;     // per component
  std::vector<int> surface;                                // vertices on the body's surface, ascending
};

/// The topology of a skinned object's mesh (its posed vertices at t = 0 decide the surface).
BodyTopology TopologyOf(const sim::Mesh& mesh);
/// A rigid object's mesh as one solid: every triangle in one component, every vertex surface.
/// Its faces need not share vertices (a box's faces each carry their own normal), and its
/// closed parts may touch (a chair's legs under its seat): a ray's crossings of them all still
/// tell inside from out.
BodyTopology SolidTopology(const sim::Mesh& mesh);

/// How deep `p` lies inside the closed triangle set `triangles` over `vertices` (0 outside):
/// inside when a ray from p crosses it an odd number of times, the depth the distance to its
/// nearest triangle (m).
double DepthInside(const Eigen::Vector3f& p, const std::vector<Eigen::Vector3f>& vertices,
                   const std::vector<Eigen::Vector3i>& triangles);

/// Skinned object o's vertices at a frame (every mesh part's, in order), world frame.
void PosedVertices(const sim::FrameTruth& truth, int o, std::vector<Eigen::Vector3f>* points, std::vector<Eigen::Vector3f>* normals);

/// The ground truth of one frame of a scenario's first sensor, each part derived on first use.
class TruthFrame {
 public:
  /// `seed` is the seed the frame was rendered with (evaluators draw their own randomness
  /// from it, so that every seed of a run tests something new).
  /// `rig_frames`, when given, are every sensor's rendered frames (the first is `frame`).
  TruthFrame(const sim::Scenario& scenario,
             const sim::FrameTruth& truth,
             const sim::SensorFrame& frame,
             const algorithms::RgbdFrame& input,
             uint64_t seed = 0,
             const std::vector<sim::SensorFrame>* rig_frames = nullptr);

  /// The truths below are derived when an evaluator first asks, once per frame; evaluators
  /// of one frame may ask from several threads.
  const PlaneTruth& planes();
  const ObjectTruth& objects();
  const std::vector<MovingTruth>& moving();
  /// The measured depth points (depth camera) on an object's ground-truth pixels: its segment
  /// as a perfect segmentation stage would give it to registration or pose estimation.
  std::vector<Eigen::Vector3f> MeasuredPoints(int object_index) const;
  /// RandomPoseViews of an object at the scenario's random_poses, on this frame's seed: made
  /// once, shared by every evaluator of the frame.
  const std::vector<PoseView>& RandomViews(int object_index);
  /// Sensor `sensor`'s calibration session: its TrainingWalls and HeldOutWalls on this frame's
  /// seed, made once, shared by every evaluator of the frame.
  const CalibrationSession& Calibration(int sensor);
  const sim::SensorFrame& frame() const { return frame_; }
  /// Sensor k's rendered frame (its ideal depth and colour; the noisy images are the
  /// algorithms'): std::logic_error beyond the first without the rig's frames.
  const sim::SensorFrame& sensor_frame(size_t k) const;
  const sim::FrameTruth& truth() const { return truth_; }
  uint64_t seed() const { return seed_; }
  const sim::Scenario& scenario() const { return scenario_; }

 private:
  const sim::Scenario& scenario_;
  const sim::FrameTruth& truth_;
  const sim::SensorFrame& frame_;
  const algorithms::RgbdFrame& input_;
  uint64_t seed_;
  const std::vector<sim::SensorFrame>* rig_frames_;
  PlaneTruth MakePlanes() const;
  ObjectTruth MakeObjects() const;
  std::vector<MovingTruth> MakeMoving() const;

  std::once_flag planes_once_, objects_once_, moving_once_;
  std::optional<PlaneTruth> planes_;
  std::optional<ObjectTruth> objects_;
  std::optional<std::vector<MovingTruth>> moving_;
  // Truths made once per key (an object, a sensor), each under its own flag.
  template <class T>
  struct Slot {
    std::once_flag once;
    T value;
  };
  template <class T>
  Slot<T>& SlotOf(std::map<int, Slot<T>>& slots, int key);
  std::mutex slots_mutex_;  // of the maps
  std::map<int, Slot<std::vector<PoseView>>> random_views_;
  std::map<int, Slot<CalibrationSession>> calibrations_;
};
}  // namespace kinsim::harness
