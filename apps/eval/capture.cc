#include "apps/eval/evaluators.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "algorithms/capture/capture.h"
#include "apps/eval/mesh_io.h"
#include "apps/eval/people.h"
#include "apps/eval/scoring.h"
#include "apps/truth/symmetry.h"
#include "core/atomic_file.h"
#include "metrics/metrics.h"

namespace kinsim::harness {
namespace {

/// A person with fewer valid ideal-depth pixels than this over the rig's sensors at the first
/// frame is not there yet: the capture is not started on it, and it should come as a new object.
constexpr int kMinPresentPx = 2000;
/// The surface scores' threshold (m) and the true surface's sample spacing (m).
constexpr double kTau = 0.02;
constexpr float kSampleSpacingM = 0.005f;
/// A label no variant writes: the pixels of a person not yet tracked, which any new object's
/// label matches.
constexpr uint16_t kAnyNew = 0xFFFF;

/// The capture system (seed 001, Sec. 2.3), started at the first frame on every person there
/// (its true mesh, as the nonrigid task), every semi-static model and the static background
/// (their true surfaces: best cases). Each frame, every sensor's segmentation is scored against
/// the true labels of its valid depth pixels (IoU per tracked object, pooled over frames and
/// sensors), each new object against the person its pixels mostly show, and the tracked
/// vertices as in the nonrigid task; each person's accumulated reference model against its true
/// surface at the first frame, beside the frame's own segment fused alone against the true
/// surface at that frame (F-score at 2 cm).
class CaptureEvaluator final : public TaskEvaluator {
 public:
  CaptureEvaluator(const algorithms::Registry& registry, const algorithms::VariantInfo& variant, const sim::Scenario& scenario)
      : capture_(registry.MakeAs<algorithms::Capture>(variant.name)), scenario_(&scenario) {}

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    algorithms::RigFrame rig;
    rig.sensors.push_back(input);
    FrameOfRig(rig, truth);
  }

  void FrameOfRig(const algorithms::RigFrame& rig, TruthFrame& truth) override {
    if (!started_) Start(rig, truth);
    frame_ms_.push_back(TimeMs([&] { capture_->Frame(rig); }));
    for (size_t b = 0; b < bodies_.size(); ++b) PosedVertices(truth.truth(), bodies_[b], &at_[b], &normals_[b]);
    ScoreVertices();
    ScoreSegments(rig, truth);
    ScoreModels();
    ++frames_;
  }

  /// The first sensor's segmentation: each tracked object and each new one in its colour.
  void Draw(cv::Mat* canvas) const override {
    if (!started_) return;
    const Image<uint16_t>& labels = capture_->Labels(0);
    if (labels.width() != canvas->cols || labels.height() != canvas->rows) return;
    std::map<uint16_t, std::vector<int>> pixels;
    for (int v = 0; v < labels.height(); ++v)
      for (int u = 0; u < labels.width(); ++u)
        if (labels(u, v) >= algorithms::kFirstTracked) pixels[labels(u, v)].push_back(v * labels.width() + u);
    for (const auto& [label, p] : pixels) PaintPixels(p, kPalette[(label - algorithms::kFirstTracked) % 8], canvas);
  }
  bool DrawsOnDepth() const override { return true; }

  void Finish(reports::Result* r) const override {
    const size_t tracked = bodies_.size() + rigids_.size();
    double iou = 0, worst = kNaN;
    int counted = 0;
    for (size_t k = 0; k < tracked; ++k) {
      const double v = union_[k] ? static_cast<double>(intersection_[k]) / union_[k] : kNaN;
      r->per_object[names_[k]]["segmentation_iou"] = v;
      if (std::isnan(v)) continue;
      iou += v, ++counted, worst = std::isnan(worst) ? v : std::min(worst, v);
    }
    r->metrics["segmentation_iou"] = counted ? iou / counted : kNaN;
    r->metrics["segmentation_iou_min"] = worst;
    r->metrics["background_iou"] = background_union_ ? static_cast<double>(background_intersection_) / background_union_ : kNaN;
    r->metrics["false_new_objects"] = frames_ ? false_new_ / frames_ : kNaN;
    // A person never found counts the frames from its first appearance to the end.
    double latency = 0;
    for (const Newcomer& n : newcomers_)
      if (n.first_seen >= 0) latency += std::max(0, (n.found >= 0 ? n.found : frames_) - n.first_seen);
    const auto seen = std::count_if(newcomers_.begin(), newcomers_.end(), [](const Newcomer& n) { return n.first_seen >= 0; });
    r->metrics["new_person_latency_frames"] = seen ? latency / seen : kNaN;
    r->metrics["new_person_iou"] = newcomer_union_ ? static_cast<double>(newcomer_intersection_) / newcomer_union_ : kNaN;
    r->metrics["vertex_error_m"] = Mean(frame_error_);
    r->per_frame["vertex_error_m"] = frame_error_;
    r->per_frame["segmentation_iou"] = frame_iou_;
    const auto last = [](const std::vector<double>& v) { return v.empty() ? kNaN : v.back(); };
    r->metrics["model_fscore_2cm"] = last(model_fscore_);
    r->metrics["model_recall_2cm"] = last(model_recall_);
    r->metrics["model_precision_2cm"] = last(model_precision_);
    r->metrics["frame_model_precision_2cm"] = last(frame_precision_);
    r->metrics["frame_model_fscore_2cm"] = last(frame_fscore_);
    r->metrics["frame_model_recall_2cm"] = last(frame_recall_);
    r->metrics["model_fscore_gain"] = last(model_fscore_) - last(frame_fscore_);
    r->per_frame["model_fscore_2cm"] = model_fscore_;
    r->per_frame["frame_model_fscore_2cm"] = frame_fscore_;
  }

