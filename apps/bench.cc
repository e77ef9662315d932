#include "apps/bench.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <thread>

#include "algorithms/dynamic/dynamic.h"
#include "algorithms/figureground/figureground.h"
#include "algorithms/periodicity/periodicity.h"
#include "algorithms/skin/skin.h"
#include "algorithms/fusion/fusion.h"
#include "algorithms/fusion/tsdf.h"
#include "algorithms/capture/capture.h"
#include "algorithms/nonrigid/tracker.h"
#include "apps/open3d_reference.h"
#include "algorithms/objects/objects.h"
#include "algorithms/pipelines/pipeline.h"
#include "algorithms/planes/planes.h"
#include "algorithms/pose/pose.h"
#include "algorithms/register/register.h"
#include "algorithms/registry.h"
#include "algorithms/track/track.h"
#include "apps/eval/people.h"
#include "apps/evaluate.h"
#include "apps/paths.h"
#include "apps/templates.h"
#include "apps/truth/symmetry.h"
#include "apps/truth/truth.h"
#include "core/atomic_file.h"
#include "core/check.h"
#include "core/stats.h"
#include "sim/motion.h"
#include "sim/noise.h"
#include "sim/raycaster.h"
#include "sim/rgb_renderer.h"
#include "sim/simulator.h"

namespace kinsim::harness {
namespace {

namespace fs = std::filesystem;

using Clock = std::chrono::steady_clock;

/// Several cases timed in interleaved rounds, so a noisy neighbour hits them alike; each
/// case's figure is the median over rounds of the mean ms per call within a round.
class Interleaved {
 public:
  void Add(std::string name, std::function<void(int)> call) { cases_.push_back({std::move(name), std::move(call), {}}); }

  void Run(double seconds_per_case) {
    for (auto& c : cases_) c.call(0);  // warm up
    constexpr int kRounds = 7;
    // Calibrate the number of calls per round from one timed call of each.
    for (auto& c : cases_) {
      const auto t0 = Clock::now();
      c.call(1);
      const double s = std::chrono::duration<double>(Clock::now() - t0).count();
      c.calls = std::max(1, static_cast<int>(seconds_per_case / kRounds / std::max(s, 1e-6)));
    }
    // Every round of a case makes the same calls on the same frames (2, 3, ...), whatever
    // the other cases do: the median is over rounds of the same work, and a case and its
    // reference that make as many calls see the same inputs.
    for (int r = 0; r < kRounds; ++r)
      for (auto& c : cases_) {
        const auto t0 = Clock::now();
        for (int i = 0; i < c.calls; ++i) c.call(2 + i);
        c.ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / c.calls);
      }
  }

  double Median(const std::string& name) const {
    for (const auto& c : cases_)
      if (c.name == name) {
        std::vector<double> ms = c.ms;
        return MedianInPlace(ms);
      }
    KINSIM_DEMAND(false);
    return 0;
  }

 private:
  struct Case {
    std::string name;
    std::function<void(int)> call;  // argument: frame index
    std::vector<double> ms;
    int calls = 1;
  };
  std::vector<Case> cases_;
};

BenchResult Result(const Interleaved& timer, const std::string& name, const std::string& reference, std::string note) {
  BenchResult r;
  r.name = name;
  r.ms_per_frame = timer.Median(name);
  r.fps = 1000.0 / r.ms_per_frame;
  r.reference = reference;
  if (!reference.empty()) r.ratio_to_reference = r.ms_per_frame / timer.Median(reference);
  r.note = std::move(note);
  return r;
}

std::string Machine() {
  char host[256] = {0};
  ::gethostname(host, sizeof(host) - 1);
  std::string cpu;
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  return std::string(host) + ", " + std::to_string(std::thread::hardware_concurrency()) + " threads, " + cpu;
}

}  // namespace

void BenchOptions::Check() const {
  KINSIM_THROW_UNLESS(seconds_per_case > 0 && seconds_per_case <= 600,
                      "--seconds: expected a number in (0, 600] (got ", seconds_per_case, ")");
}

