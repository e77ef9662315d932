// Conformance of every registered variant to its task interface (STYLE.md: one TEST_P over
// all of them), and the registry itself.
#include <algorithm>
#include <map>
#include <random>
#include <sstream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "algorithms/buckets.h"
#include "algorithms/calib/calib.h"
#include "algorithms/capture/capture.h"
#include "algorithms/colorseg/colorseg.h"
#include "algorithms/figureground/figureground.h"
#include "algorithms/periodicity/periodicity.h"
#include "algorithms/skin/skin.h"
#include "algorithms/dynamic/dynamic.h"
#include "algorithms/fusion/fusion.h"
#include "algorithms/track/kalman.h"
#include "algorithms/objects/objects.h"
#include "algorithms/pipelines/pipeline.h"
#include "algorithms/planes/planes.h"
#include "algorithms/nonrigid/tracker.h"
#include "algorithms/prescan/prescan.h"
#include "algorithms/pose/pose.h"
#include "algorithms/register/register.h"
#include "algorithms/registry.h"
#include "algorithms/track/track.h"
#include "apps/tasks.h"
#include "core/rng.h"
#include "metrics/metrics.h"
#include "sim/simulator.h"
#include "tests/test_util.h"

namespace kinsim::algorithms {
namespace {

/// Three frames of a small room with a crate and an orange ball rolling across.
const std::vector<RgbdFrame>& Frames() {
  static const std::vector<RgbdFrame> frames = [] {
    const std::string yaml =
        "name: t\nseed: 4\nframes: 3\nsensors:\n  - name: k0\n    noise: statistical\n"
        "    pose: {position: [0, 0, 1.0], look_at: [0, 3, 0.7]}\nobjects:\n"
        "  - {name: wall, class: background, shape: {box: {size: [6, 0.1, 3]}}, pose: {position: [0, 3.05, 1.5]}}\n"
        "  - {name: floor, class: background, shape: {plane: {size: [6, 6]}}, pose: {position: [0, 2, 0]}}\n"
        "  - {name: crate, class: stationary, shape: {box: {size: [0.5, 0.5, 0.6]}}, pose: {position: [0.6, 2.0, 0.3]}}\n"
        "  - name: ball\n    class: dynamic\n    shape: {sphere: {radius: 0.12}}\n"
        "    material: {color: [1.0, 0.35, 0.0]}\n"
        "    motion: {keyframes: [{t: 0, position: [-0.6, 1.8, 0.5]}, {t: 1, position: [0.6, 1.8, 0.5]}]}\n";
    static const sim::Scenario scenario = testing::Parse(yaml);
    sim::Simulator simulator(scenario);
    std::vector<RgbdFrame> out;
    std::vector<sim::SensorFrame> sensor_frames;
    sim::FrameTruth truth;
    const auto& k = scenario.sensors[0].params;
    for (int i = 0; i < 3; ++i) {
      simulator.Render(i * 4, scenario.seed, &truth, &sensor_frames);
      RgbdFrame f;
      f.index = i;
      f.time_s = truth.time_s;
      f.depth_m = sensor_frames[0].noisy.depth_m;
      f.rgb = sensor_frames[0].rgb.rgb;
      f.depth_camera = {k.depth.width, k.depth.height, k.depth.fx, k.depth.fy, k.depth.cx, k.depth.cy};
      f.rgb_camera = {k.rgb.width, k.rgb.height, k.rgb.fx, k.rgb.fy, k.rgb.cx, k.rgb.cy};
      f.rgb_from_depth = k.WorldFromRgb(scenario.sensors[0].world_from_depth).inverse() *
                         scenario.sensors[0].world_from_depth;
      out.push_back(std::move(f));
    }
    return out;
  }();
  return frames;
}

std::string Digest(const PixelBox& b) {
  return std::to_string(b.x) + "," + std::to_string(b.y) + "," + std::to_string(b.width) + "," +
         std::to_string(b.height);
}

/// A box template of the crate's size (0.5 x 0.5 x 0.6 m), points and normals on its faces.
Template CrateTemplate() {
  Template crate{"crate", {}, {}, 0};
  for (int i = 0; i <= 20; ++i)
    for (int j = 0; j <= 20; ++j)
      for (int axis = 0; axis < 3; ++axis)
        for (int side : {-1, 1}) {
          const Eigen::Vector3f half(0.25f, 0.25f, 0.3f);
          Eigen::Vector3f p, n = Eigen::Vector3f::Zero();
          p[axis] = side * half[axis];
          p[(axis + 1) % 3] = (i / 10.0f - 1) * half[(axis + 1) % 3];
          p[(axis + 2) % 3] = (j / 10.0f - 1) * half[(axis + 2) % 3];
          n[axis] = static_cast<float>(side);
          crate.points.push_back(p);
          crate.normals.push_back(n);
        }
  crate.diameter_m = Diameter(crate.points);
  return crate;
}

/// `rgb`'s colours warmed towards skin by a multiplicative map (black stays black): the grey
/// wall becomes skin-toned, the orange ball not.
Image<Rgb8> Warm(const Image<Rgb8>& rgb) {
  Image<Rgb8> warm = rgb;
  for (size_t i = 0; i < warm.size(); ++i) {
    const Rgb8 c = warm.data()[i];
    warm.data()[i] = Rgb8{static_cast<uint8_t>(std::min(255, (c.r * 9 + c.g * 3) / 10)), static_cast<uint8_t>(c.g * 3 / 5),
                          static_cast<uint8_t>(c.b / 2)};
  }
  return warm;
}

/// 48 frames at 30 fps from `frames` in turn, warmed towards skin and, but the first (still),
/// shaken sideways by 3 sin(2 pi 2 t) px: a waving skin-toned scene (blank frames stay blank).
std::vector<RgbdFrame> ShakenFrames(const std::vector<RgbdFrame>& frames) {
  std::vector<RgbdFrame> out;
  for (int k = 0; k < 48 && !frames.empty(); ++k) {
    RgbdFrame f = frames[k % frames.size()];
    f.index = k;
    f.time_s = k / 30.0;
    if (!f.rgb.empty()) {
      const Image<Rgb8> warm = Warm(f.rgb);
      const int shift = k == 0 ? 0 : static_cast<int>(std::lround(3 * std::sin(2 * M_PI * 2 * k / 30.0)));
      for (int v = 0; v < warm.height(); ++v)
        for (int u = 0; u < warm.width(); ++u) f.rgb(u, v) = warm(std::clamp(u - shift, 0, warm.width() - 1), v);
    }
    out.push_back(std::move(f));
  }
  return out;
}

/// A task's conformance driver: runs a variant over frames through the task's interface and
/// returns the digest of all it returned; `blank` is what two blank frames must give (a digest,
/// or its start when `blank_is_prefix`).
struct TaskDriver {
  std::string (*run)(const Registry& r, const VariantInfo& info, const std::vector<RgbdFrame>& frames);
  std::string blank;
  bool blank_is_prefix = false;
};

std::ostringstream DigestStream() {
  std::ostringstream out;
  out.precision(17);
  return out;
}

/// The points right of centre and nearer than 2.6 m: the crate of Frames()' scene.
std::vector<Eigen::Vector3f> CratePoints(const RgbdFrame& f) {
  std::vector<Eigen::Vector3f> points;
  for (const auto& p : CloudFromDepth(f.depth_m, f.depth_camera).points)
    if (p.x() > 0.3f && p.z() < 2.6f && p.y() < 0.6f) points.push_back(p);
  return points;
}

/// The box of the orange pixels (Frames()' ball) of a frame; a fixed box when there are none.
PixelBox OrangeBox(const RgbdFrame& f) {
  int x0 = f.rgb.width(), y0 = f.rgb.height(), x1 = -1, y1 = -1;
  for (int v = 0; v < f.rgb.height(); ++v)
    for (int u = 0; u < f.rgb.width(); ++u) {
      const Rgb8& c = f.rgb(u, v);
      if (c.r > 150 && c.g < 140 && c.b < 80 && c.r > c.g + 60) x0 = std::min(x0, u), y0 = std::min(y0, v), x1 = std::max(x1, u), y1 = std::max(y1, v);
    }
  if (x1 < 0) return PixelBox{120, 150, 120, 120};
  return PixelBox{x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

/// A patch of the wall of Frames()' first frame, 1 cm before it, as a body (depth camera frame).
BodyReference WallPatch() {
  BodyReference body;
  const RgbdFrame& f0 = Frames()[0];
  for (int v = 200; v < 280; v += 4)
    for (int u = 280; u < 360; u += 4) {
      const float z = f0.depth_m(u, v);
      if (!(z > 0)) continue;
      const Eigen::Vector3d p = f0.depth_camera.Unproject(u, v, z).cast<double>();
      body.vertices.push_back(p * ((p.z() - 0.01) / p.z())), body.normals.push_back(-p.normalized());
    }
  return body;
}

/// One driver per task; a task of harness::TaskSpecs() without one fails EveryTaskHasADriver.
const std::map<std::string, TaskDriver>& Drivers() {
  static const std::map<std::string, TaskDriver> drivers = {
      {"planes",
       {[](const Registry& r, const VariantInfo& info, const std::vector<RgbdFrame>& frames) {
          auto out = DigestStream();
          auto a = r.MakeAs<PlaneSegmenter>(info.name);
          for (const auto& f : frames)
            for (const auto& p : a->Segment(f).planes) out << p.coefficients.transpose() << ' ' << p.pixels.size() << ';';
          return out.str();
        },
        ""}},
      {"objects",
       {[](const Registry& r, const VariantInfo& info, const std::vector<RgbdFrame>& frames) {
          auto out = DigestStream();
          auto a = r.MakeAs<ObjectSegmenter>(info.name);
          for (const auto& f : frames)
            for (const auto& o : a->Segment(f).objects) out << o.centroid_m.transpose() << ' ' << o.pixels.size() << ';';
          return out.str();
        },
        ""}},
      {"dynamic",
       {[](const Registry& r, const VariantInfo& info, const std::vector<RgbdFrame>& frames) {
          auto out = DigestStream();
          auto a = r.MakeAs<DynamicDetector>(info.name);
          for (const auto& f : frames) {
            for (const auto& b : a->Detect(f).boxes) out << Digest(b) << ';';
            out << '|';
          }
          return out.str();
        },
        "||"}},
      {"track",
       {[](const Registry& r, const VariantInfo& info, const std::vector<RgbdFrame>& frames) {
          auto out = DigestStream();
          auto a = r.MakeAs<Tracker>(info.name);
          const PixelBox start = OrangeBox(frames[0]);
          for (size_t i = 0; i < frames.size(); ++i) {
            const TrackState s = i == 0 ? a->Start(frames[0], start) : a->Update(frames[i]);
            out << s.valid << ' ' << Digest(s.box) << ' ' << s.has_position << ' ' << s.position_m.transpose() << ';';
          }
          return out.str();
        },
        "0 ", true}},  // lost: no hue to follow
      {"register",
       {[](const Registry& r, const VariantInfo& info, const std::vector<RgbdFrame>& frames) {
          // A box template (the crate's size) against the crate's points.
          auto out = DigestStream();
          auto a = r.MakeAs<Registrar>(info.name);
          a->SetTemplates(TemplateDatabase{{CrateTemplate()}});
          for (const auto& f : frames) {
            const RegistrationResult res = a->Register(CratePoints(f), f.down);
            out << res.success << ' ' << res.template_index << ' ' << res.camera_from_object.matrix() << ' '
                << res.fitness << ';';
          }
          return out.str();
        },
        "0 -1 ", true}},  // no points: no registration
      {"colorseg",
       {[](const Registry& r, const VariantInfo& info, const std::vector<RgbdFrame>& frames) {
          // The orange ball's colour.
          auto out = DigestStream();
          auto a = r.MakeAs<ColorSegmenter>(info.name);
          for (const auto& f : frames) out << a->Segment(f, Rgb8{230, 90, 10}).pixels.size() << ';';
          return out.str();
        },
        "0;0;"}},  // black frames match no orange
      {"skin",
       {[](const Registry& r, const VariantInfo& info, const std::vector<RgbdFrame>& frames) {
          // The frame's colours warmed towards skin (Warm). A trained variant learns from an
          // image of such warm tones (skin) beside saturated primaries, whites and greys.
          auto out = DigestStream();
          auto a = r.MakeAs<SkinDetector>(info.name);
          if (!a->TrainingScenario().empty()) {
            Image<Rgb8> rgb(64, 64);
            Image<uint8_t> skin(64, 64, 0);
            for (int v = 0; v < 64; ++v)
              for (int u = 0; u < 64; ++u) {
                const int g = 40 + 3 * v;
                if (u < 32) {
                  rgb(u, v) = Rgb8{static_cast<uint8_t>(std::min(255, g * 6 / 5)), static_cast<uint8_t>(g * 3 / 5), static_cast<uint8_t>(g / 2)};
                  skin(u, v) = 255;
                } else {
                  const int k = (u + v) % 4;
                  rgb(u, v) = k == 0 ? Rgb8{static_cast<uint8_t>(g), 0, 0} : k == 1 ? Rgb8{0, static_cast<uint8_t>(g), 0}
                            : k == 2 ? Rgb8{0, 0, static_cast<uint8_t>(g)} : Rgb8{static_cast<uint8_t>(g), static_cast<uint8_t>(g), static_cast<uint8_t>(g)};
                }
              }
            a->Train({{&rgb, &skin}});
          }
          Image<uint8_t> mask;
          for (const auto& f : frames) {
            a->Detect(Warm(f.rgb), &mask);
            long count = 0, moment = 0;
            for (size_t i = 0; i < mask.size(); ++i)
              if (mask.data()[i]) ++count, moment += static_cast<long>(i % 640);
            out << count << ' ' << moment << ';';
          }
          return out.str();
        },
        "0 0;0 0;"}},  // black frames hold no skin
      {"periodicity",
       {[](const Registry& r, const VariantInfo& info, const std::vector<RgbdFrame>& frames) {
          // The frames shaken (ShakenFrames): blank frames have nothing to seed on.
          auto out = DigestStream();
          auto a = r.MakeAs<PeriodicityDetector>(info.name);
          for (const RgbdFrame& f : ShakenFrames(frames)) {
            const PeriodicityResult res = a->Frame(f);
            if (res.points.empty()) continue;
            int periodic = 0;
            double hz = 0;
            for (const auto& p : res.points) periodic += p.periodic, hz += p.frequency_hz;
            out << f.index << ' ' << res.points.size() << ' ' << periodic << ' ' << hz << ';';
          }
          return out.str();
        },
        ""}},  // blank frames: no skin, no points
      {"figureground",
       {[](const Registry& r, const VariantInfo& info, const std::vector<RgbdFrame>& frames) {
          // The frames shaken (ShakenFrames), the first one still: the template's pixel count
          // and its first pixel.
          auto out = DigestStream();
          auto a = r.MakeAs<FigureGround>(info.name);
          for (const RgbdFrame& f : ShakenFrames(frames)) a->Frame(f);
          const FigureGroundResult res = a->Result();
          long count = 0, first = -1;
          for (size_t i = 0; i < res.mask.size(); ++i)
            if (res.mask.data()[i]) ++count, first = first < 0 ? static_cast<long>(i) : first;
          out << count << ' ' << first << ' ' << res.seeds.size() << ';';
          return out.str();
        },
        "0 -1 0;"}},  // blank frames: no arm, no template
      {"pose",
       {[](const Registry& r, const VariantInfo& info, const std::vector<RgbdFrame>& frames) {
          // The crate as a box model, searched around a rough guess of its pose.
          auto out = DigestStream();
          auto a = r.MakeAs<PoseEstimator>(info.name);
          const PoseModel crate = PoseModel::Box({0.5, 0.5, 0.6});
          for (const auto& f : frames) {
            PoseRegion region;
            region.center.translation() = Eigen::Vector3d(0.6, 0.4, 2.2);
            const PoseEstimate e = a->Estimate(CratePoints(f), crate, region, /*seed=*/5);
            out << e.success << ' ' << e.camera_from_object.matrix() << ' ' << e.evaluations << ';';
          }
          return out.str();
        },
        "0 ", true}},  // no points: no estimate
      {"calib",
       {[](const Registry& r, const VariantInfo& info, const std::vector<RgbdFrame>& frames) {
          // Each frame's depth as the truth of a capture whose measurement reads 1 cm/m^2 far;
          // the digest is the mean corrected depth and the count of depth pixels.
          auto out = DigestStream();
          auto a = r.MakeAs<DepthCalibrator>(info.name);
          std::vector<Image<float>> measured;
          for (const auto& f : frames) {
            measured.push_back(f.depth_m);
            for (size_t i = 0; i < f.depth_m.size(); ++i) {
              const float z = f.depth_m.data()[i];
              measured.back().data()[i] = z > 0 ? z + 0.01f * z * z : 0.f;
            }
          }
          std::vector<DepthCapture> captures;
          for (size_t i = 0; i < frames.size(); ++i) captures.push_back({&measured[i], &frames[i].depth_m});
          const DepthCalibration c = a->Fit(frames[0].depth_m.width(), frames[0].depth_m.height(), captures);
          for (auto& m : measured) {
            c.Apply(&m);
            double sum = 0;
            size_t n = 0;
            for (size_t i = 0; i < m.size(); ++i)
              if (m.data()[i] > 0) sum += m.data()[i], ++n;
            out << (n ? sum / n : 0.0) << ' ' << n << ';';
          }
          return out.str();
        },
        "0 0;0 0;"}},  // no depth: nothing to correct
      {"fusion",
       {[](const Registry& r, const VariantInfo& info, const std::vector<RgbdFrame>& frames) {
          // Every frame fused where its camera is; the mesh's size and centroid.
          auto out = DigestStream();
          auto a = r.MakeAs<Fusion>(info.name);
          for (const auto& f : frames) a->Integrate(f);
          const ColoredMesh mesh = a->Mesh();
          out << mesh.vertices.size() << ' ' << mesh.triangles.size();
          if (!mesh.vertices.empty()) {
            Eigen::Vector3d sum = Eigen::Vector3d::Zero();
            for (const auto& v : mesh.vertices) sum += v.cast<double>();
            out << ' ' << (sum / mesh.vertices.size()).transpose();
          }
          out << ';';
          return out.str();
        },
        "0 0;"}},  // nothing to fuse in blank frames
      {"prescan",
       {[](const Registry& r, const VariantInfo& info, const std::vector<RgbdFrame>& frames) {
          // Every frame as the pre-scan; the room's planes, the components and the mesh's size.
          auto out = DigestStream();
          auto a = r.MakeAs<RoomScanner>(info.name);
          for (const auto& f : frames) a->AddFrame(f);
          const RoomModel m = a->Finish();
          out << m.mesh.vertices.size() << ' ' << m.components << ' ' << m.planes.size();
          for (const auto& p : m.planes) out << ' ' << p.transpose();
          out << ';';
          return out.str();
        },
        "0 0 0;"}},  // nothing fused in blank frames
      {"nonrigid",
       {[](const Registry& r, const VariantInfo& info, const std::vector<RgbdFrame>& frames) {
          // Per frame the wall patch's vertices' mean motion (um): the fit pulls it onto the
          // wall, and blank frames leave it where it is.
          const BodyReference body = WallPatch();
          auto out = DigestStream();
          auto a = r.MakeAs<NonrigidTracker>(info.name);
          a->Start({body}, {});
          for (const auto& f : frames) {
            RigFrame rig;
            rig.sensors.push_back(f);
            a->Track(rig);
            double sum = 0;
            for (size_t i = 0; i < body.vertices.size(); ++i) sum += (a->Vertices(0)[i] - body.vertices[i]).norm();
            out << std::lround(1e6 * sum / body.vertices.size()) << ';';
          }
          return out.str();
        },
        "0;0;"}},  // nothing observed: the body stays
      {"capture",
       {[](const Registry& r, const VariantInfo& info, const std::vector<RgbdFrame>& frames) {
          // The wall patch as the person, no background: per frame the pixels labelled the
          // person and left unmatched, the new objects, and the accumulated model's vertices.
          auto out = DigestStream();
          auto a = r.MakeAs<Capture>(info.name);
          a->Start({WallPatch()}, {}, {});
          for (const auto& f : frames) {
            RigFrame rig;
            rig.sensors.push_back(f);
            a->Frame(rig);
            const Image<uint16_t>& labels = a->Labels(0);
            int person = 0, other = 0;
            for (int v = 0; v < labels.height(); ++v)
              for (int u = 0; u < labels.width(); ++u) person += labels(u, v) == kFirstTracked, other += labels(u, v) > kFirstTracked;
            out << person << ' ' << other << ' ' << a->NewObjects().size() << ' ' << a->Model(0).vertices.size() << ';';
          }
          return out.str();
        },
        "0 0 0 0;0 0 0 0;"}},  // nothing observed: nothing labelled, nothing accumulated
      {"pipeline",
       {[](const Registry& r, const VariantInfo& info, const std::vector<RgbdFrame>& frames) {
          // The whole system with the crate as its database: planes, objects, tracks per frame.
          auto out = DigestStream();
          auto a = r.MakeAs<ScenePipeline>(info.name);
          a->SetTemplates(TemplateDatabase{{CrateTemplate()}});
          for (const auto& f : frames) {
            const SceneDescription& scene = a->Frame(f);
            out << scene.planes.size() << ' ' << scene.objects.size() << ' ' << scene.tracks.size();
            for (const auto& o : scene.objects) out << ' ' << o.template_index << ' ' << o.camera_from_object.matrix();
            for (const auto& t : scene.tracks) out << ' ' << t.id << ' ' << t.state.position_m.transpose();
            out << ';';
          }
          return out.str();
        },
        "0 0 0;0 0 0;"}},  // nothing in blank frames
  };
  return drivers;
}

/// Runs a variant over the frames through its task's driver.
std::string RunVariant(const VariantInfo& info, const std::vector<RgbdFrame>& frames) {
  const auto it = Drivers().find(info.task);
  if (it == Drivers().end()) {
    ADD_FAILURE() << "no conformance driver for task " << info.task;
    return "";
  }
  return it->second.run(GlobalRegistry(), info, frames);
}

TEST(Conformance, EveryTaskHasADriverAndEveryVariantATask) {
  for (const auto& t : harness::TaskSpecs()) {
    EXPECT_TRUE(Drivers().count(t.name)) << "task " << t.name << " has no conformance driver";
    EXPECT_FALSE(GlobalRegistry().Match(t.name + ".*").empty()) << "task " << t.name << " has no variant";
  }
  for (const auto& [task, driver] : Drivers()) EXPECT_TRUE(harness::FindTaskSpec(task)) << task;
  for (const auto* v : GlobalRegistry().All()) EXPECT_TRUE(harness::FindTaskSpec(v->task)) << v->name;
}

class Conformance : public ::testing::TestWithParam<std::string> {
 protected:
  const VariantInfo& info() const { return *GlobalRegistry().Find(GetParam()); }
};

TEST_P(Conformance, NameStartsWithItsTaskAndParamsAreDocumented) {
  EXPECT_EQ(info().name.rfind(info().task + ".", 0), 0u);
  EXPECT_FALSE(info().description.empty());
  for (const auto& [k, v] : info().params) {
    const ParamSpec& spec = info().param_specs.at(k);
    EXPECT_FALSE(spec.doc.empty()) << k;
    EXPECT_EQ(spec.type == "enum" || spec.type == "string", std::holds_alternative<std::string>(v)) << k;
    if (spec.type == "enum") {
      EXPECT_NE(std::find(spec.choices.begin(), spec.choices.end(), std::get<std::string>(v)), spec.choices.end()) << k;
    }
  }
}

// Every option's type and range are enforced, each error one line naming the variant, the
// option and the value: an unknown option, a value below an option's range, a string where a
// number is due, a number where a name is due, and an unknown name.
TEST_P(Conformance, UnknownAndInvalidParametersAreInputErrors) {
  const auto rejects = [&](const std::string& option, const ParamValue& value) {
    try {
      GlobalRegistry().Make(GetParam(), {{option, value}});
      ADD_FAILURE() << option << " = " << ParamText(value) << " accepted";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr(GetParam() + ": ")) << option;
      EXPECT_THAT(e.what(), ::testing::HasSubstr(option)) << option;
      EXPECT_THAT(e.what(), ::testing::HasSubstr(ParamText(value))) << option;
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << option;
    }
  };
  rejects("no_such_parameter", 1.0);
  for (const auto& [name, value] : info().params) {
    const ParamSpec& spec = info().param_specs.at(name);
    if (spec.type == "enum") {
      rejects(name, std::string("no_such_choice"));
      rejects(name, 1.0);
      for (const auto& choice : spec.choices) EXPECT_NO_THROW(GlobalRegistry().Make(GetParam(), {{name, choice}})) << choice;
      continue;
    }
    if (spec.type == "string") {  // a number, or text no option's grammar allows (names, OPTION=VALUE lists)
      rejects(name, 1.0);
      rejects(name, std::string("not a/valid value"));
      continue;
    }
    rejects(name, std::string("abc"));
    if (spec.range.bounded_below()) rejects(name, spec.range.lo - (spec.type == "integer" ? 1.0 : 1e-3 * std::max(1.0, std::abs(spec.range.lo))));
    if (spec.type == "integer") rejects(name, 0.5);
  }
}

TEST_P(Conformance, EmptyInputGivesAnEmptyResultWithoutCrashing) {
  const std::vector<RgbdFrame> empty(2);  // no images at all
  RunVariant(info(), empty);
  std::vector<RgbdFrame> blank(2);
  for (auto& f : blank) {
    f.depth_m = Image<float>(640, 480, 0.f);
    f.rgb = Image<Rgb8>(640, 480);
  }
  const std::string digest = RunVariant(info(), blank);
  const TaskDriver& driver = Drivers().at(info().task);
  if (driver.blank_is_prefix)
    EXPECT_THAT(digest, ::testing::StartsWith(driver.blank));
  else
    EXPECT_EQ(digest, driver.blank);
}

TEST_P(Conformance, DeterministicAcrossInstances) {
  const std::string a = RunVariant(info(), Frames());
  const std::string b = RunVariant(info(), Frames());
  EXPECT_EQ(a, b);
  // The digest carries the result: the scene gives another than as many blank frames.
  std::vector<RgbdFrame> blank(Frames().size());
  for (auto& f : blank) {
    f.depth_m = Image<float>(640, 480, 0.f);
    f.rgb = Image<Rgb8>(640, 480);
    f.depth_camera = Frames()[0].depth_camera;
    f.rgb_camera = Frames()[0].rgb_camera;
  }
  EXPECT_NE(a, RunVariant(info(), blank)) << "the variant's output on the scene is that of blank frames";
}

std::vector<std::string> AllVariants() {
  std::vector<std::string> names;
  for (const auto* v : GlobalRegistry().All()) names.push_back(v->name);
  return names;
}

INSTANTIATE_TEST_SUITE_P(Registered, Conformance, ::testing::ValuesIn(AllVariants()),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           std::string s = p.param;
                           for (char& c : s)
                             if (c == '.') c = '_';
                           return s;
                         });

// A known regional bias e(u, v, z) = a(u) z^2 + b(v) z + c: captured on flat truths at
// several depths, fitted per block and removed; at depths between the captures the residual
// is a small fraction of the bias.
// Skin rules on known colours: a light and a dark skin tone under daylight, against a blue
// shirt, a green wall, white and black; the histogram model learns exactly the colours it was
// shown (and nothing it was not), and a higher threshold never calls more pixels skin.
TEST(Skin, RulesTellKnownSkinTonesFromOtherColours) {
  const std::vector<Rgb8> skin = {{224, 172, 142}, {160, 100, 60}}, other = {{40, 60, 200}, {60, 160, 70}, {250, 250, 250}, {0, 0, 0}};
  Image<Rgb8> img(static_cast<int>(skin.size() + other.size()), 1);
  for (size_t i = 0; i < skin.size(); ++i) img.data()[i] = skin[i];
  for (size_t i = 0; i < other.size(); ++i) img.data()[skin.size() + i] = other[i];
  for (const char* name : {"skin.rgb_rule", "skin.ycrcb", "skin.hsv"}) {
    Image<uint8_t> mask;
    GlobalRegistry().MakeAs<SkinDetector>(name)->Detect(img, &mask);
    ASSERT_EQ(mask.size(), img.size());
    for (size_t i = 0; i < img.size(); ++i) EXPECT_EQ(mask.data()[i] != 0, i < skin.size()) << name << " colour " << i;
  }
  // Kovac et al.'s rule by hand: R 96 G 41 B 21 passes, R 95 does not (R > 95).
  Image<Rgb8> edge(2, 1);
  edge(0, 0) = Rgb8{96, 41, 21};
  edge(1, 0) = Rgb8{95, 41, 21};
  Image<uint8_t> mask;
  GlobalRegistry().MakeAs<SkinDetector>("skin.rgb_rule")->Detect(edge, &mask);
  EXPECT_EQ(mask(0, 0), 255);
  EXPECT_EQ(mask(1, 0), 0);

  // The histogram: 3 skin samples of one colour and 1 of it labelled not skin (ratio 3 / 1 over
  // the priors), another colour only ever not skin, a third never seen.
  Image<Rgb8> train(8, 1);
  Image<uint8_t> label(8, 1, 0);
  for (int u = 0; u < 4; ++u) train(u, 0) = Rgb8{200, 140, 110}, label(u, 0) = u < 3 ? 255 : 0;
  for (int u = 4; u < 8; ++u) train(u, 0) = Rgb8{40, 60, 200};
  Image<Rgb8> probe(3, 1);
  probe(0, 0) = Rgb8{200, 140, 110};
  probe(1, 0) = Rgb8{40, 60, 200};
  probe(2, 0) = Rgb8{10, 250, 10};
  // P(c | skin) = 1, P(c | other) = 1 / 5: the ratio is 5.
  for (const auto& [theta, expect] : {std::pair{4.9, 255}, {5.0, 255}, {5.1, 0}}) {
    auto h = GlobalRegistry().MakeAs<SkinDetector>("skin.histogram", {{"theta", theta}});
    h->Train({{&train, &label}});
    h->Detect(probe, &mask);
    EXPECT_EQ(mask(0, 0), expect) << theta;
    EXPECT_EQ(mask(1, 0), 0);
    EXPECT_EQ(mask(2, 0), 0);  // unseen colours are not skin
  }
  EXPECT_THROW(GlobalRegistry().MakeAs<SkinDetector>("skin.histogram", {{"bins", 24.0}}), InputError);
}

// Periodicity of trajectories: a 2 Hz sine at 30 FPS (with a little noise, on a drift) is found
// at 2.0 +- 0.1 Hz by both tests; white noise, a drift, and a random walk are not periodic; and
// a sine only in the second half of the window is periodic in that half alone.
TEST(Periodicity, ASineIsFoundAtItsFrequencyAndNoiseAndDriftAreNot) {
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.f, 0.3f);
  auto sine = [&](int n, double hz, int from = 0) {
    std::vector<Eigen::Vector2f> t;
    for (int i = 0; i < n; ++i) {
      const double s = i >= from ? std::sin(2 * M_PI * hz * (i - from) / 30.0) : 0.0;
      t.emplace_back(static_cast<float>(40 + 0.05 * i + 6 * s + noise(rng)), static_cast<float>(60 + 2 * s + noise(rng)));
    }
    return t;
  };
  for (const int method : {0, 1}) {
    PeriodicityOptions o;
    o.method = method;
    for (const double hz : {1.0, 1.5, 2.0, 3.0}) {  // at least two cycles in the 64 frames
      const PeriodicityTest t = TestTrajectory(sine(64, hz), 30, o);
      EXPECT_TRUE(t.periodic) << method << " " << hz << " score " << t.score;
      EXPECT_NEAR(t.frequency_hz, hz, 0.1) << method;
    }
    std::normal_distribution<float> jitter(0.f, 2.f);
    std::vector<Eigen::Vector2f> white, drift, walk;
    Eigen::Vector2f at(50, 50);
    for (int i = 0; i < 64; ++i) {
      white.emplace_back(50 + jitter(rng), 50 + jitter(rng));
      drift.emplace_back(50 + 0.5f * i + noise(rng), 50 - 0.2f * i + noise(rng));
      at += Eigen::Vector2f(jitter(rng), jitter(rng));
      walk.push_back(at);
    }
    EXPECT_FALSE(TestTrajectory(white, 30, o).periodic) << method;
    EXPECT_FALSE(TestTrajectory(drift, 30, o).periodic) << method;  // moves, but only by the trend
    EXPECT_FALSE(TestTrajectory(walk, 30, o).periodic) << method;
  }
  // The sine starts halfway, after a random walk: the whole window is not periodic, its newest
  // half is, at 2 Hz.
  PeriodicityOptions o;
  std::vector<Eigen::Vector2f> late = sine(64, 2.0, 32);
  std::normal_distribution<float> step(0.f, 2.5f);
  Eigen::Vector2f at = late[0];
  for (int i = 0; i < 32; ++i) at += Eigen::Vector2f(step(rng), step(rng)), late[i] = at;
  const Eigen::Vector2f offset = at - late[32];  // the swing starts where the walk ended
  for (int i = 32; i < 64; ++i) late[i] += offset;
  EXPECT_FALSE(TestTrajectory(late, 30, o).periodic);
  const std::vector<Eigen::Vector2f> half(late.begin() + 32, late.end());
  const PeriodicityTest t = TestTrajectory(half, 30, o);
  EXPECT_TRUE(t.periodic) << t.score;
  EXPECT_NEAR(t.frequency_hz, 2.0, 0.1);
}

// The detector end to end on frames: a skin-coloured square on a grey background wanders for 32
// frames, then swings at 2 Hz; after 64 frames the seed's test finds nothing periodic over the
// whole window and halves it: the square's points are periodic on the newest 32 frames.
TEST(Periodicity, TheDetectorHalvesItsWindowToFindALateSwing) {
  auto detector = GlobalRegistry().MakeAs<PeriodicityDetector>("periodicity.stft");
  std::mt19937 rng(5);
  std::normal_distribution<double> step(0, 2.5);
  double x = 60, y = 60;
  PeriodicityResult last;
  for (int k = 0; k < 64; ++k) {
    if (k < 32) x += step(rng), y += step(rng);
    const double s = k >= 32 ? std::sin(2 * M_PI * 2 * (k - 32) / 30.0) : 0;
    RgbdFrame f;
    f.index = k;
    f.time_s = k / 30.0;
    f.rgb = Image<Rgb8>(128, 128, Rgb8{90, 110, 140});
    for (int v = 0; v < 128; ++v)
      for (int u = 0; u < 128; ++u)
        if (std::abs(u - (x + 8 * s)) < 6 && std::abs(v - y) < 6) f.rgb(u, v) = Rgb8{220, 160, 130};
    const PeriodicityResult r = detector->Frame(f);
    if (!r.points.empty()) last = r;
    if (k == 63) {
      ASSERT_FALSE(r.points.empty());
    }
  }
  int periodic = 0;
  for (const auto& p : last.points) {
    EXPECT_EQ(p.window_frames, 32);
    if (!p.periodic) continue;
    ++periodic;
    EXPECT_NEAR(p.frequency_hz, 2.0, 0.15);
  }
  EXPECT_GT(periodic, static_cast<int>(last.points.size()) / 2);
}

// The seed's fill: a label image of three regions (left, middle, right) and a path through the
// left and the middle gives exactly their union; a region with fewer seeds than asked, or
// larger than allowed, stays out; a label split in two places is two regions.
TEST(FigureGroundFill, APathThroughTwoOfThreeRegionsGivesExactlyTheirUnion) {
  const int w = 30, h = 10;
  std::vector<int> labels(w * h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) labels[v * w + u] = u < 10 ? 1 : u < 20 ? 2 : 3;
  std::vector<Eigen::Vector2f> path;
  for (int u = 2; u <= 17; ++u) path.emplace_back(static_cast<float>(u), 5.f);  // 8 in left, 8 in middle
  const Image<uint8_t> mask = FillRegions(labels, w, h, path, 1);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) EXPECT_EQ(mask(u, v), u < 20 ? 255 : 0) << u << "," << v;
  const Image<uint8_t> strict = FillRegions(labels, w, h, path, 9);  // neither holds 9 seeds
  EXPECT_TRUE(std::all_of(strict.data(), strict.data() + strict.size(), [](uint8_t x) { return x == 0; }));
  const Image<uint8_t> small = FillRegions(labels, w, h, path, 1, 99);  // each region is 100 px
  EXPECT_TRUE(std::all_of(small.data(), small.data() + small.size(), [](uint8_t x) { return x == 0; }));
  for (int v = 0; v < h; ++v) labels[v * w + 25] = 1;  // label 1 again, apart from the left region
  const Image<uint8_t> split = FillRegions(labels, w, h, path, 1);
  for (int v = 0; v < h; ++v) EXPECT_EQ(split(25, v), 0);
}

