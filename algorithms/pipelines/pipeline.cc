// pipeline.envcap: seed 000's environment capture, its stages composed from registered variants.
#include "algorithms/pipelines/pipeline.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <unordered_set>

#include "algorithms/buckets.h"
#include "algorithms/dynamic/dynamic.h"
#include "algorithms/objects/objects.h"
#include "algorithms/register/register.h"
#include "core/check.h"

namespace kinsim::algorithms {

std::vector<ParamField> EnvCapOptions::Fields() {
  return {{"min_cluster_points", &min_cluster_points, "smaller clusters are not registered", AtLeast(10)},
          {"min_fitness", &min_fitness, "registrations with less fitness are not database objects", In(0, 1)},
          {"min_extent", &min_extent, "a registered cluster spans at least this fraction of its template's diameter", In(0, 1)},
          {"max_see_through", &max_see_through, "... nor one where the sensor sees 5 cm behind more of the template's points facing it, or more of them "
           "lie 5 cm behind a background plane", In(0, 1)},
          {"merge_distance_m", &merge_distance_m, "a cluster this close to a registered template joins it (m)", Above(0)},
          {"merge_fraction", &merge_fraction, "... with at least this fraction of its points", InOpenClosed(0, 1)},
          {"group_distance_m", &group_distance_m, "clusters that fail alone but place one template this close are registered together (m; 0 off)", AtLeast(0)},
          {"align_px", &align_px,
           "a registered template's silhouette is moved up to this far across the image onto its pixels (px; 0 off)",
           In(0, 20)},
          {"reclaim_distance_m", &reclaim_distance_m, "pixels no segment holds this near a registered template (or a depth step, if more) join its object "
           "(m; 0 off)", AtLeast(0)},
          {"reclaim_silhouette_steps", &reclaim_silhouette_steps, "... or, on its template's silhouette, this many depth steps", AtLeast(1)},
          {"trim_edge_px", &trim_edge_px, "a registered object's pixels this near a 3 % farther surface and off its template's silhouette are "
           "the background's (the sensor fattens edges; 0 off)", In(0, 8)},
          {"max_tracks", &max_tracks, "dynamic objects followed at once", AtLeast(1)},
          {"duplicate_overlap", &duplicate_overlap,
           "a track whose box overlaps an older track's this much (of the smaller box) follows the same object, and ends",
           InOpenClosed(0, 1)},
          {"stages", EnumRef{&stages, {{"seed", 0}, {"best", 1}}}, "the seed's stage variants, or the best of ours"}};
}

void EnvCapOptions::Check() const {}

namespace {

/// The cells of a voxel grid a template's points occupy: "near the template" in O(1).
class Occupancy {
 public:
  Occupancy(const std::vector<Eigen::Vector3f>& points, float cell) : cell_(cell) {
    for (const auto& p : points) cells_.insert(Key(Cell(p)));
  }
  /// Whether p's cell or one of its 26 neighbours holds a template point.
  bool Near(const Eigen::Vector3f& p) const {
    const Eigen::Vector3i c = Cell(p);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (cells_.count(Key(c + Eigen::Vector3i(dx, dy, dz)))) return true;
    return false;
  }

