#include "algorithms/nonrigid/tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "algorithms/buckets.h"
#include "algorithms/fusion/fusion.h"
#include "algorithms/nonrigid/deformation_graph.h"
#include "core/check.h"

namespace kinsim::algorithms {

std::vector<ParamField> UnifiedOptions::Fields() {
  std::vector<ParamField> f = VolumeFields(volume);
  f.push_back({"sample_coverage", &volume.sample_coverage,
               "the share of a point's trilinear weight its observed voxels must carry for a distance there (1: all eight)",
               InOpenClosed(0, 1)});
  f.push_back({"margin_m", &margin_m, "depth pixels farther than this from the tracked bodies' box are not fused (m)", AtLeast(0)});
  f.push_back({"node_spacing_m", &node_spacing_m, "the deformation graph's node spacing (m)", Above(0)});
  f.push_back({"w_rot", &w_rot, "E_rot's weight", AtLeast(0)});
  f.push_back({"det_weight", &det_weight, "c in E_rot", AtLeast(0)});
  f.push_back({"w_reg", &w_reg, "E_reg's weight", AtLeast(0)});
  f.push_back({"w_dns", &w_dns, "E_dns_pts's weight", Above(0)});
  f.push_back({"w_insct", &w_insct, "E_insct's weight (0: no intersection term)", AtLeast(0)});
  f.push_back({"w_clr", &w_clr, "E_clr's weight (0: no colour term)", AtLeast(0)});
  f.push_back({"color_blur_px", &color_blur_px, "E_clr's chromaticity images' smoothing (Gaussian sigma, px)", In(0.5, 5)});
  f.push_back({"color_gradient", &color_gradient,
               "a vertex and image pair joins E_clr where the chromaticity changes at least this much a pixel", AtLeast(0)});
  f.push_back({"color_huber", &color_huber, "E_clr's Huber loss past this chromaticity difference", Above(0)});
  f.push_back({"point_to_plane", &point_to_plane,
               "data term: each vertex onto the tangent plane of its nearest measured depth point (DynamicFusion's) instead of "
               "the fused field's distance"});
  f.push_back({"match_m", &match_m, "how far a vertex looks for its measured point (point_to_plane; m)", Above(0)});
  f.push_back({"joint", &joint, "E_insct between people and semi-static models too (off: each tracked alone, its own kept)"});
  f.push_back({"w_reach", &w_reach, "the pull of a vertex beyond the band onto the nearest observed surface (0: none)", AtLeast(0)});
  f.push_back({"reach_m", &reach_m, "how far beyond the band a vertex looks for the observed surface (m)", Above(0)});
  f.push_back({"self_radius_m", &self_radius_m, "a body's points nearer than this in the reference never intersect (m)",
               AtLeast(0)});
  f.push_back({"contact_depth_m", &contact_depth_m, "how deep a self-contact is searched (m)", Above(0)});
  f.push_back({"rounds", &rounds, "contact searches per frame, each followed by a fit", In(1, 20)});
  f.push_back({"iterations", &iterations, "Levenberg-Marquardt iterations per fit", In(1, 200)});
  f.push_back({"stay_ratio", &stay_ratio, "a node stays put instead of moving on when that costs less than this share of moving", AtLeast(0)});
  f.push_back({"conjugate_gradients", &conjugate_gradients,
               "each Levenberg-Marquardt step by preconditioned conjugate gradients (off: a sparse Cholesky factor)"});
  return f;
}

void UnifiedOptions::Check() const { volume.Check(); }

namespace {

/// Seed 001's tracker (tracker.h).
class UnifiedTracker final : public NonrigidTracker {
 public:
  explicit UnifiedTracker(const UnifiedOptions& o) : o_(o) {}