  /// Each person's accumulated reference model, `<stem>_<name>.ply` (binary PLY with vertex
  /// colours, the world as the person stood at the first frame, m).
  void WriteOutputs(const std::filesystem::path& dir, const std::string& stem) const override {
    std::filesystem::create_directories(dir);
    for (size_t b = 0; b < bodies_.size(); ++b)
      WriteFileAtomic(dir / (stem + "_" + names_[b] + ".ply"), MeshPly(capture_->Model(static_cast<int>(b))));
  }

 private:
  struct Newcomer {
    int object = 0;       // in the scenario
    int first_seen = -1;  // the first frame it had kMinPresentPx pixels
    int found = -1;       // the first frame a new object showed it
  };

  void Start(const algorithms::RigFrame& rig, TruthFrame& truth) {
    started_ = true;
    const sim::Scenario& s = *scenario_;
    std::vector<algorithms::BodyReference> bodies;
    std::vector<algorithms::RigidReference> rigids;
    algorithms::RigidReference background;
    expected_.assign(s.objects.size(), algorithms::kNoLabel);
    for (size_t o = 0; o < s.objects.size(); ++o) {
      const sim::ObjectSpec& spec = s.objects[o];
      if (!IsSkinned(spec)) continue;
      if (Present(truth, rig, static_cast<int>(o)) < kMinPresentPx) {
        newcomers_.push_back({static_cast<int>(o)});
        expected_[o] = kAnyNew;
        continue;
      }
      expected_[o] = static_cast<uint16_t>(algorithms::kFirstTracked + bodies_.size());
      bodies_.push_back(static_cast<int>(o)), names_.push_back(spec.name), topology_.push_back(TopologyOf(*spec.mesh));
    }
    at_.resize(bodies_.size()), normals_.resize(bodies_.size());
    for (size_t b = 0; b < bodies_.size(); ++b) {
      PosedVertices(truth.truth(), bodies_[b], &at_[b], &normals_[b]);
      bodies.push_back(BodyReferenceOf(at_[b], normals_[b], topology_[b]));
      reference_surface_.push_back(BodySurface(at_[b], topology_[b], kSampleSpacingM));
    }
    for (size_t o = 0; o < s.objects.size(); ++o) {
      const sim::ObjectSpec& spec = s.objects[o];
      const Eigen::Isometry3d& pose = truth.truth().world_from_object[o];
      if (IsSemiStatic(spec)) {
        expected_[o] = static_cast<uint16_t>(algorithms::kFirstTracked + bodies_.size() + rigids_.size());
        rigids_.push_back(static_cast<int>(o)), names_.push_back(spec.name);
        rigids.push_back(SurfaceReferenceOf(spec, pose, kSemiStaticSpacingM));
      } else if (spec.object_class == sim::ObjectClass::kBackground && spec.mesh) {
        expected_[o] = algorithms::kBackgroundLabel;
        const algorithms::RigidReference part = SurfaceReferenceOf(spec, pose, kSemiStaticSpacingM);
        background.points.insert(background.points.end(), part.points.begin(), part.points.end());
        background.normals.insert(background.normals.end(), part.normals.begin(), part.normals.end());
      }
    }
    intersection_.assign(bodies_.size() + rigids_.size(), 0), union_ = intersection_;
    capture_->Start(bodies, rigids, background);
  }

  /// Object o's valid ideal-depth pixels over the rig's sensors this frame.
  static int Present(TruthFrame& truth, const algorithms::RigFrame& rig, int o) {
    int n = 0;
    for (size_t k = 0; k < rig.sensors.size(); ++k) n += truth.sensor_frame(k).visible_pixels[o];
    return n;
  }

