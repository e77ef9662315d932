// Colour segmentation of registered depth (seed 003): CIE Lab distance or a hue window.
#include "algorithms/colorseg/colorseg.h"

#include <cmath>
#include <unordered_map>

#include <opencv2/imgproc.hpp>

#include "algorithms/opencv_cpu.h"

namespace kinsim::algorithms {

std::vector<ParamField> ColorSegOptions::Fields() {
  return {{"max_delta_e", &max_delta_e, "lab: largest CIE76 distance to the reference", Above(0)},
          {"max_hue_deg", &max_hue_deg, "hsv: largest hue difference (deg)", InOpenClosed(0, 180)},
          {"min_saturation", &min_saturation, "hsv: less saturated pixels never match", In(0, 255)},
          {"outlier_radius_m", &outlier_radius_m, "radius outlier removal neighbourhood (m)", Above(0)},
          {"min_neighbours", &min_neighbours, "points with fewer matching neighbours are dropped", AtLeast(0)},
          {"space", EnumRef{&space, {{"lab", 0}, {"hsv", 1}}}, "the colour space: CIE Lab (distance) or HSV (hue)"}};
}

void ColorSegOptions::Check() const {}

namespace {

class ColorThreshold final : public ColorSegmenter {
 public:
  explicit ColorThreshold(const ColorSegOptions& o) : o_(o) { PinOpenCvCpu(); }

  ColorSegResult Segment(const RgbdFrame& frame, const Rgb8& reference) override {
    ColorSegResult result;
    if (frame.rgb.empty() || frame.depth_m.empty()) return result;
    // The colour image and the reference in the chosen space (Lab: L 0..100, a, b; HSV: H 0..360).
    cv::Mat rgb(frame.rgb.height(), frame.rgb.width(), CV_8UC3, const_cast<Rgb8*>(frame.rgb.data()));
    rgb.convertTo(float_rgb_, CV_32FC3, 1.0 / 255);
    cv::Mat ref(1, 1, CV_8UC3, cv::Scalar(reference.r, reference.g, reference.b)), ref_float, ref_conv;
    ref.convertTo(ref_float, CV_32FC3, 1.0 / 255);
    const int code = o_.space == 0 ? cv::COLOR_RGB2Lab : cv::COLOR_RGB2HSV;
    cv::cvtColor(float_rgb_, converted_, code);
    cv::cvtColor(ref_float, ref_conv, code);
    const cv::Vec3f r = ref_conv.at<cv::Vec3f>(0, 0);
    const float max_e2 = static_cast<float>(o_.max_delta_e * o_.max_delta_e);
    const float min_s = static_cast<float>(o_.min_saturation / 255.0);
    // Matching depth pixels, through the registration into the colour camera.
    const PinholeCamera& dc = frame.depth_camera;
    const PinholeCamera& rc = frame.rgb_camera;
    const Eigen::Matrix3f R = frame.rgb_from_depth.linear().cast<float>();
    const Eigen::Vector3f t = frame.rgb_from_depth.translation().cast<float>();
    points_.clear();
    pixels_.clear();
    for (int v = 0; v < frame.depth_m.height(); ++v) {
      const float* row = frame.depth_m.row(v);
      for (int u = 0; u < frame.depth_m.width(); ++u) {
        if (!(row[u] > 0)) continue;
        const Eigen::Vector3f p = dc.Unproject(u, v, row[u]);
        const Eigen::Vector3f q = R * p + t;
        if (q.z() <= 0) continue;
        const int x = static_cast<int>(std::lround(rc.fx * q.x() / q.z() + rc.cx));
        const int y = static_cast<int>(std::lround(rc.fy * q.y() / q.z() + rc.cy));
        if (x < 0 || y < 0 || x >= converted_.cols || y >= converted_.rows) continue;
        const cv::Vec3f c = converted_.at<cv::Vec3f>(y, x);
        bool match;
        if (o_.space == 0) {
          const cv::Vec3f d = c - r;
          match = d.dot(d) <= max_e2;
        } else {
          const float dh = std::abs(std::remainder(c[0] - r[0], 360.0f));
          match = c[1] >= min_s && dh <= o_.max_hue_deg;
        }
        if (!match) continue;
        points_.push_back(p);
        pixels_.push_back(v * frame.depth_m.width() + u);
      }
    }
    // Radius outlier removal on a hash grid of radius-sized cells.
    const float radius = static_cast<float>(o_.outlier_radius_m), r2 = radius * radius;
    const auto key = [&](int x, int y, int z) {
      return (static_cast<uint64_t>(x + (1 << 20)) << 42) | (static_cast<uint64_t>(y + (1 << 20)) << 21) |
             static_cast<uint64_t>(z + (1 << 20));
    };
    const auto cell = [&](float c) { return static_cast<int>(std::floor(c / radius)); };
    std::unordered_map<uint64_t, std::vector<int>> grid;
    grid.reserve(points_.size() / 4 + 1);
    for (size_t i = 0; i < points_.size(); ++i)
      grid[key(cell(points_[i].x()), cell(points_[i].y()), cell(points_[i].z()))].push_back(static_cast<int>(i));
    for (size_t i = 0; i < points_.size(); ++i) {
      const Eigen::Vector3f& p = points_[i];
      const int cx = cell(p.x()), cy = cell(p.y()), cz = cell(p.z());
      int neighbours = 0;
      for (int dz = -1; dz <= 1 && neighbours < o_.min_neighbours; ++dz)
        for (int dy = -1; dy <= 1 && neighbours < o_.min_neighbours; ++dy)
          for (int dx = -1; dx <= 1 && neighbours < o_.min_neighbours; ++dx) {
            const auto it = grid.find(key(cx + dx, cy + dy, cz + dz));
            if (it == grid.end()) continue;
            for (int j : it->second)
              if (j != static_cast<int>(i) && (points_[j] - p).squaredNorm() <= r2 && ++neighbours >= o_.min_neighbours)
                break;
          }
      if (neighbours >= o_.min_neighbours) result.pixels.push_back(pixels_[i]);
    }
    return result;
  }

 private:
  ColorSegOptions o_;
  cv::Mat float_rgb_, converted_;
  std::vector<Eigen::Vector3f> points_;
  std::vector<int> pixels_;
};

}  // namespace

void RegisterColorSeg(Registry& registry) {
  AddVariant<ColorSegmenter, ColorThreshold>(
      registry, "colorseg.lab76", "CIE76 distance to the reference colour in Lab, radius outlier removal (seed 003)",
      ColorSegOptions{});
  ColorSegOptions hsv;
  hsv.space = 1;
  AddVariant<ColorSegmenter, ColorThreshold>(registry, "colorseg.hsv",
                                             "hue window with a saturation floor (the seed's HSV comparison)", hsv);
}

}  // namespace kinsim::algorithms
