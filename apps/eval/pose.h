#pragma once
/// Pose estimation (seed 003) as the harness poses it.

#include <vector>

#include <Eigen/Geometry>

#include "algorithms/pose/pose.h"
#include "apps/truth/truth.h"
#include "sim/scenario.h"

namespace kinsim::harness {

/// Pose estimation as the harness poses it: an object's measured points (its ground-truth
/// segment), its measurement model, the true camera_from_object and one initial search region
/// per trial, centred at a random offset within 70 % of the region from the truth.
struct PoseProblem {
  int object_index = 0;
  std::vector<Eigen::Vector3f> points;
  algorithms::PoseModel model;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  std::vector<algorithms::PoseRegion> regions;
  std::vector<Eigen::Vector3d> model_points;  // object frame, for ADD and ADD-S
  double diameter_m = 0;
  /// The object alone at the scenario's random_poses, one initial state each.
  struct Trial {
    std::vector<Eigen::Vector3f> points;
    Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
    algorithms::PoseRegion region;
  };
  std::vector<Trial> random;
};

/// Random initial states per object: 1000 in the plane (seed 003's table), 200 in 6 DOF.
inline int PoseTrialsFor(int dof) { return dof == 6 ? 200 : 1000; }

/// The problems of a frame: each stationary template object with >= 30 measured points.
/// 2 and 3 DOF search the world floor plane (x, y, yaw); 6 DOF everything.
std::vector<PoseProblem> PoseProblems(const sim::Scenario& scenario, TruthFrame& truth, int dof, int trials);
}  // namespace kinsim::harness
