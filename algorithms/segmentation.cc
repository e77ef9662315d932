// Background planes and Euclidean object clusters on PCL (seed 000, Sec. III).
#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>
#include <pcl/ModelCoefficients.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/features/normal_3d.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/region_growing.h>
#include <pcl/segmentation/sac_segmentation.h>

#include "algorithms/objects.h"
#include "algorithms/planes.h"

namespace kinsim::algorithms {

std::vector<ParamField> PlanesOptions::Fields() {
  return {{"voxel_size_m", &voxel_size_m, "voxel grid edge (m), > 0"},
          {"distance_threshold_m", &distance_threshold_m, "inlier distance to the plane (m), > 0"},
          {"max_iterations", &max_iterations, "sample-consensus iterations per plane, >= 1"},
          {"min_area_m2", &min_area_m2, "planes with less surface in one connected piece are not background (m^2), >= 0"},
          {"max_planes", &max_planes, "planes returned at most, >= 1"},
          {"min_inliers", &min_inliers, "stop below this many inlier voxels, >= 3"},
          {"max_sample_points", &max_sample_points, "sample consensus runs on at most this many voxels, >= 100"}};
}

void PlanesOptions::Check() const {
  KINSIM_THROW_UNLESS(voxel_size_m > 0, "planes: voxel_size_m = ", voxel_size_m, " must be > 0");
  KINSIM_THROW_UNLESS(distance_threshold_m > 0, "planes: distance_threshold_m = ", distance_threshold_m, " must be > 0");
  KINSIM_THROW_UNLESS(max_iterations >= 1, "planes: max_iterations = ", max_iterations, " must be >= 1");
  KINSIM_THROW_UNLESS(min_area_m2 >= 0, "planes: min_area_m2 = ", min_area_m2, " must be >= 0");
  KINSIM_THROW_UNLESS(max_planes >= 1, "planes: max_planes = ", max_planes, " must be >= 1");
  KINSIM_THROW_UNLESS(max_sample_points >= 100, "planes: max_sample_points = ", max_sample_points, " must be >= 100");
  KINSIM_THROW_UNLESS(min_inliers >= 3, "planes: min_inliers = ", min_inliers, " must be >= 3");
}

std::vector<ParamField> EuclideanOptions::Fields() {
  std::vector<ParamField> f = {
      {"cluster_tolerance_m", &cluster_tolerance_m, "neighbour radius (m), > 0"},
      {"depth_steps", &depth_steps, "depth gaps of this many depth steps count as one radius where they exceed it (0 off), >= 0"},
      {"depth_step_at_1m_m", &depth_step_at_1m_m, "the sensor's depth step at 1 m (m; it grows as z^2), > 0"},
      {"min_cluster_voxels", &min_cluster_voxels, "smaller clusters are noise, >= 1"},
      {"max_cluster_voxels", &max_cluster_voxels, "larger clusters are not objects"},
      {"max_range_m", &max_range_m, "points beyond are ignored (m), > 0"},
      {"hug_distance_m", &hug_distance_m, "distance to a background plane counted as hugging it (m), > 0"},
      {"max_hug_fraction", &max_hug_fraction, "clusters hugging a plane with more of their voxels are dropped, (0, 1]"},
      {"plane_distance_threshold_m", &planes.distance_threshold_m, "background plane inlier distance (m), > 0"},
      {"plane_min_area_m2", &planes.min_area_m2, "smaller planes are kept as objects (m^2), >= 0"},
      {"plane_max_iterations", &planes.max_iterations, "sample-consensus iterations per plane, >= 1"},
      {"voxel_size_m", &planes.voxel_size_m, "voxel grid edge (m), > 0"}};
  return f;
}

void EuclideanOptions::Check() const {
  // The background planes' options under this variant's own names, then the rest of theirs.
  KINSIM_THROW_UNLESS(planes.distance_threshold_m > 0, "objects: plane_distance_threshold_m = ",
                      planes.distance_threshold_m, " must be > 0");
  KINSIM_THROW_UNLESS(planes.min_area_m2 >= 0, "objects: plane_min_area_m2 = ", planes.min_area_m2, " must be >= 0");
  KINSIM_THROW_UNLESS(planes.max_iterations >= 1, "objects: plane_max_iterations = ", planes.max_iterations,
                      " must be >= 1");
  planes.Check();
  KINSIM_THROW_UNLESS(cluster_tolerance_m > 0, "objects: cluster_tolerance_m = ", cluster_tolerance_m, " must be > 0");
  KINSIM_THROW_UNLESS(depth_steps >= 0, "objects: depth_steps = ", depth_steps, " must be >= 0");
  KINSIM_THROW_UNLESS(depth_step_at_1m_m > 0, "objects: depth_step_at_1m_m = ", depth_step_at_1m_m, " must be > 0");
  KINSIM_THROW_UNLESS(min_cluster_voxels >= 1, "objects: min_cluster_voxels = ", min_cluster_voxels, " must be >= 1");
  KINSIM_THROW_UNLESS(max_cluster_voxels >= min_cluster_voxels, "objects: max_cluster_voxels = ", max_cluster_voxels,
                      " must be >= min_cluster_voxels");
  KINSIM_THROW_UNLESS(max_range_m > 0, "objects: max_range_m = ", max_range_m, " must be > 0");
  KINSIM_THROW_UNLESS(hug_distance_m > 0, "objects: hug_distance_m = ", hug_distance_m, " must be > 0");
  KINSIM_THROW_UNLESS(max_hug_fraction > 0 && max_hug_fraction <= 1, "objects: max_hug_fraction = ", max_hug_fraction,
                      " must be in (0, 1]");
}

std::vector<ParamField> RegionGrowingOptions::Fields() {
  std::vector<ParamField> f;
  for (ParamField& field : base.Fields())
    if (std::string(field.name) != "cluster_tolerance_m") f.push_back(field);  // regions need no radius
  f.push_back({"normal_neighbours", &normal_neighbours, "voxels per normal estimate, >= 3"});
  f.push_back({"neighbours", &neighbours, "neighbours a region grows through, >= 3"});
  f.push_back({"smoothness_deg", &smoothness_deg, "largest normal turn between neighbours (deg), (0, 90]"});
  f.push_back({"curvature_threshold", &curvature_threshold, "voxels below this curvature grow the region further, > 0"});
  return f;
}

void RegionGrowingOptions::Check() const {
  base.Check();
  KINSIM_THROW_UNLESS(normal_neighbours >= 3, "objects: normal_neighbours = ", normal_neighbours, " must be >= 3");
  KINSIM_THROW_UNLESS(neighbours >= 3, "objects: neighbours = ", neighbours, " must be >= 3");
  KINSIM_THROW_UNLESS(smoothness_deg > 0 && smoothness_deg <= 90, "objects: smoothness_deg = ", smoothness_deg,
                      " must be in (0, 90]");
  KINSIM_THROW_UNLESS(curvature_threshold > 0, "objects: curvature_threshold = ", curvature_threshold, " must be > 0");
}

namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const std::vector<Eigen::Vector3f>& points) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) (*cloud)[i].getVector3fMap() = points[i];
  return cloud;
}