  void Start(const std::vector<BodyReference>& bodies, const std::vector<RigidReference>& rigids) override {
    bodies_.clear(), rigids_.clear(), field_.reset();
    for (size_t r = 0; r < rigids.size(); ++r) {
      const RigidReference& in = rigids[r];
      KINSIM_THROW_UNLESS(!in.points.empty() && in.normals.size() == in.points.size(), "nonrigid: semi-static model ", r, " has ",
                          in.points.size(), " points and ", in.normals.size(), " normals");
      Rigid rigid;
      rigid.reference = in.points, rigid.normals = in.normals;
      rigid.current = in.points, rigid.current_normals = in.normals;
      rigids_.push_back(std::move(rigid));
    }
    for (const BodyReference& body : bodies) AddBody(body, Eigen::Vector3d::Zero());
  }

  void AddBody(const BodyReference& in, const Eigen::Vector3d& velocity) override {
    const size_t b = bodies_.size();
    KINSIM_THROW_UNLESS(!in.vertices.empty() && in.normals.size() == in.vertices.size() &&
                            (in.observed.empty() || in.observed.size() == in.vertices.size()),
                        "nonrigid: body ", b, " has ", in.vertices.size(), " vertices, ", in.normals.size(), " normals and ",
                        in.observed.size(), " observed flags");
    Body body;
    body.reference = in.vertices;
    body.normals = in.normals;
    body.observed = in.observed.empty() ? std::vector<uint8_t>(in.vertices.size(), 1) : in.observed;
    GraphOptions g;
    g.node_spacing_m = o_.node_spacing_m;
    body.graph = BuildDeformationGraph(in.vertices, g);
    if (o_.w_insct > 0) body.near = EuclideanNeighbourhoods(in.vertices, o_.self_radius_m);
    body.x.assign(body.graph.nodes.size(), NodeTransform{});
    if (velocity != Eigen::Vector3d::Zero()) {  // as if tracked a frame already: Predict moves it on
      body.previous = body.x;
      for (NodeTransform& t : body.previous) t.t = -velocity;
      body.tracked = 2;
    }
    body.current = in.vertices;
    body.current_normals = in.normals;
    body.chroma.assign(in.vertices.size(), Eigen::Vector2d::Zero());
    body.has_chroma.assign(in.vertices.size(), 0);
    body.unseen = static_cast<int>(body.observed.size() - std::count(body.observed.begin(), body.observed.end(), 0));
    bodies_.push_back(std::move(body));
  }
  int BodyCount() const override { return static_cast<int>(bodies_.size()); }

  void Track(const RigFrame& rig) override {
    if (bodies_.empty() && rigids_.empty()) return;
    field_ = std::make_unique<TsdfVolume>(o_.volume);
    TsdfVolume& field = *field_;
    Observe(rig, &field);
    FitOptions fit;
    fit.w_rot = o_.w_rot, fit.det_weight = o_.det_weight, fit.w_reg = o_.w_reg, fit.w_data = o_.w_dns;
    fit.iterations = o_.iterations;
    fit.conjugate_gradients = o_.conjugate_gradients;
    // Each node starts where its last two frames' motion takes it, or where it is, whichever
    // puts the vertices it mostly carries nearer the observed surface: a limb that stops (or
    // turns back) would be thrown a frame's motion past its surface.
    for (Body& body : bodies_) {
      if (body.tracked >= 2) Predict(field, &body);
      else body.previous = body.x;
      ++body.tracked;
      Update(&body);
    }
    // The rigid block first (tracker.h), from where its last frame's motion takes it.
    for (Rigid& rigid : rigids_) {
      const RigidMotion now = rigid.motion;
      if (rigid.tracked >= 2) {
        const Eigen::Quaterniond turn = now.rotation * rigid.previous.rotation.conjugate();
        rigid.motion.rotation = (turn * now.rotation).normalized();
        rigid.motion.translation = turn * (now.translation - rigid.previous.translation) + now.translation;
      }
      rigid.previous = now;
      ++rigid.tracked;
      FitRigidToDistanceField(rigid.reference, field, fit, &rigid.motion);
      for (size_t i = 0; i < rigid.reference.size(); ++i)
        rigid.current[i] = rigid.motion.rotation * rigid.reference[i] + rigid.motion.translation,
        rigid.current_normals[i] = rigid.motion.rotation * rigid.normals[i];
    }
    if (o_.point_to_plane)
      Measured(field);
    else
      Reach(field);
    const bool color = o_.w_clr > 0;
    if (color) ChromaImages(rig);
    // The first round fits every body; a later one only a body that has contacts to push out or
    // vertices beyond the band to pull in (the point-to-plane baseline: every body, its
    // correspondences found anew, as ICP iterates).
    std::vector<Eigen::Vector3d> targets, target_normals;
    for (int round = 0; round < o_.rounds; ++round)
      for (size_t b = 0; b < bodies_.size(); ++b) {
        Body& body = bodies_[b];
        const std::vector<Contact> contacts = o_.w_insct > 0 ? Contacts(b) : std::vector<Contact>{};
        ExtraTerms extra{&body.normals, &contacts, o_.w_insct, &targets, o_.w_reach, &body.observed};
        if (color) ColorPairs(body, &colors_);
        if (color) extra.images = &images_, extra.colors = &colors_, extra.color_weight = o_.w_clr, extra.color_huber = o_.color_huber;
        if (o_.point_to_plane) {
          Correspond(body, &targets, &target_normals);
          extra.target_weight = o_.w_dns, extra.target_normals = &target_normals, extra.field = false;
        } else if (Targets(body, field, &targets) == 0 && round > 0 && contacts.empty()) {
          continue;
        }
        FitToDistanceField(body.graph, body.reference, field, fit, &body.x, extra);
        Update(&body);
      }
    if (color) LearnColors();
  }

