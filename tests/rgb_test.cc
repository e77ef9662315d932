// The OSMesa colour camera: its z-buffer agrees with Embree's depth on commonly seen surfaces
// (which proves both cameras' intrinsics and extrinsics), points project where the pinhole
// model says, and colours come from materials, vertex colours and textures.

#include <gtest/gtest.h>

#include <cmath>

#include "sim/raycaster.h"
#include "sim/rgb_renderer.h"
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
