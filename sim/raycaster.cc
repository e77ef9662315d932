#include "sim/raycaster.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <utility>

#include "core/check.h"
#include "sim/motion.h"

namespace kinsim::sim {
namespace {

// Embree reports errors through a callback on the calling thread; we keep the message and
// throw from our own frame after the call (throwing through Embree's C frames is undefined).
thread_local std::string last_embree_error;

const char* ErrorName(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
    default: return "unknown error";
  }
}

void OnEmbreeError(void*, RTCError code, const char* message) {
  last_embree_error = std::string(ErrorName(code)) + (message ? std::string(": ") + message : "");
}

/// RAII Embree device whose errors become exceptions.
class Device {
 public:
  Device() {
    device_ = rtcNewDevice(("verbose=0,isa=" + EmbreeIsa()).c_str());
    if (device_ == nullptr) throw RuntimeError("Embree: cannot create a device");
    rtcSetDeviceErrorFunction(device_, OnEmbreeError, nullptr);
  }
  ~Device() { rtcReleaseDevice(device_); }
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;
  RTCDevice get() const { return device_; }
  void ThrowIfError(const char* what) const {
    if (rtcGetDeviceError(device_) != RTC_ERROR_NONE)
      throw RuntimeError(std::string("Embree: ") + what + ": " + last_embree_error);
  }

 private:
  RTCDevice device_ = nullptr;
};

/// RAII ownership of one Embree handle (scene or geometry), released by `Release`.
template <typename Handle, void (*Release)(Handle)>
class Owned {
 public:
  explicit Owned(Handle h = nullptr) : h_(h) {}
  ~Owned() { if (h_) Release(h_); }
  Owned(Owned&& o) noexcept : h_(o.h_) { o.h_ = nullptr; }
  Owned& operator=(Owned&& o) noexcept {
    std::swap(h_, o.h_);
    return *this;
  }
  Owned(const Owned&) = delete;
  Owned& operator=(const Owned&) = delete;
  Handle get() const { return h_; }

 private:
  Handle h_;
};
using SceneHandle = Owned<RTCScene, rtcReleaseScene>;
using GeometryHandle = Owned<RTCGeometry, rtcReleaseGeometry>;

// Packet width and coherence are compile-time choices, measured on the render benchmark:
// 8-wide coherent packets of 4 x 2 pixels are the fastest here. 16-wide coherent packets
// never return from rtcOccluded16 over instanced scenes in Embree 3.13.5 (a library bug), and
// incoherent 16-wide packets are slower than 8-wide coherent ones.
#ifndef KINSIM_COHERENT
#define KINSIM_COHERENT 1
#endif
#ifndef KINSIM_PACKET_WIDTH
#define KINSIM_PACKET_WIDTH 8
#endif
template <int N>
struct PacketTraits;
template <>
struct PacketTraits<8> {
  using RayHit = RTCRayHit8;
  using Ray = RTCRay8;
  using Hit = RTCHit8;
  static void Intersect(const int* valid, RTCScene s, RTCIntersectContext* c, RayHit* rh) { rtcIntersect8(valid, s, c, rh); }
  static void Occluded(const int* valid, RTCScene s, RTCIntersectContext* c, Ray* r) { rtcOccluded8(valid, s, c, r); }
};
template <>
struct PacketTraits<16> {
  using RayHit = RTCRayHit16;
  using Ray = RTCRay16;
  using Hit = RTCHit16;
  static void Intersect(const int* valid, RTCScene s, RTCIntersectContext* c, RayHit* rh) { rtcIntersect16(valid, s, c, rh); }
  static void Occluded(const int* valid, RTCScene s, RTCIntersectContext* c, Ray* r) { rtcOccluded16(valid, s, c, r); }
};
using Packet = PacketTraits<KINSIM_PACKET_WIDTH>;
constexpr int kLanes = KINSIM_PACKET_WIDTH;
constexpr int kBlockW = 4;
constexpr int kBlockH = kLanes / kBlockW;
constexpr float kShadowEpsilon = 1e-4f;  // fraction of the surface-to-projector distance

}  // namespace

