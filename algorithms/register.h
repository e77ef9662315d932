#pragma once
/// Task `register`: which template a cluster of points is, and its 6-DOF pose (seed 000,
/// Sec. IV): normals, PFH/FPFH features, initial alignment, ICP refinement.

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "algorithms/frame.h"
#include "algorithms/registry.h"
#include "algorithms/templates.h"

namespace kinsim::algorithms {

struct RegistrationResult {
  bool success = false;          // false: no template could be aligned
  std::string message;           // why not, when not
  int template_index = -1;       // into the database
  Eigen::Isometry3d camera_from_object = Eigen::Isometry3d::Identity();
  double fitness = 0;            // fraction of cluster points within the inlier distance of the template
  double inlier_rmse_m = 0;      // RMS distance of those points
};

class Registrar : public Algorithm {
 public:
  static constexpr const char* kTask = "register";
  /// The database every later cluster is matched against (features are computed here).
  virtual void SetTemplates(const TemplateDatabase& database) = 0;
  /// Registers a cluster (depth camera frame, m) against every template; picks the best.
  /// `down` is the frame's gravity direction (RgbdFrame::down); templates stand with their
  /// z axis up. Variants that search all rotations ignore it.
  virtual RegistrationResult Register(const std::vector<Eigen::Vector3f>& cluster, const Eigen::Vector3f& down) = 0;
};

struct RegisterOptions {
  double voxel_size_m = 0.02;            // grid of features and initial alignment (m), > 0; ICP on half of it
  double normal_radius_m = 0.04;         // neighbours of the least-squares normal (m), > 0
  double feature_radius_m = 0.08;        // PFH/FPFH support (m), > normal_radius_m
  int ia_iterations = 400;               // initial-alignment iterations, >= 1
  int ia_max_points = 300;               // source points scored per initial-alignment iteration, >= 10
  int icp_max_points = 1000;             // source points of ICP (a third for hypotheses), >= 30
  int turns = 4;                         // hypotheses per template: alignment turned about its z, >= 1
  int coarse_icp_iterations = 15;        // ICP iterations per hypothesis, >= 1
  double ia_max_distance_m = 0.05;       // initial-alignment correspondence distance (m), > 0
  double icp_max_distance_m = 0.05;      // ICP correspondence distance (m), > 0
  int icp_iterations = 80;               // ICP iterations, >= 1
  double inlier_distance_m = 0.01;       // fitness / inlier RMSE distance (m), > 0
  int seed = 1;                          // seeds the sample-consensus draws
  int feature = 0;                       // 0 FPFH, 1 PFH (set by the variant)
  int alignment = 0;                     // 0 SAC-IA, 1 SampleConsensusPrerejective (set by the variant)
  int icp = 0;                           // 0 point-to-point, 1 point-to-plane (set by the variant)

  std::vector<ParamField> Fields();
  void Check() const;
};

/// Registration of objects standing upright (seed 000's chair and lamp on the floor): the
/// template's z along -down, then yaw and translation only (4 DOF), from `yaw_starts` yaws
/// with the centroids and the lowest (or, for views cut off below, highest) points aligned, each refined by a short 4-DOF ICP; the
/// `refined` best by fitness over templates and starts get the full ICP, and the best of
/// those wins.
struct UprightOptions {
  double voxel_size_m = 0.01;        // grid of ICP and scoring (m), > 0
  int yaw_starts = 12;               // initial yaws per template, >= 1
  int max_points = 900;              // source points of the final ICP (a third for the starts), >= 30
  int coarse_iterations = 12;        // ICP iterations of each start, >= 1
  int refined = 5;                   // best starts given the full ICP, >= 1
  int iterations = 40;               // ICP iterations of the best, >= 1
  double coarse_distance_m = 0.15;   // correspondence distance of the starts (m), > 0
  double max_distance_m = 0.05;      // correspondence distance of the final ICP (m), > 0
  double inlier_distance_m = 0.01;   // fitness / inlier RMSE distance (m), > 0
  double inlier_depth_steps = 1;     // ... or this many depth steps at the point's range, where more (0 off), >= 0
  double depth_step_at_1m_m = kKinectDepthStepAt1m;  // the sensor's depth step at 1 m; it grows as z^2, > 0
  // Objects knocked over or stood on end (seed 000 Fig. 6: a box standing on its end against
  // a template lying flat): besides upright, the template resting on each side whose support
  // holds its centroid, tried when upright fits less than rest_fitness.
  int rest_poses = 1;                // upright and up to rest_poses - 1 sides, [1, 6]
  double rest_fitness = 0.8;         // [0, 1]

  std::vector<ParamField> Fields();
  void Check() const;
};

void RegisterRegistration(Registry& registry);

}  // namespace kinsim::algorithms
