#include "sim/dataset.h"

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string_view>
#include <utility>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <tbb/parallel_for.h>

#include "core/atomic_file.h"
#include "core/check.h"

namespace kinsim::sim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json Pose(const Eigen::Isometry3d& pose) {
  json r = json::array(), t = json::array();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.push_back(pose.linear()(i, j));
  for (int i = 0; i < 3; ++i) t.push_back(pose.translation()(i));
  return {{"R", r}, {"t", t}};
}

/// A checkerboard's inner corners (Checkerboard::InnerCorners order): world position (m) and
/// where the RGB camera sees them (px; null behind the camera), occlusion aside.
json CornersJson(const Checkerboard& board, const Eigen::Isometry3d& world_from_object, const KinectParams& params,
                 const Eigen::Isometry3d& world_from_depth) {
  const Eigen::Isometry3d rgb_from_object = params.WorldFromRgb(world_from_depth).inverse() * world_from_object;
  json world = json::array(), rgb = json::array();
  for (const Eigen::Vector3d& c : board.InnerCorners()) {
    const Eigen::Vector3d w = world_from_object * c, r = rgb_from_object * c;
    world.push_back({w.x(), w.y(), w.z()});
    if (r.z() > 0) {
      const Eigen::Vector2d px = params.rgb.Project(r);
      rgb.push_back({px.x(), px.y()});
    } else {
      rgb.push_back(nullptr);
    }
  }
  return {{"world", world}, {"rgb_px", rgb}};
}

