#pragma once
/// Scenarios: DESIGN.md's YAML format (version 1), loaded and validated whole, meshes included.
/// A loaded Scenario is complete: rendering it cannot fail on bad input.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "sim/kinect.h"
#include "sim/human.h"
#include "sim/mesh.h"
#include "sim/skin.h"

namespace kinsim::sim {

enum class ObjectClass { kBackground, kStationary, kDynamic, kHuman };
const char* ToString(ObjectClass c);

struct Material {
  Eigen::Vector3f color{0.7f, 0.7f, 0.7f};  // diffuse RGB in [0, 1]
  bool color_given = false;                 // set when the scenario names a colour
  float ir_reflectance = 0.8f;              // IR albedo in [0, 1]
  /// Ground truth: the object's pixels are skin in the colour camera's skin mask (a face, a
  /// hand, or a sofa the skin detectors must not take for one is `skin: false` whatever its colour).
  /// A human with `clothes` is skin where its `skin` region is, whatever this says.
  bool skin = false;
};

struct ShapeSpec {
  enum class Kind { kBox, kSphere, kCylinder, kPlane, kMesh, kCheckerboard, kSkinned, kHuman };
  Kind kind = Kind::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Ones();  // box: full extents (m); plane, checkerboard: x, y
  double radius = 0;                              // sphere, cylinder (m)
  double height = 0;                              // cylinder (m)
  std::filesystem::path mesh_file;                // mesh, skinned: resolved path
  std::string mesh_file_as_written;               // mesh, skinned: as in the YAML
  double scale = 1.0;                             // mesh, skinned: uniform scale
  Checkerboard board;                             // checkerboard: squares and their size
  std::string animation;                          // skinned: the file's animation (empty: its first)
  double speed = 1.0;                             // skinned: animation time per scene second
  double time_offset = 0.0;                       // skinned: animation time at t = 0 (s)
  HumanSpec human;                                // human: body and keyed poses
};
const char* ToString(ShapeSpec::Kind k);

struct Keyframe {
  double t = 0;  // s
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};

/// Free flight under gravity along -z with bounces on the floor plane z = floor_z.
struct Ballistic {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // at t = 0, m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // at t = 0, m/s
  double restitution = 0.7;                            // bounce speed ratio in [0, 1]
  double gravity = 9.81;                               // m/s^2, > 0
  double floor_z = 0.0;                                // height of the floor plane, m
};

/// One episode of a sine swing (a waving arm): within [start_s, stop_s] the object turns by
/// theta(t) = amplitude sin(2 pi f (t - start_s) + phase) about `axis` through `pivot` and moves
/// by translation_m sin(the same), both in the object's frame at its pose; outside its episode a
/// swing holds its value at the nearer end.
struct Swing {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();     // unit, object frame
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();     // object frame, m
  double amplitude_deg = 0, frequency_hz = 1, phase_deg = 0;
  double start_s = 0, stop_s = 1e9;
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();  // its amplitude, object frame
  double Sine(double t) const;  // sin(2 pi f (t - start) + phase), t clamped to the episode
};

struct Motion {
  enum class Kind { kStatic, kKeyframes, kBallistic, kOscillate };
  Kind kind = Kind::kStatic;
  std::vector<Keyframe> keyframes;  // strictly increasing t
  Ballistic ballistic;
  std::vector<Swing> swings;        // oscillate: composed in order about the object's pose
};

struct ObjectSpec {
  std::string name;
  /// What the object is, the same across scenes (`identity: big_sofa`): the label a person
  /// teaching a robot gives it (seed 002's recognition). Defaults to the name.
  std::string identity;
  ObjectClass object_class = ObjectClass::kBackground;
  ShapeSpec shape;
  std::shared_ptr<const Mesh> mesh;  // object frame; a skinned object's as posed at t = 0
  std::shared_ptr<const Skin> skin;  // skinned and human shapes: how the mesh deforms; else null
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // world_from_object when static
  Material material;
  /// Per mesh part, per vertex, whether it is skin in the ground truth (a dressed human's `skin`
  /// region); empty: every vertex is `material.skin`.
  std::vector<std::vector<uint8_t>> skin_vertices;
  Motion motion;
  /// `parent: <object>`: the index of an earlier object whose frame this one's pose and motion
  /// are given in (world_from_object = the parent's world_from_object x its own), -1 for none.
  /// A chain of them makes joints: an upper arm, a forearm and a hand each swinging from the last.
  int parent = -1;
  bool is_template = false;
  /// Height of the object's origin above its lowest point under `pose`'s rotation (m);
  /// ballistic bounces happen when the lowest point reaches the floor.
  double contact_height = 0;
};

/// What the algorithms are told of a sensor's pose, per frame: the true pose off by a
/// rotation of rotation_deg about a random axis and a translation of translation_m in a random
/// direction (drawn from the run's seed), as imperfect tracking or extrinsics give it.
struct PoseError {
  double rotation_deg = 0;
  double translation_m = 0;
};

/// What the accelerometer tells the algorithms of gravity (RgbdFrame::down). A Kinect v1's
/// reads to about a degree, and a given device is always off the same way (Microsoft, Kinect
/// for Windows SDK 1.8, "Accelerometer": "a lower limit of 1 degree accuracy", and up to 3
/// degrees of drift over the operating temperature range, the same for a given sensor): a fixed
/// tilt of bias_deg about a horizontal axis of the device drawn from its device_seed, and per
/// frame a tilt about its x and z axes of noise_deg standard deviation each (about two counts of
/// its 12-bit, 2 g range; our assumption). `accelerometer: exact` (both 0) is the best case.
struct Accelerometer {
  double bias_deg = 1.0;
  double noise_deg = 0.1;
  bool exact() const { return bias_deg == 0 && noise_deg == 0; }
};

struct SensorSpec {
  std::string name;
  std::string model = "kinect_v1";
  std::string noise = "statistical";  // ideal | statistical | speckle
  Eigen::Isometry3d world_from_depth = Eigen::Isometry3d::Identity();  // IR camera pose (static)
  Motion motion;  // static, or keyframes (a handheld sensor); the pose of frame i is in FrameTruth
  PoseError pose_error;
  Accelerometer accelerometer;
  KinectParams params;
};

struct Light {
  Eigen::Vector3d direction{0, 0, -1};  // direction the light travels, world frame, unit
  double intensity = 0.8;               // >= 0
  Eigen::Vector3d color = Eigen::Vector3d::Ones();  // RGB tint in [0, 1], multiplies the intensity
};

struct Scenario {
  std::string name;
  std::string description;
  uint64_t seed = 0;
  int frames = 1;
  double fps = 30.0;
  std::vector<SensorSpec> sensors;
  std::vector<ObjectSpec> objects;  // label of objects[i] is i + 1
  std::vector<Light> lights;        // empty: a head light along each camera's axis
  double ambient = 0.3;             // ambient light in [0, 1]
  Eigen::Vector3d ambient_color = Eigen::Vector3d::Ones();  // its RGB tint in [0, 1]
  /// `light_level: high | normal | low | <factor>`: every light and the ambient scaled by it (the
  /// seed-002 paper's H and L: 2 saturates bright surfaces, 0.3 is a dim room), 1 for normal.
  double light_level = 1.0;
  /// `waved_over: <identity>`: the object a person shows by waving over it (seed 002's
  /// figure-ground truth: every object of that identity), empty for none.
  std::string waved_over;
  /// The tasks the harness scores here (empty: every task it has ground truth for).
  std::vector<std::string> tasks;
  /// Registration: new random poses per template object, scored besides the scene's objects.
  int random_poses = 0;
  /// How seed 000's template database is captured from each `template: true` object: `sensor`
  /// through the first sensor's noise model and parameters (its bias calibrated away), with
  /// normals estimated from the captured points, as a user's own captures are; `ideal` renders
  /// exact depth with the mesh's own normals (the best case).
  std::string template_capture = "sensor";
  /// How each sensor's depth is corrected before algorithms see it: empty for not at all, else
  /// the `calib` variant (without its prefix: global_linear, global_quadratic,
  /// regional_quadratic) fitted on the device's own wall captures (seed 001, Sec. 3.1).
  std::string depth_calibration;
  std::filesystem::path file;       // where it was read from
  std::string yaml;                 // the file's text

  /// The instance label of an object name, or 0 when there is none.
  uint16_t LabelOf(const std::string& object_name) const;
  /// Whether any object has skin in the ground truth (then frames carry a skin mask).
  bool HasSkin() const;
  /// Whether object o moves: its own motion, its skinning, or a moving parent's.
  bool Moves(int o) const;
};

struct LoadOptions {
  /// Directories mesh paths may resolve into besides the scenario file's own directory.
  std::vector<std::filesystem::path> extra_roots;
};

/// Reads and validates a scenario file and its meshes. Throws InputError with one line naming
/// the file, the key path (objects[2].shape.mesh.file) and the offending value.
Scenario LoadScenario(const std::filesystem::path& file, const LoadOptions& options = {});

/// As LoadScenario, from text; `file` names it in errors and anchors relative mesh paths.
Scenario ParseScenario(const std::string& yaml,
                       const std::filesystem::path& file,
                       const LoadOptions& options = {});

}  // namespace kinsim::sim
