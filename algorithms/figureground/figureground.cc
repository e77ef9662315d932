// Figure-ground segregation from a waving arm (seed 002): colour regions the periodic arm's
// endpoint crosses, on the stationary image.
#include "algorithms/figureground/figureground.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/segmentation.hpp>

#include "algorithms/opencv_cpu.h"

namespace kinsim::algorithms {

std::vector<ParamField> FigureGroundOptions::Fields() {
  return {{"sigma", &sigma, "graph segmentation: Gaussian smoothing before it (px)", AtLeast(0)},
          {"k", &k, "graph segmentation: its threshold's scale (larger: bigger regions)", Above(0)},
          {"min_size", &min_size, "graph segmentation: smaller regions are merged (px)", AtLeast(1)},
          {"endpoint", &endpoint, "periodic points swinging at least this share of the widest are the arm's endpoint", In(0, 1)},
          {"min_share", &min_share, "a colour region joins the template when it holds this share of the seeds", In(0, 1)},
          {"max_region", &max_region, "colour regions larger than this share of the image are the room, never the object", InOpenClosed(0, 1)},
          {"still", EnumRef{&still, {{"first", 0}, {"median", 1}}}, "the stationary image: the first frame, or each pixel's median over the sequence"},
          {"median_stride", &median_stride, "every n-th frame enters the stationary image's median", AtLeast(1)},
          {"median_frames", &median_frames, "at most this many frames (the newest) enter it", AtLeast(1)}};
}

void FigureGroundOptions::Check() const {}

Image<uint8_t> FillRegions(const std::vector<int>& labels, int w, int h, const std::vector<Eigen::Vector2f>& seeds,
                           int min_count, long max_pixels) {
  KINSIM_DEMAND(labels.size() == static_cast<size_t>(w) * h);
  // 8-connected components of equal labels, numbered as first reached.
  std::vector<int> component(labels.size(), -1);
  int components = 0;
  std::deque<int> queue;
  for (size_t start = 0; start < labels.size(); ++start) {
    if (component[start] >= 0) continue;
    component[start] = components;
    queue.push_back(static_cast<int>(start));
    while (!queue.empty()) {
      const int i = queue.front();
      queue.pop_front();
      const int u = i % w, v = i / w;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int x = u + du, y = v + dv;
          if (x < 0 || y < 0 || x >= w || y >= h) continue;
          const int j = y * w + x;
          if (component[j] < 0 && labels[j] == labels[i]) component[j] = components, queue.push_back(j);
        }
    }
    ++components;
  }
  std::vector<int> count(components, 0);
  std::vector<long> size(components, 0);
  for (const int c : component) ++size[c];
  for (const Eigen::Vector2f& s : seeds) {
    const int u = static_cast<int>(std::lround(s.x())), v = static_cast<int>(std::lround(s.y()));
    if (u >= 0 && v >= 0 && u < w && v < h) ++count[component[static_cast<size_t>(v) * w + u]];
  }
  Image<uint8_t> mask(w, h, 0);
  for (size_t i = 0; i < labels.size(); ++i) {
    const int c = component[i];
    mask.data()[i] = count[c] >= min_count && count[c] > 0 && (max_pixels < 0 || size[c] <= max_pixels) ? 255 : 0;
  }
  return mask;
}

namespace {

class ArmWave final : public FigureGround {
 public:
  explicit ArmWave(const FigureGroundOptions& o) : o_(o), periodic_(MakePeriodicityDetector(PeriodicityOptions{})) {
    PinOpenCvCpu();
  }

  void Frame(const RgbdFrame& frame) override {
    if (frame.rgb.empty()) return;
    width_ = frame.rgb.width(), height_ = frame.rgb.height();
    if (o_.still == 0 ? frames_ == 0 : frames_ % o_.median_stride == 0) {
      stills_.push_back(frame.rgb);
      if (static_cast<int>(stills_.size()) > o_.median_frames) stills_.erase(stills_.begin());
    }
    ++frames_;
    const PeriodicityResult r = periodic_->Frame(frame);
    // The arm's endpoint: the periodic points swinging widest (RMS about their mean).
    double widest = 0;
    std::vector<double> swing(r.points.size(), 0);
    for (size_t i = 0; i < r.points.size(); ++i) {
      const auto& t = r.points[i].trajectory;
      if (!r.points[i].periodic || t.empty()) continue;
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      for (const auto& p : t) mean += p.cast<double>() / t.size();
      double s = 0;
      for (const auto& p : t) s += (p.cast<double>() - mean).squaredNorm() / t.size();
      swing[i] = std::sqrt(s);
      widest = std::max(widest, swing[i]);
    }
    for (size_t i = 0; i < r.points.size(); ++i)
      if (widest > 0 && swing[i] >= o_.endpoint * widest)
        seeds_.insert(seeds_.end(), r.points[i].trajectory.begin(), r.points[i].trajectory.end());
  }

  FigureGroundResult Result() override {
    FigureGroundResult result;
    result.seeds = seeds_;
    if (stills_.empty()) return result;
    // The stationary image: each pixel's median over the kept frames (the arm passes, the
    // furniture stays).
    Image<Rgb8> still(width_, height_);
    std::vector<uint8_t> values(stills_.size());
    for (size_t i = 0; i < still.size(); ++i)
      for (int c = 0; c < 3; ++c) {
        for (size_t k = 0; k < stills_.size(); ++k) values[k] = (&stills_[k].data()[i].r)[c];
        std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
        (&still.data()[i].r)[c] = values[values.size() / 2];
      }
    cv::Mat bgr;
    cv::cvtColor(RgbMat(still), bgr, cv::COLOR_RGB2BGR);
    cv::Mat regions;
    cv::ximgproc::segmentation::createGraphSegmentation(o_.sigma, static_cast<float>(o_.k), o_.min_size)->processImage(bgr, regions);
    std::vector<int> labels(still.size());
    for (int v = 0; v < height_; ++v)
      for (int u = 0; u < width_; ++u) labels[static_cast<size_t>(v) * width_ + u] = regions.at<int>(v, u);
    const int min_count = std::max(1, static_cast<int>(std::ceil(o_.min_share * seeds_.size())));
    result.mask = FillRegions(labels, width_, height_, seeds_, min_count, static_cast<long>(o_.max_region * still.size()));
    return result;
  }

 private:
  FigureGroundOptions o_;
  std::unique_ptr<PeriodicityDetector> periodic_;
  std::vector<Image<Rgb8>> stills_;
  std::vector<Eigen::Vector2f> seeds_;
  int frames_ = 0, width_ = 0, height_ = 0;
};

}  // namespace

void RegisterFigureGround(Registry& registry) {
  AddVariant<FigureGround, ArmWave>(registry, "figureground.arm_wave",
                                    "the seed: colour regions of the stationary image the periodic arm's endpoint crosses",
                                    FigureGroundOptions{});
}

}  // namespace kinsim::algorithms
