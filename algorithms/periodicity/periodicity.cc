// Periodic skin points (seed 002): skin pixels seeded as points, tracked by pyramidal
// Lucas-Kanade, each trajectory tested by its periodogram's bands or its autocorrelation.
#include "algorithms/periodicity/periodicity.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "algorithms/opencv_cpu.h"
#include "algorithms/skin/skin.h"

namespace kinsim::algorithms {

std::vector<ParamField> PeriodicityOptions::Fields() {
  return {{"method", EnumRef{&method, {{"stft", 0}, {"autocorr", 1}}}, "the trajectory test: periodogram bands or autocorrelation"},
          {"skin", EnumRef{&skin, {{"hsv", 0}, {"ycrcb", 1}, {"rgb_rule", 2}}}, "the skin rule whose pixels seed points"},
          {"window", &window, "frames a trajectory is tested over", AtLeast(8)},
          {"min_window", &min_window, "stft: the smallest window halving reaches (frames)", AtLeast(8)},
          {"hop", &hop, "frames between decisions", AtLeast(1)},
          {"grid_px", &grid_px, "skin pixels are seeded on a grid of this step (px)", AtLeast(1)},
          {"max_points", &max_points, "most points tracked at once", AtLeast(1)},
          {"min_gradient", &min_gradient, "points are seeded where |dI/dx| + |dI/dy| is at least this (grey levels/px)", AtLeast(0)},
          {"min_hz", &min_hz, "lowest frequency looked for (Hz)", Above(0)},
          {"max_hz", &max_hz, "highest frequency looked for (Hz)", Above(0)},
          {"band_hz", &band_hz, "stft: each band-pass filter's width (Hz)", Above(0)},
          {"negligible", &negligible, "stft: periodic when every other band is below this share of the peak band", InOpen(0, 1)},
          {"min_peak", &min_peak, "autocorr: the first peak's normalized autocorrelation needed", InOpenClosed(0, 1)},
          {"min_motion_px", &min_motion_px, "trajectories moving less (RMS, px) are not periodic", AtLeast(0)},
          {"on_skin", &on_skin, "a periodic trajectory counts only if its point is on skin at the decision"},
          {"max_fb_error_px", &max_fb_error_px, "a point tracked back farther than this from where it was is dropped (px)", Above(0)},
          {"lk_levels", &lk_levels, "Lucas-Kanade pyramid levels above the image", In(0, 6)},
          {"lk_window_px", &lk_window_px, "Lucas-Kanade window (px, odd)", In(3, 51)}};
}

void PeriodicityOptions::Check() const {
  KINSIM_THROW_UNLESS(min_hz < max_hz, "min_hz ", min_hz, " must be below max_hz ", max_hz);
  KINSIM_THROW_UNLESS(min_window <= window, "min_window ", min_window, " is above window ", window);
  KINSIM_THROW_UNLESS(lk_window_px % 2 == 1, "lk_window_px must be odd, not ", lk_window_px);
}

namespace {

/// x and y about their least-squares line in time (the drift removed).
void Detrend(const std::vector<Eigen::Vector2f>& in, std::vector<Eigen::Vector2d>* out) {
  const int n = static_cast<int>(in.size());
  out->resize(n);
  const double tm = (n - 1) / 2.0;
  double stt = 0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero(), st = Eigen::Vector2d::Zero();
  for (int i = 0; i < n; ++i) mean += in[i].cast<double>() / n;
  for (int i = 0; i < n; ++i) st += (i - tm) * (in[i].cast<double>() - mean), stt += (i - tm) * (i - tm);
  const Eigen::Vector2d slope = stt > 0 ? Eigen::Vector2d(st / stt) : Eigen::Vector2d::Zero();
  for (int i = 0; i < n; ++i) (*out)[i] = in[i].cast<double>() - mean - slope * (i - tm);
}

double RmsMotion(const std::vector<Eigen::Vector2d>& d) {
  double s = 0;
  for (const auto& p : d) s += p.squaredNorm();
  return std::sqrt(s / std::max<size_t>(d.size(), 1));
}

PeriodicityTest StftTest(const std::vector<Eigen::Vector2d>& d, double fps, const PeriodicityOptions& o) {
  const int n = static_cast<int>(d.size());
  // The periodogram on a fine grid (the transform zero-padded 16x), x and y summed.
  const double df = fps / (16.0 * n);
  const double top = std::min(fps / 2, 2 * o.max_hz + fps / n);
  const int bins = static_cast<int>(top / df) + 1;
  std::vector<double> power(bins, 0);
  for (int k = 0; k < bins; ++k) {
    const double w = 2 * M_PI * k * df / fps;
    const double cw = std::cos(w), sw = std::sin(w);
    double xr = 0, xi = 0, yr = 0, yi = 0, c = 1, s = 0;  // (c, s) = (cos w i, sin w i) by rotation
    for (int i = 0; i < n; ++i) {
      xr += d[i].x() * c, xi -= d[i].x() * s, yr += d[i].y() * c, yi -= d[i].y() * s;
      const double c2 = c * cw - s * sw;
      s = s * cw + c * sw;
      c = c2;
    }
    power[k] = xr * xr + xi * xi + yr * yr + yi * yi;
  }
  // The bank of band-pass filters over [0, max_hz]: each band's energy. The peak is looked for
  // from min_hz, and no lower than two cycles in the window; every band outside the transform's
  // main lobe (1.5 bins of fps / n either side) of the peak and of its second harmonic (an arc's
  // y swings at 2f) must be negligible against it, the slow ones too (a random walk's energy
  // falls with frequency from the lowest band, where a swing has none).
  const int bands = std::max(1, static_cast<int>(std::ceil(o.max_hz / o.band_hz)));
  std::vector<double> energy(bands, 0);
  for (int k = 1; k < bins; ++k) {
    const double f = k * df;
    if (f >= o.max_hz) break;
    energy[std::min(bands - 1, static_cast<int>(f / o.band_hz))] += power[k];
  }
  const double lowest = std::max(o.min_hz, 2 * fps / n);
  int peak = -1;
  for (int b = 0; b < bands; ++b)
    if ((b + 1) * o.band_hz > lowest && (peak < 0 || energy[b] > energy[peak])) peak = b;
  PeriodicityTest t;
  if (peak < 0 || energy[peak] <= 0) return t;
  // The frequency: the periodogram's maximum within the peak band, refined by a parabola.
  int best = -1;
  for (int k = 1; k < bins; ++k) {
    const double f = k * df;
    if (f >= std::max(peak * o.band_hz, lowest) && f < (peak + 1) * o.band_hz && (best < 0 || power[k] > power[best])) best = k;
  }
  if (best < 0) return t;
  double shift = 0;
  if (best > 0 && best + 1 < bins) {
    const double a = power[best - 1], b = power[best], c = power[best + 1], den = a - 2 * b + c;
    if (den < 0) shift = std::clamp(0.5 * (a - c) / den, -0.5, 0.5);
  }
  t.frequency_hz = (best + shift) * df;
  const double lobe = 1.5 * fps / n;
  double other = 0;
  for (int b = 0; b < bands; ++b) {
    const double centre = (b + 0.5) * o.band_hz;
    if (std::abs(centre - t.frequency_hz) <= lobe || std::abs(centre - 2 * t.frequency_hz) <= lobe) continue;
    other = std::max(other, energy[b]);
  }
  t.score = other / energy[peak];
  t.periodic = t.score < o.negligible;
  return t;
}

PeriodicityTest AutocorrTest(const std::vector<Eigen::Vector2d>& d, double fps, const PeriodicityOptions& o) {
  const int n = static_cast<int>(d.size());
  double var = 0;
  for (const auto& p : d) var += p.squaredNorm() / n;
  PeriodicityTest t;
  if (var <= 0) return t;
  const int max_lag = std::min(n / 2, static_cast<int>(std::floor(fps / o.min_hz)) + 1);
  std::vector<double> a(max_lag + 2, 0);
  for (int lag = 0; lag <= max_lag + 1 && lag < n; ++lag) {
    double s = 0;
    for (int i = 0; i + lag < n; ++i) s += d[i].dot(d[i + lag]);
    a[lag] = s / (n - lag) / var;
  }
  int lag = 1;
  while (lag <= max_lag && a[lag] > 0) ++lag;  // the first zero crossing
  const int min_lag = std::max(1, static_cast<int>(std::floor(fps / o.max_hz)));
  for (lag = std::max(lag, min_lag); lag <= max_lag; ++lag)
    if (a[lag] >= a[lag - 1] && a[lag] >= a[lag + 1]) break;  // its first peak after
  if (lag > max_lag) return t;
  const double p = a[lag - 1], q = a[lag], r = a[lag + 1], den = p - 2 * q + r;
  const double shift = den < 0 ? std::clamp(0.5 * (p - r) / den, -0.5, 0.5) : 0;
  t.score = q;
  t.frequency_hz = fps / (lag + shift);
  t.periodic = q >= o.min_peak && t.frequency_hz >= o.min_hz && t.frequency_hz <= o.max_hz;
  return t;
}

class TrackedSkin final : public PeriodicityDetector {
 public:
  explicit TrackedSkin(const PeriodicityOptions& o) : o_(o), skin_(MakeSkinRule(o.skin)) { PinOpenCvCpu(); }

