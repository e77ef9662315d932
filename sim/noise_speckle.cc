// `noise: speckle`: the structured-light mechanism itself (KINECT.md, after Landau, Choo &
// Beling 2016). A fixed pseudo-random dot pattern is cast from the projector; the IR camera's
// image of it is formed with Landau et al.'s intensity, speckle and detector noise and 10-bit
// quantization; disparity comes from 9x9 ZNCC block matching along rows against the pattern's
// image on a reference plane, refined to 1/8 px; weak or ambiguous matches are rejected.
// Quantization, edge fattening, holes and the shadow band arise from the matching itself.

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/check.h"
#include "sim/noise.h"

namespace kinsim::sim {
namespace {

using internal::Normal;
using internal::Uniform;

enum Stream : uint64_t { kSpeckle = 101, kDetector, kGamma };

constexpr float kLandauGain = 5.90e8f;       // I = gain * pattern * cos / r^2, r in mm
constexpr float kSpeckleShape = 4.54f;       // Gamma shape of the speckle
constexpr float kSpeckleScale = 0.196f;      // Gamma scale
constexpr float kDetectorMean = -0.126f;     // detector noise N(mean, sigma^2), counts
constexpr float kDetectorSigma = 10.4f;
constexpr float kMaxCount = 1023.f;          // 10-bit IR

/// Gamma(shape, 1) by Marsaglia and Tsang from counter-based draws (shape >= 1).
float Gamma(float shape, uint64_t key, uint64_t index) {
  const float d = shape - 1.f / 3.f, c = 1.f / std::sqrt(9.f * d);
  for (uint64_t attempt = 0; attempt < 64; ++attempt) {
    const uint64_t i = index * 64 + attempt;
    const float x = Normal(key, kGamma, i);
    float v = 1.f + c * x;
    if (v <= 0.f) continue;
    v = v * v * v;
    const float u = Uniform(key, kGamma + 1, i);
    if (std::log(u) < 0.5f * x * x + d - d * v + d * std::log(v)) return d * v;
  }
  return d;  // practically unreachable: the acceptance rate is above 95 %
}

class SpeckleNoise final : public NoiseModel {
 public:
  explicit SpeckleNoise(const NoiseContext& c) : c_(c) {
    KINSIM_DEMAND(c_.scene != nullptr && c_.sensor != nullptr);
    MakePattern();
    MakeReference();
  }
  const char* name() const override { return "speckle"; }

  void Apply(const DepthRender& ideal, Rng& rng, NoisyDepth* out) const override {
    const uint64_t key = rng();
    SpeckledPattern(key);
    FormIr(ideal, key, &out->ir);
    Match(out->ir, &out->depth_m);
    out->interference_dropout = Image<uint8_t>();
  }

  void ApplyRgb(Rng& rng, Image<Rgb8>* rgb) const override {}

 private:
  // The projector's dot pattern on its own pixel grid (the IR camera's intrinsics, widened so
  // that every disparity of the search finds pattern): 3 x 3 copies of one pseudo-random tile,
  // each with a bright centre dot, dots blurred to about a pixel.
  void MakePattern() {
    const KinectParams& p = c_.params;
    pattern_w_ = p.depth.width + 2 * (p.speckle_search_px + 16);
    pattern_h_ = p.depth.height + 32;
    pattern_x0_ = p.speckle_search_px + 16;
    pattern_y0_ = 16;
    const int tw = (pattern_w_ + 2) / 3, th = (pattern_h_ + 2) / 3;
    Image<float> dots(pattern_w_, pattern_h_, 0.f);
    Rng rng(SubSeed(p.pattern_seed, "dot_pattern"));
    std::uniform_real_distribution<float> uniform(0.f, 1.f);
    Image<uint8_t> tile(tw, th, 0);
    for (int y = 0; y < th; ++y)
      for (int x = 0; x < tw; ++x) tile(x, y) = uniform(rng) < 0.11f;  // about 1 dot in 9 px
    for (int y = 0; y < pattern_h_; ++y)
      for (int x = 0; x < pattern_w_; ++x) dots(x, y) = tile(x % tw, y % th);
    for (int ty = 0; ty < 3; ++ty)
      for (int tx = 0; tx < 3; ++tx) {
        const int cx = tx * tw + tw / 2, cy = ty * th + th / 2;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
            if (cx + dx < pattern_w_ && cy + dy < pattern_h_) dots(cx + dx, cy + dy) = 2.f;
      }
    dots_ = std::move(dots);
    BlurDots(dots_, &pattern_);
  }

