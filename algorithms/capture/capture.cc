#include "algorithms/capture/capture.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <tuple>

#include "algorithms/fusion/fusion.h"
#include "core/check.h"

namespace kinsim::algorithms {

std::vector<ParamField> SegmentOptions::Fields() {
  return {{"delta_m", &delta_m, "the paper's delta: a depth pixel's candidates lie within this of a tracked surface (m)",
           InOpenClosed(0, 1)},
          {"noise_sigmas", &noise_sigmas, "a far pixel's candidates lie within this many sigmas of its depth noise, if beyond delta_m",
           AtLeast(0)},
          {"w_normal", &w_normal, "the normals' disagreement's weight in a candidate's cost", AtLeast(0)},
          {"w_color", &w_color, "the chromaticities' disagreement's weight in a candidate's cost", AtLeast(0)},
          {"color_sigma", &color_sigma, "a chromaticity difference that costs w_color", Above(0)},
          {"grow_rings", &grow_rings, "passes in which an unmatched pixel takes a labelled neighbour's label", In(0, 50)},
          {"grow_step_m", &grow_step_m, "how near a labelled neighbour's point an unmatched pixel's must be (m)", Above(0)},
          {"new_cell_m", &new_cell_m, "the cells joining unmatched points into connected components (m)", InOpenClosed(0, 1)},
          {"new_cell_pixels", &new_cell_pixels, "the unmatched pixels a cell needs to join a component", In(1, 100000)},
          {"new_min_pixels", &new_min_pixels, "the pixels a component needs to be a new object", In(1, 10000000)},
          {"new_min_extent_m", &new_min_extent_m, "the box side a component needs to be a new object (m)", AtLeast(0)}};
}

std::vector<ParamField> DouFuchsOptions::Fields() {
  std::vector<ParamField> f = segment.Fields();
  f.push_back({"tracker", &tracker, "the nonrigid variant that tracks the people and models (step 2)"});
  f.push_back({"tracker_options", &tracker_options,
               "the tracker's options set otherwise than its variant's, as OPTION=VALUE,... (e.g. w_clr=10,w_insct=0)"});
  f.push_back({"model_voxel_m", &model.voxel_m, "the reference models' voxel edge (m)", InOpenClosed(0, 1)});
  f.push_back({"model_truncation_m", &model.truncation_m, "the reference models' truncation (m), at least a voxel",
               InOpenClosed(0, 1)});
  f.push_back({"model_min_weight", &model.min_weight, "the weight every corner of a marching cube of a model needs", Above(0)});
  f.push_back({"splat_radius_m", &splat_radius_m, "each fused point's splat about its normal line (m)", InOpenClosed(0, 1)});
  f.push_back({"max_offset_m", &max_offset_m,
               "a segment's point farther than this from the fused observation's surface is not fused; the others are moved "
               "onto it (m)", Above(0)});
  f.push_back({"max_residual_m", &max_residual_m,
               "a segment's point farther than this from its tracked vertex's tangent plane is not accumulated (m)", Above(0)});
  f.push_back({"reference_frames", &reference_frames,
               "a new object seen this many frames running becomes a person (0: never, the default: see capture.h)",
               In(0, 1000)});
  f.push_back({"reference_growth", &reference_growth,
               "... and its pixels grew by at most this share of them since the last frame (whole in view)", AtLeast(0)});
  f.push_back({"warp_reach_m", &warp_reach_m, "how far a point looks for its nearest backward node (m)", Above(0)});
  return f;
}

namespace {

const Registry& Trackers() {
  static const Registry r = [] {
    Registry registry;
    RegisterNonrigid(registry);
    return registry;
  }();
  return r;
}

/// A colour's chromaticity (each channel over their sum); negative where it is black.
Eigen::Vector3f Chroma(const Rgb8& c) {
  const float sum = static_cast<float>(c.r) + c.g + c.b;
  if (!(sum > 0.f)) return Eigen::Vector3f::Constant(-1.f);
  return Eigen::Vector3f(c.r, c.g, c.b) / sum;
}

}  // namespace

Params DouFuchsOptions::TrackerParams() const {
  Params out;
  size_t start = 0;
  while (start < tracker_options.size()) {
    const size_t end = std::min(tracker_options.find(',', start), tracker_options.size());
    const std::string item = tracker_options.substr(start, end - start);
    const size_t eq = item.find('=');
    KINSIM_THROW_UNLESS(eq != std::string::npos && eq > 0 && eq + 1 < item.size(), "capture: tracker_options item '", item,
                        "': expected OPTION=VALUE");
    out[item.substr(0, eq)] = ParseParamValue(item.substr(eq + 1));
    start = end + 1;
  }
  return out;
}

void DouFuchsOptions::Check() const {
  model.Check();
  const VariantInfo* info = Trackers().Find(tracker);
  KINSIM_THROW_UNLESS(info != nullptr, "capture: tracker '", tracker, "' is no nonrigid variant");
  Trackers().Make(tracker, TrackerParams());  // an option the tracker does not have, or out of its range, fails here
}

void SurfaceMatcher::Build(const std::vector<Eigen::Vector3f>& points, std::vector<Eigen::Vector3f> normals,
                           std::vector<uint16_t> labels, const SegmentOptions& options) {
  KINSIM_DEMAND(normals.size() == points.size() && labels.size() == points.size());
  o_ = options;
  grid_.Build(points, static_cast<float>(options.delta_m));
  normals_ = std::move(normals), labels_ = std::move(labels);
}

float CandidateRadius(const SegmentOptions& o, float z) {
  const float sigma = 0.0012f + 0.0019f * (z - 0.4f) * (z - 0.4f);
  return std::max(static_cast<float>(o.delta_m), static_cast<float>(o.noise_sigmas) * sigma);
}

int SurfaceMatcher::Match(const Eigen::Vector3f& p, float radius, const Eigen::Vector3f& n, const Eigen::Vector3f& chroma,
                          const std::vector<Eigen::Vector3f>& point_chroma) const {
  const float delta2 = radius * radius;
  const float w_normal = static_cast<float>(o_.w_normal) * 0.5f, w_color = static_cast<float>(o_.w_color);
  const float inv_sigma2 = static_cast<float>(1 / (o_.color_sigma * o_.color_sigma));
  const bool has_normal = n.squaredNorm() > 0.f, has_chroma = chroma.x() >= 0.f;
  int best = -1;
  float best_cost = std::numeric_limits<float>::infinity();
  grid_.ForEachWithin(p, delta2, [&](int i, float d2) {
    float cost = d2 / delta2;
    if (has_normal) cost += w_normal * (1.f - n.dot(normals_[i]));
    if (has_chroma && point_chroma[i].x() >= 0.f) cost += w_color * std::min(1.f, (chroma - point_chroma[i]).squaredNorm() * inv_sigma2);
    if (cost < best_cost || (cost == best_cost && i < best)) best_cost = cost, best = i;
  });
  return best;
}

BackwardGraph BuildBackwardGraph(const DeformationGraph& graph, const std::vector<NodeTransform>& transforms,
                                 const BucketGrid& observed, double delta_m) {
  KINSIM_DEMAND(transforms.size() == graph.nodes.size());
  BackwardGraph out;
  std::vector<int> backward(graph.nodes.size(), -1);
  const float delta2 = static_cast<float>(delta_m * delta_m);
  for (size_t j = 0; j < graph.nodes.size(); ++j) {
    const int k = observed.Nearest((graph.nodes[j] + transforms[j].t).cast<float>(), delta2);
    if (k < 0) continue;
    backward[j] = static_cast<int>(out.forward.size());
    out.forward.push_back(static_cast<int>(j)), out.positions.push_back(observed.points()[k]);
  }
  out.neighbours.resize(out.forward.size());
  for (size_t b = 0; b < out.forward.size(); ++b)
    for (const int j : graph.neighbours[out.forward[b]])
      if (backward[j] >= 0) out.neighbours[b].push_back(backward[j]);
  return out;
}

BackwardWarp::BackwardWarp(const DeformationGraph& graph, const std::vector<NodeTransform>& transforms, BackwardGraph backward,
                           double reach_m)
    : graph_(graph), backward_(std::move(backward)), kept_(graph.nodes.size(), -1), reach2_(static_cast<float>(reach_m * reach_m)) {
  for (size_t b = 0; b < backward_.forward.size(); ++b) kept_[backward_.forward[b]] = static_cast<int>(b);
  for (const int j : backward_.forward) {
    Eigen::Matrix3d inverse = Eigen::Matrix3d::Identity();
    bool invertible = false;
    transforms[j].a.computeInverseWithCheck(inverse, invertible, 1e-9);
    inverse_.push_back(invertible ? Eigen::Matrix3f(inverse.cast<float>()) : Eigen::Matrix3f::Identity());
    origin_.push_back(graph.nodes[j].cast<float>()), moved_.push_back((graph.nodes[j] + transforms[j].t).cast<float>());
  }
  nodes_.Build(backward_.positions, static_cast<float>(reach_m));
}

bool BackwardWarp::Warp(const Eigen::Vector3f& p, const Eigen::Vector3f& n, Eigen::Vector3f* reference,
                        Eigen::Vector3f* normal) const {
  const int k0 = nodes_.Nearest(p, reach2_);
  if (k0 < 0) return false;
  // The nearest node and its neighbours by distance; the kNodesPerVertex nearest blend, each
  // weighted (1 - d / d_max)^2 with d_max the next one's distance (Sumner et al.).
  constexpr int kMax = 16;
  std::array<std::pair<float, int>, kMax> near;
  int count = 0;
  near[count++] = {(backward_.positions[k0] - p).norm(), k0};
  for (const int k : backward_.neighbours[k0])
    if (count < kMax) near[count++] = {(backward_.positions[k] - p).norm(), k};
  std::sort(near.begin(), near.begin() + count);
  const int used = std::min(count, DeformationGraph::kNodesPerVertex);
  const float d_max = count > used ? near[used].first : 1.5f * near[used - 1].first + 1e-6f;
  float weights[DeformationGraph::kNodesPerVertex], sum = 0;
  for (int i = 0; i < used; ++i) {
    const float w = 1.f - near[i].first / d_max;
    weights[i] = w * w, sum += weights[i];
  }
  if (!(sum > 0.f)) weights[0] = sum = 1.f;
  int nodes[DeformationGraph::kNodesPerVertex];
  for (int i = 0; i < used; ++i) nodes[i] = near[i].second;
  return Blend(nodes, weights, used, sum, p, n, reference, normal);
}

bool BackwardWarp::WarpAs(int vertex, const Eigen::Vector3f& p, const Eigen::Vector3f& n, Eigen::Vector3f* reference,
                          Eigen::Vector3f* normal) const {
  KINSIM_DEMAND(vertex >= 0 && static_cast<size_t>(vertex) < graph_.vertex_nodes.size());
  int nodes[DeformationGraph::kNodesPerVertex];
  float weights[DeformationGraph::kNodesPerVertex], sum = 0;
  int used = 0;
  for (int i = 0; i < DeformationGraph::kNodesPerVertex; ++i) {
    const int j = graph_.vertex_nodes[vertex][i];
    if (j < 0 || kept_[j] < 0 || !(graph_.vertex_weights[vertex][i] > 0)) continue;
    nodes[used] = kept_[j], weights[used] = static_cast<float>(graph_.vertex_weights[vertex][i]), sum += weights[used], ++used;
  }
  if (used == 0) return Warp(p, n, reference, normal);
  return Blend(nodes, weights, used, sum, p, n, reference, normal);
}

bool BackwardWarp::Blend(const int* nodes, const float* weights, int count, float sum, const Eigen::Vector3f& p,
                         const Eigen::Vector3f& n, Eigen::Vector3f* reference, Eigen::Vector3f* normal) const {
  Eigen::Vector3f r = Eigen::Vector3f::Zero(), m = Eigen::Vector3f::Zero();
  for (int i = 0; i < count; ++i) {
    const int k = nodes[i];
    const float w = weights[i] / sum;
    r += w * (origin_[k] + inverse_[k] * (p - moved_[k]));
    m += w * (inverse_[k] * n);
  }
  if (!(m.squaredNorm() > 0.f)) return false;
  *reference = r, *normal = m.normalized();
  return true;
}

namespace {

/// Seed 001's capture system (capture.h).
class DouFuchs final : public Capture {
 public:
  explicit DouFuchs(const DouFuchsOptions& o) : o_(o), tracker_(Trackers().MakeAs<NonrigidTracker>(o.tracker, o.TrackerParams())) {}