std::vector<BenchResult> RunRenderBench(const BenchOptions& options) {
  options.Check();
  const sim::Scenario room = LoadNamedScenario("room_ball");
  const sim::Scenario rig = LoadNamedScenario("room_10k");
  const sim::SensorSpec& sensor = room.sensors.front();
  const double fps = room.fps;

  sim::RayScene instanced(room, sim::MotionMode::kInstances);
  sim::RayScene flat(room, sim::MotionMode::kGeometryUpdates);
  sim::RayScene rig_scene(rig, sim::MotionMode::kInstances);
  const sim::Scenario people = LoadNamedScenario("room_10k_people");  // room_10k and two people
  sim::RayScene people_scene(people, sim::MotionMode::kInstances);
  std::vector<sim::PosedMesh> posed(people.objects.size());
  sim::RgbRenderer rgb(room);
  sim::DepthRender depth;
  std::vector<sim::DepthRender> rig_depth(rig.sensors.size());
  sim::RgbRender colour;
  size_t sink = 0;

  Interleaved timer;
  timer.Add("render.embree_bare", [&](int f) {
    instanced.SetTime(f / fps);
    sink += instanced.CastBare(sensor);
  });
  timer.Add("render.ideal", [&](int f) {
    instanced.SetTime(f / fps);
    instanced.Render(sensor, &depth);
  });
  // The noise models on the same ideal frame: ray casting plus the model, as the simulator runs it.
  sim::NoiseContext noise_context;
  noise_context.params = sensor.params;
  noise_context.device_seed = sensor.params.device_seed;
  noise_context.ir_reflectance.push_back(0.f);
  for (const auto& o : room.objects) noise_context.ir_reflectance.push_back(o.material.ir_reflectance);
  const auto ideal_noise = sim::MakeNoiseModel("ideal", noise_context);
  const auto statistical = sim::MakeNoiseModel("statistical", noise_context);
  noise_context.scene = &instanced;
  noise_context.sensor = &sensor;
  const auto speckle = sim::MakeNoiseModel("speckle", noise_context);
  sim::NoisyDepth noisy;
  kinsim::Rng rng(1);
  timer.Add("render.ideal_frame", [&](int f) {
    instanced.SetTime(f / fps);
    instanced.Render(sensor, &depth);
    ideal_noise->Apply(depth, rng, &noisy);
  });
  timer.Add("render.statistical", [&](int f) {
    instanced.SetTime(f / fps);
    instanced.Render(sensor, &depth);
    statistical->Apply(depth, rng, &noisy);
  });
  timer.Add("render.speckle", [&](int f) {
    instanced.SetTime(f / fps);
    instanced.Render(sensor, &depth);
    speckle->Apply(depth, rng, &noisy);
  });
  timer.Add("render.ideal_geometry_updates", [&](int f) {
    flat.SetTime(f / fps);
    flat.Render(sensor, &depth);
  });
  timer.Add("render.rgb_osmesa", [&](int f) {
    rgb.Render(sensor.params.rgb, sensor.params.WorldFromRgb(sensor.world_from_depth),
               instanced.world_from_object(), &colour);
  });
  timer.Add("render.rig10", [&](int f) {
    rig_scene.SetTime(f / rig.fps);
    for (size_t s = 0; s < rig.sensors.size(); ++s) rig_scene.Render(rig.sensors[s], &rig_depth[s]);
  });
  // Frames spread over the people's two seconds of motion.
  timer.Add("render.rig10_people", [&](int f) {
    people_scene.SetTime((f % 60) / people.fps);
    for (size_t s = 0; s < people.sensors.size(); ++s) people_scene.Render(people.sensors[s], &rig_depth[s]);
  });
  timer.Add("render.skinning", [&](int f) {
    for (size_t o = 0; o < people.objects.size(); ++o)
      if (people.objects[o].skin) sim::PoseSkin(*people.objects[o].skin, (f % 60) / people.fps, &posed[o]);
  });
  timer.Run(options.seconds_per_case);
  if (sink == 0) std::fprintf(stderr, "bench: warning: no ray returned\n");

  size_t room_tris = 0, rig_tris = 0;
  for (const auto& o : room.objects) room_tris += o.mesh->TriangleCount();
  for (const auto& o : rig.objects) rig_tris += o.mesh->TriangleCount();
  size_t people_tris = 0, people_vertices = 0;
  for (const auto& o : people.objects)
    if (o.skin) {
      people_tris += o.mesh->TriangleCount();
      people_vertices += o.mesh->VertexCount();
    }
  const std::string room_note = "room_ball, " + std::to_string(room_tris) + " triangles, 640x480";
  return {
      Result(timer, "render.ideal", "render.embree_bare",
             room_note + ": depth + labels + normals + projector shadow, instanced motion"),
      Result(timer, "render.embree_bare", "", room_note + ": the same primary and shadow rays, nothing stored"),
      Result(timer, "render.ideal_frame", "render.ideal", room_note + ": render.ideal + noise: ideal (the frame the simulator hands on)"),
      Result(timer, "render.statistical", "render.ideal",
             room_note + ": ideal depth + noise: statistical (KINECT.md steps 1-8); render.ideal_frame is the same with noise: ideal"),
      Result(timer, "render.speckle", "render.ideal",
             room_note + ": ideal depth + noise: speckle (IR on the 2x2 native grid, binned; 9x9 ZNCC matching)"),
      Result(timer, "render.ideal_geometry_updates", "render.ideal",
             room_note + ": moving objects by vertex rewrite + refit instead of instances"),
      Result(timer, "render.rgb_osmesa", "render.ideal", room_note + ": colour + labels + z-buffer readback"),
      Result(timer, "render.rig10", "render.ideal",
             "room_10k, " + std::to_string(rig.sensors.size()) + " Kinects, " + std::to_string(rig_tris) +
                 " triangles: ideal depth of every sensor per rig-frame (fps = rig-frames/s)"),
      Result(timer, "render.rig10_people", "render.rig10",
             "room_10k_people: render.rig10's room with two skinned people (" + std::to_string(people_tris) +
                 " triangles), each rig-frame posing them and rebuilding their BVHs"),
      Result(timer, "render.skinning", "render.rig10",
             "linear blend skinning of room_10k_people's two people (" + std::to_string(people_vertices) +
                 " vertices) per frame, single-threaded"),
  };
}