  // Blurs dot intensities with a Gaussian of sigma 1 px scaled to 1 at the centre, so that a
  // lone dot peaks at its intensity: spots a few pixels wide, as the device's are.
  static void BlurDots(const Image<float>& dots, Image<float>* out) {
    const int w = dots.width(), h = dots.height();
    constexpr int kR = 2;
    const float k[2 * kR + 1] = {0.1353f, 0.6065f, 1.f, 0.6065f, 0.1353f};  // exp(-x^2 / 2)
    Image<float> tmp(w, h, 0.f);
    *out = Image<float>(w, h, 0.f);
    tbb::parallel_for(0, h, [&](int y) {
      for (int x = kR; x + kR < w; ++x) {
        float acc = 0;
        for (int i = -kR; i <= kR; ++i) acc += k[i + kR] * dots(x + i, y);
        tmp(x, y) = acc;
      }
    });
    tbb::parallel_for(kR, h - kR, [&](int y) {
      for (int x = 0; x < w; ++x) {
        float acc = 0;
        for (int i = -kR; i <= kR; ++i) acc += k[i + kR] * tmp(x, y + i);
        (*out)(x, y) = acc;
      }
    });
  }

  // Pattern intensity at projector pixel coordinates (x, y), bilinear; 0 outside it.
  float PatternAt(float x, float y) const { return Sample(pattern_, x, y); }
  float Sample(const Image<float>& pattern, float x, float y) const {
    x += pattern_x0_;
    y += pattern_y0_;
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    if (x0 < 0 || y0 < 0 || x0 + 1 >= pattern_w_ || y0 + 1 >= pattern_h_) return 0.f;
    const float a = x - x0, b = y - y0;
    return (1 - a) * (1 - b) * pattern(x0, y0) + a * (1 - b) * pattern(x0 + 1, y0) +
           (1 - a) * b * pattern(x0, y0 + 1) + a * b * pattern(x0 + 1, y0 + 1);
  }

  // The pattern as the IR camera saw it on the reference plane (noise-free), with the same
  // subsampling as the live image, and its window statistics.
  void MakeReference() {
    const KinectParams& p = c_.params;
    const int w = p.depth.width, h = p.depth.height, s = p.speckle_supersample;
    const float d_ref = static_cast<float>(p.FocalBaseline() / p.speckle_reference_m);
    ref_w_ = w + 2 * p.speckle_search_px;
    ref_x0_ = p.speckle_search_px;
    reference_ = Image<float>(ref_w_, h, 0.f);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < ref_w_; ++u) {
        float sum = 0;
        for (int j = 0; j < s; ++j)
          for (int i = 0; i < s; ++i) {
            const float uu = u - ref_x0_ + (i + 0.5f) / s - 0.5f, vv = v + (j + 0.5f) / s - 0.5f;
            sum += PatternAt(uu - d_ref, vv);
          }
        reference_(u, v) = sum / (s * s);
      }
    d_ref_ = d_ref;
    // Integer shifts delta searched: observed u matches reference u + delta, d = d_ref - delta.
    const float d_min = static_cast<float>(p.FocalBaseline() / p.depth_max_m);
    const float d_max = static_cast<float>(p.FocalBaseline() / p.depth_min_m);
    delta_lo_ = static_cast<int>(std::floor(d_ref - d_max)) - 1;
    delta_hi_ = static_cast<int>(std::ceil(d_ref - d_min)) + 1;
    if (delta_hi_ - delta_lo_ + 1 > p.speckle_search_px) delta_lo_ = delta_hi_ + 1 - p.speckle_search_px;
    delta_lo_ = std::max(delta_lo_, -ref_x0_);
    delta_hi_ = std::min(delta_hi_, ref_x0_);
    BoxStats(reference_, &ref_mean_, &ref_inv_sd_);
  }