// Embree, left to itself, picks its kernels by the CPU (SSE4.2, AVX, AVX2
// or AVX-512), and they disagree now and then on a ray that grazes an edge: a primary or a
// shadow ray hits on one and misses on another (1 pixel in 45 frames of actor_chair between
// SSE4.2 and AVX2), which is enough to move a RANSAC draw downstream. So the ISA is pinned:
// AVX2 wherever the CPU has it (every x86-64-v3 machine, AVX-512 ones included), else SSE4.2;
// KINSIM_EMBREE_ISA (sse4.2, avx, avx2, avx512) overrides it.
std::string EmbreeIsa() {
  if (const char* isa = std::getenv("KINSIM_EMBREE_ISA"); isa != nullptr && *isa != '\0') {
    const std::string value = isa;
    KINSIM_THROW_UNLESS(value == "sse4.2" || value == "avx" || value == "avx2" || value == "avx512",
                        "KINSIM_EMBREE_ISA='", value, "': must be sse4.2, avx, avx2 or avx512");
    return value;
  }
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") ? "avx2" : "sse4.2";
}

struct RayScene::Impl {
  const Scenario& scenario;
  MotionMode mode;
  Device device;
  SceneHandle top{nullptr};
  std::vector<SceneHandle> object_scenes;    // kInstances: one per object
  std::vector<GeometryHandle> geometries;    // every geometry we created
  std::vector<RTCGeometry> instances;        // kInstances: per object
  // kGeometryUpdates: per Embree geomID, the object it belongs to and its source part.
  struct FlatGeometry {
    RTCGeometry geometry;
    int object;
    int part;  // -1 for an exact sphere
    float* vertices;
  };
  std::vector<FlatGeometry> flat;
  std::vector<FlatGeometry> skinned_geometry;  // every geometry of a skinned object, either mode
  std::vector<int> object_of_geom;  // geomID -> object (flat mode)
  std::vector<int> flat_of_geom;    // geomID -> index into `flat` (flat mode)
  std::vector<bool> moving;
  // geometry_from_world of each object at the current time, in double: the object's frame in
  // instance mode, the identity in flat mode (whose vertices are placed in the world).
  std::vector<Eigen::Isometry3d> geometry_from_world;

  Impl(const Scenario& s, MotionMode m) : scenario(s), mode(m) {}

  RTCGeometry NewGeometry(RTCGeometryType type) {
    RTCGeometry g = rtcNewGeometry(device.get(), type);
    device.ThrowIfError("rtcNewGeometry");
    geometries.emplace_back(g);
    return g;
  }

