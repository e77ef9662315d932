#include "apps/eval/evaluators.h"

#include <algorithm>
#include <limits>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "algorithms/nonrigid/tracker.h"
#include "apps/eval/people.h"
#include "apps/eval/scoring.h"
#include "apps/truth/symmetry.h"
#include "core/stats.h"
#include "metrics/metrics.h"

namespace kinsim::harness {
namespace {

/// A frame whose mean vertex error exceeds this is lost (the 5 cm).
constexpr double kLostM = 0.05;
/// A tracked vertex deeper than this inside a true solid penetrates it (m): tracking noise of a
/// few mm moves a vertex at the seam of two overlapping parts across the seam.
constexpr double kToleranceM = 0.005;

/// A rigid object's mesh vertices at `pose`, in triangle-index order.
void MeshVertices(const sim::Mesh& mesh, const Eigen::Isometry3d& pose, std::vector<Eigen::Vector3f>* out) {
  out->clear();
  const Eigen::Isometry3f p = pose.cast<float>();
  for (const sim::MeshPart& part : mesh.parts)
    for (const Eigen::Vector3f& v : part.positions) out->push_back(p * v);
}

/// Non-rigid tracking (seed 001, Sec. 2.2): the variant is started on every person's true mesh
/// at the first frame, its surface vertices flagged observed (a best case: the paper's
/// reference is a fused scan in the open pose), and tracks it through the rig; each frame,
/// every tracked surface vertex is scored against the true position of the vertex it was made
/// from, against the true solids (the closed components of every body's posed mesh: more than
/// kToleranceM inside one other than its own, where its true counterpart is not, is a
/// penetration) and against the tracked body's own other components (a self-intersection).
/// Every other object but the background is a semi-static model, started on its true surface
/// (points 2 cm apart) and scored by its motion's rotation and translation error (the latter
/// at its centre); its closed components are true solids too.
class NonrigidEvaluator final : public TaskEvaluator {
 public:
  NonrigidEvaluator(const algorithms::Registry& registry, const algorithms::VariantInfo& variant, const sim::Scenario& scenario)
      : tracker_(registry.MakeAs<algorithms::NonrigidTracker>(variant.name)) {
    for (size_t o = 0; o < scenario.objects.size(); ++o)
      if (IsSkinned(scenario.objects[o])) {
        bodies_.push_back(static_cast<int>(o)), names_.push_back(scenario.objects[o].name);
        topology_.push_back(TopologyOf(*scenario.objects[o].mesh));
        skins_.push_back(scenario.objects[o].skin.get());
      }
    for (size_t o = 0; o < scenario.objects.size(); ++o)
      if (IsSemiStatic(scenario.objects[o])) {
        const sim::ObjectSpec& spec = scenario.objects[o];
        rigids_.push_back({static_cast<int>(o)}), names_.push_back(spec.name), topology_.push_back(SolidTopology(*spec.mesh));
      }
    body_error_.assign(bodies_.size(), 0.0);
    at_.resize(bodies_.size() + rigids_.size()), normals_.resize(bodies_.size()), tracked_.resize(bodies_.size());
    rigid_error_.assign(rigids_.size(), {0.0, 0.0});
    scenario_ = &scenario;
  }

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    algorithms::RigFrame rig;
    rig.sensors.push_back(input);
    FrameOfRig(rig, truth);
  }

  void FrameOfRig(const algorithms::RigFrame& rig, TruthFrame& truth) override {
    for (size_t b = 0; b < bodies_.size(); ++b) PosedVertices(truth.truth(), bodies_[b], &at_[b], &normals_[b]);
    for (size_t r = 0; r < rigids_.size(); ++r)
      MeshVertices(*scenario_->objects[rigids_[r].object].mesh, truth.truth().world_from_object[rigids_[r].object],
                   &at_[bodies_.size() + r]);
    if (!started_) {
      started_ = true;
      std::vector<algorithms::RigidReference> models(rigids_.size());
      for (size_t r = 0; r < rigids_.size(); ++r) {
        Rigid& rigid = rigids_[r];
        rigid.world_from_start = truth.truth().world_from_object[rigid.object];
        models[r] = SurfaceReferenceOf(scenario_->objects[rigid.object], rigid.world_from_start, kSemiStaticSpacingM);
        for (const Eigen::Vector3d& p : models[r].points) rigid.centre += p / static_cast<double>(models[r].points.size());
      }
      std::vector<algorithms::BodyReference> references;
      for (size_t b = 0; b < bodies_.size(); ++b) references.push_back(BodyReferenceOf(at_[b], normals_[b], topology_[b]));
      tracker_->Start(references, models);
      // Fig. 4's measure: the share of graph edges between nodes on different body parts.
      // A skin without part labels (a file's) has none.
      double share = 0;
      for (size_t b = 0; b < bodies_.size(); ++b) {
        std::vector<int> part;
        for (const std::vector<uint8_t>& labels : skins_[b]->vertex_part) part.insert(part.end(), labels.begin(), labels.end());
        share += part.size() == at_[b].size() ? algorithms::CrossPartEdgeShare(tracker_->Graph(static_cast<int>(b)), part) : kNaN;
      }
      cross_part_share_ = share / bodies_.size();
    }
    frame_ms_.push_back(TimeMs([&] { tracker_->Track(rig); }));
    Score();
    ScoreRigid(truth.truth());
  }