  void Start(const std::vector<BodyReference>& bodies, const std::vector<RigidReference>& rigids,
             const RigidReference& background) override {
    KINSIM_THROW_UNLESS(background.normals.size() == background.points.size(), "capture: the background has ",
                        background.points.size(), " points and ", background.normals.size(), " normals");
    tracker_->Start(bodies, rigids);
    background_ = background;
    observed_.clear(), body_label_.clear(), models_.clear(), frame_models_.clear(), owner_.clear(), candidates_.clear();
    // The matcher's surfaces in a fixed order: each body's observed vertices, each model's
    // points, the background's, then each body referenced later; their chromaticities learnt
    // from the pixels matched to them.
    for (size_t b = 0; b < bodies.size(); ++b) AddBody(bodies[b], static_cast<uint16_t>(kFirstTracked + b));
    for (size_t r = 0; r < rigids.size(); ++r)
      for (size_t i = 0; i < rigids[r].points.size(); ++i)
        owner_.push_back({-1, static_cast<int>(r), static_cast<int>(i), static_cast<uint16_t>(kFirstTracked + bodies.size() + r)});
    for (size_t i = 0; i < background.points.size(); ++i) owner_.push_back({-1, -1, static_cast<int>(i), kBackgroundLabel});
    chroma_.assign(owner_.size(), Eigen::Vector3f::Constant(-1.f));
    chroma_count_.assign(owner_.size(), 0);
    next_label_ = static_cast<uint16_t>(kFirstTracked + bodies.size() + rigids.size());
    started_ = true;
  }