 private:
  Eigen::Vector3i Cell(const Eigen::Vector3f& p) const { return (p / cell_).array().floor().cast<int>(); }
  static int64_t Key(const Eigen::Vector3i& c) {
    return (static_cast<int64_t>(c.x() & 0x1fffff) << 42) | (static_cast<int64_t>(c.y() & 0x1fffff) << 21) |
           static_cast<int64_t>(c.z() & 0x1fffff);
  }
  float cell_;
  std::unordered_set<int64_t> cells_;
};

constexpr double kSeeThroughMargin = 0.05;  // m: the sensor sees this far behind a template point
constexpr float kDepthStepAt1m = static_cast<float>(kKinectDepthStepAt1m);  // m, grows as z^2
constexpr float kSurfaceCell = 0.02f;                         // m, of the templates' bucket grids
constexpr float kFartherSurface = 1.03f;  // a depth this much larger is another surface (the sensor's edge test)

/// Whether a surface kFartherSurface farther than pixel i's lies within `reach` px of it (a
/// square window): where block matching may have fattened a foreground edge (KINECT.md step 6).
bool NearFartherSurface(const Image<float>& depth, int i, int reach) {
  const int w = depth.width(), h = depth.height(), u = i % w, v = i / w;
  const float limit = kFartherSurface * depth.data()[i];
  for (int vv = std::max(0, v - reach); vv <= std::min(h - 1, v + reach); ++vv) {
    const float* row = depth.row(vv);
    for (int uu = std::max(0, u - reach); uu <= std::min(w - 1, u + reach); ++uu)
      if (row[uu] > limit) return true;
  }
  return false;
}

/// The first and last column and row of pixels (v * w + u), as {u0, v0, u1, v1}.
std::array<int, 4> BoxOf(const std::vector<int>& pixels, int w) {
  std::array<int, 4> b = {w, std::numeric_limits<int>::max(), -1, -1};
  for (int i : pixels)
    b[0] = std::min(b[0], i % w), b[1] = std::min(b[1], i / w), b[2] = std::max(b[2], i % w), b[3] = std::max(b[3], i / w);
  return b;
}

double BoxOverlap(const PixelBox& a, const PixelBox& b) {
  const int x0 = std::max(a.x, b.x), y0 = std::max(a.y, b.y);
  const int x1 = std::min(a.x + a.width, b.x + b.width), y1 = std::min(a.y + a.height, b.y + b.height);
  const double inter = std::max(0, x1 - x0) * static_cast<double>(std::max(0, y1 - y0));
  return inter / std::max<double>(1, std::min(a.area(), b.area()));
}

class EnvCap final : public ScenePipeline {
 public:
  explicit EnvCap(const EnvCapOptions& o) : o_(o) {
    const bool seed = o.stages == 0;
    const Registry& r = GlobalRegistry();
    planes_ = r.MakeAs<PlaneSegmenter>(seed ? "planes.ransac" : "planes.msac");
    objects_ = r.MakeAs<ObjectSegmenter>("objects.euclidean");
    registrar_ = r.MakeAs<Registrar>(seed ? "register.fpfh_sacia_icp" : "register.rest_icp");
    dynamic_ = r.MakeAs<DynamicDetector>(seed ? "dynamic.framediff" : "dynamic.mog2");
    tracker_name_ = seed ? "track.meanshift" : "track.meanshift.kalman";
  }

  void SetTemplates(const TemplateDatabase& db) override {
    db_ = db;
    registrar_->SetTemplates(db_);
    occupancy_.clear();
    for (const auto& t : db_.templates) occupancy_.emplace_back(t.points, static_cast<float>(o_.merge_distance_m));
    surfaces_.assign(db_.templates.size(), {});
    for (size_t k = 0; k < db_.templates.size(); ++k) surfaces_[k].Build(db_.templates[k].points, kSurfaceCell);
  }

  const SceneDescription& Frame(const RgbdFrame& frame) override {
    if (!started_) StartUp(frame), started_ = true;
    Track(frame);
    return scene_;
  }

 private:
  /// A cluster at start-up: its points, pixels and registration.
  struct Piece {
    std::vector<Eigen::Vector3f> points;
    std::vector<int> pixels;
    RegistrationResult registration;
    int clusters = 1;
  };

