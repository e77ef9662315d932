#include "apps/eval/evaluators.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "algorithms/dynamic/dynamic.h"
#include "apps/eval/scoring.h"
#include "metrics/metrics.h"

namespace kinsim::harness {
namespace {

class DynamicEvaluator final : public TaskEvaluator {
 public:
  explicit DynamicEvaluator(std::unique_ptr<algorithms::DynamicDetector> algorithm)
      : algorithm_(std::move(algorithm)) {}

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    frame_ms_.push_back(TimeMs([&] { last_ = algorithm_->Detect(input); }));
    if (frames_++ == 0) return;  // a detector of change needs a previous frame
    std::vector<metrics::Box> gt, found;
    for (const auto& m : truth.moving())
      if (m.rgb_pixels >= kMinBoxPx) gt.push_back(ToBox(m.box));
    for (const auto& b : last_.boxes) found.push_back(ToBox(b));
    const metrics::DetectionResult d = metrics::MatchDetections(gt, found, 0.5);
    tp_ += d.tp, fp_ += d.fp, fn_ += d.fn;
    if (d.tp > 0) iou_sum_ += d.mean_iou * d.tp;
    // Best IoU of each GT box, matched or not, for the per-frame series.
    double best = gt.empty() ? kNaN : 0.0;
    for (const auto& g : gt)
      for (const auto& f : found) best = std::max(best, metrics::BoxIou(g, f));
    iou_per_frame_.push_back(best);
  }

  void Draw(cv::Mat* canvas) const override {
    for (const auto& b : last_.boxes) cv::rectangle(*canvas, cv::Rect(b.x, b.y, b.width, b.height), {0, 255, 0}, 2);
  }
  bool DrawsOnDepth() const override { return false; }

  void Finish(reports::Result* r) const override {
    r->metrics["iou"] = tp_ > 0 ? iou_sum_ / tp_ : kNaN;
    r->metrics["precision"] = tp_ + fp_ > 0 ? double(tp_) / (tp_ + fp_) : 1.0;
    r->metrics["recall"] = tp_ + fn_ > 0 ? double(tp_) / (tp_ + fn_) : 1.0;
    r->per_frame["iou"] = iou_per_frame_;
  }

 private:
  std::unique_ptr<algorithms::DynamicDetector> algorithm_;
  algorithms::DynamicResult last_;
  int frames_ = 0, tp_ = 0, fp_ = 0, fn_ = 0;
  double iou_sum_ = 0;
  std::vector<double> iou_per_frame_;
};

std::unique_ptr<TaskEvaluator> MakeDynamic(const EvaluatorInputs& in) {
  return std::make_unique<DynamicEvaluator>(in.registry.MakeAs<algorithms::DynamicDetector>(in.variant.name));
}

}  // namespace

TaskSpec DynamicTask() {
  return {"dynamic", "moving objects (seed 000): boxes in the RGB image", false, MovingObjectTruth, MakeDynamic,
          {Iou("mean IoU of matched boxes"), Precision("boxes matched at IoU 0.5 / boxes"),
           Recall("moving objects matched at IoU 0.5 / visible moving objects")}};
}

}  // namespace kinsim::harness
