#include "apps/evaluate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <random>

#include <tbb/task_arena.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "algorithms/buckets.h"
#include "algorithms/calib.h"
#include "algorithms/colorseg.h"
#include "algorithms/dynamic.h"
#include "algorithms/objects.h"
#include "algorithms/pipeline.h"
#include "algorithms/planes.h"
#include "algorithms/pose.h"
#include "algorithms/register.h"
#include "algorithms/track.h"
#include "apps/templates.h"
#include "core/atomic_file.h"
#include "core/rng.h"
#include "metrics/metrics.h"

namespace kinsim::harness {

algorithms::RgbdFrame InputFrameOf(const sim::SensorSpec& sensor) {
  const auto pinhole = [](const sim::Intrinsics& k) {
    return algorithms::PinholeCamera{k.width, k.height, k.fx, k.fy, k.cx, k.cy};
  };
  algorithms::RgbdFrame input;
  input.depth_camera = pinhole(sensor.params.depth);
  input.rgb_camera = pinhole(sensor.params.rgb);
  input.rgb_from_depth = sensor.params.WorldFromRgb(sensor.world_from_depth).inverse() * sensor.world_from_depth;
  // The accelerometer, exactly (a Kinect's reads to about a degree).
  input.down = (sensor.world_from_depth.linear().transpose() * -Eigen::Vector3d::UnitZ()).cast<float>();
  return input;
}

algorithms::DepthCalibration CalibrateDepth(const sim::SensorSpec& sensor) {
  const sim::Intrinsics& k = sensor.params.depth;
  algorithms::DepthCalibration calibration(k.width, k.height);
  // Seed 001's captures: the device before a flat wall at 0.8-4.0 m, two frames at each.
  for (int step = 0; step <= 8; ++step) {
    const double z = 0.8 + 0.4 * step;
    sim::Scenario s = sim::ParseScenario(
        "name: calibration\nsensors:\n  - {name: k, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}\nobjects:\n"
        "  - {name: wall, class: background, shape: {box: {size: [40, 0.1, 30]}}, pose: {position: [0, " +
            std::to_string(z + 0.05) + ", 1]}, material: {ir_reflectance: 0.9}}\n",
        "calibration.yaml");
    s.sensors[0].params = sensor.params;  // the same device: intrinsics, noise, bias field
    s.sensors[0].noise = sensor.noise;
    sim::Simulator simulator(s, sim::SimOptions{/*render_rgb=*/false});
    sim::FrameTruth truth;
    std::vector<sim::SensorFrame> frames;
    for (int frame = 0; frame < 2; ++frame) {
      simulator.Render(frame, SubSeed(sensor.params.device_seed, "depth_calibration", static_cast<uint64_t>(step)), &truth,
                       &frames);
      calibration.Add(frames[0].noisy.depth_m, frames[0].ideal.depth_m);
    }
  }
  calibration.Fit();
  return calibration;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kMinPlaneRegionPx = 1000;   // smaller visible faces are no GT plane
constexpr int kMinObjectPx = 200;         // smaller visible objects are no GT object
constexpr int kMinBoxPx = 100;            // a moving object needs this many RGB pixels to be a GT box
constexpr int kMinTrackStartPx = 200;     // ... and this many to start a tracker on
constexpr int kMinCentroidPx = 30;        // depth pixels for a GT 3D position
constexpr double kMotDistanceM = 0.2;     // CLEAR MOT / HOTA match distance

bool IsPlanar(const sim::ObjectSpec& o) {
  return o.object_class == sim::ObjectClass::kBackground &&
         (o.shape.kind == sim::ShapeSpec::Kind::kBox || o.shape.kind == sim::ShapeSpec::Kind::kPlane);
}
bool IsMoving(const sim::ObjectSpec& o) {
  return o.object_class == sim::ObjectClass::kDynamic || o.object_class == sim::ObjectClass::kHuman;
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  int n = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x, ++n;
  return n ? s / n : kNaN;
}

double Median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return kNaN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

metrics::Box ToBox(const algorithms::PixelBox& b) { return {double(b.x), double(b.y), double(b.width), double(b.height)}; }

template <class F>
double TimeMs(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

const cv::Scalar kPalette[] = {{230, 159, 0}, {86, 180, 233}, {0, 158, 115}, {240, 228, 66},
                               {0, 114, 178}, {213, 94, 0},   {204, 121, 167}, {120, 120, 255}};

void PaintPixels(const std::vector<int>& pixels, const cv::Scalar& colour, cv::Mat* canvas) {
  for (int idx : pixels) {
    auto& p = canvas->at<cv::Vec3b>(idx / canvas->cols, idx % canvas->cols);
    for (int c = 0; c < 3; ++c) p[c] = static_cast<uint8_t>(0.35 * p[c] + 0.65 * colour[c]);
  }
}

}  // namespace

TruthFrame::TruthFrame(const sim::Scenario& scenario, const sim::FrameTruth& truth, const sim::SensorFrame& frame,
                       const algorithms::RgbdFrame& input, uint64_t seed)
    : scenario_(scenario), truth_(truth), frame_(frame), input_(input), seed_(seed) {}

namespace {

/// Runs `make` once per `once`, whichever evaluator asks first; the others wait for it. The
/// work is isolated: a thread waiting inside it for its own parallel loops does not pick up
/// another evaluator, which could ask for the same truth and wait on itself.
template <class Make>
void Once(std::once_flag& once, const Make& make) {
  std::call_once(once, [&] { tbb::this_task_arena::isolate(make); });
}

}  // namespace

const PlaneTruth& TruthFrame::planes() {
  Once(planes_once_, [&] { planes_ = MakePlanes(); });
  return *planes_;
}

const ObjectTruth& TruthFrame::objects() {
  Once(objects_once_, [&] { objects_ = MakeObjects(); });
  return *objects_;
}

const std::vector<MovingTruth>& TruthFrame::moving() {
  Once(moving_once_, [&] { moving_ = MakeMoving(); });
  return *moving_;
}

const std::vector<PoseView>& TruthFrame::RandomViews(int object_index) {
  RandomViewsSlot* slot;
  {
    const std::lock_guard<std::mutex> lock(random_views_mutex_);
    slot = &random_views_[object_index];  // std::map: the address stays
  }
  Once(slot->once, [&] { slot->views = RandomPoseViews(scenario_, object_index, scenario_.random_poses, seed_); });
  return slot->views;
}

PlaneTruth TruthFrame::MakePlanes() const {
  PlaneTruth t;
  const auto& ideal = frame_.ideal;
  const int w = ideal.depth_m.width(), h = ideal.depth_m.height();
  t.region.assign(static_cast<size_t>(w) * h, 0);
  const Eigen::Isometry3d& world_from_camera = scenario_.sensors[0].world_from_depth;
  const Eigen::Isometry3d camera_from_world = world_from_camera.inverse();
  // Rotation taking camera-frame normals into each planar object's frame.
  std::vector<Eigen::Matrix3f> object_from_camera(scenario_.objects.size());
  for (size_t i = 0; i < scenario_.objects.size(); ++i)
    object_from_camera[i] =
        (truth_.world_from_object[i].linear().transpose() * world_from_camera.linear()).cast<float>();
  std::vector<int> counts(8 * (scenario_.objects.size() + 1), 0);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const int label = ideal.label(u, v);
      if (label == 0 || !(ideal.depth_m(u, v) > 0) || !(input_.depth_m(u, v) > 0)) continue;
      const sim::ObjectSpec& o = scenario_.objects[label - 1];
      if (!IsPlanar(o)) continue;
      const Eigen::Vector3f n = object_from_camera[label - 1] * ideal.normal_camera(u, v);
      int axis = 0;
      n.cwiseAbs().maxCoeff(&axis);
      const int face = 2 * axis + (n[axis] > 0);
      const int region = 8 * label + face;
      t.region[static_cast<size_t>(v) * w + u] = region;
      ++counts[region];
    }
  for (size_t r = 0; r < counts.size(); ++r) {
    if (counts[r] == 0) continue;
    if (counts[r] < kMinPlaneRegionPx) continue;
    const int label = static_cast<int>(r / 8), face = static_cast<int>(r % 8);
    const sim::ObjectSpec& o = scenario_.objects[label - 1];
    const int axis = face / 2;
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    a[axis] = (face % 2) ? 1.0 : -1.0;
    const double half = o.shape.kind == sim::ShapeSpec::Kind::kBox ? o.shape.size[axis] / 2 : 0.0;
    const Eigen::Isometry3d& world_from_object = truth_.world_from_object[label - 1];
    const Eigen::Vector3d n_c = camera_from_world.linear() * (world_from_object.linear() * a);
    const Eigen::Vector3d p_c = camera_from_world * (world_from_object * (a * half));
    Eigen::Vector4d plane(n_c.x(), n_c.y(), n_c.z(), -n_c.dot(p_c));
    if (plane[3] < 0) plane = -plane;
    t.planes.push_back({static_cast<int>(r), plane});
  }
  // Faces too small to count are no region.
  for (int& r : t.region)
    if (r && counts[r] < kMinPlaneRegionPx) r = 0;
  return t;
}

ObjectTruth TruthFrame::MakeObjects() const {
  ObjectTruth t;
  const auto& ideal = frame_.ideal;
  const int w = ideal.depth_m.width(), h = ideal.depth_m.height();
  std::vector<int> counts(scenario_.objects.size() + 1, 0);
  for (size_t i = 0; i < ideal.label.size(); ++i) {
    const int label = ideal.label.data()[i];
    if (label && ideal.depth_m.data()[i] > 0 && input_.depth_m.data()[i] > 0 &&
        scenario_.objects[label - 1].object_class != sim::ObjectClass::kBackground)
      ++counts[label];
  }
  std::vector<int> id_of_label(counts.size(), 0);
  for (size_t l = 1; l < counts.size(); ++l)
    if (counts[l] >= kMinObjectPx) {
      id_of_label[l] = ++t.count;
      t.object_index.push_back(static_cast<int>(l) - 1);
    }
  t.id.assign(static_cast<size_t>(w) * h, 0);
  std::vector<Eigen::Vector3d> sums(t.count, Eigen::Vector3d::Zero());
  std::vector<int> n(t.count, 0);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const int label = ideal.label(u, v);
      const int id = label ? id_of_label[label] : 0;
      if (!id || !(ideal.depth_m(u, v) > 0) || !(input_.depth_m(u, v) > 0)) continue;
      t.id[static_cast<size_t>(v) * w + u] = id;
      sums[id - 1] += input_.depth_camera.Unproject(u, v, ideal.depth_m(u, v)).cast<double>();
      ++n[id - 1];
    }
  for (int k = 0; k < t.count; ++k) t.centroid_m.push_back(sums[k] / std::max(1, n[k]));
  return t;
}

