#pragma once
/// Task `nonrigid` (seed 001, Sec. 2.2): people tracked through a ten-Kinect rig by an embedded
/// deformation graph each. A tracker is started on each person's reference surface (world
/// frame, as the person stands in the first frame it is given), then every frame of the rig
/// moves the surfaces onto what the sensors see.
///
/// `nonrigid.unified` is Eq. 3: per frame the rig's depth maps near the tracked people are
/// fused into one signed distance field (the observation, part 2's volume), and each person's
/// graph (Sumner et al.'s, on the reference, by straight distance: built in the open pose it
/// joins no arm to the chest) is fitted to its zero set, each node started where the last two
/// frames' motion takes it unless staying put fits the field better there (a limb that stops or
/// turns back), with E_rot, E_reg, E_dns_pts, E_clr (Eq. 5: each vertex's chromaticity, learnt
/// where the vertex is first seen, against each Kinect's smoothed colour image where a joint
/// z-buffer of every tracked surface shows the vertex and the image's colour changes), E_insct
/// (Eq. 6: a person's own points farther than 10 cm apart in the reference, and the points of
/// two people, may not pass through each other) and a pull of the vertices beyond the field's
/// band onto the nearest observed surface; contacts, colour pairs and those targets are found
/// from the predicted pose before each fit (`rounds` of them).
///
/// Semi-static models (chairs, tables, a teapot: Eq. 1) move rigidly. Each round, each model's
/// R, T is fitted first to the same field from its constant-velocity prediction (E_dns_pts on
/// its points alone), then the people with E_insct against every model's surface as placed:
/// a block-coordinate pass over Eq. 3's unknowns, the well-observed rigid block before the
/// soft one, so a person yields to a chair rather than the chair to the person.

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "algorithms/frame.h"
#include "algorithms/fusion/tsdf.h"
#include "algorithms/nonrigid/deformation_graph.h"
#include "algorithms/registry.h"

namespace kinsim::algorithms {

/// A person's reference: vertices and outward unit normals, world frame (m), and per vertex
/// whether it is on the surface the sensors see (`observed`; empty: every vertex). A vertex
/// off it (a part's end inside its neighbour) is carried by the graph and fitted to nothing.
struct BodyReference {
  std::vector<Eigen::Vector3d> vertices, normals;
  std::vector<uint8_t> observed;
};

/// A semi-static model's reference: points on its surface with their outward unit normals,
/// world frame (m), as it stands in the first frame it is given.
struct RigidReference {
  std::vector<Eigen::Vector3d> points, normals;
};

class NonrigidTracker : public Algorithm {
 public:
  static constexpr const char* kTask = "nonrigid";
  /// Starts tracking `bodies` and the semi-static models `rigids` (their references at the next
  /// frame's pose); InputError on a body or model without vertices, normals or observed flags
  /// of another count, or a body with too few vertices for a graph.
  virtual void Start(const std::vector<BodyReference>& bodies, const std::vector<RigidReference>& rigids) = 0;
  /// Tracks one more body from the next frame on (its reference where it was at the last
  /// frame, moving `velocity` (m a frame) since), after the others (its index the next); the
  /// same InputErrors as Start.
  virtual void AddBody(const BodyReference& body, const Eigen::Vector3d& velocity = Eigen::Vector3d::Zero()) = 0;
  virtual int BodyCount() const = 0;
  /// Moves every body onto the rig's frame (each sensor's depth at its world_from_depth).
  virtual void Track(const RigFrame& rig) = 0;
  /// Body b's vertices as tracked, in its reference's order (world frame).
  virtual const std::vector<Eigen::Vector3d>& Vertices(int b) const = 0;
  /// Body b's deformation graph (its nodes' vertices index the reference).
  virtual const DeformationGraph& Graph(int b) const = 0;
  /// Model r's motion since its reference (world frame: p_now = rotation p_reference + translation).
  virtual const RigidMotion& Motion(int r) const = 0;
  /// Body b's outward vertex normals as tracked, and its graph's node transforms.
  virtual const std::vector<Eigen::Vector3d>& Normals(int b) const = 0;
  virtual const std::vector<NodeTransform>& Transforms(int b) const = 0;
  /// Model r's surface points and normals as placed.
  virtual const std::vector<Eigen::Vector3d>& ModelPoints(int r) const = 0;
  virtual const std::vector<Eigen::Vector3d>& ModelNormals(int r) const = 0;
  /// The last frame's observation: the rig's depth near the tracked objects, fused; null before
  /// the first frame.
  virtual const TsdfVolume* Observation() const = 0;
};

struct UnifiedOptions {
  TsdfOptions volume = [] {
    TsdfOptions v;
    v.voxel_m = 0.01, v.truncation_m = 0.03, v.max_weight = 16;
    v.sample_coverage = 0.5;  // reports/sweeps/nonrigid_observation.md
    return v;
  }();
  double margin_m = 0.25;        // depth pixels farther than this from every tracked body's box are not fused
  double node_spacing_m = 0.06;  // the graph's (a few hundred nodes on a person)
  double w_rot = 1, det_weight = 100, w_reg = 10, w_dns = 100;
  double w_insct = 100;          // E_insct's weight; 0 leaves the term out (.no_insct)
  /// E_clr (Eq. 5): each vertex's chromaticity, learnt where it is first seen, against each
  /// Kinect's colour image where the joint z-buffer of every tracked surface shows it; 0
  /// leaves the term out (.no_color).
  double w_clr = 30;             // reports/sweeps/nonrigid_color.md
  double color_blur_px = 1.5;     // the chromaticity images' Gaussian smoothing (sigma, px)
  double color_gradient = 0.005;  // a pair joins E_clr where the image's chromaticity changes at least this much a pixel
  double color_huber = 0.05;      // E_clr's Huber loss past this chromaticity difference
  bool point_to_plane = false;   // DynamicFusion's data term instead of E_dns_pts (nonrigid.point_to_plane)
  double match_m = 0.05;         // its correspondences' reach
  bool joint = true;             // E_insct between people and models too; off, each is tracked alone (nonrigid.separate)
  /// A vertex outside the observation's band is pulled (this weight) onto the nearest observed
  /// surface point within reach_m facing its way: the band alone gives no pull beyond 3 cm.
  double w_reach = 1, reach_m = 0.10;
  double self_radius_m = 0.10;   // a person's points nearer than this in the reference never intersect each other
  double contact_depth_m = 0.03; // how deep a contact is searched
  int rounds = 1;                // fits per frame, contacts and reach targets found anew before each (after the first,
                                 // only for a body with some): 3 cost twice the time for no gain on fold_arms_tune
  int iterations = 50;           // Levenberg-Marquardt iterations per fit
  double stay_ratio = 1;            // a node stays put when its vertices' data cost there is below this share of moving on's
  bool conjugate_gradients = true;  // each step by conjugate gradients (FitOptions)
  std::vector<ParamField> Fields();
  void Check() const;
};

void RegisterNonrigid(Registry& registry);

}  // namespace kinsim::algorithms
