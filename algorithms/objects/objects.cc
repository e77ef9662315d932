// Stationary objects: the voxels off the background planes, clustered (seed 000, Sec. III).
#include "algorithms/objects/objects.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/features/normal_3d.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/region_growing.h>

#include "algorithms/pcl_cloud.h"

namespace kinsim::algorithms {

std::vector<ParamField> EuclideanOptions::Fields() {
  std::vector<ParamField> f = {
      {"cluster_tolerance_m", &cluster_tolerance_m, "neighbour radius (m)", Above(0)},
      {"depth_steps", &depth_steps, "depth gaps of this many depth steps count as one radius where they exceed it (0 off)", AtLeast(0)},
      {"depth_step_at_1m_m", &depth_step_at_1m_m, "the sensor's depth step at 1 m (m; it grows as z^2)", Above(0)},
      {"min_cluster_voxels", &min_cluster_voxels, "smaller clusters are noise", AtLeast(1)},
      {"max_cluster_voxels", &max_cluster_voxels, "larger clusters are not objects (>= min_cluster_voxels)", AtLeast(1)},
      {"max_range_m", &max_range_m, "points beyond are ignored (m)", Above(0)},
      {"hug_distance_m", &hug_distance_m, "distance to a background plane counted as hugging it (m)", Above(0)},
      {"max_hug_fraction", &max_hug_fraction, "clusters hugging a plane with more of their voxels are dropped", InOpenClosed(0, 1)},
      {"plane_distance_threshold_m", &planes.distance_threshold_m, "background plane inlier distance (m)", Above(0)},
      {"plane_min_area_m2", &planes.min_area_m2, "smaller planes are kept as objects (m^2)", AtLeast(0)},
      {"plane_max_iterations", &planes.max_iterations, "sample-consensus iterations per plane", AtLeast(1)},
      {"voxel_size_m", &planes.voxel_size_m, "voxel grid edge (m)", Above(0)}};
  return f;
}

void EuclideanOptions::Check() const {
  KINSIM_THROW_UNLESS(max_cluster_voxels >= min_cluster_voxels, "max_cluster_voxels = ", max_cluster_voxels,
                      " must be >= min_cluster_voxels = ", min_cluster_voxels);
  planes.Check();
}

std::vector<ParamField> RegionGrowingOptions::Fields() {
  std::vector<ParamField> f;
  for (ParamField& field : base.Fields())
    if (std::string(field.name) != "cluster_tolerance_m") f.push_back(field);  // regions need no radius
  f.push_back({"normal_neighbours", &normal_neighbours, "voxels per normal estimate", AtLeast(3)});
  f.push_back({"neighbours", &neighbours, "neighbours a region grows through", AtLeast(3)});
  f.push_back({"smoothness_deg", &smoothness_deg, "largest normal turn between neighbours (deg)", InOpenClosed(0, 90)});
  f.push_back({"curvature_threshold", &curvature_threshold, "voxels below this curvature grow the region further", Above(0)});
  return f;
}

void RegionGrowingOptions::Check() const { base.Check(); }

namespace {

using internal::PixelsOfVoxelSets;

/// The objects of voxel clusters: clusters that hug a background plane (slivers along its
/// border or its noisy far end) dropped, the rest as pixel segments with their centroids,
/// largest first.
ObjectsResult ObjectsOfClusters(const RgbdFrame& frame, const internal::PlaneExtraction& ex,
                                const std::vector<pcl::PointIndices>& clusters, const EuclideanOptions& options) {
  const int n = static_cast<int>(ex.voxels.centroids.size());
  std::vector<int> cluster_of_voxel(n, -1);
  int kept = 0;
  for (const auto& cluster : clusters) {
    size_t hugging = 0;
    for (int i : cluster.indices) {
      const Eigen::Vector3d p = ex.voxels.centroids[i].cast<double>();
      bool near = false;
      for (const auto& plane : ex.result.planes)
        near = near || std::abs(plane.coefficients.head<3>().dot(p) + plane.coefficients[3]) < options.hug_distance_m;
      hugging += near;
    }
    if (hugging > options.max_hug_fraction * cluster.indices.size()) continue;
    for (int i : cluster.indices) cluster_of_voxel[i] = kept;
    ++kept;
  }
  ObjectsResult result;
  for (auto& px : PixelsOfVoxelSets(ex, cluster_of_voxel, kept)) {
    ObjectSegment seg;
    for (int idx : px) {
      const int u = idx % frame.depth_m.width(), v = idx / frame.depth_m.width();
      seg.centroid_m += frame.depth_camera.Unproject(u, v, frame.depth_m.data()[idx]).cast<double>();
    }
    seg.centroid_m /= std::max<size_t>(1, px.size());
    seg.pixels = std::move(px);
    result.objects.push_back(std::move(seg));
  }
  std::stable_sort(result.objects.begin(), result.objects.end(),
                   [](const ObjectSegment& a, const ObjectSegment& b) { return a.pixels.size() > b.pixels.size(); });
  return result;
}

/// The voxels off every background plane and within range, or none when fewer than a cluster.
std::shared_ptr<pcl::Indices> OffPlaneVoxels(const internal::PlaneExtraction& ex, const EuclideanOptions& options) {
  auto rest = std::make_shared<pcl::Indices>();
  for (int i = 0; i < static_cast<int>(ex.voxels.centroids.size()); ++i)
    if (ex.plane_of_voxel[i] < 0 && ex.voxels.centroids[i].norm() <= options.max_range_m) rest->push_back(i);
  if (static_cast<int>(rest->size()) < options.min_cluster_voxels) rest->clear();
  return rest;
}

class EuclideanObjects final : public ObjectSegmenter {
 public:
  explicit EuclideanObjects(const EuclideanOptions& options) : options_(options) {}
  ObjectsResult Segment(const RgbdFrame& frame) override {
    const internal::PlaneExtraction ex = internal::ExtractPlanes(frame, options_.planes);
    const auto rest = OffPlaneVoxels(ex, options_);
    if (rest->empty()) return {};
    const auto cloud = internal::ToPcl(ex.voxels.centroids);
    if (options_.depth_steps > 0) {
      const float far = static_cast<float>(
          std::sqrt(options_.cluster_tolerance_m / (options_.depth_steps * options_.depth_step_at_1m_m)));
      for (auto& p : cloud->points)
        if (p.z > far) p.z = 2 * far - far * far / p.z;
    }
    auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
    tree->setInputCloud(cloud, rest);
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(options_.cluster_tolerance_m);
    ec.setMinClusterSize(options_.min_cluster_voxels);
    ec.setMaxClusterSize(options_.max_cluster_voxels);
    ec.setSearchMethod(tree);
    ec.setInputCloud(cloud);
    ec.setIndices(rest);
    std::vector<pcl::PointIndices> clusters;
    ec.extract(clusters);
    return ObjectsOfClusters(frame, ex, clusters, options_);
  }

