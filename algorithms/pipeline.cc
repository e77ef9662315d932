// pipeline.envcap: seed 000's environment capture, its stages composed from registered variants.
#include "algorithms/pipeline.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <unordered_set>

#include "algorithms/dynamic.h"
#include "algorithms/objects.h"
#include "algorithms/register.h"
#include "core/check.h"

namespace kinsim::algorithms {

std::vector<ParamField> EnvCapOptions::Fields() {
  return {{"min_cluster_points", &min_cluster_points, "smaller clusters are not registered, >= 10"},
          {"min_fitness", &min_fitness, "registrations with less fitness are not database objects, [0, 1]"},
          {"min_extent", &min_extent, "a registered cluster spans at least this fraction of its template's diameter, [0, 1]"},
          {"merge_distance_m", &merge_distance_m, "a cluster this close to a registered template joins it (m), > 0"},
          {"merge_fraction", &merge_fraction, "... with at least this fraction of its points, (0, 1]"},
          {"max_tracks", &max_tracks, "dynamic objects followed at once, >= 1"},
          {"stages", &stages, "0: the seed's stage variants, 1: the best of ours"}};
}

void EnvCapOptions::Check() const {
  KINSIM_THROW_UNLESS(min_cluster_points >= 10, "pipeline: min_cluster_points = ", min_cluster_points, " must be >= 10");
  KINSIM_THROW_UNLESS(min_fitness >= 0 && min_fitness <= 1, "pipeline: min_fitness = ", min_fitness, " must be in [0, 1]");
  KINSIM_THROW_UNLESS(min_extent >= 0 && min_extent <= 1, "pipeline: min_extent = ", min_extent, " must be in [0, 1]");
  KINSIM_THROW_UNLESS(merge_distance_m > 0, "pipeline: merge_distance_m = ", merge_distance_m, " must be > 0");
  KINSIM_THROW_UNLESS(merge_fraction > 0 && merge_fraction <= 1, "pipeline: merge_fraction = ", merge_fraction,
                      " must be in (0, 1]");
  KINSIM_THROW_UNLESS(max_tracks >= 1, "pipeline: max_tracks = ", max_tracks, " must be >= 1");
  KINSIM_THROW_UNLESS(stages == 0 || stages == 1, "pipeline: stages = ", stages, " must be 0 or 1");
}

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
    registrar_ = r.MakeAs<Registrar>(seed ? "register.fpfh_sacia_icp" : "register.upright_icp");
    dynamic_ = r.MakeAs<DynamicDetector>(seed ? "dynamic.framediff" : "dynamic.mog2");
    tracker_name_ = seed ? "track.meanshift" : "track.meanshift.kalman";
  }

  void SetTemplates(const TemplateDatabase& db) override {
    db_ = db;
    registrar_->SetTemplates(db_);
    occupancy_.clear();
    for (const auto& t : db_.templates) occupancy_.emplace_back(t.points, static_cast<float>(o_.merge_distance_m));
  }

  const SceneDescription& Frame(const RgbdFrame& frame) override {
    if (!started_) StartUp(frame), started_ = true;
    Track(frame);
    return scene_;
  }

 private:
  /// Planes, clusters, registration; a cluster lying on an already registered template (the
  /// chair's back beside its seat, seed Fig. 4) joins that object.
  void StartUp(const RgbdFrame& frame) {
    scene_ = {};
    scene_.planes = planes_->Segment(frame).planes;
    const int w = frame.depth_m.width();
    for (const ObjectSegment& segment : objects_->Segment(frame).objects) {
      std::vector<Eigen::Vector3f> points;
      points.reserve(segment.pixels.size());
      for (int i : segment.pixels) points.push_back(frame.depth_camera.Unproject(i % w, i / w, frame.depth_m.data()[i]));
      if (MergeIntoRegistered(points, segment.pixels)) continue;
      SceneObject object;
      object.pixels = segment.pixels;
      if (static_cast<int>(points.size()) >= o_.min_cluster_points) {
        const RegistrationResult r = registrar_->Register(points, frame.down);
        // A fragment (a patch of wall) fits anywhere on a template: the cluster must span a
        // good part of the template too.
        Eigen::Vector3f lo = points[0], hi = points[0];
        for (const auto& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
        const bool spans = r.success && (hi - lo).norm() >= o_.min_extent * db_.templates[r.template_index].diameter_m;
        if (r.success && r.fitness >= o_.min_fitness && spans) {
          object.template_index = r.template_index;
          object.camera_from_object = r.camera_from_object;
          object.fitness = r.fitness;
        }
      }
      scene_.objects.push_back(std::move(object));
    }
  }

  bool MergeIntoRegistered(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& pixels) {
    for (SceneObject& object : scene_.objects) {
      if (object.template_index < 0 || points.empty()) continue;
      const Eigen::Isometry3f object_from_camera = object.camera_from_object.inverse().cast<float>();
      const Occupancy& near = occupancy_[object.template_index];
      size_t inside = 0;
      for (const auto& p : points) inside += near.Near(object_from_camera * p);
      if (inside < o_.merge_fraction * points.size()) continue;
      std::vector<int> joined;
      std::merge(object.pixels.begin(), object.pixels.end(), pixels.begin(), pixels.end(), std::back_inserter(joined));
      object.pixels = std::move(joined);
      ++object.clusters;
      return true;
    }
    return false;
  }

  /// Live tracks follow their target; new detections away from them start new ones.
  void Track(const RgbdFrame& frame) {
    const std::vector<PixelBox> boxes = dynamic_->Detect(frame).boxes;
    for (size_t k = 0; k < live_.size();) {
      live_[k].track.state = live_[k].tracker->Update(frame);
      if (live_[k].track.state.valid) {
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
  AddVariant<ScenePipeline, EnvCap>(registry, "pipeline.envcap.best",
                                    "the same system with planes.msac, register.upright_icp, dynamic.mog2 and "
                                    "track.meanshift.kalman",
                                    best);
}

}  // namespace kinsim::algorithms
