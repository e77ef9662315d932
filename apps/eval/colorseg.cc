#include "apps/eval/evaluators.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "algorithms/colorseg/colorseg.h"
#include "apps/eval/scoring.h"
#include "core/stats.h"
#include "metrics/metrics.h"

namespace kinsim::harness {
namespace {

/// Colour segmentation of each template object in the first frame, scored as point IoU
/// against its ground-truth depth pixels. The reference colour is the median colour of the
/// object in the RGB image, as a user clicking on it would sample.
class ColorSegEvaluator final : public TaskEvaluator {
 public:
  ColorSegEvaluator(std::unique_ptr<algorithms::ColorSegmenter> algorithm, const sim::Scenario& scenario)
      : algorithm_(std::move(algorithm)), scenario_(scenario) {}

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    if (frames_++ > 0) return;
    const auto& ideal = truth.frame().ideal;
    const auto& rgb_label = truth.frame().rgb.label;
    last_.clear();
    for (size_t o = 0; o < scenario_.objects.size(); ++o) {
      const auto& object = scenario_.objects[o];
      if (object.object_class != sim::ObjectClass::kStationary || !object.is_template) continue;
      std::vector<uint8_t> r, g, b;
      for (size_t i = 0; i < rgb_label.size(); ++i)
        if (rgb_label.data()[i] == o + 1)
          r.push_back(input.rgb.data()[i].r), g.push_back(input.rgb.data()[i].g), b.push_back(input.rgb.data()[i].b);
      if (r.size() < 30) continue;
      const Rgb8 reference{MedianInPlace(r), MedianInPlace(g), MedianInPlace(b)};
      algorithms::ColorSegResult found;
      frame_ms_.push_back(TimeMs([&] { found = algorithm_->Segment(input, reference); }));
      std::vector<int> gt(ideal.label.size(), 0), mine(ideal.label.size(), 0);
      for (size_t i = 0; i < gt.size(); ++i) gt[i] = ideal.label.data()[i] == o + 1 && input.depth_m.data()[i] > 0;
      for (int idx : found.pixels) mine[idx] = 1;
      const metrics::SegmentationResult s = metrics::ScoreSegmentation(gt, 1, mine, found.pixels.empty() ? 0 : 1);
      long inter = 0, n_gt = 0;
      for (size_t i = 0; i < gt.size(); ++i) inter += gt[i] && mine[i], n_gt += gt[i];
      iou_.push_back(s.mean_iou);
      precision_.push_back(found.pixels.empty() ? 0.0 : double(inter) / found.pixels.size());
      recall_.push_back(n_gt ? double(inter) / n_gt : kNaN);
      last_.push_back(std::move(found.pixels));
    }
  }

  void Draw(cv::Mat* canvas) const override {
    for (size_t k = 0; k < last_.size(); ++k) PaintPixels(last_[k], kPalette[(k + 2) % 8], canvas);
  }
  bool DrawsOnDepth() const override { return true; }

  void Finish(reports::Result* r) const override {
    r->metrics["iou"] = Mean(iou_);
    r->metrics["precision"] = Mean(precision_);
    r->metrics["recall"] = Mean(recall_);
  }

 private:
  std::unique_ptr<algorithms::ColorSegmenter> algorithm_;
  const sim::Scenario& scenario_;
  int frames_ = 0;
  std::vector<double> iou_, precision_, recall_;
  std::vector<std::vector<int>> last_;
};

std::unique_ptr<TaskEvaluator> MakeColorSeg(const EvaluatorInputs& in) {
  return std::make_unique<ColorSegEvaluator>(in.registry.MakeAs<algorithms::ColorSegmenter>(in.variant.name),
                                             in.scenario);
}

}  // namespace

TaskSpec ColorSegTask() {
  return {"colorseg", "colour segmentation (seed 003): the object's pixels in the RGB image", false,
          [](const sim::Scenario& s) { return AnyObject(s, IsStationaryTemplate); }, MakeColorSeg,
          {Iou("IoU of the segment with the object's true pixels"), Precision("true pixels / segment pixels"),
           Recall("segment pixels / true pixels")}};
}

}  // namespace kinsim::harness
