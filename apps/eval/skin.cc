#include "apps/eval/evaluators.h"

#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "algorithms/skin/skin.h"
#include "apps/eval/scoring.h"
#include "apps/paths.h"
#include "sim/simulator.h"

namespace kinsim::harness {
namespace {

/// A training scenario's rendered colour images and skin masks (the first sensor's), rendered
/// once per process on the scenario's own seed: the same whatever the run's seeds.
struct TrainingSet {
  std::vector<Image<Rgb8>> rgb;
  std::vector<Image<uint8_t>> skin;
};

const TrainingSet& RenderTrainingSet(const std::string& name, int frames) {
  static std::mutex mutex;
  static std::map<std::pair<std::string, int>, std::unique_ptr<TrainingSet>> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  auto& entry = cache[{name, frames}];
  if (entry) return *entry;
  const sim::Scenario scenario = LoadNamedScenario(name);
  KINSIM_THROW_UNLESS(scenario.HasSkin(), "skin training scenario '", name, "' has no skin to learn from");
  auto set = std::make_unique<TrainingSet>();
  sim::Simulator simulator(scenario);
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> sensor_frames;
  const int n = frames > 0 ? std::min(frames, scenario.frames) : scenario.frames;
  for (int k = 0; k < n; ++k) {
    const int f = n == scenario.frames ? k : static_cast<int>(static_cast<long>(k) * scenario.frames / n);
    simulator.Render(f, scenario.seed, &truth, &sensor_frames);
    for (const sim::SensorFrame& sf : sensor_frames) {  // every sensor's view is a training photo
      set->rgb.push_back(sf.rgb.rgb);
      set->skin.push_back(sf.rgb.skin);
    }
  }
  entry = std::move(set);
  return *entry;
}

/// Per pixel of the colour camera, every frame: the detector's skin mask against the true one.
class SkinEvaluator final : public TaskEvaluator {
 public:
  explicit SkinEvaluator(std::unique_ptr<algorithms::SkinDetector> detector) : detector_(std::move(detector)) {}

  /// Trains the detector on `training`'s renders (`frames` of them, 0 for all).
  void Train(const std::string& training, int frames) {
    std::vector<algorithms::SkinSample> samples;
    std::stringstream names(training);
    for (std::string name; std::getline(names, name, ',');) {
      KINSIM_THROW_UNLESS(!name.empty(), "skin: an empty name in the training scenarios '", training, "'");
      const TrainingSet& set = RenderTrainingSet(name, frames);
      for (size_t i = 0; i < set.rgb.size(); ++i) samples.push_back({&set.rgb[i], &set.skin[i]});
    }
    detector_->Train(samples);
  }

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    const Image<uint8_t>& skin = truth.frame().rgb.skin;
    if (input.rgb.empty() || skin.empty()) return;
    frame_ms_.push_back(TimeMs([&] { detector_->Detect(input.rgb, &mask_); }));
    KINSIM_DEMAND(mask_.size() == skin.size());
    for (size_t i = 0; i < skin.size(); ++i) {
      const bool truly = skin.data()[i] != 0, found = mask_.data()[i] != 0;
      tp_ += truly && found, fn_ += truly && !found, fp_ += !truly && found, tn_ += !truly && !found;
    }
  }

  void Draw(cv::Mat* canvas) const override {
    for (int v = 0; v < mask_.height() && v < canvas->rows; ++v)
      for (int u = 0; u < mask_.width() && u < canvas->cols; ++u)
        if (mask_(u, v)) canvas->at<cv::Vec3b>(v, u) = cv::Vec3b(255, 0, 255);
  }
  bool DrawsOnDepth() const override { return false; }

  void Finish(reports::Result* r) const override {
    r->metrics["skin_tpr"] = tp_ + fn_ > 0 ? double(tp_) / double(tp_ + fn_) : kNaN;
    r->metrics["skin_fpr"] = fp_ + tn_ > 0 ? double(fp_) / double(fp_ + tn_) : kNaN;
    r->metrics["skin_precision"] = tp_ + fp_ > 0 ? double(tp_) / double(tp_ + fp_) : kNaN;
    r->metrics["skin_pixels"] = double(tp_ + fn_);
  }

 private:
  std::unique_ptr<algorithms::SkinDetector> detector_;
  Image<uint8_t> mask_;
  long tp_ = 0, fn_ = 0, fp_ = 0, tn_ = 0;
};

std::unique_ptr<TaskEvaluator> MakeSkin(const EvaluatorInputs& in) {
  auto detector = in.registry.MakeAs<algorithms::SkinDetector>(in.variant.name);
  const std::string training = detector->TrainingScenario();
  auto evaluator = std::make_unique<SkinEvaluator>(std::move(detector));
  if (!training.empty()) {
    std::stringstream names(training);
    for (std::string name; std::getline(names, name, ',');)
      KINSIM_THROW_UNLESS(name != in.scenario.name, in.variant.name, ": the training scenario '", name,
                          "' is the scored one; train on other renders");
    int frames = 0;
    if (const auto it = in.variant.params.find("training_frames"); it != in.variant.params.end())
      if (const double* f = std::get_if<double>(&it->second)) frames = static_cast<int>(*f);
    evaluator->Train(training, frames);
  }
  return evaluator;
}

}  // namespace

TaskSpec SkinTask() {
  return {"skin",
          "skin-colour pixels (seed 002): each colour pixel of every frame against the true skin mask",
          false,
          [](const sim::Scenario& s) { return s.HasSkin(); },
          MakeSkin,
          {{"skin_tpr", kHigher, "", true, "true skin pixels found / true skin pixels, over every frame"},
           {"skin_fpr", kLower, "", true, "other pixels called skin / other pixels"},
           {"skin_precision", kHigher, "", false, "true skin pixels found / pixels called skin"},
           {"skin_pixels", kHigher, "", false, "true skin pixels scored (the sample's size)"}}};
}

}  // namespace kinsim::harness
