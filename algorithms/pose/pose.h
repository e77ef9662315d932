#pragma once
/// Task `pose`: the pose of a known object from its measured points and an initial search
/// region (seed 003): Scaling Series after Petrovskaya, in 2, 3 or 6 degrees of freedom.

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "algorithms/registry.h"

namespace kinsim::algorithms {

/// The object as the measurement model sees it, in its own frame: a convex polytope given by
/// half-spaces n . x + d <= 0 (n unit; a point's distance to the surface is the root sum of
/// squares of the violated s_k = n_k . x + d_k outside, and -max_k s_k inside), or surface
/// samples turned into a distance grid.
class PoseModel {
 public:
  /// A convex polytope; throws InputError for fewer than 4 half-spaces or a non-unit normal.
  static PoseModel Polytope(const std::vector<Eigen::Vector4d>& half_spaces);
  /// A box of full extents `size` centred on the origin.
  static PoseModel Box(const Eigen::Vector3d& size);
  /// A flat triangle (vertices in z = 0, counter-clockwise seen from +z) `thickness` thick.
  static PoseModel Triangle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                            double thickness);
  /// Surface samples; distances are looked up in a grid of `cell_m` cells around them,
  /// truncated at `truncation_m`.
  static PoseModel Surface(const std::vector<Eigen::Vector3f>& points, double cell_m = 0.004,
                           double truncation_m = 0.05);
  /// A triangle mesh (any shape): exact point-to-triangle distances, the triangles near each
  /// cell of a `cell_m` grid listed once (at most 8, the nearest to its centre), distances
  /// truncated at `truncation_m`. SumSquaredDistance (Scaling Series' likelihood, millions of
  /// calls) reads the exact distance at the cell's centre instead; Distance and Closest (ICP,
  /// scoring) are exact. Throws InputError for an index out of range or no triangle.
  static PoseModel Mesh(const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector3i>& triangles,
                        double cell_m = 0.005, double truncation_m = 0.03);

  /// Distance (m) of an object-frame point to the surface.
  float Distance(const Eigen::Vector3f& p) const;
  /// The sum over camera-frame points (the rows of `points`) of their squared distance to the
  /// surface with the object at `camera_from_object`: Distance in batch (for meshes, at their
  /// cells' centres; see Mesh), with the half-spaces
  /// moved into the camera frame once instead of every point into the object's. `scratch`
  /// is resized on first use and reused. Each squared distance counts at most cap_m^2 (a
  /// point that far is an outlier: a mixed pixel, another surface).
  double SumSquaredDistance(const Eigen::MatrixX3f& points, const Eigen::Isometry3f& camera_from_object,
                            Eigen::ArrayX3f* scratch, float cap_m = std::numeric_limits<float>::infinity()) const;
  /// The nearest surface point of an object-frame point: exact next to a polytope's face
  /// (the point moved along the distance's gradient) or a mesh's triangle, to a grid cell
  /// for surface models.
  Eigen::Vector3f Closest(const Eigen::Vector3f& p) const;
  /// Distances are known below this (m); at it, a point is farther than the model tracks.
  float Reach() const { return half_spaces_.empty() ? truncation_ : std::numeric_limits<float>::infinity(); }
  bool empty() const { return half_spaces_.empty() && grid_.empty() && cells_.empty(); }
  /// Appends to `rays` (x/z, y/z) the camera-frame projections of the corners of every face
  /// (polytope face, mesh triangle) seen at an incidence below acos(min_cos) from the camera
  /// at the origin: their convex hull is the outline a depth camera measures. Appends none for
  /// surface models, which have no faces.
  void Outline(const Eigen::Isometry3f& camera_from_object, float min_cos, std::vector<Eigen::Vector2f>* rays) const;

 private:
  std::vector<Eigen::Vector4f> half_spaces_;
  // Faces for Outline: outward normal and centre, and the range of their corners.
  struct Face {
    Eigen::Vector3f normal, centre;
    int first, count;
  };
  std::vector<Face> faces_;
  std::vector<Eigen::Vector3f> face_corners_;
  // Distance grid (surface models).
  std::vector<float> grid_;
  // Mesh models: per triangle its plane then its three outward edge planes (in its plane),
  // and its corners; per grid cell an index into candidates_ (-1: farther than the
  // truncation), kCandidates triangles from there (-1 pads).
  struct Facet {
    Eigen::Matrix4f planes;
    Eigen::Vector3f corners[3];
  };
  std::vector<Facet> triangles_;
  std::vector<int32_t> cells_;
  static constexpr int kCandidates = 8;  // a box's corner has 6 triangles, two boxes' 12
  std::vector<std::array<int32_t, kCandidates>> candidates_;
  /// The distance stored for p's cell (surface and mesh models): at the cell's centre.
  float GridDistance(const Eigen::Vector3f& p) const;
  /// A mesh model's squared distance, capped at truncation_^2; `nearest` its triangle or -1.
  float MeshDistance2(const Eigen::Vector3f& p, int* nearest) const;
  Eigen::Vector3f origin_ = Eigen::Vector3f::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  float cell_ = 0, truncation_ = 0;
};

