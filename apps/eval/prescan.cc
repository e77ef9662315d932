#include "apps/eval/evaluators.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "algorithms/prescan/prescan.h"
#include "apps/eval/mesh_io.h"
#include "apps/eval/scoring.h"
#include "apps/eval/surface_sequence.h"
#include "core/atomic_file.h"

namespace kinsim::harness {
namespace {

/// A found plane is a true room plane's when within these of it.
constexpr double kPlaneMatchDeg = 10, kPlaneMatchM = 0.1;

/// The pre-scan (seed 001, Sec. 2.3, step 1): every frame of the handheld sensor fused as it
/// comes; after the last, the room model is scored. Room planes: each true planar background
/// object seen (floor, ceiling, walls), its plane fitted to its true samples, against the found
/// plane nearest it in angle within kPlaneMatchDeg and kPlaneMatchM; the errors are the worst
/// of the six. Furniture: each mesh vertex stands on the object of its nearest true sample,
/// however far (the noise's fringe is its object's, a bulge off a wall is that wall's, and a
/// phantom surface counts against the piece it is put in); the components are scored as an
/// instance segmentation of the vertices (PQ at IoU > 0.5), and the room frame by its IoU with
/// the vertices on background objects. Each component is then labelled static or semi-static from the class of the object it overlaps most (the paper's
/// manual step): background static, the rest semi-static.
class PrescanEvaluator final : public SurfaceSequenceEvaluator {
 public:
  PrescanEvaluator(const algorithms::Registry& registry, const std::string& variant, const sim::Scenario& scenario)
      : scanner_(registry.MakeAs<algorithms::RoomScanner>(variant)), scenario_(scenario) {}


  void Finish(reports::Result* r) const override {
    Score();
    r->metrics["planes_found"] = planes_found_;
    r->metrics["plane_normal_error_deg"] = plane_normal_deg_;
    r->metrics["plane_offset_error_m"] = plane_offset_m_;
    r->metrics["room_iou"] = room_iou_;
    r->metrics["pq"] = segmentation_.pq;
    r->metrics["mean_iou"] = segmentation_.mean_iou;
    r->metrics["components"] = model_.components;
    r->metrics["finish_ms"] = finish_ms_;
  }

  /// `<stem>.prescan.json` (the planes, and each part with its file, its object and its label)
  /// beside `<stem>.room.ply` and `<stem>.part_NN.ply`.
  void WriteOutputs(const std::filesystem::path& dir, const std::string& stem) const override {
    Score();
    std::filesystem::create_directories(dir);
    nlohmann::json j;
    j["algorithm"] = stem;
    j["planes"] = nlohmann::json::array();
    for (const Eigen::Vector4d& p : model_.planes) j["planes"].push_back({p[0], p[1], p[2], p[3]});
    const auto write = [&](int part, const std::string& file) {
      std::vector<char> keep(model_.part.size());
      for (size_t i = 0; i < keep.size(); ++i) keep[i] = model_.part[i] == part;
      WriteFileAtomic(dir / file, MeshPly(SubMesh(model_.mesh, keep)));
    };
    write(algorithms::RoomModel::kRoomPart, stem + ".room.ply");
    j["room"] = stem + ".room.ply";
    j["parts"] = nlohmann::json::array();
    for (int c = 1; c <= model_.components; ++c) {
      char file[64];
      std::snprintf(file, sizeof file, ".part_%02d.ply", c);
      write(c, stem + file);
      const int o = object_of_part_[c];
      j["parts"].push_back({{"id", c},
                            {"file", stem + file},
                            {"object", o >= 0 ? scenario_.objects[o].name : ""},
                            {"label", o < 0 ? "unknown" : scenario_.objects[o].object_class == sim::ObjectClass::kBackground
                                                              ? "static"
                                                              : "semi-static"}});
    }
    WriteFileAtomic(dir / (stem + ".prescan.json"), j.dump(2) + "\n");
  }

 private:
  void Feed(const algorithms::RgbdFrame& frame) override { scanner_->AddFrame(frame); }