  void Draw(cv::Mat*) const override {}
  bool DrawsOnDepth() const override { return true; }

  void Finish(reports::Result* r) const override {
    std::vector<double> all = errors_;
    const double frames = static_cast<double>(frame_error_.size());
    r->metrics["vertex_error_m"] = frames ? Mean(frame_error_) : kNaN;
    r->metrics["vertex_error_p95_m"] = all.empty() ? kNaN : QuantileInPlace(all, 0.95);
    r->metrics["vertex_error_max_frame_m"] = frames ? *std::max_element(frame_error_.begin(), frame_error_.end()) : kNaN;
    r->metrics["lost_frames"] =
        static_cast<double>(std::count_if(frame_error_.begin(), frame_error_.end(), [](double e) { return e > kLostM; }));
    r->metrics["penetration_count"] = frames ? penetrations_ / frames : kNaN;
    r->metrics["penetration_depth_m"] = penetrations_ ? depth_sum_ / penetrations_ : 0.0;
    r->metrics["penetration_depth_max_m"] = depth_max_;
    r->metrics["self_intersection_count"] = frames ? self_penetrations_ / frames : kNaN;
    r->metrics["graph_cross_part_share"] = cross_part_share_;
    double rotation = 0, translation = 0;
    for (size_t m = 0; m < rigids_.size(); ++m) {
      const double mr = frames ? rigid_error_[m].first / frames : kNaN, mt = frames ? rigid_error_[m].second / frames : kNaN;
      rotation += mr, translation += mt;
      r->per_object[names_[bodies_.size() + m]]["rigid_rotation_error_deg"] = mr;
      r->per_object[names_[bodies_.size() + m]]["rigid_translation_error_m"] = mt;
    }
    r->metrics["rigid_rotation_error_deg"] = rigids_.empty() ? kNaN : rotation / rigids_.size();
    r->metrics["rigid_translation_error_m"] = rigids_.empty() ? kNaN : translation / rigids_.size();
    r->per_frame["vertex_error_m"] = frame_error_;
    r->per_frame["penetration_count"] = frame_penetrations_;
    if (!rigids_.empty()) {
      r->per_frame["rigid_rotation_error_deg"] = frame_rotation_;
      r->per_frame["rigid_translation_error_m"] = frame_translation_;
    }
    for (size_t b = 0; b < bodies_.size(); ++b) r->per_object[names_[b]]["vertex_error_m"] = frames ? body_error_[b] / frames : kNaN;
  }

 private:
  struct Box {
    int body, component;  // body: a person, or bodies_.size() + a semi-static model
    Eigen::AlignedBox3f box;
  };
  struct Rigid {
    int object = 0;                                   // in the scenario
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // its surface points' mean, world frame, at the start
    Eigen::Isometry3d world_from_start = Eigen::Isometry3d::Identity();
  };

  /// Each model's tracked motion against its true one since the first frame: the rotation's
  /// angle (deg) and where each puts the model's centre.
  void ScoreRigid(const sim::FrameTruth& truth) {
    if (rigids_.empty()) return;
    double rotation = 0, translation = 0;
    for (size_t m = 0; m < rigids_.size(); ++m) {
      const Rigid& rigid = rigids_[m];
      const algorithms::RigidMotion& est = tracker_->Motion(static_cast<int>(m));
      const Eigen::Isometry3d motion = truth.world_from_object[rigid.object] * rigid.world_from_start.inverse();
      const Eigen::Vector3d& centre = rigid.centre;
      const Eigen::Quaterniond q(motion.linear());
      const double r = est.rotation.angularDistance(q) * 180 / M_PI;
      const double t = (est.rotation * centre + est.translation - motion * centre).norm();
      rigid_error_[m].first += r, rigid_error_[m].second += t, rotation += r, translation += t;
    }
    frame_rotation_.push_back(rotation / rigids_.size()), frame_translation_.push_back(translation / rigids_.size());
  }