  // Window mean and 1 / standard deviation of an image (0 where the window is flat).
  void BoxStats(const Image<float>& img, Image<float>* mean, Image<float>* inv_sd) const {
    const int w = img.width(), h = img.height(), r = c_.params.window_px / 2;
    Image<float> sum, sum2, sq(w, h);
    for (size_t i = 0; i < img.size(); ++i) sq.data()[i] = img.data()[i] * img.data()[i];
    BoxSum(img, r, &sum);
    BoxSum(sq, r, &sum2);
    const float n = static_cast<float>((2 * r + 1) * (2 * r + 1));
    *mean = Image<float>(w, h);
    *inv_sd = Image<float>(w, h);
    for (size_t i = 0; i < img.size(); ++i) {
      const float m = sum.data()[i] / n;
      const float var = sum2.data()[i] / n - m * m;
      mean->data()[i] = m;
      inv_sd->data()[i] = var > 1e-6f ? 1.f / std::sqrt(var) : 0.f;
    }
  }

  // (2r+1)^2 window sums, borders clamped (replicated), over TBB rows.
  static void BoxSum(const Image<float>& in, int r, Image<float>* out) {
    const int w = in.width(), h = in.height();
    Image<float> rows(w, h);
    tbb::parallel_for(0, h, [&](int v) {
      const float* src = in.row(v);
      float* dst = rows.row(v);
      double run = 0;
      for (int i = -r; i <= r; ++i) run += src[std::clamp(i, 0, w - 1)];
      for (int u = 0; u < w; ++u) {
        dst[u] = static_cast<float>(run);
        run += src[std::min(u + r + 1, w - 1)] - src[std::max(u - r, 0)];
      }
    });
    *out = Image<float>(w, h, 0.f);
    tbb::parallel_for(0, h, [&](int v) {
      float* dst = out->row(v);
      for (int i = -r; i <= r; ++i) {
        const float* src = rows.row(std::clamp(v + i, 0, h - 1));
        for (int u = 0; u < w; ++u) dst[u] += src[u];
      }
    });
  }

  // This frame's pattern: every dot's brightness scaled by its own speckle draw,
  // Gamma(4.54, 0.196). Speckle grains are taken to be at least a dot's image in size, so a
  // dot dims or brightens whole and keeps its shape.
  void SpeckledPattern(uint64_t key) const {
    Image<float>& speckled = speckled_dots_;
    if (speckled.width() != dots_.width()) speckled = Image<float>(dots_.width(), dots_.height());
    tbb::parallel_for(0, dots_.height(), [&](int y) {
      for (int x = 0; x < dots_.width(); ++x) {
        const float d = dots_(x, y);
        const uint64_t index = static_cast<uint64_t>(y) * dots_.width() + x;
        speckled(x, y) = d > 0.f ? d * kSpeckleScale * Gamma(kSpeckleShape, key, index) : 0.f;
      }
    });
    BlurDots(speckled, &frame_pattern_);
  }