  // Adds object `o`'s geometry to `scene`, transformed by `world_from_object` (identity for
  // instance mode, where the instance carries the transform).
  void AddObjectGeometry(RTCScene scene, int o, const Eigen::Isometry3f& xf, RTCBuildQuality quality) {
    const Mesh& mesh = *scenario.objects[o].mesh;
    if (mesh.exact_sphere_radius) {
      RTCGeometry g = NewGeometry(RTC_GEOMETRY_TYPE_SPHERE_POINT);
      float* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0,
                                                             RTC_FORMAT_FLOAT4, 4 * sizeof(float), 1));
      device.ThrowIfError("sphere buffer");
      const Eigen::Vector3f c = xf.translation();
      v[0] = c.x(); v[1] = c.y(); v[2] = c.z(); v[3] = *mesh.exact_sphere_radius;
      rtcSetGeometryBuildQuality(g, quality);
      rtcCommitGeometry(g);
      const unsigned id = rtcAttachGeometry(scene, g);
      device.ThrowIfError("sphere geometry");
      Register(id, g, o, -1, v);
      return;
    }
    for (size_t p = 0; p < mesh.parts.size(); ++p) {
      const MeshPart& part = mesh.parts[p];
      // Triangles of zero area (collinear vertices, as the apex of a cone can make) have no
      // surface: Embree's float arithmetic still reports hits on some, with a normal that is
      // rounding noise, so they are left out of its buffers.
      std::vector<Eigen::Vector3f> placed(part.positions.size());
      for (size_t i = 0; i < part.positions.size(); ++i) placed[i] = xf * part.positions[i];
      std::vector<uint32_t> kept;
      kept.reserve(part.triangles.size() * 3);
      for (const auto& tri : part.triangles) {
        const Eigen::Vector3d a = placed[tri[0]].cast<double>();
        const Eigen::Vector3d e1 = placed[tri[1]].cast<double>() - a, e2 = placed[tri[2]].cast<double>() - a;
        if (e1.cross(e2).squaredNorm() == 0.0) continue;
        kept.insert(kept.end(), {tri[0], tri[1], tri[2]});
      }
      if (kept.empty()) continue;
      RTCGeometry g = NewGeometry(RTC_GEOMETRY_TYPE_TRIANGLE);
      float* v = static_cast<float*>(rtcSetNewGeometryBuffer(
          g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), placed.size()));
      uint32_t* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
          g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), kept.size() / 3));
      device.ThrowIfError("mesh buffers");
      for (size_t i = 0; i < placed.size(); ++i) Eigen::Map<Eigen::Vector3f>(v + 3 * i) = placed[i];
      std::memcpy(idx, kept.data(), kept.size() * sizeof(uint32_t));
      rtcSetGeometryBuildQuality(g, quality);
      rtcCommitGeometry(g);
      const unsigned id = rtcAttachGeometry(scene, g);
      device.ThrowIfError("mesh geometry");
      Register(id, g, o, static_cast<int>(p), v);
      Buffers(o, id) = {v, idx};
      if (scenario.objects[o].skin) skinned_geometry.push_back({g, o, static_cast<int>(p), v});
    }
  }

  /// The vertex and index buffers Embree intersects for geometry `geom_id` of object `o`.
  struct GeometryBuffers {
    const float* vertices = nullptr;   // the geometry's frame: the object's (instances) or the world's
    const uint32_t* triangles = nullptr;
  };
  std::vector<std::vector<GeometryBuffers>> buffers;  // [object][geomID] (instances), [0][geomID] (flat)
  GeometryBuffers& Buffers(int o, unsigned geom_id) {
    const size_t slot = mode == MotionMode::kInstances ? static_cast<size_t>(o) : 0;
    if (buffers.size() <= slot) buffers.resize(slot + 1);
    if (buffers[slot].size() <= geom_id) buffers[slot].resize(geom_id + 1);
    return buffers[slot][geom_id];
  }
  const GeometryBuffers& Buffers(int o, unsigned geom_id) const {
    return buffers[mode == MotionMode::kInstances ? static_cast<size_t>(o) : 0][geom_id];
  }

  void Register(unsigned geom_id, RTCGeometry g, int object, int part, float* vertices) {
    if (mode != MotionMode::kGeometryUpdates) return;
    if (object_of_geom.size() <= geom_id) object_of_geom.resize(geom_id + 1, -1);
    object_of_geom[geom_id] = object;
    if (flat_of_geom.size() <= geom_id) flat_of_geom.resize(geom_id + 1, -1);
    flat_of_geom[geom_id] = static_cast<int>(flat.size());
    flat.push_back({g, object, part, vertices});
  }

  void Build() {
    const int n = static_cast<int>(scenario.objects.size());
    moving.resize(n);
    for (int o = 0; o < n; ++o)
      moving[o] = scenario.Moves(o);
    top = SceneHandle(rtcNewScene(device.get()));
    device.ThrowIfError("rtcNewScene");
    rtcSetSceneBuildQuality(top.get(), RTC_BUILD_QUALITY_MEDIUM);
    if (mode == MotionMode::kInstances) {
      rtcSetSceneFlags(top.get(), RTC_SCENE_FLAG_DYNAMIC);
      rtcSetSceneBuildQuality(top.get(), RTC_BUILD_QUALITY_LOW);
      for (int o = 0; o < n; ++o) {
        object_scenes.emplace_back(rtcNewScene(device.get()));
        RTCScene os = object_scenes.back().get();
        // A skinned object's BVH is rebuilt every frame, at medium quality (binned SAH, no
        // spatial splits): a quarter of the high-quality build's time on the render benchmark.
        const RTCBuildQuality q = scenario.objects[o].skin ? RTC_BUILD_QUALITY_MEDIUM : RTC_BUILD_QUALITY_HIGH;
        if (scenario.objects[o].skin) rtcSetSceneFlags(os, RTC_SCENE_FLAG_DYNAMIC);
        rtcSetSceneBuildQuality(os, q);
        AddObjectGeometry(os, o, Eigen::Isometry3f::Identity(), q);
        rtcCommitScene(os);
        RTCGeometry inst = NewGeometry(RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(inst, os);
        rtcAttachGeometryByID(top.get(), inst, static_cast<unsigned>(o));
        instances.push_back(inst);
        device.ThrowIfError("instance");
      }
    } else {
      bool any_moving = false;
      for (int o = 0; o < n; ++o) any_moving = any_moving || moving[o];
      if (any_moving) rtcSetSceneFlags(top.get(), RTC_SCENE_FLAG_DYNAMIC);
      for (int o = 0; o < n; ++o)
        AddObjectGeometry(top.get(), o, WorldFromObject(scenario, o, 0.0).cast<float>(),
                          moving[o] ? RTC_BUILD_QUALITY_REFIT : RTC_BUILD_QUALITY_HIGH);
    }
  }

  void SetTime(double t, std::vector<Eigen::Isometry3d>* poses, std::vector<PosedMesh>* posed, bool first) {
    const int n = static_cast<int>(scenario.objects.size());
    posed->resize(n);
    for (int o = 0; o < n; ++o)
      if (scenario.objects[o].skin) PoseSkin(*scenario.objects[o].skin, t, &(*posed)[o]);
    poses->resize(n);
    for (int o = 0; o < n; ++o) {
      const int parent = scenario.objects[o].parent;  // earlier than o, so already posed
      (*poses)[o] = parent >= 0 ? (*poses)[parent] * WorldFromObject(scenario.objects[o], t)
                                : WorldFromObject(scenario.objects[o], t);
    }
    geometry_from_world.resize(n);
    for (int o = 0; o < n; ++o)
      geometry_from_world[o] = mode == MotionMode::kInstances ? (*poses)[o].inverse() : Eigen::Isometry3d::Identity();
    if (mode == MotionMode::kInstances) {
      for (const FlatGeometry& sg : skinned_geometry) {
        const auto& pos = (*posed)[sg.object].positions[sg.part];
        for (size_t i = 0; i < pos.size(); ++i) Eigen::Map<Eigen::Vector3f>(sg.vertices + 3 * i) = pos[i];
        rtcUpdateGeometryBuffer(sg.geometry, RTC_BUFFER_TYPE_VERTEX, 0);
        rtcCommitGeometry(sg.geometry);
      }
      for (int o = 0; o < n; ++o)
        if (scenario.objects[o].skin) rtcCommitScene(object_scenes[o].get());
      for (int o = 0; o < n; ++o) {
        if (!first && !moving[o]) continue;
        const Eigen::Matrix<float, 3, 4> m = (*poses)[o].matrix().topRows<3>().cast<float>();
        rtcSetGeometryTransform(instances[o], 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, m.data());
        rtcCommitGeometry(instances[o]);
      }
    } else {
      for (const FlatGeometry& fg : flat) {
        if (!moving[fg.object]) continue;  // static vertices were placed at build time
        const Eigen::Isometry3f xf = (*poses)[fg.object].cast<float>();
        const Mesh& mesh = *scenario.objects[fg.object].mesh;
        if (fg.part < 0) {
          Eigen::Map<Eigen::Vector3f>(fg.vertices) = xf.translation();
        } else {
          const auto& pos = scenario.objects[fg.object].skin ? (*posed)[fg.object].positions[fg.part]
                                                             : mesh.parts[fg.part].positions;
          for (size_t i = 0; i < pos.size(); ++i)
            Eigen::Map<Eigen::Vector3f>(fg.vertices + 3 * i) = xf * pos[i];
        }
        rtcUpdateGeometryBuffer(fg.geometry, RTC_BUFFER_TYPE_VERTEX, 0);
        rtcCommitGeometry(fg.geometry);
      }
    }
    rtcCommitScene(top.get());
    device.ThrowIfError("rtcCommitScene");
  }

  /// The hit that Embree found on lane k, recomputed exactly: its distance along the ray
  /// `org + t dir` (world frame, double) and its geometric normal in the geometry's frame.
  /// Embree's own t divides by approximate reciprocals (rcpps and a Newton step) whose last
  /// bits differ between its SSE, AVX2 and AVX-512 kernels and between CPU vendors, and so did
  /// a millimetre of depth now and then; this is plain IEEE double arithmetic in a fixed order.
  /// Returns false when the primitive is degenerate (then Embree's values stand).
  bool ExactHit(const Packet::Hit& hit, int k, int o, const Eigen::Vector3d& org, const Eigen::Vector3d& dir,
                double* t, Eigen::Vector3d* normal) const {
    const Eigen::Isometry3d& g_from_w = geometry_from_world[o];
    const Eigen::Vector3d go = g_from_w * org;
    const Eigen::Vector3d gd = g_from_w.linear() * dir;
    const Mesh& mesh = *scenario.objects[o].mesh;
    if (mesh.exact_sphere_radius) {
      const float* centre = mode == MotionMode::kGeometryUpdates ? flat[flat_of_geom[hit.geomID[k]]].vertices : nullptr;
      const Eigen::Vector3d c = centre ? Eigen::Vector3d(centre[0], centre[1], centre[2]) : Eigen::Vector3d::Zero();
      const double r = *mesh.exact_sphere_radius;
      const Eigen::Vector3d oc = go - c;
      const double a = gd.dot(gd), b = gd.dot(oc), cc = oc.dot(oc) - r * r;
      const double disc = b * b - a * cc;
      if (!(disc >= 0.0) || !(a > 0.0)) return false;
      const double root = std::sqrt(disc);
      double tt = (-b - root) / a;
      if (tt < 0.0) tt = (-b + root) / a;  // the camera inside the sphere
      *t = tt;
      *normal = oc + tt * gd;
      return true;
    }
    const GeometryBuffers& g = Buffers(o, hit.geomID[k]);
    const uint32_t* tri = g.triangles + 3 * static_cast<size_t>(hit.primID[k]);
    Eigen::Vector3d v[3];
    for (int j = 0; j < 3; ++j) {
      const float* p = g.vertices + 3 * static_cast<size_t>(tri[j]);
      v[j] = Eigen::Vector3d(p[0], p[1], p[2]);
    }
    // Moeller-Trumbore: t = e2 . (s x e1) / (e1 . (dir x e2)).
    const Eigen::Vector3d e1 = v[1] - v[0], e2 = v[2] - v[0];
    const double det = e1.dot(gd.cross(e2));
    *normal = e1.cross(e2);
    if (det == 0.0 || normal->squaredNorm() == 0.0) return false;
    *t = e2.dot((go - v[0]).cross(e1)) / det;
    return std::isfinite(*t);
  }

  int ObjectOf(const Packet::Hit& hit, int k) const {
    return mode == MotionMode::kInstances ? static_cast<int>(hit.instID[0][k])
                                          : object_of_geom[hit.geomID[k]];
  }

  /// Casts the block rows [b0, b1) of `sensor` (each kBlockH pixel rows high), one packet per
  /// kBlockW x kBlockH pixel block; with kFull writes every output, else only counts returns.
  template <bool kFull>
  size_t CastBlockRows(const SensorSpec& sensor,
                       const std::vector<Eigen::Matrix3d>& camera_from_geometry_rotation,
                       int b0,
                       int b1,
                       DepthRender* out) const {
    const KinectParams& kp = sensor.params;
    const PinholeCamera& k = kp.depth;
    const Eigen::Isometry3f world_from_cam = sensor.world_from_depth.cast<float>();
    const Eigen::Matrix3f r_wc = world_from_cam.linear();
    const Eigen::Vector3f origin = world_from_cam.translation();
    const Eigen::Matrix3d r_wc_d = sensor.world_from_depth.linear();
    const Eigen::Vector3d origin_d = sensor.world_from_depth.translation();
    const Eigen::Vector3f projector = kp.WorldFromProjector(sensor.world_from_depth).translation().cast<float>();
    const float zmin = static_cast<float>(kp.depth_min_m), zmax = static_cast<float>(kp.depth_max_m);
    const float inv_fx = static_cast<float>(1.0 / k.fx), inv_fy = static_cast<float>(1.0 / k.fy);
    const float cx = static_cast<float>(k.cx), cy = static_cast<float>(k.cy);
    const bool shadow = kp.shadow;

    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = KINSIM_COHERENT ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    alignas(64) Packet::RayHit rh;
    alignas(64) Packet::Ray sr;
    alignas(64) int valid[kLanes];
    alignas(64) int svalid[kLanes];
    int lane_u[kLanes], lane_v[kLanes];
    float lane_t[kLanes];
    Eigen::Vector3f lane_n[kLanes];
    size_t returns = 0;
    for (int b = b0; b < b1; ++b) {
      for (int u0 = 0; u0 < k.width; u0 += kBlockW) {
        for (int i = 0; i < kLanes; ++i) {
          const int u = u0 + i % kBlockW, v = b * kBlockH + i / kBlockW;
          lane_u[i] = u;
          lane_v[i] = v;
          valid[i] = (u < k.width && v < k.height) ? -1 : 0;
          const Eigen::Vector3f d = r_wc * Eigen::Vector3f((static_cast<float>(u) - cx) * inv_fx,
                                                           (static_cast<float>(v) - cy) * inv_fy, 1.f);
          rh.ray.org_x[i] = origin.x(); rh.ray.org_y[i] = origin.y(); rh.ray.org_z[i] = origin.z();
          rh.ray.dir_x[i] = d.x(); rh.ray.dir_y[i] = d.y(); rh.ray.dir_z[i] = d.z();
          rh.ray.tnear[i] = 0.f;
          rh.ray.tfar[i] = std::numeric_limits<float>::infinity();
          rh.ray.time[i] = 0.f;
          rh.ray.mask[i] = 0xFFFFFFFFu;
          rh.ray.id[i] = i;
          rh.ray.flags[i] = 0;
          rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
        }
        Packet::Intersect(valid, top.get(), &ctx, &rh);
        // Shadow rays from each in-range hit towards the projector; t in [eps, 1 - eps].
        bool any = false;
        for (int i = 0; i < kLanes; ++i) {
          const bool hit = valid[i] && rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
          lane_t[i] = rh.ray.tfar[i];
          if (hit && kFull) {
            // The ray of unit camera z, in double: its parameter t is the z depth.
            const Eigen::Vector3d ray_cam((lane_u[i] - k.cx) / k.fx, (lane_v[i] - k.cy) / k.fy, 1.0);
            const Eigen::Vector3d dir = r_wc_d * ray_cam;
            const int o = ObjectOf(rh.hit, i);
            double t_exact;
            Eigen::Vector3d n_geometry;
            if (ExactHit(rh.hit, i, o, origin_d, dir, &t_exact, &n_geometry)) {
              lane_t[i] = static_cast<float>(t_exact);
              Eigen::Vector3d n = camera_from_geometry_rotation[o] * n_geometry;
              if (n.dot(ray_cam) > 0.0) n = -n;
              lane_n[i] = n.normalized().cast<float>();
            } else {
              Eigen::Vector3f n = camera_from_geometry_rotation[o].cast<float>() *
                                  Eigen::Vector3f(rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]);
              if (n.dot(ray_cam.cast<float>()) > 0) n = -n;
              lane_n[i] = n.normalized();
            }
          }
          const float t = lane_t[i];  // the ray direction has unit camera z: t is depth
          const bool in_range = hit && t >= zmin && t <= zmax;
          svalid[i] = (in_range && shadow) ? -1 : 0;
          any = any || svalid[i];
          const float ts = in_range ? t : 0.f;  // keep inactive lanes finite: Embree reads them
          const float px = origin.x() + ts * rh.ray.dir_x[i];
          const float py = origin.y() + ts * rh.ray.dir_y[i];
          const float pz = origin.z() + ts * rh.ray.dir_z[i];
          sr.org_x[i] = px; sr.org_y[i] = py; sr.org_z[i] = pz;
          sr.dir_x[i] = projector.x() - px; sr.dir_y[i] = projector.y() - py; sr.dir_z[i] = projector.z() - pz;
          sr.tnear[i] = kShadowEpsilon;
          sr.tfar[i] = 1.f - kShadowEpsilon;
          sr.time[i] = 0.f;
          sr.mask[i] = 0xFFFFFFFFu;
          sr.id[i] = i;
          sr.flags[i] = 0;
          valid[i] = in_range ? -1 : 0;  // from here on: "in range"
        }
        if (any) Packet::Occluded(svalid, top.get(), &ctx, &sr);
        for (int i = 0; i < kLanes; ++i) {
          const int u = lane_u[i], v = lane_v[i];
          if (u >= k.width || v >= k.height) continue;
          const bool shadowed = svalid[i] && sr.tfar[i] < 0.f;  // occluded rays get tfar = -inf
          const bool returned = valid[i] && !shadowed;
          returns += returned;
          if constexpr (kFull) {
            out->depth_m(u, v) = returned ? lane_t[i] : 0.f;
            out->shadowed(u, v) = shadowed ? 1 : 0;
            if (rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) {
              out->label(u, v) = 0;
              out->normal_camera(u, v).setZero();
              continue;
            }
            out->label(u, v) = static_cast<uint16_t>(ObjectOf(rh.hit, i) + 1);
            out->normal_camera(u, v) = lane_n[i];
          }
        }
      }
    }
    return returns;
  }

  // Rotation taking each object's hit normals into the camera frame.
  void CameraFromObjectRotations(const SensorSpec& sensor,
                                 const std::vector<Eigen::Isometry3d>& poses,
                                 std::vector<Eigen::Matrix3d>* out) const {
    const Eigen::Matrix3d r_cw = sensor.world_from_depth.linear().transpose();
    out->resize(poses.size());
    for (size_t o = 0; o < poses.size(); ++o)
      (*out)[o] = mode == MotionMode::kInstances ? Eigen::Matrix3d(r_cw * poses[o].linear()) : r_cw;
  }
};

