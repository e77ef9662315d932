// Template registration on PCL (seed 000, Sec. IV): normals, FPFH or PFH, SAC-IA or
// SampleConsensusPrerejective, then ICP (point-to-point or point-to-plane).
#include <algorithm>
#include <cstdlib>
#include <limits>

#include <Eigen/Geometry>

#include <flann/flann.hpp>
#include <pcl/console/print.h>
#include <pcl/features/fpfh.h>
#include <pcl/features/normal_3d.h>
#include <pcl/features/pfh.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <pcl/registration/ia_ransac.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#include <pcl/registration/transformation_estimation_point_to_plane_lls.h>
#include <pcl/registration/transformation_estimation_svd.h>
#include <pcl/search/kdtree.h>

#include "algorithms/buckets.h"
#include "algorithms/frame.h"
#include "algorithms/register/register.h"
#include "core/rng.h"
#include "core/stats.h"

namespace kinsim::algorithms {

std::vector<ParamField> RegisterOptions::Fields() {
  return {{"voxel_size_m", &voxel_size_m, "downsampling of cluster and templates (m)", Above(0)},
          {"normal_radius_m", &normal_radius_m, "neighbourhood of the least-squares normal (m)", Above(0)},
          {"feature_radius_m", &feature_radius_m, "PFH/FPFH support (m; > normal_radius_m)", Above(0)},
          {"ia_iterations", &ia_iterations, "initial-alignment iterations", AtLeast(1)},
          {"ia_max_points", &ia_max_points, "source points scored per initial-alignment iteration (even subsample)", AtLeast(10)},
          {"icp_max_points", &icp_max_points, "source points of ICP (even subsample; a third for hypotheses)", AtLeast(30)},
          {"turns", &turns, "hypotheses per template: the alignment turned about the template's z", AtLeast(1)},
          {"coarse_icp_iterations", &coarse_icp_iterations, "ICP iterations of each hypothesis", AtLeast(1)},
          {"ia_max_distance_m", &ia_max_distance_m, "initial-alignment correspondence distance (m)", Above(0)},
          {"icp_max_distance_m", &icp_max_distance_m, "ICP correspondence distance (m)", Above(0)},
          {"icp_iterations", &icp_iterations, "ICP iterations", AtLeast(1)},
          {"inlier_distance_m", &inlier_distance_m, "fitness and inlier RMSE distance (m)", Above(0)},
          {"seed", &seed, "seed of the sample-consensus draws"},
          {"feature", EnumRef{&feature, {{"fpfh", 0}, {"pfh", 1}}}, "the local feature"},
          {"alignment", EnumRef{&alignment, {{"sacia", 0}, {"prerejective", 1}}},
           "the initial alignment: PCL's SAC-IA or SampleConsensusPrerejective"},
          {"icp", EnumRef{&icp, {{"point_to_point", 0}, {"point_to_plane", 1}}}, "the ICP error"}};
}

void RegisterOptions::Check() const {
  KINSIM_THROW_UNLESS(feature_radius_m > normal_radius_m, "feature_radius_m = ", feature_radius_m,
                      " must be > normal_radius_m = ", normal_radius_m);
}

std::vector<ParamField> UprightOptions::Fields() {
  return {{"voxel_size_m", &voxel_size_m, "grid of ICP and scoring (m)", Above(0)},
          {"yaw_starts", &yaw_starts, "initial yaws per template", AtLeast(1)},
          {"max_points", &max_points, "source points of the final ICP (a third for the starts)", AtLeast(30)},
          {"coarse_iterations", &coarse_iterations, "ICP iterations of each start", AtLeast(1)},
          {"refined", &refined, "best starts given the full ICP", AtLeast(1)},
          {"iterations", &iterations, "ICP iterations of the best start", AtLeast(1)},
          {"coarse_distance_m", &coarse_distance_m, "correspondence distance of the starts (m)", Above(0)},
          {"max_distance_m", &max_distance_m, "correspondence distance of the final ICP (m)", Above(0)},
          {"inlier_distance_m", &inlier_distance_m, "fitness and inlier RMSE distance (m)", Above(0)},
          {"inlier_depth_steps", &inlier_depth_steps, "... or this many of the sensor's depth steps at the point's range where more (0 off)", AtLeast(0)},
          {"depth_step_at_1m_m", &depth_step_at_1m_m, "the sensor's depth step at 1 m (m; it grows as z^2)", Above(0)},
          {"rest_poses", &rest_poses, "ways each template may rest on the floor: upright, then its stable sides", In(1, 6)},
          {"rest_fitness", &rest_fitness, "the other rests are tried when upright fits less", In(0, 1)}};
}

void UprightOptions::Check() const {}

namespace {

using PointT = pcl::PointNormal;
using Cloud = pcl::PointCloud<PointT>;

/// PCL's linearised point-to-plane step, which solves its 6 x 6 normal equations by inverting
/// them: on a degenerate set of correspondences (a planar patch, target normals that cancel
/// to zero in a thin shell's voxels) the step is NaN and the next iteration hands NaN points
/// to the k-d tree, whose assertion aborts the process. Such a step falls back to the
/// point-to-point (SVD) step on the same correspondences.
class SafePointToPlane final : public pcl::registration::TransformationEstimationPointToPlaneLLS<PointT, PointT> {
 public:
  using Base = pcl::registration::TransformationEstimationPointToPlaneLLS<PointT, PointT>;
  using Base::estimateRigidTransformation;
  void estimateRigidTransformation(const pcl::PointCloud<PointT>& source, const pcl::PointCloud<PointT>& target,
                                   const pcl::Correspondences& correspondences, Matrix4& transform) const override {
    Base::estimateRigidTransformation(source, target, correspondences, transform);
    if (transform.allFinite()) return;
    pcl::registration::TransformationEstimationSVD<PointT, PointT>().estimateRigidTransformation(
        source, target, correspondences, transform);
  }
};

/// The smallest float above `x`: a strict bound `d2 < FloatAbove(x)` keeps what `d2 <= x`
/// (compared in double, as PCL does) keeps.
float FloatAbove(double x) {
  float b = static_cast<float>(x);
  if (static_cast<double>(b) <= x) b = std::nextafter(b, std::numeric_limits<float>::infinity());
  return b;
}

/// Nearest-point queries on a fixed cloud through the k-d tree PCL's KdTreeFLANN builds
/// (FLANN's single-index tree over x, y, z, 15 points a leaf), searched directly and bounded:
/// no subtree beyond the bound is entered (SAC-IA's many poor hypotheses put their points far
/// from the template), and there is no OpenMP region and no copy per query as in
/// nearestKSearch. Within the bound it returns the point and squared distance nearestKSearch
/// returns, ties included: the same tree visited in the same order, less the subtrees that
/// cannot hold the answer.
class BoundedNearest {
 public:
  void Build(const Cloud& cloud) {
    xyz_.resize(3 * cloud.size());
    for (size_t i = 0; i < cloud.size(); ++i)
      for (int k = 0; k < 3; ++k) xyz_[3 * i + k] = cloud[i].data[k];
    index_.reset();
    if (cloud.empty()) return;
    index_ = std::make_unique<flann::KDTreeSingleIndex<flann::L2_Simple<float>>>(
        flann::Matrix<float>(xyz_.data(), cloud.size(), 3), flann::KDTreeSingleIndexParams(15));
    index_->buildIndex();
  }