  /// Planes, clusters, registration. A cluster lying on an already registered template (the
  /// chair's back beside its seat, seed Fig. 4) joins that object; a cluster that fails alone
  /// but places the same template at the same spot as an object or another such cluster (a
  /// lamp's shade and its pole, apart in depth) is registered together with it.
  void StartUp(const RgbdFrame& frame) {
    scene_ = {};
    scene_.planes = planes_->Segment(frame).planes;
    const int w = frame.depth_m.width();
    // The object segmenter removes its own background planes; a pixel of ours stays ours.
    std::vector<uint8_t> background(frame.depth_m.size(), 0);
    for (const Plane& plane : scene_.planes)
      for (int i : plane.pixels) background[i] = 1;
    std::vector<Piece> found, pending;
    for (const ObjectSegment& segment : objects_->Segment(frame).objects) {
      Piece piece;
      piece.pixels.reserve(segment.pixels.size());
      for (int i : segment.pixels)
        if (!background[i]) piece.pixels.push_back(i);
      if (piece.pixels.empty()) continue;
      piece.points.reserve(piece.pixels.size());
      for (int i : piece.pixels)
        piece.points.push_back(frame.depth_camera.Unproject(i % w, i / w, frame.depth_m.data()[i]));
      if (MergeInto(&found, piece)) continue;
      if (static_cast<int>(piece.points.size()) >= o_.min_cluster_points) {
        piece.registration = registrar_->Register(piece.points, frame.down);
        if (Accepted(frame, piece)) {
          found.push_back(std::move(piece));
          continue;
        }
      }
      pending.push_back(std::move(piece));
    }
    Group(frame, &found, &pending);
    std::vector<Piece> rest;
    for (Piece& piece : pending)
      if (!MergeInto(&found, piece)) rest.push_back(std::move(piece));
    for (Piece& piece : found) Align(frame, &piece);
    std::vector<uint8_t> unheld(frame.depth_m.size(), 0);  // pixels with depth, in no piece
    for (size_t i = 0; i < unheld.size(); ++i) unheld[i] = frame.depth_m.data()[i] > 0;
    for (const auto* pieces : {&found, &rest})
      for (const Piece& piece : *pieces)
        for (int i : piece.pixels) unheld[i] = 0;
    for (Piece& piece : found) {
      const std::vector<uint8_t> silhouette = Silhouette(frame, piece.registration);
      Reclaim(frame, silhouette, &piece, &unheld);
      Trim(frame, silhouette, &piece);
    }
    for (Piece& piece : found) Add(std::move(piece), true);
    for (Piece& piece : rest) Add(std::move(piece), false);
  }

  /// The registered template's silhouette moved across the image onto the piece's pixels.
  /// The depth's smooth bias (KINECT.md step 7) moves no pixel, but it moves a slanted surface
  /// along the rays, and a rigid template follows it up or down its slope (a lamp's conical
  /// shade: 1 cm of depth is 2.5 cm of height). The silhouette, grown by 1 px for the edges the
  /// sensor fattens, is compared with the piece where the sensor returned depth (no fattening
  /// reaches into the projector's shadow); it is shifted in quarter pixels up to align_px,
  /// rows first, then columns, then rows again within 1 px, to the best IoU, and the object
  /// moves across the camera's x and y to match, at its mean depth.
  void Align(const RgbdFrame& frame, Piece* piece) const {
    const int reach = o_.align_px;
    if (reach <= 0 || piece->pixels.empty()) return;
    RegistrationResult& r = piece->registration;
    const PinholeCamera& cam = frame.depth_camera;
    const int w = frame.depth_m.width(), h = frame.depth_m.height();
    // The piece's box, with room for the shifts, as masks of the piece and of valid depth.
    auto [u0, v0, u1, v1] = BoxOf(piece->pixels, w);
    u0 -= reach + 2, v0 -= reach + 2, u1 += reach + 2, v1 += reach + 2;
    const int bw = u1 - u0 + 1, bh = v1 - v0 + 1;
    std::vector<uint8_t> mine(static_cast<size_t>(bw) * bh, 0), valid(mine.size(), 0), drawn(mine.size());
    for (int i : piece->pixels) mine[static_cast<size_t>(i / w - v0) * bw + (i % w - u0)] = 1;
    for (int v = std::max(0, v0); v <= std::min(h - 1, v1); ++v)
      for (int u = std::max(0, u0); u <= std::min(w - 1, u1); ++u)
        valid[static_cast<size_t>(v - v0) * bw + (u - u0)] = frame.depth_m(u, v) > 0;
    // The template's points in the box's pixel coordinates.
    const Eigen::Isometry3f camera_from_object = r.camera_from_object.cast<float>();
    std::vector<Eigen::Vector2f> uv;
    double depth_sum = 0;
    for (const auto& q : db_.templates[r.template_index].points) {
      const Eigen::Vector3f p = camera_from_object * q;
      if (p.z() <= 0) continue;
      uv.emplace_back(static_cast<float>(cam.fx * p.x() / p.z() + cam.cx - u0),
                      static_cast<float>(cam.fy * p.y() / p.z() + cam.cy - v0));
      depth_sum += p.z();
    }
    if (uv.empty()) return;
    const auto iou = [&](float du, float dv) {
      std::fill(drawn.begin(), drawn.end(), 0);
      for (const auto& p : uv) {
        const long u = std::lround(p.x() + du), v = std::lround(p.y() + dv);
        if (u >= 1 && v >= 1 && u < bw - 1 && v < bh - 1) drawn[static_cast<size_t>(v) * bw + u] = 1;
      }
      long both = 0, either = 0;
      for (int v = 1; v < bh - 1; ++v) {
        const uint8_t* up = &drawn[static_cast<size_t>(v - 1) * bw];
        const uint8_t* at = up + bw;
        const uint8_t* down = at + bw;
        const size_t row = static_cast<size_t>(v) * bw;
        for (int u = 1; u < bw - 1; ++u) {
          const uint8_t grown = (up[u - 1] | up[u] | up[u + 1] | at[u - 1] | at[u] | at[u + 1] | down[u - 1] | down[u] |
                                 down[u + 1]) & valid[row + u];
          both += grown & mine[row + u], either += grown | mine[row + u];
        }
      }
      return either > 0 ? static_cast<double>(both) / either : 0.0;
    };
    float du = 0, dv = 0;
    double best = iou(0, 0);
    const auto search = [&](bool rows, float from, int steps) {
      for (int k = 1; k <= steps; ++k)
        for (const float shift : {from + 0.25f * k, from - 0.25f * k}) {
          const double s = rows ? iou(du, shift) : iou(shift, dv);
          if (s > best) best = s, (rows ? dv : du) = shift;
        }
    };
    search(true, 0, 4 * reach);
    search(false, 0, 4 * reach);
    search(true, dv, 4);
    const double depth = depth_sum / uv.size();
    r.camera_from_object.translation() += Eigen::Vector3d(du * depth / cam.fx, dv * depth / cam.fy, 0);
  }

