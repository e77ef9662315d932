#include "apps/eval/evaluators.h"

#include <cmath>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <memory>
#include <string>
#include <vector>

#include "algorithms/figureground/figureground.h"
#include "apps/eval/scoring.h"

namespace kinsim::harness {
namespace {

/// The template after the sequence against the waved-over object's true mask: every pixel of
/// the colour camera where an object of the `waved_over` identity shows in some frame (it
/// stands still; the arm hides parts of it now and then, never for good).
class FigureGroundEvaluator final : public TaskEvaluator {
 public:
  FigureGroundEvaluator(std::unique_ptr<algorithms::FigureGround> algorithm, const sim::Scenario& scenario)
      : algorithm_(std::move(algorithm)), scenario_(scenario) {
    for (size_t o = 0; o < scenario.objects.size(); ++o) target_.push_back(scenario.objects[o].identity == scenario.waved_over);
  }

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    frame_ms_.push_back(TimeMs([&] { algorithm_->Frame(input); }));
    const auto& label = truth.frame().rgb.label;
    if (truth_.empty()) truth_.assign(label.size(), 0), width_ = label.width(), height_ = label.height();
    for (size_t i = 0; i < label.size(); ++i)
      if (label.data()[i] > 0 && target_[label.data()[i] - 1]) truth_[i] = 1;
    if (truth.truth().index + 1 < scenario_.frames) return;  // scored once, on the last frame
    double ms = 0;
    algorithms::FigureGroundResult result;
    ms = TimeMs([&] { result = algorithm_->Result(); });
    frame_ms_.back() += ms;
    found_.assign(truth_.size(), 0);
    if (result.mask.size() == truth_.size())
      for (size_t i = 0; i < truth_.size(); ++i) found_[i] = result.mask.data()[i] != 0;
    seeds_ = result.seeds;
    const double tolerance = 0.008 * std::hypot(width_, height_);  // DAVIS's
    score_ = metrics::ScoreMask(truth_, found_, width_, height_, tolerance);
    scored_ = true;
  }

  void Draw(cv::Mat* canvas) const override {
    for (int v = 0; v < height_ && v < canvas->rows; ++v)
      for (int u = 0; u < width_ && u < canvas->cols; ++u)
        if (found_.size() == static_cast<size_t>(width_) * height_ && found_[static_cast<size_t>(v) * width_ + u]) {
          cv::Vec3b& px = canvas->at<cv::Vec3b>(v, u);
          px = cv::Vec3b(px[0] / 2 + 127, px[1] / 2, px[2] / 2 + 127);
        }
    for (const auto& s : seeds_) {
      const int u = static_cast<int>(std::lround(s.x())), v = static_cast<int>(std::lround(s.y()));
      if (u >= 0 && v >= 0 && u < canvas->cols && v < canvas->rows) canvas->at<cv::Vec3b>(v, u) = cv::Vec3b(0, 255, 255);
    }
  }
  bool DrawsOnDepth() const override { return false; }

  /// The template (white), the true mask's pixels it misses (red) and the seeds (yellow), as a
  /// PNG in the colour camera's pixels.
  void WriteOutputs(const std::filesystem::path& dir, const std::string& stem) const override {
    if (!scored_) return;
    cv::Mat img(height_, width_, CV_8UC3, cv::Scalar(0, 0, 0));
    for (int v = 0; v < height_; ++v)
      for (int u = 0; u < width_; ++u) {
        const size_t i = static_cast<size_t>(v) * width_ + u;
        if (found_[i]) img.at<cv::Vec3b>(v, u) = truth_[i] ? cv::Vec3b(255, 255, 255) : cv::Vec3b(255, 128, 0);
        else if (truth_[i]) img.at<cv::Vec3b>(v, u) = cv::Vec3b(0, 0, 200);
      }
    for (const auto& s : seeds_) {
      const int u = static_cast<int>(std::lround(s.x())), v = static_cast<int>(std::lround(s.y()));
      if (u >= 0 && v >= 0 && u < width_ && v < height_) img.at<cv::Vec3b>(v, u) = cv::Vec3b(0, 255, 255);
    }
    std::filesystem::create_directories(dir);
    cv::imwrite((dir / (stem + ".template.png")).string(), img);
  }

  void Finish(reports::Result* r) const override {
    r->metrics["iou"] = scored_ ? score_.iou : kNaN;
    r->metrics["boundary_f"] = scored_ ? score_.boundary_f : kNaN;
    r->metrics["area_error"] = scored_ ? score_.area_error : kNaN;
    r->metrics["abs_area_error"] = scored_ ? std::abs(score_.area_error) : kNaN;
    r->metrics["over_segmentation"] = scored_ ? score_.over : kNaN;
    r->metrics["under_segmentation"] = scored_ ? score_.under : kNaN;
  }

 private:
  std::unique_ptr<algorithms::FigureGround> algorithm_;
  const sim::Scenario& scenario_;
  std::vector<bool> target_;
  std::vector<uint8_t> truth_, found_;
  std::vector<Eigen::Vector2f> seeds_;
  int width_ = 0, height_ = 0;
  metrics::MaskResult score_;
  bool scored_ = false;
};

std::unique_ptr<TaskEvaluator> MakeFigureGround(const EvaluatorInputs& in) {
  return std::make_unique<FigureGroundEvaluator>(in.registry.MakeAs<algorithms::FigureGround>(in.variant.name), in.scenario);
}

}  // namespace

TaskSpec FigureGroundTask() {
  return {"figureground",
          "the object waved over (seed 002): the template after the sequence against its true mask",
          false,
          [](const sim::Scenario& s) { return !s.waved_over.empty() && s.frames >= 2; },
          MakeFigureGround,
          {Iou("IoU of the template with the waved-over object's mask"),
           {"boundary_f", kHigher, "", true, "DAVIS boundary F-measure, tolerance 0.8 % of the image diagonal"},
           {"area_error", kLower, "", false, "(template area - real area) / real area, signed"},
           {"abs_area_error", kLower, "", true, "|area_error|"},
           {"over_segmentation", kLower, "", true, "template area outside the object / real area"},
           {"under_segmentation", kLower, "", true, "object area the template misses / real area"}}};
}

}  // namespace kinsim::harness