  PeriodicityResult Frame(const RgbdFrame& frame) override {
    PeriodicityResult result;
    if (frame.rgb.empty()) return result;
    if (frames_ == 1 && frame.time_s > last_time_) fps_ = 1.0 / (frame.time_s - last_time_);
    last_time_ = frame.time_s;
    cv::cvtColor(RgbMat(frame.rgb), gray_, cv::COLOR_RGB2GRAY);
    Track();
    const bool decide = (frames_ + 1) % o_.hop == 0;
    if (frames_ % o_.hop == 0 || decide) skin_->Detect(frame.rgb, &mask_);
    if (frames_ % o_.hop == 0) Seed(frame.rgb);
    ++frames_;
    if (decide) Decide(&result);
    std::swap(gray_, previous_);
    return result;
  }

 private:
  struct Path {
    int id;
    std::vector<Eigen::Vector2f> xy;  // the newest `window` positions
  };

  void Track() {
    if (previous_.empty() || paths_.empty()) return;
    from_.clear();
    for (const Path& p : paths_) from_.emplace_back(p.xy.back().x(), p.xy.back().y());
    const cv::Size win(o_.lk_window_px, o_.lk_window_px);
    const cv::TermCriteria stop(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.03);
    cv::calcOpticalFlowPyrLK(previous_, gray_, from_, to_, status_, error_, win, o_.lk_levels, stop);
    // Forward-backward check (Kalal et al. 2010): a point tracked back must land where it
    // started, else it slid (along an edge, off an occluded surface) and is dropped.
    cv::calcOpticalFlowPyrLK(gray_, previous_, to_, back_, back_status_, error_, win, o_.lk_levels, stop);
    const float max_fb2 = static_cast<float>(o_.max_fb_error_px * o_.max_fb_error_px);
    size_t kept = 0;
    for (size_t i = 0; i < paths_.size(); ++i) {
      const cv::Point2f q = to_[i], d = back_[i] - from_[i];
      if (!status_[i] || !back_status_[i] || d.dot(d) > max_fb2) continue;
      if (q.x < 0 || q.y < 0 || q.x > gray_.cols - 1 || q.y > gray_.rows - 1) continue;
      Path& p = paths_[i];
      p.xy.emplace_back(q.x, q.y);
      if (static_cast<int>(p.xy.size()) > o_.window) p.xy.erase(p.xy.begin());
      if (kept != i) paths_[kept] = std::move(p);
      ++kept;
    }
    paths_.resize(kept);
  }