namespace {

/// A scenario's frames of its first sensor as algorithms see them, with the truth of frame 0.
struct Recording {
  sim::Scenario scenario;
  std::vector<algorithms::RgbdFrame> frames;
  sim::FrameTruth truth0;
  std::vector<sim::SensorFrame> sensor0;
  std::unique_ptr<TruthFrame> truth;  // of frame 0
};

std::unique_ptr<Recording> Record(const std::string& name, int max_frames,
                                  const std::function<void(sim::Scenario*)>& tweak = {}) {
  auto r = std::make_unique<Recording>();
  r->scenario = LoadNamedScenario(name);
  if (tweak) tweak(&r->scenario);
  sim::Simulator simulator(r->scenario);
  const int n = std::min(r->scenario.frames, max_frames);
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> out;
  for (int i = 0; i < n; ++i) {
    simulator.Render(i, r->scenario.seed, i == 0 ? &r->truth0 : &truth, i == 0 ? &r->sensor0 : &out);
    sim::SensorFrame& f = i == 0 ? r->sensor0[0] : out[0];
    algorithms::RgbdFrame input = InputFrameOf(r->scenario.sensors[0]);
    input.index = i;
    input.time_s = (i == 0 ? r->truth0 : truth).time_s;
    input.depth_m = f.noisy.depth_m;
    input.rgb = f.rgb.rgb;
    r->frames.push_back(std::move(input));
  }
  r->truth = std::make_unique<TruthFrame>(r->scenario, r->truth0, r->sensor0[0], r->frames[0]);
  return r;
}

}  // namespace

