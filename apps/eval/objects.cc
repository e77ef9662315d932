#include "apps/eval/evaluators.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "algorithms/objects/objects.h"
#include "apps/eval/scoring.h"
#include "metrics/metrics.h"

namespace kinsim::harness {
namespace {

class ObjectsEvaluator final : public TaskEvaluator {
 public:
  explicit ObjectsEvaluator(std::unique_ptr<algorithms::ObjectSegmenter> algorithm) : algorithm_(std::move(algorithm)) {}

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    frame_ms_.push_back(TimeMs([&] { last_ = algorithm_->Segment(input); }));
    const ObjectTruth& gt = truth.objects();
    found_.assign(gt.id.size(), 0);
    for (size_t k = 0; k < last_.objects.size(); ++k)
      for (int idx : last_.objects[k].pixels) found_[idx] = static_cast<int>(k) + 1;
    const metrics::SegmentationResult s =
        metrics::ScoreSegmentation(gt.id, gt.count, found_, static_cast<int>(last_.objects.size()));
    iou_.push_back(s.mean_iou), pq_.push_back(s.pq), f_os_.push_back(s.f_os), f_us_.push_back(s.f_us);
    for (int k = 0; k < gt.count; ++k) iou_of_[truth.scenario().objects[gt.object_index[k]].name].push_back(s.iou_per_gt[k]);
    precision_.push_back(s.tp + s.fp > 0 ? double(s.tp) / (s.tp + s.fp) : 1.0);
    recall_.push_back(s.tp + s.fn > 0 ? double(s.tp) / (s.tp + s.fn) : 1.0);
    for (int k = 0; k < gt.count; ++k)
      if (s.iou_per_gt[k] > 0.5)
        centroid_.push_back((last_.objects[s.best_of_gt[k] - 1].centroid_m - gt.centroid_m[k]).norm());
  }

  void Draw(cv::Mat* canvas) const override {
    for (size_t k = 0; k < last_.objects.size(); ++k) PaintPixels(last_.objects[k].pixels, kPalette[k % 8], canvas);
  }
  bool DrawsOnDepth() const override { return true; }

  void Finish(reports::Result* r) const override {
    r->metrics["iou"] = Mean(iou_);
    r->metrics["pq"] = Mean(pq_);
    r->metrics["f_os"] = Mean(f_os_);
    r->metrics["f_us"] = Mean(f_us_);
    r->metrics["precision"] = Mean(precision_);
    r->metrics["recall"] = Mean(recall_);
    r->metrics["centroid_error_m"] = Mean(centroid_);
    r->per_frame["iou"] = iou_;
    for (const auto& [name, iou] : iou_of_) r->per_object[name]["iou"] = Mean(iou);
  }

 private:
  std::unique_ptr<algorithms::ObjectSegmenter> algorithm_;
  algorithms::ObjectsResult last_;
  std::vector<int> found_;
  std::vector<double> iou_, pq_, f_os_, f_us_, precision_, recall_, centroid_;
  std::map<std::string, std::vector<double>> iou_of_;  // per scenario object, over the frames it is seen
};

std::unique_ptr<TaskEvaluator> MakeObjects(const EvaluatorInputs& in) {
  return std::make_unique<ObjectsEvaluator>(in.registry.MakeAs<algorithms::ObjectSegmenter>(in.variant.name));
}

}  // namespace

TaskSpec ObjectsTask() {
  return {"objects", "stationary objects (seed 000): an instance id per depth pixel", false,
          [](const sim::Scenario& s) { return AnyObject(s, IsStationary); }, MakeObjects,
          {Iou("mean IoU of each true object with its best segment"), kPq,
           {"f_os", kLower, "", true, "over-segmentation F_os (Richtsfeld)"},
           {"f_us", kLower, "", true, "under-segmentation F_us (Richtsfeld)"},
           Precision("segments matching an object at IoU > 0.5 / segments"),
           Recall("objects matched at IoU > 0.5 / objects"),
           {"centroid_error_m", kLower, "m", true, "matched segment's centroid to the visible surface's"}}};
}

}  // namespace kinsim::harness
