#include "apps/eval/evaluators.h"
#include "apps/eval/pose.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "algorithms/pose/pose.h"
#include "apps/eval/scoring.h"
#include "apps/truth/symmetry.h"
#include "core/rng.h"
#include "metrics/metrics.h"

namespace kinsim::harness {
namespace {


/// The measurement model of an object: its face planes when its mesh is convex (the seed's
/// analytic polytope), else its triangles (exact distances, looked up through a grid).
algorithms::PoseModel ModelOf(const sim::ObjectSpec& o) {
  if (o.shape.kind == sim::ShapeSpec::Kind::kBox) return algorithms::PoseModel::Box(o.shape.size);
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector4d> planes;
  for (const auto& part : o.mesh->parts) {
    vertices.insert(vertices.end(), part.positions.begin(), part.positions.end());
    for (const auto& t : part.triangles) {
      const Eigen::Vector3d a = part.positions[t[0]].cast<double>(), b = part.positions[t[1]].cast<double>(),
                            c = part.positions[t[2]].cast<double>();
      Eigen::Vector3d n = (b - a).cross(c - a);
      if (n.norm() < 1e-12) continue;
      n.normalize();
      const Eigen::Vector4d plane(n.x(), n.y(), n.z(), -n.dot(a));
      if (std::none_of(planes.begin(), planes.end(), [&](const Eigen::Vector4d& q) { return (q - plane).norm() < 1e-6; }))
        planes.push_back(plane);
    }
  }
  const bool convex = planes.size() >= 4 && std::all_of(planes.begin(), planes.end(), [&](const Eigen::Vector4d& q) {
    return std::all_of(vertices.begin(), vertices.end(),
                       [&](const Eigen::Vector3f& v) { return q.head<3>().dot(v.cast<double>()) + q[3] < 1e-6; });
  });
  if (convex) return algorithms::PoseModel::Polytope(planes);
  std::vector<Eigen::Vector3i> triangles;
  int base = 0;
  for (const auto& part : o.mesh->parts) {
    for (const auto& t : part.triangles) triangles.push_back(t.cast<int>() + Eigen::Vector3i::Constant(base));
    base += static_cast<int>(part.positions.size());
  }
  return algorithms::PoseModel::Mesh(vertices, triangles, 0.005, 0.03);
}



/// The search region of a dof-DOF estimate, centred on `gt` moved by `offset` (fractions of the
/// region's radii: x, y, z, then the rotation vector): 2 and 3 DOF in the world floor plane
/// (its x, y and yaw), 6 DOF in full.
algorithms::PoseRegion RegionAround(const Eigen::Isometry3d& gt, const Eigen::Matrix<double, 6, 1>& offset, int dof,
                                    const Eigen::Isometry3d& world_from_depth, const PinholeCamera& k) {
  const Eigen::Isometry3d camera_from_world = world_from_depth.inverse();
  algorithms::PoseRegion region;
  region.dof = static_cast<algorithms::PoseRegion::Dof>(dof);
  // The image's edges, half a pixel past the outermost pixels' centres.
  region.view_bounds << (-0.5 - k.cx) / k.fx, (k.width - 0.5 - k.cx) / k.fx, (-0.5 - k.cy) / k.fy,
      (k.height - 0.5 - k.cy) / k.fy;
  region.plane_axes = dof == 6 ? Eigen::Matrix3d::Identity() : Eigen::Matrix3d(camera_from_world.linear());
  region.translation_radius_m = dof == 6 ? Eigen::Vector3d(0.05, 0.05, 0.05) : Eigen::Vector3d(0.08, 0.08, 0);
  region.rotation_radius_rad = dof == 6 ? 0.35 : 0.6;
  region.center = gt;
  if (dof == 6) {
    region.center.translation() += offset.head<3>().cwiseProduct(region.translation_radius_m);
    const Eigen::Vector3d w = offset.tail<3>() * region.rotation_radius_rad / std::sqrt(3.0);
    region.center.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * gt.linear();
  } else {
    region.center.translation() += region.plane_axes * Eigen::Vector3d(offset[0] * region.translation_radius_m[0],
                                                                       offset[1] * region.translation_radius_m[1], 0);
    if (dof == 3)
      region.center.linear() =
          Eigen::AngleAxisd(offset[5] * region.rotation_radius_rad, region.plane_axes.col(2)).toRotationMatrix() * gt.linear();
  }
  return region;
}


}  // namespace

std::vector<PoseProblem> PoseProblems(const sim::Scenario& scenario, TruthFrame& truth, int dof, int trials) {
  std::vector<PoseProblem> problems;
  const Eigen::Isometry3d camera_from_world = truth.truth().world_from_depth[0].inverse();
  for (size_t o = 0; o < scenario.objects.size(); ++o) {
    const auto& object = scenario.objects[o];
    if (object.object_class != sim::ObjectClass::kStationary || !object.is_template) continue;
    PoseProblem p;
    p.object_index = static_cast<int>(o);
    p.points = truth.MeasuredPoints(p.object_index);
    if (p.points.size() < 30) continue;
    p.model = ModelOf(object);
    // ADD and ADD-S over an even subsample of the surface (BOP's model points).
    const std::vector<Eigen::Vector3f> surface = SurfaceSamples(object, 0.01f);
    const size_t stride = std::max<size_t>(1, surface.size() / 300);
    for (size_t i = 0; i < surface.size(); i += stride) p.model_points.push_back(surface[i].cast<double>());
    p.diameter_m = object.mesh->Diameter();
    p.truth = camera_from_world * truth.truth().world_from_object[o];
    Rng rng(SubSeed(scenario.seed, object.name, static_cast<uint64_t>(dof)));
    std::uniform_real_distribution<double> u(-0.7, 0.7);  // inside 70 % of the region
    const auto offset = [&] {
      Eigen::Matrix<double, 6, 1> x;
      for (int i = 0; i < 6; ++i) x[i] = u(rng);
      return x;
    };
    const PinholeCamera& k = scenario.sensors[0].params.depth;
    for (int trial = 0; trial < trials; ++trial)
      p.regions.push_back(RegionAround(p.truth, offset(), dof, truth.truth().world_from_depth[0], k));
    // The object at the scenario's random poses (seen from the sensor's `pose`), one initial
    // state each.
    if (scenario.random_poses > 0)
      for (const PoseView& view : truth.RandomViews(p.object_index))
        p.random.push_back({view.points, view.camera_from_object,
                            RegionAround(view.camera_from_object, offset(), dof, scenario.sensors[0].world_from_depth, k)});
    problems.push_back(std::move(p));
  }
  return problems;
}

namespace {

/// Pose estimation from each template object's measured points (its ground-truth segment of
/// the first frame) from random initial states around the truth: 2 and 3 DOF in the floor
/// plane (world x, y, yaw), 6 DOF in full. Errors are means over all trials; ADD and ADD-S
/// over 300 surface points, with their recalls at a tenth of the object's diameter. With
/// random_poses, each object is also estimated alone at that many random placements from
/// one initial state each (random_success_rate, median errors).
class PoseEvaluator final : public TaskEvaluator {
 public:
  PoseEvaluator(std::unique_ptr<algorithms::PoseEstimator> algorithm, int dof, const sim::Scenario& scenario)
      : algorithm_(std::move(algorithm)), dof_(dof), scenario_(scenario) {}

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    if (frames_++ > 0) return;
    for (const PoseProblem& p : PoseProblems(scenario_, truth, dof_, PoseTrialsFor(dof_))) {
      const Eigen::Isometry3d& gt = p.truth;
      const algorithms::PoseRegion& first = p.regions.front();
      // Ground truth in the plane: position on the floor axes and yaw.
      const Eigen::Vector3d gt_plane = first.plane_axes.transpose() * gt.translation();
      const Eigen::Matrix3d world_rot = truth.truth().world_from_object[p.object_index].linear();
      const double gt_yaw = std::atan2(world_rot(1, 0), world_rot(0, 0));
      for (size_t trial = 0; trial < p.regions.size(); ++trial) {
        const algorithms::PoseRegion& region = p.regions[trial];
        const auto& points = p.points;
        const auto& model = p.model;
        algorithms::PoseEstimate e;
        frame_ms_.push_back(TimeMs([&] { e = algorithm_->Estimate(points, model, region, SubSeed(scenario_.seed, "pose", trial)); }));
        if (!e.success) {
          success_.push_back(0);
          add_recall_.push_back(0);
          adds_recall_.push_back(0);
          continue;
        }
        // ADD, and ADD-S for objects with symmetries (its nearest-point distance forgives them).
        const double add = metrics::Add(p.model_points, e.camera_from_object, gt);
        const double adds = metrics::Adds(p.model_points, e.camera_from_object, gt);
        add_.push_back(add);
        adds_.push_back(adds);
        add_recall_.push_back(add < kAddRecallDiameters * p.diameter_m);
        adds_recall_.push_back(adds < kAddRecallDiameters * p.diameter_m);
        const Eigen::Isometry3d world_from_est = truth.truth().world_from_depth[0] * e.camera_from_object;
        const Eigen::Vector3d est_plane = region.plane_axes.transpose() * e.camera_from_object.translation();
        const double est_yaw = std::atan2(world_from_est.linear()(1, 0), world_from_est.linear()(0, 0));
        const double yaw_error = std::remainder(est_yaw - gt_yaw, 2 * M_PI);
        rel_x_.push_back(metrics::RelativeError(est_plane.x(), gt_plane.x()));
        rel_y_.push_back(metrics::RelativeError(est_plane.y(), gt_plane.y()));
        rel_theta_.push_back(std::abs(yaw_error) / std::abs(gt_yaw));
        abs_x_.push_back(std::abs(est_plane.x() - gt_plane.x()));
        abs_y_.push_back(std::abs(est_plane.y() - gt_plane.y()));
        abs_theta_.push_back(std::abs(yaw_error) * 180 / M_PI);
        const double rot = metrics::RotationErrorDeg(e.camera_from_object.linear(), gt.linear());
        const double trans = metrics::TranslationError(e.camera_from_object.translation(), gt.translation());
        rotation_.push_back(rot);
        translation_.push_back(trans);
        success_.push_back(kPoseSuccess.Hit(rot, trans));
      }
      // The object at random poses: seed 003's targets over placements, not only starts.
      for (size_t k = 0; k < p.random.size(); ++k) {
        const PoseProblem::Trial& t = p.random[k];
        algorithms::PoseEstimate e;
        frame_ms_.push_back(
            TimeMs([&] { e = algorithm_->Estimate(t.points, p.model, t.region, SubSeed(scenario_.seed, "pose_random", k)); }));
        if (!e.success) {
          random_success_.push_back(0);
          continue;
        }
        const double rot = metrics::RotationErrorDeg(e.camera_from_object.linear(), t.truth.linear());
        const double trans = metrics::TranslationError(e.camera_from_object.translation(), t.truth.translation());
        random_rotation_.push_back(rot);
        random_translation_.push_back(trans);
        random_success_.push_back(kPoseSuccess.Hit(rot, trans));
      }
    }
  }