RayScene::RayScene(const Scenario& scenario, MotionMode mode)
    : impl_(std::make_unique<Impl>(scenario, mode)) {
  impl_->Build();
  impl_->SetTime(0.0, &poses_, &posed_, /*first=*/true);
}

RayScene::~RayScene() = default;

void RayScene::SetTime(double t) { impl_->SetTime(t, &poses_, &posed_, /*first=*/false); }

void RayScene::Render(const SensorSpec& sensor, DepthRender* out) const {
  const PinholeCamera& k = sensor.params.depth;
  if (out->depth_m.width() != k.width || out->depth_m.height() != k.height) {
    out->depth_m = Image<float>(k.width, k.height);
    out->label = Image<uint16_t>(k.width, k.height);
    out->normal_camera = Image<Eigen::Vector3f>(k.width, k.height, Eigen::Vector3f::Zero());
    out->shadowed = Image<uint8_t>(k.width, k.height);
  }
  std::vector<Eigen::Matrix3d> rotations;
  impl_->CameraFromObjectRotations(sensor, poses_, &rotations);
  const int block_rows = (k.height + kBlockH - 1) / kBlockH;
  tbb::parallel_for(tbb::blocked_range<int>(0, block_rows, 2), [&](const tbb::blocked_range<int>& r) {
    impl_->CastBlockRows<true>(sensor, rotations, r.begin(), r.end(), out);
  });
}