/// The search: which parameters are free and how far from `center` the pose may be.
/// State: translation (x, y, z) in the camera frame and a rotation vector (roll, pitch, yaw
/// axes of the camera frame) applied on the left of center's rotation.
struct PoseRegion {
  enum class Dof { k2 = 2, k3 = 3, k6 = 6 };
  Dof dof = Dof::k6;
  Eigen::Isometry3d center = Eigen::Isometry3d::Identity();  // camera_from_object
  Eigen::Vector3d translation_radius_m{0.1, 0.1, 0.1};     // per axis, > 0 where free
  double rotation_radius_rad = 0.5;                        // > 0 where free
  /// 2 and 3 DOF: translation along the camera frame's x and y of `plane_axes` (columns), and
  /// rotation about its z; default: the camera's own x, y and z.
  Eigen::Matrix3d plane_axes = Eigen::Matrix3d::Identity();
  /// The image's edges as ray slopes: x/z from (0) to (1), y/z from (2) to (3). Outlines are
  /// cut by them (an object leaving the image); default: no edges.
  Eigen::Vector4d view_bounds{-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                              -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
};

struct PoseEstimate {
  bool success = false;
  std::string message;  // why not, when not
  Eigen::Isometry3d camera_from_object = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 1> spread = Eigen::Matrix<double, 6, 1>::Zero();  // posterior std: x y z (m), rotation vector (rad)
  double mean_distance_m = 0;  // of the measured points to the model at the estimate
  int evaluations = 0;         // likelihood evaluations (particles)
};

class PoseEstimator : public Algorithm {
 public:
  static constexpr const char* kTask = "pose";
  /// Estimates camera_from_object from `points` (camera frame, m). Deterministic for a seed.
  virtual PoseEstimate Estimate(const std::vector<Eigen::Vector3f>& points,
                                const PoseModel& model,
                                const PoseRegion& region,
                                uint64_t seed) = 0;
};

struct ScalingSeriesOptions {
  int particles_per_region = 30;
  int max_particles = 600;
  double zoom = 0.6;
  double final_translation_m = 0.0015;
  double final_rotation_rad = 0.003;
  double sigma_m = 0.004;
  double outlier_distance_m = 0.02;
  double prune_fraction = 0.4;
  int max_points = 400;
  double smooth_radius_rad = 0;

  std::vector<ParamField> Fields();  // each option once: name, doc, range
  void Check() const;  // what ties options together (ranges are the fields')
};

/// The points an estimator uses: an even subsample of at most `max_points`, each moved along
/// its ray to the depth of a plane fitted (in disparity, 1/z, which is linear in the ray over
/// a plane) to the points within `radius_rad` of that ray and 5 cm of its depth. The Kinect's
/// depth comes in steps (35 mm at 3.5 m) that leave a face as a staircase whose partial steps
/// pull a fit millimetres off; the fit over a few pixels turns it back into a slope, and
/// unlike a mean it stays unbiased on slopes and at borders. Scratch is kept between calls.
class RaySmoother {
 public:
  void Subsample(const std::vector<Eigen::Vector3f>& points, int max_points, double radius_rad,
                 std::vector<Eigen::Vector3f>* out);

 private:
  std::vector<std::pair<uint64_t, int>> cells_;  // (cell of the ray's direction, point), sorted
};

/// ICP from the region's centre, as a baseline beside Scaling Series (seed 003's table):
/// point-to-surface correspondences, Gauss-Newton over the free parameters only. With
/// silhouette_weight > 0 the outline joins in: each point on the rim of the points' convex
/// hull of rays (negative information a one-sided point-to-surface fit lacks: a face seen
/// edge-on leaves the object free to slide sideways) is drawn to the convex outline of the
/// model's faces seen within max_incidence_deg, cut at PoseRegion::view_bounds.
struct PoseIcpOptions {
  int iterations = 100;
  double max_distance_m = 0.05;
  int max_points = 400;
  double smooth_radius_rad = 0;
  double silhouette_weight = 0;
  double max_incidence_deg = 80;

  std::vector<ParamField> Fields();  // each option once: name, doc, range
  void Check() const;  // what ties options together (ranges are the fields')
};

/// Scaling Series, then ICP from its estimate: the particles' likelihood is wide at the final
/// resolution, so the best particle is noisy; ICP's least-squares minimum next to it is sharp.
struct ScalingSeriesIcpOptions {
  ScalingSeriesOptions series;
  int icp_iterations = 100;
  double icp_max_distance_m = 0.02;
  double silhouette_weight = 0;
  double max_incidence_deg = 80;

  std::vector<ParamField> Fields();  // each option once: name, doc, range
  void Check() const;  // what ties options together (ranges are the fields')
};

void RegisterPose(Registry& registry);

}  // namespace kinsim::algorithms