  // IR image formation: subsampled rays, the pattern at each surface point's projector
  // coordinates, Landau et al.'s intensity, speckle, detector noise, 10 bits.
  void FormIr(const DepthRender& ideal, uint64_t key, Image<uint16_t>* ir) const {
    const KinectParams& p = c_.params;
    const int w = p.depth.width, h = p.depth.height, s = p.speckle_supersample;
    // The IR camera's intrinsics on the s-times finer grid (pixel centres kept in place).
    Intrinsics k = p.depth;
    k.width = w * s;
    k.height = h * s;
    k.fx *= s;
    k.fy *= s;
    k.cx = (p.depth.cx + 0.5) * s - 0.5;
    k.cy = (p.depth.cy + 0.5) * s - 0.5;
    const DepthRender* hits = &ideal;
    if (s > 1) {
      SensorSpec fine = *c_.sensor;
      fine.params.depth = k;
      c_.scene->Render(fine, &fine_);
      hits = &fine_;
    }
    const float b = static_cast<float>(p.baseline_m);
    const float fx = static_cast<float>(p.depth.fx), fy = static_cast<float>(p.depth.fy);
    const float cx = static_cast<float>(p.depth.cx), cy = static_cast<float>(p.depth.cy);
    *ir = Image<uint16_t>(w, h, 0);
    tbb::parallel_for(tbb::blocked_range<int>(0, h, 4), [&](const tbb::blocked_range<int>& rows) {
      for (int v = rows.begin(); v < rows.end(); ++v)
        for (int u = 0; u < w; ++u) {
          float sum = 0;
          for (int j = 0; j < s; ++j)
            for (int i = 0; i < s; ++i) {
              const int su = u * s + i, sv = v * s + j;
              const float z = hits->depth_m(su, sv);  // 0 also where the projector is shadowed
              if (z <= 0.f) continue;
              const Eigen::Vector3f pt((su - static_cast<float>(k.cx)) / static_cast<float>(k.fx) * z,
                                       (sv - static_cast<float>(k.cy)) / static_cast<float>(k.fy) * z, z);
              const Eigen::Vector3f to_proj = Eigen::Vector3f(b, 0, 0) - pt;
              const float r = to_proj.norm();
              const float cos_l = hits->normal_camera(su, sv).dot(to_proj) / r;
              if (cos_l <= 0.f) continue;
              // Projector pixel coordinates of the point (projector = IR camera moved by +b).
              const float xp = fx * (pt.x() - b) / pt.z() + cx, yp = fy * pt.y() / pt.z() + cy;
              const float rho = c_.ir_reflectance[hits->label(su, sv)];
              const float r_mm = 1000.f * r;
              sum += kLandauGain * rho * Sample(frame_pattern_, xp, yp) * cos_l / (r_mm * r_mm);
            }
          const uint64_t index = static_cast<uint64_t>(v) * w + u;
          float value = sum / (s * s);
          value += kDetectorMean + kDetectorSigma * Normal(key, kDetector, index);
          (*ir)(u, v) = static_cast<uint16_t>(std::clamp(std::floor(value + 0.5f), 0.f, kMaxCount));
        }
    });
  }