  /// The index of the nearest point whose squared distance to q is below bound2, with that
  /// distance in *d2; -1 when there is none.
  int Nearest(const float* q, float bound2, float* d2) const {
    if (!index_) return -1;
    Best best(bound2);
    index_->findNeighbors(best, q, flann::SearchParams(-1, 0.0f));
    *d2 = best.worstDist();
    return best.index;
  }

 private:
  /// FLANN's one-nearest result, starting from the bound (the first of equals stays, as in
  /// FLANN's KNNSimpleResultSet).
  struct Best final : flann::ResultSet<float> {
    explicit Best(float bound2) : d2(bound2) {}
    bool full() const override { return true; }
    void addPoint(float dist, size_t i) override {
      if (dist < d2) d2 = dist, index = static_cast<int>(i);
    }
    float worstDist() const override { return d2; }
    float d2;
    int index = -1;
  };

  std::vector<float> xyz_;
  std::unique_ptr<flann::KDTreeSingleIndex<flann::L2_Simple<float>>> index_;
};

/// ICP's correspondences (PCL's CorrespondenceEstimation::determineCorrespondences: each
/// source point's nearest target point, kept within the distance) by a BoundedNearest of
/// the target: the same correspondences, found without searching beyond the distance.
class BoundedCorrespondences final : public pcl::registration::CorrespondenceEstimation<PointT, PointT, float> {
 public:
  explicit BoundedCorrespondences(const BoundedNearest& target) : target_nn_(target) {}

  void determineCorrespondences(pcl::Correspondences& out, double max_distance) override {
    if (!initCompute()) return;
    const double max_sq = max_distance * max_distance;
    const float bound = FloatAbove(max_sq);
    out.resize(indices_->size());
    size_t n = 0;
    for (const auto& idx : *indices_) {
      float d2 = 0;
      const int j = target_nn_.Nearest((*input_)[idx].data, bound, &d2);
      if (j < 0 || d2 > max_sq) continue;
      pcl::Correspondence c;
      c.index_query = idx;
      c.index_match = j;
      c.distance = d2;
      out[n++] = c;
    }
    out.resize(n);
    deinitCompute();
  }

  typename pcl::registration::CorrespondenceEstimationBase<PointT, PointT, float>::Ptr clone() const override {
    return std::make_shared<BoundedCorrespondences>(*this);
  }

 private:
  const BoundedNearest& target_nn_;
};

/// PCL's SAC-IA, drawing from its own CRand instead of the C library's one global rand():
/// the same loop as PCL 1.13's computeTransformation, selectSamples and findSimilarFeatures
/// (which call rand() and are not virtual), so that registrations on several threads are
/// each what they are alone. The draws are those srand(seed) then rand() would give.
template <class Feature>
class SeededSacIa final : public pcl::SampleConsensusInitialAlignment<PointT, PointT, Feature> {
 public:
  /// `target_nn`: of the target cloud, for the error metric.
  SeededSacIa(unsigned seed, const BoundedNearest& target_nn) : rand_(seed), target_nn_(target_nn) {}

  /// setTargetFeatures, with the features' k-d tree built once per template instead of per call.
  void SetTargetFeatures(const typename pcl::PointCloud<Feature>::ConstPtr& features,
                         const typename pcl::KdTreeFLANN<Feature>::Ptr& tree) {
    this->target_features_ = features;
    this->feature_tree_ = tree;
  }

 private:
  using Base = pcl::SampleConsensusInitialAlignment<PointT, PointT, Feature>;

  void computeTransformation(Cloud& output, const Eigen::Matrix4f& guess) override {
    if (!this->input_features_ || !this->target_features_ || this->input_->size() != this->input_features_->size() ||
        this->target_->size() != this->target_features_->size())
      return;
    if (!this->error_functor_)
      this->error_functor_.reset(new typename Base::TruncatedError(static_cast<float>(this->corr_dist_threshold_)));
    pcl::Indices samples, matches(this->nr_samples_);
    // The k most similar target features of each source point, searched on its first draw
    // (PCL searches on every draw: 3 x ia_iterations searches of a ~300-point cloud).
    std::vector<pcl::Indices> similar(this->input_->size());
    std::vector<float> nn_d2(this->k_correspondences_);
    Cloud moved;
    float lowest = 0;
    this->final_transformation_ = guess;
    this->converged_ = false;
    int i = 0;
    if (!guess.isApprox(Eigen::Matrix4f::Identity(), 0.01f)) {
      pcl::transformPointCloud(*this->input_, moved, this->final_transformation_);
      lowest = ErrorMetric(moved);
      i = 1;
    }
    for (; i < this->max_iterations_; ++i) {
      SelectSamples(*this->input_, samples);
      for (size_t k = 0; k < samples.size(); ++k) {  // a random one of the k most similar features
        pcl::Indices& nn = similar[samples[k]];
        if (nn.empty())
          this->feature_tree_->nearestKSearch(*this->input_features_, samples[k], this->k_correspondences_, nn, nn_d2);
        matches[k] = nn[rand_.Index(this->k_correspondences_)];
      }
      this->transformation_estimation_->estimateRigidTransformation(*this->input_, samples, *this->target_, matches,
                                                                    this->transformation_);
      pcl::transformPointCloud(*this->input_, moved, this->transformation_);
      const float error = ErrorMetric(moved);
      if (i == 0 || error < lowest) {
        lowest = error;
        this->final_transformation_ = this->transformation_;
        this->converged_ = true;
      }
    }
    pcl::transformPointCloud(*this->input_, output, this->final_transformation_);
  }

