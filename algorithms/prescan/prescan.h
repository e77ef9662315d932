#pragma once
/// Task `prescan` (seed 001, Sec. 2.3, step 1): the pre-scanned model of the room. A moving
/// Kinect's frames are fused (fusion.tsdf's volume) and meshed; the room frame is found as the
/// six planes of a box (floor, ceiling, four walls) and the vertices near them are labelled
/// room; the rest splits into connected components, the furniture. A component that stays
/// within room_distance_m of the planes is the room's noise, unless it lies within
/// join_distance_m of one that leaves (hysteresis); those that leave join across such gaps;
/// the large ones are the furniture, a fragment near one joins it, one near none is dropped.
/// Labelling each component static or semi-static is the paper's manual step: the harness
/// does it from the scenario.

#include <vector>

#include <Eigen/Core>

#include "algorithms/frame.h"
#include "algorithms/fusion/tsdf.h"
#include "algorithms/registry.h"

namespace kinsim::algorithms {

/// The pre-scan's result.
struct RoomModel {
  ColoredMesh mesh;  // the fused pre-scan, world frame
  /// Per vertex: kRoomPart (the room frame), a component 1..components, or kDroppedPart (a
  /// fragment smaller than min_component_vertices).
  std::vector<int> part;
  int components = 0;
  /// The room's planes (n, d), n . p + d = 0 with n unit and pointing into the room: the floor,
  /// the ceiling, then the walls; fewer when some were not found.
  std::vector<Eigen::Vector4d> planes;
  static constexpr int kRoomPart = 0, kDroppedPart = -1;
};

class RoomScanner : public Algorithm {
 public:
  static constexpr const char* kTask = "prescan";
  /// Fuses one frame of the pre-scan (its depth at its world_from_depth, its colour; its
  /// accelerometer gives the world's up).
  virtual void AddFrame(const RgbdFrame& frame) = 0;
  /// Meshes what was fused, finds the room and splits the furniture.
  virtual RoomModel Finish() = 0;
};

struct RoomScanOptions {
  TsdfOptions volume;
  double max_tilt_deg = 10;           // a horizontal or vertical surface's normal, off up or level (deg)
  double plane_bin_m = 0.02;          // the histograms of heights and wall positions (m)
  double min_plane_share = 0.2;       // a room plane's bin holds at least this share of the fullest one's
  /// The planes are found on the vertices resting on this much weight (frames): where the
  /// noise averaged down, not the fringe of single far views.
  double plane_min_weight = 3;
  /// Vertices this close to a room plane (or beyond it) are the room frame (m), whatever they
  /// touch; those out to room_distance_m are the room frame unless a piece of furniture
  /// reaches them through the mesh (a lamp's base, a chair's feet): hysteresis on the distance.
  /// The outer band takes in the far walls' noise (per frame sigma 4.6 cm at 4 m), and with it
  /// anything flatter than 10 cm on the floor or a wall.
  double room_core_m = 0.015;
  double room_distance_m = 0.1;
  int min_component_vertices = 1000;  // smaller components are fragments (0.1 m^2 at 1 cm voxels)
  /// Pieces this close are one: a thin part the fusion broke, where noise wider than the part
  /// left a hole (a lamp's pole); the truncation.
  double join_distance_m = 0.04;
  double merge_distance_m = 0.05;     // a fragment this close to a piece of furniture joins it, else is dropped
  std::vector<ParamField> Fields();
  void Check() const;  // throws InputError naming the option out of range
};

/// The room's planes (RoomModel::planes' order and orientation) in a mesh with vertex normals:
/// horizontal surfaces (normal within max_tilt_deg of `up`) give the floor (the lowest bin of
/// heights facing up with min_plane_share of the fullest) and the ceiling (the highest facing
/// down); vertical ones give the walls' two directions (the fullest direction of their normals,
/// modulo 90 degrees) and on each the outermost bins facing in. Each plane is then fitted by
/// least squares to the vertices within a bin of it whose normal agrees.
std::vector<Eigen::Vector4d> FindRoomPlanes(const std::vector<Eigen::Vector3f>& vertices,
                                            const std::vector<Eigen::Vector3f>& normals, const Eigen::Vector3d& up,
                                            const RoomScanOptions& options);

/// The room frame and the furniture of `m`'s mesh given its planes: sets `m->part` and
/// `m->components` (the header's rules, with `options`' distances and sizes).
void SplitRoom(const RoomScanOptions& options, RoomModel* m);

void RegisterPrescan(Registry& registry);

}  // namespace kinsim::algorithms
