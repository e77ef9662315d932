#include "sim/noise.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <tuple>
#include <utility>

#include "core/check.h"
#include "sim/quantiles.h"

namespace kinsim::sim {

std::unique_ptr<NoiseModel> MakeSpeckleNoise(const NoiseContext& context);  // noise_speckle.cc

namespace internal {
float Normal(uint64_t key, uint64_t stream, uint64_t index) {
  const float u1 = Uniform(key, stream, 2 * index), u2 = Uniform(key, stream, 2 * index + 1);
  return std::sqrt(-2.0f * std::log(u1)) * std::cos(6.2831853f * u2);
}
}  // namespace internal

namespace {

using internal::Normal;
using internal::Uniform;

// Streams of the counter-based generator, one per kind of draw.
enum Stream : uint64_t { kLateralU = 1, kLateralV, kAxial, kInterference, kInterferenceNoise, kRgb };

// dst[i] += src[i] and dst[i] |= src[i] over n elements, as free functions so that the loop
// sees only its own locals and vectorizes.
void AddInto(int* __restrict dst, const int* __restrict src, int n) {
  for (int i = 0; i < n; ++i) dst[i] += src[i];
}
void OrInto(uint8_t* __restrict dst, const uint8_t* __restrict src, int n) {
  for (int i = 0; i < n; ++i) dst[i] |= src[i];
}

/// out[i] = table[index[i]] over n elements, vectorized (AVX2 gathers).
void GatherRow(const float* __restrict table, const uint16_t* __restrict index, int n, float* __restrict out) {
  for (int i = 0; i < n; ++i) out[i] = table[static_cast<int>(index[i])];
}

/// dst[i] += src[i] over n elements (bytes into ints), vectorized.
void AddBytesInto(int* __restrict dst, const uint8_t* __restrict src, int n) {
  for (int i = 0; i < n; ++i) dst[i] += src[i];
}

/// Marks the pixels of a row whose valid depth differs from the next pixel's along the row or
/// below it (other rows' `below`): validity changes, or a step of more than 3 %. Invalid
/// pixels count as depth 0; the last pixel of the row has no right neighbour.
void EdgeRow(const float* __restrict depth, const uint8_t* __restrict valid, const float* __restrict below_depth,
             const uint8_t* __restrict below_valid, int n, uint8_t* __restrict edge) {
  auto differs = [](float z, float zz) { return ((z > 0.f) != (zz > 0.f)) | (std::abs(z - zz) > 0.03f * std::max(z, zz)); };
  // Depths are finite, so masking by multiplication is exact and keeps the loads unconditional.
  auto masked = [](float z, uint8_t ok) { return z * static_cast<float>(ok != 0); };
  for (int u = 0; u + 1 < n; ++u) {
    const float z = masked(depth[u], valid[u]);
    edge[u] = differs(z, masked(depth[u + 1], valid[u + 1])) | differs(z, masked(below_depth[u], below_valid[u]));
  }
  if (n > 0) {
    const float z = masked(depth[n - 1], valid[n - 1]);
    edge[n - 1] = differs(z, masked(below_depth[n - 1], below_valid[n - 1]));
  }
}

/// Unit-variance uniform noise sqrt(12) (U - 1/2) for n consecutive counter indices from
/// `first`: the same draws as Uniform, in a loop that vectorizes.
void UniformRow(uint64_t key, uint64_t stream, uint64_t first, int n, float* __restrict out) {
  for (int u = 0; u < n; ++u) out[u] = 3.4641016f * (Uniform(key, stream, first + static_cast<uint64_t>(u)) - 0.5f);
}

/// One row's inputs to LitRow.
struct LitRowIn {
  const float *depth, *normals, *rho;  // normals: x, y, z per pixel
  float y, baseline, fx, cx, ir_min, cos_max;  // y: the row's (v - cy) / fy
};

/// Steps 2 and 3 for a row of n pixels: the cosine of the view angle, the IR return
/// rho cos(theta_p) / r_p^2 and whether the pixel is lit (a surface, enough IR, not grazing).
/// Branch-free with restrict pointers, so that it vectorizes: pixels without a surface compute
/// garbage (their normal is zero, so nothing divides by zero) and are masked out.
void LitRow(const LitRowIn& in, int n, float* __restrict cos_view, float* __restrict i_own, uint8_t* __restrict lit) {
  const float* __restrict depth = in.depth;
  const float* __restrict normals = in.normals;
  const float* __restrict rho = in.rho;
  const float y = in.y, b = in.baseline, fx = in.fx, cx = in.cx, ir_min = in.ir_min, cos_max = in.cos_max;
  for (int u = 0; u < n; ++u) {
    const float z = depth[u];
    const float x = (u - cx) / fx;
    const float nx = normals[3 * u], ny = normals[3 * u + 1], nz = normals[3 * u + 2];
    const float cv = -(nx * x + ny * y + nz) / std::sqrt(x * x + y * y + 1.f);
    const float px = b - z * x, py = -z * y, pz = -z;  // surface point to projector
    const float rp2 = px * px + py * py + pz * pz;
    const float cp = nx * px + ny * py + nz * pz;
    const float intensity = rho[u] * std::max(cp, 0.f) / (rp2 * std::sqrt(rp2));
    cos_view[u] = cv;
    i_own[u] = intensity;
    lit[u] = (z > 0.f) & (intensity >= ir_min) & (cv >= cos_max);
  }
}

/// acos(x) for x in [0, 1] to about 2e-8 rad (Abramowitz and Stegun 4.4.46): a polynomial, so
/// that loops calling it vectorize.
inline float AcosUnit(float x) {
  const float p = -0.0012624911f;
  float a = p * x + 0.0066700901f;
  a = a * x - 0.0170881256f;
  a = a * x + 0.0308918810f;
  a = a * x - 0.0501743046f;
  a = a * x + 0.0889789874f;
  a = a * x - 0.2145988016f;
  a = a * x + 1.5707963050f;
  return std::sqrt(std::max(0.f, 1.f - x)) * a;
}

/// exp(x) in float for x clamped to [-4, 4], to about 5e-6 relative: (1 + y + ... + y^5/120)^16
/// with y = x / 16, so that loops calling it vectorize and give the same bits on every x86-64
/// (libm's exp picks an FMA or a plain kernel by the CPU).
inline float ExpSmall(float x) {
  const float y = std::clamp(x, -4.f, 4.f) * 0.0625f;
  float p = 1.f + y * (1.f / 5.f);
  p = 1.f + y * (1.f / 4.f) * p;
  p = 1.f + y * (1.f / 3.f) * p;
  p = 1.f + y * (1.f / 2.f) * p;
  p = 1.f + y * p;
  p *= p;
  p *= p;
  p *= p;
  return p * p;
}

/// Herrera et al.'s distortion of the disparity d (px) by the pattern value `pattern` (px at d_ref).
inline float Distorted(float d, float pattern, float kappa, float d_ref) { return d + pattern * ExpSmall(kappa * (d - d_ref)); }

/// Nguyen's sigma_z(z, theta) in float from cos(theta), as AxialSigma: s0 + s2 (z - 0.4)^2, plus
/// s_theta / sqrt(z) theta^2 / (pi/2 - theta)^2 beyond 60 deg.
inline float SigmaZ(float z, float cos_view, float s0, float s2, float s_theta) {
  const float dz = z - 0.4f;
  const float theta = std::min(AcosUnit(std::clamp(cos_view, 0.f, 1.f)), 1.5697963f);  // pi/2 - 1e-3
  const float rest = 1.5707963f - theta;
  const float grazing = s_theta / std::sqrt(z) * theta * theta / (rest * rest);
  return s0 + s2 * dz * dz + (cos_view < 0.5f ? grazing : 0.f);
}

/// One row's inputs to AxialNoiseRow.
struct AxialRow {
  const float *depth, *cos_view, *bias_a, *bias_b, *bias_c, *distortion, *field;
  const uint8_t* valid;
  float kappa, d_ref;  // the distortion's growth with disparity (1/px) and its reference disparity (px)
};

/// Steps 7 and 5 for a row of n pixels, vectorized: the depth with the device bias and
/// distortion (zeros without), disparity noise sigma_n * field (Nguyen's sigma_z, the
/// quantization's share taken out), rounded to 1/sub px; 0 where not valid. A free function with restrict pointers and no branch, so that
/// it vectorizes.
void AxialNoiseRow(const AxialRow& in, int n, float fb, float s0, float s2, float s_theta, float q_var, float sub,
                   float* __restrict out) {
  const float* __restrict depth = in.depth;
  const float* __restrict ba = in.bias_a;
  const float* __restrict bb = in.bias_b;
  const float* __restrict bc = in.bias_c;
  const float* __restrict distortion = in.distortion;
  const float kappa = in.kappa, d_ref = in.d_ref;
  const float* __restrict field = in.field;
  const float* __restrict cos_view = in.cos_view;
  const uint8_t* __restrict valid = in.valid;
  for (int u = 0; u < n; ++u) {
    const float z = depth[u];
    const float zb = z + (ba[u] * z + bb[u]) * z + bc[u];
    const float sigma_d = SigmaZ(z, cos_view[u], s0, s2, s_theta) * fb / (z * z);
    const float sigma_n = std::sqrt(std::max(0.f, sigma_d * sigma_d - q_var));
    const float d = Distorted(fb / zb, distortion[u], kappa, d_ref) + sigma_n * field[u];
    const float dq = std::floor(d * sub + 0.5f) / sub;  // round half up; d > 0
    const float measured = fb / dq;
    // Range limits apply to the true depth (the ideal render), not to the noisy one.
    out[u] = (valid[u] != 0) & (dq > 0.f) ? measured : 0.f;
  }
}

/// Sizes `image` to w x h and zeroes it, reusing its memory from the last frame.
template <typename T>
void Reset(Image<T>* image, int w, int h) {
  if (image->width() != w || image->height() != h) *image = Image<T>(w, h);
  else image->Fill(T());
}

template <typename F>
void ForRows(int height, F&& f) {
  tbb::parallel_for(tbb::blocked_range<int>(0, height, 8), [&](const tbb::blocked_range<int>& r) {
    for (int v = r.begin(); v < r.end(); ++v) f(v);
  });
}

/// `noise: ideal`: the exact ray-cast depth with range limits and projector shadow, as rendered.
class IdealNoise final : public NoiseModel {
 public:
  const char* name() const override { return "ideal"; }
  void Apply(const DepthRender& ideal, Rng&, NoisyDepth* out) const override {
    out->depth_m = ideal.depth_m;
    out->interference_dropout = Image<uint8_t>();
  }
};

/// A smooth random field over the image: a sum of low-frequency plane waves with random
/// directions, phases and amplitudes, normalized to unit RMS.
Image<float> SmoothField(int width, int height, Rng& rng) {
  constexpr int kWaves = 8;
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  double kx[kWaves], ky[kWaves], phase[kWaves], amp[kWaves];
  const double scale = 2 * M_PI / std::max(width, height);
  for (int i = 0; i < kWaves; ++i) {
    const double cycles = 0.3 + 1.7 * uniform(rng), angle = 2 * M_PI * uniform(rng);
    kx[i] = scale * cycles * std::cos(angle);
    ky[i] = scale * cycles * std::sin(angle);
    phase[i] = 2 * M_PI * uniform(rng);
    amp[i] = normal(rng);
  }
  Image<float> f(width, height);
  double sum2 = 0;
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      double x = 0;
      for (int i = 0; i < kWaves; ++i) x += amp[i] * std::cos(kx[i] * u + ky[i] * v + phase[i]);
      f(u, v) = static_cast<float>(x);
      sum2 += x * x;
    }
  const float inv_rms = static_cast<float>(1.0 / std::sqrt(std::max(sum2 / f.size(), 1e-30)));
  for (size_t i = 0; i < f.size(); ++i) f.data()[i] *= inv_rms;
  return f;
}

/// Separable Gaussian blur of `in` (sigma px), borders mirrored, over TBB rows.
void GaussianBlur(const Image<float>& in, double sigma, Image<float>* tmp_image, Image<float>* out) {
  const int w = in.width(), h = in.height(), r = static_cast<int>(std::ceil(3 * sigma));
  std::vector<float> k(2 * r + 1);
  double sum = 0;
  for (int i = -r; i <= r; ++i) sum += k[i + r] = static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)));
  for (float& x : k) x = static_cast<float>(x / sum);
  auto mirror = [](int i, int n) { return i < 0 ? std::min(-i, n - 1) : (i >= n ? std::max(2 * n - 2 - i, 0) : i); };
  Image<float>& tmp = *tmp_image;
  ForRows(h, [&](int v) {
    const float* __restrict src = in.row(v);
    float* __restrict dst = tmp.row(v);
    // Interior: taps outermost, so that the inner loop runs along the row (vectorized).
    for (int u = r; u < w - r; ++u) dst[u] = 0.f;
    for (int i = -r; i <= r; ++i) {
      const float kk = k[i + r];
      for (int u = r; u < w - r; ++u) dst[u] += kk * src[u + i];
    }
    for (int u = 0; u < w; ++u) {
      if (u == r && w - r > r) u = w - r;  // skip the interior
      float acc = 0;
      for (int i = -r; i <= r; ++i) acc += k[i + r] * src[mirror(u + i, w)];
      dst[u] = acc;
    }
  });
  ForRows(h, [&](int v) {
    float* __restrict dst = out->row(v);
    for (int u = 0; u < w; ++u) dst[u] = 0;
    for (int i = -r; i <= r; ++i) {
      const float* __restrict src = tmp.row(mirror(v + i, h));
      const float kk = k[i + r];
      for (int u = 0; u < w; ++u) dst[u] += kk * src[u];
    }
  });
}