  /// PCL's computeErrorMetric: the error functor of each point's squared distance to the
  /// target, summed in order. The default functor (TruncatedError) is 1 beyond its threshold,
  /// so the search stops there; another functor gets every distance.
  float ErrorMetric(const Cloud& cloud) const {
    const auto& error_of = *this->error_functor_;
    const bool truncated = dynamic_cast<const typename Base::TruncatedError*>(&error_of) != nullptr;
    const float bound = truncated ? FloatAbove(static_cast<float>(this->corr_dist_threshold_))
                                  : std::numeric_limits<float>::infinity();
    float error = 0;
    for (const auto& p : cloud) {
      float d2 = 0;
      error += target_nn_.Nearest(p.data, bound, &d2) >= 0 ? error_of(d2) : 1.0f;
    }
    return error;
  }

  /// nr_samples_ distinct points at least min_sample_distance_ apart; the distance halves
  /// after 3 n draws without a new sample.
  void SelectSamples(const Cloud& cloud, pcl::Indices& samples) {
    const size_t want = static_cast<size_t>(this->nr_samples_);
    samples.clear();
    if (want > cloud.size()) return;
    size_t misses = 0;
    while (samples.size() < want) {
      const int index = rand_.Index(static_cast<int>(cloud.size()));
      bool ok = true;
      for (const int other : samples)
        if (index == other || pcl::euclideanDistance(cloud[index], cloud[other]) < this->min_sample_distance_) {
          ok = false;
          break;
        }
      if (ok) samples.push_back(index), misses = 0;
      else ++misses;
      if (misses >= 3 * cloud.size()) this->min_sample_distance_ *= 0.5f, misses = 0;
    }
  }

  CRand rand_;
  const BoundedNearest& target_nn_;
};

/// PCL's SampleConsensusPrerejective, drawing from its own CRand (as SeededSacIa).
template <class Feature>
class SeededPrerejective final : public pcl::SampleConsensusPrerejective<PointT, PointT, Feature> {
 public:
  /// `target_nn`: of the target cloud, for the fitness.
  SeededPrerejective(unsigned seed, const BoundedNearest& target_nn) : rand_(seed), target_nn_(target_nn) {}

  /// setTargetFeatures, with the features' k-d tree built once per template instead of per call.
  void SetTargetFeatures(const typename pcl::PointCloud<Feature>::ConstPtr& features,
                         const typename pcl::KdTreeFLANN<Feature>::Ptr& tree) {
    this->target_features_ = features;
    this->feature_tree_ = tree;
  }

 private:
  void computeTransformation(Cloud& output, const Eigen::Matrix4f& guess) override {
    const float similarity = this->correspondence_rejector_poly_->getSimilarityThreshold();
    if (!this->input_features_ || !this->target_features_ || this->input_->size() != this->input_features_->size() ||
        this->target_->size() != this->target_features_->size() || this->inlier_fraction_ < 0.0f ||
        this->inlier_fraction_ > 1.0f || similarity < 0.0f || similarity >= 1.0f || this->k_correspondences_ <= 0)
      return;
    this->correspondence_rejector_poly_->setInputSource(this->input_);
    this->correspondence_rejector_poly_->setInputTarget(this->target_);
    this->correspondence_rejector_poly_->setCardinality(this->nr_samples_);
    this->final_transformation_ = guess;
    this->inliers_.clear();
    float lowest = std::numeric_limits<float>::max();
    this->converged_ = false;
    pcl::Indices inliers;
    float error = 0;
    const auto inlier_fraction = [&] { return static_cast<float>(inliers.size()) / static_cast<float>(this->input_->size()); };
    if (!guess.isApprox(Eigen::Matrix4f::Identity(), 0.01f)) {
      Fitness(this->final_transformation_, inliers, error);
      if (inlier_fraction() >= this->inlier_fraction_ && error < lowest)
        this->inliers_ = inliers, lowest = error, this->converged_ = true;
    }
    std::vector<pcl::Indices> similar(this->input_->size());  // the k most similar features, per source point
    std::vector<float> nn_d2(this->k_correspondences_);
    pcl::Indices samples, matches;
    for (int i = 0; i < this->max_iterations_; ++i) {
      SelectSamples(static_cast<int>(this->input_->size()), samples);
      matches.resize(samples.size());
      for (size_t k = 0; k < samples.size(); ++k) {
        const int idx = samples[k];
        if (similar[idx].empty())
          this->feature_tree_->nearestKSearch(*this->input_features_, idx, this->k_correspondences_, similar[idx], nn_d2);
        matches[k] = this->k_correspondences_ == 1 ? similar[idx][0] : similar[idx][rand_.Index(this->k_correspondences_)];
      }
      if (!this->correspondence_rejector_poly_->thresholdPolygon(samples, matches)) continue;
      this->transformation_estimation_->estimateRigidTransformation(*this->input_, samples, *this->target_, matches,
                                                                    this->transformation_);
      Fitness(this->transformation_, inliers, error);
      if (inlier_fraction() >= this->inlier_fraction_ && error < lowest) {
        this->inliers_ = inliers, lowest = error, this->converged_ = true;
        this->final_transformation_ = this->transformation_;
      }
    }
    if (this->converged_) pcl::transformPointCloud(*this->input_, output, this->final_transformation_);
  }

  /// PCL's getFitness of `transform`: the source points within the correspondence distance
  /// of the target (strictly), and the mean of their squared distances (float max if none).
  void Fitness(const Eigen::Matrix4f& transform, pcl::Indices& inliers, float& score) {
    const float max_range = this->corr_dist_threshold_ * this->corr_dist_threshold_;
    pcl::transformPointCloud(*this->input_, moved_, transform);
    inliers.clear();
    score = 0.0f;
    for (size_t i = 0; i < moved_.size(); ++i) {
      float d2 = 0;
      if (target_nn_.Nearest(moved_[i].data, max_range, &d2) >= 0) inliers.push_back(static_cast<int>(i)), score += d2;
    }
    score = inliers.empty() ? std::numeric_limits<float>::max() : score / static_cast<float>(inliers.size());
  }

  /// nr_samples_ distinct indices in [0, n), sorted: each draw skips the ones already taken.
  void SelectSamples(int n, pcl::Indices& samples) {
    const int want = this->nr_samples_;
    samples.clear();
    if (want > n) return;
    samples.resize(want);
    for (int i = 0; i < want; ++i) {
      samples[i] = rand_.Index(n - i);
      for (int j = 0; j < i; ++j) {
        if (samples[i] >= samples[j]) {
          ++samples[i];
        } else {
          const int value = samples[i];
          for (int k = i; k > j; --k) samples[k] = samples[k - 1];
          samples[j] = value;
          break;
        }
      }
    }
  }

