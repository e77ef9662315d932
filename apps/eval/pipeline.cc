#include "apps/eval/evaluators.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <nlohmann/json.hpp>
#include "algorithms/planes/planes.h"
#include "apps/truth/symmetry.h"
#include "core/atomic_file.h"

#include "algorithms/pipelines/pipeline.h"
#include "apps/eval/scoring.h"
#include "apps/templates.h"
#include "apps/evaluate.h"
#include "metrics/metrics.h"

namespace kinsim::harness {
namespace {

/// The whole system on the sequence (seed 000): its start-up scene scored like the stages
/// (planes by Hoover, each template instance found with its template within 5 deg / 5 cm),
/// its tracks by CLEAR MOT and HOTA; the scene description is written as JSON.
class PipelineEvaluator final : public TaskEvaluator {
 public:
  PipelineEvaluator(std::unique_ptr<algorithms::ScenePipeline> algorithm, const algorithms::TemplateDatabase& db,
                    const sim::Scenario& scenario)
      : algorithm_(std::move(algorithm)), db_(db), scenario_(scenario) {
    algorithm_->SetTemplates(db_);
  }

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    const algorithms::SceneDescription* scene = nullptr;
    const double ms = TimeMs([&] { scene = &algorithm_->Frame(input); });
    if (frames_++ == 0) {
      startup_ms_ = ms;
      StartUp(*scene, input, truth);
    } else {
      frame_ms_.push_back(ms);
    }
    metrics::MotFrame mot;
    for (const auto& m : truth.moving())
      if (m.depth_pixels >= kMinCentroidPx) mot.gt_ids.push_back(m.object_index), mot.gt.push_back(m.centroid_m);
    for (const auto& t : scene->tracks) {
      if (!t.state.has_position) continue;
      mot.est_ids.push_back(t.id), mot.est.push_back(t.state.position_m);
      tracks_[t.id].push_back({{"frame", input.index},
                               {"position_m", {t.state.position_m.x(), t.state.position_m.y(), t.state.position_m.z()}},
                               {"box", {t.state.box.x, t.state.box.y, t.state.box.width, t.state.box.height}}});
    }
    mot_.push_back(std::move(mot));
  }

  void Draw(cv::Mat* canvas) const override {
    for (size_t k = 0; k < objects_.size(); ++k)
      for (int i : objects_[k].pixels)
        if (i < canvas->rows * canvas->cols) {
          const cv::Scalar c = kPalette[k % 8];
          canvas->at<cv::Vec3b>(i / canvas->cols, i % canvas->cols) = {uint8_t(c[0]), uint8_t(c[1]), uint8_t(c[2])};
        }
  }
  bool DrawsOnDepth() const override { return true; }

  void Finish(reports::Result* r) const override {
    r->metrics["hoover_correct"] = hoover_correct_;
    r->metrics["iou"] = segmentation_.mean_iou;
    r->metrics["pq"] = segmentation_.pq;
    r->metrics["success_rate"] = Mean(found_);
    r->metrics["precision"] = Mean(right_);
    const metrics::MotResult m = metrics::ScoreMot(mot_, kPipelineMatchM);
    r->metrics["mota"] = m.mota;
    r->metrics["motp_m"] = m.motp_m;
    r->metrics["hota"] = m.hota;
    r->per_object = per_object_;
  }

  void WriteOutputs(const std::filesystem::path& dir, const std::string& stem) const override {
    nlohmann::json j = scene_json_;
    j["algorithm"] = stem;
    j["startup_ms"] = startup_ms_;
    j["tracks"] = nlohmann::json::array();
    for (const auto& [id, frames] : tracks_) j["tracks"].push_back({{"id", id}, {"frames", frames}});
    std::filesystem::create_directories(dir);
    WriteFileAtomic(dir / (stem + ".scene.json"), j.dump(2) + "\n");
  }