std::vector<Eigen::Vector3f> TruthFrame::MeasuredPoints(int object_index) const {
  std::vector<Eigen::Vector3f> points;
  const auto& label = frame_.ideal.label;
  for (int v = 0; v < label.height(); ++v)
    for (int u = 0; u < label.width(); ++u)
      if (label(u, v) == object_index + 1 && input_.depth_m(u, v) > 0)
        points.push_back(input_.depth_camera.Unproject(u, v, input_.depth_m(u, v)));
  return points;
}

std::vector<MovingTruth> TruthFrame::MakeMoving() const {
  std::vector<MovingTruth> out;
  std::vector<int> slot(scenario_.objects.size() + 1, -1);
  for (size_t i = 0; i < scenario_.objects.size(); ++i)
    if (IsMoving(scenario_.objects[i])) {
      slot[i + 1] = static_cast<int>(out.size());
      out.emplace_back();
      out.back().object_index = static_cast<int>(i);
    }
  // RGB boxes.
  const auto& rgb_label = frame_.rgb.label;
  std::vector<int> x0(out.size(), 1 << 30), y0(out.size(), 1 << 30), x1(out.size(), -1), y1(out.size(), -1);
  for (int v = 0; v < rgb_label.height(); ++v)
    for (int u = 0; u < rgb_label.width(); ++u) {
      const int s = slot[rgb_label(u, v)];
      if (s < 0) continue;
      ++out[s].rgb_pixels;
      x0[s] = std::min(x0[s], u), y0[s] = std::min(y0[s], v), x1[s] = std::max(x1[s], u), y1[s] = std::max(y1[s], v);
    }
  for (size_t s = 0; s < out.size(); ++s)
    if (out[s].rgb_pixels > 0) out[s].box = {x0[s], y0[s], x1[s] - x0[s] + 1, y1[s] - y0[s] + 1};
  // Depth-camera visible-surface centroids.
  const auto& ideal = frame_.ideal;
  for (int v = 0; v < ideal.label.height(); ++v)
    for (int u = 0; u < ideal.label.width(); ++u) {
      const int s = slot[ideal.label(u, v)];
      if (s < 0 || !(ideal.depth_m(u, v) > 0)) continue;
      ++out[s].depth_pixels;
      out[s].centroid_m += input_.depth_camera.Unproject(u, v, ideal.depth_m(u, v)).cast<double>();
    }
  for (auto& m : out)
    if (m.depth_pixels > 0) m.centroid_m /= m.depth_pixels;
  return out;
}

namespace {

// ------------------------------------------------------------------------------------ planes

class PlanesEvaluator final : public TaskEvaluator {
 public:
  explicit PlanesEvaluator(std::unique_ptr<algorithms::PlaneSegmenter> algorithm) : algorithm_(std::move(algorithm)) {}

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    frame_ms_.push_back(TimeMs([&] { last_ = algorithm_->Segment(input); }));
    const PlaneTruth& gt = truth.planes();
    found_.assign(gt.region.size(), 0);
    for (size_t k = 0; k < last_.planes.size(); ++k)
      for (int idx : last_.planes[k].pixels) found_[idx] = static_cast<int>(k) + 1;
    const metrics::HooverResult h = metrics::Hoover(gt.region, found_, 0.8);
    correct_.push_back(h.correct), over_.push_back(h.over), under_.push_back(h.under);
    missed_.push_back(h.missed), noise_.push_back(h.noise);
    std::vector<double> angles;
    for (const auto& [m, n] : h.correct_pairs) {
      const auto it = std::find_if(gt.planes.begin(), gt.planes.end(), [m = m](const auto& p) { return p.first == m; });
      KINSIM_DEMAND(it != gt.planes.end());
      const Eigen::Vector4d& found = last_.planes[n - 1].coefficients;
      angles.push_back(metrics::NormalAngleDeg(it->second.head<3>(), found.head<3>()));
      angle_all_.push_back(angles.back());
      offset_all_.push_back(metrics::PlaneOffsetError(it->second, found));
    }
    angle_per_frame_.push_back(Mean(angles));
  }

  void Draw(cv::Mat* canvas) const override {
    for (size_t k = 0; k < last_.planes.size(); ++k) PaintPixels(last_.planes[k].pixels, kPalette[k % 8], canvas);
  }
  bool DrawsOnDepth() const override { return true; }

  void Finish(reports::Result* r) const override {
    r->metrics["hoover_correct"] = Mean(correct_);
    r->metrics["hoover_over"] = Mean(over_);
    r->metrics["hoover_under"] = Mean(under_);
    r->metrics["hoover_missed"] = Mean(missed_);
    r->metrics["hoover_noise"] = Mean(noise_);
    r->metrics["normal_error_deg"] = Mean(angle_all_);
    r->metrics["offset_error_m"] = Mean(offset_all_);
    r->per_frame["hoover_correct"] = correct_;
    r->per_frame["normal_error_deg"] = angle_per_frame_;
  }

 private:
  std::unique_ptr<algorithms::PlaneSegmenter> algorithm_;
  algorithms::PlanesResult last_;
  std::vector<int> found_;
  std::vector<double> correct_, over_, under_, missed_, noise_, angle_all_, offset_all_, angle_per_frame_;
};

// ------------------------------------------------------------------------------------ objects

class ObjectsEvaluator final : public TaskEvaluator {
 public:
  explicit ObjectsEvaluator(std::unique_ptr<algorithms::ObjectSegmenter> algorithm) : algorithm_(std::move(algorithm)) {}

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    frame_ms_.push_back(TimeMs([&] { last_ = algorithm_->Segment(input); }));
    const ObjectTruth& gt = truth.objects();
    found_.assign(gt.id.size(), 0);
    for (size_t k = 0; k < last_.objects.size(); ++k)
      for (int idx : last_.objects[k].pixels) found_[idx] = static_cast<int>(k) + 1;
    const metrics::SegmentationResult s =
        metrics::ScoreSegmentation(gt.id, gt.count, found_, static_cast<int>(last_.objects.size()));
    iou_.push_back(s.mean_iou), pq_.push_back(s.pq), f_os_.push_back(s.f_os), f_us_.push_back(s.f_us);
    for (int k = 0; k < gt.count; ++k) iou_of_[truth.scenario().objects[gt.object_index[k]].name].push_back(s.iou_per_gt[k]);
    precision_.push_back(s.tp + s.fp > 0 ? double(s.tp) / (s.tp + s.fp) : 1.0);
    recall_.push_back(s.tp + s.fn > 0 ? double(s.tp) / (s.tp + s.fn) : 1.0);
    for (int k = 0; k < gt.count; ++k)
      if (s.iou_per_gt[k] > 0.5)
        centroid_.push_back((last_.objects[s.best_of_gt[k] - 1].centroid_m - gt.centroid_m[k]).norm());
  }

  void Draw(cv::Mat* canvas) const override {
    for (size_t k = 0; k < last_.objects.size(); ++k) PaintPixels(last_.objects[k].pixels, kPalette[k % 8], canvas);
  }
  bool DrawsOnDepth() const override { return true; }

  void Finish(reports::Result* r) const override {
    r->metrics["iou"] = Mean(iou_);
    r->metrics["pq"] = Mean(pq_);
    r->metrics["f_os"] = Mean(f_os_);
    r->metrics["f_us"] = Mean(f_us_);
    r->metrics["precision"] = Mean(precision_);
    r->metrics["recall"] = Mean(recall_);
    r->metrics["centroid_error_m"] = Mean(centroid_);
    r->per_frame["iou"] = iou_;
    for (const auto& [name, iou] : iou_of_) r->per_object[name]["iou"] = Mean(iou);
  }

 private:
  std::unique_ptr<algorithms::ObjectSegmenter> algorithm_;
  algorithms::ObjectsResult last_;
  std::vector<int> found_;
  std::vector<double> iou_, pq_, f_os_, f_us_, precision_, recall_, centroid_;
  std::map<std::string, std::vector<double>> iou_of_;  // per scenario object, over the frames it is seen
};

// ------------------------------------------------------------------------------------ dynamic

