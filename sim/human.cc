#include "sim/human.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/check.h"

namespace kinsim::sim {
namespace {

// Joints in units of the height H, relative to the parent, at the bind pose (`open`): segment
// lengths and heights after Drillis and Contini (1966) as tabulated by Winter (2009): hip 0.53 H,
// knee 0.285 H, ankle 0.039 H, shoulder 0.818 H, upper arm 0.186 H, forearm 0.146 H.
struct JointDef {
  const char* name;
  int parent;
  double x, y, z;
};
constexpr JointDef kJoints[] = {
    {"pelvis", -1, 0, 0, 0.56},   {"spine", 0, 0, 0, 0.06},       {"chest", 1, 0, 0, 0.13},
    {"neck", 2, 0, 0, 0.07},      {"head", 3, 0, 0, 0.05},        {"l_shoulder", 2, 0, 0.10, 0.065},
    {"l_elbow", 5, 0, 0.186, 0},  {"l_wrist", 6, 0, 0.146, 0},    {"r_shoulder", 2, 0, -0.10, 0.065},
    {"r_elbow", 8, 0, -0.186, 0}, {"r_wrist", 9, 0, -0.146, 0},   {"l_hip", 0, 0, 0.055, -0.03},
    {"l_knee", 11, 0, 0, -0.245}, {"l_ankle", 12, 0, 0, -0.246},  {"r_hip", 0, 0, -0.055, -0.03},
    {"r_knee", 14, 0, 0, -0.245}, {"r_ankle", 15, 0, 0, -0.246},
};
constexpr int kNumJoints = sizeof(kJoints) / sizeof(kJoints[0]);
enum : int { kPelvis, kSpine, kChest, kNeck, kHead, kLShoulder, kLElbow, kLWrist, kRShoulder, kRElbow, kRWrist,
             kLHip, kLKnee, kLAnkle, kRHip, kRKnee, kRAnkle };

// One capsule per joint (the part it carries): its axis from a to b relative to the joint and
// its radius, in units of H.
struct CapsuleDef {
  const char* part;
  double ax, ay, az, bx, by, bz, r;
};
constexpr CapsuleDef kCapsules[kNumJoints] = {
    {"pelvis", 0, -0.04, 0, 0, 0.04, 0, 0.06},
    {"abdomen", 0, 0, 0, 0, 0, 0.13, 0.055},
    {"chest", 0, -0.05, 0.04, 0, 0.05, 0.04, 0.065},
    {"neck", 0, 0, 0, 0, 0, 0.05, 0.028},
    {"head", 0, 0, 0.04, 0, 0, 0.075, 0.055},
    {"l_upper_arm", 0, 0, 0, 0, 0.186, 0, 0.028},
    {"l_forearm", 0, 0, 0, 0, 0.146, 0, 0.022},
    {"l_hand", 0, 0, 0, 0, 0.075, 0, 0.018},
    {"r_upper_arm", 0, 0, 0, 0, -0.186, 0, 0.028},
    {"r_forearm", 0, 0, 0, 0, -0.146, 0, 0.022},
    {"r_hand", 0, 0, 0, 0, -0.075, 0, 0.018},
    {"l_thigh", 0, 0, 0, 0, 0, -0.245, 0.048},
    {"l_shin", 0, 0, 0, 0, 0, -0.246, 0.032},
    {"l_foot", -0.02, 0, -0.017, 0.11, 0, -0.017, 0.022},
    {"r_thigh", 0, 0, 0, 0, 0, -0.245, 0.048},
    {"r_shin", 0, 0, 0, 0, 0, -0.246, 0.032},
    {"r_foot", -0.02, 0, -0.017, 0.11, 0, -0.017, 0.022},
};

constexpr int kAround = 12;       // vertices per ring
constexpr int kCapRings = 5;      // latitude steps per hemisphere
constexpr double kRingStep = 0.03;  // m between cylinder rings
constexpr double kBlendH = 0.03;  // skinning blend width, in units of H

/// Appends a closed capsule (axis a -> b, radius r) to `part`, labelling its vertices `label`.
void AddCapsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, uint8_t label, MeshPart* part,
                std::vector<uint8_t>* labels) {
  const Eigen::Vector3d axis = b - a;
  const double length = axis.norm();
  const Eigen::Vector3d e = length > 0 ? Eigen::Vector3d(axis / length) : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d u = e.unitOrthogonal(), v = e.cross(u);
  struct Ring {
    Eigen::Vector3d centre;
    double radius, axial;  // ring radius; the normal's component along e
  };
  std::vector<Ring> rings;
  for (int i = 1; i < kCapRings; ++i) {
    const double phi = -M_PI / 2 + i * (M_PI / 2) / kCapRings;
    rings.push_back({a + r * std::sin(phi) * e, r * std::cos(phi), std::sin(phi)});
  }
  const int steps = std::max(1, static_cast<int>(std::ceil(length / kRingStep)));
  for (int i = 0; i <= steps; ++i) rings.push_back({a + (length * i / steps) * e, r, 0.0});
  for (int i = 1; i < kCapRings; ++i) {
    const double phi = i * (M_PI / 2) / kCapRings;
    rings.push_back({b + r * std::sin(phi) * e, r * std::cos(phi), std::sin(phi)});
  }
  auto add = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    part->positions.push_back(p.cast<float>());
    part->normals.push_back(n.normalized().cast<float>());
    labels->push_back(label);
    return static_cast<uint32_t>(part->positions.size() - 1);
  };
  const uint32_t south = add(a - r * e, -e);
  const uint32_t first = static_cast<uint32_t>(part->positions.size());
  for (const Ring& ring : rings)
    for (int j = 0; j < kAround; ++j) {
      const double th = 2 * M_PI * j / kAround;
      const Eigen::Vector3d radial = std::cos(th) * u + std::sin(th) * v;
      add(ring.centre + ring.radius * radial, std::sqrt(1 - ring.axial * ring.axial) * radial + ring.axial * e);
    }
  const uint32_t north = add(b + r * e, e);
  using Tri = Eigen::Matrix<uint32_t, 3, 1>;
  auto at = [&](size_t ring, int j) { return first + static_cast<uint32_t>(ring * kAround + (j % kAround)); };
  for (int j = 0; j < kAround; ++j) part->triangles.push_back(Tri(south, at(0, j + 1), at(0, j)));
  for (size_t k = 0; k + 1 < rings.size(); ++k)
    for (int j = 0; j < kAround; ++j) {
      part->triangles.push_back(Tri(at(k, j), at(k, j + 1), at(k + 1, j + 1)));
      part->triangles.push_back(Tri(at(k, j), at(k + 1, j + 1), at(k + 1, j)));
    }
  const size_t last = rings.size() - 1;
  for (int j = 0; j < kAround; ++j) part->triangles.push_back(Tri(north, at(last, j), at(last, j + 1)));
}

double SegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + s * ab)).norm();
}

/// The human's rig before posing: joint positions at the bind pose and capsule axes.
struct Rig {
  double h;
  std::vector<Eigen::Vector3d> joint_world;           // bind pose
  std::vector<Eigen::Vector3d> cap_a, cap_b;          // capsule axes, world at bind
  std::vector<Eigen::Vector3d> bind_direction;        // unit a -> b
};

Rig MakeRig(double h) {
  Rig rig{h, {}, {}, {}, {}};
  for (int j = 0; j < kNumJoints; ++j) {
    const JointDef& d = kJoints[j];
    const Eigen::Vector3d local = h * Eigen::Vector3d(d.x, d.y, d.z);
    rig.joint_world.push_back(d.parent < 0 ? local : Eigen::Vector3d(rig.joint_world[d.parent] + local));
    const CapsuleDef& c = kCapsules[j];
    rig.cap_a.push_back(rig.joint_world[j] + h * Eigen::Vector3d(c.ax, c.ay, c.az));
    rig.cap_b.push_back(rig.joint_world[j] + h * Eigen::Vector3d(c.bx, c.by, c.bz));
    rig.bind_direction.push_back((rig.cap_b[j] - rig.cap_a[j]).normalized());
  }
  return rig;
}

/// A named pose as target directions of capsule axes (object frame; zero = keep the parent's
/// rotation), the shins' forward tilt, and whether the forearm waves.
struct PoseTargets {
  std::vector<Eigen::Vector3d> direction = std::vector<Eigen::Vector3d>(kNumJoints, Eigen::Vector3d::Zero());
  bool sit = false;
  double wave = 0;
};