  void ScoreVertices() {
    double sum = 0;
    size_t n = 0;
    for (size_t b = 0; b < bodies_.size(); ++b) {
      const std::vector<Eigen::Vector3d>& tracked = capture_->Tracker().Vertices(static_cast<int>(b));
      for (const int v : topology_[b].surface) sum += (tracked[v] - at_[b][v].cast<double>()).norm(), ++n;
    }
    frame_error_.push_back(n ? sum / n : kNaN);
  }

  void ScoreSegments(const algorithms::RigFrame& rig, TruthFrame& truth) {
    const size_t tracked = bodies_.size() + rigids_.size();
    std::vector<int64_t> inter(tracked, 0), uni(tracked, 0);
    // Per new object (by label), its pixels' true objects.
    std::map<uint16_t, std::map<int, int>> shown;
    std::map<int, int64_t> newcomer_pixels;  // per person not there at the start, its valid pixels
    const uint16_t first_new = static_cast<uint16_t>(algorithms::kFirstTracked + tracked);
    for (size_t k = 0; k < rig.sensors.size(); ++k) {
      const Image<float>& depth = rig.sensors[k].depth_m;
      const Image<uint16_t>& truth_label = truth.sensor_frame(k).ideal.label;
      const Image<uint16_t>& label = capture_->Labels(static_cast<int>(k));
      for (int v = 0; v < depth.height(); ++v)
        for (int u = 0; u < depth.width(); ++u) {
          if (!(depth(u, v) > 0.f)) continue;
          const int o = static_cast<int>(truth_label(u, v)) - 1;
          const uint16_t want = o >= 0 ? expected_[o] : algorithms::kNoLabel, got = label(u, v);
          if (got >= first_new) shown[got][o] += 1;
          if (want == kAnyNew) ++newcomer_pixels[o];
          if (want == algorithms::kBackgroundLabel || got == algorithms::kBackgroundLabel)
            ++background_union_, background_intersection_ += want == got;
          const bool want_tracked = want >= algorithms::kFirstTracked && want < first_new;
          const bool got_tracked = got >= algorithms::kFirstTracked && got < first_new;
          if (want_tracked) ++uni[want - algorithms::kFirstTracked], inter[want - algorithms::kFirstTracked] += got == want;
          if (got_tracked && got != want) ++uni[got - algorithms::kFirstTracked];
        }
    }
    double iou = 0;
    int counted = 0;
    for (size_t i = 0; i < tracked; ++i) {
      intersection_[i] += inter[i], union_[i] += uni[i];
      if (uni[i]) iou += static_cast<double>(inter[i]) / uni[i], ++counted;
    }
    frame_iou_.push_back(counted ? iou / counted : kNaN);
    for (const auto& [l, objects] : shown) {
      const auto best = std::max_element(objects.begin(), objects.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
      const auto it = std::find_if(newcomers_.begin(), newcomers_.end(), [&](const Newcomer& n) { return n.object == best->first; });
      if (it == newcomers_.end()) {
        ++false_new_;
      } else if (it->found < 0) {
        it->found = frames_;
      }
    }
    for (Newcomer& n : newcomers_) {
      if (n.first_seen < 0 && Present(truth, rig, n.object) >= kMinPresentPx) n.first_seen = frames_;
      if (n.found < 0) continue;
      // Once found, the person against the label that shows most of them (a new object's, or
      // the body it became).
      int64_t inter = 0, labelled = 0;
      for (const auto& [l, objects] : shown) {
        const auto it = objects.find(n.object);
        if (it == objects.end() || it->second <= inter) continue;
        inter = it->second, labelled = 0;
        for (const auto& [o, count] : objects) labelled += count;
      }
      newcomer_intersection_ += inter, newcomer_union_ += newcomer_pixels[n.object] + labelled - inter;
    }
  }

  /// Each person's accumulated model against its true surface at the first frame, and the
  /// frame's segment fused alone against its true surface now; means over the people.
  void ScoreModels() {
    if (bodies_.empty()) return;
    double fscore = 0, recall = 0, precision = 0, frame_fscore = 0, frame_recall = 0, frame_precision = 0;
    for (size_t b = 0; b < bodies_.size(); ++b) {
      const auto score = [](const algorithms::ColoredMesh& mesh, const metrics::SurfaceSamples& truth) {
        return metrics::ScoreDistances(metrics::MeshDistances(mesh.vertices, mesh.triangles, truth), kTau);
      };
      const metrics::SurfaceResult model = score(capture_->Model(static_cast<int>(b)), reference_surface_[b]);
      const metrics::SurfaceResult now = score(capture_->FrameModel(static_cast<int>(b)), BodySurface(at_[b], topology_[b], kSampleSpacingM));
      fscore += model.fscore, recall += model.recall, precision += model.precision;
      frame_fscore += now.fscore, frame_recall += now.recall, frame_precision += now.precision;
    }
    const double n = static_cast<double>(bodies_.size());
    model_fscore_.push_back(fscore / n), model_recall_.push_back(recall / n), model_precision_.push_back(precision / n);
    frame_fscore_.push_back(frame_fscore / n), frame_recall_.push_back(frame_recall / n), frame_precision_.push_back(frame_precision / n);
  }

  std::unique_ptr<algorithms::Capture> capture_;
  const sim::Scenario* scenario_ = nullptr;
  bool started_ = false;
  int frames_ = 0;
  std::vector<int> bodies_, rigids_;     // scenario objects tracked
  std::vector<std::string> names_;       // per body, then per model
  std::vector<BodyTopology> topology_;  // per body
  std::vector<uint16_t> expected_;       // per scenario object: the label its pixels should get
  std::vector<Newcomer> newcomers_;      // the people not there at the first frame
  std::vector<metrics::SurfaceSamples> reference_surface_;  // per body, at the first frame
  std::vector<std::vector<Eigen::Vector3f>> at_, normals_;  // per body: this frame's true vertices (reused)
  std::vector<int64_t> intersection_, union_;                // per tracked object, over the frames
  int64_t background_intersection_ = 0, background_union_ = 0, newcomer_intersection_ = 0, newcomer_union_ = 0;
  double false_new_ = 0;
  std::vector<double> frame_error_, frame_iou_, model_fscore_, model_recall_, model_precision_, frame_fscore_, frame_recall_,
      frame_precision_;
};

std::unique_ptr<TaskEvaluator> MakeCapture(const EvaluatorInputs& in) {
  return std::make_unique<CaptureEvaluator>(in.registry, in.variant, in.scenario);
}

}  // namespace

TaskSpec CaptureTask() {
  TaskSpec t{"capture",
             "seed 001's whole capture system (Sec. 2.3): the rig fused and its people and models tracked, each sensor's "
             "depth segmented by correspondence, new people found, each person's frames deformed back and accumulated into "
             "its reference model; started on the true surfaces at the first frame",
             false,
             [](const sim::Scenario& s) {
               return std::count(s.tasks.begin(), s.tasks.end(), "capture") > 0 && AnyObject(s, IsSkinned);
             },
             MakeCapture,
             {{"segmentation_iou", kHigher, "", true,
               "IoU of each tracked person's and model's segment with its true pixels (valid depth pixels of every sensor, "
               "pooled over the frames), mean over them"},
              {"segmentation_iou_min", kHigher, "", true, "the worst tracked object's segmentation IoU"},
              {"background_iou", kHigher, "", true, "the same of the static background's segment"},
              {"false_new_objects", kLower, "", true,
               "new objects per frame (and people referenced from them since) whose pixels mostly show something tracked from "
               "the start, the background or nothing"},
              {"new_person_latency_frames", kLower, "frames", true,
               "frames from a person's first appearance (2000 valid pixels over the rig) to a new object showing them (0 when "
               "found before), mean over the people not there at the first frame (one never found counts every frame since); NaN "
               "without them"},
              {"new_person_iou", kHigher, "", true,
               "from the frame a new person is found on, the IoU of their true pixels with the label showing most of them (the "
               "new object's, or the body it is referenced as), pooled over frames and sensors; NaN without one found"},
              {"vertex_error_m", kLower, "m", true, "the tracked people's mean vertex error, mean over frames (as nonrigid's)"},
              {"model_fscore_2cm", kHigher, "", true,
               "F-score at 2 cm of each person's accumulated reference model against its true surface at the first frame, after "
               "the last frame, mean over the people"},
              {"model_recall_2cm", kHigher, "", true, "its recall at 2 cm: the share of the true surface it covers"},
              {"model_precision_2cm", kHigher, "", true, "its precision at 2 cm: the share of its vertices on the true surface"},
              {"frame_model_fscore_2cm", kHigher, "", true,
               "F-score at 2 cm of the last frame's segment of each person fused alone (the raw single-frame model) against its "
               "true surface then"},
              {"frame_model_recall_2cm", kHigher, "", true, "its recall at 2 cm"},
              {"frame_model_precision_2cm", kHigher, "", true, "its precision at 2 cm"},
              {"model_fscore_gain", kHigher, "", true, "model_fscore_2cm - frame_model_fscore_2cm: what accumulation adds",
               -1}}};
  t.takes_rig = true;
  t.cost_per_frame = 60;  // the whole capture system's frame: about 1.6 s
  return t;
}

}  // namespace kinsim::harness
