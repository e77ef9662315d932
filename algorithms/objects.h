#pragma once
/// Task `objects`: the stationary objects standing in front of the background, as segments.

#include <vector>

#include <Eigen/Core>

#include "algorithms/frame.h"
#include "algorithms/planes.h"
#include "algorithms/registry.h"

namespace kinsim::algorithms {

struct ObjectSegment {
  std::vector<int> pixels;                               // depth pixels, v * width + u, ascending
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();  // mean of its points, depth camera frame
};

struct ObjectsResult {
  std::vector<ObjectSegment> objects;  // largest first
};

class ObjectSegmenter : public Algorithm {
 public:
  static constexpr const char* kTask = "objects";
  virtual ObjectsResult Segment(const RgbdFrame& frame) = 0;
};

/// Background planes removed, then Euclidean clustering of what remains (seed 000, Sec. III).
struct EuclideanOptions {
  PlanesOptions planes;                // background removal
  double cluster_tolerance_m = 0.03;   // neighbour radius (m), > 0
  // Far away, one surface's points lie on depth levels farther apart than the radius (the
  // Kinect's depth step grows as z^2: 35 mm at 3.5 m), and a thin object (a lamp's pole)
  // falls apart. Depth gaps are shrunk where depth_steps steps exceed the radius, so that
  // they count as one radius: z' = 2 z* - z*^2 / z past z* (0 turns this off).
  double depth_steps = 1.5;            // >= 0
  double depth_step_at_1m_m = kKinectDepthStepAt1m;  // step(z) = this * z^2, > 0
  int min_cluster_voxels = 60;         // smaller clusters are noise, >= 1
  int max_cluster_voxels = 200000;     // larger ones are not objects, >= min_cluster_voxels
  double max_range_m = 6.0;            // points beyond are ignored (m), > 0
  double hug_distance_m = 0.06;        // a cluster with most voxels this close to a background plane ...
  double max_hug_fraction = 0.8;       // ... (more than this fraction) is a sliver of that plane, not an object, (0, 1]

  std::vector<ParamField> Fields();
  void Check() const;
};

/// Background planes removed, then PCL region growing on what remains: neighbouring voxels
/// join a region while their normals turn by less than smoothness_deg, and grow it further
/// while their curvature stays low. Splits objects that touch where their surfaces fold
/// (a lamp standing against a wall), which a distance threshold cannot.
struct RegionGrowingOptions {
  EuclideanOptions base;             // background removal, cluster sizes, range, plane hugging
  int normal_neighbours = 20;        // voxels per normal estimate, >= 3
  int neighbours = 15;               // neighbours a region grows through, >= 3
  double smoothness_deg = 45.0;      // largest normal turn between neighbours (deg), (0, 90]
  double curvature_threshold = 0.08; // voxels below this curvature grow the region further, > 0

  std::vector<ParamField> Fields();
  void Check() const;
};

void RegisterObjects(Registry& registry);

}  // namespace kinsim::algorithms
