// The TSDF volume (task family fusion) against analytic surfaces: a plane and a sphere rendered
// exactly, meshed within a millimetre; the pose convention (two cameras agree); a closed
// surface gives a closed mesh; the same bytes with one thread or two; bad options refused.

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <map>
#include <tuple>
#include <utility>
#include <vector>

#include "algorithms/fusion/fusion.h"
#include "algorithms/fusion/tsdf.h"
#include "algorithms/prescan/prescan.h"
#include "algorithms/registry.h"
#include "core/check.h"
#include "core/look.h"
#include "sim/scenario.h"
#include "sim/simulator.h"

namespace kinsim {
namespace {

using algorithms::ColoredMesh;
using algorithms::TsdfOptions;
using algorithms::TsdfVolume;

/// The exact depth (along the optical axis) of a sphere of `radius` at `centre`, 0 off it.
Image<float> SphereDepth(const PinholeCamera& k, const Eigen::Isometry3d& world_from_depth, const Eigen::Vector3d& centre,
                         double radius) {
  Image<float> depth(k.width, k.height);
  const Eigen::Vector3d e = world_from_depth.translation() - centre;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d = world_from_depth.linear() * k.Unproject3d(u, v, 1.0);  // z component 1 in the camera
      const double a = d.squaredNorm(), b = 2 * e.dot(d), c = e.squaredNorm() - radius * radius;
      const double disc = b * b - 4 * a * c;
      if (disc < 0) continue;
      const double s = (-b - std::sqrt(disc)) / (2 * a);
      if (s > 0) depth(u, v) = static_cast<float>(s);
    }
  return depth;
}

/// The sphere of radius 0.3 m at the origin fused from six views 1.2 m away along the axes.
TsdfVolume FusedSphere(const TsdfOptions& options = {}) {
  TsdfVolume volume(options);
  const PinholeCamera k;
  for (int axis = 0; axis < 3; ++axis)
    for (const double sign : {-1.0, 1.0}) {
      const Eigen::Isometry3d pose = LookFrom(sign * 1.2 * Eigen::Vector3d::Unit(axis), Eigen::Vector3d::Zero());
      volume.Integrate(SphereDepth(k, pose, Eigen::Vector3d::Zero(), 0.3), k, pose);
    }
  return volume;
}


TEST(Tsdf, APlaneTwoMetresAwayIsMeshedWithinAMillimetreFacingTheCamera) {
  const PinholeCamera k;
  Image<float> depth(k.width, k.height);
  depth.Fill(2.f);
  TsdfVolume volume;
  volume.Integrate(depth, k, Eigen::Isometry3d::Identity());
  const ColoredMesh mesh = volume.ExtractMesh();
  ASSERT_GT(mesh.triangles.size(), 1000u);
  double worst = 0;
  for (const auto& p : mesh.vertices) worst = std::max(worst, std::abs(p.z() - 2.0));
  EXPECT_LT(worst, 0.001);
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f n = (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    if (n.norm() > 1e-12f) {
      ASSERT_LT(n.z(), 0.f) << "front faces towards the camera (-z)";
    }
  }
  const auto [distance, weight] = volume.At({0, 0, 1.985});
  EXPECT_NEAR(distance, 0.015, 0.0051);  // the voxel centre nearest 1.985 m is at 1.985 (+- half a voxel)
  EXPECT_EQ(weight, 1.f);
}

// Half a wall seen (the left half of the image): across the edge of what was observed, a cell
// with some corners unobserved has no value when all eight are asked for, and with
// sample_coverage 0.5 the blend of the observed ones, exact for the wall's distance, with the
// gradient of that blend (central differences agree).
TEST(Tsdf, SampleBlendsTheObservedCornersOfAPartlySeenCell) {
  const PinholeCamera k;
  Image<float> depth(k.width, k.height);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width / 2; ++u) depth(u, v) = 2.f;
  TsdfOptions all, part;
  part.sample_coverage = 0.5;
  TsdfVolume whole(all), partial(part);
  whole.Integrate(depth, k, Eigen::Isometry3d::Identity());
  partial.Integrate(depth, k, Eigen::Isometry3d::Identity());
  int edge = 0;
  for (double x = -0.03; x < 0.03; x += 0.0005) {
    const Eigen::Vector3d p(x, 0.0023, 1.9837);
    double d1 = 0, d2 = 0;
    Eigen::Vector3d g1, g2;
    const bool one = whole.Sample(p, &d1, &g1), two = partial.Sample(p, &d2, &g2);
    if (one) {  // all eight observed: the same either way
      ASSERT_TRUE(two);
      EXPECT_EQ(d1, d2);
      EXPECT_EQ(g1, g2);
    }
    if (one || !two) continue;
    ++edge;
    EXPECT_NEAR(d2, 2.0 - p.z(), 1e-4) << "x " << x;
    for (int axis = 0; axis < 3; ++axis) {
      const Eigen::Vector3d h = 1e-5 * Eigen::Vector3d::Unit(axis);
      double dp = 0, dm = 0;
      Eigen::Vector3d g;
      ASSERT_TRUE(partial.Sample(p + h, &dp, &g) && partial.Sample(p - h, &dm, &g));
      EXPECT_NEAR(g2[axis], (dp - dm) / 2e-5, 1e-3) << "x " << x << " axis " << axis;
    }
  }
  EXPECT_GT(edge, 0) << "no partly seen cell found";
  part.sample_coverage = 0;
  EXPECT_THROW(part.Check(), InputError);
}

