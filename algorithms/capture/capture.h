#pragma once
/// Task `capture` (seed 001, Sec. 2.3): the whole capture system on a rig of Kinects. Per frame,
/// the paper's four steps:
/// 1. the rig's depth maps near the tracked objects fused into one observation, and
/// 2. the people and semi-static models tracked in it together (a NonrigidTracker, by name);
/// 3. every sensor's depth pixels segmented by correspondence with the tracked surfaces and the
///    static background: the candidates within delta (5 cm) of a pixel's point, scored by
///    distance, normal and colour agreement; an unmatched pixel takes a labelled neighbour's
///    label when it lies next to it on the surface; what stays unmatched and is large (in 3D,
///    over all sensors) is a new object;
/// 4. each person's segment deformed back into its reference by a backward graph made from the
///    forward one (each node as moved, projected onto the segment, dropped when farther than
///    delta; the forward edges between the kept ones) and fused there with colour, so that the
///    reference model fills in over the frames (marching cubes with colour).
///
/// With reference_frames, a new object seen that many frames running, no longer growing (whole
/// in view), becomes a person: its pixels fused are its reference, tracked and accumulated from the next
/// frame on (the paper waits for the open pose; this does not look at the pose).
///
/// Conventions: world frame, m; a label per depth pixel (kNoLabel, kBackgroundLabel, then the
/// tracked objects from kFirstTracked: the bodies Start was given, the semi-static models, the
/// bodies referenced since, then this frame's new objects).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "algorithms/buckets.h"
#include "algorithms/frame.h"
#include "algorithms/fusion/tsdf.h"
#include "algorithms/nonrigid/tracker.h"
#include "algorithms/registry.h"
#include "core/image.h"

namespace kinsim::algorithms {

constexpr uint16_t kNoLabel = 0;          // no depth, or matched to nothing
constexpr uint16_t kBackgroundLabel = 1;  // the static background
constexpr uint16_t kFirstTracked = 2;     // tracked object k is kFirstTracked + k

/// An object found in a frame where nothing tracked is: a large connected set of unmatched
/// depth pixels.
struct NewObject {
  uint16_t label = 0;  // its pixels' in Labels
  int pixels = 0;      // over every sensor
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::AlignedBox3d box;
};

struct SegmentOptions {
  double delta_m = 0.05;       // the paper's delta: a pixel's candidates lie within it (m) ...
  double noise_sigmas = 3;     // ... or within this many of Nguyen's axial sigma at its depth, if more (far pixels)
  double w_normal = 1;         // the normals' disagreement, (1 - cos) / 2, against (distance / delta)^2
  double w_color = 1;          // the chromaticities', squared over color_sigma^2 and capped at 1
  double color_sigma = 0.05;   // chromaticity (r, g, b over their sum) difference of a mismatch
  int grow_rings = 3;          // passes in which an unmatched pixel takes a labelled neighbour's label
  double grow_step_m = 0.02;   // ... if its point lies this near that neighbour's (m)
  double new_cell_m = 0.05;    // the cells that join unmatched points into components (m), ...
  int new_cell_pixels = 10;    // ... those with this many pixels: scattered outliers (interference) join none
  int new_min_pixels = 800;    // a smaller component is no new object
  double new_min_extent_m = 0.3;  // nor one whose box is smaller on every side (m)
  std::vector<ParamField> Fields();
};

/// A depth pixel's candidate radius at depth z (m): SegmentOptions' delta, or noise_sigmas of
/// the Kinect's axial noise there (Nguyen et al. 2012: 0.0012 + 0.0019 (z - 0.4)^2 m), if more.
float CandidateRadius(const SegmentOptions& options, float z);

/// The surfaces a frame's pixels are matched against: points with outward unit normals, a
/// label each, and a chromaticity each (negative: unknown).
class SurfaceMatcher {
 public:
  void Build(const std::vector<Eigen::Vector3f>& points, std::vector<Eigen::Vector3f> normals, std::vector<uint16_t> labels,
             const SegmentOptions& options);
  /// The candidate within `radius` of `p` with the least cost ((distance / radius)^2, then the
  /// normal `n`'s agreement unless it is zero, then the chromaticity's where both are known),
  /// or -1.
  int Match(const Eigen::Vector3f& p, float radius, const Eigen::Vector3f& n, const Eigen::Vector3f& chroma,
            const std::vector<Eigen::Vector3f>& point_chroma) const;
  uint16_t label(int i) const { return labels_[i]; }

