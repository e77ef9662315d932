// Hue mean-shift tracking of dynamic objects on OpenCV, in the image and in 3D (seed 000, Sec. V).
#include "algorithms/track/track.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "algorithms/opencv_cpu.h"
#include "algorithms/track/kalman.h"
#include "core/stats.h"

namespace kinsim::algorithms {

std::vector<ParamField> TrackOptions::Fields() {
  return {{"hue_bins", &hue_bins, "hue histogram bins", In(2, 180)},
          {"min_saturation", &min_saturation, "pixels less saturated are excluded", In(0, 255)},
          {"min_value", &min_value, "darker pixels are excluded", In(0, 255)},
          {"max_iterations", &max_iterations, "mean-shift iterations per frame", AtLeast(1)},
          {"min_backprojection", &min_backprojection, "mean window back-projection below which the target is lost", In(0, 1)},
          {"min_point_weight", &min_point_weight, "3D: depth pixels scoring below are ignored", In(0, 1)},
          {"process_noise", &process_noise, "Kalman: jerk spectral density (m^2/s^5)", Above(0)},
          {"gate", &gate, "Kalman: normalised innovation (sigmas) beyond which motion restarts", Above(0)},
          {"measurement_noise_m", &measurement_noise_m, "Kalman: 3D measurement sigma (m)", Above(0)},
          {"impact", &impact, "Kalman: sigmas above the prediction, against a gravity-like acceleration, that make an impact", Above(0)},
          {"smoothing", EnumRef{&smoothing, {{"none", 0}, {"kalman", 1}}}, "the 3D position as measured, or Kalman-smoothed"}};
}

void TrackOptions::Check() const {}

namespace {

/// Mean shift (or CamShift) on the hue back-projection, low-saturation pixels excluded; 3D from
/// the depth pixels that project into the window with the target's hue.
class HueTracker final : public Tracker {
 public:
  HueTracker(const TrackOptions& o, bool camshift) : o_(o), camshift_(camshift) { PinOpenCvCpu(); }

  TrackState Start(const RgbdFrame& frame, const PixelBox& box) override {
    lost_for_good_ = true;
    kalman_.Reset();
    if (frame.rgb.empty()) return {};
    const cv::Rect image(0, 0, frame.rgb.width(), frame.rgb.height());
    window_ = cv::Rect(box.x, box.y, box.width, box.height) & image;
    if (window_.area() <= 0) return {};
    Hsv(frame);
    const int channels[] = {0};
    const int bins[] = {o_.hue_bins};
    const float range[] = {0, 180};
    const float* ranges[] = {range};
    cv::Mat roi = hsv_(window_), roi_mask = mask_(window_);
    cv::calcHist(&roi, 1, channels, roi_mask, hist_, 1, bins, ranges);
    double max_count = 0;
    cv::minMaxLoc(hist_, nullptr, &max_count);
    if (max_count <= 0) return {};
    cv::normalize(hist_, hist_, 0, 255, cv::NORM_MINMAX);
    lost_for_good_ = false;
    BackProject();
    return Measure(frame);
  }

  TrackState Update(const RgbdFrame& frame) override {
    if (lost_for_good_ || frame.rgb.empty()) return {};
    Hsv(frame);
    BackProject();
    const cv::TermCriteria criteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, o_.max_iterations, 1.0);
    if (camshift_) {
      cv::CamShift(backprojection_, window_, criteria);
      window_ &= cv::Rect(0, 0, frame.rgb.width(), frame.rgb.height());
      if (window_.area() <= 0) {
        lost_for_good_ = true;
        return {};
      }
    } else {
      cv::meanShift(backprojection_, window_, criteria);
    }
    return Measure(frame);
  }

 private:
  void Hsv(const RgbdFrame& frame) {
    cv::cvtColor(RgbMat(frame), hsv_, cv::COLOR_RGB2HSV);
    cv::inRange(hsv_, cv::Scalar(0, o_.min_saturation, o_.min_value), cv::Scalar(180, 255, 255), mask_);
  }
  void BackProject() {
    const int channels[] = {0};
    const float range[] = {0, 180};
    const float* ranges[] = {range};
    cv::calcBackProject(&hsv_, 1, channels, hist_, backprojection_, ranges);
    cv::bitwise_and(backprojection_, mask_, backprojection_);
  }

  TrackState Measure(const RgbdFrame& frame) {
    TrackState s;
    s.box = PixelBox{window_.x, window_.y, window_.width, window_.height};
    s.valid = cv::mean(backprojection_(window_))[0] / 255.0 >= o_.min_backprojection;
    if (!s.valid) return s;
    Locate3D(frame, &s);
    if (o_.smoothing == 1) {
      const Eigen::Vector3d p =
          kalman_.Step(frame.time_s, s.has_position, s.position_m,
                       {o_.process_noise, o_.measurement_noise_m, o_.gate, o_.impact});
      s.has_position = s.has_position || p != Eigen::Vector3d::Zero();
      s.position_m = p;
    }
    return s;
  }

