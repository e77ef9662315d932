// Skin-colour pixel classifiers (seed 002's skin-tone pixels): three explicit rules and a
// Bayes histogram model.
#include "algorithms/skin/skin.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

namespace kinsim::algorithms {

std::vector<ParamField> SkinRgbRuleOptions::Fields() {
  return {{"r_min", &r_min, "daylight rule: R above this", In(0, 255)},
          {"g_min", &g_min, "daylight rule: G above this", In(0, 255)},
          {"b_min", &b_min, "daylight rule: B above this", In(0, 255)},
          {"spread_min", &spread_min, "daylight rule: max(R, G, B) - min(R, G, B) above this", In(0, 255)},
          {"rg_min", &rg_min, "daylight rule: |R - G| above this", In(0, 255)},
          {"flash", &flash, "also Kovac et al.'s rule for flash or lateral daylight"}};
}

std::vector<ParamField> SkinYCrCbOptions::Fields() {
  return {{"cr_min", &cr_min, "lowest Cr (BT.601, 8-bit, offset 128)", In(0, 255)},
          {"cr_max", &cr_max, "highest Cr", In(0, 255)},
          {"cb_min", &cb_min, "lowest Cb", In(0, 255)},
          {"cb_max", &cb_max, "highest Cb", In(0, 255)},
          {"y_min", &y_min, "darker pixels (luma below this) are never skin", In(0, 255)}};
}

void SkinYCrCbOptions::Check() const {
  KINSIM_THROW_UNLESS(cr_min <= cr_max, "cr_min ", cr_min, " is above cr_max ", cr_max);
  KINSIM_THROW_UNLESS(cb_min <= cb_max, "cb_min ", cb_min, " is above cb_max ", cb_max);
}

std::vector<ParamField> SkinHsvOptions::Fields() {
  return {{"h_max_deg", &h_max_deg, "hue window [0, h_max] (deg, red at 0)", In(0, 360)},
          {"s_min", &s_min, "lowest saturation in [0, 1]", In(0, 1)},
          {"s_max", &s_max, "highest saturation in [0, 1]", In(0, 1)},
          {"v_min", &v_min, "darker pixels (value in [0, 1] below this) are never skin", In(0, 1)}};
}

void SkinHsvOptions::Check() const { KINSIM_THROW_UNLESS(s_min <= s_max, "s_min ", s_min, " is above s_max ", s_max); }

std::vector<ParamField> SkinHistogramOptions::Fields() {
  return {{"bins", &bins, "histogram bins per colour channel: 8, 16, 32 or 64", In(8, 64)},
          {"theta", &theta, "skin where P(rgb | skin) / P(rgb | not skin) is at least this", Above(0)},
          {"training", &training, "the scenarios (comma-separated) whose renders train the histograms, never a scored one"},
          {"training_frames", &training_frames, "frames of it used, evenly spaced (0: all)", AtLeast(0)}};
}

void SkinHistogramOptions::Check() const {
  KINSIM_THROW_UNLESS(bins == 8 || bins == 16 || bins == 32 || bins == 64, "bins must be 8, 16, 32 or 64, not ", bins);
  KINSIM_THROW_UNLESS(!training.empty(), "training names no scenario");
  for (const char c : training)
    KINSIM_THROW_UNLESS(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' || c == ',',
                        "training '", training, "' is not a comma-separated list of scenario names");
}

namespace {

/// Runs `is_skin(r, g, b)` over every pixel.
template <typename Rule>
void Classify(const Image<Rgb8>& rgb, Image<uint8_t>* mask, Rule is_skin) {
  if (mask->width() != rgb.width() || mask->height() != rgb.height()) *mask = Image<uint8_t>(rgb.width(), rgb.height());
  const size_t n = rgb.size();
  const Rgb8* src = rgb.data();
  uint8_t* dst = mask->data();
  for (size_t i = 0; i < n; ++i) dst[i] = is_skin(src[i].r, src[i].g, src[i].b) ? 255 : 0;
}

class RgbRule final : public SkinDetector {
 public:
  explicit RgbRule(const SkinRgbRuleOptions& o) : o_(o) {}
  void Detect(const Image<Rgb8>& rgb, Image<uint8_t>* mask) override {
    const SkinRgbRuleOptions o = o_;
    Classify(rgb, mask, [o](int r, int g, int b) {
      const int hi = std::max({r, g, b}), lo = std::min({r, g, b});
      const bool daylight = r > o.r_min && g > o.g_min && b > o.b_min && hi - lo > o.spread_min &&
                            std::abs(r - g) > o.rg_min && r > g && r > b;
      const bool flash = o.flash && r > 220 && g > 210 && b > 170 && std::abs(r - g) <= 15 && b < r && b < g;
      return daylight || flash;
    });
  }

 private:
  SkinRgbRuleOptions o_;
};

class YCrCbBox final : public SkinDetector {
 public:
  explicit YCrCbBox(const SkinYCrCbOptions& o) : o_(o) {}
  void Detect(const Image<Rgb8>& rgb, Image<uint8_t>* mask) override {
    const SkinYCrCbOptions o = o_;
    Classify(rgb, mask, [o](int r, int g, int b) {
      // BT.601 as OpenCV's COLOR_RGB2YCrCb, in 8-bit units with chroma offset 128.
      const float y = 0.299f * r + 0.587f * g + 0.114f * b;
      const float cr = (r - y) * 0.713f + 128.f, cb = (b - y) * 0.564f + 128.f;
      return y >= o.y_min && cr >= o.cr_min && cr <= o.cr_max && cb >= o.cb_min && cb <= o.cb_max;
    });
  }

