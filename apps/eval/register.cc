#include "apps/eval/evaluators.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>
#include "apps/templates.h"
#include "apps/truth/symmetry.h"
#include "core/rng.h"

#include "algorithms/register/register.h"
#include "apps/eval/scoring.h"
#include "metrics/metrics.h"

namespace kinsim::harness {
namespace {

class RegisterEvaluator final : public TaskEvaluator {
 public:
  RegisterEvaluator(std::unique_ptr<algorithms::Registrar> algorithm, const algorithms::TemplateDatabase& db,
                    const sim::Scenario& scenario)
      : algorithm_(std::move(algorithm)), db_(db), scenario_(scenario) {
    algorithm_->SetTemplates(db_);
  }

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    if (frames_++ > 0) return;
    camera_ = input.depth_camera;
    down_ = input.down;
    const Eigen::Isometry3d camera_from_world = truth.truth().world_from_depth[0].inverse();
    for (size_t o = 0; o < scenario_.objects.size(); ++o) {
      if (scenario_.objects[o].object_class != sim::ObjectClass::kStationary) continue;
      const std::string expected = TemplateOf(scenario_, static_cast<int>(o));
      if (!db_.Find(expected)) continue;
      const std::vector<Eigen::Vector3f> cluster = truth.MeasuredPoints(static_cast<int>(o));
      if (cluster.size() < 50) continue;
      const algorithms::RegistrationResult r =
          Score(cluster, camera_from_world * truth.truth().world_from_object[o], expected, scenario_.objects[o],
                &scene_);
      last_.push_back({o, r});
    }
    // Each template object again at the scenario's random_poses new poses, on its own seed
    // only (the random poses are the spread already; they cost a registration each).
    if (truth.seed() != scenario_.seed || scenario_.random_poses == 0) return;
    for (size_t o = 0; o < scenario_.objects.size(); ++o) {
      const auto& object = scenario_.objects[o];
      if (object.object_class != sim::ObjectClass::kStationary || !object.is_template) continue;
      for (const PoseView& view : truth.RandomViews(static_cast<int>(o)))
        Score(view.points, view.camera_from_object, object.name, object, &random_);
    }
  }

  void Draw(cv::Mat* canvas) const override {
    // The registered template, projected into the depth image.
    const PinholeCamera& k = camera_;
    for (const auto& [o, r] : last_) {
      if (!r.success) continue;
      const auto& t = db_.templates[r.template_index];
      const cv::Scalar colour = kPalette[o % 8];
      for (size_t i = 0; i < t.points.size(); i += 3) {
        const Eigen::Vector3d p = r.camera_from_object * t.points[i].cast<double>();
        if (p.z() <= 0.1) continue;
        const int u = static_cast<int>(std::lround(k.fx * p.x() / p.z() + k.cx));
        const int v = static_cast<int>(std::lround(k.fy * p.y() / p.z() + k.cy));
        if (u >= 0 && v >= 0 && u < canvas->cols && v < canvas->rows) canvas->at<cv::Vec3b>(v, u) = {uint8_t(colour[0]), uint8_t(colour[1]), uint8_t(colour[2])};
      }
    }
  }
  bool DrawsOnDepth() const override { return true; }

  void Finish(reports::Result* r) const override {
    r->metrics["rotation_error_deg"] = Mean(scene_.rotation);
    r->metrics["translation_error_m"] = Mean(scene_.translation);
    r->metrics["add_m"] = Mean(scene_.add);
    r->metrics["adds_m"] = Mean(scene_.adds);
    r->metrics["add_recall"] = Mean(scene_.recall);
    r->metrics["success_rate"] = Mean(scene_.success);
    r->metrics["template_accuracy"] = Mean(scene_.template_ok);
    r->metrics["fitness"] = Mean(scene_.fitness);
    r->metrics["inlier_rmse_m"] = Mean(scene_.rmse);
    if (!random_.success.empty()) {
      r->metrics["random_success_rate"] = Mean(random_.success);
      r->metrics["random_template_accuracy"] = Mean(random_.template_ok);
      r->metrics["random_rotation_error_deg"] = Median(random_.rotation);
      r->metrics["random_translation_error_m"] = Median(random_.translation);
    }
  }