class DynamicEvaluator final : public TaskEvaluator {
 public:
  explicit DynamicEvaluator(std::unique_ptr<algorithms::DynamicDetector> algorithm)
      : algorithm_(std::move(algorithm)) {}

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    frame_ms_.push_back(TimeMs([&] { last_ = algorithm_->Detect(input); }));
    if (frames_++ == 0) return;  // a detector of change needs a previous frame
    std::vector<metrics::Box> gt, found;
    for (const auto& m : truth.moving())
      if (m.rgb_pixels >= kMinBoxPx) gt.push_back(ToBox(m.box));
    for (const auto& b : last_.boxes) found.push_back(ToBox(b));
    const metrics::DetectionResult d = metrics::MatchDetections(gt, found, 0.5);
    tp_ += d.tp, fp_ += d.fp, fn_ += d.fn;
    if (d.tp > 0) iou_sum_ += d.mean_iou * d.tp;
    // Best IoU of each GT box, matched or not, for the per-frame series.
    double best = gt.empty() ? kNaN : 0.0;
    for (const auto& g : gt)
      for (const auto& f : found) best = std::max(best, metrics::BoxIou(g, f));
    iou_per_frame_.push_back(best);
  }

  void Draw(cv::Mat* canvas) const override {
    for (const auto& b : last_.boxes) cv::rectangle(*canvas, cv::Rect(b.x, b.y, b.width, b.height), {0, 255, 0}, 2);
  }
  bool DrawsOnDepth() const override { return false; }

  void Finish(reports::Result* r) const override {
    r->metrics["iou"] = tp_ > 0 ? iou_sum_ / tp_ : kNaN;
    r->metrics["precision"] = tp_ + fp_ > 0 ? double(tp_) / (tp_ + fp_) : 1.0;
    r->metrics["recall"] = tp_ + fn_ > 0 ? double(tp_) / (tp_ + fn_) : 1.0;
    r->per_frame["iou"] = iou_per_frame_;
  }

 private:
  std::unique_ptr<algorithms::DynamicDetector> algorithm_;
  algorithms::DynamicResult last_;
  int frames_ = 0, tp_ = 0, fp_ = 0, fn_ = 0;
  double iou_sum_ = 0;
  std::vector<double> iou_per_frame_;
};

// ------------------------------------------------------------------------------------ track

class TrackEvaluator final : public TaskEvaluator {
 public:
  TrackEvaluator(const algorithms::Registry& registry, std::string name, const sim::Scenario& scenario)
      : registry_(registry), name_(std::move(name)) {
    for (size_t i = 0; i < scenario.objects.size(); ++i)
      if (IsMoving(scenario.objects[i])) {
        targets_.emplace_back();
        targets_.back().object = static_cast<int>(i);
      }
  }

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    const std::vector<MovingTruth>& moving = truth.moving();
    metrics::MotFrame mot;
    double ms = 0;
    for (size_t s = 0; s < targets_.size(); ++s) {
      Target& t = targets_[s];
      const MovingTruth& gt = moving[s];
      algorithms::TrackState state;
      if (!t.tracker && gt.rgb_pixels >= kMinTrackStartPx) {
        t.tracker = registry_.MakeAs<algorithms::Tracker>(name_);
        ms += TimeMs([&] { state = t.tracker->Start(input, gt.box); });
      } else if (t.tracker) {
        ms += TimeMs([&] { state = t.tracker->Update(input); });
      }
      t.last = state;
      const bool gt_visible = gt.depth_pixels >= kMinCentroidPx;
      const bool estimated = t.tracker && state.valid && state.has_position;
      if (gt_visible) mot.gt_ids.push_back(t.object), mot.gt.push_back(gt.centroid_m);
      if (estimated) mot.est_ids.push_back(t.object), mot.est.push_back(state.position_m);
      if (!t.tracker) continue;
      t.est.push_back(state.position_m);
      t.gt.push_back(gt.centroid_m);
      t.valid.push_back(gt_visible && estimated);
      if (gt_visible && !estimated) ++lost_;
      double error = kNaN;
      if (gt_visible && estimated) {
        error = (state.position_m - gt.centroid_m).norm();
        if (gt.rgb_pixels > 0 && !state.box.empty()) {
          const double dx = (state.box.x + state.box.width / 2.0) - (gt.box.x + gt.box.width / 2.0);
          const double dy = (state.box.y + state.box.height / 2.0) - (gt.box.y + gt.box.height / 2.0);
          center_px_.push_back(std::hypot(dx, dy));
        }
      }
      if (s == 0) error_per_frame_.push_back(error);
    }
    if (!targets_.empty() && !targets_[0].tracker) error_per_frame_.push_back(kNaN);
    frame_ms_.push_back(ms);
    mot_.push_back(std::move(mot));
  }

  void Draw(cv::Mat* canvas) const override {
    for (const auto& t : targets_)
      if (t.tracker && t.last.valid)
        cv::rectangle(*canvas, cv::Rect(t.last.box.x, t.last.box.y, t.last.box.width, t.last.box.height),
                      {255, 0, 255}, 2);
  }
  bool DrawsOnDepth() const override { return false; }

  void Finish(reports::Result* r) const override {
    std::vector<Eigen::Vector3d> est, gt;
    std::vector<bool> valid;
    std::vector<double> jitters;
    for (const auto& t : targets_) {
      est.insert(est.end(), t.est.begin(), t.est.end());
      gt.insert(gt.end(), t.gt.begin(), t.gt.end());
      valid.insert(valid.end(), t.valid.begin(), t.valid.end());
      jitters.push_back(metrics::Jitter(t.est, t.gt, t.valid));
    }
    r->metrics["rmse_m"] = metrics::TrajectoryRmse(est, gt, valid);
    r->metrics["jitter_m"] = Mean(jitters);
    r->metrics["center_error_px"] = Mean(center_px_);
    r->metrics["lost_frames"] = lost_;
    const metrics::MotResult m = metrics::ScoreMot(mot_, kMotDistanceM);
    r->metrics["mota"] = m.mota;
    r->metrics["motp_m"] = m.motp_m;
    r->metrics["idf1"] = m.idf1;
    r->metrics["hota"] = m.hota;
    r->per_frame["error_m"] = error_per_frame_;
  }

 private:
  struct Target {
    int object = 0;
    std::unique_ptr<algorithms::Tracker> tracker;
    algorithms::TrackState last;
    std::vector<Eigen::Vector3d> est, gt;
    std::vector<bool> valid;
  };
  const algorithms::Registry& registry_;
  std::string name_;
  std::vector<Target> targets_;
  std::vector<metrics::MotFrame> mot_;
  std::vector<double> center_px_, error_per_frame_;
  int lost_ = 0;
};


// ------------------------------------------------------------------------------------ register

}  // namespace

std::vector<PoseView> RandomPoseViews(const sim::Scenario& scenario, int o, int count, uint64_t seed) {
  sim::Scenario alone = scenario;
  alone.name = scenario.name + "_" + scenario.objects[o].name + "_poses";
  alone.objects.clear();
  for (const auto& object : scenario.objects)
    if (object.object_class == sim::ObjectClass::kBackground) alone.objects.push_back(object);
  alone.objects.push_back(scenario.objects[o]);
  const int index = static_cast<int>(alone.objects.size()) - 1;
  sim::ObjectSpec& object = alone.objects.back();
  object.object_class = sim::ObjectClass::kDynamic;  // it moves between the "sessions"
  object.motion = sim::Motion{};
  object.motion.kind = sim::Motion::Kind::kKeyframes;
  alone.fps = 1;
  alone.frames = count;
  alone.sensors.resize(1);
  Rng rng(SubSeed(seed, "random_poses", static_cast<uint64_t>(o)));
  std::uniform_real_distribution<double> yaw(0, 2 * M_PI), shift(-0.4, 0.4);
  const Eigen::Isometry3d& rest = scenario.objects[o].pose;
  for (int i = 0; i < count; ++i) {
    sim::Keyframe k;
    k.t = i;
    k.position = rest.translation() + Eigen::Vector3d(shift(rng), shift(rng), 0);
    k.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                    rest.linear());
    object.motion.keyframes.push_back(k);
  }
  sim::SimOptions options;
  options.render_rgb = false;
  sim::Simulator simulator(alone, options);
  const Eigen::Isometry3d camera_from_world = alone.sensors[0].world_from_depth.inverse();
  std::vector<PoseView> views;
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> frames;
  algorithms::RgbdFrame input = InputFrameOf(alone.sensors[0]);
  const algorithms::DepthCalibration calibration =
      scenario.depth_calibration ? CalibrateDepth(alone.sensors[0]) : algorithms::DepthCalibration();
  for (int i = 0; i < count; ++i) {
    simulator.Render(i, seed, &truth, &frames);
    std::swap(input.depth_m, frames[0].noisy.depth_m);
    calibration.Apply(&input.depth_m);
    PoseView view;
    view.points = TruthFrame(alone, truth, frames[0], input).MeasuredPoints(index);
    view.camera_from_object = camera_from_world * truth.world_from_object[index];
    if (view.points.size() >= 50) views.push_back(std::move(view));
  }
  return views;
}