void ArmsDown(PoseTargets* p) {
  p->direction[kLShoulder] = Eigen::Vector3d(0, 0.12, -1);
  p->direction[kRShoulder] = Eigen::Vector3d(0, -0.12, -1);
}

PoseTargets NamedPose(const std::string& name, double shin_tilt) {
  PoseTargets p;
  if (name == "open") return p;
  if (name == "stand") {
    ArmsDown(&p);
  } else if (name == "fold_arms") {
    p.direction[kLShoulder] = Eigen::Vector3d(0.25, 0.25, -0.93);
    p.direction[kLElbow] = Eigen::Vector3d(0.3, -0.95, 0.1);
    p.direction[kRShoulder] = Eigen::Vector3d(0.35, -0.25, -0.9);
    p.direction[kRElbow] = Eigen::Vector3d(0.35, 0.93, 0.25);
  } else if (name == "sit") {
    p.sit = true;
    p.direction[kLShoulder] = Eigen::Vector3d(0.1, 0.12, -1);
    p.direction[kRShoulder] = Eigen::Vector3d(0.1, -0.12, -1);
    p.direction[kLElbow] = Eigen::Vector3d(1, 0.05, -0.3);
    p.direction[kRElbow] = Eigen::Vector3d(1, -0.05, -0.3);
    p.direction[kLHip] = Eigen::Vector3d(1, 0.05, 0);
    p.direction[kRHip] = Eigen::Vector3d(1, -0.05, 0);
    const Eigen::Vector3d shin(std::sin(shin_tilt), 0, -std::cos(shin_tilt));
    p.direction[kLKnee] = shin;
    p.direction[kRKnee] = shin;
  } else if (name == "wave") {
    p.direction[kLShoulder] = Eigen::Vector3d(0, 0.12, -1);
    p.direction[kRShoulder] = Eigen::Vector3d(0, -0.7, 0.7);
    p.direction[kRElbow] = Eigen::Vector3d(0, -0.2, 1);
    p.wave = 1;
  } else {
    throw InputError("unknown pose '" + name + "'");
  }
  return p;
}