TEST(Tsdf, ASphereFromSixViewsIsMeshedWithinAMillimetreAndClosed) {
  const ColoredMesh mesh = FusedSphere().ExtractMesh();
  ASSERT_GT(mesh.vertices.size(), 5000u);
  double sum = 0, worst = 0;
  for (const auto& p : mesh.vertices) {
    const double e = std::abs(p.cast<double>().norm() - 0.3);
    sum += e, worst = std::max(worst, e);
  }
  EXPECT_LT(sum / mesh.vertices.size(), 0.0005) << "mean distance to the sphere (m)";  // 0.23 mm measured
  EXPECT_LT(worst, 0.0025) << "largest distance to the sphere (m)";                      // 1.9 mm, at the silhouettes
  // Closed: each edge in exactly two triangles, once each way; Euler characteristic 2.
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : mesh.triangles)
    for (int j = 0; j < 3; ++j) ++directed[{t[j], t[(j + 1) % 3]}];
  size_t edges = 0;
  for (const auto& [e, n] : directed) {
    ASSERT_EQ(n, 1) << "edge " << e.first << "-" << e.second << " twice the same way";
    ASSERT_EQ(directed.count({e.second, e.first}), 1u) << "edge " << e.first << "-" << e.second << " on one triangle only";
    if (e.first < e.second) ++edges;
  }
  const long euler = static_cast<long>(mesh.vertices.size()) - static_cast<long>(edges) + static_cast<long>(mesh.triangles.size());
  EXPECT_EQ(euler, 2);
  // Facing out: the triangles' normals point away from the centre.
  size_t outward = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f n = (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    outward += n.dot(mesh.vertices[t[0]]) > 0;
  }
  EXPECT_GT(outward, 0.99 * mesh.triangles.size());
}

// world_from_depth: the same wall seen from two cameras, one turned and moved, lands in the
// same place.
TEST(Tsdf, TwoCamerasSeeingTheSameWallAgree) {
  const PinholeCamera k;
  const Eigen::Vector3d centre(0, 0, 0);
  const double radius = 0.3;
  for (const Eigen::Vector3d& eye : {Eigen::Vector3d(0, -1.5, 0.2), Eigen::Vector3d(1.0, -1.0, 0.5)}) {
    const Eigen::Isometry3d pose = LookFrom(eye, centre);
    TsdfVolume volume;
    volume.Integrate(SphereDepth(k, pose, centre, radius), k, pose);
    const ColoredMesh mesh = volume.ExtractMesh();
    ASSERT_GT(mesh.vertices.size(), 1000u);
    double sum = 0;
    for (const auto& p : mesh.vertices) sum += std::abs((p.cast<double>() - centre).norm() - radius);
    EXPECT_LT(sum / mesh.vertices.size(), 0.002) << "from " << eye.transpose();
  }
}