  static double Mean(const std::vector<double>& v) {
    double s = 0;
    for (const double x : v) s += x;
    return v.empty() ? kNaN : s / v.size();
  }

  /// Each component's box in `at` (per body, its vertices), to test a point against few of them.
  void Boxes(const std::vector<std::vector<Eigen::Vector3f>>& at, std::vector<Box>* boxes) const {
    boxes->clear();
    for (size_t b = 0; b < at.size(); ++b)
      for (size_t c = 0; c < topology_[b].triangles.size(); ++c) {
        Eigen::AlignedBox3f box;
        for (const Eigen::Vector3i& t : topology_[b].triangles[c])
          for (int k = 0; k < 3; ++k) box.extend(at[b][t[k]]);
        boxes->push_back({static_cast<int>(b), static_cast<int>(c), box});
      }
  }

  void Score() {
    for (size_t b = 0; b < bodies_.size(); ++b) {
      const std::vector<Eigen::Vector3d>& tracked = tracker_->Vertices(static_cast<int>(b));
      tracked_[b].resize(tracked.size());
      for (size_t i = 0; i < tracked.size(); ++i) tracked_[b][i] = tracked[i].cast<float>();
    }
    Boxes(at_, &boxes_);
    Boxes(tracked_, &tracked_boxes_);
    double frame_sum = 0;
    size_t frame_n = 0;
    int penetrating = 0, self = 0;
    for (size_t b = 0; b < bodies_.size(); ++b) {
      const std::vector<int>& surface = topology_[b].surface;
      double body_sum = 0;
      for (const int v : surface) {
        const Eigen::Vector3f& p = tracked_[b][v];
        const double e = (p - at_[b][v]).cast<double>().norm();
        errors_.push_back(e), body_sum += e;
        const double depth = Depth(at_, boxes_, b, v, p, false);
        if (depth > kToleranceM && !(Depth(at_, boxes_, b, v, at_[b][v], false) > kToleranceM))
          ++penetrating, depth_sum_ += depth, depth_max_ = std::max(depth_max_, depth);
        self += Depth(tracked_, tracked_boxes_, b, v, p, true) > kToleranceM && !(Depth(at_, boxes_, b, v, at_[b][v], true) > kToleranceM);
      }
      frame_sum += body_sum, frame_n += surface.size();
      body_error_[b] += surface.empty() ? 0.0 : body_sum / surface.size();
    }
    frame_error_.push_back(frame_n ? frame_sum / frame_n : kNaN);
    frame_penetrations_.push_back(penetrating);
    penetrations_ += penetrating;
    self_penetrations_ += self;
  }

  /// How deep `p`, standing for body b's vertex v, lies inside the solids of `at` (the closed
  /// components of every body and model there, `boxes` theirs; of body b alone when
  /// `own_body`) but its own component (m; 0 outside).
  double Depth(const std::vector<std::vector<Eigen::Vector3f>>& at, const std::vector<Box>& boxes, size_t b, int v,
               const Eigen::Vector3f& p, bool own_body) const {
    double deepest = 0;
    for (const Box& box : boxes) {
      if (own_body && box.body != static_cast<int>(b)) continue;
      if ((box.body == static_cast<int>(b) && box.component == topology_[b].component[v]) || !box.box.contains(p)) continue;
      deepest = std::max(deepest, DepthInside(p, at[box.body], topology_[box.body].triangles[box.component]));
    }
    return deepest;
  }

  std::unique_ptr<algorithms::NonrigidTracker> tracker_;
  const sim::Scenario* scenario_ = nullptr;
  std::vector<int> bodies_;  // scenario objects tracked
  std::vector<Rigid> rigids_;
  std::vector<std::string> names_;       // per body, then per model
  std::vector<BodyTopology> topology_;  // per body, then per model
  std::vector<const sim::Skin*> skins_;  // per body: its body-part labels
  bool started_ = false;
  std::vector<std::vector<Eigen::Vector3f>> at_, normals_;  // per body (then per model, at_): this frame's true vertices (reused)
  std::vector<std::pair<double, double>> rigid_error_;     // per model: the sums over frames of its rotation (deg) and centre (m) errors
  std::vector<std::vector<Eigen::Vector3f>> tracked_;      // per body: this frame's tracked vertices (reused)
  std::vector<Box> boxes_, tracked_boxes_;                  // this frame's components, true and tracked (reused)
  std::vector<double> errors_, frame_error_, frame_penetrations_, body_error_, frame_rotation_, frame_translation_;
  double penetrations_ = 0, depth_sum_ = 0, depth_max_ = 0, self_penetrations_ = 0, cross_part_share_ = kNaN;
};

std::unique_ptr<TaskEvaluator> MakeNonrigid(const EvaluatorInputs& in) {
  return std::make_unique<NonrigidEvaluator>(in.registry, in.variant, in.scenario);
}

}  // namespace