  const std::vector<Eigen::Vector3d>& Vertices(int b) const override { return BodyAt(b).current; }
  const DeformationGraph& Graph(int b) const override { return BodyAt(b).graph; }
  const RigidMotion& Motion(int r) const override { return RigidAt(r).motion; }
  const std::vector<Eigen::Vector3d>& Normals(int b) const override { return BodyAt(b).current_normals; }
  const std::vector<NodeTransform>& Transforms(int b) const override { return BodyAt(b).x; }
  const std::vector<Eigen::Vector3d>& ModelPoints(int r) const override { return RigidAt(r).current; }
  const std::vector<Eigen::Vector3d>& ModelNormals(int r) const override { return RigidAt(r).current_normals; }
  const TsdfVolume* Observation() const override { return field_.get(); }

 private:
  struct Body {
    std::vector<Eigen::Vector3d> reference, normals;
    DeformationGraph graph;
    SurfaceNeighbourhoods near;
    std::vector<uint8_t> observed;            // per vertex: fitted to the observation
    std::vector<NodeTransform> x, previous;  // this frame's (once fitted) and the last one's
    int tracked = 0;                          // frames fitted
    std::vector<Eigen::Vector3d> current, current_normals;
    std::vector<Eigen::Vector2d> chroma;      // per vertex, its colour as first seen (E_clr)
    std::vector<uint8_t> has_chroma;          // per vertex, whether it has been seen
    int unseen = 0;                           // observed vertices without a colour yet
  };
  struct Rigid {
    std::vector<Eigen::Vector3d> reference, normals;
    RigidMotion motion, previous;  // this frame's (once fitted) and the last one's
    int tracked = 0;
    std::vector<Eigen::Vector3d> current, current_normals;
  };

  const Body& BodyAt(int b) const {
    KINSIM_DEMAND(b >= 0 && static_cast<size_t>(b) < bodies_.size());
    return bodies_[b];
  }
  const Rigid& RigidAt(int r) const {
    KINSIM_DEMAND(r >= 0 && static_cast<size_t>(r) < rigids_.size());
    return rigids_[r];
  }

