// `noise: speckle`: the structured-light mechanism itself (KINECT.md, after Landau, Choo &
// Beling 2016). A fixed pseudo-random dot pattern is cast from the projector; the IR camera's
// image of it is formed with Landau et al.'s intensity, speckle and detector noise and 10-bit
// quantization; disparity comes from 9x9 ZNCC block matching along rows against the pattern's
// image on a reference plane, refined to 1/8 px; weak or ambiguous matches are rejected, and
// so are pixels whose own column of the window is dark where the reference has pattern (the
// projector's shadow). Quantization, edge fattening and holes arise from the matching itself.
//
// Speckle is drawn per pixel of the IR sensor's native grid (1280 x 1024 on the device: the
// 2 x 2 supersampling here) and the image is binned to 640 x 480 for matching, as the device
// bins. Speckle grains are smaller than a native pixel, so Landau et al.'s Gamma(4.54) is the
// intensity of one native pixel.

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/check.h"
#include "sim/noise.h"
#include "sim/quantiles.h"

namespace kinsim::sim {
namespace {

using internal::GammaQuantiles;
using internal::NormalQuantiles;
using internal::Quantiles;
using internal::Uniform;

enum Stream : uint64_t { kSpeckle = 101, kDetector };

constexpr float kLandauGain = 5.90e8f;       // I = gain * pattern * cos / r^2, r in mm
constexpr float kSpeckleShape = 4.54f;       // Gamma shape of the speckle
constexpr float kSpeckleScale = 0.196f;      // Gamma scale
constexpr float kDetectorMean = -0.126f;     // detector noise N(mean, sigma^2), counts
constexpr float kDetectorSigma = 10.4f;
constexpr float kMaxCount = 1023.f;          // 10-bit IR

class SpeckleNoise final : public NoiseModel {
 public:
  explicit SpeckleNoise(const NoiseContext& c) : c_(c), gamma_(GammaQuantiles(kSpeckleShape)), normal_(NormalQuantiles()) {
    KINSIM_DEMAND(c_.scene != nullptr && c_.sensor != nullptr);
    MakePattern();
    MakeReference();
  }
  const char* name() const override { return "speckle"; }

  void Apply(const DepthRender& ideal, Rng& rng, NoisyDepth* out) const override {
    const uint64_t key = rng();
    FormIr(ideal, key, &out->ir);
    Match(out->ir, &out->depth_m);
    out->interference_dropout = Image<uint8_t>();
  }

  void ApplyRgb(Rng& rng, Image<Rgb8>* rgb, double gain) const override {}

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
    BlurDots(dots, &pattern_);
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
  float PatternAt(float x, float y) const {
    const Image<float>& pattern = pattern_;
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
    ColumnSum(reference_, p.window_px / 2, &ref_columns_);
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
    ColumnSum(rows, r, out);
  }

  // Sums over the 2r+1 rows about each pixel (one column of a window), borders clamped.
  static void ColumnSum(const Image<float>& in, int r, Image<float>* out) {
    const int w = in.width(), h = in.height();
    *out = Image<float>(w, h, 0.f);
    tbb::parallel_for(0, h, [&](int v) {
      float* dst = out->row(v);
      for (int i = -r; i <= r; ++i) {
        const float* src = in.row(std::clamp(v + i, 0, h - 1));
        for (int u = 0; u < w; ++u) dst[u] += src[u];
      }
    });
  }

  // Landau et al.'s intensity without speckle at native pixel (su, sv) of `hits` (intrinsics k),
  // whose surface lies at depth z: 0 where it faces away from the projector.
  float Signal(const DepthRender& hits, const PinholeCamera& k, int su, int sv, float z) const {
    const KinectParams& p = c_.params;
    const float b = static_cast<float>(p.baseline_m);
    const Eigen::Vector3f pt((su - static_cast<float>(k.cx)) / static_cast<float>(k.fx) * z,
                             (sv - static_cast<float>(k.cy)) / static_cast<float>(k.fy) * z, z);
    const Eigen::Vector3f to_proj = Eigen::Vector3f(b, 0, 0) - pt;
    const float r = to_proj.norm();
    const float cos_l = hits.normal_camera(su, sv).dot(to_proj) / r;
    if (cos_l <= 0.f) return 0.f;
    // Projector pixel coordinates of the point (projector = IR camera moved by +b).
    const float xp = static_cast<float>(p.depth.fx) * (pt.x() - b) / z + static_cast<float>(p.depth.cx);
    const float yp = static_cast<float>(p.depth.fy) * pt.y() / z + static_cast<float>(p.depth.cy);
    const float r_mm = 1000.f * r;
    return kLandauGain * c_.ir_reflectance[hits.label(su, sv)] * PatternAt(xp, yp) * cos_l / (r_mm * r_mm);
  }