TEST(BucketGrid, FindsTheSameNearestPointAsBruteForce) {
  // 3000 points on a box's surface and 2000 queries around it, some far off the grid: the
  // grid's answer is the brute-force nearest within the limit, or none when none is.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 3000; ++i) {
    Eigen::Vector3f p(0.2f * u(rng), 0.15f * u(rng), 0.4f * u(rng));
    const int axis = i % 3;
    p[axis] = (u(rng) < 0 ? -1.f : 1.f) * (axis == 0 ? 0.2f : axis == 1 ? 0.15f : 0.4f);
    points.push_back(p);
  }
  BucketGrid grid;
  grid.Build(points, 0.02f);
  int found = 0;
  for (int q = 0; q < 2000; ++q) {
    const Eigen::Vector3f x(0.4f * u(rng), 0.3f * u(rng), 0.6f * u(rng));
    const float limit2 = q % 2 ? 0.05f * 0.05f : 0.01f * 0.01f;
    float best2 = limit2;
    int best = -1;
    for (size_t i = 0; i < points.size(); ++i)
      if ((points[i] - x).squaredNorm() <= best2) best2 = (points[i] - x).squaredNorm(), best = static_cast<int>(i);
    const int got = grid.Nearest(x, limit2);
    ASSERT_EQ(got >= 0, best >= 0) << "query " << q;
    if (best < 0) continue;
    ++found;
    EXPECT_FLOAT_EQ((points[got] - x).squaredNorm(), best2) << "query " << q;
  }
  EXPECT_GT(found, 200);  // the queries reach the surface often enough to mean something
  EXPECT_EQ(BucketGrid().Nearest(Eigen::Vector3f::Zero(), 1.f), -1);  // empty: none
}

