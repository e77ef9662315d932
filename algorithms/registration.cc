// Template registration on PCL (seed 000, Sec. IV): normals, FPFH or PFH, SAC-IA or
// SampleConsensusPrerejective, then ICP (point-to-point or point-to-plane).
#include <cstdlib>

#include <pcl/console/print.h>
#include <pcl/features/fpfh.h>
#include <pcl/features/normal_3d.h>
#include <pcl/features/pfh.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <pcl/registration/ia_ransac.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#include <pcl/search/kdtree.h>

#include "algorithms/frame.h"
#include "algorithms/register.h"

namespace kinsim::algorithms {

std::vector<ParamField> RegisterOptions::Fields() {
  return {{"voxel_size_m", &voxel_size_m, "downsampling of cluster and templates (m), > 0"},
          {"normal_radius_m", &normal_radius_m, "neighbourhood of the least-squares normal (m), > 0"},
          {"feature_radius_m", &feature_radius_m, "PFH/FPFH support (m), > normal_radius_m"},
          {"ia_iterations", &ia_iterations, "initial-alignment iterations, >= 1"},
          {"ia_max_distance_m", &ia_max_distance_m, "initial-alignment correspondence distance (m), > 0"},
          {"icp_max_distance_m", &icp_max_distance_m, "ICP correspondence distance (m), > 0"},
          {"icp_iterations", &icp_iterations, "ICP iterations, >= 1"},
          {"inlier_distance_m", &inlier_distance_m, "fitness and inlier RMSE distance (m), > 0"},
          {"seed", &seed, "seed of the sample-consensus draws"}};
}

void RegisterOptions::Check() const {
  KINSIM_THROW_UNLESS(voxel_size_m > 0, "register: voxel_size_m = ", voxel_size_m, " must be > 0");
  KINSIM_THROW_UNLESS(normal_radius_m > 0, "register: normal_radius_m = ", normal_radius_m, " must be > 0");
  KINSIM_THROW_UNLESS(feature_radius_m > normal_radius_m, "register: feature_radius_m = ", feature_radius_m,
                      " must be > normal_radius_m");
  KINSIM_THROW_UNLESS(ia_iterations >= 1, "register: ia_iterations = ", ia_iterations, " must be >= 1");
  KINSIM_THROW_UNLESS(ia_max_distance_m > 0, "register: ia_max_distance_m = ", ia_max_distance_m, " must be > 0");
  KINSIM_THROW_UNLESS(icp_max_distance_m > 0, "register: icp_max_distance_m = ", icp_max_distance_m, " must be > 0");
  KINSIM_THROW_UNLESS(icp_iterations >= 1, "register: icp_iterations = ", icp_iterations, " must be >= 1");
  KINSIM_THROW_UNLESS(inlier_distance_m > 0, "register: inlier_distance_m = ", inlier_distance_m, " must be > 0");
}

namespace {

using PointT = pcl::PointNormal;
using Cloud = pcl::PointCloud<PointT>;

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

template <class Feature>
typename pcl::PointCloud<Feature>::Ptr Features(const Cloud::Ptr& cloud, double radius) {
  auto features = std::make_shared<pcl::PointCloud<Feature>>();
  auto tree = std::make_shared<pcl::search::KdTree<PointT>>();
  if constexpr (std::is_same_v<Feature, pcl::FPFHSignature33>) {
    pcl::FPFHEstimation<PointT, PointT, Feature> fe;
    fe.setInputCloud(cloud);
    fe.setInputNormals(cloud);
    fe.setSearchMethod(tree);
    fe.setRadiusSearch(radius);
    fe.compute(*features);
  } else {
    pcl::PFHEstimation<PointT, PointT, Feature> fe;
    fe.setInputCloud(cloud);
    fe.setInputNormals(cloud);
    fe.setSearchMethod(tree);
    fe.setRadiusSearch(radius);
    fe.compute(*features);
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
      m.features = Features<Feature>(m.cloud, o_.feature_radius_m);
      m.tree = std::make_shared<pcl::KdTreeFLANN<PointT>>();
      if (!m.fine->empty()) m.tree->setInputCloud(m.fine);
      models_.push_back(std::move(m));
    }
  }

