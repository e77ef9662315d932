#pragma once
/// Skinned meshes: a joint hierarchy, bones that bind mesh vertices to joints, up to four bone
/// weights per vertex, and the joints' motion over time. A skinned object is posed by linear
/// blend skinning, in closed form at any time. Two sources make skins: mesh files with bones and
/// animations (through assimp) and the procedural human (sim/human.h).

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/mesh.h"

namespace kinsim::sim {

/// One joint's keyframes (animation time, s), each track interpolated linearly (slerp for
/// rotations) and clamped at its ends; an empty track keeps the joint's rest value.
struct JointTrack {
  std::vector<double> position_t;
  std::vector<Eigen::Vector3d> position;
  std::vector<double> rotation_t;
  std::vector<Eigen::Quaterniond> rotation;
  std::vector<double> scale_t;
  std::vector<Eigen::Vector3d> scale;
  bool empty() const { return position.empty() && rotation.empty() && scale.empty(); }
};

struct Joint {
  std::string name;
  int parent = -1;  // an earlier joint, or -1 for a root
  // parent_from_joint at rest (when the joint has no track): translation, rotation, scale.
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  JointTrack track;
};

/// Binds vertices to a joint: `offset` takes the mesh frame at the bind pose into the joint's.
struct Bone {
  int joint = 0;
  Eigen::Affine3d offset = Eigen::Affine3d::Identity();
};

/// A vertex's bones and weights (summing to 1; unused slots have weight 0).
struct Influence {
  std::array<uint16_t, 4> bone{};
  std::array<float, 4> weight{};
};

/// A joint pose: each joint's parent_from_joint rotation, for the procedural human's keyed poses.
struct KeyPose {
  double t = 0;  // animation time, s
  std::vector<Eigen::Quaterniond> rotation;  // per joint
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();  // joint 0's translation
  double wave = 0;  // weight of the waving forearm's swing in this pose, in [0, 1]
};

struct Skin {
  std::vector<Joint> joints;  // parents before children
  std::vector<Bone> bones;
  // Per mesh part, per vertex: the bind-pose position and normal (mesh frame) and the bones.
  std::vector<std::vector<Eigen::Vector3f>> bind_positions;
  std::vector<std::vector<Eigen::Vector3f>> bind_normals;
  std::vector<std::vector<Influence>> influences;
  /// Body-part names and each vertex's part ([mesh part][vertex] indexes part_names).
  std::vector<std::string> part_names;
  std::vector<std::vector<uint8_t>> vertex_part;

  // Time: animation time = t * speed + time_offset_s, wrapped over duration_s when `loop`
  // (file animations), clamped otherwise (keyed poses).
  double duration_s = 0;
  bool loop = true;
  double speed = 1.0;
  double time_offset_s = 0.0;
  /// object_from_mesh after skinning: the file's uniform scale (translations scale with it).
  double scale = 1.0;

  /// Keyed poses (procedural human) instead of joint tracks, in increasing time.
  std::vector<KeyPose> key_poses;
  int wave_joint = -1;           // the joint the wave swings (right elbow), -1 for none
  Eigen::Vector3d wave_axis = Eigen::Vector3d::UnitX();  // in that joint's parent frame
  double wave_hz = 1.5;
  double wave_amplitude_rad = 0.5;

  double AnimationTime(double t) const;
};

/// One skinned object's vertices at one time, per mesh part, in its object frame.
struct PosedMesh {
  std::vector<std::vector<Eigen::Vector3f>> positions;
  std::vector<std::vector<Eigen::Vector3f>> normals;
  std::vector<Eigen::Matrix<float, 3, 4>> bone_matrices;  // scratch: object_from_mesh per bone
  std::vector<Eigen::Affine3d> joint_world;             // scratch: object_from_joint per joint
};

/// object_from_joint of every joint at scene time t.
void JointTransforms(const Skin& skin, double t, std::vector<Eigen::Affine3d>* object_from_joint);

/// object_from_joint at the bind pose: each bone's joint where its offset puts it (the inverse),
/// every other joint at rest under its parent. Skinning there gives the bind-pose vertices.
void BindTransforms(const Skin& skin, std::vector<Eigen::Affine3d>* object_from_joint);

/// Linear blend skinning of `skin` with its joints at `object_from_joint` into `out` (resized
/// on first use; no allocation after). Normals are blended by the bones' linear parts and
/// renormalised.
void SkinVertices(const Skin& skin, const std::vector<Eigen::Affine3d>& object_from_joint, PosedMesh* out);

/// Poses `skin` at scene time t: JointTransforms, then SkinVertices.
void PoseSkin(const Skin& skin, double t, PosedMesh* out);

/// The mesh with `posed`'s vertices, for a skinned object's static stand-in.
Mesh WithVertices(const Mesh& topology, const PosedMesh& posed);

/// Reads a mesh file with its bones and one of its animations (by name; empty for the first)
/// through assimp. The mesh is returned posed at animation time 0 in `mesh`. Throws InputError
/// (without the file name) when the file has no bones, no such animation, or cannot be read.
Skin LoadSkinnedFile(const std::filesystem::path& file, double scale, const std::string& animation, Mesh* mesh);

}  // namespace kinsim::sim