  void Frame(const RigFrame& rig) override {
    KINSIM_THROW_UNLESS(started_, "capture: a frame before Start");
    tracker_->Track(rig);
    BuildMatcher();
    const size_t sensors = rig.sensors.size();
    scratch_.resize(sensors);
    const TsdfVolume* field = tracker_->Observation();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, sensors, 1), [&](const tbb::blocked_range<size_t>& range) {
      for (size_t k = range.begin(); k < range.end(); ++k) Segment(rig.sensors[k], field, &scratch_[k]);
    });
    FindNewObjects();
    Learn();
    const size_t bodies = observed_.size();  // a body referenced now is accumulated from the next frame
    tbb::parallel_for(tbb::blocked_range<size_t>(0, bodies, 1), [&](const tbb::blocked_range<size_t>& range) {
      for (size_t b = range.begin(); b < range.end(); ++b) Accumulate(b);
    });
    Reference(rig);
  }

  const NonrigidTracker& Tracker() const override { return *tracker_; }
  const Image<uint16_t>& Labels(int sensor) const override {
    KINSIM_DEMAND(sensor >= 0 && static_cast<size_t>(sensor) < scratch_.size());
    return scratch_[sensor].labels;
  }
  const std::vector<NewObject>& NewObjects() const override { return new_objects_; }
  int BodyCount() const override { return static_cast<int>(observed_.size()); }
  uint16_t BodyLabel(int b) const override {
    KINSIM_DEMAND(b >= 0 && static_cast<size_t>(b) < body_label_.size());
    return body_label_[b];
  }
  ColoredMesh Model(int b) const override { return ModelAt(models_, b).ExtractMesh(); }
  ColoredMesh FrameModel(int b) const override { return ModelAt(frame_models_, b).ExtractMesh(); }