TEST(DepthCalibration, RemovesAKnownSmoothQuadraticBias) {
  const int w = 160, h = 120;
  const auto bias = [&](int u, int v, double z) {
    return (0.002 + 0.001 * std::sin(u / 40.0)) * z * z + 0.003 * std::cos(v / 30.0) * z - 0.002;
  };
  CalibOptions o;
  o.overlap_px = 0;
  DepthCalibration calibration(w, h, o);
  for (double z : {0.8, 1.6, 2.4, 3.2, 4.0}) {
    Image<float> truth(w, h, static_cast<float>(z)), measured(w, h);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) measured(u, v) = static_cast<float>(z + bias(u, v, z));
    measured(3, 3) = 0.f;  // a hole is skipped
    calibration.Add(measured, truth);
  }
  calibration.Fit();
  double before = 0, after = 0;
  for (double z : {1.1, 2.0, 3.5}) {
    Image<float> depth(w, h);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) depth(u, v) = static_cast<float>(z + bias(u, v, z));
    depth(5, 5) = 0.f;
    calibration.Apply(&depth);
    EXPECT_EQ(depth(5, 5), 0.f);  // no return stays no return
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        if (u == 5 && v == 5) continue;
        before = std::max(before, std::abs(bias(u, v, z)));
        after = std::max(after, std::abs(depth(u, v) - z));
      }
  }
  EXPECT_GT(before, 0.01);
  EXPECT_LT(after, 0.1 * before) << after;
  EXPECT_THROW(calibration.Add(Image<float>(10, 10), Image<float>(10, 10)), InputError);
}