json IntrinsicsJson(const PinholeCamera& k) {
  return {{"width", k.width}, {"height", k.height}, {"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}};
}

std::string Encode(const cv::Mat& m) {
  std::vector<uchar> buf;
  if (!cv::imencode(".png", m, buf, {cv::IMWRITE_PNG_COMPRESSION, 3}))
    throw RuntimeError("PNG encoding failed");
  return std::string(buf.begin(), buf.end());
}

std::string FrameName(int index, const char* ext) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.%s", index, ext);
  return name;
}

void Write(const fs::path& path, const std::string& bytes, size_t* files) {
  WriteFileAtomic(path, bytes);
  ++*files;
}

json SensorsJson(const Scenario& s) {
  json sensors = json::array();
  for (const SensorSpec& sensor : s.sensors) {
    const KinectParams& p = sensor.params;
    sensors.push_back({
        {"name", sensor.name},
        {"model", sensor.model},
        {"noise", sensor.noise},
        {"depth_intrinsics", IntrinsicsJson(p.depth)},
        {"rgb_intrinsics", IntrinsicsJson(p.rgb)},
        {"world_from_depth", Pose(sensor.world_from_depth)},
        {"world_from_rgb", Pose(p.WorldFromRgb(sensor.world_from_depth))},
        {"world_from_projector", Pose(p.WorldFromProjector(sensor.world_from_depth))},
        {"moves", sensor.motion.kind != Motion::Kind::kStatic},  // then each frame's gt has its pose
        {"depth_scale_mm", 1.0},
        {"params",
         {{"baseline_m", p.baseline_m},
          {"rgb_offset_m", p.rgb_offset_m},
          {"depth_min_m", p.depth_min_m},
          {"depth_max_m", p.depth_max_m},
          {"near_mode", p.near_mode},
          {"shadow", p.shadow},
          {"disparity_subpixel", p.disparity_subpixel}}},
    });
  }
  return sensors;
}

json ObjectsJson(const Scenario& s) {
  json objects = json::array();
  for (size_t i = 0; i < s.objects.size(); ++i) {
    const ObjectSpec& o = s.objects[i];
    json shape = {{"type", ToString(o.shape.kind)}};
    switch (o.shape.kind) {
      case ShapeSpec::Kind::kBox: shape["size"] = {o.shape.size.x(), o.shape.size.y(), o.shape.size.z()}; break;
      case ShapeSpec::Kind::kPlane: shape["size"] = {o.shape.size.x(), o.shape.size.y()}; break;
      case ShapeSpec::Kind::kSphere: shape["radius"] = o.shape.radius; break;
      case ShapeSpec::Kind::kCylinder:
        shape["radius"] = o.shape.radius;
        shape["height"] = o.shape.height;
        break;
      case ShapeSpec::Kind::kCheckerboard:
        shape["squares"] = {o.shape.board.cols, o.shape.board.rows};
        shape["square_m"] = o.shape.board.square_m;
        shape["size"] = {o.shape.size.x(), o.shape.size.y()};
        break;
      case ShapeSpec::Kind::kMesh:
        shape["file"] = o.shape.mesh_file_as_written;
        shape["scale"] = o.shape.scale;
        break;
      case ShapeSpec::Kind::kSkinned:
        shape["file"] = o.shape.mesh_file_as_written;
        shape["scale"] = o.shape.scale;
        shape["animation"] = o.shape.animation;
        shape["speed"] = o.shape.speed;
        shape["time_offset"] = o.shape.time_offset;
        break;
      case ShapeSpec::Kind::kHuman:
        shape["height"] = o.shape.human.height_m;
        shape["girth"] = o.shape.human.girth;
        for (const auto& [region, c] : o.shape.human.clothes) shape["clothes"][region] = {c.x(), c.y(), c.z()};
        break;
    }
    if (o.skin) {
      shape["vertices"] = o.mesh->VertexCount();
      shape["parts"] = o.skin->part_names;
      shape["gt_mesh"] = "gt_mesh/" + o.name + "/NNNNNN.ply";
    }
    objects.push_back({{"id", i + 1},
                       {"name", o.name},
                       {"class", ToString(o.object_class)},
                       {"shape", shape},
                       {"template", o.is_template},
                       {"diameter_m", o.mesh->Diameter()},
                       {"triangles", o.mesh->TriangleCount()},
                       {"ir_reflectance", o.material.ir_reflectance}});
    if (o.identity != o.name) objects.back()["identity"] = o.identity;
    if (o.material.skin) objects.back()["skin"] = true;
    if (o.parent >= 0) objects.back()["parent"] = s.objects[static_cast<size_t>(o.parent)].name;
  }
  return objects;
}

uint64_t Fnv1a64(std::string_view bytes) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

bool WritesInterference(const Scenario& s, const SensorSpec& sensor) {
  return sensor.noise == "statistical" && s.sensors.size() > 1;
}

/// A skinned object's mesh at one frame as binary little-endian PLY: per vertex its world
/// position and normal (float) and its body part (uchar, an index into objects.json's parts),
/// then the triangles (the mesh's parts one after another).
std::string PosedMeshPly(const ObjectSpec& o, const PosedMesh& posed, const Eigen::Isometry3d& world_from_object) {
  size_t vertices = 0, faces = 0;
  for (size_t p = 0; p < o.mesh->parts.size(); ++p) {
    vertices += posed.positions[p].size();
    faces += o.mesh->parts[p].triangles.size();
  }
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment kinsim gt_mesh of " + o.name +
                    ", world frame (m)\nelement vertex " + std::to_string(vertices) +
                    "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
                    "property float nz\nproperty uchar part\nelement face " + std::to_string(faces) +
                    "\nproperty list uchar int vertex_indices\nend_header\n";
  const size_t header = out.size();
  out.resize(header + vertices * 25 + faces * 13);
  char* w = out.data() + header;
  auto put = [&w](const void* src, size_t n) {
    std::memcpy(w, src, n);
    w += n;
  };
  const Eigen::Matrix3d r = world_from_object.linear();
  for (size_t p = 0; p < o.mesh->parts.size(); ++p)
    for (size_t v = 0; v < posed.positions[p].size(); ++v) {
      const Eigen::Vector3f x = (world_from_object * posed.positions[p][v].cast<double>()).cast<float>();
      const Eigen::Vector3f n = (r * posed.normals[p][v].cast<double>()).cast<float>();
      put(x.data(), 12);
      put(n.data(), 12);
      put(&o.skin->vertex_part[p][v], 1);
    }
  uint32_t base = 0;
  for (size_t p = 0; p < o.mesh->parts.size(); ++p) {
    for (const auto& t : o.mesh->parts[p].triangles) {
      const uint8_t three = 3;
      put(&three, 1);
      const int32_t idx[3] = {static_cast<int32_t>(base + t[0]), static_cast<int32_t>(base + t[1]),
                              static_cast<int32_t>(base + t[2])};
      put(idx, 12);
    }
    base += static_cast<uint32_t>(posed.positions[p].size());
  }
  return out;
}

// Every file a finished dataset holds, relative to DIR, frames in order.
std::vector<std::string> ExpectedFiles(const Scenario& s, int frames, bool rgb) {
  std::vector<std::string> files = {"scenario.yaml", "sensors.json", "objects.json"};
  for (int f = 0; f < frames; ++f) {
    for (const SensorSpec& sensor : s.sensors) {
      const std::string dir = sensor.name + "/";
      files.push_back(dir + "depth/" + FrameName(f, "png"));
      if (WritesInterference(s, sensor)) files.push_back(dir + "interference/" + FrameName(f, "png"));
      if (sensor.noise == "speckle") files.push_back(dir + "ir/" + FrameName(f, "png"));
      files.push_back(dir + "depth_ideal/" + FrameName(f, "png"));
      files.push_back(dir + "labels/" + FrameName(f, "png"));
      if (rgb) {
        files.push_back(dir + "rgb/" + FrameName(f, "png"));
        files.push_back(dir + "rgb_labels/" + FrameName(f, "png"));
        if (s.HasSkin()) files.push_back(dir + "rgb_skin/" + FrameName(f, "png"));
      }
      files.push_back(dir + "gt/" + FrameName(f, "json"));
    }
    for (const ObjectSpec& o : s.objects)
      if (o.skin) files.push_back("gt_mesh/" + o.name + "/" + FrameName(f, "ply"));
  }
  return files;
}

// The first frame some file of which is missing (files are atomic: present means whole).
int FirstIncompleteFrame(const fs::path& out, const std::vector<std::string>& expected, const Scenario& s, int frames) {
  const size_t per_frame = (expected.size() - 3) / std::max(frames, 1);
  std::error_code ec;
  for (int f = 0; f < frames; ++f)
    for (size_t i = 0; i < per_frame; ++i)
      if (!fs::exists(out / expected[3 + f * per_frame + i], ec)) return f;
  return frames;
}

}  // namespace