std::vector<BenchResult> RunFusionBench(const BenchOptions& options) {
  options.Check();
  const sim::Scenario room = LoadNamedScenario("room_ball");
  const sim::Scenario rig = LoadNamedScenario("room_10k");
  // Each case's frames rendered once, up front: the cases time fusion alone.
  constexpr int kFrames = 30;
  sim::RayScene room_scene(room, sim::MotionMode::kInstances), rig_scene(rig, sim::MotionMode::kInstances);
  std::vector<sim::DepthRender> frames(kFrames);
  for (int f = 0; f < kFrames; ++f) {
    room_scene.SetTime(f / room.fps);
    room_scene.Render(room.sensors.front(), &frames[f]);
  }
  std::vector<std::vector<sim::DepthRender>> rig_frames(4, std::vector<sim::DepthRender>(rig.sensors.size()));
  for (size_t f = 0; f < rig_frames.size(); ++f) {
    rig_scene.SetTime(f / rig.fps);
    for (size_t s = 0; s < rig.sensors.size(); ++s) rig_scene.Render(rig.sensors[s], &rig_frames[f][s]);
  }
  const sim::SensorSpec& sensor = room.sensors.front();
  algorithms::TsdfVolume volume, rig_volume, meshed;
  for (const auto& f : frames) meshed.Integrate(f.depth_m, sensor.params.depth, sensor.world_from_depth);
  sim::DepthRender depth;
  size_t sink = 0;
  Interleaved timer;
  timer.Add("fusion.render_frame", [&](int f) {
    room_scene.SetTime((f % kFrames) / room.fps);
    room_scene.Render(sensor, &depth);
  });
  timer.Add("fusion.integrate", [&](int f) {
    volume.Integrate(frames[f % kFrames].depth_m, sensor.params.depth, sensor.world_from_depth);
  });
  timer.Add("fusion.integrate_rig10", [&](int f) {
    const auto& views = rig_frames[f % rig_frames.size()];
    for (size_t s = 0; s < views.size(); ++s) rig_volume.Integrate(views[s].depth_m, rig.sensors[s].params.depth, rig.sensors[s].world_from_depth);
  });
  timer.Add("fusion.mesh", [&](int) { sink += meshed.ExtractMesh().triangles.size(); });
  // The rig with the static room left out (seed 001's observed volume): the model is the rig's
  // own view of the background objects, as a pre-scan gives it.
  std::vector<Eigen::Vector3f> room_points;
  for (size_t s = 0; s < rig.sensors.size(); ++s) {
    const sim::DepthRender& d = rig_frames[0][s];
    const PinholeCamera& k = rig.sensors[s].params.depth;
    for (int v = 0; v < k.height; v += 2)
      for (int u = 0; u < k.width; u += 2) {
        const int label = d.label(u, v);
        if (d.depth_m(u, v) > 0 && label > 0 && rig.objects[label - 1].object_class == sim::ObjectClass::kBackground)
          room_points.push_back((rig.sensors[s].world_from_depth * k.Unproject3d(u, v, d.depth_m(u, v))).cast<float>());
      }
  }
  auto masked = algorithms::GlobalRegistry().MakeAs<algorithms::Fusion>("fusion.tsdf");
  masked->SetStaticModel(room_points);
  std::vector<std::vector<algorithms::RgbdFrame>> rig_inputs(rig_frames.size());
  for (size_t f = 0; f < rig_frames.size(); ++f)
    for (size_t s = 0; s < rig.sensors.size(); ++s) {
      algorithms::RgbdFrame in;
      in.depth_m = rig_frames[f][s].depth_m;
      in.depth_camera = rig.sensors[s].params.depth;
      in.world_from_depth = rig.sensors[s].world_from_depth;
      rig_inputs[f].push_back(std::move(in));
    }
  timer.Add("fusion.integrate_rig10_masked", [&](int f) {
    for (const auto& in : rig_inputs[f % rig_inputs.size()]) masked->Integrate(in);
  });
  // Seed 001's per-frame mesh of the observed, non-static volume: its marching cubes.
  for (const auto& frame : rig_inputs)
    for (const auto& in : frame) masked->Integrate(in);
  timer.Add("fusion.mesh_observed", [&](int) { sink += masked->Mesh().triangles.size(); });
  // A person alone (seed 001's dynamic object): room_10k_people's first human as the ten
  // Kinects see it, every other pixel left out, then its marching cubes.
  const sim::Scenario people = LoadNamedScenario("room_10k_people");
  int person = -1;
  for (size_t o = 0; o < people.objects.size() && person < 0; ++o)
    if (people.objects[o].object_class == sim::ObjectClass::kHuman) person = static_cast<int>(o);
  KINSIM_THROW_UNLESS(person >= 0, "room_10k_people: no human");
  sim::RayScene people_scene(people, sim::MotionMode::kInstances);
  people_scene.SetTime(0);
  algorithms::TsdfVolume person_volume;
  size_t person_pixels = 0;
  for (const sim::SensorSpec& s : people.sensors) {
    sim::DepthRender d;
    people_scene.Render(s, &d);
    for (int v = 0; v < d.depth_m.height(); ++v)
      for (int u = 0; u < d.depth_m.width(); ++u)
        if (d.label(u, v) != person + 1) d.depth_m(u, v) = 0.f;
        else person_pixels += d.depth_m(u, v) > 0.f;
    person_volume.Integrate(d.depth_m, s.params.depth, s.world_from_depth);
  }
  timer.Add("fusion.mesh_person", [&](int) { sink += person_volume.ExtractMesh().triangles.size(); });
  // The whole room: room_10k_prescan's walk (ideal depth at its true poses) fused, then its
  // marching cubes (what prescan.room meshes once after the last frame).
  const sim::Scenario walk = LoadNamedScenario("room_10k_prescan");
  sim::RayScene walk_scene(walk, sim::MotionMode::kInstances);
  algorithms::TsdfVolume room_volume;
  for (int f = 0; f < walk.frames; ++f) {
    const double t = f / walk.fps;
    walk_scene.SetTime(t);
    sim::SensorSpec at = walk.sensors.front();
    at.world_from_depth = sim::WorldFromDepth(at, t);
    sim::DepthRender d;
    walk_scene.Render(at, &d);
    room_volume.Integrate(d.depth_m, at.params.depth, at.world_from_depth);
  }
  timer.Add("fusion.mesh_room", [&](int) { sink += room_volume.ExtractMesh().triangles.size(); });
  // Open3D's ScalableTSDFVolume on the same frames and settings, when it is built in: the
  // references of integration and meshing (its frames converted to its images beforehand).
  const algorithms::TsdfOptions o;
  const bool open3d = Open3dTsdf::Available();
  std::unique_ptr<Open3dTsdf> o3d_volume, o3d_meshed;
  std::vector<std::shared_ptr<const Open3dTsdf::Frame>> o3d_frames;
  if (open3d) {
    o3d_volume = std::make_unique<Open3dTsdf>(o.voxel_m, o.truncation_m, o.depth_max_m);
    o3d_meshed = std::make_unique<Open3dTsdf>(o.voxel_m, o.truncation_m, o.depth_max_m);
    for (const auto& f : frames) o3d_frames.push_back(o3d_volume->Convert(f.depth_m));
    for (const auto& f : o3d_frames) o3d_meshed->Integrate(*f, sensor.params.depth, sensor.world_from_depth);
    timer.Add("fusion.open3d_integrate", [&](int f) {
      o3d_volume->Integrate(*o3d_frames[f % kFrames], sensor.params.depth, sensor.world_from_depth);
    });
    timer.Add("fusion.open3d_mesh", [&](int) { sink += o3d_meshed->MeshTriangles(); });
  }
  timer.Run(options.seconds_per_case);
  if (sink == 0) std::fprintf(stderr, "bench: warning: an empty mesh\n");
  char setup[160];
  std::snprintf(setup, sizeof setup, "%.0f mm voxels, %.0f mm truncation", 1000 * o.voxel_m, 1000 * o.truncation_m);
  const std::string mesh_note = "marching cubes over room_ball's volume after " + std::to_string(kFrames) + " frames";
  std::vector<BenchResult> out = {
      Result(timer, "fusion.render_frame", "", "render.ideal again: room_ball's ideal 640x480 depth frame, the input fused (the reference)"),
      Result(timer, "fusion.integrate", open3d ? "fusion.open3d_integrate" : "fusion.render_frame",
             std::string("room_ball: one ideal 640x480 depth map into the running volume, ") + setup),
      Result(timer, "fusion.integrate_rig10", "fusion.integrate",
             "room_10k: the " + std::to_string(rig.sensors.size()) + " Kinects' ideal depth maps of one rig-frame, nothing masked"),
      Result(timer, "fusion.integrate_rig10_masked", "fusion.integrate_rig10",
             "fusion.tsdf on the same rig-frame with the room (its background objects, " + std::to_string(room_points.size()) +
                 " points) left out within 3 cm: the furniture and the ball"),
      Result(timer, "fusion.mesh_observed", "fusion.mesh",
             "marching cubes over the masked rig volume (the furniture and the ball, each bigger than a person): seed "
             "001's per-frame observed mesh"),
      Result(timer, "fusion.mesh_person", "fusion.mesh_observed",
             "marching cubes over a person alone: room_10k_people's " + people.objects[person].name + " (" +
                 std::to_string(person_pixels) + " pixels of the " + std::to_string(people.sensors.size()) + " Kinects, " +
                 std::to_string(person_volume.BlockCount()) + " blocks)"),
      Result(timer, "fusion.mesh_room", "fusion.mesh",
             "marching cubes over the whole furnished room: room_10k_prescan's " + std::to_string(walk.frames) +
                 " frames fused (ideal depth; " + std::to_string(room_volume.BlockCount()) + " blocks)"),
      Result(timer, "fusion.mesh", open3d ? "fusion.open3d_mesh" : "fusion.integrate",
             mesh_note + " (" + std::to_string(meshed.BlockCount()) + " blocks)"),
  };
  if (open3d) {
    out.push_back(Result(timer, "fusion.open3d_integrate", "fusion.render_frame",
                         std::string("Open3D 0.16 ScalableTSDFVolume, no colour, the same frames, ") + setup));
    out.push_back(Result(timer, "fusion.open3d_mesh", "fusion.render_frame", "Open3D's " + mesh_note));
  } else {
    std::fprintf(stderr, "bench: Open3D is not built in (libopen3d-dev): no fusion.open3d_* references\n");
  }
  return out;
}

