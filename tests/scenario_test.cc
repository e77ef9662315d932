// The scenario loader: every part of DESIGN.md's format, and one test per validation rule,
// checking the message names the file, the key path and the value.

#include <gtest/gtest.h>

#include <cmath>

#include "core/check.h"
#include "sim/scenario.h"
#include "tests/test_util.h"

namespace kinsim {
namespace {

using sim::Scenario;
using testing::OneSensorScenario;
using testing::Parse;

std::string MeshObject(const std::string& file, const std::string& extra = "") {
  return "  - {name: m, class: stationary, shape: {mesh: {file: " + file + extra + "}}}\n";
}

std::string ErrorOf(const std::string& yaml) {
  try {
    Parse(yaml);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ScenarioLoader, ParsesPrimitivesPosesAndParams) {
  const Scenario s = Parse(OneSensorScenario(
      "  - {name: b, class: background, shape: {box: {size: [1, 2, 3]}}, pose: {position: [1, 2, 3], "
      "rotation: {rpy_deg: [0, 0, 90]}}}\n"
      "  - {name: s, class: dynamic, shape: {sphere: {radius: 0.5}}, pose: {quaternion: [0, 0, 0, 1]}}\n"
      "  - {name: c, class: stationary, shape: {cylinder: {radius: 0.2, height: 1}}, pose: {rotation: "
      "{quaternion: [1, 0, 0, 0]}}, material: {color: [1, 0, 0], ir_reflectance: 0.3}}\n"
      "  - {name: p, class: human, shape: {plane: {size: [2, 3]}}}\n",
      "    params: {depth_max: 3.5, fx: 585, shadow: false}\n"));
  ASSERT_EQ(s.objects.size(), 4u);
  EXPECT_EQ(s.objects[0].mesh->TriangleCount(), 12u);
  EXPECT_TRUE(s.objects[0].pose.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  // rpy (0, 0, 90): x axis to +y.
  EXPECT_TRUE((s.objects[0].pose.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  // quaternion [w x y z] = [0 0 0 1]: 180 degrees about z.
  EXPECT_TRUE((s.objects[1].pose.linear() * Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitX(), 1e-12));
  EXPECT_FLOAT_EQ(*s.objects[1].mesh->exact_sphere_radius, 0.5f);
  EXPECT_FLOAT_EQ(s.objects[2].material.ir_reflectance, 0.3f);
  EXPECT_TRUE(s.objects[2].material.color_given);
  EXPECT_EQ(s.objects[3].object_class, sim::ObjectClass::kHuman);
  const auto& p = s.sensors[0].params;
  EXPECT_DOUBLE_EQ(p.depth_max_m, 3.5);
  EXPECT_DOUBLE_EQ(p.depth.fx, 585);
  EXPECT_FALSE(p.shadow);
  EXPECT_DOUBLE_EQ(p.depth_min_m, 0.8);
  EXPECT_EQ(s.LabelOf("c"), 3);
}

TEST(ScenarioLoader, LookAtGivesOpenCvCameraAxes) {
  const Scenario s = Parse(OneSensorScenario("  []\n"));
  const Eigen::Matrix3d r = s.sensors[0].world_from_depth.linear();
  EXPECT_TRUE(r.col(2).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));   // z forward
  EXPECT_TRUE(r.col(0).isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));   // x right
  EXPECT_TRUE(r.col(1).isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));  // y down
}

TEST(ScenarioLoader, NearModeMovesTheRange) {
  const Scenario s = Parse(OneSensorScenario("  []\n", "    params: {near_mode: true}\n"));
  EXPECT_DOUBLE_EQ(s.sensors[0].params.depth_min_m, 0.4);
  EXPECT_DOUBLE_EQ(s.sensors[0].params.depth_max_m, 3.0);
}

TEST(ScenarioLoader, ReadsMeshesInEveryFormat) {
  for (const char* file : {"cube.off", "cube.stl", "cube_red.ply", "cube.gltf"}) {
    SCOPED_TRACE(file);
    const Scenario s = Parse(OneSensorScenario(MeshObject(std::string("meshes/") + file)));
    const sim::Mesh& m = *s.objects[0].mesh;
    EXPECT_EQ(m.TriangleCount(), 12u);
    const Eigen::AlignedBox3f box = m.Bounds();
    EXPECT_NEAR(box.sizes().x(), 0.2f, 1e-5f);
    EXPECT_NEAR(box.sizes().z(), 0.2f, 1e-5f);
    for (const auto& part : m.parts)
      for (const auto& n : part.normals) EXPECT_NEAR(n.norm(), 1.0f, 1e-4f);  // generated
    EXPECT_NEAR(m.Diameter(), 0.2 * std::sqrt(3.0), 1e-5);
  }
}

TEST(ScenarioLoader, KeepsVertexColoursTexturesAndScale) {
  const Scenario ply = Parse(OneSensorScenario(MeshObject("meshes/cube_red.ply", ", scale: 2")));
  const sim::MeshPart& part = ply.objects[0].mesh->parts[0];
  ASSERT_FALSE(part.colors.empty());
  EXPECT_TRUE(part.colors[0].isApprox(Eigen::Vector3f(1, 0, 0)));
  EXPECT_NEAR(ply.objects[0].mesh->Bounds().sizes().x(), 0.4f, 1e-5f);

  const Scenario tex = Parse(OneSensorScenario(MeshObject("meshes/textured_quad.obj")));
  const sim::MeshPart& q = tex.objects[0].mesh->parts[0];
  ASSERT_TRUE(q.texture != nullptr);
  EXPECT_EQ(q.texture->width, 8);
  EXPECT_EQ(q.uvs.size(), q.positions.size());
}

TEST(ScenarioLoader, SharesOneMeshBetweenObjectsOfTheSameFile) {
  const Scenario s = Parse(OneSensorScenario(MeshObject("meshes/cube.off") +
                                             "  - {name: n, class: stationary, shape: {mesh: {file: meshes/cube.off}}}\n"));
  EXPECT_EQ(s.objects[0].mesh.get(), s.objects[1].mesh.get());
}

TEST(ScenarioLoader, BundledScenariosLoad) {
  for (const char* name : {"wall", "shadow", "room_ball", "room_10k"}) {
    SCOPED_TRACE(name);
    const auto file = testing::SourceDir() / "scenarios" / (std::string(name) + ".yaml");
    const Scenario s = sim::LoadScenario(file);
    EXPECT_EQ(s.name, name);
    EXPECT_FALSE(s.sensors.empty());
  }
  EXPECT_EQ(sim::LoadScenario(testing::SourceDir() / "scenarios" / "room_10k.yaml").sensors.size(), 10u);
}

// One test per validation rule: the whole message, so that the file, key path and value show.
// Seed 002's settings: light levels by name or factor, light and ambient colours, the colour
// camera at 128 x 128 with the Kinect's horizontal field of view, skin truth; bad values refused.
TEST(ScenarioLoader, LightLevelsColoursAndTheHeadCamera) {
  const std::string objects = "  - {name: s, class: stationary, shape: {sphere: {radius: 0.1}}, pose: {position: [0, 2, 1]}, material: {skin: true}}\n";
  const Scenario high = Parse("light_level: high\nambient: [0.2, 0.1, 0.05]\nlights: [{direction: [0, 1, 0], color: [1, 0.5, 0]}]\n" +
                              OneSensorScenario(objects, "    params: {rgb_resolution: [128, 128]}\n"));
  EXPECT_EQ(high.light_level, 2.0);
  EXPECT_DOUBLE_EQ(high.ambient, 0.2);
  EXPECT_TRUE(high.ambient_color.isApprox(Eigen::Vector3d(1, 0.5, 0.25)));
  EXPECT_TRUE(high.lights[0].color.isApprox(Eigen::Vector3d(1, 0.5, 0)));
  EXPECT_TRUE(high.objects[0].material.skin);
  EXPECT_TRUE(high.HasSkin());
  const PinholeCamera& head = high.sensors[0].params.rgb;
  EXPECT_EQ(head.width, 128);
  EXPECT_EQ(head.height, 128);
  EXPECT_DOUBLE_EQ(head.fx, 525.0 * 128 / 640);
  EXPECT_DOUBLE_EQ(head.cx, 63.5);
  EXPECT_EQ(Parse("light_level: low\n" + OneSensorScenario(objects)).light_level, 0.3);
  EXPECT_EQ(Parse("light_level: 1.5\n" + OneSensorScenario(objects)).light_level, 1.5);
  EXPECT_EQ(Parse(OneSensorScenario(objects)).light_level, 1.0);
  EXPECT_NE(ErrorOf("light_level: dusk\n" + OneSensorScenario(objects)).find("light_level: expected high, normal, low or a factor"),
            std::string::npos);
  EXPECT_NE(ErrorOf("light_level: 0\n" + OneSensorScenario(objects)).find("light_level: expected a number in [0.01, 10]"),
            std::string::npos);
  EXPECT_NE(ErrorOf(OneSensorScenario(objects, "    params: {rgb_resolution: [128]}\n")).find("rgb_resolution: expected [width, height]"),
            std::string::npos);
  EXPECT_NE(ErrorOf("lights: [{direction: [0, 1, 0], color: [2, 0, 0]}]\n" + OneSensorScenario(objects)).find("lights[0].color"),
            std::string::npos);
}

TEST(ScenarioValidation, UnknownKey) {
  EXPECT_EQ(ErrorOf(OneSensorScenario("  - {name: a, class: background, shape: {box: {size: [1, 1, 1]}}, colour: red}\n")),
            testing::SourceDir().string() +
                "/tests/data/t.yaml: objects[0].colour: unknown key 'colour' (allowed: name, class, shape, pose, "
                "material, motion, template, parent, identity)");
}

TEST(ScenarioValidation, DuplicateKey) {
  EXPECT_NE(ErrorOf("name: t\nname: u\nsensors: []\n").find("name: duplicate key 'name'"), std::string::npos);
}

TEST(ScenarioValidation, WrongType) {
  EXPECT_EQ(ErrorOf(OneSensorScenario("  - {name: a, class: background, shape: {box: {size: big}}}\n")),
            testing::SourceDir().string() +
                "/tests/data/t.yaml: objects[0].shape.box.size: expected a list of 3 numbers (got 'big')");
  EXPECT_NE(ErrorOf("name: t\nframes: many\nsensors: []\n").find("frames: expected an integer in [1, 10000000] (got 'many')"),
            std::string::npos);
}

TEST(ScenarioValidation, NanAndInf) {
  EXPECT_NE(ErrorOf(OneSensorScenario("  - {name: a, class: background, shape: {sphere: {radius: .nan}}}\n"))
                .find("objects[0].shape.sphere.radius: expected a finite number (got '.nan')"),
            std::string::npos);
  EXPECT_NE(ErrorOf(OneSensorScenario("  - {name: a, class: background, shape: {box: {size: [1, .inf, 1]}}}\n"))
                .find("objects[0].shape.box.size[1]: expected a finite number (got '.inf')"),
            std::string::npos);
}

TEST(ScenarioValidation, NonPositiveSizes) {
  EXPECT_NE(ErrorOf(OneSensorScenario("  - {name: a, class: background, shape: {box: {size: [1, -1, 1]}}}\n"))
                .find("objects[0].shape.box.size: box sizes must be positive (got [1, -1, 1])"),
            std::string::npos);
  EXPECT_NE(ErrorOf(OneSensorScenario("  - {name: a, class: background, shape: {cylinder: {radius: 0, height: 1}}}\n"))
                .find("objects[0].shape.cylinder.radius: expected a positive number (got '0')"),
            std::string::npos);
  EXPECT_NE(ErrorOf(OneSensorScenario("  - {name: a, class: background, shape: {mesh: {file: meshes/cube.off, scale: -2}}}\n"))
                .find("objects[0].shape.mesh.scale: expected a positive number (got '-2')"),
            std::string::npos);
}

TEST(ScenarioValidation, MissingMeshFile) {
  EXPECT_NE(ErrorOf(OneSensorScenario(MeshObject("meshes/nope.obj")))
                .find("objects[0].shape.mesh.file: mesh file not found (got 'meshes/nope.obj')"),
            std::string::npos);
}

TEST(ScenarioValidation, UnreadableMesh) {
  const std::string e = ErrorOf(OneSensorScenario(MeshObject("meshes/garbage.obj")));
  EXPECT_NE(e.find("objects[0].shape.mesh.file: "), std::string::npos) << e;
  EXPECT_NE(e.find("(got 'meshes/garbage.obj')"), std::string::npos) << e;
}

TEST(ScenarioValidation, EmptyMesh) {
  const std::string e = ErrorOf(OneSensorScenario(MeshObject("meshes/empty.obj")));
  EXPECT_NE(e.find("objects[0].shape.mesh.file: "), std::string::npos) << e;
  EXPECT_NE(e.find("(got 'meshes/empty.obj')"), std::string::npos) << e;
}

TEST(ScenarioValidation, DuplicateNames) {
  EXPECT_NE(ErrorOf(OneSensorScenario("  - {name: a, class: background, shape: {sphere: {radius: 1}}}\n"
                                      "  - {name: a, class: background, shape: {sphere: {radius: 1}}}\n"))
                .find("objects[1].name: duplicate name, also used by objects[0] (got 'a')"),
            std::string::npos);
}

TEST(ScenarioValidation, MeshPathLeavingTheTree) {
  EXPECT_NE(ErrorOf(OneSensorScenario(MeshObject("../../scenarios/meshes/chair.obj")))
                .find("objects[0].shape.mesh.file: mesh path leaves the scenario's directory tree "
                      "(got '../../scenarios/meshes/chair.obj')"),
            std::string::npos);
  EXPECT_NE(ErrorOf(OneSensorScenario(MeshObject("/etc/passwd"))).find("leaves the scenario's directory tree"),
            std::string::npos);
}

TEST(ScenarioValidation, FrameCountAndNames) {
  EXPECT_NE(ErrorOf("name: t\nframes: 0\nsensors: []\n").find("frames: expected an integer in [1, 10000000] (got '0')"),
            std::string::npos);
  EXPECT_NE(ErrorOf("name: ../evil\nsensors: []\n").find("name: a name may hold only letters"), std::string::npos);
  EXPECT_NE(ErrorOf("name: t\nsensors:\n  - {name: sensors.json, pose: {position: [0, 0, 0]}}\n")
                .find("sensors[0].name: a sensor name may not hold '.' (got 'sensors.json')"),
            std::string::npos);
}

TEST(ScenarioValidation, UnknownNoiseClassAndModel) {
  EXPECT_NE(ErrorOf(OneSensorScenario("  []\n", "    model: kinect_v2\n")).find("sensors[0].model: unknown sensor model"),
            std::string::npos);
  EXPECT_NE(ErrorOf("name: t\nsensors:\n  - {name: k, noise: perlin, pose: {position: [0, 0, 0]}}\n")
                .find("sensors[0].noise: unknown noise model (known: ideal, statistical, speckle) (got 'perlin')"),
            std::string::npos);
  EXPECT_NE(ErrorOf(OneSensorScenario("  - {name: a, class: furniture, shape: {sphere: {radius: 1}}}\n"))
                .find("objects[0].class: unknown class (known: background, stationary, dynamic, human) (got 'furniture')"),
            std::string::npos);
}

TEST(ScenarioValidation, SensorParams) {
  EXPECT_NE(ErrorOf(OneSensorScenario("  []\n", "    params: {focal: 3}\n")).find("sensors[0].params.focal: unknown key 'focal'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(OneSensorScenario("  []\n", "    params: {depth_min: 3, depth_max: 2}\n"))
                .find("sensors[0].params: depth_max_m must be in (depth_min_m, 65]"),
            std::string::npos);
}

TEST(ScenarioValidation, SyntaxErrorAndNotAMap) {
  EXPECT_NE(ErrorOf("name: [unclosed\n").find("t.yaml: YAML syntax error at line"), std::string::npos);
  EXPECT_NE(ErrorOf("- just\n- a list\n").find("(top level): a scenario must be a YAML map"), std::string::npos);
  EXPECT_NE(ErrorOf("").find("(top level): a scenario must be a YAML map"), std::string::npos);
}

TEST(ScenarioValidation, PoseRules) {
  EXPECT_NE(ErrorOf("name: t\nsensors:\n  - {name: k, pose: {position: [0, 0, 1], look_at: [0, 0, 1]}}\n")
                .find("sensors[0].pose.look_at: look_at must differ from position"),
            std::string::npos);
  EXPECT_NE(ErrorOf("name: t\nsensors:\n  - {name: k, pose: {quaternion: [0, 0, 0, 0]}}\n")
                .find("sensors[0].pose.quaternion: a quaternion [w, x, y, z] must not be zero"),
            std::string::npos);
  EXPECT_NE(ErrorOf("name: t\nsensors:\n  - {name: k, pose: {look_at: [0, 1, 0], rotation: {rpy_deg: [0, 0, 0]}}}\n")
                .find("sensors[0].pose: give at most one of look_at, rotation or quaternion"),
            std::string::npos);
}

TEST(ScenarioValidation, MotionRules) {
  EXPECT_NE(ErrorOf(OneSensorScenario("  - {name: a, class: dynamic, shape: {sphere: {radius: 0.1}}, motion: "
                                      "{keyframes: [{t: 1}, {t: 0.5}]}}\n"))
                .find("objects[0].motion.keyframes[1].t: keyframe times must increase strictly (got '0.5')"),
            std::string::npos);
  EXPECT_NE(ErrorOf(OneSensorScenario("  - {name: a, class: dynamic, shape: {sphere: {radius: 0.1}}, motion: "
                                      "{ballistic: {position: [0, 1, 0.05]}}}\n"))
                .find("objects[0].motion.ballistic: the body starts below the floor"),
            std::string::npos);
  EXPECT_NE(ErrorOf(OneSensorScenario("  - {name: a, class: dynamic, shape: {sphere: {radius: 0.1}}, motion: "
                                      "{ballistic: {restitution: 1.5, position: [0, 1, 1]}}}\n"))
                .find("objects[0].motion.ballistic.restitution: expected a number in [0, 1] (got '1.5')"),
            std::string::npos);
}

TEST(ScenarioValidation, FileLevelErrors) {
  testing::TempDir dir;
  EXPECT_THROW(sim::LoadScenario(dir / "missing.yaml"), InputError);
  testing::WriteText(dir / "binary.yaml", std::string("name: x\0\x01\x02", 10));
  try {
    sim::LoadScenario(dir / "binary.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("binary.yaml: not a text file"), std::string::npos);
  }
  testing::WriteText(dir / "other.yaml", "name: t\nsensors:\n  - {name: k, pose: {position: [0, 0, 0]}}\n");
  try {
    sim::LoadScenario(dir / "other.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("name: must match the file name 'other' (got 't')"), std::string::npos);
  }
}

}  // namespace
}  // namespace kinsim
