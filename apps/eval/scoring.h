#pragma once
/// Scoring policy, named once: what counts as a true plane, object or moving object, when a
/// pose is a success, the distance at which a track matches, and the helpers every evaluator
/// shares (means over finite values, timing, drawing). metrics/README.md documents each.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "algorithms/frame.h"
#include "apps/tasks.h"
#include "core/stats.h"
#include "metrics/metrics.h"
#include "sim/scenario.h"

namespace kinsim::harness {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- what is ground truth
inline constexpr int kMinPlaneRegionPx = 1000;  // smaller visible faces are no GT plane
inline constexpr int kMinObjectPx = 200;        // smaller visible objects are no GT object
inline constexpr int kMinBoxPx = 100;           // a moving object needs this many RGB pixels to be a GT box
inline constexpr int kMinTrackStartPx = 200;    // ... and this many to start a tracker on
inline constexpr int kMinCentroidPx = 30;       // depth pixels for a GT 3D position

inline bool IsPlanar(const sim::ObjectSpec& o) {
  return o.object_class == sim::ObjectClass::kBackground &&
         (o.shape.kind == sim::ShapeSpec::Kind::kBox || o.shape.kind == sim::ShapeSpec::Kind::kPlane);
}
inline bool IsMoving(const sim::ObjectSpec& o) {
  return o.object_class == sim::ObjectClass::kDynamic || o.object_class == sim::ObjectClass::kHuman;
}
inline bool IsStationary(const sim::ObjectSpec& o) { return o.object_class == sim::ObjectClass::kStationary; }
inline bool IsStationaryTemplate(const sim::ObjectSpec& o) { return IsStationary(o) && o.is_template; }
inline bool AnyObject(const sim::Scenario& scenario, bool (*pred)(const sim::ObjectSpec&)) {
  return std::any_of(scenario.objects.begin(), scenario.objects.end(), pred);
}
/// A moving object in a sequence: dynamic detection and tracking have truth.
inline bool MovingObjectTruth(const sim::Scenario& s) { return s.frames >= 2 && AnyObject(s, IsMoving); }

/// Depth calibration is scored per square tile of this many pixels a side: the mean of
/// (corrected - true) over a tile is its residual bias, the per-pixel noise averaged out.
inline constexpr int kCalibTilePx = 16;
/// ... over the tiles with at least this many pixels measured where the truth is known.
inline constexpr int kCalibTileMinPx = 128;

// ---- when a result is a success
/// A pose is a success when both its rotation error (up to symmetry where the task says so)
/// and its translation error are within these bounds (inclusive).
struct PoseSuccess {
  double max_rotation_deg;
  double max_translation_m;
  bool Hit(double rotation_deg, double translation_m) const {
    return rotation_deg <= max_rotation_deg && translation_m <= max_translation_m;
  }
};
/// Seed 000's registration, and its whole system: coarse poses to refine while tracking.
inline constexpr PoseSuccess kRegisterSuccess{5.0, 0.05};
/// Seed 003's pose estimation, which refines from a region around the truth: 2 deg and 5 mm.
inline constexpr PoseSuccess kPoseSuccess{2.0, 0.005};
/// ADD (and ADD-S) recall: below this fraction of the object's diameter (BOP).
inline constexpr double kAddRecallDiameters = 0.1;
/// CLEAR MOT / HOTA match distance of a tracker's 3D position (m): a tracker starts on its
/// object, so its estimate lies on the object's visible surface.
inline constexpr double kTrackMatchM = 0.2;
/// ... and of the whole system's tracks (m), whose positions are its own segments' centroids,
/// found without the truth: wider, for a segment that takes in a hand or misses a side.
inline constexpr double kPipelineMatchM = 0.3;

// ---- helpers
/// The mean of the finite values; NaN when there are none.
inline double Mean(const std::vector<double>& v) {
  double s = 0;
  int n = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x, ++n;
  return n ? s / n : kNaN;
}

/// The median of the finite values (the upper one of an even count); NaN when there are none.
inline double Median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  return v.empty() ? kNaN : MedianInPlace(v);
}

inline metrics::Box ToBox(const algorithms::PixelBox& b) {
  return {double(b.x), double(b.y), double(b.width), double(b.height)};
}

/// The wall time of f() (ms).
template <class F>
double TimeMs(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// Colours of drawn results (BGR; Okabe-Ito, colour-blind safe).
inline const cv::Scalar kPalette[] = {{230, 159, 0}, {86, 180, 233}, {0, 158, 115}, {240, 228, 66},
                                      {0, 114, 178}, {213, 94, 0},   {204, 121, 167}, {120, 120, 255}};

/// Blends `colour` over the pixels (v * width + u) of a BGR canvas.
inline void PaintPixels(const std::vector<int>& pixels, const cv::Scalar& colour, cv::Mat* canvas) {
  for (int idx : pixels) {
    auto& p = canvas->at<cv::Vec3b>(idx / canvas->cols, idx % canvas->cols);
    for (int c = 0; c < 3; ++c) p[c] = static_cast<uint8_t>(0.35 * p[c] + 0.65 * colour[c]);
  }
}

// ---- metric specs several tasks share
inline constexpr metrics::Direction kLower = metrics::Direction::kLower, kHigher = metrics::Direction::kHigher;
inline MetricSpec Iou(const std::string& doc) { return {"iou", kHigher, "", true, doc}; }
inline MetricSpec Precision(const std::string& doc) { return {"precision", kHigher, "", true, doc}; }
inline MetricSpec Recall(const std::string& doc) { return {"recall", kHigher, "", true, doc}; }
inline const MetricSpec kPq{"pq", kHigher, "", true, "panoptic quality, a match at IoU > 0.5"};
inline const MetricSpec kMota{"mota", kHigher, "", true, "CLEAR MOT accuracy, 1 - (FN + FP + IDSW) / GT",
                              -std::numeric_limits<double>::infinity()};
inline const MetricSpec kMotp{"motp_m", kLower, "m", true, "CLEAR MOT precision: mean matched 3D distance"};
inline const MetricSpec kHota{"hota", kHigher, "", true, "HOTA over alpha 0.05..0.95, distance similarity"};
inline const MetricSpec kRotation{"rotation_error_deg", kLower, "deg", true, "geodesic rotation error, up to symmetry"};
inline const MetricSpec kTranslation{"translation_error_m", kLower, "m", true, "translation error"};
inline const MetricSpec kAdd{"add_m", kLower, "m", true, "ADD: mean model point distance"};
inline const MetricSpec kAdds{"adds_m", kLower, "m", true, "ADD-S: mean nearest model point distance"};
inline const MetricSpec kAddRecall{"add_recall", kHigher, "", true, "fraction with ADD < 0.1 diameter (BOP)"};
inline const MetricSpec kRandomSuccess{"random_success_rate", kHigher, "", true,
                                       "success rate over the scenario's random_poses (its own seed)"};
inline const MetricSpec kRandomRotation{"random_rotation_error_deg", kLower, "deg", true,
                                        "median rotation error over the random poses"};
inline const MetricSpec kRandomTranslation{"random_translation_error_m", kLower, "m", true,
                                           "median translation error over the random poses"};

}  // namespace kinsim::harness