// A linear fit removes a linear bias exactly but not a quadratic one, which the quadratic fit
// removes; one block cannot follow a field that varies across the image, 20 x 15 blocks can,
// with or without the seed's 16 px of overlap (errors away from the image border, where the
// outermost blocks' coefficients are held).
TEST(DepthCalibration, DegreeBlocksAndOverlapFitWhatTheyCan) {
  const int w = 320, h = 240;
  const auto options = [](int bx, int by, int degree, int overlap) {
    CalibOptions o;
    o.blocks_x = bx, o.blocks_y = by, o.degree = degree, o.overlap_px = overlap;
    return o;
  };
  const auto fit = [&](int bx, int by, int degree, int overlap, double (*bias)(int, int, double)) {
    DepthCalibration c(w, h, options(bx, by, degree, overlap));
    for (double z : {0.8, 1.6, 2.4, 3.2, 4.0}) {
      Image<float> truth(w, h, static_cast<float>(z)), measured(w, h);
      for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u) measured(u, v) = static_cast<float>(z + bias(u, v, z));
      c.Add(measured, truth);
    }
    EXPECT_EQ(c.samples(), 5u * w * h);  // a sample in several blocks' overlap counts once
    c.Fit();
    double worst = 0;
    for (double z : {1.1, 2.0, 3.5}) {
      Image<float> depth(w, h);
      for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u) depth(u, v) = static_cast<float>(z + bias(u, v, z));
      c.Apply(&depth);
      for (int v = 16; v < h - 16; ++v)
        for (int u = 16; u < w - 16; ++u) worst = std::max(worst, std::abs(depth(u, v) - z));
    }
    return worst;
  };
  const auto linear = [](int, int, double z) { return 0.01 * z - 0.005; };
  const auto quadratic = [](int, int, double z) { return 0.004 * z * z; };
  const auto field = [](int u, int, double z) { return (0.002 + 0.002 * std::sin(u / 40.0)) * z * z; };  // 24 mm at 3.5 m
  EXPECT_LT(fit(1, 1, 1, 0, linear), 1e-4);
  EXPECT_GT(fit(1, 1, 1, 0, quadratic), 3e-3);  // a line through a parabola misses by millimetres
  EXPECT_LT(fit(1, 1, 2, 0, quadratic), 1e-4);
  EXPECT_GT(fit(1, 1, 2, 0, field), 0.01);
  EXPECT_LT(fit(20, 15, 2, 0, field), 1e-3);
  EXPECT_LT(fit(20, 15, 2, 16, field), 2e-3);
  EXPECT_THROW(DepthCalibration(w, h, options(1, 1, 3, 0)), InputError);
  EXPECT_THROW(DepthCalibration(w, h, options(1, 1, 2, -1)), InputError);
}

