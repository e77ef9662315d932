// Dynamic-object detection by frame differencing or background subtraction on OpenCV (seed 000, Sec. V).
#include "algorithms/dynamic/dynamic.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include "algorithms/opencv_cpu.h"

namespace kinsim::algorithms {

std::vector<ParamField> DynamicOptions::Fields() {
  return {{"threshold", &threshold, "change threshold: grey levels (framediff) or Mahalanobis^2 (mog2)", AtLeast(1)},
          {"erode_iterations", &erode_iterations, "3x3 erosions of the change mask", AtLeast(0)},
          {"dilate_iterations", &dilate_iterations, "3x3 dilations after the erosions", AtLeast(0)},
          {"min_area_px", &min_area_px, "smaller blobs are ignored (px)", AtLeast(1)},
          {"history", &history, "mog2: background history (frames)", AtLeast(1)},
          {"max_boxes", &max_boxes, "largest blobs reported", AtLeast(1)}};
}

void DynamicOptions::Check() const {}

namespace {

std::vector<PixelBox> BoxesOfMask(const cv::Mat& mask, const DynamicOptions& o) {
  cv::Mat m = mask;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  if (o.erode_iterations > 0) cv::erode(m, m, kernel, {-1, -1}, o.erode_iterations);
  if (o.dilate_iterations > 0) cv::dilate(m, m, kernel, {-1, -1}, o.dilate_iterations);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(m, labels, stats, centroids, 8, CV_32S);
  std::vector<std::pair<int, PixelBox>> blobs;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < o.min_area_px) continue;
    blobs.push_back({area, PixelBox{stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                                    stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT)}});
  }
  std::stable_sort(blobs.begin(), blobs.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<PixelBox> boxes;
  for (size_t i = 0; i < blobs.size() && static_cast<int>(i) < o.max_boxes; ++i) boxes.push_back(blobs[i].second);
  return boxes;
}

/// Difference of successive grey frames, threshold, erosion, boxes (the seed's detector).
class FrameDiff final : public DynamicDetector {
 public:
  explicit FrameDiff(const DynamicOptions& o) : o_(o) { PinOpenCvCpu(); }
  DynamicResult Detect(const RgbdFrame& frame) override {
    if (frame.rgb.empty()) return {};
    cv::cvtColor(RgbMat(frame), grey_, cv::COLOR_RGB2GRAY);
    DynamicResult result;
    if (!previous_.empty() && previous_.size() == grey_.size()) {
      cv::absdiff(grey_, previous_, diff_);
      cv::threshold(diff_, mask_, o_.threshold, 255, cv::THRESH_BINARY);
      result.boxes = BoxesOfMask(mask_, o_);
    }
    std::swap(previous_, grey_);
    return result;
  }

 private:
  DynamicOptions o_;
  cv::Mat grey_, previous_, diff_, mask_;
};

/// Gaussian-mixture background subtraction (OpenCV MOG2) instead of the frame difference.
class Mog2 final : public DynamicDetector {
 public:
  explicit Mog2(const DynamicOptions& o)
      : o_(o), mog_((PinOpenCvCpu(), cv::createBackgroundSubtractorMOG2(o.history, o.threshold, /*detectShadows=*/false))) {}
  DynamicResult Detect(const RgbdFrame& frame) override {
    if (frame.rgb.empty()) return {};
    mog_->apply(RgbMat(frame), mask_);
    if (frames_++ == 0) return {};  // the first frame only starts the model
    return {BoxesOfMask(mask_, o_)};
  }

 private:
  DynamicOptions o_;
  cv::Ptr<cv::BackgroundSubtractorMOG2> mog_;
  cv::Mat mask_;
  int frames_ = 0;
};
}  // namespace

void RegisterDynamic(Registry& registry) {
  AddVariant<DynamicDetector, FrameDiff>(registry, "dynamic.framediff",
                                         "difference of successive frames, threshold, erosion, boxes (seed 000)",
                                         DynamicOptions{});
  DynamicOptions mog;
  mog.threshold = 16;
  AddVariant<DynamicDetector, Mog2>(registry, "dynamic.mog2", "OpenCV Gaussian-mixture background subtraction, boxes",
                                    mog);
}
}  // namespace kinsim::algorithms