  void Draw(cv::Mat*) const override {}
  bool DrawsOnDepth() const override { return true; }

  void Finish(reports::Result* r) const override {
    r->metrics["rotation_error_deg"] = Mean(rotation_);
    r->metrics["translation_error_m"] = Mean(translation_);
    r->metrics["success_rate"] = Mean(success_);
    r->metrics["add_m"] = Mean(add_);
    r->metrics["adds_m"] = Mean(adds_);
    r->metrics["add_recall"] = Mean(add_recall_);
    r->metrics["adds_recall"] = Mean(adds_recall_);
    if (!random_success_.empty()) {
      r->metrics["random_success_rate"] = Mean(random_success_);
      r->metrics["random_rotation_error_deg"] = Median(random_rotation_);
      r->metrics["random_translation_error_m"] = Median(random_translation_);
    }
    if (dof_ <= 3) {
      r->metrics["relative_error_x"] = Mean(rel_x_);
      r->metrics["relative_error_y"] = Mean(rel_y_);
      r->metrics["abs_error_x"] = Mean(abs_x_);
      r->metrics["abs_error_y"] = Mean(abs_y_);
    }
    if (dof_ == 3) {
      r->metrics["relative_error_theta"] = Mean(rel_theta_);
      r->metrics["abs_error_theta"] = Mean(abs_theta_);
    }
  }