  CRand rand_;
  const BoundedNearest& target_nn_;
  Cloud moved_;
};

/// Voxel-grid centroids of `points`, with the mean of `normals` per voxel when given.
Cloud::Ptr Downsample(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>* normals,
                      double voxel) {
  PixelCloud pc;
  pc.points = points;
  pc.pixels.assign(points.size(), 0);
  const VoxelCloud v = VoxelGridFilter(pc, static_cast<float>(voxel));
  auto cloud = std::make_shared<Cloud>();
  cloud->resize(v.centroids.size());
  std::vector<Eigen::Vector3f> sum(v.centroids.size(), Eigen::Vector3f::Zero());
  if (normals)
    for (size_t i = 0; i < points.size(); ++i) sum[v.voxel_of_point[i]] += (*normals)[i];
  for (size_t k = 0; k < v.centroids.size(); ++k) {
    (*cloud)[k].getVector3fMap() = v.centroids[k];
    (*cloud)[k].getNormalVector3fMap() = normals ? sum[k].normalized() : Eigen::Vector3f::Zero();
  }
  return cloud;
}

/// Least-squares normals turned towards the camera at the origin.
void EstimateNormals(const Cloud::Ptr& cloud, double radius) {
  pcl::NormalEstimation<PointT, pcl::Normal> ne;
  auto tree = std::make_shared<pcl::search::KdTree<PointT>>();
  ne.setInputCloud(cloud);
  ne.setSearchMethod(tree);
  ne.setRadiusSearch(radius);
  ne.setViewPoint(0, 0, 0);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  for (size_t i = 0; i < cloud->size(); ++i) {
    Eigen::Vector3f n = normals[i].getNormalVector3fMap();
    if (!n.allFinite()) n = -(*cloud)[i].getVector3fMap().normalized();
    (*cloud)[i].getNormalVector3fMap() = n;
  }
}

/// Features of `keypoints` over the neighbourhoods of `surface` (which carries the normals).
template <class Feature>
typename pcl::PointCloud<Feature>::Ptr Features(const Cloud::Ptr& keypoints, const Cloud::Ptr& surface,
                                               double radius) {
  auto features = std::make_shared<pcl::PointCloud<Feature>>();
  auto tree = std::make_shared<pcl::search::KdTree<PointT>>();
  const auto compute = [&](auto& fe) {
    fe.setInputCloud(keypoints);
    fe.setSearchSurface(surface);
    fe.setInputNormals(surface);
    fe.setSearchMethod(tree);
    fe.setRadiusSearch(radius);
    fe.compute(*features);
  };
  if constexpr (std::is_same_v<Feature, pcl::FPFHSignature33>) {
    pcl::FPFHEstimation<PointT, PointT, Feature> fe;
    compute(fe);
  } else {
    pcl::PFHEstimation<PointT, PointT, Feature> fe;
    compute(fe);
  }
  // Points without neighbours give NaN histograms: zero them (they then match nothing well).
  for (auto& f : *features)
    for (float& h : f.histogram)
      if (!std::isfinite(h)) h = 0;
  return features;
}

template <class Feature>
class FeatureRegistrar final : public Registrar {
 public:
  explicit FeatureRegistrar(const RegisterOptions& o) : o_(o) {
    // ICP without enough correspondences is a failed registration, reported in the result;
    // PCL would also print it on stderr.
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  }

  void SetTemplates(const TemplateDatabase& db) override {
    models_.clear();
    for (const auto& t : db.templates) {
      Model m;
      m.cloud = Downsample(t.points, &t.normals, o_.voxel_size_m);
      m.fine = Downsample(t.points, &t.normals, o_.voxel_size_m / 2);
      m.features = Features<Feature>(m.cloud, m.cloud, o_.feature_radius_m);
      // The k-d trees of every alignment against this template, built once here: PCL would
      // rebuild them at each call (ICP twice).
      m.cloud_search = std::make_shared<pcl::search::KdTree<PointT>>();
      m.fine_search = std::make_shared<pcl::search::KdTree<PointT>>();
      m.feature_tree = std::make_shared<pcl::KdTreeFLANN<Feature>>();
      if (!m.fine->empty()) m.fine_search->setInputCloud(m.fine);
      if (!m.cloud->empty()) m.cloud_search->setInputCloud(m.cloud), m.feature_tree->setInputCloud(m.features);
      m.cloud_nn = std::make_unique<BoundedNearest>();
      m.fine_nn = std::make_unique<BoundedNearest>();
      m.cloud_nn->Build(*m.cloud);
      m.fine_nn->Build(*m.fine);
      models_.push_back(std::move(m));
    }
  }

  RegistrationResult Register(const std::vector<Eigen::Vector3f>& cluster, const Eigen::Vector3f&) override {
    RegistrationResult best;
    best.message = models_.empty() ? "no template" : "too few points";
    const Cloud::Ptr source = Downsample(cluster, nullptr, o_.voxel_size_m);
    if (source->size() < 20 || models_.empty()) return best;
    EstimateNormals(source, o_.normal_radius_m);
    const Cloud::Ptr fine = Downsample(cluster, nullptr, o_.voxel_size_m / 2);  // ICP and scoring
    EstimateNormals(fine, o_.normal_radius_m);
    // Initial alignment scores every source point at every iteration: it runs on an even
    // subsample, described over the whole cloud. ICP likewise runs on subsamples.
    const Cloud::Ptr keypoints = EvenSubsample(source, o_.ia_max_points);
    const auto features = Features<Feature>(keypoints, source, o_.feature_radius_m);
    const Cloud::Ptr icp_source = EvenSubsample(fine, o_.icp_max_points);
    const Cloud::Ptr coarse_source = EvenSubsample(fine, std::max(10, o_.icp_max_points / 3));
    // Hypotheses: each template's initial alignment, turned about the template's z axis by
    // k * 360 / turns degrees (partial views of flat parts leave such turns ambiguous), each
    // refined by a short ICP and ranked by fitness; the best gets the full ICP.
    int best_model = -1;
    Eigen::Matrix4f best_guess = Eigen::Matrix4f::Identity();
    double best_fitness = -1;
    for (size_t k = 0; k < models_.size(); ++k) {
      const Model& m = models_[k];
      if (m.cloud->size() < 20 || m.fine->size() < 20) continue;
      const Eigen::Matrix4f guess = InitialAlignment(keypoints, features, m);
      // Turns pivot on the aligned cluster's centroid, so that the cluster stays in place.
      Eigen::Vector4f pivot = Eigen::Vector4f::Zero();
      for (const auto& p : *coarse_source) pivot += guess * p.getVector4fMap();
      pivot /= static_cast<float>(coarse_source->size());
      for (int turn = 0; turn < o_.turns; ++turn) {
        Eigen::Affine3f about = Eigen::Translation3f(pivot.head<3>()) *
                                Eigen::AngleAxisf(static_cast<float>(2 * M_PI * turn / o_.turns), Eigen::Vector3f::UnitZ()) *
                                Eigen::Translation3f(-pivot.head<3>());
        const Eigen::Matrix4f start = about.matrix() * guess;
        const Eigen::Matrix4f refined = Icp(coarse_source, m, start, o_.coarse_icp_iterations);
        const double fitness = Fitness(*coarse_source, m, refined).first;
        if (fitness > best_fitness) best_fitness = fitness, best_model = static_cast<int>(k), best_guess = refined;
      }
    }
    if (best_model < 0) return best;
    const Model& m = models_[best_model];
    const Eigen::Matrix4f refined = Icp(icp_source, m, best_guess, o_.icp_iterations);
    const auto [fitness, rmse] = Fitness(*fine, m, refined);
    best.success = true;
    best.message.clear();
    best.template_index = best_model;
    best.fitness = fitness;
    best.inlier_rmse_m = rmse;
    best.camera_from_object = Eigen::Isometry3d(refined.cast<double>()).inverse();
    return best;
  }