/// `noise: statistical`: KINECT.md's model, steps 1-8 (see there; parameters in KinectParams).
/// One deviation of order: the per-device bias is added to the true depth before the
/// disparity noise and quantization (the device's error lives in its disparity-to-depth
/// mapping), so that measured depths stay on the 1/8-px disparity grid.
class StatisticalNoise final : public NoiseModel {
 public:
  explicit StatisticalNoise(const NoiseContext& c) : c_(c), normal_(internal::NormalQuantiles()) {
    if (c_.params.bias || c_.params.distortion) bias_ = DepthBias::Shared(c_.params, c_.device_seed);
  }
  const char* name() const override { return "statistical"; }
  bool NeedsOtherProjectors() const override { return true; }

  void Apply(const DepthRender& ideal, Rng& rng, NoisyDepth* out) const override {
    const KinectParams& p = c_.params;
    const PinholeCamera& k = p.depth;
    const int w = k.width, h = k.height;
    const uint64_t key = rng();
    const float fb = static_cast<float>(p.FocalBaseline());
    const float b = static_cast<float>(p.baseline_m);
    const float cos_max = static_cast<float>(std::cos(p.theta_max_deg * M_PI / 180));
    const float ir_min = static_cast<float>(p.ir_min);
    const float fx = static_cast<float>(k.fx), fy = static_cast<float>(k.fy);
    const float cx = static_cast<float>(k.cx), cy = static_cast<float>(k.cy);
    auto ray = [&](int u, int v) { return Eigen::Vector3f((u - cx) / fx, (v - cy) / fy, 1.f); };
    Scratch& t = scratch_;
    t.Resize(w, h);

    // Loops below work on row pointers with scalars copied into locals: a store through a
    // uint8_t* or int* may alias anything reached by reference, which would otherwise force
    // reloads on every pixel and stop vectorization.

    // Steps 1-3: shadow (already in the ideal depth), IR return, incidence; and the row sums
    // of lit pixels over the correlation window's width.
    const int half = p.window_px / 2;
    const float* reflectance = c_.ir_reflectance.data();
    ForRows(h, [&, b, fx, fy, cx, cy, ir_min, cos_max, half](int v) {
      const int w = k.width;  // a local: the stores below through uint8_t* may alias the closure
      const float* depth = ideal.depth_m.row(v);
      const float* normals = ideal.normal_camera.row(v)->data();  // x, y, z per pixel
      const uint16_t* label = ideal.label.row(v);
      uint8_t* lit = t.lit.row(v);
      float* cos_view = t.cos_view.row(v);
      float* i_own = t.i_own.row(v);
      float* rho = t.rho.data() + static_cast<size_t>(v) * w;
      GatherRow(reflectance, label, w, rho);
      LitRow(LitRowIn{depth, normals, rho, (v - cy) / fy, b, fx, cx, ir_min, cos_max}, w, cos_view, i_own, lit);
      int* row = t.row_count.data() + static_cast<size_t>(v) * w;
      std::fill(row, row + w, 0);
      for (int k = -half; k <= half; ++k) {  // shifted copies added: vectorized, unlike a running sum
        const int lo = std::max(0, -k), hi = std::min(w, w - k);
        AddBytesInto(row + lo, lit + lo + k, hi - lo);
      }
    });

    // Step 6, window validity: a pixel needs enough lit pixels in its correlation window
    // (near the image border, the part of the window inside it).
    const int need = static_cast<int>(std::ceil(p.window_valid_fraction * p.window_px * p.window_px));
    const int full = p.window_px * p.window_px;
    ForRows(h, [&, h, half, need, full](int v) {
      const int w = k.width;  // a local, as above
      const int v0 = std::max(0, v - half), v1 = std::min(h, v + half + 1);
      int* __restrict count = t.window_count.data() + static_cast<size_t>(v) * w;
      std::fill(count, count + w, 0);
      for (int vv = v0; vv < v1; ++vv) {
        const int* __restrict row = t.row_count.data() + static_cast<size_t>(vv) * w;
        AddInto(count, row, w);
      }
      const uint8_t* __restrict lit = t.lit.row(v);
      uint8_t* __restrict valid = t.valid.row(v);
      const int rows = v1 - v0;
      for (int u = 0; u < w; ++u) {
        const int area = (std::min(w, u + half + 1) - std::max(0, u - half)) * rows;
        valid[u] = (lit[u] != 0) & (count[u] * full >= need * area);
      }
    });

    // Edges: pixels within reach of a depth or validity discontinuity. Only there do the
    // lateral jitter and the window's edge fattening change anything. Marked, then dilated
    // along the row here and across rows in the last pass.
    const int reach = std::max(2, p.edge_fatten_px);  // also the lateral jitter clamp (2.5 sigma_L)
    ForRows(h, [&, w, h, reach](int v) {
      const float* depth = ideal.depth_m.row(v);
      const float* depth_below = ideal.depth_m.row(std::min(v + 1, h - 1));
      const uint8_t* valid = t.valid.row(v);
      const uint8_t* valid_below = t.valid.row(std::min(v + 1, h - 1));
      uint8_t* __restrict edge = t.edge.row(v);
      // Past the image border there is no neighbour: a pixel is compared with itself (no edge).
      EdgeRow(depth, valid, v + 1 < h ? depth_below : depth, v + 1 < h ? valid_below : valid, w, edge);
      uint8_t* __restrict dilated = t.edge_tmp.row(v);
      std::fill(dilated, dilated + w, 0);
      for (int k = -reach; k <= reach; ++k) {
        const int lo = std::max(0, -k), hi = std::min(w, w - k);
        OrInto(dilated + lo, edge + lo + k, hi - lo);
      }
    });
    CorrelatedField(w, h, key, &t);

    // Steps 4 (lateral), 6 (edge fattening), 7 (bias), 5 (axial noise in disparity,
    // quantized) and 8 (interference), per pixel.
    const bool interference = !ideal.ir_other.empty();
    Reset(&out->depth_m, w, h);
    Reset(&out->interference_dropout, w, h);
    const float sub = static_cast<float>(p.disparity_subpixel);
    const float q_var = 1.f / (12.f * sub * sub);
    const float alpha = static_cast<float>(p.interference_alpha);
    const float s0 = static_cast<float>(p.axial_sigma0_m), s2 = static_cast<float>(p.axial_sigma2_m);
    const float s_theta = static_cast<float>(p.axial_theta_m);
    const float noise_px = static_cast<float>(p.interference_noise_px);
    const bool has_bias = bias_ != nullptr;
    const bool has_distortion = has_bias && !bias_->distortion.empty();
    const float kappa = has_distortion ? bias_->kappa : 0.f, d_ref = has_distortion ? bias_->d_ref_px : 0.f;
    ForRows(h, [&, w, h, reach, sub, q_var, alpha, s0, s2, s_theta, fb, noise_px, interference, has_bias, has_distortion,
                kappa, d_ref, key](int v) {
      uint8_t* __restrict near_edge = t.near_edge.row(v);
      std::fill(near_edge, near_edge + w, 0);
      for (int vv = std::max(0, v - reach); vv <= std::min(h - 1, v + reach); ++vv) {
        OrInto(near_edge, t.edge_tmp.row(vv), w);
      }
      const uint8_t* valid = t.valid.row(v);
      const float* depth = ideal.depth_m.row(v);
      const float* cos_view = t.cos_view.row(v);
      const float* field = t.field.row(v);
      const float* ba = has_bias ? bias_->a.row(v) : nullptr;
      const float* bb = has_bias ? bias_->b.row(v) : nullptr;
      const float* bc = has_bias ? bias_->c.row(v) : nullptr;
      const float* dist = has_distortion ? bias_->distortion.row(v) : t.zeros.data();
      float* out_depth = out->depth_m.row(v);
      if (!has_bias) ba = bb = bc = t.zeros.data();
      // The common pixel in one vectorized pass: away from edges, viewed at up to 60 deg, not
      // lit by another projector. The rest are done again, one by one, below.
      AxialNoiseRow(AxialRow{depth, cos_view, ba, bb, bc, dist, field, valid, kappa, d_ref}, w, fb, s0, s2, s_theta, q_var, sub,
                    out_depth);
      for (int u = 0; u < w; ++u) {
        if (!valid[u]) continue;
        const bool other = interference && ideal.ir_other(u, v) > 0.f;
        if (!near_edge[u] && !other) continue;
        out_depth[u] = 0.f;
        const uint64_t index = static_cast<uint64_t>(v) * w + u;
        float z = depth[u];
        if (near_edge[u]) {
          z = EdgeDepth(ideal, t, u, v, key, index, reach, ray);
          if (z <= 0.f) continue;  // the jitter fell into a hole: its edge moved here
        }
        float extra_sigma = 0.f;
        if (other) {
          const float ratio = ideal.ir_other(u, v) / std::max(t.i_own(u, v), 1e-12f);
          if (Uniform(key, kInterference, index) < 1.f - std::exp(-alpha * ratio)) {
            out->interference_dropout(u, v) = 1;
            continue;
          }
          extra_sigma = noise_px * std::min(ratio, 4.f);
        }
        const float zb = has_bias ? z + (ba[u] * z + bb[u]) * z + bc[u] : z;
        const float sigma_d = SigmaZ(z, cos_view[u], s0, s2, s_theta) * fb / (z * z);
        const float sigma_n = std::sqrt(std::max(0.f, sigma_d * sigma_d - q_var));
        float d = Distorted(fb / zb, dist[u], kappa, d_ref) + sigma_n * field[u];
        if (extra_sigma > 0.f) d += extra_sigma * Normal(key, kInterferenceNoise, index);
        const float dq = std::floor(d * sub + 0.5f) / sub;
        if (dq > 0.f) out_depth[u] = fb / dq;
      }
    });
  }