std::vector<BenchResult> RunNonrigidBench(const BenchOptions& options) {
  options.Check();
  // move_chair_teapot_ideal's ten Kinects over frames 20-35 (the arms coming down while the
  // chair and the teapot move), rendered up front; each call tracks the next frame of the
  // sequence played forth and back, so the tracker always sees a frame next to its last one.
  const char* scene = "move_chair_teapot_ideal";
  const sim::Scenario s = LoadNamedScenario(scene);
  int person = -1;
  for (size_t o = 0; o < s.objects.size() && person < 0; ++o)
    if (s.objects[o].skin) person = static_cast<int>(o);
  KINSIM_THROW_UNLESS(person >= 0, scene, ": no person");
  constexpr int kFirst = 20, kFrames = 16;
  sim::Simulator simulator(s, sim::SimOptions{/*render_rgb=*/true});
  std::vector<algorithms::RigFrame> rigs(kFrames);
  algorithms::BodyReference body;
  std::vector<algorithms::RigidReference> models;
  algorithms::RigidReference background;
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> out;
  const BodyTopology topology = TopologyOf(*s.objects[person].mesh);
  for (int f = 0; f < kFrames; ++f) {
    simulator.Render(kFirst + f, s.seed, &truth, &out);
    algorithms::RigFrame rig = RigOf(s);
    for (size_t k = 0; k < s.sensors.size(); ++k) rig.sensors[k].depth_m = out[k].ideal.depth_m, rig.sensors[k].rgb = out[k].rgb.rgb;
    rigs[f] = std::move(rig);
    if (f == 0) {
      // As the tasks' evaluators start them: every vertex, those on the surface observed; every
      // other object but the background a semi-static model, points 2 cm apart; the
      // background's surface for the capture's segmentation.
      std::vector<Eigen::Vector3f> at, normals;
      PosedVertices(truth, person, &at, &normals);
      body = BodyReferenceOf(at, normals, topology);
      for (size_t o = 0; o < s.objects.size(); ++o) {
        const algorithms::RigidReference surface = SurfaceReferenceOf(s.objects[o], truth.world_from_object[o], kSemiStaticSpacingM);
        if (IsSemiStatic(s.objects[o])) {
          models.push_back(surface);
        } else if (s.objects[o].object_class == sim::ObjectClass::kBackground && s.objects[o].mesh) {
          background.points.insert(background.points.end(), surface.points.begin(), surface.points.end());
          background.normals.insert(background.normals.end(), surface.normals.begin(), surface.normals.end());
        }
      }
    }
  }
  const auto frame_at = [&](int step) {  // 0 1 ... 15 14 ... 1 0 1 ...
    const int p = step % (2 * kFrames - 2);
    return p < kFrames ? p : 2 * kFrames - 2 - p;
  };
  auto tracker = algorithms::GlobalRegistry().MakeAs<algorithms::NonrigidTracker>("nonrigid.unified");
  tracker->Start({body}, models);
  algorithms::TsdfOptions observation = algorithms::UnifiedOptions{}.volume;
  int step = 0, observed = 0;
  size_t sink = 0;
  Interleaved timer;
  timer.Add("nonrigid.unified", [&](int) { tracker->Track(rigs[frame_at(++step)]); });
  auto depth_only = algorithms::GlobalRegistry().MakeAs<algorithms::NonrigidTracker>("nonrigid.unified.no_color");
  depth_only->Start({body}, models);
  int plain = 0;
  timer.Add("nonrigid.unified.no_color", [&](int) { depth_only->Track(rigs[frame_at(++plain)]); });
  auto capture = algorithms::GlobalRegistry().MakeAs<algorithms::Capture>("capture.dou_fuchs");
  capture->Start({body}, models, background);
  int captured = 0;
  timer.Add("capture.dou_fuchs.per_frame", [&](int) { capture->Frame(rigs[frame_at(++captured)]); });
  // The reference: fusing the same ten maps whole (what the tracker's observation starts from,
  // before it leaves out all but the surroundings of the people and models).
  timer.Add("nonrigid.observe_rig10", [&](int) {
    algorithms::TsdfVolume v(observation);
    for (const algorithms::RgbdFrame& f : rigs[frame_at(++observed)].sensors) v.Integrate(f.depth_m, f.depth_camera, f.world_from_depth);
    sink += v.BlockCount();
  });
  timer.Run(options.seconds_per_case);
  if (sink == 0) std::fprintf(stderr, "bench: nothing fused\n");
  size_t points = 0;
  for (const auto& m : models) points += m.points.size();
  const std::string what = std::to_string(body.vertices.size()) + " vertices, " + std::to_string(topology.surface.size()) +
                           " on the surface, " + std::to_string(tracker->Graph(0).nodes.size()) + " nodes; " +
                           std::to_string(models.size()) + " semi-static models of " + std::to_string(points) + " points; " +
                           std::to_string(s.sensors.size()) + " Kinects, ideal depth";
  return {Result(timer, "nonrigid.observe_rig10", "",
                 std::string("the ten depth maps of one ") + scene + " frame fused whole into the tracker's observation volume (1 cm, 3 cm "
                 "band): the reference"),
          Result(timer, "nonrigid.unified", "nonrigid.observe_rig10",
                 std::string("one frame of nonrigid.unified on ") + scene + " (" + what + "): the observation, the rigid and the "
                 "non-rigid fits, the contacts, the colour term; the paper takes about a minute"),
          Result(timer, "nonrigid.unified.no_color", "nonrigid.unified",
                 "the same frames without E_clr (its images, z-buffers and pairs)"),
          Result(timer, "capture.dou_fuchs.per_frame", "nonrigid.unified",
                 std::string("one frame of seed 001's whole capture system on the same frames: the tracking above, every sensor's "
                             "depth segmented (") + std::to_string(s.sensors.size()) + " x 640 x 480 pixels, colour registered), "
                 "the person's segment deformed back and fused into its reference model")};
}