  /// Pixels no segment holds, on a registered object's template surface, join the object: the
  /// floor plane's inliers take the bottom few cm of whatever stands on it (a lamp's base), and
  /// the object segmenter's own planes and small clusters leave pixels to no one. On the
  /// surface: within reclaim_distance_m or one depth step at the pixel's range; on the
  /// template's silhouette, within reclaim_silhouette_steps depth steps (at 3.5 m a step is
  /// 3.7 cm, and the depth's bias moves a foot seen there off its template by about one more).
  void Reclaim(const RgbdFrame& frame, const std::vector<uint8_t>& silhouette, Piece* piece,
               std::vector<uint8_t>* unheld) {
    if (o_.reclaim_distance_m <= 0 || piece->pixels.empty()) return;
    const int w = frame.depth_m.width(), h = frame.depth_m.height();
    // Only near the object's pixels: their box, grown by a quarter and 8 px.
    auto [u0, v0, u1, v1] = BoxOf(piece->pixels, w);
    const int gu = 8 + (u1 - u0) / 4, gv = 8 + (v1 - v0) / 4;
    u0 = std::max(0, u0 - gu), u1 = std::min(w - 1, u1 + gu), v0 = std::max(0, v0 - gv), v1 = std::min(h - 1, v1 + gv);
    const RegistrationResult& r = piece->registration;
    const Eigen::Isometry3f object_from_camera = r.camera_from_object.inverse().cast<float>();
    const BucketGrid& surface = surfaces_[r.template_index];
    const float near = static_cast<float>(o_.reclaim_distance_m);
    const float on_silhouette = static_cast<float>(o_.reclaim_silhouette_steps);
    std::vector<int> claimed;  // ascending
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) {
        const int i = v * w + u;
        if (!(*unheld)[i]) continue;
        const float z = frame.depth_m.data()[i];
        const float reach = std::max(near, (silhouette[i] ? on_silhouette : 1.f) * kDepthStepAt1m * z * z);
        if (surface.Nearest(object_from_camera * frame.depth_camera.Unproject(u, v, z), reach * reach) < 0) continue;
        claimed.push_back(i);
        (*unheld)[i] = 0;
      }
    if (claimed.empty()) return;
    for (Plane& plane : scene_.planes) {
      std::vector<int> kept;
      kept.reserve(plane.pixels.size());
      std::set_difference(plane.pixels.begin(), plane.pixels.end(), claimed.begin(), claimed.end(), std::back_inserter(kept));
      plane.pixels = std::move(kept);
    }
    std::vector<int> joined;
    std::merge(piece->pixels.begin(), piece->pixels.end(), claimed.begin(), claimed.end(), std::back_inserter(joined));
    piece->pixels = std::move(joined);
  }