 private:
  /// One sensor's frame as segmented: per depth pixel its point (world), its normal (the
  /// observation's gradient; zero where it has none), its colour, the surface point it matched
  /// (-1: none) and its label.
  struct Scratch {
    Image<uint16_t> labels, previous;
    std::vector<Eigen::Vector3f> points, normals, colors, chroma;  // points NaN where there is no depth
    std::vector<float> offsets;  // the observation's signed distance at the point (with its normal)
    std::vector<int> match;
    Image<Rgb8> rgb;  // the colour registered to the depth image
  };
  struct Owner {
    int body, rigid;  // whose point: a body's, a model's, or (both -1) the background's
    int index;        // its vertex or point
    uint16_t label;
  };
  /// A new object seen in consecutive frames (each within 30 cm of the last), and its centroid's
  /// last motion.
  struct Candidate {
    Eigen::Vector3d centroid, velocity = Eigen::Vector3d::Zero();  // m, m a frame
    int frames = 1;
    int pixels = 0, growth = 0;  // this frame's, and how many more than the last frame's
  };

  /// Body b's state beside the tracker's, its points among the matcher's.
  void AddBody(const BodyReference& body, uint16_t label) {
    const int b = static_cast<int>(observed_.size());
    observed_.push_back(body.observed.empty() ? std::vector<uint8_t>(body.vertices.size(), 1) : body.observed);
    body_label_.push_back(label);
    models_.emplace_back(o_.model), frame_models_.emplace_back(o_.model);
    for (size_t i = 0; i < body.vertices.size(); ++i)
      if (observed_[b][i]) owner_.push_back({b, -1, static_cast<int>(i), label});
    chroma_.resize(owner_.size(), Eigen::Vector3f::Constant(-1.f)), chroma_count_.resize(owner_.size(), 0);
  }