TEST(Tsdf, ColourIsAveragedAndInterpolated) {
  const PinholeCamera k;
  Image<float> depth(k.width, k.height);
  depth.Fill(1.5f);
  Image<Rgb8> red(k.width, k.height), blue(k.width, k.height);
  red.Fill(Rgb8{200, 0, 0});
  blue.Fill(Rgb8{0, 0, 100});
  TsdfVolume volume;
  volume.Integrate(depth, k, Eigen::Isometry3d::Identity(), &red);
  volume.Integrate(depth, k, Eigen::Isometry3d::Identity(), &blue);
  const ColoredMesh mesh = volume.ExtractMesh();
  ASSERT_FALSE(mesh.colors.empty());
  ASSERT_EQ(mesh.colors.size(), mesh.vertices.size());
  for (const auto& c : mesh.colors) {
    ASSERT_NEAR(c.x(), 100 / 255.0, 1e-5);
    ASSERT_NEAR(c.y(), 0, 1e-6);
    ASSERT_NEAR(c.z(), 50 / 255.0, 1e-5);
  }
}

TEST(Tsdf, SameBytesWithOneThreadOrTwo) {
  std::vector<ColoredMesh> meshes;
  for (const int threads : {1, 2}) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    meshes.push_back(FusedSphere().ExtractMesh());
  }
  ASSERT_EQ(meshes[0].vertices.size(), meshes[1].vertices.size());
  ASSERT_EQ(meshes[0].triangles.size(), meshes[1].triangles.size());
  EXPECT_EQ(0, std::memcmp(meshes[0].vertices.data(), meshes[1].vertices.data(), meshes[0].vertices.size() * sizeof(Eigen::Vector3f)));
  EXPECT_EQ(0, std::memcmp(meshes[0].triangles.data(), meshes[1].triangles.data(), meshes[0].triangles.size() * sizeof(Eigen::Vector3i)));
}