namespace {

/// The rotations of an object onto itself (object frame) besides the identity: turns about
/// its z axis by 360/k degrees (k = 2, 3, 4, 6) and half turns about x and y that map its
/// surface within 5 mm (mean) of itself. `continuous` when it is symmetric about z at 45 and
/// 90 degrees both (a lamp): then yaw is unobservable altogether.
struct Symmetry {
  std::vector<Eigen::Matrix3d> rotations;
  bool continuous = false;
};

/// Points on every triangle of an object's mesh (object frame), about `spacing_m` apart, its
/// vertices included.
std::vector<Eigen::Vector3f> SurfaceSamples(const sim::ObjectSpec& o, float spacing_m) {
  std::vector<Eigen::Vector3f> samples;
  for (const auto& part : o.mesh->parts)
    for (const auto& t : part.triangles) {
      const Eigen::Vector3f a = part.positions[t[0]], b = part.positions[t[1]], c = part.positions[t[2]];
      const int n = std::clamp(static_cast<int>(std::max((b - a).norm(), (c - a).norm()) / spacing_m), 1, 400);
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n - i; ++j) samples.push_back(a + (b - a) * (float(i) / n) + (c - a) * (float(j) / n));
    }
  return samples;
}

/// The object's symmetries from its whole surface (a template, seen from above, lacks its
/// underside, and a box stood on its end is the same box either way up).
Symmetry SymmetryOf(const sim::ObjectSpec& object) {
  constexpr float kSpacing = 0.004f;
  const std::vector<Eigen::Vector3f> surface = SurfaceSamples(object, kSpacing);
  algorithms::BucketGrid grid;
  grid.Build(surface, 4 * kSpacing);
  const size_t stride = std::max<size_t>(1, surface.size() / 1000);
  const auto maps_onto_itself = [&](const Eigen::Matrix3f& turn) {
    double sum = 0;
    int n = 0;
    for (size_t i = 0; i < surface.size(); i += stride, ++n) {
      const Eigen::Vector3f q = turn * surface[i];
      constexpr float kFar = 0.05f;  // a point this far off is off the surface, whatever the distance
      const int j = grid.Nearest(q, kFar * kFar);
      sum += j >= 0 ? (surface[j] - q).norm() : kFar;
    }
    return n > 0 && sum / n < 0.005;
  };
  const auto turn = [](double deg, const Eigen::Vector3d& axis) {
    return Eigen::AngleAxisd(deg * M_PI / 180, axis).toRotationMatrix();
  };
  Symmetry s;
  s.continuous = maps_onto_itself(turn(45, Eigen::Vector3d::UnitZ()).cast<float>()) &&
                 maps_onto_itself(turn(90, Eigen::Vector3d::UnitZ()).cast<float>());
  for (int k : {2, 3, 4, 6}) {
    if (!maps_onto_itself(turn(360.0 / k, Eigen::Vector3d::UnitZ()).cast<float>())) continue;
    for (int j = 1; j < k; ++j) s.rotations.push_back(turn(360.0 * j / k, Eigen::Vector3d::UnitZ()));
  }
  for (const Eigen::Vector3d axis : {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()})
    if (maps_onto_itself(turn(180, axis).cast<float>())) s.rotations.push_back(turn(180, axis));
  return s;
}

/// Rotation error (deg) up to the template's symmetries: the tilt of z alone for a continuous
/// one, else the least geodesic error over the symmetric rotations.
double SymmetricRotationErrorDeg(const Eigen::Matrix3d& est, const Eigen::Matrix3d& gt, const Symmetry& s) {
  if (s.continuous) return std::acos(std::clamp(est.col(2).dot(gt.col(2)), -1.0, 1.0)) * 180.0 / M_PI;
  double best = metrics::RotationErrorDeg(est, gt);
  for (const auto& r : s.rotations) best = std::min(best, metrics::RotationErrorDeg(est * r, gt));
  return best;
}

/// Registration once at start-up (seed 000): each stationary object that is an instance of a
/// template, as the ground-truth segment of the first frame's measured depth, against the
/// whole database. Scored on its own, independent of the clustering stage.
class RegisterEvaluator final : public TaskEvaluator {
 public:
  RegisterEvaluator(std::unique_ptr<algorithms::Registrar> algorithm, const algorithms::TemplateDatabase& db,
                    const sim::Scenario& scenario)
      : algorithm_(std::move(algorithm)), db_(db), scenario_(scenario) {
    algorithm_->SetTemplates(db_);
  }

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    if (frames_++ > 0) return;
    camera_ = input.depth_camera;
    down_ = input.down;
    const Eigen::Isometry3d camera_from_world = scenario_.sensors[0].world_from_depth.inverse();
    for (size_t o = 0; o < scenario_.objects.size(); ++o) {
      if (scenario_.objects[o].object_class != sim::ObjectClass::kStationary) continue;
      const std::string expected = TemplateOf(scenario_, static_cast<int>(o));
      if (!db_.Find(expected)) continue;
      const std::vector<Eigen::Vector3f> cluster = truth.MeasuredPoints(static_cast<int>(o));
      if (cluster.size() < 50) continue;
      const algorithms::RegistrationResult r =
          Score(cluster, camera_from_world * truth.truth().world_from_object[o], expected, scenario_.objects[o],
                &scene_);
      last_.push_back({o, r});
    }
    // Each template object again at the scenario's random_poses new poses, on its own seed
    // only (the random poses are the spread already; they cost a registration each).
    if (truth.seed() != scenario_.seed || scenario_.random_poses == 0) return;
    for (size_t o = 0; o < scenario_.objects.size(); ++o) {
      const auto& object = scenario_.objects[o];
      if (object.object_class != sim::ObjectClass::kStationary || !object.is_template) continue;
      for (const PoseView& view : truth.RandomViews(static_cast<int>(o)))
        Score(view.points, view.camera_from_object, object.name, object, &random_);
    }
  }

  void Draw(cv::Mat* canvas) const override {
    // The registered template, projected into the depth image.
    const algorithms::PinholeCamera& k = camera_;
    for (const auto& [o, r] : last_) {
      if (!r.success) continue;
      const auto& t = db_.templates[r.template_index];
      const cv::Scalar colour = kPalette[o % 8];
      for (size_t i = 0; i < t.points.size(); i += 3) {
        const Eigen::Vector3d p = r.camera_from_object * t.points[i].cast<double>();
        if (p.z() <= 0.1) continue;
        const int u = static_cast<int>(std::lround(k.fx * p.x() / p.z() + k.cx));
        const int v = static_cast<int>(std::lround(k.fy * p.y() / p.z() + k.cy));
        if (u >= 0 && v >= 0 && u < canvas->cols && v < canvas->rows) canvas->at<cv::Vec3b>(v, u) = {uint8_t(colour[0]), uint8_t(colour[1]), uint8_t(colour[2])};
      }
    }
  }
  bool DrawsOnDepth() const override { return true; }

  void Finish(reports::Result* r) const override {
    r->metrics["rotation_error_deg"] = Mean(scene_.rotation);
    r->metrics["translation_error_m"] = Mean(scene_.translation);
    r->metrics["add_m"] = Mean(scene_.add);
    r->metrics["adds_m"] = Mean(scene_.adds);
    r->metrics["add_recall"] = Mean(scene_.recall);
    r->metrics["success_rate"] = Mean(scene_.success);
    r->metrics["template_accuracy"] = Mean(scene_.template_ok);
    r->metrics["fitness"] = Mean(scene_.fitness);
    r->metrics["inlier_rmse_m"] = Mean(scene_.rmse);
    if (!random_.success.empty()) {
      r->metrics["random_success_rate"] = Mean(random_.success);
      r->metrics["random_template_accuracy"] = Mean(random_.template_ok);
      r->metrics["random_rotation_error_deg"] = Median(random_.rotation);
      r->metrics["random_translation_error_m"] = Median(random_.translation);
    }
  }

 private:
  /// Per registered cluster.
  struct Scores {
    std::vector<double> rotation, translation, add, adds, recall, success, template_ok, fitness, rmse;
  };

  /// Registers `cluster` (timed), scores it against `gt` and the `expected` template (of
  /// `object`'s shape) and appends the scores to `out`.
  algorithms::RegistrationResult Score(const std::vector<Eigen::Vector3f>& cluster, const Eigen::Isometry3d& gt,
                                       const std::string& expected, const sim::ObjectSpec& object, Scores* out) {
    algorithms::RegistrationResult r;
    frame_ms_.push_back(TimeMs([&] { r = algorithm_->Register(cluster, down_); }));
    const algorithms::Template& model = *db_.Find(expected);
    const bool right_template = r.success && db_.templates[r.template_index].name == expected;
    auto sym = symmetry_.find(expected);
    if (sym == symmetry_.end()) sym = symmetry_.emplace(expected, SymmetryOf(object)).first;
    const double rot = SymmetricRotationErrorDeg(r.camera_from_object.linear(), gt.linear(), sym->second);
    const double trans = metrics::TranslationError(r.camera_from_object.translation(), gt.translation());
    std::vector<Eigen::Vector3d> points;
    const size_t stride = std::max<size_t>(1, model.points.size() / 500);
    for (size_t i = 0; i < model.points.size(); i += stride) points.push_back(model.points[i].cast<double>());
    const double add = metrics::Add(points, r.camera_from_object, gt);
    // Failures count as failures, in the rates only: the errors are over the poses returned
    // with the right template (as pose's errors are over its estimates); a failed
    // registration's identity pose (metres off) or a wrong template's pose is not an error
    // to average.
    if (right_template) {
      out->rotation.push_back(rot);
      out->translation.push_back(trans);
      out->add.push_back(add);
      out->adds.push_back(metrics::Adds(points, r.camera_from_object, gt));
    }
    out->recall.push_back(right_template && add < 0.1 * model.diameter_m);
    out->success.push_back(right_template && rot <= 5.0 && trans <= 0.05);
    out->template_ok.push_back(right_template);
    out->fitness.push_back(r.fitness);
    out->rmse.push_back(r.success ? r.inlier_rmse_m : kNaN);
    return r;
  }

  algorithms::PinholeCamera camera_;
  Eigen::Vector3f down_ = Eigen::Vector3f::UnitY();
  std::map<std::string, Symmetry> symmetry_;
  std::unique_ptr<algorithms::Registrar> algorithm_;
  const algorithms::TemplateDatabase& db_;
  const sim::Scenario& scenario_;
  int frames_ = 0;
  Scores scene_, random_;  // the scenario's objects; the templates at random poses
  std::vector<std::pair<size_t, algorithms::RegistrationResult>> last_;
};

