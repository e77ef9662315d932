#pragma once
/// The residual blocks of the deformation fit (deformation_graph.h), each with its analytic
/// Jacobian, for Ceres problems built elsewhere (the tracker's) and for the gradient check.

#include <memory>
#include <vector>

#include <ceres/cost_function.h>
#include <Eigen/Core>

#include "algorithms/fusion/tsdf.h"
#include "algorithms/nonrigid/deformation_graph.h"

namespace kinsim::algorithms::deformation {

/// E_rot of one A (one block of 9, column-major): 7 residuals, times sqrt(w).
std::unique_ptr<ceres::CostFunction> RotationCost(double w, double det_weight);
/// E_reg of the edge j -> k (blocks A_j, t_j, t_k): 3 residuals, times sqrt(w).
std::unique_ptr<ceres::CostFunction> RegularizationCost(double w, const Eigen::Vector3d& gj, const Eigen::Vector3d& gk);
/// Vertex `vertex` (at `v`) against `target` (blocks A_j, t_j of each of its nodes in order,
/// TargetBlocks): 3 residuals, times sqrt(w).
std::unique_ptr<ceres::CostFunction> TargetCost(double w, const DeformationGraph& graph, int vertex, const Eigen::Vector3d& v,
                                                const Eigen::Vector3d& target);
/// The same onto the plane through `q` with unit normal `n`: 1 residual, sqrt(w) n . (Deform(v) - q).
std::unique_ptr<ceres::CostFunction> PlaneCost(double w, const DeformationGraph& graph, int vertex, const Eigen::Vector3d& v,
                                               const Eigen::Vector3d& q, const Eigen::Vector3d& n);
std::vector<double*> TargetBlocks(const DeformationGraph& graph, int vertex, std::vector<NodeTransform>* transforms);
/// Vertex `vertex` (at `v`) against the signed distance field `field`: 1 residual, sqrt(w)
/// D(Deform(v)), the truncation with no pull where the field has no value (blocks as
/// TargetCost's).
std::unique_ptr<ceres::CostFunction> DistanceCost(double w, const DeformationGraph& graph, int vertex, const Eigen::Vector3d& v,
                                                  const TsdfVolume& field);

/// E_clr of vertex `vertex` (at `v`) seen in `image` against its reference chromaticity `chroma`:
/// 2 residuals, sqrt(w) (C(pi(Deform(v))) - chroma), none (zeros) where it projects outside the
/// image's window or behind its camera (blocks as TargetCost's).
std::unique_ptr<ceres::CostFunction> ColorCost(double w, const DeformationGraph& graph, int vertex, const Eigen::Vector3d& v,
                                               const ChromaImage& image, const Eigen::Vector2d& chroma);

/// A rigid model's point `p` against `field` (blocks: the rotation's quaternion coefficients in
/// Eigen's order x, y, z, w, and the translation): 1 residual, sqrt(w) D(R p + t).
std::unique_ptr<ceres::CostFunction> RigidDistanceCost(double w, const Eigen::Vector3d& p, const TsdfVolume& field);

}  // namespace kinsim::algorithms::deformation
