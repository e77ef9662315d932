#pragma once
/// Task `objects`: the stationary objects standing in front of the background, as segments.

#include <vector>

#include <Eigen/Core>

#include "algorithms/frame.h"
#include "algorithms/planes/planes.h"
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
  double cluster_tolerance_m = 0.03;
  // Far away, one surface's points lie on depth levels farther apart than the radius (the
  // Kinect's depth step grows as z^2: 35 mm at 3.5 m), and a thin object (a lamp's pole)
  // falls apart. Depth gaps are shrunk where depth_steps steps exceed the radius, so that
  // they count as one radius: z' = 2 z* - z*^2 / z past z* (0 turns this off).
  double depth_steps = 1.5;
  double depth_step_at_1m_m = kKinectDepthStepAt1m;
  int min_cluster_voxels = 60;
  int max_cluster_voxels = 200000;
  double max_range_m = 6.0;
  double hug_distance_m = 0.06;
  double max_hug_fraction = 0.8;

  std::vector<ParamField> Fields();  // each option once: name, doc, range
  void Check() const;  // what ties options together (ranges are the fields')
};

/// Background planes removed, then PCL region growing on what remains: neighbouring voxels
/// join a region while their normals turn by less than smoothness_deg, and grow it further
/// while their curvature stays low. Splits objects that touch where their surfaces fold
/// (a lamp standing against a wall), which a distance threshold cannot.
struct RegionGrowingOptions {
  EuclideanOptions base;             // background removal, cluster sizes, range, plane hugging
  int normal_neighbours = 20;
  int neighbours = 15;
  double smoothness_deg = 45.0;
  double curvature_threshold = 0.08;

  std::vector<ParamField> Fields();  // each option once: name, doc, range
  void Check() const;  // what ties options together (ranges are the fields')
};

void RegisterObjects(Registry& registry);

}  // namespace kinsim::algorithms
