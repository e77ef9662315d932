#pragma once
/// Task `skin`: which colour pixels are skin (seed 002, Sec. 2.1 step 3 and Sec. 3.1 step 1: the
/// waving arm is found among skin-tone pixels). Pixel classifiers of the colour alone:
///  - skin.rgb_rule: Kovac, Peer and Solina's explicit RGB rule (EUROCON 2003), uniform daylight
///    (R > 95, G > 40, B > 20, max - min > 15, |R - G| > 15, R > G, R > B) or flash light
///    (R > 220, G > 210, B > 170, |R - G| <= 15, B < R, B < G);
///  - skin.ycrcb: Chai and Ngan's box in the chroma plane (IEEE TCSVT 1999): Cr in [133, 173],
///    Cb in [77, 127] (ITU-R BT.601, as OpenCV's COLOR_RGB2YCrCb);
///  - skin.hsv: Sobottka and Pitas's hue and saturation window (Signal Processing: Image
///    Communication 1998): H in [0, 50] deg, S in [0.23, 0.68];
///  - skin.histogram: Jones and Rehg's Bayes classifier (IJCV 2002): 32^3-bin RGB histograms of
///    skin and non-skin pixels from labelled training images, skin where
///    P(rgb | skin) / P(rgb | non-skin) >= theta.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "algorithms/registry.h"
#include "core/image.h"

namespace kinsim::algorithms {

/// A training image: colour and its skin mask (255 = skin), as a person labelling photos gives it.
struct SkinSample {
  const Image<Rgb8>* rgb = nullptr;
  const Image<uint8_t>* skin = nullptr;
};

class SkinDetector : public Algorithm {
 public:
  static constexpr const char* kTask = "skin";
  /// The scenarios (comma-separated) whose renders train the detector, never a scored one;
  /// empty when it learns nothing.
  virtual std::string TrainingScenario() const { return ""; }
  /// Learns from labelled images; called once, before Detect, when TrainingScenario() is set.
  virtual void Train(const std::vector<SkinSample>& samples) {}
  /// 255 where `rgb` shows skin, else 0; `mask` is resized to the image (its buffer reused).
  virtual void Detect(const Image<Rgb8>& rgb, Image<uint8_t>* mask) = 0;
};

struct SkinRgbRuleOptions {
  int r_min = 95, g_min = 40, b_min = 20;
  int spread_min = 15;  // max(R, G, B) - min(R, G, B)
  int rg_min = 15;      // |R - G|
  bool flash = true;    // also the rule for flash or lateral daylight

  std::vector<ParamField> Fields();
  void Check() const {}
};

struct SkinYCrCbOptions {
  int cr_min = 133, cr_max = 173, cb_min = 77, cb_max = 127;
  int y_min = 0;  // darker pixels are never skin (0: Chai and Ngan's rule has no luma bound)

  std::vector<ParamField> Fields();
  void Check() const;
};

struct SkinHsvOptions {
  double h_max_deg = 50;  // hue in [0, h_max] (red is 0)
  double s_min = 0.23, s_max = 0.68;
  double v_min = 0;       // darker pixels are never skin (0: the rule has no value bound)

  std::vector<ParamField> Fields();
  void Check() const;
};

struct SkinHistogramOptions {
  int bins = 64;              // per channel (scripts/sweep_skin.py; Jones and Rehg found 32 best on 2 billion pixels)
  double theta = 2.0;         // likelihood-ratio threshold, skin where the ratio is at least this (scripts/sweep_skin.py)
  /// The scenarios rendered for training, comma-separated: the room of the training photos under
  /// normal, low and high light (never a scored scene).
  std::string training = "skin_train,skin_train_low,skin_train_high";
  int training_frames = 0;    // its frames used (0: all)

  std::vector<ParamField> Fields();
  void Check() const;
};

/// A rule-based detector with its default options, for stages that seed on skin (seed 002's
/// periodicity): 0 skin.hsv, 1 skin.ycrcb, 2 skin.rgb_rule.
std::unique_ptr<SkinDetector> MakeSkinRule(int rule);

void RegisterSkin(Registry& registry);

}  // namespace kinsim::algorithms