  /// The start of a frame's fit (Track): each node's transform moved on by its last motion
  /// where that fits the field better than staying.
  void Predict(const TsdfVolume& field, Body* body) {
    const size_t nodes = body->x.size();
    const double far = field.options().truncation_m;
    // Per node, the data cost of the vertices it weighs most, staying (0) and moving (1).
    cost_.assign(2 * nodes, 0.0);
    moved_.resize(nodes);
    for (size_t j = 0; j < nodes; ++j) {
      moved_[j] = body->x[j];
      moved_[j].a += body->x[j].a - body->previous[j].a, moved_[j].t += body->x[j].t - body->previous[j].t;
    }
    for (int k = 0; k < 2; ++k) {
      const std::vector<NodeTransform>& x = k == 0 ? body->x : moved_;
      for (size_t i = 0; i < body->reference.size(); ++i) {
        if (!body->observed[i]) continue;
        const int vi = static_cast<int>(i);
        double d = far;
        Eigen::Vector3d g;
        if (!field.Sample(Deform(body->graph, x, vi, body->reference[i]), &d, &g)) d = far;
        cost_[2 * body->graph.vertex_nodes[i][0] + k] += std::min(d * d, far * far);
      }
    }
    for (size_t j = 0; j < nodes; ++j) {
      body->previous[j] = body->x[j];
      if (!(cost_[2 * j] < o_.stay_ratio * cost_[2 * j + 1])) body->x[j] = moved_[j];
    }
  }

  /// The body's vertices and normals under its transforms.
  static void Update(Body* body) {
    for (size_t i = 0; i < body->reference.size(); ++i) {
      const int vi = static_cast<int>(i);
      body->current[i] = Deform(body->graph, body->x, vi, body->reference[i]);
      body->current_normals[i] = DeformNormal(body->graph, body->x, vi, body->normals[i]);
    }
  }

  /// The observation: every sensor's depth pixels within margin_m of the box around the tracked
  /// bodies, fused into `field`.
  void Observe(const RigFrame& rig, TsdfVolume* field) {
    surface_.clear(), surface_normals_.clear();
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity()), hi = -lo;
    const auto extend = [&](const std::vector<Eigen::Vector3d>& points) {
      for (const Eigen::Vector3d& v : points) lo = lo.cwiseMin(v.cast<float>()), hi = hi.cwiseMax(v.cast<float>());
    };
    for (const Body& body : bodies_) extend(body.current);
    for (const Rigid& rigid : rigids_) extend(rigid.current);
    lo.array() -= static_cast<float>(o_.margin_m), hi.array() += static_cast<float>(o_.margin_m);
    const auto outside = [&](const Eigen::Vector3f& p) { return (p.array() < lo.array()).any() || (p.array() > hi.array()).any(); };
    for (const RgbdFrame& frame : rig.sensors) {
      if (frame.depth_m.empty()) continue;
      MaskDepth(frame, outside, &masked_);
      field->Integrate(masked_, frame.depth_camera, frame.world_from_depth);
      if (!o_.point_to_plane) continue;
      for (int v = 0; v < masked_.height(); ++v)
        for (int u = 0; u < masked_.width(); ++u)
          if (masked_(u, v) > 0)
            surface_.push_back((frame.world_from_depth * frame.depth_camera.Unproject3d(u, v, masked_(u, v))).cast<float>());
    }
  }

  /// The point-to-plane baseline's measurements: every depth pixel Observe kept, as a world
  /// point, with the field's gradient there as its normal (a pixel's neighbours are mostly
  /// holes where the Kinects interfere); pixels where the field has none are dropped.
  void Measured(const TsdfVolume& field) {
    size_t kept = 0;
    surface_normals_.clear();
    for (const Eigen::Vector3f& p : surface_) {
      double d = 0;
      Eigen::Vector3d g;
      if (!field.Sample(p.cast<double>(), &d, &g) || !(g.norm() > 0)) continue;
      surface_[kept++] = p, surface_normals_.push_back(g.normalized().cast<float>());
    }
    surface_.resize(kept);
    grid_.Build(surface_, static_cast<float>(o_.match_m));
  }

