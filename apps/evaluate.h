#pragma once
/// The harness's glue between a task interface and the metrics: ground truth of a frame, and
/// one evaluator per (scenario, variant) that feeds frames to the variant, times it and scores
/// its results. Only this layer reads both the simulator's truth and the algorithms' results.

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "algorithms/calib.h"
#include "algorithms/frame.h"
#include "algorithms/pose.h"
#include "algorithms/registry.h"
#include "algorithms/templates.h"
#include "apps/tasks.h"
#include "reports/report.h"
#include "sim/scenario.h"
#include "sim/simulator.h"

namespace kinsim::harness {

/// The calibration of an algorithm's input from `sensor`: both intrinsics and
/// rgb_from_depth; the images are left empty.
algorithms::RgbdFrame InputFrameOf(const sim::SensorSpec& sensor);

/// Seed 001's depth-bias calibration of a device (its params: intrinsics, noise, device seed):
/// fitted on its own captures of a flat wall at 0.8-4.0 m.
algorithms::DepthCalibration CalibrateDepth(const sim::SensorSpec& sensor);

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

/// The ground truth of one frame of a scenario's first sensor, each part derived on first use.
class TruthFrame {
 public:
  /// `seed` is the seed the frame was rendered with (evaluators draw their own randomness
  /// from it, so that every seed of a run tests something new).
  TruthFrame(const sim::Scenario& scenario,
             const sim::FrameTruth& truth,
             const sim::SensorFrame& frame,
             const algorithms::RgbdFrame& input,
             uint64_t seed = 0);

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
  const sim::SensorFrame& frame() const { return frame_; }
  const sim::FrameTruth& truth() const { return truth_; }
  uint64_t seed() const { return seed_; }
  const sim::Scenario& scenario() const { return scenario_; }

 private:
  const sim::Scenario& scenario_;
  const sim::FrameTruth& truth_;
  const sim::SensorFrame& frame_;
  const algorithms::RgbdFrame& input_;
  uint64_t seed_;
  PlaneTruth MakePlanes() const;
  ObjectTruth MakeObjects() const;
  std::vector<MovingTruth> MakeMoving() const;

  std::once_flag planes_once_, objects_once_, moving_once_;
  std::optional<PlaneTruth> planes_;
  std::optional<ObjectTruth> objects_;
  std::optional<std::vector<MovingTruth>> moving_;
  struct RandomViewsSlot {
    std::once_flag once;
    std::vector<PoseView> views;
  };
  std::mutex random_views_mutex_;  // of the map; each slot is made under its own flag
  std::map<int, RandomViewsSlot> random_views_;
};

class TaskEvaluator {
 public:
  virtual ~TaskEvaluator() = default;
  /// Runs the variant on the next frame (timed) and scores its result against `truth`.
  virtual void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) = 0;
  /// Draws the latest result over `canvas` (BGR 8-bit): the depth image's geometry when
  /// DrawsOnDepth(), the RGB image's otherwise.
  virtual void Draw(cv::Mat* canvas) const = 0;
  virtual bool DrawsOnDepth() const = 0;
  /// Metrics and per-frame series so far.
  virtual void Finish(reports::Result* result) const = 0;
  /// Writes what the variant produced beyond metrics (a scene description) into `dir`, in
  /// files named after `stem` (the variant's file-safe name).
  virtual void WriteOutputs(const std::filesystem::path& dir, const std::string& stem) const {}

  /// The variant's time per call (ms): per frame, or per object for start-up stages.
  const std::vector<double>& frame_ms() const { return frame_ms_; }

 protected:
  std::vector<double> frame_ms_;
};

/// Pose estimation as the harness poses it: an object's measured points (its ground-truth
/// segment), its measurement model, the true camera_from_object and one initial search region
/// per trial, centred at a random offset within 70 % of the region from the truth.
struct PoseProblem {
  int object_index = 0;
  std::vector<Eigen::Vector3f> points;
  algorithms::PoseModel model;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  std::vector<algorithms::PoseRegion> regions;
  std::vector<Eigen::Vector3d> model_points;  // object frame, for ADD and ADD-S
  double diameter_m = 0;
  /// The object alone at the scenario's random_poses, one initial state each.
  struct Trial {
    std::vector<Eigen::Vector3f> points;
    Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
    algorithms::PoseRegion region;
  };
  std::vector<Trial> random;
};

/// Random initial states per object: 1000 in the plane (seed 003's table), 200 in 6 DOF.
inline int PoseTrialsFor(int dof) { return dof == 6 ? 200 : 1000; }

/// The problems of a frame: each stationary template object with >= 30 measured points.
/// 2 and 3 DOF search the world floor plane (x, y, yaw); 6 DOF everything.
std::vector<PoseProblem> PoseProblems(const sim::Scenario& scenario, TruthFrame& truth, int dof, int trials);

/// Whether the scenario has ground truth for the task (and the frames it needs): its spec's
/// has_truth, within the scenario's `tasks:` list when it has one.
bool HasTruthFor(const std::string& task, const sim::Scenario& scenario);

/// An evaluator of the variant on the scenario; nullptr for a task the harness cannot score.
/// `templates` is the scenario's template database (register needs it).
std::unique_ptr<TaskEvaluator> MakeEvaluator(const algorithms::Registry& registry,
                                             const algorithms::VariantInfo& variant,
                                             const sim::Scenario& scenario,
                                             const algorithms::TemplateDatabase& templates);

}  // namespace kinsim::harness