// ------------------------------------------------------------------------------------ pipeline

/// The whole system on the sequence (seed 000): its start-up scene scored like the stages
/// (planes by Hoover, each template instance found with its template within 5 deg / 5 cm),
/// its tracks by CLEAR MOT and HOTA; the scene description is written as JSON.
class PipelineEvaluator final : public TaskEvaluator {
 public:
  PipelineEvaluator(std::unique_ptr<algorithms::ScenePipeline> algorithm, const algorithms::TemplateDatabase& db,
                    const sim::Scenario& scenario)
      : algorithm_(std::move(algorithm)), db_(db), scenario_(scenario) {
    algorithm_->SetTemplates(db_);
  }

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    const algorithms::SceneDescription* scene = nullptr;
    const double ms = TimeMs([&] { scene = &algorithm_->Frame(input); });
    if (frames_++ == 0) {
      startup_ms_ = ms;
      StartUp(*scene, input, truth);
    } else {
      frame_ms_.push_back(ms);
    }
    metrics::MotFrame mot;
    for (const auto& m : truth.moving())
      if (m.depth_pixels >= kMinCentroidPx) mot.gt_ids.push_back(m.object_index), mot.gt.push_back(m.centroid_m);
    for (const auto& t : scene->tracks) {
      if (!t.state.has_position) continue;
      mot.est_ids.push_back(t.id), mot.est.push_back(t.state.position_m);
      tracks_[t.id].push_back({{"frame", input.index},
                               {"position_m", {t.state.position_m.x(), t.state.position_m.y(), t.state.position_m.z()}},
                               {"box", {t.state.box.x, t.state.box.y, t.state.box.width, t.state.box.height}}});
    }
    mot_.push_back(std::move(mot));
  }

  void Draw(cv::Mat* canvas) const override {
    for (size_t k = 0; k < objects_.size(); ++k)
      for (int i : objects_[k].pixels)
        if (i < canvas->rows * canvas->cols) {
          const cv::Scalar c = kPalette[k % 8];
          canvas->at<cv::Vec3b>(i / canvas->cols, i % canvas->cols) = {uint8_t(c[0]), uint8_t(c[1]), uint8_t(c[2])};
        }
  }
  bool DrawsOnDepth() const override { return true; }

  void Finish(reports::Result* r) const override {
    r->metrics["hoover_correct"] = hoover_correct_;
    r->metrics["iou"] = segmentation_.mean_iou;
    r->metrics["pq"] = segmentation_.pq;
    r->metrics["success_rate"] = Mean(found_);
    r->metrics["precision"] = Mean(right_);
    const metrics::MotResult m = metrics::ScoreMot(mot_, 0.3);
    r->metrics["mota"] = m.mota;
    r->metrics["motp_m"] = m.motp_m;
    r->metrics["hota"] = m.hota;
    r->per_object = per_object_;
  }

  void WriteOutputs(const std::filesystem::path& dir, const std::string& stem) const override {
    nlohmann::json j = scene_json_;
    j["algorithm"] = stem;
    j["startup_ms"] = startup_ms_;
    j["tracks"] = nlohmann::json::array();
    for (const auto& [id, frames] : tracks_) j["tracks"].push_back({{"id", id}, {"frames", frames}});
    std::filesystem::create_directories(dir);
    WriteFileAtomic(dir / (stem + ".scene.json"), j.dump(2) + "\n");
  }

 private:
  void StartUp(const algorithms::SceneDescription& scene, const algorithms::RgbdFrame& input, TruthFrame& truth) {
    objects_ = scene.objects;
    // Planes: Hoover against the visible background planes.
    const PlaneTruth& planes = truth.planes();
    std::vector<int> found(planes.region.size(), 0);
    for (size_t k = 0; k < scene.planes.size(); ++k)
      for (int i : scene.planes[k].pixels) found[i] = static_cast<int>(k) + 1;
    hoover_correct_ = metrics::Hoover(planes.region, found, 0.8).correct;
    // Objects as segments, after the template-guided merging (the objects task scores the
    // clusters before it).
    const ObjectTruth& object_truth = truth.objects();
    std::vector<int> segments(object_truth.id.size(), 0);
    for (size_t k = 0; k < scene.objects.size(); ++k)
      for (int i : scene.objects[k].pixels) segments[i] = static_cast<int>(k) + 1;
    segmentation_ = metrics::ScoreSegmentation(object_truth.id, object_truth.count, segments,
                                               static_cast<int>(scene.objects.size()));
    for (int k = 0; k < object_truth.count; ++k)
      per_object_[scenario_.objects[object_truth.object_index[k]].name]["iou"] = segmentation_.iou_per_gt[k];
    // Objects: each template instance, and each registered scene object, right or not.
    const Eigen::Isometry3d camera_from_world = scenario_.sensors[0].world_from_depth.inverse();
    std::vector<bool> used(scene.objects.size(), false);
    for (size_t o = 0; o < scenario_.objects.size(); ++o) {
      if (scenario_.objects[o].object_class != sim::ObjectClass::kStationary) continue;
      const std::string expected = TemplateOf(scenario_, static_cast<int>(o));
      const algorithms::Template* model = db_.Find(expected);
      if (!model || truth.MeasuredPoints(static_cast<int>(o)).size() < 50) continue;
      const Eigen::Isometry3d gt = camera_from_world * truth.truth().world_from_object[o];
      const Symmetry symmetry = SymmetryOf(scenario_.objects[o]);
      bool hit = false;
      for (size_t k = 0; k < scene.objects.size() && !hit; ++k) {
        const auto& s = scene.objects[k];
        if (s.template_index < 0 || db_.templates[s.template_index].name != expected) continue;
        hit = SymmetricRotationErrorDeg(s.camera_from_object.linear(), gt.linear(), symmetry) <= 5.0 &&
              metrics::TranslationError(s.camera_from_object.translation(), gt.translation()) <= 0.05;
        used[k] = used[k] || hit;
      }
      found_.push_back(hit);
      per_object_[scenario_.objects[o].name]["success_rate"] = hit;
    }
    for (size_t k = 0; k < scene.objects.size(); ++k)
      if (scene.objects[k].template_index >= 0) right_.push_back(used[k]);
    // The scene description.
    nlohmann::json planes_json = nlohmann::json::array(), objects_json = nlohmann::json::array();
    for (const auto& p : scene.planes)
      planes_json.push_back({{"coefficients", {p.coefficients[0], p.coefficients[1], p.coefficients[2], p.coefficients[3]}},
                             {"area_m2", p.area_m2},
                             {"pixels", p.pixels.size()}});
    for (const auto& o : scene.objects) {
      nlohmann::json j = {{"pixels", o.pixels.size()}, {"clusters", o.clusters}};
      if (o.template_index >= 0) {
        j["template"] = db_.templates[o.template_index].name;
        j["fitness"] = o.fitness;
        const Eigen::Matrix4d m = o.camera_from_object.matrix();
        j["camera_from_object"] = {{m(0, 0), m(0, 1), m(0, 2), m(0, 3)}, {m(1, 0), m(1, 1), m(1, 2), m(1, 3)},
                                   {m(2, 0), m(2, 1), m(2, 2), m(2, 3)}, {m(3, 0), m(3, 1), m(3, 2), m(3, 3)}};
      }
      objects_json.push_back(j);
    }
    scene_json_ = {{"scenario", scenario_.name}, {"frame", input.index}, {"planes", planes_json},
                   {"objects", objects_json}};
  }

  std::unique_ptr<algorithms::ScenePipeline> algorithm_;
  const algorithms::TemplateDatabase& db_;
  const sim::Scenario& scenario_;
  int frames_ = 0;
  double startup_ms_ = 0;
  int hoover_correct_ = 0;
  std::map<std::string, std::map<std::string, double>> per_object_;  // iou and success_rate per scenario object
  metrics::SegmentationResult segmentation_;
  std::vector<algorithms::SceneObject> objects_;
  std::vector<double> found_, right_;
  std::vector<metrics::MotFrame> mot_;
  std::map<int, nlohmann::json> tracks_;  // id: frames
  nlohmann::json scene_json_;
};

// ------------------------------------------------------------------------------------ pose