  /// Sec. 2.3's new people: a new object seen in reference_frames frames running becomes a
  /// body, its reference the fused surface of its pixels in this frame (every sensor's, in the
  /// tracker's volume), tracked from the next frame on.
  void Reference(const RigFrame& rig) {
    std::vector<Candidate> next;
    for (const NewObject& o : new_objects_) {
      Candidate c{o.centroid};
      c.pixels = c.growth = o.pixels;
      for (const Candidate& last : candidates_)
        if ((last.centroid - o.centroid).norm() < 0.3 && last.frames + 1 > c.frames)
          c.frames = last.frames + 1, c.velocity = o.centroid - last.centroid, c.growth = o.pixels - last.pixels;
      // Referenced once whole in view: seen reference_frames running, no longer growing.
      if (o_.reference_frames > 0 && c.frames >= o_.reference_frames && c.growth <= o_.reference_growth * c.pixels &&
          next_label_ < 0xFFF0) {
        BodyReference body = FusedReference(rig, o.label);
        if (body.vertices.size() >= 100) {
          tracker_->AddBody(body, c.velocity);
          AddBody(body, next_label_++);
          continue;
        }
      }
      next.push_back(c);
    }
    candidates_ = std::move(next);
  }

  /// The rig's pixels labelled `label` fused (the tracker's volume options), its surface's
  /// vertices with the field's gradient as their normals.
  BodyReference FusedReference(const RigFrame& rig, uint16_t label) const {
    TsdfVolume volume(UnifiedOptions{}.volume);
    Image<float> masked;
    for (size_t k = 0; k < rig.sensors.size(); ++k) {
      const RgbdFrame& f = rig.sensors[k];
      masked = f.depth_m;
      const Image<uint16_t>& labels = scratch_[k].labels;
      for (int v = 0; v < masked.height(); ++v)
        for (int u = 0; u < masked.width(); ++u)
          if (labels(u, v) != label) masked(u, v) = 0;
      volume.Integrate(masked, f.depth_camera, f.world_from_depth);
    }
    BodyReference body;
    for (const Eigen::Vector3f& p : volume.ExtractMesh().vertices) {
      double d = 0;
      Eigen::Vector3d g;
      if (!volume.Sample(p.cast<double>(), &d, &g) || !(g.norm() > 0)) continue;
      body.vertices.push_back(p.cast<double>()), body.normals.push_back(g.normalized());
    }
    return body;
  }

  static const TsdfVolume& ModelAt(const std::vector<TsdfVolume>& volumes, int b) {
    KINSIM_DEMAND(b >= 0 && static_cast<size_t>(b) < volumes.size());
    return volumes[b];
  }