  void Seed(const Image<Rgb8>& rgb) {
    // Only where the image has texture can Lucas-Kanade follow a point (it drops the rest): an
    // arm's edges, not a skin-toned sofa's flat middle.
    cv::Sobel(gray_, gx_, CV_16S, 1, 0);
    cv::Sobel(gray_, gy_, CV_16S, 0, 1);
    const int min_gradient = o_.min_gradient * 4;  // the 3x3 Sobel's gain
    const int g = o_.grid_px;
    taken_.assign(static_cast<size_t>((rgb.width() + g - 1) / g) * ((rgb.height() + g - 1) / g), 0);
    const int cols = (rgb.width() + g - 1) / g;
    for (const Path& p : paths_) {
      const int cx = std::clamp(static_cast<int>(p.xy.back().x()) / g, 0, cols - 1);
      const int cy = std::clamp(static_cast<int>(p.xy.back().y()) / g, 0, (rgb.height() + g - 1) / g - 1);
      taken_[static_cast<size_t>(cy) * cols + cx] = 1;
    }
    for (int v = g / 2; v < rgb.height() && static_cast<int>(paths_.size()) < o_.max_points; v += g)
      for (int u = g / 2; u < rgb.width() && static_cast<int>(paths_.size()) < o_.max_points; u += g)
        if (mask_(u, v) && !taken_[static_cast<size_t>(v / g) * cols + u / g] &&
            std::abs(gx_.at<int16_t>(v, u)) + std::abs(gy_.at<int16_t>(v, u)) >= min_gradient)
          paths_.push_back({next_id_++, {Eigen::Vector2f(static_cast<float>(u), static_cast<float>(v))}});
  }

