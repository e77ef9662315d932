// Skinned meshes and the procedural human: bind pose, closed-form joint rotations, sitting,
// waving, two people passing, a file's bones and animation, and rendering posed vertices.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>

#include "core/check.h"
#include "sim/dataset.h"
#include "sim/human.h"
#include "sim/mesh.h"
#include "sim/simulator.h"
#include "sim/skin.h"
#include "test_util.h"

namespace kinsim {
namespace {

const std::filesystem::path kEpileptic = "/usr/share/assimp/models/X/BCN_Epileptic.X";  // assimp-testmodels

int PartIndex(const sim::Skin& skin, const std::string& name) {
  const auto it = std::find(skin.part_names.begin(), skin.part_names.end(), name);
  return it == skin.part_names.end() ? -1 : static_cast<int>(it - skin.part_names.begin());
}

int JointIndex(const sim::Skin& skin, const std::string& name) {
  for (size_t j = 0; j < skin.joints.size(); ++j)
    if (skin.joints[j].name == name) return static_cast<int>(j);
  return -1;
}

sim::Skin Human(const std::string& pose, sim::Mesh* mesh, double height = 1.75) {
  sim::HumanSpec spec;
  spec.height_m = height;
  spec.keys = {sim::HumanKey{0.0, pose, {}}};
  return sim::MakeHuman(spec, mesh);
}

TEST(Human, BindPoseIsTheOpenPoseAndWeightsAreNormalised) {
  sim::Mesh mesh;
  const sim::Skin skin = Human("open", &mesh);
  ASSERT_EQ(mesh.parts.size(), 1u);
  ASSERT_EQ(skin.part_names.size(), sim::HumanJointNames().size());
  const auto& bind = skin.bind_positions[0];
  ASSERT_EQ(bind.size(), mesh.parts[0].positions.size());
  double worst = 0;
  for (size_t v = 0; v < bind.size(); ++v) {
    worst = std::max(worst, static_cast<double>((mesh.parts[0].positions[v] - bind[v]).norm()));
    const sim::Influence& in = skin.influences[0][v];
    EXPECT_NEAR(in.weight[0] + in.weight[1] + in.weight[2] + in.weight[3], 1.0, 1e-6);
    EXPECT_LT(skin.vertex_part[0][v], skin.part_names.size());
  }
  EXPECT_LT(worst, 1e-6);
  // Standing: head top at the height, feet on the floor, arms spread to about the height.
  const Eigen::AlignedBox3f b = mesh.Bounds();
  EXPECT_NEAR(b.max().z(), 1.75, 0.01);
  EXPECT_NEAR(b.min().z(), 0.0, 0.002);
  EXPECT_NEAR(b.max().y() - b.min().y(), 1.05 * 1.75, 0.05);
}

TEST(Human, NinetyDegreeElbowPutsTheForearmWhereTheClosedFormSays) {
  sim::HumanSpec spec;
  spec.keys = {sim::HumanKey{0.0, "open", {{"l_elbow", Eigen::Vector3d(0, 0, -90)}}}};
  sim::Mesh bent;
  const sim::Skin skin = sim::MakeHuman(spec, &bent);
  // The left elbow at the bind pose, from the skeleton's proportions.
  const double h = spec.height_m;
  const Eigen::Vector3d elbow(0, (0.10 + 0.186) * h, (0.56 + 0.06 + 0.13 + 0.065) * h);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const int forearm = JointIndex(skin, "l_elbow"), wrist = JointIndex(skin, "l_wrist");
  int rigid = 0;
  double worst = 0;
  for (size_t v = 0; v < bent.parts[0].positions.size(); ++v) {
    const sim::Influence& in = skin.influences[0][v];
    bool on_forearm = true;  // every weight on the forearm or the hand (which rides on it)
    for (int i = 0; i < 4; ++i)
      if (in.weight[i] > 0 && in.bone[i] != forearm && in.bone[i] != wrist) on_forearm = false;
    if (!on_forearm) continue;
    ++rigid;
    const Eigen::Vector3d p = skin.bind_positions[0][v].cast<double>();
    const Eigen::Vector3d expected = elbow + r * (p - elbow);
    worst = std::max(worst, (bent.parts[0].positions[v].cast<double>() - expected).norm());
  }
  EXPECT_GT(rigid, 300);
  EXPECT_LT(worst, 1e-6);
  // The hand now points forward (+x) from the elbow: its tip 0.146 + 0.075 + 0.018 heights ahead.
  float front = -1;
  for (const auto& p : bent.parts[0].positions) front = std::max(front, p.x());
  EXPECT_NEAR(front, (0.146 + 0.075 + 0.018) * h, 1e-4);
}

TEST(Human, SitsOnTheSeatWithItsFeetOnTheFloor) {
  const int pelvis = 0;
  for (const double seat : {0.40, 0.45, 0.55}) {
    sim::HumanSpec spec;
    spec.seat_m = seat;
    spec.keys = {sim::HumanKey{0.0, "sit", {}}};
    sim::Mesh mesh;
    const sim::Skin skin = sim::MakeHuman(spec, &mesh);
    const int lt = PartIndex(skin, "l_thigh"), rt = PartIndex(skin, "r_thigh");
    double seat_low = std::numeric_limits<double>::infinity(), lowest = seat_low;
    for (size_t v = 0; v < mesh.parts[0].positions.size(); ++v) {
      const int part = skin.vertex_part[0][v];
      const double z = mesh.parts[0].positions[v].z();
      lowest = std::min(lowest, z);
      if (part == pelvis || part == lt || part == rt) seat_low = std::min(seat_low, z);
    }
    EXPECT_NEAR(seat_low, seat, 1e-6) << seat;
    // The feet reach the floor (tilted shins) unless the seat is too high for them.
    EXPECT_GT(lowest, -1e-3) << seat;
    if (seat < sim::HumanSeatHeight(spec)) {
      EXPECT_NEAR(lowest, 0.0, 1e-3) << seat;
    }
  }
  sim::HumanSpec standard;
  const double natural = sim::HumanSeatHeight(standard);
  EXPECT_GT(natural, 0.38);
  EXPECT_LT(natural, 0.50);
}

TEST(Human, SittingOnAChairRestsOnItsSeatInTheRender) {
  // A chair seat (top at 0.45 m) seen from the side; the person sits on it. Looking down from
  // above the seat, the body is what the rays hit first, and nothing of it is below the seat.
  const std::string yaml = testing::OneSensorScenario(
      "  - {name: seat, class: stationary, shape: {box: {size: [0.45, 0.45, 0.05]}}, pose: {position: [0.05, 3, 0.425]}}\n"
      "  - {name: person, class: human, shape: {human: {pose: sit, seat: 0.45}}, pose: {position: [0, 3, 0]}}\n");
  const sim::Scenario s = testing::Parse(yaml);
  const auto& mesh = *s.objects[1].mesh;
  const Eigen::Isometry3d& pose = s.objects[1].pose;
  int above = 0;
  for (const auto& p : mesh.parts[0].positions) {
    const Eigen::Vector3d w = pose * p.cast<double>();
    const bool over_seat = std::abs(w.x() - 0.05) < 0.2 && std::abs(w.y() - 3) < 0.2;
    if (!over_seat) continue;
    EXPECT_GE(w.z(), 0.45 - 1e-6);
    above += w.z() < 0.46;
  }
  EXPECT_GT(above, 20);  // and it touches it
}

// Clothes colour the human's vertices by region (the shirt's short sleeves end at the elbow; a
// region not named takes the material's colour), and the colour camera shows them: the shirt's
// and the skin's chromaticities both cover the person's pixels. Bad clothes are input errors.
TEST(Human, ClothesColourItsRegionsInTheRender) {
  const std::string yaml = testing::OneSensorScenario(
      "  - {name: person, class: human, shape: {human: {pose: open, clothes: {skin: [0.8, 0.6, 0.5], shirt: [0.2, 0.3, 0.7], "
      "trousers: [0.3, 0.3, 0.3]}}}, pose: {position: [0, 2.5, 0], rotation: {rpy_deg: [0, 0, -90]}}, "
      "material: {color: [0.9, 0.1, 0.1]}}\n");
  const sim::Scenario s = testing::Parse(yaml);
  const sim::Skin& skin = *s.objects[0].skin;
  const auto& colors = s.objects[0].mesh->parts[0].colors;
  ASSERT_EQ(colors.size(), s.objects[0].mesh->parts[0].positions.size());
  const std::map<std::string, Eigen::Vector3f> expect = {{"head", {0.8f, 0.6f, 0.5f}},     {"l_forearm", {0.8f, 0.6f, 0.5f}},
                                                         {"chest", {0.2f, 0.3f, 0.7f}},    {"r_upper_arm", {0.2f, 0.3f, 0.7f}},
                                                         {"l_thigh", {0.3f, 0.3f, 0.3f}}, {"r_foot", {0.9f, 0.1f, 0.1f}}};
  for (const auto& [part, color] : expect) {
    const int index = PartIndex(skin, part);
    ASSERT_GE(index, 0) << part;
    int n = 0;
    for (size_t v = 0; v < colors.size(); ++v)
      if (skin.vertex_part[0][v] == index) {
        EXPECT_EQ(colors[v], color) << part;
        ++n;
      }
    EXPECT_GT(n, 10) << part;
  }
  sim::Simulator simulator(s);
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> out;
  simulator.Render(0, 1, &truth, &out);
  const auto chroma = [](const Eigen::Vector3f& c) -> Eigen::Vector2f { return Eigen::Vector2f(c.x(), c.y()) / c.sum(); };
  int shirt = 0, bare = 0;
  const Image<Rgb8>& rgb = out[0].rgb.rgb;
  for (int v = 0; v < rgb.height(); ++v)
    for (int u = 0; u < rgb.width(); ++u) {
      const Rgb8 p = rgb(u, v);
      if (p.r + p.g + p.b < 60) continue;
      const Eigen::Vector2f c = chroma(Eigen::Vector3f(p.r, p.g, p.b));
      shirt += (c - chroma({0.2f, 0.3f, 0.7f})).norm() < 0.03f;
      bare += (c - chroma({0.8f, 0.6f, 0.5f})).norm() < 0.03f;
    }
  EXPECT_GT(shirt, 1000);
  EXPECT_GT(bare, 300);
  for (const char* bad : {"clothes: {hat: [0.1, 0.1, 0.1]}", "clothes: {shirt: [0.1, 1.5, 0.1]}", "clothes: [0.1, 0.1, 0.1]"}) {
    const std::string y = testing::OneSensorScenario("  - {name: person, class: human, shape: {human: {pose: open, " +
                                                     std::string(bad) + "}}}\n");
    EXPECT_THROW(testing::Parse(y), InputError) << bad;
  }
}

TEST(Human, WaveSwingsTheForearmAtItsFrequency) {
  sim::HumanSpec spec;
  spec.wave_hz = 1.0;
  spec.keys = {sim::HumanKey{0.0, "wave", {}}};
  sim::Mesh mesh;
  const sim::Skin skin = sim::MakeHuman(spec, &mesh);
  const int wrist = JointIndex(skin, "r_wrist"), elbow = JointIndex(skin, "r_elbow");
  std::vector<Eigen::Affine3d> at0, at_quarter, at_period;
  sim::JointTransforms(skin, 0.0, &at0);
  sim::JointTransforms(skin, 0.25, &at_quarter);
  sim::JointTransforms(skin, 1.0, &at_period);
  const Eigen::Vector3d e = at0[elbow].translation();
  const Eigen::Vector3d f0 = at0[wrist].translation() - e, f1 = at_quarter[wrist].translation() - e;
  EXPECT_NEAR(std::acos(f0.normalized().dot(f1.normalized())) * 180 / M_PI, 30.0, 1e-6);
  EXPECT_NEAR(f1.x(), f0.x(), 1e-9);  // in the frontal plane
  EXPECT_LT((at_period[wrist].translation() - at0[wrist].translation()).norm(), 1e-9);
  EXPECT_GT(at0[wrist].translation().z(), 1.5);  // the hand is raised
}

TEST(Human, TwoPeoplePassInFrontOfEachOther) {
  // A walks left to right 2.5 m away, B right to left 4 m away; they cross the optical axis at 1 s.
  const std::string yaml =
      "name: t\nframes: 61\nfps: 30\nsensors:\n  - name: k0\n    noise: ideal\n"
      "    pose: {position: [0, 0, 1.2], look_at: [0, 3, 1.2]}\n"
      "objects:\n" +
      testing::WallAt(6.0) +
      "  - {name: a, class: human, shape: {human: {pose: stand}}, pose: {position: [-0.8, 2.5, 0]},\n"
      "     motion: {keyframes: [{t: 0, position: [-0.8, 2.5, 0]}, {t: 2, position: [0.8, 2.5, 0]}]}}\n"
      "  - {name: b, class: human, shape: {human: {pose: fold_arms}}, pose: {position: [0.8, 4, 0]},\n"
      "     motion: {keyframes: [{t: 0, position: [0.8, 4, 0]}, {t: 2, position: [-0.8, 4, 0]}]}}\n";
  const sim::Scenario s = testing::Parse(yaml);
  sim::Simulator simulator(s, {.render_rgb = false});
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> frames;
  std::vector<int> visible_b;
  for (int f : {0, 30, 60}) {
    simulator.Render(f, s.seed, &truth, &frames);
    visible_b.push_back(frames[0].visible_pixels[2]);
    const uint16_t centre = frames[0].ideal.label(320, 260);
    if (f == 30) {
      EXPECT_EQ(centre, 2);  // A in front
      EXPECT_GT(frames[0].ideal.depth_m(320, 260), 2.5 - 0.4);  // A's side, arm or trunk
      EXPECT_LT(frames[0].ideal.depth_m(320, 260), 2.5);
    }
    EXPECT_GT(frames[0].visible_pixels[1], 2000) << f;
  }
  EXPECT_LT(visible_b[1], 0.6 * std::min(visible_b[0], visible_b[2]));  // B hidden behind A at the crossing
}

TEST(Skinned, BindPoseEqualsTheStaticMeshAndTheAnimationLoops) {
  if (!std::filesystem::exists(kEpileptic)) GTEST_SKIP() << "assimp-testmodels is not installed";
  sim::Mesh posed0;
  sim::Skin skin = sim::LoadSkinnedFile(kEpileptic, 1.0, "", &posed0);
  const sim::Mesh flat = sim::LoadMeshFile(kEpileptic, 1.0);
  EXPECT_GE(skin.bones.size(), 54u);
  EXPECT_NEAR(skin.duration_s, 3.3, 0.2);
  // At the bind pose (each bone's joint where its offset puts it) the skinned vertices are the
  // file's own; at the rest pose (the nodes' transforms, no animation) they are within the
  // rounding of the file's single-precision offsets.
  std::vector<Eigen::Affine3d> bind_joints;
  sim::BindTransforms(skin, &bind_joints);
  sim::PosedMesh at_bind, at_rest;
  sim::SkinVertices(skin, bind_joints, &at_bind);
  sim::Skin rest = skin;
  for (auto& j : rest.joints) j.track = sim::JointTrack{};
  sim::PoseSkin(rest, 0.0, &at_rest);
  double bind_error = 0, rest_error = 0;
  size_t n = 0;
  for (size_t p = 0; p < skin.bind_positions.size(); ++p)
    for (size_t v = 0; v < skin.bind_positions[p].size(); ++v, ++n) {
      bind_error = std::max(bind_error, static_cast<double>((at_bind.positions[p][v] - skin.bind_positions[p][v]).norm()));
      rest_error = std::max(rest_error, static_cast<double>((at_rest.positions[p][v] - skin.bind_positions[p][v]).norm()));
    }
  EXPECT_GT(n, 3000u);
  EXPECT_LT(bind_error, 1e-6);
  EXPECT_LT(rest_error, 2e-5);
  // A rigid import of the file (shape: mesh) has the same vertices, each mesh moved by the
  // transform of the node that draws it, which skinning leaves to the bones.
  size_t flat_n = 0;
  for (const auto& part : flat.parts) flat_n += part.positions.size();
  EXPECT_EQ(flat_n, n);
  // 1.81 m tall (along the file's y).
  const Eigen::AlignedBox3f box = sim::WithVertices(posed0, at_bind).Bounds();
  EXPECT_NEAR(box.max().y() - box.min().y(), 1.81, 0.02);
  // The animation moves the body and comes back after its duration.
  sim::PosedMesh a, b, c;
  sim::PoseSkin(skin, 0.4, &a);
  sim::PoseSkin(skin, 0.4 + skin.duration_s, &b);
  sim::PoseSkin(skin, 1.2, &c);
  double loop = 0, moved = 0;
  for (size_t p = 0; p < a.positions.size(); ++p)
    for (size_t v = 0; v < a.positions[p].size(); ++v) {
      loop = std::max(loop, static_cast<double>((a.positions[p][v] - b.positions[p][v]).norm()));
      moved = std::max(moved, static_cast<double>((a.positions[p][v] - c.positions[p][v]).norm()));
    }
  EXPECT_LT(loop, 1e-4);
  EXPECT_GT(moved, 0.05);
}

TEST(Skinned, RenderOfAPosedMeshEqualsRenderOfItsExportedVertices) {
  testing::TempDir dir;
  // The colour is given: a PLY file's default material would otherwise colour the copy.
  const std::string person =
      "  - {name: person, class: human, material: {color: [0.8, 0.6, 0.5]},\n"
      "     shape: {human: {keyframes: [{t: -1, pose: open}, {t: 0.5, pose: wave}]}}}\n";  // mid-way at t = 0
  const std::string wall = testing::WallAt(4.0);
  const std::string yaml = "name: t\nframes: 1\nfps: 30\nsensors:\n  - name: k0\n    noise: ideal\n"
                           "    pose: {position: [-0.3, 0, 1.2], look_at: [0, 2.5, 1.1]}\nobjects:\n" + wall;
  const sim::Scenario skinned = testing::Parse(yaml + person, dir.path());
  sim::RenderOptions options;
  options.out = dir / "out";
  sim::RenderDataset(skinned, options);
  const auto ply = dir / "out" / "gt_mesh" / "person" / "000000.ply";
  ASSERT_TRUE(std::filesystem::exists(ply));
  std::filesystem::copy_file(ply, dir / "posed.ply");
  const sim::Scenario exported =
      testing::Parse(yaml + "  - {name: person, class: human, material: {color: [0.8, 0.6, 0.5]}, shape: {mesh: {file: posed.ply}}}\n",
                     dir.path());
  sim::Simulator a(skinned), b(exported);
  sim::FrameTruth ta, tb;
  std::vector<sim::SensorFrame> fa, fb;
  a.Render(0, 1, &ta, &fa);
  b.Render(0, 1, &tb, &fb);
  int person_pixels = 0, depth_diff = 0, label_diff = 0, rgb_diff = 0;
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      person_pixels += fa[0].ideal.label(u, v) == 2;
      depth_diff += fa[0].ideal.depth_m(u, v) != fb[0].ideal.depth_m(u, v);
      label_diff += fa[0].ideal.label(u, v) != fb[0].ideal.label(u, v);
      const Rgb8 x = fa[0].rgb.rgb(u, v), y = fb[0].rgb.rgb(u, v);
      rgb_diff += x.r != y.r || x.g != y.g || x.b != y.b || fa[0].rgb.label(u, v) != fb[0].rgb.label(u, v);
    }
  EXPECT_GT(person_pixels, 5000);
  EXPECT_EQ(depth_diff, 0);
  EXPECT_EQ(label_diff, 0);
  EXPECT_EQ(rgb_diff, 0);
}

}  // namespace
}  // namespace kinsim