 private:
  /// Per registered cluster.
  struct Scores {
    std::vector<double> rotation, translation, add, adds, recall, success, template_ok, fitness, rmse;
  };

  /// Registers `cluster` (timed), scores it against `gt` and the `expected` template (of
  /// `object`'s shape) and appends the scores to `out`.
  algorithms::RegistrationResult Score(const std::vector<Eigen::Vector3f>& cluster, const Eigen::Isometry3d& gt,
                                       const std::string& expected, const sim::ObjectSpec& object, Scores* out) {
    algorithms::RegistrationResult r;
    frame_ms_.push_back(TimeMs([&] { r = algorithm_->Register(cluster, down_); }));
    const algorithms::Template& model = *db_.Find(expected);
    const bool right_template = r.success && db_.templates[r.template_index].name == expected;
    auto sym = symmetry_.find(expected);
    if (sym == symmetry_.end()) sym = symmetry_.emplace(expected, SymmetryOf(object)).first;
    const double rot = SymmetricRotationErrorDeg(r.camera_from_object.linear(), gt.linear(), sym->second);
    const double trans = metrics::TranslationError(r.camera_from_object.translation(), gt.translation());
    std::vector<Eigen::Vector3d> points;
    const size_t stride = std::max<size_t>(1, model.points.size() / 500);
    for (size_t i = 0; i < model.points.size(); i += stride) points.push_back(model.points[i].cast<double>());
    const double add = metrics::Add(points, r.camera_from_object, gt);
    // Failures count as failures, in the rates only: the errors are over the poses returned
    // with the right template (as pose's errors are over its estimates); a failed
    // registration's identity pose (metres off) or a wrong template's pose is not an error
    // to average.
    if (right_template) {
      out->rotation.push_back(rot);
      out->translation.push_back(trans);
      out->add.push_back(add);
      out->adds.push_back(metrics::Adds(points, r.camera_from_object, gt));
    }
    out->recall.push_back(right_template && add < kAddRecallDiameters * model.diameter_m);
    out->success.push_back(right_template && kRegisterSuccess.Hit(rot, trans));
    out->template_ok.push_back(right_template);
    out->fitness.push_back(r.fitness);
    out->rmse.push_back(r.success ? r.inlier_rmse_m : kNaN);
    return r;
  }

  PinholeCamera camera_;
  Eigen::Vector3f down_ = Eigen::Vector3f::UnitY();
  std::map<std::string, Symmetry> symmetry_;
  std::unique_ptr<algorithms::Registrar> algorithm_;
  const algorithms::TemplateDatabase& db_;
  const sim::Scenario& scenario_;
  int frames_ = 0;
  Scores scene_, random_;  // the scenario's objects; the templates at random poses
  std::vector<std::pair<size_t, algorithms::RegistrationResult>> last_;
};

std::unique_ptr<TaskEvaluator> MakeRegister(const EvaluatorInputs& in) {
  return std::make_unique<RegisterEvaluator>(in.registry.MakeAs<algorithms::Registrar>(in.variant.name), in.templates,
                                             in.scenario);
}

}  // namespace

TaskSpec RegisterTask() {
  return {"register",
          "template registration (seed 000): each object's ground-truth segment against the template database; the "
          "errors are over the poses returned with the right template, and a failure (no pose, a wrong template) "
          "counts in the rates only",
          true,
          [](const sim::Scenario& s) {
            for (size_t o = 0; o < s.objects.size(); ++o)
              if (IsStationary(s.objects[o]) && !TemplateOf(s, static_cast<int>(o)).empty()) return true;
            return false;
          },
          MakeRegister,
          {kRotation, kTranslation, kAdd, kAdds, kAddRecall,
           {"success_rate", kHigher, "", true, "right template within 5 deg and 5 cm"},
           {"template_accuracy", kHigher, "", true, "fraction registered to the right template"},
           // The registrar's own report, not a score against truth: written, not gated.
           {"fitness", kHigher, "", false, "the registrar's own fitness (PCL/Open3D)"},
           {"inlier_rmse_m", kLower, "m", false, "the registrar's own inlier RMSE"},
           kRandomSuccess,
           {"random_template_accuracy", kHigher, "", true, "right template over the random poses"},
           kRandomRotation, kRandomTranslation},
          0, 2};
}

}  // namespace kinsim::harness