void RenderOptions::Check() const {
  KINSIM_THROW_UNLESS(!out.empty(), "--out: an output directory is required");
  std::error_code ec;
  KINSIM_THROW_UNLESS(!fs::exists(out, ec) || fs::is_directory(out, ec), "--out: '", out.string(),
                      "' exists and is not a directory");
  KINSIM_THROW_UNLESS(!frames || (*frames >= 1 && *frames <= 10'000'000),
                      "--frames: expected an integer in [1, 10000000] (got ", frames.value_or(0), ")");
}

std::string EncodeDepthPng(const Image<float>& depth_m) {
  cv::Mat m(depth_m.height(), depth_m.width(), CV_16UC1);
  for (int v = 0; v < depth_m.height(); ++v) {
    const float* src = depth_m.row(v);
    uint16_t* dst = m.ptr<uint16_t>(v);
    for (int u = 0; u < depth_m.width(); ++u) {
      const float mm = std::nearbyint(src[u] * 1000.f);
      dst[u] = src[u] > 0.f ? static_cast<uint16_t>(std::min(mm, 65535.f)) : 0;
    }
  }
  return Encode(m);
}

std::string EncodeLabelPng(const Image<uint16_t>& label) {
  const cv::Mat m(label.height(), label.width(), CV_16UC1, const_cast<uint16_t*>(label.data()));
  return Encode(m);
}

std::string EncodeMaskPng(const Image<uint8_t>& mask) {
  cv::Mat m(mask.height(), mask.width(), CV_8UC1);
  for (int v = 0; v < mask.height(); ++v)
    for (int u = 0; u < mask.width(); ++u) m.at<uint8_t>(v, u) = mask(u, v) ? 255 : 0;
  return Encode(m);
}

std::string EncodeRgbPng(const Image<Rgb8>& rgb) {
  cv::Mat m(rgb.height(), rgb.width(), CV_8UC3);
  for (int v = 0; v < rgb.height(); ++v) {
    const Rgb8* src = rgb.row(v);
    uint8_t* dst = m.ptr<uint8_t>(v);
    for (int u = 0; u < rgb.width(); ++u) {  // OpenCV writes BGR
      dst[3 * u] = src[u].b;
      dst[3 * u + 1] = src[u].g;
      dst[3 * u + 2] = src[u].r;
    }
  }
  return Encode(m);
}