  void ApplyRgb(Rng& rng, Image<Rgb8>* rgb, double gain) const override {
    const uint64_t key = rng();
    const float sigma = static_cast<float>(c_.params.rgb_noise_sigma * gain * 255.0);
    if (sigma <= 0.f) return;
    const int w = rgb->width();
    ForRows(rgb->height(), [&](int v) {
      Rgb8* row = rgb->row(v);
      for (int u = 0; u < w; ++u) {
        const uint64_t index = 3 * (static_cast<uint64_t>(v) * w + u);
        uint8_t* ch[3] = {&row[u].r, &row[u].g, &row[u].b};
        for (int c = 0; c < 3; ++c) {
          const float x = *ch[c] + sigma * Normal(key, kRgb, index + c);
          *ch[c] = static_cast<uint8_t>(std::clamp(std::nearbyint(x), 0.f, 255.f));
        }
      }
    });
  }

 private:
  // Scratch images reused from frame to frame (one model serves one sensor, one frame at a time).
  struct Scratch {
    Image<uint8_t> lit, valid, edge, edge_tmp, near_edge;
    Image<float> cos_view, i_own, white, blur_tmp, field;
    std::vector<int> row_count, window_count;
    std::vector<float> zeros;  // a row of zero bias, for devices without one
    std::vector<float> rho;    // each pixel's IR reflectance
    void Resize(int w, int h) {
      if (lit.width() == w && lit.height() == h) return;
      zeros.assign(w, 0.f);
      rho.assign(static_cast<size_t>(w) * h, 0.f);
      for (auto* m : {&lit, &valid, &edge, &edge_tmp, &near_edge}) *m = Image<uint8_t>(w, h);
      for (auto* m : {&cos_view, &i_own, &white, &blur_tmp, &field}) *m = Image<float>(w, h);
      row_count.assign(static_cast<size_t>(w) * h, 0);
      window_count.assign(static_cast<size_t>(w) * h, 0);
    }
  };

