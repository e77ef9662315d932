#pragma once
/// Task family `fusion` (seed 001, Sec. 2.1 and 2.3): a truncated signed distance volume
/// (Curless and Levoy 1996) in hashed blocks of 8 x 8 x 8 voxels, with colour, and its surface
/// by marching cubes.
///
/// Conventions (where Open3D's users trip most):
/// - A depth map is integrated with `world_from_depth`, the pose that maps a point in the depth
///   camera's frame (OpenCV: x right, y down, z forward, m) to the world; its inverse is
///   Open3D's `extrinsic`. Depth is in metres along the optical axis, 0 = no return.
/// - A voxel's signed distance is projective, along the line of sight (Curless and Levoy's;
///   Open3D's and KinectFusion's too): the measured depth where its centre projects (the four
///   pixels around it interpolated when they lie within the truncation of each other, else the
///   nearest) minus the centre's depth, times the ray's length per unit of depth; positive in
///   front of the surface, divided by the truncation and clipped to [-1, 1]; voxels more than
///   the truncation behind the surface are left alone. Each update has weight 1; a voxel's
///   weight stops growing at `max_weight` (a running average of the last ~max_weight frames
///   after that).
/// - A pixel whose surface (the depth map's own normal, from the pixels 2 px away) is more than
///   `max_incidence_deg` from its ray counts `steep_weight`; the others 1.
/// - The volume spans +-2^19 voxels about the world origin (5 km at 1 cm; 20-bit voxel
///   coordinates in the mesh's edge keys): a camera that would see beyond is an input error.
/// - The surface is the zero crossing between voxel centres whose weights are all at least
///   `min_weight`: a cube of 8 centres with a lighter one gives no triangles.

#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/camera.h"
#include "core/image.h"

namespace kinsim::algorithms {

struct TsdfOptions {
  double voxel_m = 0.01;       // voxel edge (m)
  double truncation_m = 0.04;  // |signed distance| kept (m); at least one voxel
  double max_weight = 64;      // a voxel's weight cap (frames)
  double min_weight = 0.05;    // weight every corner of a marching cube needs for a surface
  double depth_max_m = 5;      // farther depth pixels are not integrated
  /// Pixels that see their surface at a steeper incidence (from the depth map's own normal)
  /// count `steep_weight` of an observation: there a projective distance is many times the
  /// true one, and its clipping at the truncation moves the zero crossing. Enough to carve free
  /// space and close a surface nothing else sees, too little to move one that a view from the
  /// front sees. 90 weighs every pixel alike.
  double max_incidence_deg = 75;
  double steep_weight = 0.05;  // in (0, 1]
  /// Sample's: the share of the trilinear weight at a point that its cell's observed corners
  /// must carry for a value there, in (0, 1]. 1 takes all eight; less interpolates over the
  /// observed ones alone, renormalised, where a sparse observation (the holes that ten
  /// Kinects' interfering patterns leave) observed only some.
  double sample_coverage = 1;
  void Check() const;          // throws InputError naming the option out of range
};

/// A triangle mesh with a colour per vertex (RGB in [0, 1]; 0.5 grey without colour input).
struct ColoredMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3f> colors;
  /// Per vertex: the weight of its edge's two voxels interpolated like the position (how many
  /// observations it rests on); empty where a mesh does not come from a volume.
  std::vector<float> weights;
  std::vector<Eigen::Vector3i> triangles;  // counter-clockwise seen from the front (+distance side)
};

class TsdfVolume {
 public:
  explicit TsdfVolume(const TsdfOptions& options = {});

  /// Fuses one depth map of `camera` at `world_from_depth`. `color`, if given, is registered
  /// to the depth image (same size) and averaged into the voxels like the distance. Not to be
  /// called from two threads at once; it runs on TBB's threads itself.
  void Integrate(const Image<float>& depth_m, const PinholeCamera& camera, const Eigen::Isometry3d& world_from_depth,
                 const Image<Rgb8>* color = nullptr);

  /// Fuses oriented points (world frame; unit outward `normals`; `colors` in [0, 1], or empty)
  /// as a splat each, for a surface that is no depth map (an observation warped into a
  /// reference): every voxel whose centre lies within the truncation of the point's tangent
  /// plane and within `radius_m` of its normal line takes the signed distance to that plane,
  /// weighted 1 - (its distance from the line / radius_m)^2, into the same running average
  /// and cap as Integrate. Serial, in the points' order. InputError on sizes that differ or a
  /// radius <= 0.
  void IntegratePoints(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
                       const std::vector<Eigen::Vector3f>& colors, double radius_m);

  /// The zero-distance surface by marching cubes: vertices on cube edges, shared between
  /// neighbouring cubes (a closed surface gives a closed mesh), ambiguous faces split so that
  /// the inside corners stay apart, vertex colour interpolated like the position.
  ColoredMesh ExtractMesh() const;

  /// The signed distance (m) and weight at the voxel whose centre is nearest `world`; weight 0
  /// where nothing was integrated.
  std::pair<float, float> At(const Eigen::Vector3d& world) const;

  /// The signed distance (m) at `world`, trilinear between the eight voxel centres around it,
  /// and its gradient (per m); false (outputs untouched) unless all eight were observed, or
  /// with sample_coverage < 1, unless the observed ones carry that share of the weight (then
  /// the trilinear blend of those alone, and its exact gradient).
  bool Sample(const Eigen::Vector3d& world, double* distance, Eigen::Vector3d* gradient) const;

  size_t BlockCount() const { return blocks_.size(); }
  const TsdfOptions& options() const { return o_; }

  static constexpr int kBlock = 8;  // voxels per block edge

 private:
  /// Sample's blend over the corners set in `observed` (a bit per corner) at cell fraction `f`.
  bool SampleObserved(const double* value, int observed, const Eigen::Vector3d& f, double* distance,
                      Eigen::Vector3d* gradient) const;
  struct Block {
    float tsdf[kBlock * kBlock * kBlock];    // in [-1, 1], units of the truncation
    float weight[kBlock * kBlock * kBlock];  // 0 = never observed
    float rgb[kBlock * kBlock * kBlock][3];
  };
  using Key = uint64_t;  // a block's integer coordinates, 21 bits each, offset
  static Key KeyOf(int bx, int by, int bz);
  /// The block of `key`, made (unobserved) when there is none yet.
  uint32_t Touch(Key key);
  static Eigen::Vector3i CoordsOf(Key key);
  const Block* Find(int bx, int by, int bz) const;

  TsdfOptions o_;
  std::vector<Block> blocks_;
  std::vector<Key> keys_;  // keys_[i] is blocks_[i]'s
  std::unordered_map<Key, uint32_t> index_;
  Image<uint8_t> steep_;  // the last frame's pixels beyond max_incidence_deg (reused)
  std::vector<float> ray_x_, ray_y_;  // each column's and row's ray slope (reused)
};

}  // namespace kinsim::algorithms