/// Each joint's parent_from_joint rotation for `targets`, then `joints_deg` on top.
std::vector<Eigen::Quaterniond> LocalRotations(const Rig& rig, const PoseTargets& targets,
                                               const std::map<std::string, Eigen::Vector3d>& joints_deg) {
  std::vector<Eigen::Quaterniond> world(kNumJoints), local(kNumJoints);
  const auto& names = HumanJointNames();
  for (int j = 0; j < kNumJoints; ++j) {
    const int parent = kJoints[j].parent;
    const Eigen::Quaterniond up = parent < 0 ? Eigen::Quaterniond::Identity() : world[parent];
    const Eigen::Vector3d& d = targets.direction[j];
    world[j] = d.squaredNorm() > 0 ? Eigen::Quaterniond::FromTwoVectors(rig.bind_direction[j], d.normalized()) : up;
    local[j] = up.conjugate() * world[j];
    if (auto it = joints_deg.find(names[j]); it != joints_deg.end()) {
      const Eigen::Vector3d r = it->second * (M_PI / 180.0);
      local[j] = local[j] * Eigen::AngleAxisd(r.z(), Eigen::Vector3d::UnitZ()) *
                 Eigen::AngleAxisd(r.y(), Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(r.x(), Eigen::Vector3d::UnitX());
      world[j] = up * local[j];
    }
    local[j].normalize();
  }
  return local;
}

// What a sitting body rests on: the pelvis and the thighs (the hips' capsules).
constexpr std::initializer_list<int> kSeatParts = {kPelvis, kLHip, kRHip};

/// The lowest z over the vertices of parts `parts` of `one` (a copy of the human's skin without
/// its wave) posed by `key` alone.
double LowestZ(Skin* one, const KeyPose& key, std::initializer_list<int> parts, PosedMesh* posed) {
  one->key_poses = {key};
  PoseSkin(*one, 0.0, posed);
  double lowest = std::numeric_limits<double>::infinity();
  for (size_t v = 0; v < posed->positions[0].size(); ++v)
    for (int p : parts)
      if (one->vertex_part[0][v] == p) lowest = std::min(lowest, static_cast<double>(posed->positions[0][v].z()));
  return lowest;
}

KeyPose MakeKeyPose(const Skin& skin, const Rig& rig, const HumanSpec& spec, const HumanKey& key) {
  KeyPose out;
  out.t = key.t;
  out.root_position = rig.joint_world[kPelvis];
  PoseTargets targets = NamedPose(key.pose, 0.0);
  out.rotation = LocalRotations(rig, targets, key.joints_deg);
  out.wave = targets.wave;
  if (!targets.sit) return out;
  // Sitting: the feet flat on the floor with the shins upright, or the seat at seat_m with the
  // shins tilted forward until the feet clear the floor.
  const std::initializer_list<int> feet = {kLAnkle, kRAnkle};
  Skin one = skin;
  one.wave_joint = -1;
  PosedMesh posed;
  const auto lowest = [&](std::initializer_list<int> parts) { return LowestZ(&one, out, parts, &posed); };
  out.root_position.z() -= lowest(feet);
  if (!spec.seat_m) return out;
  out.root_position.z() += *spec.seat_m - lowest(kSeatParts);
  if (lowest(feet) >= 0) return out;  // a higher seat: the feet hang
  double lo = 0, hi = 80 * M_PI / 180;             // the tilt that puts the feet on the floor
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    out.rotation = LocalRotations(rig, NamedPose(key.pose, mid), key.joints_deg);
    (lowest(feet) < 0 ? lo : hi) = mid;
  }
  out.rotation = LocalRotations(rig, NamedPose(key.pose, hi), key.joints_deg);
  // The thighs' vertices by the knees blend with the shins: set the seat once more.
  out.root_position.z() += *spec.seat_m - lowest(kSeatParts);
  return out;
}

}  // namespace

const std::vector<std::string>& HumanPoseNames() {
  static const std::vector<std::string> names = {"open", "stand", "fold_arms", "sit", "wave"};
  return names;
}

const std::vector<std::string>& HumanClothesRegions() {
  static const std::vector<std::string> names = {"skin", "shirt", "trousers", "shoes"};
  return names;
}

namespace {
// Per capsule (kCapsules' order), its region in HumanClothesRegions().
constexpr int kRegion[kNumJoints] = {2, 1, 1, 0, 0, 1, 0, 0, 1, 0, 0, 2, 2, 3, 2, 2, 3};
}  // namespace

std::vector<uint8_t> HumanSkinVertices(const Skin& skin) {
  KINSIM_DEMAND(skin.vertex_part.size() == 1);
  std::vector<uint8_t> out;
  out.reserve(skin.vertex_part[0].size());
  for (const uint8_t part : skin.vertex_part[0]) out.push_back(kRegion[part] == 0 ? 1 : 0);
  return out;
}

std::vector<Eigen::Vector3f> HumanVertexColors(const Skin& skin, const std::map<std::string, Eigen::Vector3f>& clothes,
                                               const Eigen::Vector3f& fallback) {
  std::array<Eigen::Vector3f, 4> color;
  for (int r = 0; r < 4; ++r) {
    const auto it = clothes.find(HumanClothesRegions()[r]);
    color[r] = it == clothes.end() ? fallback : it->second;
  }
  KINSIM_DEMAND(skin.vertex_part.size() == 1);
  std::vector<Eigen::Vector3f> out;
  out.reserve(skin.vertex_part[0].size());
  for (const uint8_t part : skin.vertex_part[0]) out.push_back(color[kRegion[part]]);
  return out;
}

const std::vector<std::string>& HumanJointNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const JointDef& j : kJoints) n.push_back(j.name);
    return n;
  }();
  return names;
}