  /// The depth pixels the registered template's points fall on.
  std::vector<uint8_t> Silhouette(const RgbdFrame& frame, const RegistrationResult& r) const {
    const int w = frame.depth_m.width(), h = frame.depth_m.height();
    const Eigen::Isometry3f camera_from_object = r.camera_from_object.cast<float>();
    std::vector<uint8_t> covered(static_cast<size_t>(w) * h, 0);
    for (const auto& q : db_.templates[r.template_index].points) {
      const Eigen::Vector3f p = camera_from_object * q;
      if (p.z() <= 0) continue;
      const Eigen::Vector2d uv = frame.depth_camera.Project(p.cast<double>());
      const long u = std::lround(uv.x()), v = std::lround(uv.y());
      if (u >= 0 && u < w && v >= 0 && v < h) covered[v * w + u] = 1;
    }
    return covered;
  }

  /// Edge pixels of a registered object off its template's silhouette are dropped: block
  /// matching fattens a foreground edge into the background (KINECT.md step 6), so pixels
  /// with a surface 3 % farther within trim_edge_px that the registered template does not
  /// cover are the background's.
  void Trim(const RgbdFrame& frame, const std::vector<uint8_t>& silhouette, Piece* piece) const {
    const int reach = o_.trim_edge_px;
    if (reach <= 0) return;
    size_t kept = 0;
    for (int i : piece->pixels)
      if (silhouette[i] || !NearFartherSurface(frame.depth_m, i, reach)) piece->pixels[kept++] = i;
    piece->pixels.resize(kept);
  }

  /// The fraction of the template's points facing the camera, at the registered pose, behind
  /// which the camera sees farther than margin_m: surface the object would put where the
  /// sensor sees through it. Points off the image or over holes do not count.
  double SeeThrough(const RgbdFrame& frame, const RegistrationResult& r, double margin_m) const {
    const Template& t = db_.templates[r.template_index];
    const Eigen::Isometry3f camera_from_object = r.camera_from_object.cast<float>();
    const PinholeCamera& cam = frame.depth_camera;
    int seen = 0, through = 0;
    for (size_t i = 0; i < t.points.size(); ++i) {
      const Eigen::Vector3f p = camera_from_object * t.points[i];
      if (p.z() <= 0 || (camera_from_object.linear() * t.normals[i]).dot(p) >= 0) continue;
      const Eigen::Vector2d uv = cam.Project(p.cast<double>());
      const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
      if (u < 0 || v < 0 || u >= frame.depth_m.width() || v >= frame.depth_m.height()) continue;
      const float d = frame.depth_m(u, v);
      if (!(d > 0)) continue;
      ++seen;
      through += d > p.z() + margin_m;
    }
    return seen > 0 ? static_cast<double>(through) / seen : 1.0;
  }

  /// The largest fraction of the template's points, at the registered pose, more than
  /// margin_m behind a background plane that the piece itself stands in front of: an object
  /// does not stand through a wall (a patch of wall fits the back of a chair whose seat would
  /// be inside the wall, hidden from the camera).
  double ThroughPlanes(const Piece& piece, double margin_m) const {
    const Template& t = db_.templates[piece.registration.template_index];
    const Eigen::Isometry3d& camera_from_object = piece.registration.camera_from_object;
    double worst = 0;
    for (const Plane& plane : scene_.planes) {
      const Eigen::Vector3d n = plane.coefficients.head<3>();
      const double d = plane.coefficients[3];
      size_t behind = 0;
      for (const auto& p : piece.points) behind += n.dot(p.cast<double>()) + d < -margin_m;
      if (behind > 0.05 * piece.points.size()) continue;  // the piece is behind this plane (under a table top)
      const size_t stride = std::max<size_t>(1, t.points.size() / 2000);
      size_t through = 0, n_points = 0;
      for (size_t i = 0; i < t.points.size(); i += stride, ++n_points)
        through += n.dot(camera_from_object * t.points[i].cast<double>()) + d < -margin_m;
      worst = std::max(worst, static_cast<double>(through) / std::max<size_t>(1, n_points));
    }
    return worst;
  }