 private:
  SkinYCrCbOptions o_;
};

class HsvWindow final : public SkinDetector {
 public:
  explicit HsvWindow(const SkinHsvOptions& o) : o_(o) {}
  void Detect(const Image<Rgb8>& rgb, Image<uint8_t>* mask) override {
    const float h_max = static_cast<float>(o_.h_max_deg), s_min = static_cast<float>(o_.s_min),
                s_max = static_cast<float>(o_.s_max), v_min = static_cast<float>(o_.v_min * 255);
    Classify(rgb, mask, [=](int r, int g, int b) {
      const int hi = std::max({r, g, b}), lo = std::min({r, g, b});
      if (hi == 0 || hi < v_min) return false;
      const float c = static_cast<float>(hi - lo), s = c / hi;
      if (s < s_min || s > s_max || c == 0) return false;
      float h;  // deg in [0, 360)
      if (hi == r) h = 60.f * (g - b) / c;
      else if (hi == g) h = 60.f * (b - r) / c + 120.f;
      else h = 60.f * (r - g) / c + 240.f;
      if (h < 0) h += 360.f;
      return h <= h_max;
    });
  }

 private:
  SkinHsvOptions o_;
};

class BayesHistogram final : public SkinDetector {
 public:
  explicit BayesHistogram(const SkinHistogramOptions& o) : o_(o) {
    shift_ = 0;
    while ((256 >> shift_) > o_.bins) ++shift_;
  }

  std::string TrainingScenario() const override { return o_.training; }

  void Train(const std::vector<SkinSample>& samples) override {
    const size_t n = static_cast<size_t>(o_.bins) * o_.bins * o_.bins;
    std::vector<double> skin(n, 0), other(n, 0);
    double total_skin = 0, total_other = 0;
    for (const SkinSample& s : samples) {
      KINSIM_DEMAND(s.rgb && s.skin && s.rgb->size() == s.skin->size());
      const Rgb8* c = s.rgb->data();
      const uint8_t* m = s.skin->data();
      for (size_t i = 0; i < s.rgb->size(); ++i) {
        if (m[i]) skin[Bin(c[i])] += 1, total_skin += 1;
        else other[Bin(c[i])] += 1, total_other += 1;
      }
    }
    lut_.assign(n, 0);
    if (total_skin == 0 || total_other == 0) return;  // nothing learnt: nothing is skin
    for (size_t b = 0; b < n; ++b)  // P(c|skin) / P(c|other) >= theta, without dividing by zero
      lut_[b] = skin[b] > 0 && skin[b] * total_other >= o_.theta * other[b] * total_skin ? 255 : 0;
  }

  void Detect(const Image<Rgb8>& rgb, Image<uint8_t>* mask) override {
    KINSIM_THROW_UNLESS(!lut_.empty(), "skin.histogram: Detect before Train");
    if (mask->width() != rgb.width() || mask->height() != rgb.height()) *mask = Image<uint8_t>(rgb.width(), rgb.height());
    const Rgb8* src = rgb.data();
    uint8_t* dst = mask->data();
    for (size_t i = 0; i < rgb.size(); ++i) dst[i] = lut_[Bin(src[i])];
  }

 private:
  size_t Bin(const Rgb8& c) const {
    const size_t bins = static_cast<size_t>(o_.bins);
    return ((static_cast<size_t>(c.r >> shift_) * bins) + (c.g >> shift_)) * bins + (c.b >> shift_);
  }

  SkinHistogramOptions o_;
  int shift_ = 3;
  std::vector<uint8_t> lut_;
};

}  // namespace

std::unique_ptr<SkinDetector> MakeSkinRule(int rule) {
  switch (rule) {
    case 0: return std::make_unique<HsvWindow>(SkinHsvOptions{});
    case 1: return std::make_unique<YCrCbBox>(SkinYCrCbOptions{});
    case 2: return std::make_unique<RgbRule>(SkinRgbRuleOptions{});
  }
  throw InputError("unknown skin rule " + std::to_string(rule));
}

void RegisterSkin(Registry& registry) {
  AddVariant<SkinDetector, RgbRule>(registry, "skin.rgb_rule", "Kovac et al.'s explicit RGB skin rule (daylight and flash)",
                                    SkinRgbRuleOptions{});
  AddVariant<SkinDetector, YCrCbBox>(registry, "skin.ycrcb", "Chai and Ngan's Cr-Cb box", SkinYCrCbOptions{});
  AddVariant<SkinDetector, HsvWindow>(registry, "skin.hsv", "Sobottka and Pitas's hue-saturation window", SkinHsvOptions{});
  AddVariant<SkinDetector, BayesHistogram>(registry, "skin.histogram",
                                           "Jones and Rehg's Bayes RGB histograms, trained on separate renders",
                                           SkinHistogramOptions{});
}

}  // namespace kinsim::algorithms