  void Locate3D(const RgbdFrame& frame, TrackState* s) {
    if (frame.depth_m.empty()) return;
    const PinholeCamera& dc = frame.depth_camera;
    const PinholeCamera& rc = frame.rgb_camera;
    const Eigen::Isometry3d depth_from_rgb = frame.rgb_from_depth.inverse();
    // The depth pixels that can project into the window for depths in [0.3, 8] m.
    double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
    for (int corner = 0; corner < 4; ++corner) {
      const double u = window_.x + (corner & 1 ? window_.width : 0);
      const double v = window_.y + (corner & 2 ? window_.height : 0);
      for (double z : {0.3, 8.0}) {
        const Eigen::Vector3d p = depth_from_rgb * Eigen::Vector3d((u - rc.cx) / rc.fx * z, (v - rc.cy) / rc.fy * z, z);
        if (p.z() <= 0) continue;
        const Eigen::Vector2d q = dc.Project(p);
        u0 = std::min(u0, q.x()), v0 = std::min(v0, q.y()), u1 = std::max(u1, q.x()), v1 = std::max(v1, q.y());
      }
    }
    const int ua = std::max(0, static_cast<int>(std::floor(u0))), va = std::max(0, static_cast<int>(std::floor(v0)));
    const int ub = std::min(frame.depth_m.width() - 1, static_cast<int>(std::ceil(u1)));
    const int vb = std::min(frame.depth_m.height() - 1, static_cast<int>(std::ceil(v1)));
    points_.clear();
    const Eigen::Matrix3f R = frame.rgb_from_depth.linear().cast<float>();
    const Eigen::Vector3f t = frame.rgb_from_depth.translation().cast<float>();
    const int min_weight = static_cast<int>(std::ceil(o_.min_point_weight * 255));
    for (int v = va; v <= vb; ++v) {
      const float* row = frame.depth_m.row(v);
      for (int u = ua; u <= ub; ++u) {
        if (!(row[u] > 0)) continue;
        const Eigen::Vector3f p = dc.Unproject(u, v, row[u]);
        const Eigen::Vector3f q = R * p + t;
        if (q.z() <= 0) continue;
        const int x = static_cast<int>(std::lround(rc.fx * q.x() / q.z() + rc.cx));
        const int y = static_cast<int>(std::lround(rc.fy * q.y() / q.z() + rc.cy));
        if (!window_.contains({x, y})) continue;
        if (backprojection_.at<uint8_t>(y, x) < std::max(1, min_weight)) continue;
        points_.push_back(p);
      }
    }
    if (points_.size() < 5) return;
    // Points near the median depth: a stray background pixel of the same hue is not the target.
    zs_.resize(points_.size());
    for (size_t i = 0; i < points_.size(); ++i) zs_[i] = points_[i].z();
    const float median = MedianInPlace(zs_);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (const auto& p : points_)
      if (std::abs(p.z() - median) < 0.15f) sum += p.cast<double>(), ++n;
    s->position_m = sum / n;
    s->has_position = true;
  }

  TrackOptions o_;
  bool camshift_;
  bool lost_for_good_ = true;
  cv::Rect window_;
  cv::Mat hsv_, mask_, hist_, backprojection_;
  std::vector<Eigen::Vector3f> points_;
  std::vector<float> zs_;
  Kalman3 kalman_;
};

struct MeanShiftImpl final : public Tracker {
  explicit MeanShiftImpl(const TrackOptions& o) : impl(o, false) {}
  TrackState Start(const RgbdFrame& f, const PixelBox& b) override { return impl.Start(f, b); }
  TrackState Update(const RgbdFrame& f) override { return impl.Update(f); }
  HueTracker impl;
};

struct CamShiftImpl final : public Tracker {
  explicit CamShiftImpl(const TrackOptions& o) : impl(o, true) {}
  TrackState Start(const RgbdFrame& f, const PixelBox& b) override { return impl.Start(f, b); }
  TrackState Update(const RgbdFrame& f) override { return impl.Update(f); }
  HueTracker impl;
};

}  // namespace

void RegisterTrack(Registry& registry) {
  AddVariant<Tracker, MeanShiftImpl>(registry, "track.meanshift",
                                     "mean shift on the hue back-projection, 3D from the depth under it (seed 000)",
                                     TrackOptions{});
  AddVariant<Tracker, CamShiftImpl>(registry, "track.camshift", "as track.meanshift with OpenCV CamShift's adaptive window",
                                    TrackOptions{});
  TrackOptions kalman;
  kalman.smoothing = 1;
  AddVariant<Tracker, MeanShiftImpl>(registry, "track.meanshift.kalman",
                                     "track.meanshift with a constant-acceleration Kalman filter on the 3D position that restarts on a bounce",
                                     kalman);
}

}  // namespace kinsim::algorithms