  void Score() const {
    if (scored_) return;
    scored_ = true;
    finish_ms_ = TimeMs([&] { model_ = scanner_->Finish(); });
    const metrics::SurfaceSamples& samples = truth_.samples();
    const std::vector<uint16_t>& labels = truth_.labels();
    // The room's true planes: each planar background object's samples.
    std::map<int, std::vector<size_t>> on_object;
    for (size_t i = 0; i < labels.size(); ++i)
      if (labels[i] > 0) on_object[labels[i] - 1].push_back(i);
    planes_found_ = 0, plane_normal_deg_ = 0, plane_offset_m_ = 0;
    int planes_true = 0;
    for (const auto& [o, index] : on_object) {
      if (!IsPlanar(scenario_.objects[o]) || index.size() < 100) continue;
      ++planes_true;
      Eigen::Vector3d c = Eigen::Vector3d::Zero(), facing = Eigen::Vector3d::Zero();
      for (size_t i : index) c += samples.points[i].cast<double>(), facing += samples.normals[i].cast<double>();
      c /= static_cast<double>(index.size());
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (size_t i : index) cov += (samples.points[i].cast<double>() - c) * (samples.points[i].cast<double>() - c).transpose();
      Eigen::Vector3d n = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
      if (n.dot(facing) < 0) n = -n;
      double best_deg = kNaN, best_m = kNaN;
      for (const Eigen::Vector4d& p : model_.planes) {
        const double deg = std::acos(std::clamp(p.head<3>().dot(n), -1.0, 1.0)) * 180 / M_PI;
        const double m = std::abs(p.head<3>().dot(c) + p[3]);
        if (deg <= kPlaneMatchDeg && m <= kPlaneMatchM && !(deg >= best_deg)) best_deg = deg, best_m = m;
      }
      if (std::isnan(best_deg)) continue;
      ++planes_found_;
      plane_normal_deg_ = std::max(plane_normal_deg_, best_deg);
      plane_offset_m_ = std::max(plane_offset_m_, best_m);
    }
    if (planes_found_ == 0) plane_normal_deg_ = plane_offset_m_ = kNaN;
    // The vertices' true objects (none without a true sample).
    const metrics::SurfaceDistances d = metrics::MeshDistances(model_.mesh.vertices, model_.mesh.triangles, samples);
    const size_t nv = model_.mesh.vertices.size();
    std::vector<int> object(nv, -1);
    if (d.nearest_truth.size() == nv)
      for (size_t i = 0; i < nv; ++i) object[i] = labels[d.nearest_truth[i]] - 1;
    std::map<int, int> id_of_object;  // furniture object -> 1..n
    std::vector<int> gt(nv, 0), found(nv, 0);
    long room_and = 0, room_or = 0;
    for (size_t i = 0; i < nv; ++i) {
      const int o = object[i];
      const bool background = o >= 0 && scenario_.objects[o].object_class == sim::ObjectClass::kBackground;
      if (o >= 0 && !background) gt[i] = id_of_object.try_emplace(o, static_cast<int>(id_of_object.size()) + 1).first->second;
      found[i] = std::max(0, model_.part[i]);
      const bool room = model_.part[i] == algorithms::RoomModel::kRoomPart;
      room_and += room && background, room_or += room || background;
    }
    room_iou_ = room_or ? static_cast<double>(room_and) / room_or : kNaN;
    segmentation_ = metrics::ScoreSegmentation(gt, static_cast<int>(id_of_object.size()), found, model_.components);
    // Each part's object: the one it overlaps most.
    std::vector<std::map<int, long>> overlap(model_.components + 1);
    for (size_t i = 0; i < nv; ++i)
      if (found[i] > 0 && object[i] >= 0) ++overlap[found[i]][object[i]];
    object_of_part_.assign(model_.components + 1, -1);
    for (int c = 1; c <= model_.components; ++c) {
      long best = 0;
      for (const auto& [o, n] : overlap[c])
        if (n > best) best = n, object_of_part_[c] = o;
    }
  }

  std::unique_ptr<algorithms::RoomScanner> scanner_;
  const sim::Scenario& scenario_;
  mutable bool scored_ = false;
  mutable algorithms::RoomModel model_;
  mutable double finish_ms_ = 0, plane_normal_deg_ = 0, plane_offset_m_ = 0, room_iou_ = 0;
  mutable int planes_found_ = 0;
  mutable metrics::SegmentationResult segmentation_;
  mutable std::vector<int> object_of_part_;
};

std::unique_ptr<TaskEvaluator> MakePrescan(const EvaluatorInputs& in) {
  return std::make_unique<PrescanEvaluator>(in.registry, in.variant.name, in.scenario);
}

}  // namespace

TaskSpec PrescanTask() {
  TaskSpec t{"prescan",
             "the room's pre-scan (seed 001, Sec. 2.3 step 1): a handheld Kinect's frames fused and meshed, the room frame "
             "found as a box's six planes, the furniture as the mesh's other connected components",
             false,
             [](const sim::Scenario& s) { return std::count(s.tasks.begin(), s.tasks.end(), "prescan") > 0; },
             MakePrescan,
             {{"planes_found", kHigher, "", true, "true room planes (floor, ceiling, walls seen) matched within 10 deg and 10 cm"},
              {"plane_normal_error_deg", kLower, "deg", true, "the worst matched room plane's normal error"},
              {"plane_offset_error_m", kLower, "m", true,
               "the worst matched room plane's distance from the centroid of its true surface"},
              {"room_iou", kHigher, "", true, "IoU of the vertices labelled room frame with those on background objects"},
              {"pq", kHigher, "", true, "panoptic quality of the furniture components over the mesh vertices (each on its nearest true surface's object), a match at IoU > 0.5"},
              {"mean_iou", kHigher, "", true, "mean over the furniture objects of their best component's IoU"},
              {"components", kHigher, "", false, "furniture components found"},
              {"finish_ms", kLower, "ms", false, "meshing, the room's planes and the components, once after the last frame"}}};
  t.takes_rig = true;
  return t;
}

}  // namespace kinsim::harness
