#include "apps/eval/evaluators.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "algorithms/fusion/fusion.h"
#include "apps/eval/mesh_io.h"
#include "apps/eval/scoring.h"
#include "apps/eval/surface_sequence.h"
#include "core/atomic_file.h"

namespace kinsim::harness {
namespace {

/// The surface scores' thresholds (m): Tanks and Temples' tau, at the voxel and twice it.
constexpr double kTau1 = 0.01, kTau2 = 0.02;

/// Fusion (seed 001, Sec. 2.1): every frame of every sensor of the rig fused as it comes, with
/// the pose the sensor reports; after the last frame the mesh is scored against the true
/// surface the sensors saw (SurfaceTruth: their ideal depth, at their true poses). A frame's
/// time is the fusion of all its sensors' depth maps; extracting the mesh is `mesh_ms`.
class FusionEvaluator final : public SurfaceSequenceEvaluator {
 public:
  FusionEvaluator(const algorithms::Registry& registry, const std::string& variant)
      : fusion_(registry.MakeAs<algorithms::Fusion>(variant)) {}


  void Finish(reports::Result* r) const override {
    Score();
    const metrics::SurfaceResult at1 = metrics::ScoreDistances(distances_, kTau1);
    const metrics::SurfaceResult at2 = metrics::ScoreDistances(distances_, kTau2);
    r->metrics["accuracy_m"] = at1.accuracy_m;
    r->metrics["completeness_m"] = at1.completeness_m;
    r->metrics["chamfer_l1_m"] = at1.chamfer_l1_m;
    r->metrics["precision_1cm"] = at1.precision;
    r->metrics["recall_1cm"] = at1.recall;
    r->metrics["fscore_1cm"] = at1.fscore;
    r->metrics["fscore_2cm"] = at2.fscore;
    r->metrics["normal_consistency"] = distances_.normal_consistency;
    // Colour: each vertex within kTau1 of the truth against its nearest sample's noise-free colour.
    double sum = 0;
    size_t n = 0;
    const std::vector<Eigen::Vector3f>& colors = truth_.colors();
    for (size_t i = 0; i < distances_.to_truth.size(); ++i) {
      if (!(distances_.to_truth[i] <= kTau1)) continue;
      const Eigen::Vector3f& c = colors[distances_.nearest_truth[i]];
      if (c.x() < 0) continue;
      sum += (mesh_.colors[i] - c).cwiseAbs().sum() / 3, ++n;
    }
    r->metrics["color_error"] = n ? sum / n : kNaN;
    r->metrics["mesh_ms"] = mesh_ms_;
    r->metrics["vertices"] = static_cast<double>(mesh_.vertices.size());
  }

  /// The fused mesh, `<stem>.ply` (binary PLY with vertex colours, world frame, m).
  void WriteOutputs(const std::filesystem::path& dir, const std::string& stem) const override {
    Score();
    std::filesystem::create_directories(dir);
    WriteFileAtomic(dir / (stem + ".ply"), MeshPly(mesh_));
  }

 private:
  void Feed(const algorithms::RgbdFrame& frame) override { fusion_->Integrate(frame); }

  /// The mesh and its distances, once (Finish and WriteOutputs both want them).
  void Score() const {
    if (scored_) return;
    scored_ = true;
    mesh_ms_ = TimeMs([&] { mesh_ = fusion_->Mesh(); });
    distances_ = metrics::MeshDistances(mesh_.vertices, mesh_.triangles, truth_.samples());
  }

  std::unique_ptr<algorithms::Fusion> fusion_;
  mutable bool scored_ = false;
  mutable algorithms::ColoredMesh mesh_;
  mutable double mesh_ms_ = 0;
  mutable metrics::SurfaceDistances distances_;
};

std::unique_ptr<TaskEvaluator> MakeFusion(const EvaluatorInputs& in) {
  return std::make_unique<FusionEvaluator>(in.registry, in.variant.name);
}

}  // namespace

TaskSpec FusionTask() {
  TaskSpec t{"fusion",
             "fusion of every sensor's depth and colour, frame by frame at the poses the sensors report, into one "
             "surface (seed 001, Sec. 2.1), scored against the true surface the sensors saw",
             false,
             [](const sim::Scenario& s) { return std::count(s.tasks.begin(), s.tasks.end(), "fusion") > 0; },
             MakeFusion,
             {{"accuracy_m", kLower, "m", true,
               "mean distance from a mesh vertex to the true surface (the nearest ideal-depth sample's tangent disk)"},
              {"completeness_m", kLower, "m", true, "mean distance from a true sample to the mesh (its nearest vertex's triangles)"},
              {"chamfer_l1_m", kLower, "m", true, "(accuracy_m + completeness_m) / 2"},
              {"precision_1cm", kHigher, "", true, "share of mesh vertices within 1 cm of the true surface"},
              {"recall_1cm", kHigher, "", true, "share of true samples within 1 cm of the mesh"},
              {"fscore_1cm", kHigher, "", true, "F-score of precision and recall at 1 cm (Tanks and Temples)"},
              {"fscore_2cm", kHigher, "", true, "F-score at 2 cm"},
              {"normal_consistency", kHigher, "", true,
               "mean |cos| between a point's normal and its nearest counterpart's, vertices and samples alike"},
              {"color_error", kLower, "", true,
               "mean absolute difference per channel (0-1) between a vertex's colour and its nearest sample's noise-free "
               "colour, over vertices within 1 cm"},
              {"mesh_ms", kLower, "ms", false, "marching cubes over the whole volume, once after the last frame"},
              {"vertices", kHigher, "", false, "mesh vertices"}}};
  t.takes_rig = true;
  return t;
}

}  // namespace kinsim::harness