 private:
  struct Model {
    Cloud::Ptr cloud;  // at voxel_size_m: features and initial alignment
    Cloud::Ptr fine;   // at voxel_size_m / 2: ICP and scoring
    typename pcl::PointCloud<Feature>::Ptr features;
    // PCL's trees (handed to SAC-IA and ICP so that they build none), and the bounded
    // searches that answer their queries. On the heap: the searches hold the clouds' points.
    std::shared_ptr<pcl::search::KdTree<PointT>> cloud_search, fine_search;
    typename pcl::KdTreeFLANN<Feature>::Ptr feature_tree;  // of features
    std::unique_ptr<BoundedNearest> cloud_nn, fine_nn;
  };

  static Cloud::Ptr EvenSubsample(const Cloud::Ptr& cloud, int max_points) {
    if (cloud->size() <= static_cast<size_t>(max_points)) return cloud;
    auto out = std::make_shared<Cloud>();
    const size_t stride = (cloud->size() + max_points - 1) / max_points;
    for (size_t i = 0; i < cloud->size(); i += stride) out->push_back((*cloud)[i]);
    return out;
  }

  /// object_from_camera by SAC-IA or SampleConsensusPrerejective.
  Eigen::Matrix4f InitialAlignment(const Cloud::Ptr& keypoints,
                                   const typename pcl::PointCloud<Feature>::Ptr& features, const Model& m) {
    Cloud aligned;
    if (o_.alignment == 0) {
      SeededSacIa<Feature> ia(static_cast<unsigned>(o_.seed), *m.cloud_nn);
      ia.setMinSampleDistance(static_cast<float>(2 * o_.normal_radius_m));
      ia.setMaxCorrespondenceDistance(o_.ia_max_distance_m);
      ia.setMaximumIterations(o_.ia_iterations);
      ia.setInputSource(keypoints);
      ia.setSourceFeatures(features);
      ia.setInputTarget(m.cloud);
      ia.setSearchMethodTarget(m.cloud_search, true);
      ia.SetTargetFeatures(m.features, m.feature_tree);
      ia.align(aligned);
      return ia.getFinalTransformation();
    }
    SeededPrerejective<Feature> pr(static_cast<unsigned>(o_.seed), *m.cloud_nn);
    pr.setMaximumIterations(20 * o_.ia_iterations);
    pr.setNumberOfSamples(3);
    pr.setCorrespondenceRandomness(5);
    pr.setSimilarityThreshold(0.85f);
    pr.setMaxCorrespondenceDistance(o_.ia_max_distance_m);
    pr.setInlierFraction(0.25f);
    pr.setInputSource(keypoints);
    pr.setSourceFeatures(features);
    pr.setInputTarget(m.cloud);
    pr.setSearchMethodTarget(m.cloud_search, true);
    pr.SetTargetFeatures(m.features, m.feature_tree);
    pr.align(aligned);
    return pr.getFinalTransformation();
  }

  /// ICP of `source` onto the template's fine cloud.
  Eigen::Matrix4f Icp(const Cloud::Ptr& source, const Model& m, const Eigen::Matrix4f& guess, int iterations) {
    if (o_.icp == 0) {
      pcl::IterativeClosestPoint<PointT, PointT> icp;
      return RunIcp(icp, source, m, guess, iterations);
    }
    pcl::IterativeClosestPointWithNormals<PointT, PointT> icp;
    icp.setTransformationEstimation(std::make_shared<SafePointToPlane>());
    return RunIcp(icp, source, m, guess, iterations);
  }

  /// Fraction of `source` within inlier_distance_m of the template after `object_from_camera`,
  /// and the RMS distance of those points.
  std::pair<double, double> Fitness(const Cloud& source, const Model& m, const Eigen::Matrix4f& object_from_camera) const {
    int inliers = 0;
    double sq = 0;
    const float limit = static_cast<float>(o_.inlier_distance_m * o_.inlier_distance_m);
    const float bound = FloatAbove(limit);
    for (const auto& p : source) {
      const Eigen::Vector3f q = (object_from_camera * p.getVector4fMap()).head<3>();
      float d2 = 0;
      if (m.fine_nn->Nearest(q.data(), bound, &d2) >= 0) ++inliers, sq += d2;
    }
    return {source.empty() ? 0.0 : static_cast<double>(inliers) / source.size(), inliers ? std::sqrt(sq / inliers) : 0.0};
  }

  template <class IcpT>
  Eigen::Matrix4f RunIcp(IcpT& icp, const Cloud::Ptr& source, const Model& m, const Eigen::Matrix4f& guess,
                         int iterations) {
    icp.setInputSource(source);
    icp.setInputTarget(m.fine);
    icp.setSearchMethodTarget(m.fine_search, true);
    icp.setCorrespondenceEstimation(std::make_shared<BoundedCorrespondences>(*m.fine_nn));
    icp.setMaxCorrespondenceDistance(o_.icp_max_distance_m);
    icp.setMaximumIterations(iterations);
    icp.setTransformationEpsilon(1e-8);   // (0.1 mm)^2 between iterations: converged
    icp.setEuclideanFitnessEpsilon(1e-7);
    Cloud out;
    icp.align(out, guess);
    return icp.getFinalTransformation();
  }