  /// Each observed vertex of `body` as tracked gets the nearest measured point within match_m
  /// whose normal is within 60 degrees of its own, and that normal; the others NaN.
  void Correspond(const Body& body, std::vector<Eigen::Vector3d>* targets, std::vector<Eigen::Vector3d>* normals) const {
    const Eigen::Vector3d none = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    targets->assign(body.current.size(), none), normals->assign(body.current.size(), Eigen::Vector3d::UnitZ());
    if (surface_.empty()) return;
    const float match2 = static_cast<float>(o_.match_m * o_.match_m);
    for (size_t i = 0; i < body.current.size(); ++i) {
      if (!body.observed[i]) continue;
      const Eigen::Vector3f n = body.current_normals[i].cast<float>();
      const int k = grid_.Nearest(body.current[i].cast<float>(), match2, [&](int k) { return surface_normals_[k].dot(n) > 0.5f; });
      if (k >= 0) (*targets)[i] = surface_[k].cast<double>(), (*normals)[i] = surface_normals_[k].cast<double>();
    }
  }

  /// The observed surface beyond the band's reach: the field's zero crossings (marching cubes)
  /// with their outward normals (the field's gradient), for Targets.
  void Reach(const TsdfVolume& field) {
    surface_.clear(), surface_normals_.clear();
    if (!(o_.w_reach > 0)) return;
    for (const Eigen::Vector3f& p : field.ExtractMesh().vertices) {
      double d = 0;
      Eigen::Vector3d g;
      if (!field.Sample(p.cast<double>(), &d, &g) || !(g.norm() > 0)) continue;
      surface_.push_back(p), surface_normals_.push_back(g.normalized().cast<float>());
    }
    grid_.Build(surface_, static_cast<float>(o_.reach_m));
  }