  void Decide(PeriodicityResult* result) {
    result->decided = true;
    // stft: the window every old enough path is tested on, halved while nothing is periodic
    // (and while no path is that old); autocorr: every path over its last `window` frames, or
    // all it has from min_window on.
    if (o_.method != 0) {
      for (const Path& p : paths_) {
        const int w = std::min(o_.window, static_cast<int>(p.xy.size()));
        if (w < o_.min_window) continue;
        window_.assign(p.xy.end() - w, p.xy.end());
        const PeriodicityTest t = TestTrajectory(window_, fps_, o_);
        Add(p, t, w, result);
      }
      return;
    }
    for (int w = o_.window; w >= o_.min_window; w /= 2) {
      result->points.clear();
      bool any = false;
      for (const Path& p : paths_) {
        if (static_cast<int>(p.xy.size()) < w) continue;
        window_.assign(p.xy.end() - w, p.xy.end());
        const PeriodicityTest t = TestTrajectory(window_, fps_, o_);
        any = Add(p, t, w, result) || any;
      }
      if (any) return;
    }
  }

  /// A decision on path p: periodic when its trajectory is and it is on skin now (the seed's
  /// periodic, skin-tone points). Returns whether it is periodic.
  bool Add(const Path& p, const PeriodicityTest& t, int w, PeriodicityResult* result) const {
    const int u = std::clamp(static_cast<int>(std::lround(p.xy.back().x())), 0, mask_.width() - 1);
    const int v = std::clamp(static_cast<int>(std::lround(p.xy.back().y())), 0, mask_.height() - 1);
    const bool periodic = t.periodic && (!o_.on_skin || mask_(u, v) != 0);
    result->points.push_back({p.id, p.xy.back(), periodic, periodic ? t.frequency_hz : 0.0, w, {}});
    if (periodic) result->points.back().trajectory.assign(p.xy.end() - w, p.xy.end());
    return periodic;
  }

  PeriodicityOptions o_;
  std::unique_ptr<SkinDetector> skin_;
  std::vector<Path> paths_;
  int next_id_ = 0;
  int frames_ = 0;
  double fps_ = 30, last_time_ = 0;
  cv::Mat gray_, previous_, gx_, gy_;
  Image<uint8_t> mask_;
  std::vector<uint8_t> taken_;
  std::vector<cv::Point2f> from_, to_, back_;
  std::vector<uint8_t> status_, back_status_;
  std::vector<float> error_;
  std::vector<Eigen::Vector2f> window_;
};

}  // namespace

PeriodicityTest TestTrajectory(const std::vector<Eigen::Vector2f>& trajectory, double fps, const PeriodicityOptions& o) {
  std::vector<Eigen::Vector2d> d;
  if (trajectory.size() < 4) return {};
  Detrend(trajectory, &d);
  if (RmsMotion(d) < o.min_motion_px) return {};
  return o.method == 0 ? StftTest(d, fps, o) : AutocorrTest(d, fps, o);
}

std::unique_ptr<PeriodicityDetector> MakePeriodicityDetector(const PeriodicityOptions& o) {
  PeriodicityOptions checked = o;
  ApplyParams(checked.Fields(), {}, "periodicity");
  checked.Check();
  return std::make_unique<TrackedSkin>(checked);
}

void RegisterPeriodicity(Registry& registry) {
  PeriodicityOptions stft;
  AddVariant<PeriodicityDetector, TrackedSkin>(
      registry, "periodicity.stft", "skin points tracked by pyramidal Lucas-Kanade, each trajectory's periodogram in narrow bands, windows halved", stft);
  PeriodicityOptions autocorr;
  autocorr.method = 1;
  autocorr.max_fb_error_px = 1.0;  // scripts/sweep_periodicity.py
  AddVariant<PeriodicityDetector, TrackedSkin>(registry, "periodicity.autocorr",
                                               "the same tracks, each trajectory's autocorrelation (after Cutler and Davis)", autocorr);
}

}  // namespace kinsim::algorithms