// Sparse samples (a checkerboard's corners) leave blocks short: with borrow_rings a short block
// takes its neighbours' samples and follows the bias; without, it gets no correction. Beyond
// the depths a block was fitted on, its correction holds the value at the end of its span.
TEST(DepthCalibration, ShortBlocksBorrowAndFitsDoNotExtrapolate) {
  const int w = 200, h = 150;  // 20 x 15 blocks of 10 px
  const auto bias = [](double z) { return 0.004 * z * z; };
  const auto fit = [&](int rings) {
    CalibOptions o;
    o.overlap_px = 0, o.min_samples = 20, o.borrow_rings = rings;
    DepthCalibration c(w, h, o);
    // Samples on every fourth pixel row and column, and none at all in block (10, 7).
    for (double z : {1.0, 2.0, 3.0, 4.0})
      for (int v = 0; v < h; v += 4)
        for (int u = 0; u < w; u += 4)
          if (u / 10 != 10 || v / 10 != 7) c.AddSample(u, v, z + bias(z), z);
    c.Fit();
    return c;
  };
  const auto corrected = [](const DepthCalibration& c, int u, int v, double z) {
    Image<float> depth(w, h, static_cast<float>(z + 0.004 * z * z));
    c.Apply(&depth);
    return static_cast<double>(depth(u, v));
  };
  const DepthCalibration alone = fit(0), borrowing = fit(1);
  // Its own block has no data and no correction (the pixel interpolates a little of the next).
  EXPECT_GT(corrected(alone, 105, 75, 2.5) - 2.5, 0.8 * bias(2.5));
  EXPECT_NEAR(corrected(borrowing, 105, 75, 2.5), 2.5, 1e-3);           // borrowed from the ring around it
  EXPECT_NEAR(corrected(borrowing, 50, 50, 2.5), 2.5, 1e-3);
  // Fitted on 1-4 m (measured 1.004-4.064 m): at 6 m the correction is the one at 4.064 m.
  const double far = 6 + bias(6);
  EXPECT_NEAR(corrected(borrowing, 50, 50, 6), far - bias(4.0), 2e-3);
  DepthCalibration c(w, h, CalibOptions{});
  EXPECT_THROW(c.AddSample(-1, 0, 1, 1), InputError);
  EXPECT_THROW(c.AddSample(0, 0, 0, 1), InputError);
}