/// The measurement model of an object: its face planes when its mesh is convex (the seed's
/// analytic polytope), else its triangles (exact distances, looked up through a grid).
algorithms::PoseModel ModelOf(const sim::ObjectSpec& o) {
  if (o.shape.kind == sim::ShapeSpec::Kind::kBox) return algorithms::PoseModel::Box(o.shape.size);
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector4d> planes;
  for (const auto& part : o.mesh->parts) {
    vertices.insert(vertices.end(), part.positions.begin(), part.positions.end());
    for (const auto& t : part.triangles) {
      const Eigen::Vector3d a = part.positions[t[0]].cast<double>(), b = part.positions[t[1]].cast<double>(),
                            c = part.positions[t[2]].cast<double>();
      Eigen::Vector3d n = (b - a).cross(c - a);
      if (n.norm() < 1e-12) continue;
      n.normalize();
      const Eigen::Vector4d plane(n.x(), n.y(), n.z(), -n.dot(a));
      if (std::none_of(planes.begin(), planes.end(), [&](const Eigen::Vector4d& q) { return (q - plane).norm() < 1e-6; }))
        planes.push_back(plane);
    }
  }
  const bool convex = planes.size() >= 4 && std::all_of(planes.begin(), planes.end(), [&](const Eigen::Vector4d& q) {
    return std::all_of(vertices.begin(), vertices.end(),
                       [&](const Eigen::Vector3f& v) { return q.head<3>().dot(v.cast<double>()) + q[3] < 1e-6; });
  });
  if (convex) return algorithms::PoseModel::Polytope(planes);
  std::vector<Eigen::Vector3i> triangles;
  int base = 0;
  for (const auto& part : o.mesh->parts) {
    for (const auto& t : part.triangles) triangles.push_back(t.cast<int>() + Eigen::Vector3i::Constant(base));
    base += static_cast<int>(part.positions.size());
  }
  return algorithms::PoseModel::Mesh(vertices, triangles, 0.005, 0.03);
}

}  // namespace

namespace {

/// The search region of a dof-DOF estimate, centred on `gt` moved by `offset` (fractions of the
/// region's radii: x, y, z, then the rotation vector): 2 and 3 DOF in the world floor plane
/// (its x, y and yaw), 6 DOF in full.
algorithms::PoseRegion RegionAround(const Eigen::Isometry3d& gt, const Eigen::Matrix<double, 6, 1>& offset, int dof,
                                    const sim::SensorSpec& sensor) {
  const Eigen::Isometry3d camera_from_world = sensor.world_from_depth.inverse();
  const sim::Intrinsics& k = sensor.params.depth;
  algorithms::PoseRegion region;
  region.dof = static_cast<algorithms::PoseRegion::Dof>(dof);
  // The image's edges, half a pixel past the outermost pixels' centres.
  region.view_bounds << (-0.5 - k.cx) / k.fx, (k.width - 0.5 - k.cx) / k.fx, (-0.5 - k.cy) / k.fy,
      (k.height - 0.5 - k.cy) / k.fy;
  region.plane_axes = dof == 6 ? Eigen::Matrix3d::Identity() : Eigen::Matrix3d(camera_from_world.linear());
  region.translation_radius_m = dof == 6 ? Eigen::Vector3d(0.05, 0.05, 0.05) : Eigen::Vector3d(0.08, 0.08, 0);
  region.rotation_radius_rad = dof == 6 ? 0.35 : 0.6;
  region.center = gt;
  if (dof == 6) {
    region.center.translation() += offset.head<3>().cwiseProduct(region.translation_radius_m);
    const Eigen::Vector3d w = offset.tail<3>() * region.rotation_radius_rad / std::sqrt(3.0);
    region.center.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * gt.linear();
  } else {
    region.center.translation() += region.plane_axes * Eigen::Vector3d(offset[0] * region.translation_radius_m[0],
                                                                       offset[1] * region.translation_radius_m[1], 0);
    if (dof == 3)
      region.center.linear() =
          Eigen::AngleAxisd(offset[5] * region.rotation_radius_rad, region.plane_axes.col(2)).toRotationMatrix() * gt.linear();
  }
  return region;
}

}  // namespace

std::vector<PoseProblem> PoseProblems(const sim::Scenario& scenario, TruthFrame& truth, int dof, int trials) {
  std::vector<PoseProblem> problems;
  const Eigen::Isometry3d camera_from_world = scenario.sensors[0].world_from_depth.inverse();
  for (size_t o = 0; o < scenario.objects.size(); ++o) {
    const auto& object = scenario.objects[o];
    if (object.object_class != sim::ObjectClass::kStationary || !object.is_template) continue;
    PoseProblem p;
    p.object_index = static_cast<int>(o);
    p.points = truth.MeasuredPoints(p.object_index);
    if (p.points.size() < 30) continue;
    p.model = ModelOf(object);
    // ADD and ADD-S over an even subsample of the surface (BOP's model points).
    const std::vector<Eigen::Vector3f> surface = SurfaceSamples(object, 0.01f);
    const size_t stride = std::max<size_t>(1, surface.size() / 300);
    for (size_t i = 0; i < surface.size(); i += stride) p.model_points.push_back(surface[i].cast<double>());
    p.diameter_m = object.mesh->Diameter();
    p.truth = camera_from_world * truth.truth().world_from_object[o];
    Rng rng(SubSeed(scenario.seed, object.name, static_cast<uint64_t>(dof)));
    std::uniform_real_distribution<double> u(-0.7, 0.7);  // inside 70 % of the region
    const auto offset = [&] {
      Eigen::Matrix<double, 6, 1> x;
      for (int i = 0; i < 6; ++i) x[i] = u(rng);
      return x;
    };
    for (int trial = 0; trial < trials; ++trial) p.regions.push_back(RegionAround(p.truth, offset(), dof, scenario.sensors[0]));
    // The object at the scenario's random poses, one initial state each.
    if (scenario.random_poses > 0)
      for (const PoseView& view : truth.RandomViews(p.object_index))
        p.random.push_back({view.points, view.camera_from_object, RegionAround(view.camera_from_object, offset(), dof, scenario.sensors[0])});
    problems.push_back(std::move(p));
  }
  return problems;
}

namespace {

/// Pose estimation from each template object's measured points (its ground-truth segment of
/// the first frame) from random initial states around the truth: 2 and 3 DOF in the floor
/// plane (world x, y, yaw), 6 DOF in full. Errors are means over all trials; ADD and ADD-S
/// over 300 surface points, with their recalls at a tenth of the object's diameter. With
/// random_poses, each object is also estimated alone at that many random placements from
/// one initial state each (random_success_rate, median errors).
class PoseEvaluator final : public TaskEvaluator {
 public:
  PoseEvaluator(std::unique_ptr<algorithms::PoseEstimator> algorithm, int dof, const sim::Scenario& scenario)
      : algorithm_(std::move(algorithm)), dof_(dof), scenario_(scenario) {}

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    if (frames_++ > 0) return;
    for (const PoseProblem& p : PoseProblems(scenario_, truth, dof_, PoseTrialsFor(dof_))) {
      const Eigen::Isometry3d& gt = p.truth;
      const algorithms::PoseRegion& first = p.regions.front();
      // Ground truth in the plane: position on the floor axes and yaw.
      const Eigen::Vector3d gt_plane = first.plane_axes.transpose() * gt.translation();
      const Eigen::Matrix3d world_rot = truth.truth().world_from_object[p.object_index].linear();
      const double gt_yaw = std::atan2(world_rot(1, 0), world_rot(0, 0));
      for (size_t trial = 0; trial < p.regions.size(); ++trial) {
        const algorithms::PoseRegion& region = p.regions[trial];
        const auto& points = p.points;
        const auto& model = p.model;
        algorithms::PoseEstimate e;
        frame_ms_.push_back(TimeMs([&] { e = algorithm_->Estimate(points, model, region, SubSeed(scenario_.seed, "pose", trial)); }));
        if (!e.success) {
          success_.push_back(0);
          add_recall_.push_back(0);
          adds_recall_.push_back(0);
          continue;
        }
        // ADD, and ADD-S for objects with symmetries (its nearest-point distance forgives them).
        const double add = metrics::Add(p.model_points, e.camera_from_object, gt);
        const double adds = metrics::Adds(p.model_points, e.camera_from_object, gt);
        add_.push_back(add);
        adds_.push_back(adds);
        add_recall_.push_back(add < 0.1 * p.diameter_m);
        adds_recall_.push_back(adds < 0.1 * p.diameter_m);
        const Eigen::Isometry3d world_from_est = scenario_.sensors[0].world_from_depth * e.camera_from_object;
        const Eigen::Vector3d est_plane = region.plane_axes.transpose() * e.camera_from_object.translation();
        const double est_yaw = std::atan2(world_from_est.linear()(1, 0), world_from_est.linear()(0, 0));
        const double yaw_error = std::remainder(est_yaw - gt_yaw, 2 * M_PI);
        rel_x_.push_back(metrics::RelativeError(est_plane.x(), gt_plane.x()));
        rel_y_.push_back(metrics::RelativeError(est_plane.y(), gt_plane.y()));
        rel_theta_.push_back(std::abs(yaw_error) / std::abs(gt_yaw));
        abs_x_.push_back(std::abs(est_plane.x() - gt_plane.x()));
        abs_y_.push_back(std::abs(est_plane.y() - gt_plane.y()));
        abs_theta_.push_back(std::abs(yaw_error) * 180 / M_PI);
        const double rot = metrics::RotationErrorDeg(e.camera_from_object.linear(), gt.linear());
        const double trans = metrics::TranslationError(e.camera_from_object.translation(), gt.translation());
        rotation_.push_back(rot);
        translation_.push_back(trans);
        success_.push_back(rot < 2.0 && trans < 0.005);
      }
      // The object at random poses: seed 003's targets over placements, not only starts.
      for (size_t k = 0; k < p.random.size(); ++k) {
        const PoseProblem::Trial& t = p.random[k];
        algorithms::PoseEstimate e;
        frame_ms_.push_back(
            TimeMs([&] { e = algorithm_->Estimate(t.points, p.model, t.region, SubSeed(scenario_.seed, "pose_random", k)); }));
        if (!e.success) {
          random_success_.push_back(0);
          continue;
        }
        const double rot = metrics::RotationErrorDeg(e.camera_from_object.linear(), t.truth.linear());
        const double trans = metrics::TranslationError(e.camera_from_object.translation(), t.truth.translation());
        random_rotation_.push_back(rot);
        random_translation_.push_back(trans);
        random_success_.push_back(rot < 2.0 && trans < 0.005);
      }
    }
  }

