#include "apps/eval/evaluators.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "algorithms/periodicity/periodicity.h"
#include "apps/eval/scoring.h"

namespace kinsim::harness {
namespace {

/// The frequency object o swings at time t: its own or its nearest ancestor's swing whose
/// episode holds t and that moves (an amplitude or a translation); none when it does not swing.
std::optional<double> SwingFrequency(const sim::Scenario& scenario, int o, double t) {
  for (; o >= 0; o = scenario.objects[static_cast<size_t>(o)].parent) {
    const sim::Motion& m = scenario.objects[static_cast<size_t>(o)].motion;
    if (m.kind != sim::Motion::Kind::kOscillate) continue;
    for (const sim::Swing& w : m.swings)
      if (t >= w.start_s && t <= w.stop_s && (w.amplitude_deg != 0 || w.translation_m.squaredNorm() > 0)) return w.frequency_hz;
  }
  return std::nullopt;
}

/// A waving human's forearm swings while the rest of it does not: which of its pixels do is not
/// in the label image, so its points are left out of the score.
bool Ambiguous(const sim::ObjectSpec& o) {
  if (o.shape.kind != sim::ShapeSpec::Kind::kHuman) return false;
  for (const sim::HumanKey& k : o.shape.human.keys)
    if (k.pose == "wave") return true;
  return false;
}

/// Every decision on every tracked point, against the object under the point in that frame's
/// colour labels: periodic when it (or a parent) swings then, at the swing's frequency.
class PeriodicityEvaluator final : public TaskEvaluator {
 public:
  PeriodicityEvaluator(std::unique_ptr<algorithms::PeriodicityDetector> detector, const sim::Scenario& scenario)
      : detector_(std::move(detector)), scenario_(scenario) {}

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    algorithms::PeriodicityResult result;
    frame_ms_.push_back(TimeMs([&] { result = detector_->Frame(input); }));
    if (!result.decided) return;
    last_ = result.points;
    const auto& label = truth.frame().rgb.label;
    // The swinging objects in view (30 colour pixels or more), each found when a periodic point
    // lies on it.
    std::vector<int> swinging;
    for (size_t o = 0; o < scenario_.objects.size(); ++o)
      if (truth.frame().visible_pixels_rgb[o] >= 30 && SwingFrequency(scenario_, static_cast<int>(o), input.time_s))
        swinging.push_back(static_cast<int>(o) + 1);
    std::vector<uint8_t> found(swinging.size(), 0);
    for (const auto& p : result.points) {
      const int u = static_cast<int>(std::lround(p.position.x())), v = static_cast<int>(std::lround(p.position.y()));
      if (u < 0 || v < 0 || u >= label.width() || v >= label.height()) continue;
      const int l = label(u, v);
      if (l > 0 && Ambiguous(scenario_.objects[l - 1])) continue;
      const std::optional<double> f = l > 0 ? SwingFrequency(scenario_, l - 1, input.time_s) : std::nullopt;
      ++decided_;
      if (p.periodic)
        for (size_t k = 0; k < swinging.size(); ++k) found[k] |= swinging[k] == l;
      if (p.periodic && f) {
        ++tp_;
        frequency_error_.push_back(std::abs(p.frequency_hz - *f));
      } else if (p.periodic) {
        ++fp_;
      } else if (f) {
        ++fn_;
      }
    }
    // An arm of several parts is found when any of them is.
    if (!swinging.empty()) ++arm_frames_, arm_found_ += std::any_of(found.begin(), found.end(), [](uint8_t x) { return x; });
  }

  void Draw(cv::Mat* canvas) const override {
    for (const auto& p : last_) {
      const cv::Point at(static_cast<int>(std::lround(p.position.x())), static_cast<int>(std::lround(p.position.y())));
      cv::circle(*canvas, at, 1, p.periodic ? cv::Scalar(255, 0, 255) : cv::Scalar(160, 160, 160), -1);
    }
  }
  bool DrawsOnDepth() const override { return false; }

  void Finish(reports::Result* r) const override {
    r->metrics["periodic_precision"] = tp_ + fp_ > 0 ? double(tp_) / double(tp_ + fp_) : kNaN;
    r->metrics["periodic_recall"] = tp_ + fn_ > 0 ? double(tp_) / double(tp_ + fn_) : kNaN;
    r->metrics["frequency_error_hz"] = frequency_error_.empty() ? kNaN : Mean(frequency_error_);
    r->metrics["points_decided"] = double(decided_);
    r->metrics["swing_found_rate"] = arm_frames_ > 0 ? double(arm_found_) / double(arm_frames_) : kNaN;
  }

 private:
  std::unique_ptr<algorithms::PeriodicityDetector> detector_;
  const sim::Scenario& scenario_;
  std::vector<algorithms::PeriodicPoint> last_;
  long tp_ = 0, fp_ = 0, fn_ = 0, decided_ = 0, arm_frames_ = 0, arm_found_ = 0;
  std::vector<double> frequency_error_;
};

std::unique_ptr<TaskEvaluator> MakePeriodicity(const EvaluatorInputs& in) {
  return std::make_unique<PeriodicityEvaluator>(in.registry.MakeAs<algorithms::PeriodicityDetector>(in.variant.name),
                                                in.scenario);
}

bool HasSwing(const sim::Scenario& s) {
  if (s.frames < 2) return false;
  for (const auto& o : s.objects)
    if (o.motion.kind == sim::Motion::Kind::kOscillate) return true;
  return false;
}

}  // namespace

TaskSpec PeriodicityTask() {
  return {"periodicity",
          "periodic skin points (seed 002): every decision on a tracked point against the object under it",
          false,
          HasSwing,
          MakePeriodicity,
          {{"periodic_precision", kHigher, "", true, "points called periodic that lie on a swinging object / points called periodic"},
           {"periodic_recall", kHigher, "", true, "points on a swinging object called periodic / points on one decided on"},
           {"frequency_error_hz", kLower, "Hz", true, "mean |found - true| frequency over the points rightly called periodic"},
           {"swing_found_rate", kHigher, "", true, "decision frames with a swinging object in view on which some point is called periodic / such frames"},
           {"points_decided", kHigher, "", false, "decisions scored (point x decision frame)"}}};
}

}  // namespace kinsim::harness
