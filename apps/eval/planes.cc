#include "apps/eval/evaluators.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "algorithms/planes/planes.h"
#include "apps/eval/scoring.h"
#include "metrics/metrics.h"

namespace kinsim::harness {
namespace {

class PlanesEvaluator final : public TaskEvaluator {
 public:
  explicit PlanesEvaluator(std::unique_ptr<algorithms::PlaneSegmenter> algorithm) : algorithm_(std::move(algorithm)) {}

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    frame_ms_.push_back(TimeMs([&] { last_ = algorithm_->Segment(input); }));
    const PlaneTruth& gt = truth.planes();
    found_.assign(gt.region.size(), 0);
    for (size_t k = 0; k < last_.planes.size(); ++k)
      for (int idx : last_.planes[k].pixels) found_[idx] = static_cast<int>(k) + 1;
    const metrics::HooverResult h = metrics::Hoover(gt.region, found_, 0.8);
    correct_.push_back(h.correct), over_.push_back(h.over), under_.push_back(h.under);
    missed_.push_back(h.missed), noise_.push_back(h.noise);
    std::vector<double> angles;
    for (const auto& [m, n] : h.correct_pairs) {
      const auto it = std::find_if(gt.planes.begin(), gt.planes.end(), [m = m](const auto& p) { return p.first == m; });
      KINSIM_DEMAND(it != gt.planes.end());
      const Eigen::Vector4d& found = last_.planes[n - 1].coefficients;
      angles.push_back(metrics::NormalAngleDeg(it->second.head<3>(), found.head<3>()));
      angle_all_.push_back(angles.back());
      offset_all_.push_back(metrics::PlaneOffsetError(it->second, found));
    }
    angle_per_frame_.push_back(Mean(angles));
  }

  void Draw(cv::Mat* canvas) const override {
    for (size_t k = 0; k < last_.planes.size(); ++k) PaintPixels(last_.planes[k].pixels, kPalette[k % 8], canvas);
  }
  bool DrawsOnDepth() const override { return true; }

  void Finish(reports::Result* r) const override {
    r->metrics["hoover_correct"] = Mean(correct_);
    r->metrics["hoover_over"] = Mean(over_);
    r->metrics["hoover_under"] = Mean(under_);
    r->metrics["hoover_missed"] = Mean(missed_);
    r->metrics["hoover_noise"] = Mean(noise_);
    r->metrics["normal_error_deg"] = Mean(angle_all_);
    r->metrics["offset_error_m"] = Mean(offset_all_);
    r->per_frame["hoover_correct"] = correct_;
    r->per_frame["normal_error_deg"] = angle_per_frame_;
  }

 private:
  std::unique_ptr<algorithms::PlaneSegmenter> algorithm_;
  algorithms::PlanesResult last_;
  std::vector<int> found_;
  std::vector<double> correct_, over_, under_, missed_, noise_, angle_all_, offset_all_, angle_per_frame_;
};

std::unique_ptr<TaskEvaluator> MakePlanes(const EvaluatorInputs& in) {
  return std::make_unique<PlanesEvaluator>(in.registry.MakeAs<algorithms::PlaneSegmenter>(in.variant.name));
}

}  // namespace

TaskSpec PlanesTask() {
  return {"planes", "background planes (seed 000): a region per depth pixel, a plane per region", false,
          [](const sim::Scenario& s) { return AnyObject(s, IsPlanar); }, MakePlanes,
          {{"hoover_correct", kHigher, "", true, "Hoover correct detections at T = 0.8 (count)"},
           {"hoover_over", kLower, "", true, "Hoover over-segmentations"},
           {"hoover_under", kLower, "", true, "Hoover under-segmentations"},
           {"hoover_missed", kLower, "", true, "Hoover missed regions"},
           {"hoover_noise", kLower, "", true, "Hoover noise regions"},
           {"normal_error_deg", kLower, "deg", true, "normal angle error of correct planes"},
           {"offset_error_m", kLower, "m", true, "plane offset error of correct planes"}}};
}

}  // namespace kinsim::harness