algorithms::BodyReference BodyReferenceOf(const std::vector<Eigen::Vector3f>& at, const std::vector<Eigen::Vector3f>& normals,
                                          const BodyTopology& topology) {
  algorithms::BodyReference r;
  for (size_t i = 0; i < at.size(); ++i) r.vertices.push_back(at[i].cast<double>()), r.normals.push_back(normals[i].cast<double>());
  r.observed.assign(at.size(), 0);
  for (const int i : topology.surface) r.observed[i] = 1;
  return r;
}

algorithms::RigidReference SurfaceReferenceOf(const sim::ObjectSpec& o, const Eigen::Isometry3d& pose, float spacing_m) {
  algorithms::RigidReference r;
  WorldSurface(o, spacing_m, pose, &r.points, &r.normals);
  return r;
}

metrics::SurfaceSamples BodySurface(const std::vector<Eigen::Vector3f>& at, const BodyTopology& topology, float spacing_m) {
  std::vector<uint8_t> surface(at.size(), 0);
  for (const int i : topology.surface) surface[i] = 1;
  std::vector<Eigen::Vector3i> triangles;
  for (const std::vector<Eigen::Vector3i>& component : topology.triangles)
    for (const Eigen::Vector3i& t : component)
      if (surface[t[0]] && surface[t[1]] && surface[t[2]]) triangles.push_back(t);
  metrics::SurfaceSamples out;
  out.spacing = spacing_m;
  SampleTriangles(
      triangles.size(),
      [&](size_t t, Eigen::Vector3f* a, Eigen::Vector3f* b, Eigen::Vector3f* c) {
        *a = at[triangles[t][0]], *b = at[triangles[t][1]], *c = at[triangles[t][2]];
      },
      spacing_m, &out.points, &out.normals);
  size_t kept = 0;  // a degenerate triangle's points have no normal
  for (size_t i = 0; i < out.points.size(); ++i)
    if (out.normals[i].allFinite()) out.points[kept] = out.points[i], out.normals[kept] = out.normals[i], ++kept;
  out.points.resize(kept), out.normals.resize(kept);
  return out;
}

TaskSpec NonrigidTask() {
  TaskSpec t{"nonrigid",
             "people tracked through the rig by an embedded deformation graph each (seed 001, Sec. 2.2), started on their "
             "true surface at the first frame and scored per vertex against the exact skinned truth",
             false,
             [](const sim::Scenario& s) {
               return std::count(s.tasks.begin(), s.tasks.end(), "nonrigid") > 0 && AnyObject(s, IsSkinned);
             },
             MakeNonrigid,
             {{"vertex_error_m", kLower, "m", true,
               "mean over frames of the mean distance from each tracked vertex to the true position of the vertex it was made from"},
              {"vertex_error_p95_m", kLower, "m", true, "95th percentile of that distance over every vertex of every frame"},
              {"vertex_error_max_frame_m", kLower, "m", true, "the worst frame's mean vertex error"},
              {"lost_frames", kLower, "frames", true, "frames whose mean vertex error exceeds 5 cm"},
              {"penetration_count", kLower, "", true,
               "tracked vertices per frame more than 5 mm inside a true solid other than their own (another person, another part "
               "of their body: a closed component of the posed mesh) where the true vertex is not"},
              {"penetration_depth_m", kLower, "m", true, "mean depth of those vertices below the solid's surface (0 when none)"},
              {"penetration_depth_max_m", kLower, "m", true, "the deepest of them"},
              {"self_intersection_count", kLower, "", true,
               "tracked surface vertices per frame more than 5 mm inside another part of their own tracked body (the tracked "
               "mesh's closed components: the model passing through itself, what E_insct forbids) where the true vertex is not "
               "inside its own body (a bent joint's)"},
              {"graph_cross_part_share", kLower, "", false,
               "share of the deformation graph's edges whose nodes lie on different body parts (seed 001's Fig. 4: a graph "
               "built with the arms folded joins arm and chest), mean over the people"},
              {"rigid_rotation_error_deg", kLower, "deg", true,
               "semi-static models (every object but the background and the people, Eq. 1): mean over frames and models of the "
               "angle between the tracked and the true rotation since the first frame"},
              {"rigid_translation_error_m", kLower, "m", true,
               "the same of the distance between where the tracked and the true motion put the model's centre"}}};
  t.takes_rig = true;
  t.cost_per_frame = 25;  // a frame of the rig's tracker: 0.3-0.7 s against a typical variant's 20 ms
  return t;
}

}  // namespace kinsim::harness