  // The depth an edge pixel's correlation window locks onto: a nearer surface within
  // edge_fatten_px wins the match (fattening), sampled at a position jittered by sigma_L
  // (lateral noise) and extended along its tangent plane to this pixel's ray; 0 = no return.
  template <typename Ray>
  float EdgeDepth(const DepthRender& ideal, const Scratch& t, int u, int v, uint64_t key, uint64_t index,
                  int reach, const Ray& ray) const {
    const KinectParams& p = c_.params;
    const int w = t.valid.width(), h = t.valid.height();
    // The nearest valid surface within edge_fatten_px wins when it is more than 3 % nearer than
    // this pixel's own. Each row's minimum is its own dependency chain, so the rows overlap.
    const int f = p.edge_fatten_px;
    const int u0 = std::max(0, u - f), u1 = std::min(w - 1, u + f);
    const int v0 = std::max(0, v - f), v1 = std::min(h - 1, v + f);
    constexpr float kFar = std::numeric_limits<float>::infinity();
    float nearest = kFar;
    for (int vv = v0; vv <= v1; ++vv) {
      const uint8_t* valid = t.valid.row(vv);
      const float* depth = ideal.depth_m.row(vv);
      float row_min = kFar;
      for (int uu = u0; uu <= u1; ++uu) row_min = std::min(row_min, valid[uu] ? depth[uu] : kFar);
      nearest = std::min(nearest, row_min);
    }
    int best_u = u, best_v = v;
    if (nearest < 0.97f * ideal.depth_m(u, v)) {
      for (int vv = v0; vv <= v1 && best_v == v && best_u == u; ++vv)
        for (int uu = u0; uu <= u1; ++uu)
          if (t.valid(uu, vv) && ideal.depth_m(uu, vv) == nearest) {
            best_u = uu, best_v = vv;
            break;
          }
    }
    const float th = AcosUnit(std::clamp(t.cos_view(u, v), 0.f, 1.f));
    const float sigma_l = static_cast<float>(p.lateral_sigma_px) +
                          static_cast<float>(p.lateral_theta_px) * th / (1.5707963f - std::min(th, 1.55f));
    const float lim = static_cast<float>(reach);
    const float du = sigma_l * normal_(Uniform(key, kLateralU, index)), dv = sigma_l * normal_(Uniform(key, kLateralV, index));
    const int ju = best_u + static_cast<int>(std::floor(std::clamp(du, -lim, lim) + 0.5f));
    const int jv = best_v + static_cast<int>(std::floor(std::clamp(dv, -lim, lim) + 0.5f));
    if (ju < 0 || jv < 0 || ju >= w || jv >= h || !t.valid(ju, jv)) return 0.f;
    const Eigen::Vector3f& n = ideal.normal_camera(ju, jv);
    const float zj = ideal.depth_m(ju, jv);
    const float denom = n.dot(ray(u, v));
    const float z = std::abs(denom) > 1e-3f ? n.dot(zj * ray(ju, jv)) / denom : zj;
    return (z > 0.5f * zj && z < 2.f * zj) ? z : zj;  // grazing: keep the sampled depth
  }