  RegisterOptions o_;
  std::vector<Model> models_;
};


/// Yaw about z and translation taking src[i] onto dst[i] in least squares (closed form).
Eigen::Isometry3f FitYawTranslation(const std::vector<Eigen::Vector3f>& src, const std::vector<Eigen::Vector3f>& dst) {
  Eigen::Vector3f ms = Eigen::Vector3f::Zero(), md = Eigen::Vector3f::Zero();
  for (size_t i = 0; i < src.size(); ++i) ms += src[i], md += dst[i];
  ms /= src.size(), md /= src.size();
  double cos_sum = 0, sin_sum = 0;
  for (size_t i = 0; i < src.size(); ++i) {
    const Eigen::Vector3f p = src[i] - ms, q = dst[i] - md;
    cos_sum += p.x() * q.x() + p.y() * q.y();
    sin_sum += p.x() * q.y() - p.y() * q.x();
  }
  Eigen::Isometry3f t = Eigen::Isometry3f::Identity();
  t.linear() = Eigen::AngleAxisf(static_cast<float>(std::atan2(sin_sum, cos_sum)), Eigen::Vector3f::UnitZ()).toRotationMatrix();
  t.translation() = md - t.linear() * ms;
  return t;
}

/// The nearest point of a cloud to each cell centre of a grid around it, out to a margin: an
/// O(1) approximate nearest neighbour (off by at most a cell's half diagonal) for the many
/// short ICPs of the starts.
class NearestGrid {
 public:
  void Build(const Cloud& cloud, pcl::KdTreeFLANN<PointT>& tree, float cell, float margin) {
    cell_ = cell;
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
    for (const auto& p : cloud) lo = lo.cwiseMin(p.getVector3fMap()), hi = hi.cwiseMax(p.getVector3fMap());
    origin_ = lo - Eigen::Vector3f::Constant(margin);
    dims_ = ((hi - lo + Eigen::Vector3f::Constant(2 * margin)) / cell).array().ceil().cast<int>().max(1);
    nearest_.assign(static_cast<size_t>(dims_.prod()), -1);
    pcl::Indices nn(1);
    std::vector<float> d2(1);
    const float reach2 = (margin + cell) * (margin + cell);
    size_t i = 0;
    for (int z = 0; z < dims_.z(); ++z)
      for (int y = 0; y < dims_.y(); ++y)
        for (int x = 0; x < dims_.x(); ++x, ++i) {
          PointT q;
          q.getVector3fMap() = origin_ + (Eigen::Vector3f(x, y, z) + Eigen::Vector3f::Constant(0.5f)) * cell;
          if (tree.nearestKSearch(q, 1, nn, d2) == 1 && d2[0] <= reach2) nearest_[i] = nn[0];
        }
  }

  /// The index of the cloud point nearest to q's cell centre; -1 outside the margin.
  int Nearest(const Eigen::Vector3f& q) const {
    const Eigen::Vector3f c = (q - origin_) / cell_;
    const int x = static_cast<int>(std::floor(c.x())), y = static_cast<int>(std::floor(c.y())),
              z = static_cast<int>(std::floor(c.z()));
    if (x < 0 || y < 0 || z < 0 || x >= dims_.x() || y >= dims_.y() || z >= dims_.z()) return -1;
    return nearest_[(static_cast<size_t>(z) * dims_.y() + y) * dims_.x() + x];
  }

 private:
  float cell_ = 1;
  Eigen::Vector3f origin_ = Eigen::Vector3f::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<int> nearest_;
};

/// The ways a template can rest on the floor, as object_from_rest rotations whose rest frame
/// has z up: its own upright first, then each of its -x, +x, -y, +y, +z sides whose support
/// (the points within 1 cm of the lowest, that way down) holds the centroid above it, most
/// support first; at most `count`.
std::vector<Eigen::Matrix3f> RestRotations(const std::vector<Eigen::Vector3f>& points, int count) {
  std::vector<Eigen::Matrix3f> rests = {Eigen::Matrix3f::Identity()};
  if (points.empty()) return rests;
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= static_cast<float>(points.size());
  std::vector<std::pair<float, Eigen::Matrix3f>> sides;
  const Eigen::Vector3f downs[5] = {-Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitX(), -Eigen::Vector3f::UnitY(),
                                    Eigen::Vector3f::UnitY(), Eigen::Vector3f::UnitZ()};
  for (const Eigen::Vector3f& down : downs) {
    const Eigen::Matrix3f rest_from_object = Eigen::Quaternionf::FromTwoVectors(down, -Eigen::Vector3f::UnitZ()).toRotationMatrix();
    float lowest = std::numeric_limits<float>::infinity();
    for (const auto& p : points) lowest = std::min(lowest, (rest_from_object * p).z());
    Eigen::Vector2f lo = Eigen::Vector2f::Constant(std::numeric_limits<float>::infinity()), hi = -lo;
    for (const auto& p : points) {
      const Eigen::Vector3f q = rest_from_object * p;
      if (q.z() > lowest + 0.01f) continue;
      lo = lo.cwiseMin(q.head<2>()), hi = hi.cwiseMax(q.head<2>());
    }
    const Eigen::Vector2f c = (rest_from_object * centroid).head<2>();
    const bool stable = (c.array() > lo.array() + 0.01f).all() && (c.array() < hi.array() - 0.01f).all();
    if (stable) sides.push_back({(hi - lo).prod(), rest_from_object.transpose()});
  }
  std::stable_sort(sides.begin(), sides.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& side : sides)
    if (static_cast<int>(rests.size()) < count) rests.push_back(side.second);
  return rests;
}

class UprightRegistrar final : public Registrar {
 public:
  explicit UprightRegistrar(const UprightOptions& o) : o_(o) {}

  void SetTemplates(const TemplateDatabase& db) override {
    models_.clear();
    for (size_t k = 0; k < db.templates.size(); ++k)
      for (const Eigen::Matrix3f& object_from_rest : RestRotations(db.templates[k].points, o_.rest_poses))
        AddModel(db.templates[k], static_cast<int>(k), object_from_rest);
  }