  /// A registration good enough for a database object. A fragment (a patch of wall) fits
  /// anywhere on a template: the cluster must span a good part of the template too. And a
  /// template in front of what the sensor sees, or through a wall, is not there.
  bool Accepted(const RgbdFrame& frame, const Piece& piece) const {
    const RegistrationResult& r = piece.registration;
    if (!r.success || r.fitness < o_.min_fitness || piece.points.empty()) return false;
    Eigen::Vector3f lo = piece.points[0], hi = piece.points[0];
    for (const auto& p : piece.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    return (hi - lo).norm() >= o_.min_extent * db_.templates[r.template_index].diameter_m &&
           SeeThrough(frame, r, kSeeThroughMargin) <= o_.max_see_through &&
           ThroughPlanes(piece, kSeeThroughMargin) <= o_.max_see_through;
  }

  /// Whether two registrations place the same template within group_distance_m.
  bool SameSpot(const RegistrationResult& a, const RegistrationResult& b) const {
    return a.success && b.success && a.template_index == b.template_index &&
           (a.camera_from_object.translation() - b.camera_from_object.translation()).norm() <= o_.group_distance_m;
  }

  /// The two pieces as one cluster, registered.
  Piece Joined(const RgbdFrame& frame, const Piece& a, const Piece& b) {
    Piece both;
    both.points = a.points;
    both.points.insert(both.points.end(), b.points.begin(), b.points.end());
    std::merge(a.pixels.begin(), a.pixels.end(), b.pixels.begin(), b.pixels.end(), std::back_inserter(both.pixels));
    both.clusters = a.clusters + b.clusters;
    both.registration = registrar_->Register(both.points, frame.down);
    return both;
  }

  /// Each pending piece, largest first, registered together with an object or a later
  /// pending piece at the same spot (SameSpot); the first pair that is accepted stands.
  void Group(const RgbdFrame& frame, std::vector<Piece>* found, std::vector<Piece>* pending) {
    if (o_.group_distance_m <= 0) return;
    std::vector<Piece>& p = *pending;
    std::vector<char> taken(p.size(), 0);
    for (size_t i = 0; i < p.size(); ++i) {
      if (taken[i]) continue;  // already registered with an earlier piece
      for (Piece& object : *found) {
        if (!SameSpot(object.registration, p[i].registration)) continue;
        Piece both = Joined(frame, object, p[i]);
        if (!Accepted(frame, both)) continue;
        object = std::move(both);
        taken[i] = 1;
        break;
      }
      for (size_t j = i + 1; j < p.size() && !taken[i]; ++j) {
        if (taken[j] || !SameSpot(p[i].registration, p[j].registration)) continue;
        Piece both = Joined(frame, p[i], p[j]);
        if (!Accepted(frame, both)) continue;
        found->push_back(std::move(both));
        taken[i] = taken[j] = 1;
      }
    }
    std::vector<Piece> left;
    for (size_t i = 0; i < p.size(); ++i)
      if (!taken[i]) left.push_back(std::move(p[i]));
    p = std::move(left);
  }

  /// Whether the piece lies on an object's template (merge_fraction of its points within
  /// merge_distance_m); if so it joins that object.
  bool MergeInto(std::vector<Piece>* found, const Piece& piece) const {
    for (Piece& object : *found) {
      const RegistrationResult& r = object.registration;
      if (piece.points.empty()) continue;
      const Eigen::Isometry3f object_from_camera = r.camera_from_object.inverse().cast<float>();
      const Occupancy& near = occupancy_[r.template_index];
      size_t inside = 0;
      for (const auto& p : piece.points) inside += near.Near(object_from_camera * p);
      if (inside < o_.merge_fraction * piece.points.size()) continue;
      std::vector<int> joined;
      std::merge(object.pixels.begin(), object.pixels.end(), piece.pixels.begin(), piece.pixels.end(),
                 std::back_inserter(joined));
      object.pixels = std::move(joined);
      object.points.insert(object.points.end(), piece.points.begin(), piece.points.end());
      object.clusters += piece.clusters;
      return true;
    }
    return false;
  }

  /// The piece as a scene object, with its registration when `registered`.
  void Add(Piece piece, bool registered) {
    SceneObject object;
    object.pixels = std::move(piece.pixels);
    object.clusters = piece.clusters;
    if (registered) {
      object.template_index = piece.registration.template_index;
      object.camera_from_object = piece.registration.camera_from_object;
      object.fitness = piece.registration.fitness;
    }
    scene_.objects.push_back(std::move(object));
  }

  /// Live tracks follow their target; new detections away from them start new ones.
  void Track(const RgbdFrame& frame) {
    const std::vector<PixelBox> boxes = dynamic_->Detect(frame).boxes;
    for (size_t k = 0; k < live_.size();) {
      live_[k].track.state = live_[k].tracker->Update(frame);
      // Two detections of one object (the ball where it was and where it is, in a frame
      // difference) start two tracks that converge on it: the younger one ends.
      const bool duplicate = live_[k].track.state.valid &&
                             std::any_of(live_.begin(), live_.begin() + static_cast<long>(k), [&](const Live& older) {
                               return BoxOverlap(older.track.state.box, live_[k].track.state.box) > o_.duplicate_overlap;
                             });
      if (live_[k].track.state.valid && !duplicate) {
        ++k;
      } else {
        live_.erase(live_.begin() + static_cast<long>(k));
      }
    }
    for (const PixelBox& box : boxes) {
      if (static_cast<int>(live_.size()) >= o_.max_tracks) break;
      const bool known = std::any_of(live_.begin(), live_.end(),
                                     [&](const Live& l) { return BoxOverlap(l.track.state.box, box) > 0.3; });
      if (known) continue;
      Live l{GlobalRegistry().MakeAs<Tracker>(tracker_name_), {next_id_, {}}};
      l.track.state = l.tracker->Start(frame, box);
      if (!l.track.state.valid) continue;
      ++next_id_;
      live_.push_back(std::move(l));
    }
    scene_.tracks.clear();
    for (const auto& l : live_) scene_.tracks.push_back(l.track);
  }

  struct Live {
    std::unique_ptr<Tracker> tracker;
    SceneTrack track;
  };

  EnvCapOptions o_;
  std::unique_ptr<PlaneSegmenter> planes_;
  std::unique_ptr<ObjectSegmenter> objects_;
  std::unique_ptr<Registrar> registrar_;
  std::unique_ptr<DynamicDetector> dynamic_;
  std::string tracker_name_;
  TemplateDatabase db_;
  std::vector<Occupancy> occupancy_;
  std::vector<BucketGrid> surfaces_;  // per template, exact nearest points
  SceneDescription scene_;
  std::vector<Live> live_;
  bool started_ = false;
  int next_id_ = 1;
};

}  // namespace

void RegisterPipeline(Registry& registry) {
  EnvCapOptions seed;
  AddVariant<ScenePipeline, EnvCap>(registry, "pipeline.envcap",
                                    "seed 000's system: planes.ransac, objects.euclidean, register.fpfh_sacia_icp at "
                                    "start-up; dynamic.framediff and track.meanshift every frame",
                                    seed);
  EnvCapOptions best = seed;
  best.stages = 1;
  best.min_fitness = 0.75;  // register.rest_icp's inliers widen with the depth step
  best.align_px = 6;
  best.reclaim_silhouette_steps = 2;
  AddVariant<ScenePipeline, EnvCap>(registry, "pipeline.envcap.best",
                                    "the same system with planes.msac, register.rest_icp, dynamic.mog2 and "
                                    "track.meanshift.kalman",
                                    best);
}

}  // namespace kinsim::algorithms