// A surface needs min_weight observations at every corner of its cubes; nothing integrated
// gives nothing; bad options and mismatched images are input errors naming the option.
TEST(Tsdf, WeightsEmptyInputsAndBadOptions) {
  TsdfOptions two;
  two.min_weight = 2;
  TsdfVolume once(two);
  const PinholeCamera k;
  Image<float> depth(k.width, k.height);
  depth.Fill(2.f);
  once.Integrate(depth, k, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(once.ExtractMesh().triangles.empty());
  once.Integrate(depth, k, Eigen::Isometry3d::Identity());
  EXPECT_FALSE(once.ExtractMesh().triangles.empty());

  TsdfVolume empty;
  empty.Integrate(Image<float>(k.width, k.height), k, Eigen::Isometry3d::Identity());
  EXPECT_EQ(empty.BlockCount(), 0u);
  EXPECT_TRUE(empty.ExtractMesh().vertices.empty());

  const auto message = [](TsdfOptions o) {
    try {
      TsdfVolume v(o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  TsdfOptions o;
  o.voxel_m = 0;
  EXPECT_EQ(message(o).rfind("voxel_m:", 0), 0u) << message(o);
  o = {}, o.truncation_m = 0.005;
  EXPECT_EQ(message(o).rfind("truncation_m:", 0), 0u) << message(o);
  o = {}, o.min_weight = 100;
  EXPECT_EQ(message(o).rfind("min_weight:", 0), 0u) << message(o);
  o = {}, o.max_weight = std::nan("");
  EXPECT_EQ(message(o).rfind("max_weight:", 0), 0u) << message(o);
  EXPECT_THROW(empty.Integrate(Image<float>(320, 240), k, Eigen::Isometry3d::Identity()), InputError);
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation().x() = 6000;  // beyond +-5.2 km at 1 cm voxels
  EXPECT_THROW(empty.Integrate(depth, k, far), InputError);
}

}  // namespace
}  // namespace kinsim

namespace kinsim {
namespace {
// Noise averages down as sigma / sqrt(N): a wall 2 m before a static Kinect with the
// statistical model (no device bias), fused from 1 and from 64 frames; the meshes' spread about
// the wall falls by sqrt(64) = 8, within 20 % (5.2 mm to 0.67 mm, 7.7x, measured).
TEST(Tsdf, NoiseAveragesDownAsOneOverRootN) {
  const sim::Scenario s = sim::ParseScenario(
      "name: t\nsensors:\n  - {name: k0, noise: statistical, params: {bias: none}, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}\n"
      "objects:\n  - {name: wall, class: background, shape: {box: {size: [8, 0.1, 6]}}, pose: {position: [0, 2.05, 1]}, "
      "material: {ir_reflectance: 0.9}}\n",
      "t.yaml");
  sim::Simulator simulator(s, sim::SimOptions{/*render_rgb=*/false});
  const sim::SensorSpec& sensor = s.sensors[0];
  const auto spread = [&](int frames) {
    TsdfVolume volume;
    sim::FrameTruth truth;
    std::vector<sim::SensorFrame> out;
    for (int f = 0; f < frames; ++f) {
      simulator.Render(f, 7, &truth, &out);
      volume.Integrate(out[0].noisy.depth_m, sensor.params.depth, sensor.world_from_depth);
    }
    const ColoredMesh mesh = volume.ExtractMesh();
    double sum2 = 0;
    size_t n = 0;
    for (const auto& p : mesh.vertices)
      if (std::abs(p.x()) < 0.8 && std::abs(p.z() - 1) < 0.6) sum2 += (p.y() - 2.0) * (p.y() - 2.0), ++n;  // the wall's middle
    EXPECT_GT(n, 10000u);
    return std::sqrt(sum2 / n);
  };
  const double one = spread(1), many = spread(64);
  EXPECT_NEAR(one / many, 8.0, 1.6) << 1e3 * one << " mm from one frame, " << 1e3 * many << " mm from 64";  // 7.7 measured
}
/// The fusion and pre-scan variants alone (not the global registry, whose PCL families the
/// sanitizer build of this test would have to instrument).
const algorithms::Registry& FusionRegistry() {
  static const algorithms::Registry r = [] {
    algorithms::Registry registry;
    algorithms::RegisterFusion(registry);
    algorithms::RegisterPrescan(registry);
    return registry;
  }();
  return r;
}

// The task's variant: a frame whose colour camera is its depth camera gets its own colours
// (the registration is the identity); a static model of the left half of a wall leaves only
// the right half fused, up to the skip distance.
TEST(FusionTask, RegisteredColourAndTheStaticModelLeftOut) {
  algorithms::RgbdFrame frame;
  frame.depth_camera = frame.rgb_camera = PinholeCamera();
  const PinholeCamera& k = frame.depth_camera;
  frame.depth_m = Image<float>(k.width, k.height);
  frame.depth_m.Fill(2.f);
  frame.rgb = Image<Rgb8>(k.width, k.height);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) frame.rgb(u, v) = u < k.width / 2 ? Rgb8{255, 0, 0} : Rgb8{0, 0, 255};
  Image<Rgb8> registered;
  algorithms::RegisterColor(frame, &registered);
  for (int v = 0; v < k.height; v += 7)
    for (int u = 0; u < k.width; u += 5) ASSERT_EQ(registered(u, v).r, frame.rgb(u, v).r) << u << " " << v;

  const algorithms::Registry& registry = FusionRegistry();
  auto all = registry.MakeAs<algorithms::Fusion>("fusion.tsdf");
  all->Integrate(frame);
  const ColoredMesh whole = all->Mesh();
  auto part = registry.MakeAs<algorithms::Fusion>("fusion.tsdf", {{"static_skip_m", 0.03}});
  std::vector<Eigen::Vector3f> left;  // the wall's left half (x < 0), every 5 mm
  for (float x = -2.f; x < 0.f; x += 0.005f)
    for (float y = -1.7f; y < 1.7f; y += 0.005f) left.emplace_back(x, y, 2.f);
  part->SetStaticModel(left);
  part->Integrate(frame);
  const ColoredMesh right = part->Mesh();
  ASSERT_GT(whole.vertices.size(), 1000u);
  ASSERT_GT(right.vertices.size(), 1000u);
  float min_x = 1e9f;
  for (const auto& p : right.vertices) min_x = std::min(min_x, p.x());
  EXPECT_GE(min_x, 0.025f);  // 3 cm from the model, less the half voxel a surface reaches
  EXPECT_NEAR(static_cast<double>(right.vertices.size()) / whole.vertices.size(), 0.5, 0.05);
  for (size_t i = 0; i < whole.vertices.size(); ++i) {
    const float x = whole.vertices[i].x();
    if (std::abs(x) < 0.05f) continue;  // the colour edge blurs over a voxel
    ASSERT_NEAR(whole.colors[i].x(), x < 0 ? 1.f : 0.f, 1e-5) << whole.vertices[i].transpose();
    ASSERT_NEAR(whole.colors[i].z(), x < 0 ? 0.f : 1.f, 1e-5);
  }
}

/// The inside of a 4 x 5 x 3 m room turned by `yaw` about z, with a 1 x 1 x 1 m crate on its
/// floor, as views from the room's middle would fuse them (ideal depth from six directions).
algorithms::RoomModel ScanBoxRoom(double yaw_deg) {
  algorithms::RoomScanOptions o;
  // 2 cm voxels: the planes' fits need no more, and the test stays quick under the sanitizers.
  auto scanner = FusionRegistry().MakeAs<algorithms::RoomScanner>(
      "prescan.room",
      {{"voxel_m", 0.02}, {"truncation_m", 0.06}, {"min_component_vertices", 300.0}, {"plane_min_weight", 0.0}});  // a wall is seen once or twice
  const PinholeCamera k;
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d eye(0, -1.2, 1.6);
  // Exact depth of the room's inside (walls at x = +-2, y = +-2.5, floor 0, ceiling 3, turned)
  // and of the crate's outside ([0.3, 1.3] x [0.5, 1.5] x [0, 1]).
  const auto render = [&](const Eigen::Isometry3d& pose) {
    Image<float> depth(k.width, k.height);
    for (int v = 0; v < k.height; ++v)
      for (int u = 0; u < k.width; ++u) {
        const Eigen::Vector3d ray = pose.linear() * k.Unproject3d(u, v, 1.0);
        const Eigen::Vector3d o_room = turn.transpose() * pose.translation(), d = turn.transpose() * ray;
        double t = 1e9;
        const double lo[3] = {-2, -2.5, 0}, hi[3] = {2, 2.5, 3};
        for (int a = 0; a < 3; ++a)
          if (std::abs(d[a]) > 1e-12) t = std::min(t, ((d[a] > 0 ? hi[a] : lo[a]) - o_room[a]) / d[a]);
        const double clo[3] = {0.3, 0.5, 0}, chi[3] = {1.3, 1.5, 1};
        double t0 = 0, t1 = 1e9;
        for (int a = 0; a < 3; ++a) {
          if (std::abs(d[a]) < 1e-12) {
            if (o_room[a] < clo[a] || o_room[a] > chi[a]) t0 = 1e9;
            continue;
          }
          double ta = (clo[a] - o_room[a]) / d[a], tb = (chi[a] - o_room[a]) / d[a];
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta), t1 = std::min(t1, tb);
        }
        if (t0 <= t1 && t0 > 0) t = std::min(t, t0);
        depth(u, v) = static_cast<float>(t);  // z = t, the ray's z being 1 in the camera
      }
    return depth;
  };
  for (int view = 0; view < 8; ++view) {
    const double a = 2 * M_PI * view / 8;
    const Eigen::Vector3d target = eye + Eigen::Vector3d(std::cos(a), std::sin(a), view % 2 ? 0.5 : -0.6);
    algorithms::RgbdFrame frame;
    frame.depth_camera = frame.rgb_camera = k;
    frame.world_from_depth = LookFrom(turn * eye, turn * target);
    frame.down = (frame.world_from_depth.linear().transpose() * -Eigen::Vector3d::UnitZ()).cast<float>();
    frame.depth_m = render(frame.world_from_depth);
    scanner->AddFrame(frame);
  }
  return scanner->Finish();
}

// The surface of the axis-aligned box [lo, hi] (cm, integers) as a grid of 1 cm, its vertices
// shared with what `mesh` already holds at the same points (`index`: by cm coordinates).
void AddBoxSurface(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi, std::map<std::tuple<int, int, int>, int>* index,
                   ColoredMesh* mesh) {
  const auto vertex = [&](int x, int y, int z) {
    const auto [it, added] = index->try_emplace({x, y, z}, static_cast<int>(mesh->vertices.size()));
    if (added) mesh->vertices.push_back(Eigen::Vector3f(x, y, z) * 0.01f);
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (const int side : {lo[axis], hi[axis]}) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      for (int i = lo[a]; i < hi[a]; ++i)
        for (int j = lo[b]; j < hi[b]; ++j) {
          int q[4];
          for (int c = 0; c < 4; ++c) {
            Eigen::Vector3i p;
            p[axis] = side, p[a] = i + (c == 1 || c == 2), p[b] = j + (c >= 2);
            q[c] = vertex(p.x(), p.y(), p.z());
          }
          mesh->triangles.emplace_back(q[0], q[1], q[2]);
          mesh->triangles.emplace_back(q[0], q[2], q[3]);
        }
    }
}

// The room's split on an exact mesh (the floor z = 0 its one plane, 1 cm triangles): a lamp
// whose 3 cm base and pole are apart by 3 cm gaps (the holes noise leaves in a thin part) is
// one piece with its base; a 5 cm mat on the floor is the room's; two crates 10 cm apart are
// two; the lamp's and crate's feet below room_core_m are the room's.
TEST(Prescan, SplitsTheRoomWithHysteresisAndJoinsAcrossNarrowGaps) {
  algorithms::RoomModel m;
  std::map<std::tuple<int, int, int>, int> index;
  AddBoxSurface({-200, -200, -1}, {200, 200, 0}, &index, &m.mesh);    // the floor's slab
  AddBoxSurface({30, 50, 0}, {130, 150, 100}, &index, &m.mesh);       // crate
  AddBoxSurface({140, 50, 0}, {180, 90, 50}, &index, &m.mesh);        // crate 10 cm from it
  AddBoxSurface({-120, 80, 0}, {-90, 110, 3}, &index, &m.mesh);       // lamp: base,
  AddBoxSurface({-108, 92, 6}, {-102, 98, 50}, &index, &m.mesh);      // pole, 3 cm above it,
  AddBoxSurface({-108, 92, 53}, {-102, 98, 120}, &index, &m.mesh);    // pole, 3 cm above that
  AddBoxSurface({-100, -150, 0}, {0, -90, 5}, &index, &m.mesh);       // mat
  m.planes = {{0, 0, 1, 0}};
  algorithms::RoomScanOptions o;
  o.min_component_vertices = 500;
  algorithms::SplitRoom(o, &m);
  ASSERT_EQ(m.part.size(), m.mesh.vertices.size());
  EXPECT_EQ(m.components, 3);
  // Each box's part by a vertex of it off the floor.
  const auto part_at = [&](int x, int y, int z) { return m.part[index.at({x, y, z})]; };
  const int crate = part_at(30, 50, 100), crate2 = part_at(140, 50, 50), lamp = part_at(-120, 80, 3);
  EXPECT_GT(crate, 0);
  EXPECT_GT(crate2, 0);
  EXPECT_NE(crate, crate2);
  EXPECT_GT(lamp, 0);
  EXPECT_NE(lamp, crate);
  EXPECT_EQ(part_at(-108, 92, 6), lamp);
  EXPECT_EQ(part_at(-108, 92, 50), lamp);
  EXPECT_EQ(part_at(-108, 92, 120), lamp);
  EXPECT_EQ(part_at(-100, -150, 5), algorithms::RoomModel::kRoomPart);  // the mat's top
  EXPECT_EQ(part_at(-50, -120, 5), algorithms::RoomModel::kRoomPart);
  EXPECT_EQ(part_at(30, 50, 1), algorithms::RoomModel::kRoomPart);      // the crate's foot
  EXPECT_EQ(part_at(30, 50, 2), crate);
  EXPECT_EQ(part_at(0, 0, 0), algorithms::RoomModel::kRoomPart);
  // A wider gap parts the lamp; a narrower band leaves the mat furniture.
  o.join_distance_m = 0.025;
  algorithms::SplitRoom(o, &m);
  EXPECT_NE(part_at(-108, 92, 50), part_at(-108, 92, 120));
  EXPECT_EQ(part_at(-120, 80, 3), algorithms::RoomModel::kRoomPart);  // the base, alone in the band
  o = algorithms::RoomScanOptions{};
  o.min_component_vertices = 500;
  o.room_distance_m = 0.04;
  algorithms::SplitRoom(o, &m);
  EXPECT_GT(part_at(-100, -150, 5), 0);
  EXPECT_EQ(m.components, 4);
}

// A room seen from its middle: its six planes within 0.1 degree and 5 mm, whatever its yaw;
// the crate on the floor is the one piece of furniture, its vertices off the room's planes.
TEST(Prescan, FindsTheSixPlanesOfARoomAndTheCrateOnItsFloor) {
  for (const double yaw : {0.0, 27.0}) {
    const algorithms::RoomModel m = ScanBoxRoom(yaw);
    ASSERT_EQ(m.planes.size(), 6u) << "yaw " << yaw;
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(yaw * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    // Expected (normal into the room, distance from the origin) in the room's own axes.
    const std::vector<std::pair<Eigen::Vector3d, double>> expected = {
        {Eigen::Vector3d::UnitZ(), 0}, {-Eigen::Vector3d::UnitZ(), 3}, {-Eigen::Vector3d::UnitX(), 2},
        {Eigen::Vector3d::UnitX(), 2}, {-Eigen::Vector3d::UnitY(), 2.5}, {Eigen::Vector3d::UnitY(), 2.5}};
    for (const auto& [normal, distance] : expected) {
      const Eigen::Vector3d n = turn * normal;
      bool found = false;
      for (const Eigen::Vector4d& p : m.planes)
        if (p.head<3>().dot(n) > std::cos(0.1 * M_PI / 180) && std::abs(p[3] - distance) < 0.005) found = true;
      EXPECT_TRUE(found) << "yaw " << yaw << ": no plane " << normal.transpose() << " at " << distance;
    }
    ASSERT_EQ(m.components, 1) << "yaw " << yaw;
    int crate = 0;
    for (size_t i = 0; i < m.part.size(); ++i) {
      if (m.part[i] != 1) continue;
      ++crate;
      const Eigen::Vector3d p = turn.transpose() * m.mesh.vertices[i].cast<double>();
      ASSERT_TRUE(p.x() > 0.25 && p.x() < 1.35 && p.y() > 0.45 && p.y() < 1.55 && p.z() < 1.05) << p.transpose();
    }
    EXPECT_GT(crate, 2500);  // 1 m^2 of top and 4 sides of 1 m^2, less what the views miss, at 2 cm
  }
}

}  // namespace
}  // namespace kinsim