 private:
  std::unique_ptr<algorithms::PoseEstimator> algorithm_;
  int dof_;
  const sim::Scenario& scenario_;
  int frames_ = 0;
  std::vector<double> rel_x_, rel_y_, rel_theta_, abs_x_, abs_y_, abs_theta_, rotation_, translation_, success_;
  std::vector<double> add_, adds_, add_recall_, adds_recall_;
  std::vector<double> random_success_, random_rotation_, random_translation_;
};

std::unique_ptr<TaskEvaluator> MakePose(const EvaluatorInputs& in) {
  return std::make_unique<PoseEvaluator>(in.registry.MakeAs<algorithms::PoseEstimator>(in.variant.name),
                                         static_cast<int>(std::get<double>(in.variant.problem.at("dof"))), in.scenario);
}

}  // namespace

TaskSpec PoseTask() {
  return {"pose", "pose estimation (seed 003): an object's segment, a model and an initial region", false,
          [](const sim::Scenario& s) { return AnyObject(s, IsStationaryTemplate); }, MakePose,
          {kRotation, kTranslation,
           {"success_rate", kHigher, "", true, "within 2 deg and 5 mm over the initial states"},
           kAdd, kAdds, kAddRecall,
           {"adds_recall", kHigher, "", true, "fraction with ADD-S < 0.1 diameter"},
           kRandomSuccess, kRandomRotation, kRandomTranslation,
           {"relative_error_x", kLower, "", true, "|est - gt| / |gt| of x (seed 003)"},
           {"relative_error_y", kLower, "", true, "|est - gt| / |gt| of y"},
           {"relative_error_theta", kLower, "", true, "|est - gt| / |gt| of the yaw (3 DOF)"},
           {"abs_error_x", kLower, "m", true, "|est - gt| of x"},
           {"abs_error_y", kLower, "m", true, "|est - gt| of y"},
           {"abs_error_theta", kLower, "deg", true, "|est - gt| of the yaw (3 DOF)"}},
          80, 2};
}

}  // namespace kinsim::harness