  // Unit-variance noise with a Gaussian correlation of noise_correlation_px. Blurring uniform
  // white noise is Gaussian by the central limit (the kernel spans dozens of pixels) and much
  // cheaper than a normal draw per pixel; without correlation the draws are Box-Muller normals.
  void CorrelatedField(int w, int h, uint64_t key, Scratch* t) const {
    const double sigma = c_.params.noise_correlation_px;
    if (sigma < 0.3) {
      ForRows(h, [&](int v) {
        for (int u = 0; u < w; ++u) t->field(u, v) = Normal(key, kAxial, static_cast<uint64_t>(v) * w + u);
      });
      return;
    }
    ForRows(h, [&](int v) { UniformRow(key, kAxial, static_cast<uint64_t>(v) * w, w, t->white.row(v)); });
    GaussianBlur(t->white, sigma, &t->blur_tmp, &t->field);
    // Blurring with a normalized 1-D kernel g in both directions scales the variance by
    // (sum g^2)^2: divide by sum g^2 for unit variance.
    const int r = static_cast<int>(std::ceil(3 * sigma));
    double k2 = 0, ksum = 0;
    for (int i = -r; i <= r; ++i) ksum += std::exp(-0.5 * i * i / (sigma * sigma));
    for (int i = -r; i <= r; ++i) k2 += std::pow(std::exp(-0.5 * i * i / (sigma * sigma)) / ksum, 2);
    const float gain = static_cast<float>(1.0 / k2);
    for (size_t i = 0; i < t->field.size(); ++i) t->field.data()[i] *= gain;
  }