  /// Each vertex of `body` as tracked that lies outside the field's band (no value there, or
  /// within a tenth of the truncation of its edge) gets the nearest observed surface point
  /// within reach_m whose normal is within 60 degrees of its own; the others NaN. Returns how
  /// many got one.
  int Targets(const Body& body, const TsdfVolume& field, std::vector<Eigen::Vector3d>* targets) const {
    targets->assign(body.current.size(), Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
    if (surface_.empty()) return 0;
    const double edge = 0.9 * field.options().truncation_m;
    const float reach2 = static_cast<float>(o_.reach_m * o_.reach_m);
    int count = 0;
    for (size_t i = 0; i < body.current.size(); ++i) {
      double d = 0;
      Eigen::Vector3d g;
      if (!body.observed[i] || (field.Sample(body.current[i], &d, &g) && std::abs(d) < edge)) continue;
      const Eigen::Vector3f n = body.current_normals[i].cast<float>();
      const int k = grid_.Nearest(body.current[i].cast<float>(), reach2, [&](int k) { return surface_normals_[k].dot(n) > 0.5f; });
      if (k < 0) continue;
      (*targets)[i] = surface_[k].cast<double>(), ++count;
    }
    return count;
  }

  /// Body b's contacts as tracked: with itself (outside each point's reference neighbourhood),
  /// with every other body and every semi-static model as placed (within the paper's 15 cm).
  std::vector<Contact> Contacts(size_t b) const {
    const Body& body = bodies_[b];
    std::vector<Contact> out = FindSelfContacts(body.current, body.current_normals, body.near, o_.contact_depth_m, &body.observed);
    if (!o_.joint) return out;
    const auto seen = [](const Body& of, std::vector<Eigen::Vector3d>* points, std::vector<Eigen::Vector3d>* normals) {
      std::vector<int> index;
      for (size_t i = 0; i < of.current.size(); ++i)
        if (of.observed[i]) points->push_back(of.current[i]), normals->push_back(of.current_normals[i]), index.push_back(static_cast<int>(i));
      return index;
    };
    std::vector<Eigen::Vector3d> points, normals;
    const std::vector<int> index = bodies_.size() > 1 || !rigids_.empty() ? seen(body, &points, &normals) : std::vector<int>{};
    for (const Rigid& rigid : rigids_)
      for (Contact contact : FindContacts(points, normals, rigid.current, rigid.current_normals)) {
        contact.vertex = index[contact.vertex];
        out.push_back(contact);
      }
    for (size_t c = 0; c < bodies_.size(); ++c) {
      if (c == b) continue;
      std::vector<Eigen::Vector3d> others, other_normals;
      seen(bodies_[c], &others, &other_normals);
      for (Contact contact : FindContacts(points, normals, others, other_normals)) {
        contact.vertex = index[contact.vertex];
        out.push_back(contact);
      }
    }
    return out;
  }

  /// E_clr's images (images_, a window of each sensor's colour image around the bodies as
  /// tracked, smoothed chromaticity) and the joint z-buffer over the same windows (zbuffers_:
  /// every body's and model's points, each splatted over its share of the surface).
  void ChromaImages(const RigFrame& rig) {
    images_.resize(rig.sensors.size());
    zbuffers_.resize(rig.sensors.size());
    constexpr int kMargin = 16;  // px around the bodies' projection
    for (size_t s = 0; s < rig.sensors.size(); ++s) {
      const RgbdFrame& f = rig.sensors[s];
      ChromaImage& im = images_[s];
      im.width = im.height = 0;
      if (f.rgb.empty()) continue;
      im.camera = f.rgb_camera;
      im.camera_from_world = f.rgb_from_depth * f.world_from_depth.inverse();
      Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
      for (const Body& body : bodies_)
        for (const Eigen::Vector3d& p : body.current) {
          const Eigen::Vector3d q = im.camera_from_world * p;
          if (!(q.z() > 0.1)) continue;
          const Eigen::Vector2d uv = im.camera.Project(q);
          lo = lo.cwiseMin(uv), hi = hi.cwiseMax(uv);
        }
      if (!(lo.x() <= hi.x())) continue;
      im.x0 = std::max(0, static_cast<int>(std::floor(lo.x())) - kMargin);
      im.y0 = std::max(0, static_cast<int>(std::floor(lo.y())) - kMargin);
      const int x1 = std::min(f.rgb.width(), static_cast<int>(std::ceil(hi.x())) + kMargin + 1);
      const int y1 = std::min(f.rgb.height(), static_cast<int>(std::ceil(hi.y())) + kMargin + 1);
      if (x1 - im.x0 < 2 || y1 - im.y0 < 2) continue;
      im.width = x1 - im.x0, im.height = y1 - im.y0;
      SmoothedChroma(f.rgb, &im);
    }
    if (o_.joint) ZBuffers(nullptr);
  }

  /// Each pixel's chromaticity in `im`'s window, regularised towards grey where it is dark (the
  /// noise of r / (r + g + b) grows as the sum falls), then a separable Gaussian.
  void SmoothedChroma(const Image<Rgb8>& rgb, ChromaImage* im) {
    const int w = im->width, h = im->height;
    const float k = 8;  // counts added to each channel
    raw_.resize(static_cast<size_t>(w) * h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const Rgb8 c = rgb(im->x0 + x, im->y0 + y);
        const float sum = static_cast<float>(c.r) + c.g + c.b + 3 * k;
        raw_[static_cast<size_t>(y) * w + x] = Eigen::Vector2f((c.r + k) / sum, (c.g + k) / sum);
      }
    const double sigma = o_.color_blur_px;
    const int radius = static_cast<int>(std::ceil(2.5 * sigma));
    kernel_.resize(2 * radius + 1);
    float total = 0;
    for (int i = -radius; i <= radius; ++i) total += kernel_[i + radius] = static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)));
    for (float& x : kernel_) x /= total;
    blurred_.resize(raw_.size());
    for (int y = 0; y < h; ++y)  // along rows, the border repeated
      for (int x = 0; x < w; ++x) {
        Eigen::Vector2f sum = Eigen::Vector2f::Zero();
        for (int i = -radius; i <= radius; ++i) sum += kernel_[i + radius] * raw_[static_cast<size_t>(y) * w + std::clamp(x + i, 0, w - 1)];
        blurred_[static_cast<size_t>(y) * w + x] = sum;
      }
    im->chroma.resize(raw_.size());
    for (int y = 0; y < h; ++y)  // along columns
      for (int x = 0; x < w; ++x) {
        Eigen::Vector2f sum = Eigen::Vector2f::Zero();
        for (int i = -radius; i <= radius; ++i) sum += kernel_[i + radius] * blurred_[static_cast<size_t>(std::clamp(y + i, 0, h - 1)) * w + x];
        im->chroma[static_cast<size_t>(y) * w + x] = sum;
      }
  }

  /// The joint z-buffer: in each image's window, the nearest depth of every tracked surface
  /// (of `only` alone when given), each point splatted over a square of kSplatM across.
  void ZBuffers(const Body* only) {
    constexpr double kSplatM = 0.03;
    for (size_t s = 0; s < images_.size(); ++s) {
      const ChromaImage& im = images_[s];
      std::vector<float>& z = zbuffers_[s];
      z.assign(static_cast<size_t>(im.width) * im.height, std::numeric_limits<float>::infinity());
      if (im.width == 0) continue;
      const auto splat = [&](const Eigen::Vector3d& p) {
        const Eigen::Vector3d q = im.camera_from_world * p;
        if (!(q.z() > 0.1)) return;
        const Eigen::Vector2d uv = im.camera.Project(q);
        const int r = static_cast<int>(0.5 * kSplatM * im.camera.fx / q.z());
        const int u = static_cast<int>(std::lround(uv.x())) - im.x0, v = static_cast<int>(std::lround(uv.y())) - im.y0;
        const float depth = static_cast<float>(q.z());
        for (int y = std::max(0, v - r); y <= std::min(im.height - 1, v + r); ++y)
          for (int x = std::max(0, u - r); x <= std::min(im.width - 1, u + r); ++x) {
            float& at = z[static_cast<size_t>(y) * im.width + x];
            at = std::min(at, depth);
          }
      };
      for (const Body& body : bodies_)
        if (!only || only == &body)
          for (size_t i = 0; i < body.current.size(); ++i)
            if (body.observed[i]) splat(body.current[i]);
      if (!only)
        for (const Rigid& rigid : rigids_)
          for (const Eigen::Vector3d& p : rigid.current) splat(p);
    }
  }

  /// Whether sensor s sees `p` (outward normal `n`): facing its colour camera, and within 2 cm
  /// of the joint z-buffer's nearest surface there; its pixel in `uv`.
  bool Visible(size_t s, const Eigen::Vector3d& p, const Eigen::Vector3d& n, Eigen::Vector2d* uv) const {
    const ChromaImage& im = images_[s];
    if (im.width == 0) return false;
    const Eigen::Vector3d q = im.camera_from_world * p;
    if (!(q.z() > 0.1) || (im.camera_from_world.linear() * n).dot(q) > -0.3 * q.norm()) return false;
    *uv = im.camera.Project(q);
    const int u = static_cast<int>(std::lround(uv->x())) - im.x0, v = static_cast<int>(std::lround(uv->y())) - im.y0;
    if (u < 0 || v < 0 || u >= im.width || v >= im.height) return false;
    return q.z() <= zbuffers_[s][static_cast<size_t>(v) * im.width + u] + 0.02;
  }

  /// E_clr's pairs for `body` as predicted: each vertex with a colour, in each image that sees
  /// it where the chromaticity changes (elsewhere the term pulls nowhere). Tracked alone
  /// (!joint), the body is seen through its own z-buffer.
  void ColorPairs(const Body& body, std::vector<ColorObservation>* pairs) {
    pairs->clear();
    if (!o_.joint) ZBuffers(&body);
    const double min2 = o_.color_gradient * o_.color_gradient;
    for (size_t i = 0; i < body.current.size(); ++i) {
      if (!body.has_chroma[i] || !body.observed[i]) continue;
      for (size_t s = 0; s < images_.size(); ++s) {
        Eigen::Vector2d uv, c;
        Eigen::Matrix2d g;
        if (!Visible(s, body.current[i], body.current_normals[i], &uv) || !images_[s].Sample(uv.x(), uv.y(), &c, &g) ||
            g.squaredNorm() < min2)
          continue;
        pairs->push_back({static_cast<int>(i), static_cast<int>(s), body.chroma[i]});
      }
    }
  }

  /// Each body's vertices without a colour yet take the mean chromaticity of the images that
  /// see them where they now are (the fit's result; the z-buffer drawn anew).
  void LearnColors() {
    bool any = false;
    for (const Body& body : bodies_) any |= body.unseen > 0;
    if (!any) return;
    if (o_.joint) ZBuffers(nullptr);
    for (Body& body : bodies_) {
      if (!o_.joint) ZBuffers(&body);
      for (size_t i = 0; i < body.current.size() && body.unseen > 0; ++i) {
        if (body.has_chroma[i] || !body.observed[i]) continue;
        Eigen::Vector2d sum = Eigen::Vector2d::Zero();
        int seen = 0;
        for (size_t s = 0; s < images_.size(); ++s) {
          Eigen::Vector2d uv, c;
          Eigen::Matrix2d g;
          if (Visible(s, body.current[i], body.current_normals[i], &uv) && images_[s].Sample(uv.x(), uv.y(), &c, &g)) sum += c, ++seen;
        }
        if (seen == 0) continue;
        body.chroma[i] = sum / seen, body.has_chroma[i] = 1, --body.unseen;
      }
    }
  }

  UnifiedOptions o_;
  std::unique_ptr<TsdfVolume> field_;  // the last frame's observation
  std::vector<Body> bodies_;
  std::vector<Rigid> rigids_;
  std::vector<Eigen::Vector3f> surface_, surface_normals_;  // this frame's observed surface (Reach; Measured's points)
  BucketGrid grid_;                                         // over surface_
  Image<float> masked_;  // a sensor's depth near the bodies (reused)
  std::vector<double> cost_;            // Predict's per node costs (reused)
  std::vector<NodeTransform> moved_;    // Predict's moved transforms (reused)
  std::vector<ChromaImage> images_;                    // E_clr's, this frame's, per sensor
  std::vector<std::vector<float>> zbuffers_;           // per sensor, over its image's window
  std::vector<ColorObservation> colors_;               // a body's E_clr pairs (reused)
  std::vector<Eigen::Vector2f> raw_, blurred_;         // SmoothedChroma's (reused)
  std::vector<float> kernel_;
};

}  // namespace