  /// The template resting one way: its points and normals in the rest frame (z up).
  void AddModel(const Template& t, int template_index, const Eigen::Matrix3f& object_from_rest) {
    Model m;
    m.template_index = template_index;
    m.upright = object_from_rest.isIdentity();
    m.object_from_rest = object_from_rest;
    std::vector<Eigen::Vector3f> points, normals;
    for (const auto& p : t.points) points.push_back(object_from_rest.transpose() * p);
    for (const auto& n : t.normals) normals.push_back(object_from_rest.transpose() * n);
    m.cloud = Downsample(points, &normals, o_.voxel_size_m);
    m.tree = std::make_shared<pcl::KdTreeFLANN<PointT>>();
    if (m.cloud->empty()) {
      models_.push_back(std::move(m));
      return;
    }
    m.tree->setInputCloud(m.cloud);
    m.grid.Build(*m.cloud, *m.tree, static_cast<float>(2 * o_.voxel_size_m), static_cast<float>(o_.coarse_distance_m));
    points.clear();
    for (const auto& p : *m.cloud) points.push_back(p.getVector3fMap());
    m.buckets.Build(points, static_cast<float>(2 * o_.voxel_size_m));
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    std::vector<float> z;
    for (const auto& p : *m.cloud) sum += p.getVector3fMap(), z.push_back(p.z);
    m.centroid = sum / m.cloud->size();
    m.low_z = Percentile(z, 0.02);
    m.high_z = Percentile(z, 0.98);
    models_.push_back(std::move(m));
  }

  RegistrationResult Register(const std::vector<Eigen::Vector3f>& cluster, const Eigen::Vector3f& down) override {
    RegistrationResult best;
    best.message = models_.empty() ? "no template" : "too few points";
    if (models_.empty()) return best;
    if (!(down.norm() > 0.5f)) return best.message = "no gravity direction (down)", best;
    // The cluster in a gravity frame: z up.
    const Eigen::Matrix3f up_from_camera = Eigen::Quaternionf::FromTwoVectors(-down.normalized(), Eigen::Vector3f::UnitZ()).toRotationMatrix();
    std::vector<Eigen::Vector3f> up_points;
    up_points.reserve(cluster.size());
    for (const auto& p : cluster) up_points.push_back(up_from_camera * p);
    const Cloud::Ptr fine = Downsample(up_points, nullptr, o_.voxel_size_m);
    if (fine->size() < 20) return best;
    const std::vector<Eigen::Vector3f> source = Subsample(*fine, o_.max_points);
    const std::vector<Eigen::Vector3f> coarse = Subsample(*fine, std::max(10, o_.max_points / 3));
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
    std::vector<float> z;
    for (const auto& p : coarse) centroid += p, z.push_back(p.z());
    centroid /= coarse.size();
    const float low_z = Percentile(z, 0.02), high_z = Percentile(z, 0.98);
    std::vector<Eigen::Vector3f> all;
    for (const auto& p : *fine) all.push_back(p.getVector3fMap());
    const Shape shape{source, coarse, all, centroid, low_z, high_z};
    // Upright first; the other rests when upright fits poorly (Fig. 6's box on its end).
    Fit fit = Search(shape, true);
    if (fit.model < 0 || fit.fitness < o_.rest_fitness) {
      const Fit rest = Search(shape, false);
      if (rest.fitness > fit.fitness) fit = rest;
    }
    if (fit.model < 0) return best;
    const Model& m = models_[fit.model];
    best.success = true;
    best.message.clear();
    best.template_index = m.template_index;
    best.fitness = fit.fitness;
    best.inlier_rmse_m = fit.rmse;
    Eigen::Isometry3f object_from_camera = fit.pose;
    object_from_camera.linear() = fit.pose.linear() * up_from_camera;
    object_from_camera = Eigen::Isometry3f(m.object_from_rest) * object_from_camera;
    best.camera_from_object = Eigen::Isometry3d(object_from_camera.cast<double>().matrix()).inverse();
    return best;
  }

 private:
  /// The cluster in the gravity frame: ICP's points, the starts' points, the scored points.
  struct Shape {
    const std::vector<Eigen::Vector3f>& source;
    const std::vector<Eigen::Vector3f>& coarse;
    const std::vector<Eigen::Vector3f>& all;
    Eigen::Vector3f centroid;
    float low_z, high_z;  // of `coarse`, 2nd and 98th percentiles
  };
  struct Fit {
    int model = -1;
    Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();  // rest_from_up
    double fitness = -1, rmse = 0;
  };

  /// The best fit over the upright models (or the other rests): every start's short ICP,
  /// ranked by fitness; the best few get the full ICP.
  Fit Search(const Shape& shape, bool upright) const {
    struct Candidate {
      double fitness;
      int model;
      Eigen::Isometry3f pose;  // rest_from_up
    };
    std::vector<Candidate> candidates;
    for (size_t k = 0; k < models_.size(); ++k) {
      const Model& m = models_[k];
      if (m.upright != upright || m.cloud->size() < 20) continue;
      // Heights: the lowest points on the template's (the object stands on the floor), and,
      // when the view is cut off below, the highest.
      const float dz[2] = {m.low_z - shape.low_z, m.high_z - shape.high_z};
      for (int s = 0; s < o_.yaw_starts; ++s)
        for (int h = 0; h < (std::abs(dz[1] - dz[0]) > o_.voxel_size_m ? 2 : 1); ++h) {
          Eigen::Isometry3f start = Eigen::Isometry3f::Identity();
          start.linear() = Eigen::AngleAxisf(static_cast<float>(2 * M_PI * s / o_.yaw_starts), Eigen::Vector3f::UnitZ()).toRotationMatrix();
          const Eigen::Vector3f c = start.linear() * shape.centroid;
          const Eigen::Vector3f seen = SeenCentroid(m, c);
          start.translation() = Eigen::Vector3f(seen.x() - c.x(), seen.y() - c.y(), dz[h]);
          const Eigen::Isometry3f pose = Icp(shape.coarse, m, start, o_.coarse_iterations, o_.coarse_distance_m, true);
          candidates.push_back({Fitness(shape.coarse, m, pose, true).first, static_cast<int>(k), pose});
        }
    }
    std::stable_sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) { return a.fitness > b.fitness; });
    Fit fit;
    for (size_t c = 0; c < candidates.size() && c < static_cast<size_t>(o_.refined); ++c) {
      const Model& m = models_[candidates[c].model];
      const Eigen::Isometry3f refined = Icp(shape.source, m, candidates[c].pose, o_.iterations, o_.max_distance_m);
      const auto [f, r] = Fitness(shape.all, m, refined);
      if (f > fit.fitness) fit.fitness = f, fit.rmse = r, fit.model = candidates[c].model, fit.pose = refined;
    }
    return fit;
  }