 private:
  SegmentOptions o_;
  BucketGrid grid_;
  std::vector<Eigen::Vector3f> normals_;
  std::vector<uint16_t> labels_;
};

/// A backward deformation graph (Sec. 2.3): per kept node of the forward graph, where it lies
/// on the observation, and the forward edges between kept nodes.
struct BackwardGraph {
  std::vector<int> forward;                   // per node, its forward node
  std::vector<Eigen::Vector3f> positions;     // on the observation
  std::vector<std::vector<int>> neighbours;   // per node (backward indices), ascending
};

/// `graph`'s nodes moved by `transforms` (g_j + t_j), each projected onto the nearest point of
/// `observed` (a grid over the person's segment), dropped when that is farther than delta_m.
BackwardGraph BuildBackwardGraph(const DeformationGraph& graph, const std::vector<NodeTransform>& transforms,
                                 const BucketGrid& observed, double delta_m);

/// Takes observed points back into the reference (`graph` must outlive it): each point's nearest backward node within
/// reach and that node's neighbours (the kNodesPerVertex nearest of them, Sumner et al.'s
/// weights) blend the exact inverses of their forward nodes' maps,
/// p -> g_j + A_j^-1 (p - g_j - t_j), and the normal by A_j^-1 (the forward graph moves
/// normals by A_j), renormalised.
class BackwardWarp {
 public:
  BackwardWarp(const DeformationGraph& graph, const std::vector<NodeTransform>& transforms, BackwardGraph backward,
               double reach_m);
  /// False (outputs untouched) when no backward node lies within reach of p.
  bool Warp(const Eigen::Vector3f& p, const Eigen::Vector3f& n, Eigen::Vector3f* reference, Eigen::Vector3f* normal) const;
  /// The same for a point that corresponds to reference vertex `vertex` of the graph: its own
  /// forward nodes and weights blend, those the backward graph kept, renormalised (a point on
  /// an arm folded over the chest then goes back with the arm); Warp above when it kept none.
  bool WarpAs(int vertex, const Eigen::Vector3f& p, const Eigen::Vector3f& n, Eigen::Vector3f* reference,
              Eigen::Vector3f* normal) const;
  const BackwardGraph& graph() const { return backward_; }

 private:
  /// The blend of backward nodes `nodes` (weights summing to `sum`) at p.
  bool Blend(const int* nodes, const float* weights, int count, float sum, const Eigen::Vector3f& p, const Eigen::Vector3f& n,
             Eigen::Vector3f* reference, Eigen::Vector3f* normal) const;
  const DeformationGraph& graph_;
  BackwardGraph backward_;
  std::vector<int> kept_;                      // per forward node, its backward node or -1
  std::vector<Eigen::Matrix3f> inverse_;       // per backward node, A_j^-1
  std::vector<Eigen::Vector3f> origin_, moved_;  // g_j, g_j + t_j
  BucketGrid nodes_;
  float reach2_;
};

class Capture : public Algorithm {
 public:
  static constexpr const char* kTask = "capture";
  /// Starts on the people and semi-static models (NonrigidTracker::Start) before the static
  /// `background` (points with outward normals, world frame).
  virtual void Start(const std::vector<BodyReference>& bodies, const std::vector<RigidReference>& rigids,
                     const RigidReference& background) = 0;
  /// One frame of the rig: fuse, track, segment, accumulate.
  virtual void Frame(const RigFrame& rig) = 0;
  virtual const NonrigidTracker& Tracker() const = 0;
  /// Sensor k's segmentation of the last frame, a label per depth pixel.
  virtual const Image<uint16_t>& Labels(int sensor) const = 0;
  /// The last frame's new objects.
  virtual const std::vector<NewObject>& NewObjects() const = 0;
  /// The bodies: those Start was given, then each new person referenced since; body b's label.
  virtual int BodyCount() const = 0;
  virtual uint16_t BodyLabel(int b) const = 0;
  /// Body b's reference model as accumulated (its reference's frame), with colour.
  virtual ColoredMesh Model(int b) const = 0;
  /// Body b's segment of the last frame alone, fused the same way (world frame): the
  /// single-frame model that accumulation is measured against.
  virtual ColoredMesh FrameModel(int b) const = 0;
};

struct DouFuchsOptions {
  std::string tracker = "nonrigid.unified";  // the NonrigidTracker variant of step 2
  /// Its options set otherwise than the variant's, "OPTION=VALUE,..." (kinsim's --set reaches
  /// the capture's options, not those of the tracker inside it).
  std::string tracker_options;
  Params TrackerParams() const;  // tracker_options parsed; InputError on an item without OPTION=VALUE
  SegmentOptions segment;
  TsdfOptions model = [] {
    TsdfOptions v;
    v.voxel_m = 0.01, v.truncation_m = 0.02, v.max_weight = 1000;
    v.min_weight = 4;  // splat weight (about points): the single-frame model's best (reports/sweeps/capture_models.md)
    return v;
  }();
  double splat_radius_m = 0.015;  // each point's splat about its normal line (m)
  double warp_reach_m = 0.15;     // how far a point looks for its nearest backward node (m)
  /// A new object seen this many frames running becomes a body (0: never) ... Off by default:
  /// on person_enters (ten interfering Kinects, the visitor walking in) the visitor's pixels
  /// then agree less with the label showing them (IoU 0.76 against 0.90 left a new object);
  /// with ideal depth and a visitor standing it gains (0.97 to 0.996, capture_test).
  int reference_frames = 0;
  double reference_growth = 0.1;  // ... once its pixels grew by at most this share since the last frame (whole in view)
  /// A segment's point farther than this from the fused observation's zero set (its signed
  /// distance there over the gradient's length) is an outlier and not fused; the others are
  /// moved onto it, as the paper fuses the fused surface rather than each map's pixels.
  double max_offset_m = 0.02;     // reports/sweeps/capture_models.md
  /// A point matched to a tracked vertex farther than this from its tangent plane shows where
  /// the tracking is off (the reference is a fused scan: its details are below this); it is not
  /// accumulated, since it would go back to the wrong place.
  double max_residual_m = 0.0025;  // reports/sweeps/capture_models.md
  std::vector<ParamField> Fields();
  void Check() const;
};

void RegisterCapture(Registry& registry);

}  // namespace kinsim::algorithms