  mutable Scratch scratch_;
  NoiseContext c_;
  std::shared_ptr<const DepthBias> bias_;  // null without bias
  internal::Quantiles normal_;  // N(0, 1) by lookup, for the lateral jitter
};

using Factory = std::function<std::unique_ptr<NoiseModel>(const NoiseContext&)>;

const std::vector<std::pair<std::string, Factory>>& Registry() {
  static const std::vector<std::pair<std::string, Factory>> registry = {
      {"ideal", [](const NoiseContext&) { return std::make_unique<IdealNoise>(); }},
      {"statistical", [](const NoiseContext& c) { return std::make_unique<StatisticalNoise>(c); }},
      {"speckle", [](const NoiseContext& c) { return MakeSpeckleNoise(c); }},
  };
  return registry;
}

}  // namespace

double AxialSigma(const KinectParams& p, double z, double theta) {
  double s = p.axial_sigma0_m + p.axial_sigma2_m * (z - 0.4) * (z - 0.4);
  if (theta > M_PI / 3) {
    const double t = std::min(theta, M_PI / 2 - 1e-3);
    s += p.axial_theta_m / std::sqrt(z) * t * t / ((M_PI / 2 - t) * (M_PI / 2 - t));
  }
  return s;
}

namespace {

/// Image<float> scaled in place to RMS `rms`.
void ScaleToRms(Image<float>* f, double rms) {
  double sum2 = 0;
  for (size_t i = 0; i < f->size(); ++i) sum2 += static_cast<double>(f->data()[i]) * f->data()[i];
  const float s = static_cast<float>(rms / std::sqrt(std::max(sum2 / f->size(), 1e-30)));
  for (size_t i = 0; i < f->size(); ++i) f->data()[i] *= s;
}

/// Herrera et al.'s spatial pattern D(u, v), unit RMS, in three parts of about equal weight
/// (after the patterns Herrera et al. and Smisek et al. show): a radial bowl, largest at the corners; vertical
/// bands 16-64 px wide whose strength varies down the image; and a fine pattern with a 3 px
/// correlation length. Only the bowl is smooth at a calibration block's scale.
Image<float> DistortionPattern(int w, int h, Rng& rng) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  Image<float> bowl(w, h), bands(w, h), white(w, h), fine(w, h), tmp(w, h);  // GaussianBlur takes sized images
  const double cx = 0.5 * (w - 1), cy = 0.5 * (h - 1), r2_corner = cx * cx + cy * cy;
  const double bowl_sign = normal(rng) < 0 ? -1.0 : 1.0;
  constexpr int kBands = 3;
  double period[kBands], phase[kBands], amp[kBands], cycles_v[kBands], phase_v[kBands];
  for (int i = 0; i < kBands; ++i) {
    period[i] = 16 + 48 * uniform(rng), phase[i] = 2 * M_PI * uniform(rng), amp[i] = normal(rng);
    cycles_v[i] = 0.5 + 1.5 * uniform(rng), phase_v[i] = 2 * M_PI * uniform(rng);
  }
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      bowl(u, v) = static_cast<float>(bowl_sign * ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / r2_corner);
      double band = 0;
      for (int i = 0; i < kBands; ++i)
        band += amp[i] * std::cos(2 * M_PI * u / period[i] + phase[i]) * (1 + 0.5 * std::cos(2 * M_PI * cycles_v[i] * v / h + phase_v[i]));
      bands(u, v) = static_cast<float>(band);
      white(u, v) = static_cast<float>(normal(rng));
    }
  GaussianBlur(white, 3.0, &tmp, &fine);
  ScaleToRms(&bowl, 1.0), ScaleToRms(&bands, 1.0), ScaleToRms(&fine, 1.0);
  Image<float> pattern(w, h);
  for (size_t i = 0; i < pattern.size(); ++i) pattern.data()[i] = bowl.data()[i] + bands.data()[i] + fine.data()[i];
  ScaleToRms(&pattern, 1.0);
  return pattern;
}

}  // namespace