  struct Model {
    int template_index = 0;
    bool upright = true;  // the template's own rest
    Eigen::Matrix3f object_from_rest = Eigen::Matrix3f::Identity();
    Cloud::Ptr cloud;  // in the rest frame
    std::shared_ptr<pcl::KdTreeFLANN<PointT>> tree;
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
    float low_z = 0, high_z = 0;  // 2nd and 98th percentile heights
    NearestGrid grid;  // of the starts
    BucketGrid buckets;  // exact, of the refinement and the scores
  };

  /// The centroid of the template points whose normals face a camera looking along `view`
  /// (object frame): where the centroid of a cluster, which is one side of the object, lies.
  /// The whole template's centroid when no point faces it.
  static Eigen::Vector3f SeenCentroid(const Model& m, const Eigen::Vector3f& view) {
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    int n = 0;
    for (const auto& p : *m.cloud)
      if (p.getNormalVector3fMap().dot(view) < 0) sum += p.getVector3fMap(), ++n;
    return n > 0 ? Eigen::Vector3f(sum / n) : m.centroid;
  }

  static float Percentile(std::vector<float> v, double q) {
    return v.empty() ? 0 : QuantileInPlace(v, q);
  }

  static std::vector<Eigen::Vector3f> Subsample(const Cloud& cloud, int max_points) {
    const size_t stride = std::max<size_t>(1, (cloud.size() + max_points - 1) / max_points);
    std::vector<Eigen::Vector3f> out;
    for (size_t i = 0; i < cloud.size(); i += stride) out.push_back(cloud[i].getVector3fMap());
    return out;
  }

  /// 4-DOF ICP of `source` (gravity frame) onto the template from `start` (object_from_up).
  /// `approximate`: nearest neighbours from the grid instead of the KD-tree.
  Eigen::Isometry3f Icp(const std::vector<Eigen::Vector3f>& source, const Model& m, Eigen::Isometry3f pose,
                        int iterations, double max_distance, bool approximate = false) const {
    const float limit = static_cast<float>(max_distance * max_distance);
    for (int it = 0; it < iterations; ++it) {
      src_.clear(), dst_.clear();
      for (const auto& p : source) {
        const int j = Nearest(m, pose * p, limit, approximate);
        if (j >= 0) src_.push_back(p), dst_.push_back((*m.cloud)[j].getVector3fMap());
      }
      if (src_.size() < 10) break;
      const Eigen::Isometry3f next = FitYawTranslation(src_, dst_);
      const float step = (next.translation() - pose.translation()).norm() +
                         Eigen::AngleAxisf(next.linear() * pose.linear().transpose()).angle() * 0.5f;
      pose = next;
      if (step < 1e-4f) break;  // 0.1 mm (or 0.2 mrad x 0.5 m): converged
    }
    return pose;
  }

  /// The template point nearest to q within sqrt(limit), or -1.
  int Nearest(const Model& m, const Eigen::Vector3f& q, float limit, bool approximate) const {
    if (approximate) {
      const int j = m.grid.Nearest(q);
      return j >= 0 && ((*m.cloud)[j].getVector3fMap() - q).squaredNorm() <= limit ? j : -1;
    }
    return m.buckets.Nearest(q, limit);
  }

  std::pair<double, double> Fitness(const std::vector<Eigen::Vector3f>& source, const Model& m,
                                    const Eigen::Isometry3f& pose, bool approximate = false) const {
    int inliers = 0;
    double sq = 0;
    const float base = static_cast<float>(o_.inlier_distance_m);
    const float step = static_cast<float>(o_.inlier_depth_steps * o_.depth_step_at_1m_m);
    for (const auto& p : source) {
      const Eigen::Vector3f q = pose * p;
      const float distance = std::max(base, step * p.squaredNorm());  // the gravity frame keeps the range
      const int j = Nearest(m, q, distance * distance, approximate);
      if (j >= 0) ++inliers, sq += ((*m.cloud)[j].getVector3fMap() - q).squaredNorm();
    }
    return {source.empty() ? 0.0 : static_cast<double>(inliers) / source.size(), inliers ? std::sqrt(sq / inliers) : 0.0};
  }

  UprightOptions o_;
  std::vector<Model> models_;
  mutable std::vector<Eigen::Vector3f> src_, dst_;  // ICP correspondences, reused
};

}  // namespace

void RegisterRegistration(Registry& registry) {
  RegisterOptions fpfh;
  AddVariant<Registrar, FeatureRegistrar<pcl::FPFHSignature33>>(
      registry, "register.fpfh_sacia_icp", "FPFH, SAC-IA, point-to-point ICP against every template (seed 000)", fpfh);
  RegisterOptions pfh = fpfh;
  pfh.feature = 1;
  AddVariant<Registrar, FeatureRegistrar<pcl::PFHSignature125>>(registry, "register.pfh_sacia_icp",
                                                               "as register.fpfh_sacia_icp with PFH features", pfh);
  RegisterOptions pre = fpfh;
  pre.alignment = 1;
  AddVariant<Registrar, FeatureRegistrar<pcl::FPFHSignature33>>(
      registry, "register.fpfh_prerejective_icp", "FPFH, SampleConsensusPrerejective, point-to-point ICP", pre);
  AddVariant<Registrar, UprightRegistrar>(
      registry, "register.upright_icp",
      "template upright along the accelerometer's gravity, yaw starts, 4-DOF ICP (x, y, z, yaw)", UprightOptions{});
  UprightOptions rest;
  rest.rest_poses = 6;
  AddVariant<Registrar, UprightRegistrar>(registry, "register.rest_icp",
                                          "register.upright_icp, and where upright fits poorly the template resting "
                                          "on each of its stable sides (a box stood on end)",
                                          rest);
  RegisterOptions plane = fpfh;
  plane.icp = 1;
  AddVariant<Registrar, FeatureRegistrar<pcl::FPFHSignature33>>(
      registry, "register.fpfh_sacia_icp_plane", "FPFH, SAC-IA, point-to-plane ICP", plane);
}

std::vector<Eigen::Vector3f> SurfaceNormals(const std::vector<Eigen::Vector3f>& points,
                                            const std::vector<Eigen::Vector3f>& towards, double radius) {
  KINSIM_DEMAND(towards.size() == points.size());
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : points) cloud->push_back({p.x(), p.y(), p.z()});
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  ne.setSearchMethod(std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  ne.setRadiusSearch(radius);
  pcl::PointCloud<pcl::Normal> found;
  ne.compute(found);
  std::vector<Eigen::Vector3f> normals(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f n = found[i].getNormalVector3fMap();
    normals[i] = !n.allFinite() ? towards[i].normalized() : n.dot(towards[i]) < 0 ? Eigen::Vector3f(-n) : n;
  }
  return normals;
}

}  // namespace kinsim::algorithms