  void Draw(cv::Mat*) const override {}
  bool DrawsOnDepth() const override { return true; }

  void Finish(reports::Result* r) const override {
    r->metrics["rotation_error_deg"] = Mean(rotation_);
    r->metrics["translation_error_m"] = Mean(translation_);
    r->metrics["success_rate"] = Mean(success_);
    r->metrics["add_m"] = Mean(add_);
    r->metrics["adds_m"] = Mean(adds_);
    r->metrics["add_recall"] = Mean(add_recall_);
    r->metrics["adds_recall"] = Mean(adds_recall_);
    if (!random_success_.empty()) {
      r->metrics["random_success_rate"] = Mean(random_success_);
      r->metrics["random_rotation_error_deg"] = Median(random_rotation_);
      r->metrics["random_translation_error_m"] = Median(random_translation_);
    }
    if (dof_ <= 3) {
      r->metrics["relative_error_x"] = Mean(rel_x_);
      r->metrics["relative_error_y"] = Mean(rel_y_);
      r->metrics["abs_error_x"] = Mean(abs_x_);
      r->metrics["abs_error_y"] = Mean(abs_y_);
    }
    if (dof_ == 3) {
      r->metrics["relative_error_theta"] = Mean(rel_theta_);
      r->metrics["abs_error_theta"] = Mean(abs_theta_);
    }
  }

 private:
  std::unique_ptr<algorithms::PoseEstimator> algorithm_;
  int dof_;
  const sim::Scenario& scenario_;
  int frames_ = 0;
  std::vector<double> rel_x_, rel_y_, rel_theta_, abs_x_, abs_y_, abs_theta_, rotation_, translation_, success_;
  std::vector<double> add_, adds_, add_recall_, adds_recall_;
  std::vector<double> random_success_, random_rotation_, random_translation_;
};

// ------------------------------------------------------------------------------------ colorseg

/// Colour segmentation of each template object in the first frame, scored as point IoU
/// against its ground-truth depth pixels. The reference colour is the median colour of the
/// object in the RGB image, as a user clicking on it would sample.
class ColorSegEvaluator final : public TaskEvaluator {
 public:
  ColorSegEvaluator(std::unique_ptr<algorithms::ColorSegmenter> algorithm, const sim::Scenario& scenario)
      : algorithm_(std::move(algorithm)), scenario_(scenario) {}

  void Frame(const algorithms::RgbdFrame& input, TruthFrame& truth) override {
    if (frames_++ > 0) return;
    const auto& ideal = truth.frame().ideal;
    const auto& rgb_label = truth.frame().rgb.label;
    last_.clear();
    for (size_t o = 0; o < scenario_.objects.size(); ++o) {
      const auto& object = scenario_.objects[o];
      if (object.object_class != sim::ObjectClass::kStationary || !object.is_template) continue;
      std::vector<uint8_t> r, g, b;
      for (size_t i = 0; i < rgb_label.size(); ++i)
        if (rgb_label.data()[i] == o + 1)
          r.push_back(input.rgb.data()[i].r), g.push_back(input.rgb.data()[i].g), b.push_back(input.rgb.data()[i].b);
      if (r.size() < 30) continue;
      const auto median = [](std::vector<uint8_t>& v) {
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        return v[v.size() / 2];
      };
      const Rgb8 reference{median(r), median(g), median(b)};
      algorithms::ColorSegResult found;
      frame_ms_.push_back(TimeMs([&] { found = algorithm_->Segment(input, reference); }));
      std::vector<int> gt(ideal.label.size(), 0), mine(ideal.label.size(), 0);
      for (size_t i = 0; i < gt.size(); ++i) gt[i] = ideal.label.data()[i] == o + 1 && input.depth_m.data()[i] > 0;
      for (int idx : found.pixels) mine[idx] = 1;
      const metrics::SegmentationResult s = metrics::ScoreSegmentation(gt, 1, mine, found.pixels.empty() ? 0 : 1);
      long inter = 0, n_gt = 0;
      for (size_t i = 0; i < gt.size(); ++i) inter += gt[i] && mine[i], n_gt += gt[i];
      iou_.push_back(s.mean_iou);
      precision_.push_back(found.pixels.empty() ? 0.0 : double(inter) / found.pixels.size());
      recall_.push_back(n_gt ? double(inter) / n_gt : kNaN);
      last_.push_back(std::move(found.pixels));
    }
  }

  void Draw(cv::Mat* canvas) const override {
    for (size_t k = 0; k < last_.size(); ++k) PaintPixels(last_[k], kPalette[(k + 2) % 8], canvas);
  }
  bool DrawsOnDepth() const override { return true; }

  void Finish(reports::Result* r) const override {
    r->metrics["iou"] = Mean(iou_);
    r->metrics["precision"] = Mean(precision_);
    r->metrics["recall"] = Mean(recall_);
  }

 private:
  std::unique_ptr<algorithms::ColorSegmenter> algorithm_;
  const sim::Scenario& scenario_;
  int frames_ = 0;
  std::vector<double> iou_, precision_, recall_;
  std::vector<std::vector<int>> last_;
};

}  // namespace