DepthBias DepthBias::Make(const KinectParams& p, uint64_t device_seed) {
  Rng rng(SubSeed(device_seed, "depth_bias"));
  const int w = p.depth.width, h = p.depth.height;
  DepthBias bias;
  bias.a = SmoothField(w, h, rng);  // a, b, c drawn in this order
  bias.b = SmoothField(w, h, rng);
  bias.c = SmoothField(w, h, rng);
  // Relative weights of the quadratic, linear and constant terms, then one scale so that the
  // RMS of beta(u, v, 4 m) / 4 m is exactly bias_scale.
  double sum2 = 0;
  for (size_t i = 0; i < bias.a.size(); ++i) {
    bias.a.data()[i] *= 0.2f;
    bias.b.data()[i] *= 0.3f;
    bias.c.data()[i] *= 0.4f;
    const double rel = (bias.a.data()[i] * 16.0 + bias.b.data()[i] * 4.0 + bias.c.data()[i]) / 4.0;
    sum2 += rel * rel;
  }
  const float s = static_cast<float>(p.bias_scale / std::sqrt(std::max(sum2 / bias.a.size(), 1e-30)));
  for (size_t i = 0; i < bias.a.size(); ++i) {
    bias.a.data()[i] *= p.bias ? s : 0.f;
    bias.b.data()[i] *= p.bias ? s : 0.f;
    bias.c.data()[i] *= p.bias ? s : 0.f;
  }
  if (p.distortion) {
    // Its own stream, so that the smooth field stays what it was without the distortion.
    Rng pattern_rng(SubSeed(device_seed, "depth_distortion"));
    bias.distortion = DistortionPattern(w, h, pattern_rng);
    ScaleToRms(&bias.distortion, p.distortion_scale / 8);  // raw units of 1/8 px to px
    bias.kappa = static_cast<float>(8 * p.distortion_decay);
    bias.d_ref_px = static_cast<float>(p.FocalBaseline() / 2.0);
  }
  return bias;
}

