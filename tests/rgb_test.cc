// The OSMesa colour camera: its z-buffer agrees with Embree's depth on commonly seen surfaces
// (which proves both cameras' intrinsics and extrinsics), points project where the pinhole
// model says, and colours come from materials, vertex colours and textures.

#include <gtest/gtest.h>

#include <cmath>

#include "sim/raycaster.h"
#include "sim/rgb_renderer.h"
#include "sim/simulator.h"
#include "tests/test_util.h"

namespace kinsim {
namespace {

using testing::OneSensorScenario;
using testing::Parse;

struct Rendered {
  sim::DepthRender depth;
  sim::RgbRender rgb;
};

Rendered RenderBoth(const sim::Scenario& s, double t = 0) {
  sim::RayScene rays(s);
  rays.SetTime(t);
  Rendered r;
  rays.Render(s.sensors[0], &r.depth);
  sim::RgbRenderer gl(s);
  const auto& p = s.sensors[0].params;
  gl.Render(p.rgb, p.WorldFromRgb(s.sensors[0].world_from_depth), rays.world_from_object(), &r.rgb, p.rgb_supersample);
  return r;
}

TEST(RgbDepthAgreement, ZBufferMatchesEmbreeAfterReprojectionToTheRgbCamera) {
  const auto s = sim::LoadScenario(testing::SourceDir() / "scenarios" / "room_ball.yaml");
  for (double t : {0.0, 0.5}) {
    const Rendered r = RenderBoth(s, t);
    const auto& p = s.sensors[0].params;
    const Eigen::Isometry3d rgb_from_depth =
        p.WorldFromRgb(s.sensors[0].world_from_depth).inverse() * s.sensors[0].world_from_depth;
    size_t common = 0, within = 0;
    for (int v = 0; v < p.depth.height; ++v)
      for (int u = 0; u < p.depth.width; ++u) {
        const float z = r.depth.depth_m(u, v);
        if (z == 0.f) continue;
        const Eigen::Vector3d q = rgb_from_depth * p.depth.Unproject3d(u, v, z);
        const Eigen::Vector2d px = p.rgb.Project(q);
        const int u0 = static_cast<int>(std::floor(px.x())), v0 = static_cast<int>(std::floor(px.y()));
        if (u0 < 0 || v0 < 0 || u0 + 1 >= p.rgb.width || v0 + 1 >= p.rgb.height) continue;
        // Both see the same surface where all four neighbours carry the depth pixel's label.
        const uint16_t l = r.depth.label(u, v);
        bool same = true;
        for (int dv = 0; dv < 2; ++dv)
          for (int du = 0; du < 2; ++du) same = same && r.rgb.label(u0 + du, v0 + dv) == l;
        if (!same) continue;
        // Inverse depth is affine in the image over a plane: interpolate it bilinearly.
        const double a = px.x() - u0, b = px.y() - v0;
        const double inv = (1 - a) * (1 - b) / r.rgb.depth_m(u0, v0) + a * (1 - b) / r.rgb.depth_m(u0 + 1, v0) +
                           (1 - a) * b / r.rgb.depth_m(u0, v0 + 1) + a * b / r.rgb.depth_m(u0 + 1, v0 + 1);
        ++common;
        within += std::abs(1.0 / inv - q.z()) <= /*max_error_m=*/0.001;
      }
    EXPECT_GT(common, 150000u);
    EXPECT_GE(static_cast<double>(within) / common, 0.99) << within << " of " << common;
  }
}

TEST(RgbDepthAgreement, SameCameraGivesTheSameDepthPixelByPixel) {
  const auto s = sim::LoadScenario(testing::SourceDir() / "scenarios" / "room_ball.yaml");
  sim::RayScene rays(s);
  sim::DepthRender depth;
  rays.Render(s.sensors[0], &depth);
  sim::RgbRenderer gl(s);
  sim::RgbRender rgb;
  gl.Render(s.sensors[0].params.depth, s.sensors[0].world_from_depth, rays.world_from_object(), &rgb);
  size_t common = 0, within = 0, labels_equal = 0, labelled = 0;
  for (size_t i = 0; i < depth.depth_m.size(); ++i) {
    labelled += depth.label.data()[i] != 0;
    labels_equal += depth.label.data()[i] != 0 && depth.label.data()[i] == rgb.label.data()[i];
    if (depth.depth_m.data()[i] == 0.f || depth.label.data()[i] != rgb.label.data()[i]) continue;
    ++common;
    within += std::abs(depth.depth_m.data()[i] - rgb.depth_m.data()[i]) <= 0.001f;
  }
  EXPECT_GE(static_cast<double>(labels_equal) / labelled, 0.99);
  EXPECT_GE(static_cast<double>(within) / common, 0.995);
}

// The centroid of the pixels labelled `label`, in px.
Eigen::Vector2d Centroid(const Image<uint16_t>& labels, uint16_t label) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (int v = 0; v < labels.height(); ++v)
    for (int u = 0; u < labels.width(); ++u)
      if (labels(u, v) == label) {
        sum += Eigen::Vector2d(u, v);
        ++n;
      }
  return n ? Eigen::Vector2d(sum / n) : Eigen::Vector2d(-1, -1);
}

TEST(CameraGeometry, APointProjectsToTheExpectedPixelInBothCameras) {
  // A small sphere's image is symmetric about the projection of its centre (to first order).
  const Eigen::Vector3d centre(0.31, 2.2, 1.17);
  const auto s = Parse("name: t\nsensors:\n  - name: k0\n"
                       "    pose: {position: [0.05, -0.1, 1.02], rotation: {rpy_deg: [-92, 3, 2]}}\nobjects:\n" +
                       testing::WallAt(3.5) +
                       "  - {name: dot, class: dynamic, shape: {sphere: {radius: 0.03}}, pose: {position: [0.31, 2.2, 1.17]}}\n");
  const Rendered r = RenderBoth(s);
  const auto& p = s.sensors[0].params;
  const Eigen::Vector2d in_depth = p.depth.Project(s.sensors[0].world_from_depth.inverse() * centre);
  const Eigen::Vector2d in_rgb = p.rgb.Project(p.WorldFromRgb(s.sensors[0].world_from_depth).inverse() * centre);
  EXPECT_LT((Centroid(r.depth.label, 2) - in_depth).norm(), 0.25);
  EXPECT_LT((Centroid(r.rgb.label, 2) - in_rgb).norm(), 0.25);
  // The two cameras are 0.025 m apart with different focal lengths: the images differ.
  EXPECT_GT((in_depth - in_rgb).norm(), 5.0);
}

TEST(RgbShading, MaterialVertexColourAndTextureShow) {
  const auto s = Parse(OneSensorScenario(
      "  - {name: red, class: stationary, shape: {mesh: {file: meshes/cube_red.ply, scale: 2}}, pose: {position: [-0.4, 2, 1]}}\n"
      "  - {name: tex, class: stationary, shape: {mesh: {file: meshes/textured_quad.obj}}, pose: {position: [0.5, 2, 1]}}\n"
      "  - {name: blue, class: stationary, shape: {sphere: {radius: 0.2}}, pose: {position: [0, 2, 1.5]}, material: {color: [0, 0, 1]}}\n"));
  const Rendered r = RenderBoth(s);
  auto at = [&](const Eigen::Vector3d& world) {
    const auto& p = s.sensors[0].params;
    const Eigen::Vector2d px = p.rgb.Project(p.WorldFromRgb(s.sensors[0].world_from_depth).inverse() * world);
    return r.rgb.rgb(static_cast<int>(std::lround(px.x())), static_cast<int>(std::lround(px.y())));
  };
  const Rgb8 red = at({-0.4, 1.8, 1});
  EXPECT_GT(red.r, 100);
  EXPECT_LT(red.g, 10);
  EXPECT_LT(red.b, 10);
  const Rgb8 blue = at({0, 1.8, 1.5});
  EXPECT_GT(blue.b, 100);
  EXPECT_LT(blue.r, 10);
  const Rgb8 left = at({0.3, 2, 1}), right = at({0.7, 2, 1});  // texture: green | blue
  EXPECT_GT(left.g, 80);
  EXPECT_LT(left.b, 10);
  EXPECT_GT(right.b, 80);
  EXPECT_LT(right.g, 10);
}


// Skin truth: an object with `material: {skin: true}` is skin on exactly its own pixels, a
// skin-coloured one without it is not, and a dressed human is skin on its skin region only (its
// face, above the shirt) while its shirt is not.
TEST(SkinTruth, TheMaskIsTheSkinObjectsAndTheDressedHumansSkinRegion) {
  const auto s = Parse(OneSensorScenario(
      "  - {name: hand, class: dynamic, shape: {sphere: {radius: 0.2}}, pose: {position: [-0.5, 2.5, 1]}, material: {color: [0.8, 0.6, 0.5], skin: true}}\n"
      "  - {name: sofa, class: stationary, shape: {box: {size: [0.4, 0.4, 0.4]}}, pose: {position: [0.5, 2.5, 1]}, material: {color: [0.8, 0.6, 0.5]}}\n"
      "  - name: person\n    class: human\n    shape: {human: {height: 1.7, keyframes: [{t: 0, pose: stand}],\n"
      "                    clothes: {skin: [0.8, 0.6, 0.5], shirt: [0.1, 0.2, 0.8]}}}\n"
      "    pose: {position: [0, 4, -0.6], rotation: {rpy_deg: [0, 0, 180]}}\n"));
  ASSERT_TRUE(s.HasSkin());
  const Rendered r = RenderBoth(s);
  ASSERT_EQ(r.rgb.skin.width(), r.rgb.label.width());
  long hand = 0, hand_skin = 0, sofa = 0, sofa_skin = 0, person_skin = 0, shirt_skin = 0, shirt = 0, background_skin = 0;
  for (int v = 0; v < r.rgb.label.height(); ++v)
    for (int u = 0; u < r.rgb.label.width(); ++u) {
      const uint16_t l = r.rgb.label(u, v);
      const bool skin = r.rgb.skin(u, v) != 0;
      const Rgb8 c = r.rgb.rgb(u, v);
      if (l == 1) ++hand, hand_skin += skin;
      if (l == 2) ++sofa, sofa_skin += skin;
      if (l == 3) {
        person_skin += skin;
        if (c.b > 2 * c.r && c.b > 40) ++shirt, shirt_skin += skin;  // the blue shirt's pixels
      }
      if (l == 0) background_skin += skin;
    }
  EXPECT_GT(hand, 1000);
  EXPECT_EQ(hand_skin, hand);
  EXPECT_GT(sofa, 1000);
  EXPECT_EQ(sofa_skin, 0);
  EXPECT_EQ(background_skin, 0);
  EXPECT_GT(shirt, 500);
  EXPECT_LE(shirt_skin, shirt / 50);  // only where a boundary triangle takes its skin vertex's region
  EXPECT_GT(person_skin, 200);        // face, neck, forearms, hands
  // Without skin anywhere the mask is not rendered at all.
  const auto plain = Parse(OneSensorScenario(testing::WallAt(2.0)));
  EXPECT_FALSE(plain.HasSkin());
  EXPECT_TRUE(RenderBoth(plain).rgb.skin.empty());
}

// Light level and colour: a grey wall under `light_level: high` is twice as bright as under
// normal light until it saturates, under `low` 0.3 times; a red light leaves green and blue
// to the ambient alone.
TEST(RgbShading, LightLevelScalesAndLightColourTints) {
  auto with = [](const std::string& level, const std::string& light) {
    std::string extra = level.empty() ? "" : "light_level: " + level + "\n";
    const auto s = Parse("name: t\nframes: 1\n" + extra + "lights: [{direction: [0, 1, 0], intensity: 0.5, color: " + light +
                         "}]\nambient: 0.1\nsensors:\n  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}\n"
                         "objects:\n  - {name: wall, class: background, shape: {box: {size: [40, 0.1, 30]}}, "
                         "pose: {position: [0, 2.05, 1]}, material: {color: [0.4, 0.4, 0.4]}}\n");
    return RenderBoth(s).rgb.rgb(320, 240);
  };
  const Rgb8 normal = with("", "[1, 1, 1]"), high = with("high", "[1, 1, 1]"), low = with("low", "[1, 1, 1]");
  const double lit = 255 * 0.4 * (0.5 + 0.1);  // Lambert facing the light plus ambient
  EXPECT_NEAR(normal.g, lit, 2);
  EXPECT_NEAR(high.g, 2 * lit, 2);
  EXPECT_NEAR(low.g, 0.3 * lit, 2);
  EXPECT_EQ(with("8", "[1, 1, 1]").g, 255);  // saturated (8 x 153 > 255)
  const Rgb8 red = with("", "[1, 0, 0]");
  EXPECT_NEAR(red.r, lit, 2);
  EXPECT_NEAR(red.g, 255 * 0.4 * 0.1, 2);
}

// The colour camera's gain: under `light_level: low` (0.3) a grey wall comes out as bright as
// under normal light (gain 1 / 0.3 within rgb_max_gain 4) with its noise 3.33x; with the gain
// off (rgb_max_gain: 1) it stays at 0.3 of it; under `high` nothing is darkened.
TEST(RgbShading, TheCamerasGainLiftsALowLightAndItsNoise) {
  auto frame = [](const std::string& level, const std::string& params) {
    const auto s = Parse("name: t\nframes: 1\n" + (level.empty() ? std::string() : "light_level: " + level + "\n") +
                         "lights: [{direction: [0, 1, 0], intensity: 0.5}]\nambient: 0.1\nsensors:\n"
                         "  - {name: k0, noise: statistical, params: {" + params + "}, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}\n"
                         "objects:\n  - {name: wall, class: background, shape: {box: {size: [40, 0.1, 30]}}, "
                         "pose: {position: [0, 2.05, 1]}, material: {color: [0.4, 0.4, 0.4]}}\n");
    sim::Simulator simulator(s);
    sim::FrameTruth truth;
    std::vector<sim::SensorFrame> frames;
    simulator.Render(0, 7, &truth, &frames);
    double mean = 0, var = 0;
    const size_t n = frames[0].rgb.rgb.size();
    for (size_t i = 0; i < n; ++i) {
      const double ideal = frames[0].rgb_ideal.data()[i].g, noisy = frames[0].rgb.rgb.data()[i].g;
      mean += ideal / n;
      var += (noisy - ideal) * (noisy - ideal) / n;
    }
    return std::pair{mean, std::sqrt(var)};
  };
  const double lit = 255 * 0.4 * (0.5 + 0.1);
  const auto [normal_mean, normal_sigma] = frame("", "");
  const auto [low_mean, low_sigma] = frame("low", "");
  const auto [off_mean, off_sigma] = frame("low", "rgb_max_gain: 1");
  const auto [high_mean, high_sigma] = frame("high", "");
  EXPECT_NEAR(normal_mean, lit, 1.5);
  EXPECT_NEAR(low_mean, lit, 1.5);
  EXPECT_NEAR(off_mean, 0.3 * lit, 1.5);
  EXPECT_NEAR(high_mean, 2 * lit, 1.5);
  EXPECT_NEAR(normal_sigma, 2.0, 0.1);
  EXPECT_NEAR(low_sigma, 2.0 / 0.3, 0.3);
  EXPECT_NEAR(off_sigma, 2.0, 0.1);
  EXPECT_NEAR(high_sigma, 2.0, 0.1);
}

// A checkerboard 1.5 m ahead, facing the camera: its squares are black and white where the
// pinhole model puts them, its depth is the board's plane, and supersampling keeps the labels
// and the squares' insides while an edge pixel gets the share of each side it covers.
TEST(Checkerboard, SquaresLandWhereThePinholeSaysAndSupersamplingAveragesEdges) {
  const std::string board = "  - {name: board, class: background, shape: {checkerboard: {squares: [7, 5], square_m: 0.1}}, "
                            "pose: {position: [0.0, 1.5, 1.0], rotation: {rpy_deg: [90, 0, 0]}}}\n";
  const auto one = Parse(OneSensorScenario(board));
  const auto three = Parse(OneSensorScenario(board, "    params: {rgb_supersample: 3}\n"));
  const Rendered a = RenderBoth(one), b = RenderBoth(three);
  const auto& p = one.sensors[0].params;
  const Eigen::Isometry3d rgb_from_board = p.WorldFromRgb(one.sensors[0].world_from_depth).inverse() * one.objects[0].pose;
  const Checkerboard& geometry = one.objects[0].shape.board;
  for (int j = 0; j < geometry.rows; ++j)
    for (int i = 0; i < geometry.cols; ++i) {
      const Eigen::Vector3d centre((i + 0.5 - 0.5 * geometry.cols) * 0.1, (j + 0.5 - 0.5 * geometry.rows) * 0.1, 0);
      const Eigen::Vector2d px = p.rgb.Project(rgb_from_board * centre);
      const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
      const bool black = (i + j) % 2 == 0;
      for (const Rendered* r : {&a, &b}) {
        const Rgb8 c = r->rgb.rgb(u, v);
        if (black) EXPECT_LT(c.r, 40) << i << "," << j;
        else EXPECT_GT(c.r, 150) << i << "," << j;
      }
    }
  EXPECT_NEAR(a.depth.depth_m(320, 240), 1.5, 1e-3);
  size_t grey = 0, grey_native = 0;
  for (int v = 0; v < p.rgb.height; ++v)
    for (int u = 0; u < p.rgb.width; ++u) {
      ASSERT_EQ(a.rgb.label(u, v), b.rgb.label(u, v)) << u << "," << v;  // the centre sample's
      grey += b.rgb.rgb(u, v).r > 60 && b.rgb.rgb(u, v).r < 140;
      grey_native += a.rgb.rgb(u, v).r > 60 && a.rgb.rgb(u, v).r < 140;
    }
  EXPECT_GT(grey, 500u);  // the squares' edges, partly covered
  EXPECT_LT(grey_native, grey / 4);
}

}  // namespace
}  // namespace kinsim