 private:
  EuclideanOptions options_;
};

class RegionGrowingObjects final : public ObjectSegmenter {
 public:
  explicit RegionGrowingObjects(const RegionGrowingOptions& options) : options_(options) {}
  ObjectsResult Segment(const RgbdFrame& frame) override {
    const EuclideanOptions& base = options_.base;
    const internal::PlaneExtraction ex = internal::ExtractPlanes(frame, base.planes);
    const auto rest = OffPlaneVoxels(ex, base);
    if (rest->empty()) return {};
    const auto cloud = internal::ToPcl(ex.voxels.centroids);
    auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
    tree->setInputCloud(cloud, rest);
    // Normals (least-squares plane of the neighbours), turned toward the camera at the origin.
    auto normals = std::make_shared<pcl::PointCloud<pcl::Normal>>();
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setInputCloud(cloud);
    ne.setIndices(rest);
    ne.setSearchMethod(tree);
    ne.setKSearch(options_.normal_neighbours);
    ne.setViewPoint(0, 0, 0);
    ne.compute(*normals);  // indexed like `rest`, NaN where a voxel had too few neighbours
    // Region growing on the off-plane voxels alone, as a cloud of their own.
    auto sub = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    auto sub_normals = std::make_shared<pcl::PointCloud<pcl::Normal>>();
    std::vector<int> voxel_of;
    for (size_t k = 0; k < rest->size(); ++k) {
      if (!std::isfinite((*normals)[k].normal_x) || !std::isfinite((*normals)[k].curvature)) continue;
      sub->push_back((*cloud)[(*rest)[k]]);
      sub_normals->push_back((*normals)[k]);
      voxel_of.push_back((*rest)[k]);
    }
    if (static_cast<int>(sub->size()) < base.min_cluster_voxels) return {};
    auto sub_tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
    pcl::RegionGrowing<pcl::PointXYZ, pcl::Normal> rg;
    rg.setMinClusterSize(base.min_cluster_voxels);
    rg.setMaxClusterSize(base.max_cluster_voxels);
    rg.setSearchMethod(sub_tree);
    rg.setNumberOfNeighbours(options_.neighbours);
    rg.setInputCloud(sub);
    rg.setInputNormals(sub_normals);
    rg.setSmoothnessThreshold(static_cast<float>(options_.smoothness_deg * M_PI / 180.0));
    rg.setCurvatureThreshold(static_cast<float>(options_.curvature_threshold));
    std::vector<pcl::PointIndices> regions;
    rg.extract(regions);
    for (auto& region : regions)
      for (auto& i : region.indices) i = voxel_of[i];  // back to the voxel grid's indices
    return ObjectsOfClusters(frame, ex, regions, base);
  }

 private:
  RegionGrowingOptions options_;
};

}  // namespace

void RegisterObjects(Registry& registry) {
  AddVariant<ObjectSegmenter, EuclideanObjects>(
      registry, "objects.euclidean", "planes removed, Euclidean clusters at 3 cm on a 1 cm voxel grid (seed 000)",
      EuclideanOptions{});
  AddVariant<ObjectSegmenter, RegionGrowingObjects>(
      registry, "objects.region_growing",
      "planes removed, PCL region growing by normal smoothness and curvature on a 1 cm voxel grid", RegionGrowingOptions{});
}

}  // namespace kinsim::algorithms