std::vector<BenchResult> RunPipelineBench(const BenchOptions& options) {
  options.Check();
  const algorithms::Registry& registry = algorithms::GlobalRegistry();
  // Seed 000's system on room_ball with statistical noise.
  const auto room = Record("room_ball", 60);
  const int n = static_cast<int>(room->frames.size());
  const auto frame = [&](int f) -> const algorithms::RgbdFrame& { return room->frames[f % n]; };
  sim::Simulator simulator(room->scenario);
  sim::FrameTruth sim_truth;
  std::vector<sim::SensorFrame> sim_frames;

  const auto planes = registry.MakeAs<algorithms::PlaneSegmenter>("planes.ransac");
  const auto objects = registry.MakeAs<algorithms::ObjectSegmenter>("objects.euclidean");
  const auto dynamic = registry.MakeAs<algorithms::DynamicDetector>("dynamic.mog2");
  const auto tracker = registry.MakeAs<algorithms::Tracker>("track.meanshift");
  const auto registrar = registry.MakeAs<algorithms::Registrar>("register.fpfh_sacia_icp");
  const auto upright = registry.MakeAs<algorithms::Registrar>("register.rest_icp");
  // The tracked target: the first moving object's box in frame 0.
  const auto& moving = room->truth->moving();
  KINSIM_DEMAND(!moving.empty());
  const algorithms::PixelBox start_box = moving.front().box;
  // Templates and the template objects' segments (as a perfect segmentation gives them).
  const fs::path template_dir = fs::temp_directory_path() / ("kinsim_bench_templates_" + std::to_string(::getpid()));
  const algorithms::TemplateDatabase templates = BuildTemplates(room->scenario, template_dir);
  fs::remove_all(template_dir);
  registrar->SetTemplates(templates);
  upright->SetTemplates(templates);
  // The whole systems, started up on frame 0 (planes, clusters, registration) before timing.
  const auto envcap = registry.MakeAs<algorithms::ScenePipeline>("pipeline.envcap");
  const auto envcap_best = registry.MakeAs<algorithms::ScenePipeline>("pipeline.envcap.best");
  for (auto* p : {envcap.get(), envcap_best.get()}) p->SetTemplates(templates), p->Frame(room->frames[0]);
  std::vector<std::vector<Eigen::Vector3f>> clusters;
  for (size_t o = 0; o < room->scenario.objects.size(); ++o)
    if (room->scenario.objects[o].is_template) clusters.push_back(room->truth->MeasuredPoints(static_cast<int>(o)));
  KINSIM_DEMAND(!clusters.empty());
  // Seed 003's pose problems: triangle_planar in 3 DOF, pose_objects in 6 DOF.
  const auto triangle = Record("triangle_planar", 1);
  const auto furniture = Record("pose_objects", 1);
  const std::vector<PoseProblem> planar = PoseProblems(triangle->scenario, *triangle->truth, 3, PoseTrialsFor(3));
  const std::vector<PoseProblem> full = PoseProblems(furniture->scenario, *furniture->truth, 6, PoseTrialsFor(6));
  KINSIM_DEMAND(!planar.empty() && !full.empty());
  const auto pose3 = registry.MakeAs<algorithms::PoseEstimator>("pose.scaling_series.3dof");
  const auto pose6 = registry.MakeAs<algorithms::PoseEstimator>("pose.scaling_series.6dof");
  const auto icp3 = registry.MakeAs<algorithms::PoseEstimator>("pose.icp.3dof");
  const auto icp6 = registry.MakeAs<algorithms::PoseEstimator>("pose.icp.6dof");
  const auto refined6 = registry.MakeAs<algorithms::PoseEstimator>("pose.scaling_series_icp.6dof");
  const auto pose_case = [](algorithms::PoseEstimator& estimator, const std::vector<PoseProblem>& problems) {
    return [&estimator, &problems](int f) {
      const PoseProblem& p = problems[f % problems.size()];
      const auto& region = p.regions[(f / problems.size()) % p.regions.size()];
      KINSIM_DEMAND(estimator.Estimate(p.points, p.model, region, static_cast<uint64_t>(f)).evaluations > 0);
    };
  };

  size_t sink = 0;
  Interleaved timer;
  timer.Add("pipeline.sensor_frame", [&](int f) { simulator.Render(f % n, room->scenario.seed, &sim_truth, &sim_frames); });
  timer.Add("pipeline.cloud", [&](int f) {
    const algorithms::PixelCloud cloud = algorithms::CloudFromDepth(frame(f).depth_m, frame(f).depth_camera);
    sink += algorithms::VoxelGridFilter(cloud, 0.01f).centroids.size();
  });
  timer.Add("pipeline.planes", [&](int f) { sink += planes->Segment(frame(f)).planes.size(); });
  timer.Add("pipeline.objects", [&](int f) { sink += objects->Segment(frame(f)).objects.size(); });
  timer.Add("pipeline.dynamic", [&](int f) { sink += dynamic->Detect(frame(f)).boxes.size(); });
  timer.Add("pipeline.track", [&](int f) {
    sink += (f % n == 0 ? tracker->Start(frame(f), start_box) : tracker->Update(frame(f))).has_position;
  });
  // The per-frame path of the systems after start-up: detection, tracking, 3D from depth.
  timer.Add("pipeline.envcap.per_frame", [&](int f) { sink += envcap->Frame(frame(f)).tracks.size(); });
  timer.Add("pipeline.envcap.best.per_frame", [&](int f) { sink += envcap_best->Frame(frame(f)).tracks.size(); });
  timer.Add("pipeline.envcap.register_per_object",
            [&](int f) { sink += registrar->Register(clusters[f % clusters.size()], room->frames[0].down).success; });
  timer.Add("pipeline.envcap.best.register_per_object",
            [&](int f) { sink += upright->Register(clusters[f % clusters.size()], room->frames[0].down).success; });
  timer.Add("pose.scaling_series.3dof", pose_case(*pose3, planar));
  timer.Add("pose.scaling_series.6dof", pose_case(*pose6, full));
  timer.Add("pose.icp.3dof", pose_case(*icp3, planar));
  timer.Add("pose.icp.6dof", pose_case(*icp6, full));
  timer.Add("pose.scaling_series_icp.6dof", pose_case(*refined6, full));
  timer.Run(options.seconds_per_case);
  if (sink == 0) std::fprintf(stderr, "bench: warning: the pipeline found nothing\n");

  const std::string note = "room_ball, statistical noise, 640x480, " + std::to_string(n) + " frames cycled";
  const std::string ref = "pipeline.sensor_frame";
  return {
      Result(timer, ref, "", note + ": the simulated frame the stages get (depth + noise + colour)"),
      Result(timer, "pipeline.cloud", ref, note + ": points from depth and a 1 cm voxel grid"),
      Result(timer, "pipeline.planes", ref, note + ": planes.ransac (cloud, voxels, repeated RANSAC, refit)"),
      Result(timer, "pipeline.objects", ref, note + ": objects.euclidean (planes removed, 3 cm clusters)"),
      Result(timer, "pipeline.dynamic", ref, note + ": dynamic.mog2 boxes"),
      Result(timer, "pipeline.track", ref, note + ": track.meanshift with 3D from depth"),
      Result(timer, "pipeline.envcap.per_frame", ref,
             note + ": pipeline.envcap after start-up: dynamic.framediff + track.meanshift + 3D (seed 000: 15-25 FPS "
                    "on a laptop)"),
      Result(timer, "pipeline.envcap.best.per_frame", ref,
             note + ": pipeline.envcap.best after start-up: dynamic.mog2 + track.meanshift.kalman + 3D"),
      Result(timer, "pipeline.envcap.register_per_object", ref,
             note + ": register.fpfh_sacia_icp per template object segment, against " + std::to_string(clusters.size()) +
                 " templates (ms per object)"),
      Result(timer, "pipeline.envcap.best.register_per_object", "pipeline.envcap.register_per_object",
             note + ": register.rest_icp per template object segment (ms per object)"),
      Result(timer, "pose.scaling_series.3dof", "pose.icp.3dof",
             "triangle_planar, ms per estimate from " + std::to_string(PoseTrialsFor(3)) + " initial states"),
      Result(timer, "pose.scaling_series.6dof", "pose.icp.6dof",
             "pose_objects (box polytope, chair mesh), ms per estimate from " +
                 std::to_string(PoseTrialsFor(6)) + " initial states per object"),
      Result(timer, "pose.icp.3dof", ref, "triangle_planar: the ICP baseline from the same initial states"),
      Result(timer, "pose.icp.6dof", ref, "pose_objects: the ICP baseline from the same initial states"),
      Result(timer, "pose.scaling_series_icp.6dof", "pose.scaling_series.6dof",
             "pose_objects: Scaling Series, then ICP from its estimate"),
  };
}