namespace {

using metrics::Direction;
constexpr Direction kLower = Direction::kLower, kHigher = Direction::kHigher;

bool AnyObject(const sim::Scenario& scenario, bool (*pred)(const sim::ObjectSpec&)) {
  return std::any_of(scenario.objects.begin(), scenario.objects.end(), pred);
}
bool IsStationary(const sim::ObjectSpec& o) { return o.object_class == sim::ObjectClass::kStationary; }
bool IsStationaryTemplate(const sim::ObjectSpec& o) { return IsStationary(o) && o.is_template; }

bool PlanesTruth(const sim::Scenario& s) { return AnyObject(s, IsPlanar); }
bool ObjectsTruth(const sim::Scenario& s) { return AnyObject(s, IsStationary); }
bool MovingObjectTruth(const sim::Scenario& s) { return s.frames >= 2 && AnyObject(s, IsMoving); }
bool TemplateObjectTruth(const sim::Scenario& s) { return AnyObject(s, IsStationaryTemplate); }
bool RegisterTruth(const sim::Scenario& s) {
  for (size_t o = 0; o < s.objects.size(); ++o)
    if (IsStationary(s.objects[o]) && !TemplateOf(s, static_cast<int>(o)).empty()) return true;
  return false;
}
bool PipelineTruth(const sim::Scenario& s) {
  return PlanesTruth(s) && (HasTruthFor("register", s) || HasTruthFor("track", s));
}

std::unique_ptr<TaskEvaluator> MakePlanes(const EvaluatorInputs& in) {
  return std::make_unique<PlanesEvaluator>(in.registry.MakeAs<algorithms::PlaneSegmenter>(in.variant.name));
}
std::unique_ptr<TaskEvaluator> MakeObjects(const EvaluatorInputs& in) {
  return std::make_unique<ObjectsEvaluator>(in.registry.MakeAs<algorithms::ObjectSegmenter>(in.variant.name));
}
std::unique_ptr<TaskEvaluator> MakeDynamic(const EvaluatorInputs& in) {
  return std::make_unique<DynamicEvaluator>(in.registry.MakeAs<algorithms::DynamicDetector>(in.variant.name));
}
std::unique_ptr<TaskEvaluator> MakeTrack(const EvaluatorInputs& in) {
  return std::make_unique<TrackEvaluator>(in.registry, in.variant.name, in.scenario);
}
std::unique_ptr<TaskEvaluator> MakeRegister(const EvaluatorInputs& in) {
  return std::make_unique<RegisterEvaluator>(in.registry.MakeAs<algorithms::Registrar>(in.variant.name), in.templates,
                                             in.scenario);
}
std::unique_ptr<TaskEvaluator> MakePose(const EvaluatorInputs& in) {
  return std::make_unique<PoseEvaluator>(in.registry.MakeAs<algorithms::PoseEstimator>(in.variant.name),
                                         static_cast<int>(in.variant.params.at("dof")), in.scenario);
}
std::unique_ptr<TaskEvaluator> MakeColorSeg(const EvaluatorInputs& in) {
  return std::make_unique<ColorSegEvaluator>(in.registry.MakeAs<algorithms::ColorSegmenter>(in.variant.name),
                                             in.scenario);
}
std::unique_ptr<TaskEvaluator> MakePipeline(const EvaluatorInputs& in) {
  return std::make_unique<PipelineEvaluator>(in.registry.MakeAs<algorithms::ScenePipeline>(in.variant.name),
                                             in.templates, in.scenario);
}

// Metric specs shared by several tasks.
MetricSpec Iou(const std::string& doc) { return {"iou", kHigher, "", true, doc}; }
MetricSpec Precision(const std::string& doc) { return {"precision", kHigher, "", true, doc}; }
MetricSpec Recall(const std::string& doc) { return {"recall", kHigher, "", true, doc}; }
const MetricSpec kPq{"pq", kHigher, "", true, "panoptic quality, a match at IoU > 0.5"};
const MetricSpec kMota{"mota", kHigher, "", true, "CLEAR MOT accuracy, 1 - (FN + FP + IDSW) / GT"};
const MetricSpec kMotp{"motp_m", kLower, "m", true, "CLEAR MOT precision: mean matched 3D distance"};
const MetricSpec kHota{"hota", kHigher, "", true, "HOTA over alpha 0.05..0.95, distance similarity"};
const MetricSpec kRotation{"rotation_error_deg", kLower, "deg", true, "geodesic rotation error, up to symmetry"};
const MetricSpec kTranslation{"translation_error_m", kLower, "m", true, "translation error"};
const MetricSpec kAdd{"add_m", kLower, "m", true, "ADD: mean model point distance"};
const MetricSpec kAdds{"adds_m", kLower, "m", true, "ADD-S: mean nearest model point distance"};
const MetricSpec kAddRecall{"add_recall", kHigher, "", true, "fraction with ADD < 0.1 diameter (BOP)"};
const MetricSpec kRandomSuccess{"random_success_rate", kHigher, "", true,
                                "success rate over the scenario's random_poses (its own seed)"};
const MetricSpec kRandomRotation{"random_rotation_error_deg", kLower, "deg", true,
                                 "median rotation error over the random poses"};
const MetricSpec kRandomTranslation{"random_translation_error_m", kLower, "m", true,
                                    "median translation error over the random poses"};

std::vector<TaskSpec> BuildTaskSpecs() {
  std::vector<TaskSpec> t;
  t.push_back({"planes", "background planes (seed 000): a region per depth pixel, a plane per region", false,
               PlanesTruth, MakePlanes,
               {{"hoover_correct", kHigher, "", true, "Hoover correct detections at T = 0.8 (count)"},
                {"hoover_over", kLower, "", true, "Hoover over-segmentations"},
                {"hoover_under", kLower, "", true, "Hoover under-segmentations"},
                {"hoover_missed", kLower, "", true, "Hoover missed regions"},
                {"hoover_noise", kLower, "", true, "Hoover noise regions"},
                {"normal_error_deg", kLower, "deg", true, "normal angle error of correct planes"},
                {"offset_error_m", kLower, "m", true, "plane offset error of correct planes"}}});
  t.push_back({"objects", "stationary objects (seed 000): an instance id per depth pixel", false, ObjectsTruth,
               MakeObjects,
               {Iou("mean IoU of each true object with its best segment"), kPq,
                {"f_os", kLower, "", true, "over-segmentation F_os (Richtsfeld)"},
                {"f_us", kLower, "", true, "under-segmentation F_us (Richtsfeld)"},
                Precision("segments matching an object at IoU > 0.5 / segments"),
                Recall("objects matched at IoU > 0.5 / objects"),
                {"centroid_error_m", kLower, "m", true, "matched segment's centroid to the visible surface's"}}});
  t.push_back({"dynamic", "moving objects (seed 000): boxes in the RGB image", false, MovingObjectTruth, MakeDynamic,
               {Iou("mean IoU of matched boxes"), Precision("boxes matched at IoU 0.5 / boxes"),
                Recall("moving objects matched at IoU 0.5 / visible moving objects")}});
  t.push_back({"track", "tracking moving objects (seed 000): a 3D position per object and frame", false, MovingObjectTruth,
               MakeTrack,
               {{"rmse_m", kLower, "m", true, "3D centroid trajectory RMSE"},
                {"jitter_m", kLower, "m/frame^2", true, "RMS second difference of the error"},
                {"center_error_px", kLower, "px", true, "2D centre error in the RGB image"},
                {"lost_frames", kLower, "frames", true, "frames where a visible target had no estimate"},
                kMota, kMotp,
                // Reported, not gated: each tracker starts on its true object and follows one,
                // so its identity cannot switch, and IDF1 only repeats lost_frames.
                {"idf1", kHigher, "", false, "IDF1 = IDTP / (IDTP + IDFP/2 + IDFN/2) (not gated: trackers start on the truth)"},
                kHota}});
  t.push_back({"register", "template registration (seed 000): each object's ground-truth segment against the "
               "template database; the errors are over the poses returned with the right template, and a failure "
               "(no pose, a wrong template) counts in the rates only", true, RegisterTruth, MakeRegister,
               {kRotation, kTranslation, kAdd, kAdds, kAddRecall,
                {"success_rate", kHigher, "", true, "right template within 5 deg and 5 cm"},
                {"template_accuracy", kHigher, "", true, "fraction registered to the right template"},
                // The registrar's own report, not a score against truth: written, not gated.
                {"fitness", kHigher, "", false, "the registrar's own fitness (PCL/Open3D)"},
                {"inlier_rmse_m", kLower, "m", false, "the registrar's own inlier RMSE"},
                kRandomSuccess,
                {"random_template_accuracy", kHigher, "", true, "right template over the random poses"},
                kRandomRotation, kRandomTranslation},
               0, 2});
  t.push_back({"pose", "pose estimation (seed 003): an object's segment, a model and an initial region", false,
               TemplateObjectTruth, MakePose,
               {kRotation, kTranslation,
                {"success_rate", kHigher, "", true, "within 5 deg and 5 cm over the initial states"},
                kAdd, kAdds, kAddRecall,
                {"adds_recall", kHigher, "", true, "fraction with ADD-S < 0.1 diameter"},
                kRandomSuccess, kRandomRotation, kRandomTranslation,
                {"relative_error_x", kLower, "", true, "|est - gt| / |gt| of x (seed 003)"},
                {"relative_error_y", kLower, "", true, "|est - gt| / |gt| of y"},
                {"relative_error_theta", kLower, "", true, "|est - gt| / |gt| of the yaw (3 DOF)"},
                {"abs_error_x", kLower, "m", true, "|est - gt| of x"},
                {"abs_error_y", kLower, "m", true, "|est - gt| of y"},
                {"abs_error_theta", kLower, "deg", true, "|est - gt| of the yaw (3 DOF)"}},
               80, 2});
  t.push_back({"colorseg", "colour segmentation (seed 003): the object's pixels in the RGB image", false,
               TemplateObjectTruth, MakeColorSeg,
               {Iou("IoU of the segment with the object's true pixels"), Precision("true pixels / segment pixels"),
                Recall("segment pixels / true pixels")}});
  t.push_back({"pipeline", "seed 000's whole system: planes, objects, registration and tracking from frames alone",
               true, PipelineTruth, MakePipeline,
               {{"hoover_correct", kHigher, "", true, "Hoover correct background planes"},
                Iou("mean IoU of scene objects (planes and objects)"), kPq,
                {"success_rate", kHigher, "", true, "template objects found and registered within 5 deg, 5 cm"},
                Precision("registered objects that are right / registered objects"),
                kMota, kMotp, kHota}});
  return t;
}

}  // namespace

const std::vector<TaskSpec>& TaskSpecs() {
  static const std::vector<TaskSpec> specs = BuildTaskSpecs();
  return specs;
}

const TaskSpec* FindTaskSpec(const std::string& task) {
  for (const auto& t : TaskSpecs())
    if (t.name == task) return &t;
  return nullptr;
}

const TaskSpec& TaskSpecOf(const std::string& task) {
  if (const TaskSpec* t = FindTaskSpec(task)) return *t;
  throw std::logic_error("task '" + task + "' has no spec (apps/evaluate.cc, TaskSpecs)");
}

const MetricSpec* FindMetric(const TaskSpec& task, const std::string& key) {
  for (const auto& m : task.metrics)
    if (m.key == key) return &m;
  return nullptr;
}

const MetricSpec& MetricOf(const std::string& task, const std::string& key) {
  const MetricSpec* m = FindMetric(TaskSpecOf(task), key);
  if (!m) throw std::logic_error("task '" + task + "' wrote metric '" + key + "', which its spec does not declare");
  return *m;
}

std::string MetricsListing() {
  std::string out;
  char line[512];
  for (const auto& t : TaskSpecs()) {
    out += t.name + ": " + t.doc + "\n";
    for (const auto& m : t.metrics) {
      std::snprintf(line, sizeof line, "  %-28s %-6s %-9s %-8s %s\n", m.key.c_str(),
                    m.direction == Direction::kLower ? "lower" : "higher", m.unit.empty() ? "-" : m.unit.c_str(),
                    m.gated ? "gated" : "ungated", m.doc.c_str());
      out += line;
    }
  }
  return out;
}

reports::MetricInfo MetricInfoFor(const std::string& task, const std::string& key) {
  const MetricSpec& m = MetricOf(task, key);
  return {m.direction, m.gated};
}

bool HasTruthFor(const std::string& task, const sim::Scenario& scenario) {
  if (!scenario.tasks.empty() && std::find(scenario.tasks.begin(), scenario.tasks.end(), task) == scenario.tasks.end())
    return false;
  const TaskSpec* spec = FindTaskSpec(task);
  return spec && spec->has_truth(scenario);
}

std::unique_ptr<TaskEvaluator> MakeEvaluator(const algorithms::Registry& registry,
                                             const algorithms::VariantInfo& variant,
                                             const sim::Scenario& scenario,
                                             const algorithms::TemplateDatabase& templates) {
  if (!HasTruthFor(variant.task, scenario)) return nullptr;
  return TaskSpecOf(variant.task).make_evaluator({registry, variant, scenario, templates});
}

}  // namespace kinsim::harness