  // IR image formation: rays on the sensor's native grid, the pattern at each surface point's
  // projector coordinates, Landau et al.'s intensity, speckle and detector noise per native
  // pixel in 10 bits, then binned to the matching grid.
  void FormIr(const DepthRender& ideal, uint64_t key, Image<uint16_t>* ir) const {
    const KinectParams& p = c_.params;
    const int w = p.depth.width, h = p.depth.height, s = p.speckle_supersample;
    // The IR camera's intrinsics on the s-times finer grid (pixel centres kept in place).
    const PinholeCamera k = p.depth.Supersampled(s);
    const DepthRender* hits = &ideal;
    if (s > 1) {
      SensorSpec fine = *c_.sensor;
      fine.params.depth = k;
      c_.scene->Render(fine, &fine_);
      hits = &fine_;
    }
    *ir = Image<uint16_t>(w, h, 0);
    tbb::parallel_for(tbb::blocked_range<int>(0, h, 4), [&](const tbb::blocked_range<int>& rows) {
      for (int v = rows.begin(); v < rows.end(); ++v)
        for (int u = 0; u < w; ++u) {
          float sum = 0;
          for (int j = 0; j < s; ++j)
            for (int i = 0; i < s; ++i) {
              const int su = u * s + i, sv = v * s + j;
              const uint64_t native = static_cast<uint64_t>(sv) * k.width + su;
              float value = kDetectorMean + kDetectorSigma * normal_(Uniform(key, kDetector, native));
              const float z = hits->depth_m(su, sv);  // 0 also where the projector is shadowed
              if (z > 0.f) value += Signal(*hits, k, su, sv, z) * kSpeckleScale * gamma_(Uniform(key, kSpeckle, native));
              sum += std::clamp(std::floor(value + 0.5f), 0.f, kMaxCount);  // the native pixel's 10 bits
            }
          (*ir)(u, v) = static_cast<uint16_t>(std::floor(sum / (s * s) + 0.5f));
        }
    });
  }

  // ZNCC block matching along rows against the reference, parabola refinement to 1/8 px.
  void Match(const Image<uint16_t>& ir, Image<float>* depth) const {
    const KinectParams& p = c_.params;
    const int w = ir.width(), h = ir.height(), r = p.window_px / 2;
    Image<float> obs(w, h);
    for (size_t i = 0; i < ir.size(); ++i) obs.data()[i] = ir.data()[i];
    Image<float> obs_mean, obs_inv_sd, obs_columns;
    BoxStats(obs, &obs_mean, &obs_inv_sd);
    ColumnSum(obs, r, &obs_columns);
    const float min_lit = static_cast<float>(p.speckle_min_lit);
    const int nd = delta_hi_ - delta_lo_ + 1;
    const float n = static_cast<float>((2 * r + 1) * (2 * r + 1));
    const float fb = static_cast<float>(p.FocalBaseline());
    const float sub = static_cast<float>(p.disparity_subpixel);
    const float min_zncc = static_cast<float>(p.speckle_min_zncc), margin = static_cast<float>(p.speckle_min_margin);
    *depth = Image<float>(w, h, 0.f);
    // Strips of rows over TBB. Per shift, the products obs x reference are summed down the
    // window's rows incrementally from row to row, then across its columns; every inner loop
    // runs along a row with no carried dependency, so it vectorizes.
    constexpr int kStrip = 32;
    const int pw = w + 2 * r;  // a row with r columns of border on each side
    tbb::parallel_for(0, (h + kStrip - 1) / kStrip, [&](int strip) {
      const int v0 = strip * kStrip, v1 = std::min(h, v0 + kStrip);
      std::vector<float> columns(static_cast<size_t>(nd) * pw);  // per shift: sums over the window's rows
      std::vector<float> score(static_cast<size_t>(nd) * w);     // this row's ZNCC per shift
      std::vector<float> best_score(w), second(w);
      std::vector<int> best(w);
      auto row = [h](int y) { return std::clamp(y, 0, h - 1); };
      for (int v = v0; v < v1; ++v) {
        const float* om = obs_mean.row(v);
        const float* os = obs_inv_sd.row(v);
        for (int di = 0; di < nd; ++di) {
          const int shift = ref_x0_ + delta_lo_ + di;
          float* col = columns.data() + static_cast<size_t>(di) * pw + r;
          if (v == v0) {
            std::fill(col, col + w, 0.f);
            for (int i = -r; i <= r; ++i) AddProducts(obs.row(row(v + i)), reference_.row(row(v + i)) + shift, 1.f, w, col);
          } else {
            AddProducts(obs.row(row(v + r)), reference_.row(row(v + r)) + shift, 1.f, w, col);
            AddProducts(obs.row(row(v - r - 1)), reference_.row(row(v - r - 1)) + shift, -1.f, w, col);
          }
          for (int i = 1; i <= r; ++i) col[-i] = col[0], col[w - 1 + i] = col[w - 1];  // borders replicated
          float* __restrict sc = score.data() + static_cast<size_t>(di) * w;
          const float* rm = ref_mean_.row(v) + shift;
          const float* rs = ref_inv_sd_.row(v) + shift;
          for (int u = 0; u < w; ++u) sc[u] = 0.f;
          for (int i = -r; i <= r; ++i)
            for (int u = 0; u < w; ++u) sc[u] += col[u + i];
          for (int u = 0; u < w; ++u) sc[u] = (sc[u] / n - om[u] * rm[u]) * os[u] * rs[u];
        }
        // The best shift per pixel, then the best outside +-1 of it.
        std::fill(best_score.begin(), best_score.end(), -2.f);
        std::fill(best.begin(), best.end(), 0);
        for (int di = 0; di < nd; ++di) {
          const float* sc = score.data() + static_cast<size_t>(di) * w;
          for (int u = 0; u < w; ++u) {
            const bool better = sc[u] > best_score[u];
            best_score[u] = better ? sc[u] : best_score[u];
            best[u] = better ? di : best[u];
          }
        }
        std::fill(second.begin(), second.end(), -2.f);
        for (int di = 0; di < nd; ++di) {
          const float* sc = score.data() + static_cast<size_t>(di) * w;
          for (int u = 0; u < w; ++u) second[u] = std::abs(di - best[u]) > 1 ? std::max(second[u], sc[u]) : second[u];
        }
        for (int u = 0; u < w; ++u) {
          const int b = best[u];
          if (b <= 0 || b >= nd - 1 || best_score[u] < min_zncc) continue;
          if (best_score[u] - second[u] < margin) continue;  // ambiguous
          if (!OwnColumnLit(obs_columns.row(v), ref_columns_.row(v) + ref_x0_ + delta_lo_ + b, u, r, w, min_lit)) continue;
          // Sub-pixel peak: a Gaussian through the three scores around it (a parabola in
          // log score), less locked to whole pixels than a parabola for peaks this narrow.
          const float sm = std::max(score[static_cast<size_t>(b - 1) * w + u], 1e-3f);
          const float sp = std::max(score[static_cast<size_t>(b + 1) * w + u], 1e-3f);
          const float lm = std::log(sm), l0 = std::log(best_score[u]), lp = std::log(sp);
          const float curvature = lm - 2.f * l0 + lp;
          const float offset = curvature < 0.f ? 0.5f * (lm - lp) / curvature : 0.f;
          const float delta = delta_lo_ + b + std::clamp(offset, -0.5f, 0.5f);
          const float d = std::floor((d_ref_ - delta) * sub + 0.5f) / sub;
          if (d <= 0.f) continue;
          const float z = fb / d;
          if (z >= p.depth_min_m && z <= p.depth_max_m) (*depth)(u, v) = z;
        }
      }
    });
  }

