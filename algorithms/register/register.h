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
  double voxel_size_m = 0.02;
  double normal_radius_m = 0.04;
  double feature_radius_m = 0.08;
  int ia_iterations = 400;
  int ia_max_points = 300;
  int icp_max_points = 1000;
  int turns = 4;
  int coarse_icp_iterations = 15;
  double ia_max_distance_m = 0.05;
  double icp_max_distance_m = 0.05;
  int icp_iterations = 80;
  double inlier_distance_m = 0.01;
  int seed = 1;
  int feature = 0;
  int alignment = 0;
  int icp = 0;

  std::vector<ParamField> Fields();  // each option once: name, doc, range
  void Check() const;  // what ties options together (ranges are the fields')
};

/// Registration of objects standing upright (seed 000's chair and lamp on the floor): the
/// template's z along -down, then yaw and translation only (4 DOF), from `yaw_starts` yaws
/// with the centroids and the lowest (or, for views cut off below, highest) points aligned, each refined by a short 4-DOF ICP; the
/// `refined` best by fitness over templates and starts get the full ICP, and the best of
/// those wins.
struct UprightOptions {
  double voxel_size_m = 0.01;
  int yaw_starts = 12;
  int max_points = 900;
  int coarse_iterations = 12;
  int refined = 5;
  int iterations = 40;
  double coarse_distance_m = 0.15;
  double max_distance_m = 0.05;
  double inlier_distance_m = 0.01;
  double inlier_depth_steps = 1;
  double depth_step_at_1m_m = kKinectDepthStepAt1m;
  // Objects knocked over or stood on end (seed 000 Fig. 6: a box standing on its end against
  // a template lying flat): besides upright, the template resting on each side whose support
  // holds its centroid, tried when upright fits less than rest_fitness.
  int rest_poses = 1;
  double rest_fitness = 0.8;

  std::vector<ParamField> Fields();  // each option once: name, doc, range
  void Check() const;  // what ties options together (ranges are the fields')
};

void RegisterRegistration(Registry& registry);

/// Least-squares normals of a point set over `radius` (PCL's NormalEstimation), each turned to
/// the side `towards[i]` points to (a view direction; where a point has too few neighbours for
/// a plane, that direction itself): a captured template's normals.
std::vector<Eigen::Vector3f> SurfaceNormals(const std::vector<Eigen::Vector3f>& points,
                                            const std::vector<Eigen::Vector3f>& towards, double radius);

}  // namespace kinsim::algorithms