std::vector<BenchResult> RunHumanCuesBench(const BenchOptions& options) {
  options.Check();
  const algorithms::Registry& registry = algorithms::GlobalRegistry();
  // Seed 002's sofa_wave_low as the robot's head sees it (128 x 128) and at the Kinect's 640 x 480.
  const auto head = Record("sofa_wave_low", 90);
  const auto full = Record("sofa_wave_low", 90, [](sim::Scenario* s) { s->sensors[0].params.rgb = sim::KinectParams().rgb; });
  struct Size {
    const char* tag;
    const Recording* rec;
    std::unique_ptr<algorithms::SkinDetector> skin;
    std::unique_ptr<algorithms::PeriodicityDetector> periodic;
    std::unique_ptr<sim::RgbRenderer> renderer;
    sim::RgbRender colour;
    Image<uint8_t> mask;
  };
  std::vector<Size> sizes;
  for (const auto& [tag, rec] : {std::pair<const char*, const Recording*>{"128", head.get()}, {"640", full.get()}})
    sizes.push_back({tag, rec, registry.MakeAs<algorithms::SkinDetector>("skin.hsv"),
                     registry.MakeAs<algorithms::PeriodicityDetector>("periodicity.stft"),
                     std::make_unique<sim::RgbRenderer>(rec->scenario), {}, {}});
  Interleaved timer;
  for (Size& z : sizes) {
    const int n = static_cast<int>(z.rec->frames.size());
    const sim::SensorSpec& sensor = z.rec->scenario.sensors[0];
    const std::string tag = z.tag;
    timer.Add("humancues.rgb_osmesa_" + tag, [&z, &sensor](int f) {
      z.renderer->Render(sensor.params.rgb, sensor.params.WorldFromRgb(sensor.world_from_depth), z.rec->truth0.world_from_object,
                         &z.colour);
    });
    timer.Add("humancues.skin_" + tag, [&z, n](int f) { z.skin->Detect(z.rec->frames[f % n].rgb, &z.mask); });
    // Skin, tracking and the periodicity tests (every 16 frames, amortized), frame after frame.
    timer.Add("humancues.per_frame_" + tag, [&z, n](int f) {
      z.skin->Detect(z.rec->frames[f % n].rgb, &z.mask);
      z.periodic->Frame(z.rec->frames[f % n]);
    });
  }
  // The colour segmentation of one stationary image at 640 x 480 (figure-ground's step 1, then
  // its fill): a fresh figure-ground on the first frame.
  timer.Add("humancues.segmentation_640", [&](int f) {
    auto fg = registry.MakeAs<algorithms::FigureGround>("figureground.arm_wave");
    fg->Frame(full->frames[0]);
    fg->Result();
  });
  timer.Run(options.seconds_per_case);
  const std::string note = "sofa_wave_low, seed 002's arm over the sofa";
  std::vector<BenchResult> out;
  for (const std::string tag : {"128", "640"}) {
    const std::string size = tag == "128" ? "128 x 128" : "640 x 480";
    const std::string ref = "humancues.rgb_osmesa_" + tag;
    out.push_back(Result(timer, ref, "", note + ", " + size + ": the colour camera's render (OSMesa), the reference"));
    out.push_back(Result(timer, "humancues.skin_" + tag, ref, note + ", " + size + ": skin.hsv on a frame"));
    out.push_back(Result(timer, "humancues.per_frame_" + tag, ref,
                         note + ", " + size + ": skin + Lucas-Kanade tracking + periodicity.stft's tests, per frame"));
  }
  out.push_back(Result(timer, "humancues.segmentation_640", "humancues.rgb_osmesa_640",
                       note + ", 640 x 480: graph segmentation of the stationary image and the regions' fill, once"));
  return out;
}

