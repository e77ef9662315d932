#pragma once
/// The embedded deformation graph of seed 001's non-rigid tracking (Sec. 2.2.1, Eq. 2; Sumner,
/// Schmid and Pauly 2007): nodes g_j sampled over a reference surface, each with an affine
/// A_j and a translation t_j; a vertex v moves to sum_j w_j (A_j (v - g_j) + g_j + t_j) over its
/// k nearest nodes. The energies (Eq. 3's first two terms) and a Levenberg-Marquardt fit on
/// Ceres with analytic Jacobians, here against given target points (the tracker's data terms
/// build on it).
///
/// Conventions: positions in metres; A_j column-major (as Eigen stores it); the weights of a
/// vertex sum to 1. Node neighbours are the nodes that share a vertex (Sumner et al.'s rule).

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/camera.h"

namespace kinsim::algorithms {

struct DeformationGraph {
  static constexpr int kNodesPerVertex = 4;
  std::vector<Eigen::Vector3d> nodes;            // g_j, on the reference surface
  std::vector<std::vector<int>> neighbours;      // per node, ascending
  std::vector<std::array<int, kNodesPerVertex>> vertex_nodes;  // per vertex; -1 past the nodes there are
  std::vector<std::array<double, kNodesPerVertex>> vertex_weights;
  std::vector<int> node_vertices;                // per node, the vertex it was sampled at
};

/// The share of the graph's edges (node pairs that are neighbours, each counted once) whose two
/// nodes were sampled on different parts (`vertex_part`, per vertex): seed 001's Fig. 4, where
/// a graph built on a reference with the arms folded joins arm and chest (4C) and one built in
/// the open pose does not (4E). 0 for a graph without edges; InputError on a part per vertex
/// missing.
double CrossPartEdgeShare(const DeformationGraph& graph, const std::vector<int>& vertex_part);

/// One node's transform; the identity leaves the surface where it is.
struct NodeTransform {
  Eigen::Matrix3d a = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

struct GraphOptions {
  double node_spacing_m = 0.05;  // no two nodes closer (greedy in vertex order)
  void Check() const;            // throws InputError naming the option out of range
};

/// Nodes over `vertices` (the first vertex farther than node_spacing_m from every node so far
/// becomes one), each vertex bound to its kNodesPerVertex nearest with Sumner et al.'s weights
/// (1 - d / d_max)^2, d_max the distance to the next nearest node, normalized to sum 1.
/// InputError on no vertex or on fewer than two nodes. Distances are straight here.
DeformationGraph BuildDeformationGraph(const std::vector<Eigen::Vector3d>& vertices, const GraphOptions& options = {});
/// The same with distances along the mesh's edges (Eq. 2's geodesic weights): each connected
/// component sampled on its own, and no vertex bound to a node it cannot reach, so that two
/// surfaces that touch without sharing triangles (an arm folded on a chest) move apart.
DeformationGraph BuildDeformationGraph(const std::vector<Eigen::Vector3d>& vertices, const std::vector<Eigen::Vector3i>& triangles,
                                       const GraphOptions& options = {});

/// Vertex `i` (at `v` in the reference) under `transforms`.
Eigen::Vector3d Deform(const DeformationGraph& graph, const std::vector<NodeTransform>& transforms, int i,
                       const Eigen::Vector3d& v);
/// Its normal `n` (unit) moved by the same blend of its nodes' A, renormalised (the contact
/// term's convention).
Eigen::Vector3d DeformNormal(const DeformationGraph& graph, const std::vector<NodeTransform>& transforms, int i,
                             const Eigen::Vector3d& n);

/// E_rot = sum_j ||A_j^T A_j - I||_F^2 + det_weight (det A_j - 1)^2.
double RotationEnergy(const std::vector<NodeTransform>& transforms, double det_weight);
/// E_reg = sum_j sum_{k in N(j)} ||A_j (g_k - g_j) + g_j + t_j - (g_k + t_k)||^2.
double RegularizationEnergy(const DeformationGraph& graph, const std::vector<NodeTransform>& transforms);

struct FitOptions {
  double w_rot = 1;         // E_rot's weight
  double det_weight = 100;  // c in E_rot
  double w_reg = 10;        // E_reg's weight
  double w_data = 100;      // the data term's, sum_i ||Deform(v_i) - target_i||^2 (Sumner et al.'s w_con)
  int iterations = 30;      // Levenberg-Marquardt iterations at most
  /// Each step solved by preconditioned conjugate gradients (inexact, ~6x faster on a
  /// person's graph) instead of a sparse Cholesky factor.
  bool conjugate_gradients = false;
  void Check() const;       // throws InputError naming the option out of range
};

struct FitReport {
  double initial_cost = 0, final_cost = 0;  // Ceres' 1/2 sum of squared residuals
  int iterations = 0;
  bool converged = false;
};

/// Fits `transforms` (warm start; resized to the nodes with identities when empty) so that each
/// reference vertex lands on its target (rows with a NaN target are left out).
FitReport FitToTargets(const DeformationGraph& graph, const std::vector<Eigen::Vector3d>& vertices,
                       const std::vector<Eigen::Vector3d>& targets, const FitOptions& options,
                       std::vector<NodeTransform>* transforms);

struct Contact;

/// One Kinect's colour as seed 001's E_clr (Eq. 5) compares it: each pixel's chromaticity (r
/// and g over r + g + b: the shading of a Lambertian surface under white light cancels),
/// smoothed, over a window of the colour image; the colour camera's intrinsics and pose.
struct ChromaImage {
  PinholeCamera camera;  // of the colour image the window is cut from
  Eigen::Isometry3d camera_from_world = Eigen::Isometry3d::Identity();
  int x0 = 0, y0 = 0, width = 0, height = 0;  // the window, in the image's pixels
  std::vector<Eigen::Vector2f> chroma;        // row-major over the window
  /// Bilinear at pixel (u, v) of the image (centres at integers) and its derivative in (u, v);
  /// false outside the window.
  bool Sample(double u, double v, Eigen::Vector2d* c, Eigen::Matrix2d* dc_duv) const;
};

/// E_clr's pairs: vertex `vertex` seen in image `image`, its reference chromaticity `chroma`.
struct ColorObservation {
  int vertex = 0, image = 0;
  Eigen::Vector2d chroma = Eigen::Vector2d::Zero();
};

/// More terms for a fit to a distance field. E_insct: each contact's vertex pushed onto the
/// contact's tangent plane while it intersects (FitApart's term), `weight` times; `normals`
/// are the reference's outward vertex normals; no contacts, no term. And each vertex with a
/// finite target pulled onto it (FitToTargets' term), `target_weight` times: the tracker's
/// reach beyond the field's band.
struct ExtraTerms {
  const std::vector<Eigen::Vector3d>* normals = nullptr;
  const std::vector<Contact>* contacts = nullptr;
  double weight = 0;
  const std::vector<Eigen::Vector3d>* targets = nullptr;
  double target_weight = 0;
  /// Per vertex, 0 where the field's term leaves it out (a vertex inside the body, carried by
  /// the graph alone); null: every vertex.
  const std::vector<uint8_t>* observed = nullptr;
  /// With the targets, a unit normal each: then each vertex is pulled onto its target's tangent
  /// plane (point-to-plane, as DynamicFusion's data term) rather than onto the point.
  const std::vector<Eigen::Vector3d>* target_normals = nullptr;
  /// The field's E_dns_pts term; off, the targets are the only data term.
  bool field = true;
  /// E_clr: each pair's vertex, projected into its image, against its reference chromaticity,
  /// `color_weight` times, under a Huber loss past `color_huber` (a chromaticity difference).
  const std::vector<ChromaImage>* images = nullptr;
  const std::vector<ColorObservation>* colors = nullptr;
  double color_weight = 0, color_huber = 0.05;
};

/// Fits `transforms` so that the reference vertices land on the zero set of `field` (E_dns_pts
/// of Eq. 3: sum_i D(Deform(v_i))^2, D trilinear in the fused observation); w_data weighs it.
/// With `extra`, E_insct and targets in the same problem (the unified tracker's fit).
FitReport FitToDistanceField(const DeformationGraph& graph, const std::vector<Eigen::Vector3d>& vertices,
                             const class TsdfVolume& field, const FitOptions& options, std::vector<NodeTransform>* transforms,
                             const ExtraTerms& extra = {});

/// Seed 001's intersection check and term (Eq. 6, Fig. 3) for a vertex at `v` with outward
/// normal `n` and its nearest point `other` (outward normal `other_normal`) on another surface:
/// they intersect when n . (v - other) > 0 and other_normal . (v - other) < 0, and then the term
/// is (other_normal . (v - other))^2, which pushes v out onto the other's tangent plane; else 0.
double IntersectionTerm(const Eigen::Vector3d& v, const Eigen::Vector3d& n, const Eigen::Vector3d& other,
                        const Eigen::Vector3d& other_normal);

/// A vertex of the deformed surface and its nearest point on another surface.
struct Contact {
  int vertex = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::UnitZ();  // the other's point, outward normal
};

/// For each of `points` (outward `normals`) its nearest of `others` within `reach` (the paper's
/// 15 cm), as contacts that intersect by IntersectionTerm's condition.
std::vector<Contact> FindContacts(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                                  const std::vector<Eigen::Vector3d>& others, const std::vector<Eigen::Vector3d>& other_normals,
                                  double reach = 0.15);

/// Each vertex's surface neighbourhood: the vertices within `radius` of it along the mesh's
/// edges (itself included), ascending, as compressed rows. Seed 001's self-contact rule (Eq. 6)
/// lets a surface intersect itself only between points farther apart along it than 10 cm, so
/// that the two sides of a crease (an elbow bent, a fold of cloth) do not push each other.
struct SurfaceNeighbourhoods {
  std::vector<int> start;     // per vertex, and one past the last: its range in `vertices`
  std::vector<int> vertices;
  bool Contains(int i, int j) const;  // whether j lies within i's neighbourhood
};
/// InputError on a triangle naming a vertex out of range or a radius < 0.
SurfaceNeighbourhoods GeodesicNeighbourhoods(const std::vector<Eigen::Vector3d>& vertices,
                                             const std::vector<Eigen::Vector3i>& triangles, double radius = 0.10);

/// The same by straight distance in the reference (vertices within `radius` of each other): for
/// a reference in the open pose, where no two body parts come near each other but at their
/// joints, and for meshes whose parts are not welded (the procedural human's capsules overlap
/// at the joints without sharing vertices). InputError on a radius < 0.
SurfaceNeighbourhoods EuclideanNeighbourhoods(const std::vector<Eigen::Vector3d>& vertices, double radius = 0.10);

/// A deformed surface's contacts with itself: for each of `points` (the surface's vertices,
/// deformed; outward `normals`) its nearest other vertex within `depth` outside its reference
/// neighbourhood (`near`, from the undeformed mesh: the topology does not change), kept when the
/// two intersect by IntersectionTerm's condition, the vertex lies within 60 degrees of the
/// other's inward normal, and their normals oppose (n . n' < 0): the nearest point outside a
/// neighbourhood need not be a closest point, on a convex part of one surface the condition
/// alone holds for any two points, and a thin part's far side has its near side behind its
/// tangent plane. `depth` (not the 15 cm search of contacts between surfaces) bounds how far a
/// tracked frame can sink into itself. InputError on mismatched sizes or depth <= 0.
/// `use`, when given, leaves out the points where it is 0 (neither searched from nor found).
std::vector<Contact> FindSelfContacts(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& normals,
                                      const SurfaceNeighbourhoods& near, double depth = 0.03,
                                      const std::vector<uint8_t>* use = nullptr);

/// Fits `transforms` with E_rot, E_reg and w_data times E_insct over `contacts` (each vertex
/// pushed onto its contact's tangent plane while it intersects; the contacts held fixed, as an
/// ICP step holds its correspondences). `normals`: the reference's outward vertex normals.
FitReport FitApart(const DeformationGraph& graph, const std::vector<Eigen::Vector3d>& vertices,
                   const std::vector<Eigen::Vector3d>& normals, const std::vector<Contact>& contacts, const FitOptions& options,
                   std::vector<NodeTransform>* transforms);

/// A semi-static model's rigid motion (Eq. 1): p -> rotation p + translation.
struct RigidMotion {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};

/// Fits `motion` (warm start) so that the model's `points` land on the zero set of `field`
/// (E_dns_pts for a rigid model; w_data weighs it, iterations bound it; the rotation a unit
/// quaternion on Ceres' manifold, the Jacobian analytic).
FitReport FitRigidToDistanceField(const std::vector<Eigen::Vector3d>& points, const class TsdfVolume& field,
                                  const FitOptions& options, RigidMotion* motion);

}  // namespace kinsim::algorithms