float DepthBias::Distort(int u, int v, float d) const {
  return distortion.empty() ? d : Distorted(d, distortion(u, v), kappa, d_ref_px);
}

std::shared_ptr<const DepthBias> DepthBias::Shared(const KinectParams& p, uint64_t device_seed) {
  using Key = std::tuple<uint64_t, int, int, double, bool, bool, double, double, double>;
  static std::mutex mutex;
  static std::map<Key, std::shared_ptr<const DepthBias>> made;
  const Key key{device_seed,  p.depth.width,      p.depth.height,       p.bias_scale,        p.bias,
                p.distortion, p.distortion_scale, p.distortion_decay, p.FocalBaseline()};
  const std::lock_guard<std::mutex> lock(mutex);
  if (const auto it = made.find(key); it != made.end()) return it->second;
  if (made.size() >= 64) made.clear();  // bounded: a sweep over many devices does not keep them all
  return made[key] = std::make_shared<const DepthBias>(Make(p, device_seed));
}

std::vector<std::string> NoiseModelNames() {
  std::vector<std::string> names;
  for (const auto& entry : Registry()) names.push_back(entry.first);
  return names;
}

std::unique_ptr<NoiseModel> MakeNoiseModel(const std::string& name, const NoiseContext& context) {
  for (const auto& entry : Registry())
    if (entry.first == name) return entry.second(context);
  throw InputError("unknown noise model '" + name + "'");
}

}  // namespace kinsim::sim