  RegistrationResult Register(const std::vector<Eigen::Vector3f>& cluster) override {
    RegistrationResult best;
    best.message = models_.empty() ? "no template" : "too few points";
    const Cloud::Ptr source = Downsample(cluster, nullptr, o_.voxel_size_m);
    if (source->size() < 20 || models_.empty()) return best;
    EstimateNormals(source, o_.normal_radius_m);
    const Cloud::Ptr fine = Downsample(cluster, nullptr, o_.voxel_size_m / 2);  // ICP and scoring
    EstimateNormals(fine, o_.normal_radius_m);
    const auto source_features = Features<Feature>(source, o_.feature_radius_m);
    for (size_t k = 0; k < models_.size(); ++k) {
      const Model& m = models_[k];
      if (m.cloud->size() < 20 || m.fine->size() < 20) continue;
      Cloud aligned;
      std::srand(static_cast<unsigned>(o_.seed));  // PCL's sample consensus draws from rand()
      Eigen::Matrix4f guess;
      if (o_.alignment == 0) {
        pcl::SampleConsensusInitialAlignment<PointT, PointT, Feature> ia;
        ia.setMinSampleDistance(static_cast<float>(2 * o_.normal_radius_m));
        ia.setMaxCorrespondenceDistance(o_.ia_max_distance_m);
        ia.setMaximumIterations(o_.ia_iterations);
        ia.setInputSource(source);
        ia.setSourceFeatures(source_features);
        ia.setInputTarget(m.cloud);
        ia.setTargetFeatures(m.features);
        ia.align(aligned);
        guess = ia.getFinalTransformation();
      } else {
        pcl::SampleConsensusPrerejective<PointT, PointT, Feature> pr;
        pr.setMaximumIterations(20 * o_.ia_iterations);
        pr.setNumberOfSamples(3);
        pr.setCorrespondenceRandomness(5);
        pr.setSimilarityThreshold(0.85f);
        pr.setMaxCorrespondenceDistance(o_.ia_max_distance_m);
        pr.setInlierFraction(0.25f);
        pr.setInputSource(source);
        pr.setSourceFeatures(source_features);
        pr.setInputTarget(m.cloud);
        pr.setTargetFeatures(m.features);
        pr.align(aligned);
        guess = pr.getFinalTransformation();
      }
      Eigen::Matrix4f refined;
      if (o_.icp == 0) {
        pcl::IterativeClosestPoint<PointT, PointT> icp;
        refined = Icp(icp, fine, m.fine, guess);
      } else {
        pcl::IterativeClosestPointWithNormals<PointT, PointT> icp;
        refined = Icp(icp, fine, m.fine, guess);
      }
      // Fitness and inlier RMSE of the cluster against the template.
      int inliers = 0;
      double sq = 0;
      pcl::Indices nn(1);
      std::vector<float> d2(1);
      for (const auto& p : *fine) {
        PointT q;
        q.getVector3fMap() = (refined * p.getVector4fMap()).head<3>();
        if (m.tree->nearestKSearch(q, 1, nn, d2) == 1 && d2[0] <= o_.inlier_distance_m * o_.inlier_distance_m)
          ++inliers, sq += d2[0];
      }
      const double fitness = static_cast<double>(inliers) / fine->size();
      if (!best.success || fitness > best.fitness) {
        best.success = true;
        best.message.clear();
        best.template_index = static_cast<int>(k);
        best.fitness = fitness;
        best.inlier_rmse_m = inliers ? std::sqrt(sq / inliers) : 0;
        best.camera_from_object = Eigen::Isometry3d(refined.cast<double>()).inverse();
      }
    }
    return best;
  }

 private:
  struct Model {
    Cloud::Ptr cloud;  // at voxel_size_m: features and initial alignment
    Cloud::Ptr fine;   // at voxel_size_m / 2: ICP and scoring
    typename pcl::PointCloud<Feature>::Ptr features;
    std::shared_ptr<pcl::KdTreeFLANN<PointT>> tree;
  };

  template <class IcpT>
  Eigen::Matrix4f Icp(IcpT& icp, const Cloud::Ptr& source, const Cloud::Ptr& target, const Eigen::Matrix4f& guess) {
    icp.setInputSource(source);
    icp.setInputTarget(target);
    icp.setMaxCorrespondenceDistance(o_.icp_max_distance_m);
    icp.setMaximumIterations(o_.icp_iterations);
    icp.setTransformationEpsilon(1e-9);
    icp.setEuclideanFitnessEpsilon(1e-9);
    Cloud out;
    icp.align(out, guess);
    return icp.getFinalTransformation();
  }

  RegisterOptions o_;
  std::vector<Model> models_;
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
  RegisterOptions plane = fpfh;
  plane.icp = 1;
  AddVariant<Registrar, FeatureRegistrar<pcl::FPFHSignature33>>(
      registry, "register.fpfh_sacia_icp_plane", "FPFH, SAC-IA, point-to-plane ICP", plane);
}

}  // namespace kinsim::algorithms