void RegisterNonrigid(Registry& registry) {
  AddVariant<NonrigidTracker, UnifiedTracker>(
      registry, "nonrigid.unified",
      "seed 001's tracker (Eq. 3): an embedded deformation graph per person fitted by Levenberg-Marquardt to the rig's fused "
      "distance field with E_rot, E_reg, E_dns_pts, the colour term E_clr (visibility from a joint z-buffer) and the "
      "intersection-proof E_insct",
      UnifiedOptions{});
  UnifiedOptions no_color;
  no_color.w_clr = 0;
  AddVariant<NonrigidTracker, UnifiedTracker>(registry, "nonrigid.unified.no_color", "nonrigid.unified without E_clr (depth alone)",
                                              no_color);
  UnifiedOptions no_insct;
  no_insct.w_insct = 0;
  AddVariant<NonrigidTracker, UnifiedTracker>(registry, "nonrigid.unified.no_insct",
                                              "nonrigid.unified without E_insct (the paper's Figs. 5B and 6B)", no_insct);
  UnifiedOptions plane;
  plane.point_to_plane = true;
  plane.rounds = 3;
  plane.w_clr = 0;  // DynamicFusion fits depth alone
  AddVariant<NonrigidTracker, UnifiedTracker>(
      registry, "nonrigid.point_to_plane",
      "the field's usual alternative: the same graph, E_rot, E_reg and E_insct, no colour term, with DynamicFusion's data term (each vertex onto "
      "the tangent plane of its nearest measured depth point within 5 cm, three rounds of re-association) in place of E_dns_pts; "
      "semi-static models fitted as in nonrigid.unified",
      plane);
  UnifiedOptions separate;
  separate.joint = false;
  AddVariant<NonrigidTracker, UnifiedTracker>(
      registry, "nonrigid.separate",
      "nonrigid.unified with each person and semi-static model tracked alone in the same observation: no intersection term "
      "between them (a person's own kept) and each person's colour seen through its own z-buffer alone, as trackers of one "
      "object at a time do",
      separate);
}

}  // namespace kinsim::algorithms
