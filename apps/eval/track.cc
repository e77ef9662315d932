#include "apps/eval/evaluators.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "algorithms/track/track.h"
#include "apps/eval/scoring.h"
#include "metrics/metrics.h"

namespace kinsim::harness {
namespace {

class TrackEvaluator final : public TaskEvaluator {
 public:
  TrackEvaluator(const algorithms::Registry& registry, std::string name, const sim::Scenario& scenario)
      : registry_(registry), name_(std::move(name)) {
    for (size_t i = 0; i < scenario.objects.size(); ++i)
      if (IsMoving(scenario.objects[i])) {
        targets_.emplace_back();
        targets_.back().object = static_cast<int>(i);
      }
  }

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    const std::vector<MovingTruth>& moving = truth.moving();
    metrics::MotFrame mot;
    double ms = 0;
    for (size_t s = 0; s < targets_.size(); ++s) {
      Target& t = targets_[s];
      const MovingTruth& gt = moving[s];
      algorithms::TrackState state;
      if (!t.tracker && gt.rgb_pixels >= kMinTrackStartPx) {
        t.tracker = registry_.MakeAs<algorithms::Tracker>(name_);
        ms += TimeMs([&] { state = t.tracker->Start(input, gt.box); });
      } else if (t.tracker) {
        ms += TimeMs([&] { state = t.tracker->Update(input); });
      }
      t.last = state;
      const bool gt_visible = gt.depth_pixels >= kMinCentroidPx;
      const bool estimated = t.tracker && state.valid && state.has_position;
      if (gt_visible) mot.gt_ids.push_back(t.object), mot.gt.push_back(gt.centroid_m);
      if (estimated) mot.est_ids.push_back(t.object), mot.est.push_back(state.position_m);
      if (!t.tracker) continue;
      t.est.push_back(state.position_m);
      t.gt.push_back(gt.centroid_m);
      t.valid.push_back(gt_visible && estimated);
      if (gt_visible && !estimated) ++lost_;
      double error = kNaN;
      if (gt_visible && estimated) {
        error = (state.position_m - gt.centroid_m).norm();
        if (gt.rgb_pixels > 0 && !state.box.empty()) {
          const double dx = (state.box.x + state.box.width / 2.0) - (gt.box.x + gt.box.width / 2.0);
          const double dy = (state.box.y + state.box.height / 2.0) - (gt.box.y + gt.box.height / 2.0);
          center_px_.push_back(std::hypot(dx, dy));
        }
      }
      if (s == 0) error_per_frame_.push_back(error);
    }
    if (!targets_.empty() && !targets_[0].tracker) error_per_frame_.push_back(kNaN);
    frame_ms_.push_back(ms);
    mot_.push_back(std::move(mot));
  }

  void Draw(cv::Mat* canvas) const override {
    for (const auto& t : targets_)
      if (t.tracker && t.last.valid)
        cv::rectangle(*canvas, cv::Rect(t.last.box.x, t.last.box.y, t.last.box.width, t.last.box.height),
                      {255, 0, 255}, 2);
  }
  bool DrawsOnDepth() const override { return false; }

  void Finish(reports::Result* r) const override {
    std::vector<Eigen::Vector3d> est, gt;
    std::vector<bool> valid;
    std::vector<double> jitters;
    for (const auto& t : targets_) {
      est.insert(est.end(), t.est.begin(), t.est.end());
      gt.insert(gt.end(), t.gt.begin(), t.gt.end());
      valid.insert(valid.end(), t.valid.begin(), t.valid.end());
      jitters.push_back(metrics::Jitter(t.est, t.gt, t.valid));
    }
    r->metrics["rmse_m"] = metrics::TrajectoryRmse(est, gt, valid);
    r->metrics["jitter_m"] = Mean(jitters);
    r->metrics["center_error_px"] = Mean(center_px_);
    r->metrics["lost_frames"] = lost_;
    const metrics::MotResult m = metrics::ScoreMot(mot_, kTrackMatchM);
    r->metrics["mota"] = m.mota;
    r->metrics["motp_m"] = m.motp_m;
    r->metrics["idf1"] = m.idf1;
    r->metrics["hota"] = m.hota;
    r->per_frame["error_m"] = error_per_frame_;
  }

 private:
  struct Target {
    int object = 0;
    std::unique_ptr<algorithms::Tracker> tracker;
    algorithms::TrackState last;
    std::vector<Eigen::Vector3d> est, gt;
    std::vector<bool> valid;
  };
  const algorithms::Registry& registry_;
  std::string name_;
  std::vector<Target> targets_;
  std::vector<metrics::MotFrame> mot_;
  std::vector<double> center_px_, error_per_frame_;
  int lost_ = 0;
};

std::unique_ptr<TaskEvaluator> MakeTrack(const EvaluatorInputs& in) {
  return std::make_unique<TrackEvaluator>(in.registry, in.variant.name, in.scenario);
}

}  // namespace

TaskSpec TrackTask() {
  return {"track", "tracking moving objects (seed 000): a 3D position per object and frame", false, MovingObjectTruth,
          MakeTrack,
          {{"rmse_m", kLower, "m", true, "3D centroid trajectory RMSE"},
           {"jitter_m", kLower, "m/frame^2", true, "RMS second difference of the error"},
           {"center_error_px", kLower, "px", true, "2D centre error in the RGB image"},
           {"lost_frames", kLower, "frames", true, "frames where a visible target had no estimate"},
           kMota, kMotp,
           // Reported, not gated: each tracker starts on its true object and follows one,
           // so its identity cannot switch, and IDF1 only repeats lost_frames.
           {"idf1", kHigher, "", false, "IDF1 = IDTP / (IDTP + IDFP/2 + IDFN/2) (not gated: trackers start on the truth)"},
           kHota}};
}

}  // namespace kinsim::harness