// ------------------------------------------------------------------------------- register

// Point-to-plane ICP on a template whose normals are all zero (the voxel normals of a thin
// shell cancel so): PCL's linearised step inverts a zero 6 x 6 system, and its NaN pose put
// NaN points into the k-d tree, whose assertion aborted kinsim (room_ball's lamp). The step
// now falls back to point-to-point, and the registration ends on a finite pose.
TEST(PointToPlaneRegistration, ASingularStepFallsBackInsteadOfAborting) {
  Template crate = CrateTemplate();
  for (auto& n : crate.normals) n.setZero();
  auto a = GlobalRegistry().MakeAs<Registrar>("register.fpfh_sacia_icp_plane");
  a->SetTemplates(TemplateDatabase{{crate}});
  // The crate 2 m in front of the camera, turned 20 degrees: its three camera-facing sides.
  const Eigen::Isometry3f camera_from_object =
      Eigen::Translation3f(0.1f, 0.2f, 2.0f) * Eigen::AngleAxisf(0.35f, Eigen::Vector3f::UnitY());
  const Template full = CrateTemplate();
  std::vector<Eigen::Vector3f> cluster;
  for (size_t i = 0; i < full.points.size(); ++i) {
    const Eigen::Vector3f p = camera_from_object * full.points[i];
    if ((camera_from_object.linear() * full.normals[i]).dot(p) < 0) cluster.push_back(p);
  }
  const RegistrationResult r = a->Register(cluster, Eigen::Vector3f::UnitY());
  ASSERT_TRUE(r.camera_from_object.matrix().allFinite());
}

