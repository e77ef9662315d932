// Background planes by repeated sample consensus on PCL (seed 000, Sec. III).
#include "algorithms/planes/planes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/sample_consensus/msac.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_plane.h>
#include <emmintrin.h>

#include "algorithms/pcl_cloud.h"

namespace kinsim::algorithms {

std::vector<ParamField> PlanesOptions::Fields() {
  return {{"voxel_size_m", &voxel_size_m, "voxel grid edge (m)", Above(0)},
          {"distance_threshold_m", &distance_threshold_m, "inlier distance to the plane (m)", Above(0)},
          {"max_iterations", &max_iterations, "sample-consensus iterations per plane", AtLeast(1)},
          {"min_area_m2", &min_area_m2, "planes with less surface in one connected piece are not background (m^2)", AtLeast(0)},
          {"max_planes", &max_planes, "planes returned at most", AtLeast(1)},
          {"min_inliers", &min_inliers, "stop below this many inlier voxels", AtLeast(3)},
          {"max_sample_points", &max_sample_points, "sample consensus runs on at most this many voxels", AtLeast(100)},
          {"method", EnumRef{&method, {{"ransac", pcl::SAC_RANSAC}, {"msac", pcl::SAC_MSAC}}}, "the sample-consensus estimator"}};
}

void PlanesOptions::Check() const {}

namespace {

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
/// PCL's plane model with its two hot loops (the inliers of each hypothesis for RANSAC, the
/// distances for MSAC) over a copy of the indexed points laid out by coordinate, four at a
/// time. The numbers are PCL's: it computes |n . (x, y, z, 1)| as (a x + c z) + (b y + d)
/// (its SSE dot product) in float and compares it to the threshold in double; so does this,
/// so a hypothesis has the same inliers and the same cost, the draws and the result are
/// the same, in a fraction of the time (the plane search was most of planes.* and objects.*).
class PlaneModel final : public pcl::SampleConsensusModelPlane<pcl::PointXYZ> {
 public:
  PlaneModel(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, const pcl::Indices& indices)
      : pcl::SampleConsensusModelPlane<pcl::PointXYZ>(cloud, indices, false) {
    const size_t n = indices.size(), padded = (n + 3) / 4 * 4;
    for (auto* c : {&x_, &y_, &z_}) c->assign(padded, 0.0f);
    for (size_t i = 0; i < n; ++i) {
      const auto& p = (*cloud)[indices[i]];
      x_[i] = p.x, y_[i] = p.y, z_[i] = p.z;
    }
  }

  std::size_t countWithinDistance(const Eigen::VectorXf& c, double threshold) const override {
    if (!isModelValid(c)) return 0;
    // |s| < threshold (a double) for a float s is |s| < the least float not below it.
    float t = static_cast<float>(threshold);
    if (static_cast<double>(t) < threshold) t = std::nextafter(t, std::numeric_limits<float>::infinity());
    const __m128 a = _mm_set1_ps(c[0]), b = _mm_set1_ps(c[1]), cz = _mm_set1_ps(c[2]), d = _mm_set1_ps(c[3]);
    const __m128 tv = _mm_set1_ps(t), sign = _mm_set1_ps(-0.0f);
    const size_t n = indices_->size(), whole = n / 4 * 4;
    __m128i count = _mm_setzero_si128();
    for (size_t i = 0; i < whole; i += 4) {
      const __m128 s = Distance4(i, a, b, cz, d, sign);
      count = _mm_sub_epi32(count, _mm_castps_si128(_mm_cmplt_ps(s, tv)));  // true lanes are -1
    }
    alignas(16) int32_t lanes[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(lanes), count);
    size_t inliers = static_cast<size_t>(lanes[0]) + lanes[1] + lanes[2] + lanes[3];
    if (whole < n) {
      alignas(16) float rest[4];
      _mm_store_ps(rest, Distance4(whole, a, b, cz, d, sign));
      for (size_t i = whole; i < n; ++i) inliers += rest[i - whole] < t;
    }
    return inliers;
  }

  void getDistancesToModel(const Eigen::VectorXf& c, std::vector<double>& distances) const override {
    if (!isModelValid(c)) return;
    const __m128 a = _mm_set1_ps(c[0]), b = _mm_set1_ps(c[1]), cz = _mm_set1_ps(c[2]), d = _mm_set1_ps(c[3]);
    const __m128 sign = _mm_set1_ps(-0.0f);
    const size_t n = indices_->size();
    distances.resize(n);
    alignas(16) float four[4];
    for (size_t i = 0; i < n; i += 4) {
      _mm_store_ps(four, Distance4(i, a, b, cz, d, sign));
      for (size_t k = 0; k < 4 && i + k < n; ++k) distances[i + k] = four[k];
    }
  }