void RayScene::OtherProjectors(const std::vector<SensorSpec>& sensors, size_t self, DepthRender* out) const {
  const SensorSpec& me = sensors[self];
  const PinholeCamera& k = me.params.depth;
  out->ir_other = Image<float>(k.width, k.height, 0.f);
  const Eigen::Isometry3f world_from_cam = me.world_from_depth.cast<float>();
  const std::vector<sim::ObjectSpec>& objects = impl_->scenario.objects;
  for (size_t o = 0; o < sensors.size(); ++o) {
    if (o == self) continue;
    const SensorSpec& other = sensors[o];
    const Eigen::Isometry3d world_from_proj = other.params.WorldFromProjector(other.world_from_depth);
    const Eigen::Isometry3f proj_from_world = world_from_proj.inverse().cast<float>();
    const Eigen::Vector3f proj = world_from_proj.translation().cast<float>();
    const PinholeCamera& pk = other.params.depth;  // the projector covers the IR camera's field
    tbb::parallel_for(tbb::blocked_range<int>(0, k.height, 8), [&](const tbb::blocked_range<int>& rows) {
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      alignas(64) Packet::Ray ray = {};
      alignas(64) int valid[kLanes];
      float weight[kLanes];
      int where[kLanes];
      int lanes = 0;
      auto flush = [&] {
        if (lanes == 0) return;
        for (int i = lanes; i < kLanes; ++i) valid[i] = 0;
        Packet::Occluded(valid, impl_->top.get(), &ctx, &ray);
        for (int i = 0; i < lanes; ++i)
          if (ray.tfar[i] >= 0.f) out->ir_other.data()[where[i]] += weight[i];
        lanes = 0;
      };
      for (int v = rows.begin(); v < rows.end(); ++v)
        for (int u = 0; u < k.width; ++u) {
          const float z = out->depth_m(u, v);
          if (z <= 0.f) continue;
          const Eigen::Vector3f p = world_from_cam * Eigen::Vector3f(
              (static_cast<float>(u) - static_cast<float>(k.cx)) / static_cast<float>(k.fx) * z,
              (static_cast<float>(v) - static_cast<float>(k.cy)) / static_cast<float>(k.fy) * z, z);
          const Eigen::Vector3f q = proj_from_world * p;
          if (q.z() <= 0.f) continue;
          const float pu = static_cast<float>(pk.fx) * q.x() / q.z() + static_cast<float>(pk.cx);
          const float pv = static_cast<float>(pk.fy) * q.y() / q.z() + static_cast<float>(pk.cy);
          if (pu < -0.5f || pv < -0.5f || pu > pk.width - 0.5f || pv > pk.height - 0.5f) continue;
          const Eigen::Vector3f to_proj = proj - p;
          const float r = to_proj.norm();
          const Eigen::Vector3f n = world_from_cam.linear() * out->normal_camera(u, v);
          const float cos_o = n.dot(to_proj) / r;
          if (cos_o <= 0.f) continue;
          const uint16_t label = out->label(u, v);
          const int i = lanes++;
          valid[i] = -1;
          weight[i] = objects[label - 1].material.ir_reflectance * cos_o / (r * r);
          where[i] = v * k.width + u;
          ray.org_x[i] = p.x(); ray.org_y[i] = p.y(); ray.org_z[i] = p.z();
          ray.dir_x[i] = to_proj.x(); ray.dir_y[i] = to_proj.y(); ray.dir_z[i] = to_proj.z();
          ray.tnear[i] = kShadowEpsilon;
          ray.tfar[i] = 1.f - kShadowEpsilon;
          ray.time[i] = 0.f;
          ray.mask[i] = 0xFFFFFFFFu;
          ray.id[i] = i;
          ray.flags[i] = 0;
          if (lanes == kLanes) flush();
        }
      flush();
    });
  }
}

size_t RayScene::CastBare(const SensorSpec& sensor) const {
  const std::vector<Eigen::Matrix3d> none;
  return tbb::parallel_reduce(
      tbb::blocked_range<int>(0, (sensor.params.depth.height + kBlockH - 1) / kBlockH, 2), size_t{0},
      [&](const tbb::blocked_range<int>& r, size_t acc) {
        return acc + impl_->CastBlockRows<false>(sensor, none, r.begin(), r.end(), nullptr);
      },
      [](size_t a, size_t b) { return a + b; });
}

}  // namespace kinsim::sim