  // col[u] += sign * obs[u] * ref[u] over a row of w pixels.
  static void AddProducts(const float* __restrict obs, const float* __restrict ref, float sign, int w, float* __restrict col) {
    for (int u = 0; u < w; ++u) col[u] += sign * obs[u] * ref[u];
  }

  // Whether pixel u's own column of its window is lit: its IR over the column, relative to the
  // matched reference's, is at least `min_lit` of the brightest column's in the window. A
  // window straddling the projector's shadow matches the pattern beside it; this keeps the
  // pixels whose own ray lands in the shadow dark, so the band keeps its geometric width.
  static bool OwnColumnLit(const float* obs, const float* ref, int u, int r, int w, float min_lit) {
    constexpr float kTiny = 1e-3f;
    const float own = ref[u] > kTiny ? obs[u] / ref[u] : 0.f;
    float brightest = own;
    for (int c = std::max(u - r, 0); c <= std::min(u + r, w - 1); ++c)
      if (ref[c] > kTiny) brightest = std::max(brightest, obs[c] / ref[c]);
    return own > 0.f && own >= min_lit * brightest;
  }

  NoiseContext c_;
  Image<float> pattern_;
  int pattern_w_ = 0, pattern_h_ = 0, pattern_x0_ = 0, pattern_y0_ = 0;
  Image<float> reference_, ref_mean_, ref_inv_sd_, ref_columns_;
  int ref_w_ = 0, ref_x0_ = 0;
  float d_ref_ = 0;
  int delta_lo_ = 0, delta_hi_ = 0;
  Quantiles gamma_, normal_;  // Gamma(4.54, 1) and N(0, 1)
  mutable DepthRender fine_;  // the subsampled ray cast, reused from frame to frame
};

}  // namespace

std::unique_ptr<NoiseModel> MakeSpeckleNoise(const NoiseContext& context) {
  return std::make_unique<SpeckleNoise>(context);
}

}  // namespace kinsim::sim