// The draws of SAC-IA and prerejective RANSAC: what the C library's srand(seed), rand() give,
// from an object each registration owns.
TEST(CRand, DrawsWhatTheCLibraryDraws) {
  for (const unsigned seed : {0u, 1u, 7u, 12345u, 2147483653u, 4294967295u}) {
    std::srand(seed);
    CRand own(seed);
    for (int i = 0; i < 2000; ++i) ASSERT_EQ(own(), std::rand()) << "seed " << seed << ", draw " << i;
  }
}

// Registrations on two threads at once give what each gives alone: the sample-consensus
// draws are each registration's own (they were once the C library's one global sequence).
TEST(FeatureRegistration, ConcurrentRegistrationsEachGiveTheirOwnResult) {
  const Template crate = CrateTemplate();
  for (const char* name : {"register.fpfh_sacia_icp", "register.fpfh_prerejective_icp"}) {
    std::vector<std::vector<Eigen::Vector3f>> clusters;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Isometry3f camera_from_object =
          Eigen::Translation3f(0.1f * k, 0.2f, 2.0f) * Eigen::AngleAxisf(0.2f + 0.3f * k, Eigen::Vector3f::UnitY());
      clusters.emplace_back();
      for (size_t i = 0; i < crate.points.size(); ++i) {
        const Eigen::Vector3f p = camera_from_object * crate.points[i];
        if ((camera_from_object.linear() * crate.normals[i]).dot(p) < 0) clusters.back().push_back(p);
      }
    }
    const auto run = [&](size_t k) {
      auto a = GlobalRegistry().MakeAs<Registrar>(name);
      a->SetTemplates(TemplateDatabase{{crate}});
      return a->Register(clusters[k], Eigen::Vector3f::UnitY()).camera_from_object.matrix();
    };
    std::vector<Eigen::Matrix4d> alone, together(clusters.size());
    for (size_t k = 0; k < clusters.size(); ++k) alone.push_back(run(k));
    std::vector<std::thread> threads;
    for (size_t k = 0; k < clusters.size(); ++k) threads.emplace_back([&, k] { together[k] = run(k); });
    for (auto& t : threads) t.join();
    for (size_t k = 0; k < clusters.size(); ++k) EXPECT_EQ(alone[k], together[k]) << name << ", cluster " << k;
  }
}