 private:
  __m128 Distance4(size_t i, __m128 a, __m128 b, __m128 c, __m128 d, __m128 sign) const {
    const __m128 ax = _mm_mul_ps(a, _mm_loadu_ps(&x_[i])), by = _mm_mul_ps(b, _mm_loadu_ps(&y_[i]));
    const __m128 cz = _mm_mul_ps(c, _mm_loadu_ps(&z_[i]));
    return _mm_andnot_ps(sign, _mm_add_ps(_mm_add_ps(ax, cz), _mm_add_ps(by, d)));
  }

  std::vector<float> x_, y_, z_;  // of the indexed points, padded to a multiple of 4
};

/// PCL's SACSegmentation::segment for a plane without refinement: the model's coefficients
/// (a, b, c, d) and the inliers of the best hypothesis; false when there is none.
bool SegmentPlane(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud, const pcl::Indices& sample,
                  const PlanesOptions& options, Eigen::Vector4f* coefficients, pcl::Indices* inliers) {
  const auto model = std::make_shared<PlaneModel>(cloud, sample);
  std::unique_ptr<pcl::SampleConsensus<pcl::PointXYZ>> sac;
  if (options.method == pcl::SAC_MSAC)
    sac = std::make_unique<pcl::MEstimatorSampleConsensus<pcl::PointXYZ>>(model, options.distance_threshold_m);
  else
    sac = std::make_unique<pcl::RandomSampleConsensus<pcl::PointXYZ>>(model, options.distance_threshold_m);
  sac->setProbability(0.99);
  sac->setMaxIterations(options.max_iterations);
  sac->setNumberOfThreads(1);  // deterministic
  if (!sac->computeModel(0)) return false;
  sac->getInliers(*inliers);
  Eigen::VectorXf c(4);
  sac->getModelCoefficients(c);
  if (c.size() != 4) return false;
  *coefficients = c.head<4>();
  return true;
}

}  // namespace

namespace internal {

std::vector<std::vector<int>> PixelsOfVoxelSets(const PlaneExtraction& ex, const std::vector<int>& set_of_voxel,
                                                int sets) {
  std::vector<std::vector<int>> out(sets);
  for (size_t i = 0; i < ex.cloud.pixels.size(); ++i) {
    const int s = set_of_voxel[ex.voxels.voxel_of_point[i]];
    if (s >= 0) out[s].push_back(ex.cloud.pixels[i]);
  }
  return out;  // ascending: the cloud is in pixel order
}

PlaneExtraction ExtractPlanes(const RgbdFrame& frame, const PlanesOptions& options) {
  PlaneExtraction ex;
  ex.cloud = CloudFromDepth(frame.depth_m, frame.depth_camera);
  ex.voxels = VoxelGridFilter(ex.cloud, static_cast<float>(options.voxel_size_m));
  const int n = static_cast<int>(ex.voxels.centroids.size());
  ex.plane_of_voxel.assign(n, -1);
  if (n < options.min_inliers) return ex;

  const auto cloud = internal::ToPcl(ex.voxels.centroids);

  auto remaining = std::make_shared<pcl::Indices>(n);
  for (int i = 0; i < n; ++i) (*remaining)[i] = i;
  std::vector<Eigen::Vector4d> coefficients;
  // Rejected (small) planes leave the search but stay off the background.
  for (int attempt = 0; attempt < 3 * options.max_planes && static_cast<int>(coefficients.size()) < options.max_planes;
       ++attempt) {
    if (static_cast<int>(remaining->size()) < options.min_inliers) break;
    // Sample consensus on an even subsample of what remains; inliers and a least-squares
    // refit on all of it.
    pcl::Indices sample, sample_inliers;
    const size_t stride = (remaining->size() + options.max_sample_points - 1) / options.max_sample_points;
    for (size_t i = 0; i < remaining->size(); i += std::max<size_t>(1, stride)) sample.push_back((*remaining)[i]);
    Eigen::Vector4f model;
    if (!SegmentPlane(cloud, sample, options, &model, &sample_inliers) || sample_inliers.size() < 3) break;
    Eigen::Vector4d c = model.cast<double>();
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
}  // namespace kinsim::algorithms