/// Surface area of the pixels lying on the plane with normal n: a pixel at depth z covers
/// z^2 / (fx fy |n . ray|) of it, ray = ((u - cx)/fx, (v - cy)/fy, 1).
double PixelArea(const std::vector<int>& pixels,
                 const Image<float>& depth,
                 const PinholeCamera& cam,
                 const Eigen::Vector3d& n) {
  double area = 0;
  for (int idx : pixels) {
    const int u = idx % depth.width(), v = idx / depth.width();
    const double z = depth.data()[idx];
    const Eigen::Vector3d ray((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
    // Grazing pixels are capped at 20x their frontal footprint.
    const double cosine = std::max(0.05 * ray.norm(), std::abs(n.dot(ray)));
    area += z * z / (cam.fx * cam.fy * cosine);
  }
  return area;
}

/// The area of the largest connected piece of a plane's pixels: pieces touching in the image,
/// across gaps of up to two pixels (dropouts). Coplanar patches apart from each other (a box's
/// top and a band across another box's side at the same height) are not one large plane.
double LargestPieceArea(const std::vector<int>& pixels,
                        const Image<float>& depth,
                        const PinholeCamera& cam,
                        const Eigen::Vector3d& n) {
  if (pixels.empty()) return 0;
  cv::Mat mask(depth.height(), depth.width(), CV_8U, cv::Scalar(0));
  for (int idx : pixels) mask.data[idx] = 255;
  cv::Mat bridged, labels;
  cv::dilate(mask, bridged, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
  const int count = cv::connectedComponents(bridged, labels, 8, CV_32S);
  std::vector<std::vector<int>> pieces(count);
  for (int idx : pixels) pieces[labels.ptr<int>()[idx]].push_back(idx);
  double largest = 0;
  for (const auto& piece : pieces) largest = std::max(largest, PixelArea(piece, depth, cam, n));
  return largest;
}

constexpr double kMinPlaneCosine = 0.17;  // cos 80 deg: the mean over a plane's inliers
// Points seen 10 cm behind a plane, per plane pixel, in the box of its pixels: 0-0.1 behind a
// wall or the floor (1-1.5 behind a slab of a far wall that its quantized depth splits off),
// 3-5 behind the back of a chair or a box's top.
constexpr double kMaxSeenBehind = 2.0;

/// The points in the box of a plane's pixels seen more than 10 cm behind it, per pixel of the
/// plane: none for a wall or the floor, whose far side the sensor cannot see.
double SeenBehind(const PixelCloud& cloud, int width, const std::vector<int>& pixels, const Eigen::Vector4d& c) {
  if (pixels.empty()) return 0;
  int u0 = width, u1 = -1, v0 = pixels.front() / width, v1 = pixels.back() / width;
  for (int i : pixels) u0 = std::min(u0, i % width), u1 = std::max(u1, i % width);
  const Eigen::Vector3f n = c.head<3>().cast<float>();
  const float d = static_cast<float>(c[3]);
  // The cloud is in pixel order: only the points of the box's rows are visited.
  const auto first = std::lower_bound(cloud.pixels.begin(), cloud.pixels.end(), v0 * width);
  const auto last = std::lower_bound(first, cloud.pixels.end(), (v1 + 1) * width);
  size_t behind = 0;
  for (auto it = first; it != last; ++it) {
    const int u = *it % width;
    if (u >= u0 && u <= u1) behind += n.dot(cloud.points[it - cloud.pixels.begin()]) + d < -0.1f;
  }
  return static_cast<double>(behind) / pixels.size();
}

std::vector<std::vector<int>> PixelsOfVoxelSets(const internal::PlaneExtraction& ex, const std::vector<int>& set_of_voxel,
                                                int sets) {
  std::vector<std::vector<int>> out(sets);
  for (size_t i = 0; i < ex.cloud.pixels.size(); ++i) {
    const int s = set_of_voxel[ex.voxels.voxel_of_point[i]];
    if (s >= 0) out[s].push_back(ex.cloud.pixels[i]);
  }
  return out;  // ascending: the cloud is in pixel order
}

}  // namespace

namespace internal {

PlaneExtraction ExtractPlanes(const RgbdFrame& frame, const PlanesOptions& options) {
  PlaneExtraction ex;
  ex.cloud = CloudFromDepth(frame.depth_m, frame.depth_camera);
  ex.voxels = VoxelGridFilter(ex.cloud, static_cast<float>(options.voxel_size_m));
  const int n = static_cast<int>(ex.voxels.centroids.size());
  ex.plane_of_voxel.assign(n, -1);
  if (n < options.min_inliers) return ex;

  const auto cloud = ToPcl(ex.voxels.centroids);
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(false);  // refit below on all inliers
  seg.setNumberOfThreads(1);          // deterministic
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(options.method);
  seg.setDistanceThreshold(options.distance_threshold_m);
  seg.setMaxIterations(options.max_iterations);
  seg.setInputCloud(cloud);

  auto remaining = std::make_shared<pcl::Indices>(n);
  for (int i = 0; i < n; ++i) (*remaining)[i] = i;
  std::vector<Eigen::Vector4d> coefficients;
  // Rejected (small) planes leave the search but stay off the background.
  for (int attempt = 0; attempt < 3 * options.max_planes && static_cast<int>(coefficients.size()) < options.max_planes;
       ++attempt) {
    if (static_cast<int>(remaining->size()) < options.min_inliers) break;
    // Sample consensus on an even subsample of what remains; inliers and a least-squares
    // refit on all of it.
    auto sample = std::make_shared<pcl::Indices>();
    const size_t stride = (remaining->size() + options.max_sample_points - 1) / options.max_sample_points;
    for (size_t i = 0; i < remaining->size(); i += std::max<size_t>(1, stride)) sample->push_back((*remaining)[i]);
    seg.setIndices(sample);
    pcl::PointIndices sample_inliers;
    pcl::ModelCoefficients model;
    seg.segment(sample_inliers, model);
    if (model.values.size() != 4 || sample_inliers.indices.size() < 3) break;
    Eigen::Vector4d c(model.values[0], model.values[1], model.values[2], model.values[3]);
    pcl::PointIndices inliers;
    for (int refit = 0; refit < 2; ++refit) {
      c /= c.head<3>().norm();
      inliers.indices.clear();
      const Eigen::Vector3f n = c.head<3>().cast<float>();
      const float d = static_cast<float>(c[3]), t = static_cast<float>(options.distance_threshold_m);
      for (int i : *remaining)
        if (std::abs(n.dot(ex.voxels.centroids[i]) + d) <= t) inliers.indices.push_back(i);
      if (inliers.indices.size() < 3) break;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int i : inliers.indices) mean += ex.voxels.centroids[i].cast<double>();
      mean /= inliers.indices.size();
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (int i : inliers.indices) {
        const Eigen::Vector3d q = ex.voxels.centroids[i].cast<double>() - mean;
        cov += q * q.transpose();
      }
      const Eigen::Vector3d normal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
      c << normal, -normal.dot(mean);
    }
    if (static_cast<int>(inliers.indices.size()) < options.min_inliers) break;
    c /= c.head<3>().norm();
    if (c[3] < 0) c = -c;
    // Surface area from the pixels of the inlier voxels.
    std::vector<int> mark(n, -1);
    for (int i : inliers.indices) mark[i] = 0;
    std::vector<int> pixels = PixelsOfVoxelSets(ex, mark, 1)[0];
    const double area = PixelArea(pixels, frame.depth_m, frame.depth_camera, c.head<3>());
    // The camera sees a surface within 80 degrees of its normal (KINECT.md): points that only
    // line up with a plane through the camera (a lamp's pole above a strip of floor) are not one.
    double cosine = 0;
    for (int i : inliers.indices) cosine += c[3] / std::max(1e-6f, ex.voxels.centroids[i].norm());
    cosine /= inliers.indices.size();
    // Nor is a surface with much seen behind it (a chair's back and legs) a wall or the floor.
    if (cosine >= kMinPlaneCosine && area >= options.min_area_m2 &&
        SeenBehind(ex.cloud, frame.depth_m.width(), pixels, c) <= kMaxSeenBehind &&
        LargestPieceArea(pixels, frame.depth_m, frame.depth_camera, c.head<3>()) >= options.min_area_m2) {
      const int id = static_cast<int>(ex.result.planes.size());
      for (int i : inliers.indices) ex.plane_of_voxel[i] = id;
      ex.result.planes.push_back(Plane{c, std::move(pixels), area});
      coefficients.push_back(c);
    }
    // Remove the inliers from the search.
    std::vector<char> taken(n, 0);
    for (int i : inliers.indices) taken[i] = 1;
    auto next = std::make_shared<pcl::Indices>();
    next->reserve(remaining->size() - inliers.indices.size());
    for (int i : *remaining)
      if (!taken[i]) next->push_back(i);
    remaining = next;
  }
  return ex;
}

}  // namespace internal

namespace {

class SacPlanes final : public PlaneSegmenter {
 public:
  explicit SacPlanes(const PlanesOptions& options) : options_(options) {}
  PlanesResult Segment(const RgbdFrame& frame) override {
    return internal::ExtractPlanes(frame, options_).result;
  }

 private:
  PlanesOptions options_;
};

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
    const auto cloud = ToPcl(ex.voxels.centroids);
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
    const auto cloud = ToPcl(ex.voxels.centroids);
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

void RegisterPlanes(Registry& registry) {
  PlanesOptions ransac;
  ransac.method = pcl::SAC_RANSAC;
  AddVariant<PlaneSegmenter, SacPlanes>(registry, "planes.ransac",
                                        "repeated RANSAC plane extraction on a 1 cm voxel grid (seed 000)", ransac);
  PlanesOptions msac = ransac;
  msac.method = pcl::SAC_MSAC;
  AddVariant<PlaneSegmenter, SacPlanes>(registry, "planes.msac", "as planes.ransac, M-estimator sample consensus", msac);
  // PCL's RMSAC was left out: on a 50k-point cloud one plane took minutes (std::set per sample).
  // LMedS was tried and left out: no plane correct on room_ball at twice the cost of RANSAC.
}

void RegisterObjects(Registry& registry) {
  AddVariant<ObjectSegmenter, EuclideanObjects>(
      registry, "objects.euclidean", "planes removed, Euclidean clusters at 3 cm on a 1 cm voxel grid (seed 000)",
      EuclideanOptions{});
  AddVariant<ObjectSegmenter, RegionGrowingObjects>(
      registry, "objects.region_growing",
      "planes removed, PCL region growing by normal smoothness and curvature on a 1 cm voxel grid", RegionGrowingOptions{});
}

}  // namespace kinsim::algorithms