// ------------------------------------------------------------------------------------ objects

// A pole 4 cm thick hanging 3.5 m away in front of a wall, where the depth step (35 mm)
// exceeds the 3 cm radius: with depth gaps counted in depth steps one object holds over 90 %
// of its pixels (3 seeds); with plain Euclidean distances its points fall apart into pieces.
TEST(EuclideanObjects, AFarThinPoleStaysWhole) {
  const sim::Scenario scenario = testing::Parse(
      "name: t\nseed: 1\nframes: 1\nsensors:\n  - name: k0\n    noise: statistical\n"
      "    pose: {position: [0, 0, 1.0], look_at: [0, 3.6, 0.7]}\nobjects:\n"
      "  - {name: wall, class: background, shape: {box: {size: [8, 0.1, 3]}}, pose: {position: [0, 3.95, 1.5]}}\n"
      "  - {name: pole, class: stationary, shape: {box: {size: [0.04, 0.04, 1.3]}}, pose: {position: [0.3, 3.5, 0.9]}}\n");
  sim::Simulator simulator(scenario);
  const auto& k = scenario.sensors[0].params;
  auto stepped = GlobalRegistry().MakeAs<ObjectSegmenter>("objects.euclidean");
  auto plain = GlobalRegistry().MakeAs<ObjectSegmenter>("objects.euclidean", {{"depth_steps", 0.0}});
  for (uint64_t seed : {1, 2, 3}) {
    std::vector<sim::SensorFrame> frames;
    sim::FrameTruth truth;
    simulator.Render(0, seed, &truth, &frames);
    RgbdFrame f;
    f.depth_m = frames[0].noisy.depth_m;
    f.depth_camera = {k.depth.width, k.depth.height, k.depth.fx, k.depth.fy, k.depth.cx, k.depth.cy};
    std::vector<int> pole;  // its pixels with a depth
    for (int i = 0; i < f.depth_m.width() * f.depth_m.height(); ++i)
      if (frames[0].ideal.label.data()[i] == 2 && f.depth_m.data()[i] > 0) pole.push_back(i);
    ASSERT_GT(pole.size(), 300u);
    // The largest share of the pole's pixels in one object.
    const auto whole = [&](ObjectSegmenter& a) {
      double best = 0;
      for (const auto& o : a.Segment(f).objects) {
        std::vector<int> both;
        std::set_intersection(pole.begin(), pole.end(), o.pixels.begin(), o.pixels.end(), std::back_inserter(both));
        best = std::max(best, double(both.size()) / double(pole.size()));
      }
      return best;
    };
    EXPECT_GT(whole(*stepped), 0.9) << "seed " << seed;
    EXPECT_LT(whole(*plain), 0.7) << "seed " << seed;
  }
}

// ------------------------------------------------------------------------------------ Kalman3

// A ball dropped from 1.5 m at 30 FPS bouncing on the floor (restitution 0.7), measured with
// 2 mm of white noise per axis, in a camera frame whose y axis is tilted 20 deg off gravity:
// over 20 seeds, the filter at least halves the jitter through the bounces and does not add
// to the RMSE.
TEST(Kalman3, HalvesTheJitterOfABouncingBall) {
  const Eigen::Vector3d down = Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitY();
  std::vector<Eigen::Vector3d> truth;
  Eigen::Vector3d p(0, -1.5, 2.5), v(0.3, 0, 0);
  double height = 1.5, speed = 0;  // along gravity: above the floor, downwards
  const double dt = 1.0 / 30;
  for (int i = 0; i < 90; ++i) {
    truth.push_back(p + (1.5 - height) * down);
    for (int k = 0; k < 100; ++k) {  // 0.33 ms steps
      speed += 9.81 * dt / 100;
      height -= speed * dt / 100;
      if (height < 0) height = -height, speed = -0.7 * speed;
    }
    p += v * dt;
  }
  double raw_jitter = 0, jitter = 0, worst = 0, raw_rmse = 0, rmse = 0;
  for (int seed = 0; seed < 20; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0, 0.002);
    Kalman3 filter;
    std::vector<Eigen::Vector3d> measured, smoothed;
    for (size_t i = 0; i < truth.size(); ++i) {
      measured.push_back(truth[i] + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
      smoothed.push_back(filter.Step(i * dt, true, measured.back(), {0.003, 0.003, 6, 2}));
    }
    const std::vector<bool> valid(truth.size(), true);
    const double rj = metrics::Jitter(measured, truth, valid), j = metrics::Jitter(smoothed, truth, valid);
    raw_jitter += rj, jitter += j;
    raw_rmse += metrics::TrajectoryRmse(measured, truth, valid), rmse += metrics::TrajectoryRmse(smoothed, truth, valid);
    worst = std::max(worst, j / rj);
  }
  EXPECT_LE(jitter, 0.5 * raw_jitter);
  EXPECT_LE(worst, 0.65);
  EXPECT_LE(rmse, raw_rmse);
}

// Without gravity-like acceleration (a walk that turns), the gate restarts the motion: the
// estimate follows the turn within a few frames instead of overshooting.
TEST(Kalman3, RestartsOnATurn) {
  Kalman3 filter;
  const double dt = 1.0 / 30;
  double worst_after = 0;
  for (int i = 0; i < 60; ++i) {
    const double t = i * dt;
    const Eigen::Vector3d truth = i < 30 ? Eigen::Vector3d(t, 0, 2) : Eigen::Vector3d(1, t - 1, 2);
    const Eigen::Vector3d e = filter.Step(t, true, truth, {0.003, 0.003, 6, 2});
    if (i >= 35) worst_after = std::max(worst_after, (e - truth).norm());
  }
  EXPECT_LT(worst_after, 0.005);
}

TEST(Registry, GlobMatchesNames) {
  EXPECT_TRUE(GlobMatch("planes.*", "planes.ransac"));
  EXPECT_TRUE(GlobMatch("*ransac", "planes.ransac"));
  EXPECT_TRUE(GlobMatch("track.mean?hift*", "track.meanshift.kalman"));
  EXPECT_FALSE(GlobMatch("planes.*", "objects.euclidean"));
  EXPECT_FALSE(GlobMatch("planes", "planes.ransac"));
  EXPECT_GE(GlobalRegistry().Match("planes.*").size(), 2u);
}

TEST(Registry, MakeAsChecksTheTask) {
  EXPECT_THROW(GlobalRegistry().MakeAs<Tracker>("planes.ransac"), InputError);
  EXPECT_THROW(GlobalRegistry().Make("planes.no_such"), InputError);
  EXPECT_THROW(GlobalRegistry().Make("planes.ransac", {{"max_iterations", 2.5}}), InputError);
  EXPECT_THROW(GlobalRegistry().Make("planes.ransac", {{"distance_threshold_m", 0.0}}), InputError);
}

}  // namespace
}  // namespace kinsim::algorithms