  // ZNCC block matching along rows against the reference, parabola refinement to 1/8 px.
  void Match(const Image<uint16_t>& ir, Image<float>* depth) const {
    const KinectParams& p = c_.params;
    const int w = ir.width(), h = ir.height(), r = p.window_px / 2;
    Image<float> obs(w, h);
    for (size_t i = 0; i < ir.size(); ++i) obs.data()[i] = ir.data()[i];
    Image<float> obs_mean, obs_inv_sd;
    BoxStats(obs, &obs_mean, &obs_inv_sd);
    const int nd = delta_hi_ - delta_lo_ + 1;
    const float n = static_cast<float>((2 * r + 1) * (2 * r + 1));
    const float fb = static_cast<float>(p.FocalBaseline());
    const float sub = static_cast<float>(p.disparity_subpixel);
    const float min_zncc = static_cast<float>(p.speckle_min_zncc), margin = static_cast<float>(p.speckle_min_margin);
    *depth = Image<float>(w, h, 0.f);
    constexpr int kStrip = 32;
    tbb::parallel_for(0, (h + kStrip - 1) / kStrip, [&](int strip) {
      const int v0 = strip * kStrip, v1 = std::min(h, v0 + kStrip);
      const int e0 = std::max(0, v0 - r), e1 = std::min(h, v1 + r);  // rows the windows touch
      const int rows = e1 - e0;
      std::vector<float> prod(static_cast<size_t>(w) * rows), hsum(static_cast<size_t>(w) * rows);
      std::vector<float> score(static_cast<size_t>(w) * (v1 - v0) * nd);
      for (int di = 0; di < nd; ++di) {
        const int delta = delta_lo_ + di;
        for (int y = 0; y < rows; ++y) {
          const float* o = obs.row(e0 + y);
          const float* ref = reference_.row(e0 + y) + ref_x0_ + delta;
          float* pr = prod.data() + static_cast<size_t>(y) * w;
          for (int u = 0; u < w; ++u) pr[u] = o[u] * ref[u];
          float* hs = hsum.data() + static_cast<size_t>(y) * w;
          float run = 0;
          for (int i = -r; i <= r; ++i) run += pr[std::clamp(i, 0, w - 1)];
          for (int u = 0; u < w; ++u) {
            hs[u] = run;
            run += pr[std::min(u + r + 1, w - 1)] - pr[std::max(u - r, 0)];
          }
        }
        for (int v = v0; v < v1; ++v) {
          float* sc = score.data() + (static_cast<size_t>(v - v0) * nd + di) * w;
          std::fill(sc, sc + w, 0.f);
          for (int i = -r; i <= r; ++i) {
            const float* hs = hsum.data() + static_cast<size_t>(std::clamp(v + i, 0, h - 1) - e0) * w;
            for (int u = 0; u < w; ++u) sc[u] += hs[u];
          }
          const float* om = obs_mean.row(v);
          const float* os = obs_inv_sd.row(v);
          const float* rm = ref_mean_.row(v) + ref_x0_ + delta;
          const float* rs = ref_inv_sd_.row(v) + ref_x0_ + delta;
          for (int u = 0; u < w; ++u) sc[u] = (sc[u] / n - om[u] * rm[u]) * os[u] * rs[u];
        }
      }
      for (int v = v0; v < v1; ++v) {
        const float* base = score.data() + static_cast<size_t>(v - v0) * nd * w;
        for (int u = 0; u < w; ++u) {
          int best = -1;
          float best_score = -2.f;
          for (int di = 0; di < nd; ++di)
            if (base[di * w + u] > best_score) best_score = base[di * w + u], best = di;
          if (best <= 0 || best >= nd - 1 || best_score < min_zncc) continue;
          float second = -2.f;
          for (int di = 0; di < nd; ++di)
            if (std::abs(di - best) > 1) second = std::max(second, base[di * w + u]);
          if (best_score - second < margin) continue;  // ambiguous
          // Sub-pixel peak: a Gaussian through the three scores around it (a parabola in
          // log score), less locked to whole pixels than a parabola for peaks this narrow.
          const float sm = std::max(base[(best - 1) * w + u], 1e-3f), sp = std::max(base[(best + 1) * w + u], 1e-3f);
          const float lm = std::log(sm), l0 = std::log(best_score), lp = std::log(sp);
          const float curvature = lm - 2.f * l0 + lp;
          const float offset = curvature < 0.f ? 0.5f * (lm - lp) / curvature : 0.f;
          const float delta = delta_lo_ + best + std::clamp(offset, -0.5f, 0.5f);
          const float d = std::floor((d_ref_ - delta) * sub + 0.5f) / sub;
          if (d <= 0.f) continue;
          const float z = fb / d;
          if (z >= p.depth_min_m && z <= p.depth_max_m) (*depth)(u, v) = z;
        }
      }
    });
  }

  NoiseContext c_;
  Image<float> pattern_;
  int pattern_w_ = 0, pattern_h_ = 0, pattern_x0_ = 0, pattern_y0_ = 0;
  Image<float> reference_, ref_mean_, ref_inv_sd_;
  int ref_w_ = 0, ref_x0_ = 0;
  float d_ref_ = 0;
  int delta_lo_ = 0, delta_hi_ = 0;
  Image<float> dots_;                    // dot intensities before blurring
  mutable Image<float> speckled_dots_;    // this frame's, with speckle
  mutable Image<float> frame_pattern_;    // this frame's blurred pattern
  mutable DepthRender fine_;  // the subsampled ray cast, reused from frame to frame
};

}  // namespace

std::unique_ptr<NoiseModel> MakeSpeckleNoise(const NoiseContext& context) {
  return std::make_unique<SpeckleNoise>(context);
}

}  // namespace kinsim::sim
