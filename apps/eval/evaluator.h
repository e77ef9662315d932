#pragma once
/// The interface between the harness and a task's scoring: one evaluator per (scenario,
/// variant) feeds frames to the variant, times it and scores its results against the truth.

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "algorithms/frame.h"
#include "apps/truth/truth.h"
#include "reports/report.h"

namespace kinsim::harness {

class TaskEvaluator {
 public:
  virtual ~TaskEvaluator() = default;
  /// Runs the variant on the next frame (timed) and scores its result against `truth`.
  virtual void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) = 0;
  /// The same for a task that takes the rig (TaskSpec::takes_rig): every sensor's frame, the
  /// first one the one `truth` describes.
  virtual void FrameOfRig(const algorithms::RigFrame& rig, TruthFrame& truth) { Frame(rig.sensors.front(), truth); }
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
}  // namespace kinsim::harness
