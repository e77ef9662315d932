#pragma once
/// The evaluator of a task that takes every frame of every sensor and is scored once against
/// the true surface the sensors saw (fusion, prescan): each frame is fed to the variant, sensor
/// by sensor (timed as one frame), and added to the truth. There is nothing to draw.

#include "apps/eval/evaluator.h"
#include "apps/eval/scoring.h"

namespace kinsim::harness {

class SurfaceSequenceEvaluator : public TaskEvaluator {
 public:
  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    algorithms::RigFrame rig;
    rig.sensors.push_back(input);
    FrameOfRig(rig, truth);
  }
  void FrameOfRig(const algorithms::RigFrame& rig, TruthFrame& truth) override {
    frame_ms_.push_back(TimeMs([&] {
      for (const algorithms::RgbdFrame& sensor : rig.sensors) Feed(sensor);
    }));
    truth_.Add(truth, rig);
  }
  void Draw(cv::Mat*) const override {}
  bool DrawsOnDepth() const override { return true; }

 protected:
  /// Hands one sensor's frame to the variant.
  virtual void Feed(const algorithms::RgbdFrame& frame) = 0;
  SurfaceTruth truth_;
};

}  // namespace kinsim::harness