void ReportBench(const std::vector<BenchResult>& results, const std::optional<std::filesystem::path>& json) {
  std::printf("%-32s %10s %10s  %-24s %8s\n", "benchmark", "ms/frame", "fps", "reference", "ratio");
  for (const auto& r : results) {
    std::printf("%-32s %10.3f %10.1f  %-24s %8s\n", r.name.c_str(), r.ms_per_frame, r.fps,
                r.reference.empty() ? "-" : r.reference.c_str(),
                r.reference.empty() ? "-" : (std::to_string(r.ratio_to_reference).substr(0, 5) + "x").c_str());
  }
  for (const auto& r : results) std::printf("  %s: %s\n", r.name.c_str(), r.note.c_str());
  if (!json) return;
  nlohmann::json out = {{"machine", Machine()}, {"benchmarks", nlohmann::json::array()}};
  for (const auto& r : results) {
    nlohmann::json b = {{"name", r.name}, {"ms_per_frame", r.ms_per_frame}, {"fps", r.fps}, {"note", r.note}};
    if (!r.reference.empty()) {
      b["reference"] = r.reference;
      b["ratio_to_reference"] = r.ratio_to_reference;
    }
    out["benchmarks"].push_back(b);
  }
  WriteFileAtomic(*json, out.dump(2) + "\n");
}

}  // namespace kinsim::harness