 private:
  void StartUp(const algorithms::SceneDescription& scene, const algorithms::RgbdFrame& input, TruthFrame& truth) {
    objects_ = scene.objects;
    // Planes: Hoover against the visible background planes.
    const PlaneTruth& planes = truth.planes();
    std::vector<int> found(planes.region.size(), 0);
    for (size_t k = 0; k < scene.planes.size(); ++k)
      for (int i : scene.planes[k].pixels) found[i] = static_cast<int>(k) + 1;
    hoover_correct_ = metrics::Hoover(planes.region, found, 0.8).correct;
    // Objects as segments, after the template-guided merging (the objects task scores the
    // clusters before it).
    const ObjectTruth& object_truth = truth.objects();
    std::vector<int> segments(object_truth.id.size(), 0);
    for (size_t k = 0; k < scene.objects.size(); ++k)
      for (int i : scene.objects[k].pixels) segments[i] = static_cast<int>(k) + 1;
    segmentation_ = metrics::ScoreSegmentation(object_truth.id, object_truth.count, segments,
                                               static_cast<int>(scene.objects.size()));
    for (int k = 0; k < object_truth.count; ++k)
      per_object_[scenario_.objects[object_truth.object_index[k]].name]["iou"] = segmentation_.iou_per_gt[k];
    // Objects: each template instance, and each registered scene object, right or not.
    const Eigen::Isometry3d camera_from_world = truth.truth().world_from_depth[0].inverse();
    std::vector<bool> used(scene.objects.size(), false);
    for (size_t o = 0; o < scenario_.objects.size(); ++o) {
      if (scenario_.objects[o].object_class != sim::ObjectClass::kStationary) continue;
      const std::string expected = TemplateOf(scenario_, static_cast<int>(o));
      const algorithms::Template* model = db_.Find(expected);
      if (!model || truth.MeasuredPoints(static_cast<int>(o)).size() < 50) continue;
      const Eigen::Isometry3d gt = camera_from_world * truth.truth().world_from_object[o];
      const Symmetry symmetry = SymmetryOf(scenario_.objects[o]);
      bool hit = false;
      for (size_t k = 0; k < scene.objects.size() && !hit; ++k) {
        const auto& s = scene.objects[k];
        if (s.template_index < 0 || db_.templates[s.template_index].name != expected) continue;
        hit = kRegisterSuccess.Hit(SymmetricRotationErrorDeg(s.camera_from_object.linear(), gt.linear(), symmetry),
                                  metrics::TranslationError(s.camera_from_object.translation(), gt.translation()));
        used[k] = used[k] || hit;
      }
      found_.push_back(hit);
      per_object_[scenario_.objects[o].name]["success_rate"] = hit;
    }
    for (size_t k = 0; k < scene.objects.size(); ++k)
      if (scene.objects[k].template_index >= 0) right_.push_back(used[k]);
    // The scene description.
    nlohmann::json planes_json = nlohmann::json::array(), objects_json = nlohmann::json::array();
    for (const auto& p : scene.planes)
      planes_json.push_back({{"coefficients", {p.coefficients[0], p.coefficients[1], p.coefficients[2], p.coefficients[3]}},
                             {"area_m2", p.area_m2},
                             {"pixels", p.pixels.size()}});
    for (const auto& o : scene.objects) {
      nlohmann::json j = {{"pixels", o.pixels.size()}, {"clusters", o.clusters}};
      if (o.template_index >= 0) {
        j["template"] = db_.templates[o.template_index].name;
        j["fitness"] = o.fitness;
        const Eigen::Matrix4d m = o.camera_from_object.matrix();
        j["camera_from_object"] = {{m(0, 0), m(0, 1), m(0, 2), m(0, 3)}, {m(1, 0), m(1, 1), m(1, 2), m(1, 3)},
                                   {m(2, 0), m(2, 1), m(2, 2), m(2, 3)}, {m(3, 0), m(3, 1), m(3, 2), m(3, 3)}};
      }
      objects_json.push_back(j);
    }
    scene_json_ = {{"scenario", scenario_.name}, {"frame", input.index}, {"planes", planes_json},
                   {"objects", objects_json}};
  }

  std::unique_ptr<algorithms::ScenePipeline> algorithm_;
  const algorithms::TemplateDatabase& db_;
  const sim::Scenario& scenario_;
  int frames_ = 0;
  double startup_ms_ = 0;
  int hoover_correct_ = 0;
  std::map<std::string, std::map<std::string, double>> per_object_;  // iou and success_rate per scenario object
  metrics::SegmentationResult segmentation_;
  std::vector<algorithms::SceneObject> objects_;
  std::vector<double> found_, right_;
  std::vector<metrics::MotFrame> mot_;
  std::map<int, nlohmann::json> tracks_;  // id: frames
  nlohmann::json scene_json_;
};

std::unique_ptr<TaskEvaluator> MakePipeline(const EvaluatorInputs& in) {
  return std::make_unique<PipelineEvaluator>(in.registry.MakeAs<algorithms::ScenePipeline>(in.variant.name),
                                             in.templates, in.scenario);
}

}  // namespace

TaskSpec PipelineTask() {
  return {"pipeline", "seed 000's whole system: planes, objects, registration and tracking from frames alone", true,
          [](const sim::Scenario& s) {
            // The truth of its parts, whatever the scenario's `tasks` list says of them.
            return AnyObject(s, IsPlanar) && (TaskSpecOf("register").has_truth(s) || TaskSpecOf("track").has_truth(s));
          },
          MakePipeline,
          {{"hoover_correct", kHigher, "", true, "Hoover correct background planes"},
           Iou("mean IoU of scene objects (planes and objects)"), kPq,
           {"success_rate", kHigher, "", true, "template objects found and registered within 5 deg, 5 cm"},
           Precision("registered objects that are right / registered objects"),
           kMota, kMotp, kHota}};
}

}  // namespace kinsim::harness