Skin MakeHuman(const HumanSpec& spec, Mesh* mesh) {
  KINSIM_THROW_UNLESS(spec.height_m > 0 && spec.girth > 0 && !spec.keys.empty(), "a human needs a height, a girth and a key");
  const double h = spec.height_m;
  const Rig rig = MakeRig(h);
  Skin skin;
  skin.loop = false;
  skin.wave_hz = spec.wave_hz;
  skin.wave_joint = kRElbow;
  skin.wave_axis = Eigen::Vector3d::UnitX();
  skin.wave_amplitude_rad = 30 * M_PI / 180;
  for (int j = 0; j < kNumJoints; ++j) {
    Joint joint;
    joint.name = kJoints[j].name;
    joint.parent = kJoints[j].parent;
    joint.position = h * Eigen::Vector3d(kJoints[j].x, kJoints[j].y, kJoints[j].z);
    skin.joints.push_back(joint);
    Bone bone;
    bone.joint = j;
    bone.offset = Eigen::Translation3d(-rig.joint_world[j]);
    skin.bones.push_back(bone);
    skin.part_names.push_back(kCapsules[j].part);
  }
  MeshPart part;
  std::vector<uint8_t> labels;
  for (int j = 0; j < kNumJoints; ++j)
    AddCapsule(rig.cap_a[j], rig.cap_b[j], spec.girth * h * kCapsules[j].r, static_cast<uint8_t>(j), &part, &labels);
  // Bone-distance weights: every bone whose axis lies within the blend width of the nearest
  // one, weighted (1 - excess / width)^2, the four largest kept and normalised.
  std::vector<Influence> influences(part.positions.size());
  for (size_t v = 0; v < part.positions.size(); ++v) {
    const Eigen::Vector3d p = part.positions[v].cast<double>();
    std::array<double, kNumJoints> d;
    for (int j = 0; j < kNumJoints; ++j) d[j] = SegmentDistance(p, rig.cap_a[j], rig.cap_b[j]);
    // The vertex's own capsule counts as nearest: capsules overlap at the joints.
    const double nearest = std::min(*std::min_element(d.begin(), d.end()), d[labels[v]]);
    std::array<std::pair<double, int>, kNumJoints> w;
    for (int j = 0; j < kNumJoints; ++j) {
      const double x = std::max(0.0, 1.0 - (d[j] - nearest) / (kBlendH * h));
      w[j] = {x * x, j};
    }
    std::partial_sort(w.begin(), w.begin() + 4, w.end(), [](const auto& a, const auto& b) {
      return a.first > b.first || (a.first == b.first && a.second < b.second);
    });
    const double sum = w[0].first + w[1].first + w[2].first + w[3].first;
    for (int i = 0; i < 4; ++i) {
      influences[v].bone[i] = static_cast<uint16_t>(w[i].second);
      influences[v].weight[i] = static_cast<float>(w[i].first / sum);
    }
  }
  skin.bind_positions = {part.positions};
  skin.bind_normals = {part.normals};
  skin.influences = {std::move(influences)};
  skin.vertex_part = {std::move(labels)};
  for (size_t k = 0; k < spec.keys.size(); ++k) {
    // A pose with the same joint angles as an earlier key's is the same (sitting takes a search).
    size_t same = k;
    for (size_t e = 0; e < k && same == k; ++e)
      if (spec.keys[e].pose == spec.keys[k].pose && spec.keys[e].joints_deg == spec.keys[k].joints_deg) same = e;
    KeyPose pose = same < k ? skin.key_poses[same] : MakeKeyPose(skin, rig, spec, spec.keys[k]);
    pose.t = spec.keys[k].t;
    skin.key_poses.push_back(std::move(pose));
  }
  Mesh m;
  m.parts.push_back(std::move(part));
  PosedMesh posed;
  PoseSkin(skin, 0.0, &posed);
  *mesh = WithVertices(m, posed);
  return skin;
}

double HumanSeatHeight(const HumanSpec& spec) {
  HumanSpec sitting = spec;
  sitting.seat_m.reset();
  sitting.keys = {HumanKey{0.0, "sit", {}}};
  Mesh mesh;
  Skin skin = MakeHuman(sitting, &mesh);
  const KeyPose sit = skin.key_poses[0];
  PosedMesh posed;
  return LowestZ(&skin, sit, kSeatParts, &posed);
}

}  // namespace kinsim::sim