RenderSummary RenderDataset(const Scenario& scenario, const RenderOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  const int frames = options.frames.value_or(scenario.frames);
  const uint64_t seed = options.seed.value_or(scenario.seed);
  RenderSummary summary;
  YAML::Node resolved = YAML::Load(scenario.yaml);
  resolved["seed"] = seed;
  resolved["frames"] = frames;
  YAML::Emitter emitter;
  emitter << resolved;
  const std::string resolved_yaml = std::string(emitter.c_str()) + "\n";
  const std::vector<std::string> expected = ExpectedFiles(scenario, frames, options.sim.render_rgb);

  std::error_code ec;
  const bool occupied = fs::is_directory(options.out, ec) && !fs::is_empty(options.out, ec);
  int first = 0;
  if (occupied) {
    switch (options.existing) {
      case ExistingOutput::kRefuse:
        throw InputError("--out: '" + options.out.string() +
                         "' is not empty (--resume continues an interrupted render, --overwrite starts afresh)");
      case ExistingOutput::kResume: {
        const fs::path old_yaml = options.out / "scenario.yaml";
        if (!fs::exists(old_yaml, ec) || ReadFile(old_yaml) != resolved_yaml)
          throw InputError("--resume: '" + options.out.string() +
                           "' holds another dataset (its scenario.yaml is missing or differs from this scenario, seed "
                           "and frame count)");
        if (fs::exists(options.out / "complete.json", ec)) {
          summary.already_complete = true;
          summary.resumed_from = frames;
          return summary;
        }
        first = FirstIncompleteFrame(options.out, expected, scenario, frames);
        break;
      }
      case ExistingOutput::kOverwrite:
        for (const char* f : {"complete.json", "scenario.yaml", "sensors.json", "objects.json"})
          fs::remove(options.out / f, ec);
        for (const SensorSpec& s : scenario.sensors) fs::remove_all(options.out / s.name, ec);
        fs::remove_all(options.out / "gt_mesh", ec);
        break;
    }
  }
  summary.resumed_from = first;

  fs::create_directories(options.out, ec);
  if (ec) throw RuntimeError(options.out.string() + ": cannot create directory: " + ec.message());
  static const char* kDirs[] = {"depth", "depth_ideal", "rgb", "labels", "rgb_labels", "rgb_skin", "gt", "interference", "ir"};
  for (const SensorSpec& s : scenario.sensors)
    for (const char* d : kDirs) {
      const std::string name = d;
      if (!options.sim.render_rgb && (name == "rgb" || name == "rgb_labels" || name == "rgb_skin")) continue;
      if (name == "rgb_skin" && !scenario.HasSkin()) continue;
      if (name == "interference" && !WritesInterference(scenario, s)) continue;
      if (name == "ir" && s.noise != "speckle") continue;
      fs::create_directories(options.out / s.name / d, ec);
      if (ec) throw RuntimeError((options.out / s.name / d).string() + ": cannot create directory: " + ec.message());
    }

  for (const ObjectSpec& o : scenario.objects)
    if (o.skin) {
      fs::create_directories(options.out / "gt_mesh" / o.name, ec);
      if (ec) throw RuntimeError((options.out / "gt_mesh" / o.name).string() + ": cannot create directory: " + ec.message());
    }

  Write(options.out / "scenario.yaml", resolved_yaml, &summary.files);
  Write(options.out / "sensors.json", SensorsJson(scenario).dump(2) + "\n", &summary.files);
  Write(options.out / "objects.json", ObjectsJson(scenario).dump(2) + "\n", &summary.files);

  Simulator sim(scenario, options.sim);
  FrameTruth truth;
  std::vector<SensorFrame> sensor_frames;
  for (int f = first; f < frames; ++f) {
    sim.Render(f, seed, &truth, &sensor_frames);
    // Each file of the frame is encoded and written on its own task: PNG encoding dominates.
    std::vector<std::pair<fs::path, std::function<std::string()>>> jobs;
    for (size_t s = 0; s < scenario.sensors.size(); ++s) {
      const SensorSpec& sensor = scenario.sensors[s];
      const Eigen::Isometry3d& world_from_depth = truth.world_from_depth[s];  // where it is at this frame
      const SensorFrame& sf = sensor_frames[s];
      const fs::path dir = options.out / sensor.name;
      jobs.emplace_back(dir / "depth" / FrameName(f, "png"), [&sf] { return EncodeDepthPng(sf.noisy.depth_m); });
      if (WritesInterference(scenario, sensor))
        jobs.emplace_back(dir / "interference" / FrameName(f, "png"),
                          [&sf] { return EncodeMaskPng(sf.noisy.interference_dropout); });
      if (!sf.noisy.ir.empty())
        jobs.emplace_back(dir / "ir" / FrameName(f, "png"), [&sf] { return EncodeLabelPng(sf.noisy.ir); });
      jobs.emplace_back(dir / "depth_ideal" / FrameName(f, "png"), [&sf] { return EncodeDepthPng(sf.ideal.depth_m); });
      jobs.emplace_back(dir / "labels" / FrameName(f, "png"), [&sf] { return EncodeLabelPng(sf.ideal.label); });
      if (options.sim.render_rgb) {
        jobs.emplace_back(dir / "rgb" / FrameName(f, "png"), [&sf] { return EncodeRgbPng(sf.rgb.rgb); });
        jobs.emplace_back(dir / "rgb_labels" / FrameName(f, "png"), [&sf] { return EncodeLabelPng(sf.rgb.label); });
        if (!sf.rgb.skin.empty())
          jobs.emplace_back(dir / "rgb_skin" / FrameName(f, "png"), [&sf] { return EncodeMaskPng(sf.rgb.skin); });
      }
      json objects = json::array();
      for (size_t o = 0; o < scenario.objects.size(); ++o) {
        objects.push_back({{"id", o + 1},
                           {"name", scenario.objects[o].name},
                           {"world_from_object", Pose(truth.world_from_object[o])},
                           {"camera_from_object", Pose(world_from_depth.inverse() * truth.world_from_object[o])},
                           {"visible_pixels", sf.visible_pixels[o]},
                           {"visible_pixels_rgb", sf.visible_pixels_rgb[o]}});
        if (scenario.objects[o].shape.kind == ShapeSpec::Kind::kCheckerboard)
          objects.back()["corners"] =
              CornersJson(scenario.objects[o].shape.board, truth.world_from_object[o], sensor.params, world_from_depth);
      }
      const json gt = {{"frame", f},
                       {"time_s", truth.time_s},
                       {"world_from_depth", Pose(world_from_depth)},
                       {"world_from_rgb", Pose(sensor.params.WorldFromRgb(world_from_depth))},
                       {"world_from_projector", Pose(sensor.params.WorldFromProjector(world_from_depth))},
                       {"objects", objects}};
      std::string text = gt.dump() + "\n";
      jobs.emplace_back(dir / "gt" / FrameName(f, "json"), [text] { return text; });
    }
    for (size_t o = 0; o < scenario.objects.size(); ++o)
      if (scenario.objects[o].skin)
        jobs.emplace_back(options.out / "gt_mesh" / scenario.objects[o].name / FrameName(f, "ply"), [&, o] {
          return PosedMeshPly(scenario.objects[o], truth.posed[o], truth.world_from_object[o]);
        });
    tbb::parallel_for(size_t{0}, jobs.size(), [&](size_t j) { WriteFileAtomic(jobs[j].first, jobs[j].second()); });
    summary.files += jobs.size();
    ++summary.frames;
    if (options.progress) options.progress(f + 1, frames);
  }
  // The completion marker, last: every file with its size and checksum.
  json files = json::object();
  for (const std::string& rel : expected) {
    const std::string bytes = ReadFile(options.out / rel);
    char hex[17];
    std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(Fnv1a64(bytes)));
    files[rel] = {{"bytes", bytes.size()}, {"fnv1a64", hex}};
  }
  const json marker = {{"scenario", scenario.name}, {"seed", seed}, {"frames", frames},
                       {"file_count", expected.size()}, {"files", files}};
  WriteFileAtomic(options.out / "complete.json", marker.dump(1) + "\n");
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace kinsim::sim