  void BuildMatcher() {
    std::vector<Eigen::Vector3f> points, normals;
    std::vector<uint16_t> labels;
    points.reserve(owner_.size()), normals.reserve(owner_.size()), labels.reserve(owner_.size());
    for (const Owner& o : owner_) {
      const Eigen::Vector3d* p;
      const Eigen::Vector3d* n;
      if (o.body >= 0) {
        p = &tracker_->Vertices(o.body)[o.index], n = &tracker_->Normals(o.body)[o.index];
      } else if (o.rigid >= 0) {
        p = &tracker_->ModelPoints(o.rigid)[o.index], n = &tracker_->ModelNormals(o.rigid)[o.index];
      } else {
        p = &background_.points[o.index], n = &background_.normals[o.index];
      }
      points.push_back(p->cast<float>()), normals.push_back(n->cast<float>()), labels.push_back(o.label);
    }
    matcher_.Build(points, std::move(normals), std::move(labels), o_.segment);
  }

  /// Step 3's matching and growing on one sensor's frame.
  void Segment(const RgbdFrame& frame, const TsdfVolume* field, Scratch* s) const {
    const int w = frame.depth_m.width(), h = frame.depth_m.height();
    const size_t n = static_cast<size_t>(w) * h;
    if (s->labels.width() != w || s->labels.height() != h) s->labels = Image<uint16_t>(w, h), s->previous = Image<uint16_t>(w, h);
    s->points.assign(n, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
    s->normals.assign(n, Eigen::Vector3f::Zero()), s->colors.resize(n), s->match.assign(n, -1);
    s->chroma.assign(n, Eigen::Vector3f::Constant(-1.f)), s->offsets.assign(n, 0.f);
    const bool color = !frame.rgb.empty();
    if (color) RegisterColor(frame, &s->rgb);
    const Eigen::Isometry3f world_from_depth = frame.world_from_depth.cast<float>();
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const size_t i = static_cast<size_t>(v) * w + u;
        s->labels(u, v) = kNoLabel;
        const float z = frame.depth_m(u, v);
        if (!(z > 0.f)) continue;
        const Eigen::Vector3f p = world_from_depth * frame.depth_camera.Unproject3d(u, v, z).cast<float>();
        Eigen::Vector3f normal = Eigen::Vector3f::Zero();
        double d = 0;
        Eigen::Vector3d g;
        if (field && field->Sample(p.cast<double>(), &d, &g) && g.norm() > 0)
          normal = g.normalized().cast<float>(), s->offsets[i] = static_cast<float>(d / g.norm());
        const Rgb8 c = color ? s->rgb(u, v) : Rgb8{128, 128, 128};
        s->points[i] = p, s->normals[i] = normal, s->colors[i] = Eigen::Vector3f(c.r, c.g, c.b) / 255.f;
        if (color) s->chroma[i] = Chroma(c);
        const int m = matcher_.Match(p, CandidateRadius(o_.segment, z), normal, s->chroma[i], chroma_);
        s->match[i] = m;
        if (m >= 0) s->labels(u, v) = matcher_.label(m);
      }
    // An unmatched pixel takes the label of its nearest labelled neighbour (8-connected) within
    // grow_step_m, a ring per pass.
    const float step2 = static_cast<float>(o_.segment.grow_step_m * o_.segment.grow_step_m);
    for (int ring = 0; ring < o_.segment.grow_rings; ++ring) {
      std::copy(s->labels.data(), s->labels.data() + n, s->previous.data());
      bool grew = false;
      for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u) {
          const size_t i = static_cast<size_t>(v) * w + u;
          if (s->previous(u, v) != kNoLabel || !s->points[i].allFinite()) continue;
          float best = step2;
          uint16_t label = kNoLabel;
          for (int dv = -1; dv <= 1; ++dv)
            for (int du = -1; du <= 1; ++du) {
              const int uu = u + du, vv = v + dv;
              if (uu < 0 || vv < 0 || uu >= w || vv >= h || s->previous(uu, vv) == kNoLabel) continue;
              const float d2 = (s->points[static_cast<size_t>(vv) * w + uu] - s->points[i]).squaredNorm();
              if (d2 <= best) best = d2, label = s->previous(uu, vv);
            }
          if (label != kNoLabel) s->labels(u, v) = label, grew = true;
        }
      if (!grew) break;
    }
  }

  /// The unmatched pixels of every sensor joined into components by the cells their points
  /// occupy (26-connected, cells with new_cell_pixels of them); the large ones are new objects,
  /// labelled after the tracked ones.
  void FindNewObjects() {
    new_objects_.clear();
    using Cell = std::tuple<int, int, int>;
    std::map<Cell, std::vector<std::pair<int, int>>> cells;  // its pixels: (sensor, index)
    const float inv = static_cast<float>(1 / o_.segment.new_cell_m);
    for (size_t k = 0; k < scratch_.size(); ++k) {
      const Scratch& s = scratch_[k];
      for (size_t i = 0; i < s.match.size(); ++i) {
        if (s.labels.data()[i] != kNoLabel || !s.points[i].allFinite()) continue;
        const Eigen::Vector3i c = (s.points[i] * inv).array().floor().cast<int>();
        cells[{c.x(), c.y(), c.z()}].emplace_back(static_cast<int>(k), static_cast<int>(i));
      }
    }
    std::vector<Cell> keys;
    for (const auto& [key, pixels] : cells)
      if (pixels.size() >= static_cast<size_t>(o_.segment.new_cell_pixels)) keys.push_back(key);
    if (keys.empty()) return;
    std::vector<int> parent(keys.size());
    std::iota(parent.begin(), parent.end(), 0);
    const auto find = [&](int a) {
      while (parent[a] != a) a = parent[a] = parent[parent[a]];
      return a;
    };
    for (size_t a = 0; a < keys.size(); ++a) {
      const auto [x, y, z] = keys[a];
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const auto it = std::lower_bound(keys.begin(), keys.end(), Cell{x + dx, y + dy, z + dz});
            if (it == keys.end() || *it != Cell{x + dx, y + dy, z + dz}) continue;
            const int ra = find(static_cast<int>(a)), rb = find(static_cast<int>(it - keys.begin()));
            if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
          }
    }
    std::map<int, NewObject> components;  // by root: the least cell index, so in cell order
    std::map<int, std::vector<std::pair<int, int>>> members;
    for (size_t a = 0; a < keys.size(); ++a) {
      const int root = find(static_cast<int>(a));
      NewObject& o = components[root];
      for (const auto& [k, i] : cells[keys[a]]) {
        const Eigen::Vector3d p = scratch_[k].points[i].cast<double>();
        o.pixels += 1, o.centroid += p, o.box.extend(p);
        members[root].emplace_back(k, i);
      }
    }
    const uint16_t first = next_label_;
    for (auto& [root, o] : components) {
      if (o.pixels < o_.segment.new_min_pixels || !(o.box.sizes().maxCoeff() >= o_.segment.new_min_extent_m)) continue;
      if (first + new_objects_.size() >= 0xFFFF) break;
      o.label = static_cast<uint16_t>(first + new_objects_.size());
      o.centroid /= o.pixels;
      for (const auto& [k, i] : members[root]) scratch_[k].labels.data()[i] = o.label;
      new_objects_.push_back(o);
    }
  }

  /// Each matched surface point's chromaticity: the running mean of its pixels' (the last 50).
  void Learn() {
    for (const Scratch& s : scratch_)
      for (size_t i = 0; i < s.match.size(); ++i) {
        const int m = s.match[i];
        const Eigen::Vector3f& chroma = s.chroma[i];
        if (m < 0 || chroma.x() < 0) continue;
        int& count = chroma_count_[m];
        count = std::min(count + 1, 50);
        chroma_[m] = count == 1 ? chroma : (chroma_[m] * (count - 1) + chroma) / count;
      }
  }

  /// Step 4 for body b: its segment (pixels with a normal), taken back into its reference by
  /// the backward graph and fused there; and fused alone where it is, as the frame's model.
  void Accumulate(size_t b) {
    const uint16_t label = body_label_[b];
    const int bi = static_cast<int>(b);
    const float max_offset = static_cast<float>(o_.max_offset_m), max_residual = static_cast<float>(o_.max_residual_m);
    const std::vector<Eigen::Vector3d>& vertices = tracker_->Vertices(bi);
    const std::vector<Eigen::Vector3d>& vertex_normals = tracker_->Normals(bi);
    std::vector<Eigen::Vector3f> points, normals, colors;
    std::vector<int> vertex;  // per point, the tracked vertex it matched (-1: grown)
    std::vector<Eigen::Vector3f> raw, raw_normals, raw_colors;  // the whole segment, for the frame's model
    for (const Scratch& s : scratch_)
      for (size_t i = 0; i < s.match.size(); ++i) {
        if (s.labels.data()[i] != label || !(s.normals[i].squaredNorm() > 0.f) || !(std::abs(s.offsets[i]) <= max_offset)) continue;
        const Eigen::Vector3f p = s.points[i] - s.offsets[i] * s.normals[i];
        raw.push_back(p), raw_normals.push_back(s.normals[i]), raw_colors.push_back(s.colors[i]);
        const int m = s.match[i];
        const int v = m >= 0 && owner_[m].body == bi ? owner_[m].index : -1;
        if (v >= 0 && !(std::abs(vertex_normals[v].cast<float>().dot(p - vertices[v].cast<float>())) <= max_residual)) continue;
        points.push_back(p), normals.push_back(s.normals[i]), colors.push_back(s.colors[i]), vertex.push_back(v);
      }
    frame_models_[b] = TsdfVolume(o_.model);
    frame_models_[b].IntegratePoints(raw, raw_normals, raw_colors, o_.splat_radius_m);
    if (points.empty()) return;
    BucketGrid segment;
    segment.Build(points, static_cast<float>(o_.segment.delta_m));
    const BackwardWarp warp(tracker_->Graph(bi), tracker_->Transforms(bi),
                            BuildBackwardGraph(tracker_->Graph(bi), tracker_->Transforms(bi), segment, o_.segment.delta_m),
                            o_.warp_reach_m);
    size_t kept = 0;
    for (size_t i = 0; i < points.size(); ++i) {
      Eigen::Vector3f p, n;
      if (!(vertex[i] >= 0 ? warp.WarpAs(vertex[i], points[i], normals[i], &p, &n) : warp.Warp(points[i], normals[i], &p, &n)))
        continue;
      points[kept] = p, normals[kept] = n, colors[kept] = colors[i], ++kept;
    }
    points.resize(kept), normals.resize(kept), colors.resize(kept);
    models_[b].IntegratePoints(points, normals, colors, o_.splat_radius_m);
  }

  DouFuchsOptions o_;
  std::unique_ptr<NonrigidTracker> tracker_;
  bool started_ = false;
  std::vector<std::vector<uint8_t>> observed_;  // per body, per vertex: on its surface
  std::vector<uint16_t> body_label_;            // per body
  uint16_t next_label_ = kFirstTracked;         // the next body's, and this frame's first new object's
  std::vector<Candidate> candidates_;           // the last frame's new objects
  RigidReference background_;
  std::vector<Owner> owner_;               // the matcher's surface points
  std::vector<Eigen::Vector3f> chroma_;    // per surface point; negative: not yet seen
  std::vector<int> chroma_count_;
  SurfaceMatcher matcher_;
  std::vector<Scratch> scratch_;           // per sensor
  std::vector<NewObject> new_objects_;
  std::vector<TsdfVolume> models_, frame_models_;  // per body: its reference model, its last frame's
};

}  // namespace

void RegisterCapture(Registry& registry) {
  AddVariant<Capture, DouFuchs>(
      registry, "capture.dou_fuchs",
      "seed 001's capture system (Sec. 2.3): per frame the rig fused and tracked (nonrigid.unified), every depth pixel "
      "segmented by correspondence with the tracked surfaces and the background (within 5 cm, by distance, normal and "
      "colour), large unmatched components as new objects, and each person's segment deformed back by a backward graph "
      "into its reference and fused there with colour",
      DouFuchsOptions{});
}

}  // namespace kinsim::algorithms
