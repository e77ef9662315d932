#include "algorithms/calib/calib.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "algorithms/opencv_cpu.h"
#include "core/check.h"

namespace kinsim::algorithms {

std::vector<ParamField> CalibOptions::Fields() {
  return {{"blocks_x", &blocks_x, "blocks across the image, at most its width (1 with blocks_y 1: a global fit)", AtLeast(1)},
          {"blocks_y", &blocks_y, "blocks down the image, at most its height", AtLeast(1)},
          {"degree", EnumRef{&degree, {{"linear", 1}, {"quadratic", 2}}}, "the bias polynomial in the measured depth"},
          {"overlap_px", &overlap_px, "a block's fit also takes the samples this far outside it (px)", AtLeast(0)},
          {"min_samples", &min_samples, "a block with fewer samples borrows its neighbours' (or gets no correction)", AtLeast(3)},
          {"borrow_rings", &borrow_rings, "rings of neighbouring blocks a block short of samples may borrow from", AtLeast(0)},
          {"min_span_m", &min_span_m, "... or whose measured depths span less than this (m)", AtLeast(0)}};
}

void CalibOptions::Check() const {}

namespace {

/// For each pixel coordinate 0..size-1, the first and last of `blocks` equal blocks whose range,
/// widened by `overlap` on both sides, holds it (block k holds x with floor(x * blocks / size) = k).
std::vector<std::array<int, 2>> BlocksOf(int size, int blocks, int overlap) {
  std::vector<std::array<int, 2>> out(size, {blocks, -1});
  for (int k = 0; k < blocks; ++k) {
    // The first x with floor(x * blocks / size) >= k is ceil(k * size / blocks).
    const int begin = static_cast<int>((static_cast<long>(k) * size + blocks - 1) / blocks);
    const int end = static_cast<int>((static_cast<long>(k + 1) * size + blocks - 1) / blocks);  // exclusive
    for (int x = std::max(0, begin - overlap); x < std::min(size, end + overlap); ++x)
      out[x] = {std::min(out[x][0], k), std::max(out[x][1], k)};
  }
  return out;
}

}  // namespace

DepthCalibration::DepthCalibration(int width, int height, const CalibOptions& options)
    : width_(width), height_(height), o_(options) {
  KINSIM_THROW_UNLESS(width > 0 && height > 0 && o_.blocks_x >= 1 && o_.blocks_y >= 1 && o_.blocks_x <= width &&
                          o_.blocks_y <= height,
                      "depth calibration: ", o_.blocks_x, " x ", o_.blocks_y, " blocks on a ", width, " x ", height, " image");
  KINSIM_THROW_UNLESS((o_.degree == 1 || o_.degree == 2) && o_.overlap_px >= 0 && o_.min_samples >= 3 &&
                          o_.borrow_rings >= 0 && o_.min_span_m >= 0,
                      "depth calibration: degree ", o_.degree, ", overlap ", o_.overlap_px, " px, ", o_.min_samples,
                      " samples per block, ", o_.borrow_rings, " rings to borrow from, a span of ", o_.min_span_m, " m");
  sums_.resize(static_cast<size_t>(o_.blocks_x) * o_.blocks_y);
  blocks_of_u_ = BlocksOf(width, o_.blocks_x, o_.overlap_px);
  blocks_of_v_ = BlocksOf(height, o_.blocks_y, o_.overlap_px);
}

void DepthCalibration::Add(const Image<float>& measured, const Image<float>& truth) {
  KINSIM_THROW_UNLESS(measured.width() == width_ && measured.height() == height_ && truth.width() == width_ &&
                          truth.height() == height_,
                      "depth calibration: a ", measured.width(), " x ", measured.height(), " capture for a ", width_, " x ",
                      height_, " sensor");
  for (int v = 0; v < height_; ++v)
    for (int u = 0; u < width_; ++u) {
      const double z = measured(u, v), t = truth(u, v);
      if (z > 0 && t > 0) Accumulate(u, v, z, t);
    }
}

void DepthCalibration::AddSample(int u, int v, double z, double t, double weight) {
  KINSIM_THROW_UNLESS(u >= 0 && v >= 0 && u < width_ && v < height_ && z > 0 && t > 0 && weight > 0 && std::isfinite(weight),
                      "depth calibration: sample (", u, ", ", v, ") of ", z, " m against ", t, " m, weight ", weight,
                      ", on a ", width_, " x ", height_, " sensor");
  Accumulate(u, v, z, t, weight);
}

void DepthCalibration::Accumulate(int u, int v, double z, double t, double w) {
  const double z2 = z * z, e = z - t;
  const auto [by0, by1] = blocks_of_v_[v];
  const auto [bx0, bx1] = blocks_of_u_[u];
  for (int by = by0; by <= by1; ++by)
    for (int bx = bx0; bx <= bx1; ++bx) {
      Sums& s = sums_[static_cast<size_t>(by) * o_.blocks_x + bx];
      // w = 1 (the wall fits) leaves every sum as it was unweighted: x * 1.0 == x.
      s.ata[0] += w * (z2 * z2), s.ata[1] += w * (z2 * z), s.ata[2] += w * z2, s.ata[3] += w * z2, s.ata[4] += w * z,
          s.ata[5] += w;
      s.atb[0] += w * (z2 * e), s.atb[1] += w * (z * e), s.atb[2] += w * e;
      s.z_min = std::min(s.z_min, z), s.z_max = std::max(s.z_max, z);
      ++s.n;
    }
  ++samples_;
}

void DepthCalibration::Sums::operator+=(const Sums& o) {
  for (size_t i = 0; i < ata.size(); ++i) ata[i] += o.ata[i];
  for (size_t i = 0; i < atb.size(); ++i) atb[i] += o.atb[i];
  z_min = std::min(z_min, o.z_min), z_max = std::max(z_max, o.z_max);
  n += o.n;
}

void DepthCalibration::Fit() {
  // Each block's coefficients, then per pixel by bilinear interpolation between block centres.
  std::vector<Eigen::Vector3d> coef(sums_.size(), Eigen::Vector3d::Zero());
  // The measured depths each block's fit spans: the correction holds its value beyond them
  // rather than extrapolate the polynomial (a block seen only far away, at the image's edge).
  std::vector<Eigen::Vector2d> span(sums_.size(), Eigen::Vector2d(1e30, 0));  // empty: no data
  for (size_t k = 0; k < sums_.size(); ++k) {
    Sums s = sums_[k];
    const int bx = static_cast<int>(k % o_.blocks_x), by = static_cast<int>(k / o_.blocks_x);
    const auto short_of_data = [&] { return s.n < static_cast<size_t>(o_.min_samples) || s.z_max - s.z_min < o_.min_span_m; };
    for (int ring = 1; ring <= o_.borrow_rings && short_of_data(); ++ring)
      for (int y = by - ring; y <= by + ring; ++y)
        for (int x = bx - ring; x <= bx + ring; ++x)
          if (std::max(std::abs(x - bx), std::abs(y - by)) == ring && x >= 0 && y >= 0 && x < o_.blocks_x && y < o_.blocks_y)
            s += sums_[static_cast<size_t>(y) * o_.blocks_x + x];
    if (s.n < static_cast<size_t>(o_.min_samples)) continue;
    span[k] = {s.z_min, s.z_max};
    Eigen::Matrix3d m;
    m << s.ata[0], s.ata[1], s.ata[2], s.ata[1], s.ata[3], s.ata[4], s.ata[2], s.ata[4], s.ata[5];
    const Eigen::Vector3d rhs(s.atb[0], s.atb[1], s.atb[2]);
    if (o_.degree == 2 && s.z_max - s.z_min > 0.5) {  // depths spread enough for a quadratic
      coef[k] = m.ldlt().solve(rhs);
    } else if (s.z_max - s.z_min > 0.1) {  // a line
      coef[k].tail<2>() = m.bottomRightCorner<2, 2>().ldlt().solve(rhs.tail<2>());
    } else {
      coef[k][2] = rhs[2] / s.ata[5];
    }
    if (!coef[k].allFinite()) coef[k].setZero();
  }
  a_ = Image<float>(width_, height_), b_ = Image<float>(width_, height_), c_ = Image<float>(width_, height_);
  lo_ = Image<float>(width_, height_), hi_ = Image<float>(width_, height_);
  const double bw = static_cast<double>(width_) / o_.blocks_x, bh = static_cast<double>(height_) / o_.blocks_y;
  for (int v = 0; v < height_; ++v) {
    const double gy = std::clamp((v + 0.5) / bh - 0.5, 0.0, o_.blocks_y - 1.0);
    const int y0 = std::min(static_cast<int>(gy), o_.blocks_y - 1), y1 = std::min(y0 + 1, o_.blocks_y - 1);
    const double fy = gy - y0;
    for (int u = 0; u < width_; ++u) {
      const double gx = std::clamp((u + 0.5) / bw - 0.5, 0.0, o_.blocks_x - 1.0);
      const int x0 = std::min(static_cast<int>(gx), o_.blocks_x - 1), x1 = std::min(x0 + 1, o_.blocks_x - 1);
      const double fx = gx - x0;
      const auto at = [&](int x, int y) -> const Eigen::Vector3d& { return coef[static_cast<size_t>(y) * o_.blocks_x + x]; };
      const Eigen::Vector3d k = (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x1, y0)) + fy * ((1 - fx) * at(x0, y1) + fx * at(x1, y1));
      a_(u, v) = static_cast<float>(k[0]), b_(u, v) = static_cast<float>(k[1]), c_(u, v) = static_cast<float>(k[2]);
      // The span: the widest of the four blocks' with data (none: no limit).
      double lo = 1e30, hi = 0;
      for (const auto& [x, y] : {std::pair{x0, y0}, {x1, y0}, {x0, y1}, {x1, y1}}) {
        const Eigen::Vector2d& r = span[static_cast<size_t>(y) * o_.blocks_x + x];
        lo = std::min(lo, r[0]), hi = std::max(hi, r[1]);
      }
      if (lo > hi) lo = 0, hi = 1e30;
      lo_(u, v) = static_cast<float>(lo), hi_(u, v) = static_cast<float>(hi);
    }
  }
}

void DepthCalibration::Apply(Image<float>* depth) const {
  if (!fitted()) return;
  KINSIM_THROW_UNLESS(depth->width() == width_ && depth->height() == height_, "depth calibration: a ", depth->width(), " x ",
                      depth->height(), " frame for a ", width_, " x ", height_, " sensor");
  float* __restrict z = depth->data();
  const float* __restrict a = a_.data();
  const float* __restrict b = b_.data();
  const float* __restrict c = c_.data();
  const float* __restrict lo = lo_.data();
  const float* __restrict hi = hi_.data();
  const size_t n = depth->size();
  for (size_t i = 0; i < n; ++i) {
    const float zc = std::min(std::max(z[i], lo[i]), hi[i]);
    const float e = (a[i] * zc + b[i]) * zc + c[i];
    z[i] = z[i] > 0.f ? z[i] - e : 0.f;
  }
}

std::vector<Eigen::Vector2f> FindBoardCorners(const Image<Rgb8>& rgb, const Checkerboard& board) {
  if (rgb.empty()) return {};
  cv::Mat gray;
  cv::cvtColor(RgbMat(rgb), gray, cv::COLOR_RGB2GRAY);
  std::vector<cv::Point2f> found;
  const cv::Size inner(board.cols - 1, board.rows - 1);
  const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK;
  if (!cv::findChessboardCorners(gray, inner, found, flags)) {
    // A far board's squares are too few pixels for the quad search: look again at twice the
    // size (pixel centres: x = (x2 - 0.5) / 2), then refine in the image itself.
    cv::Mat twice;
    cv::resize(gray, twice, {}, 2.0, 2.0, cv::INTER_LINEAR);
    if (!cv::findChessboardCorners(twice, inner, found, flags)) return {};
    for (cv::Point2f& p : found) p = {(p.x - 0.5f) / 2.f, (p.y - 0.5f) / 2.f};
  }
  // The refinement window stays inside a square: half its side, up to 5 px.
  float side = 1e9f;
  for (int j = 0; j < inner.height; ++j)
    for (int i = 0; i + 1 < inner.width; ++i) {
      const cv::Point2f d = found[j * inner.width + i + 1] - found[j * inner.width + i];
      side = std::min(side, std::sqrt(d.dot(d)));
    }
  const int win = std::clamp(static_cast<int>(side / 2) - 1, 2, 5);
  cv::cornerSubPix(gray, found, {win, win}, {-1, -1},
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01));
  std::vector<Eigen::Vector2f> out;
  out.reserve(found.size());
  for (const auto& p : found) out.emplace_back(p.x, p.y);
  return out;
}

namespace {

struct NoOptions {
  std::vector<ParamField> Fields() { return {}; }
  void Check() const {}
};

/// No correction: the device's depth as it comes.
class NoCalibration final : public DepthCalibrator {
 public:
  explicit NoCalibration(const NoOptions&) {}
  DepthCalibration Fit(int, int, const std::vector<DepthCapture>&) override { return {}; }
};

class BlockCalibration final : public DepthCalibrator {
 public:
  explicit BlockCalibration(const CalibOptions& o) : o_(o) {}
  DepthCalibration Fit(int width, int height, const std::vector<DepthCapture>& captures) override {
    if (width <= 0 || height <= 0 || captures.empty()) return {};  // nothing to fit: the identity
    DepthCalibration calibration(width, height, o_);
    for (const DepthCapture& c : captures) calibration.Add(*c.measured, *c.truth);
    calibration.Fit();
    return calibration;
  }

 private:
  CalibOptions o_;
};

struct BoardCalibOptions : CalibOptions {
  enum Sampling { kCorners = 0, kSquares = 1 };
  int sampling = kCorners;
  int window_px = 12;
  bool weighted = true;

  BoardCalibOptions() { min_samples = 250, borrow_rings = 3, min_span_m = 2.0; }
  std::vector<ParamField> Fields() {
    std::vector<ParamField> f = CalibOptions::Fields();
    f.push_back({"sampling", EnumRef{&sampling, {{"corners", kCorners}, {"squares", kSquares}}},
                 "the depth pixels taken: a window around each inner corner (the seed's), or every one on the board's "
                 "squares (its printed pattern, inside the white margin)"});
    f.push_back({"window_px", &window_px, "half size of the window of depth pixels taken around each corner (px)", In(0, 16)});
    f.push_back({"weighted", &weighted,
                 "weight each sample by 1 / sigma_z^2 (Nguyen et al.'s axial noise at its depth): far views are noisier", {}});
    return f;
  }
};

/// Seed 001's procedure (Sec. 3.1): in each view the board's inner corners are found in the RGB
/// image and its pose by solvePnP (planar, IPPE); each corner, carried into the depth camera
/// through the device's extrinsics, lands on a depth pixel, and the depth pixels of a small
/// window around it are samples of measured depth against the depth of the board's plane
/// along their rays (z_d against z_c, Fig. 7). With `sampling: squares` every depth pixel whose
/// ray meets the board's plane within its squares is a sample. The blocks are fitted as the
/// wall variants'.
class BoardCalibration final : public DepthCalibrator {
 public:
  explicit BoardCalibration(const BoardCalibOptions& o) : o_(o) { PinOpenCvCpu(); }

  void AddView(const RgbdFrame& frame, const Checkerboard& board) override {
    const std::vector<Eigen::Vector2f> corners = FindBoardCorners(frame.rgb, board);
    if (corners.empty()) return;
    const PinholeCamera& d = frame.depth_camera;
    if (!calibration_) {
      calibration_.emplace(d.width, d.height, o_);
    }
    std::vector<cv::Point3f> object;
    for (const Eigen::Vector3d& c : board.InnerCorners())
      object.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z()));
    std::vector<cv::Point2f> image;
    for (const auto& c : corners) image.emplace_back(c.x(), c.y());
    const PinholeCamera& k = frame.rgb_camera;
    const cv::Matx33d camera(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    cv::Vec3d rvec, tvec;
    if (!cv::solvePnP(object, image, camera, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE)) return;
    cv::Matx33d r;
    cv::Rodrigues(rvec, r);
    Eigen::Isometry3d rgb_from_board = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) rgb_from_board.linear()(i, j) = r(i, j);
      rgb_from_board.translation()[i] = tvec[i];
    }
    // The corners may come in reverse order: the plane and the corners' set are the same.
    const Eigen::Isometry3d depth_from_board = frame.rgb_from_depth.inverse() * rgb_from_board;
    const Eigen::Vector3d n = depth_from_board.linear().col(2);
    const double offset = n.dot(depth_from_board.translation());  // n . p = offset on the board
    // A sample: pixel (u, v), whose ray (u - cx) / fx, (v - cy) / fy, 1 has `along` = n . ray,
    // against the plane's depth offset / along, or none.
    const auto sample = [&](int u, int v, double along) {
      const float z = frame.depth_m(u, v);
      if (z <= 0 || along <= 1e-6) return;
      // sigma_z = 1.2 mm + 1.9 mm/m^2 (z - 0.4)^2 (Nguyen et al. 2012), the board's pose
      // from its corners degrading alike with distance.
      const double sigma = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
      calibration_->AddSample(u, v, z, offset / along, o_.weighted ? 1e-6 / (sigma * sigma) : 1.0);
    };
    const auto ray = [&](int u, int v) { return Eigen::Vector3d((u - d.cx) / d.fx, (v - d.cy) / d.fy, 1.0); };
    if (o_.sampling == BoardCalibOptions::kSquares) {
      // The squares' extent in the board's frame, and the depth pixels it covers.
      const double hx = 0.5 * board.cols * board.square_m, hy = 0.5 * board.rows * board.square_m;
      Eigen::Vector2d lo(d.width, d.height), hi(-1, -1);
      for (const auto& [x, y] : {std::pair{-hx, -hy}, {hx, -hy}, {-hx, hy}, {hx, hy}}) {
        const Eigen::Vector3d p = depth_from_board * Eigen::Vector3d(x, y, 0);
        if (p.z() <= 0) return;  // the board reaches behind the camera: not a usable view
        lo = lo.cwiseMin(d.Project(p)), hi = hi.cwiseMax(d.Project(p));
      }
      const int u0 = std::max(0, static_cast<int>(std::floor(lo.x()))), u1 = std::min(d.width - 1, static_cast<int>(std::ceil(hi.x())));
      const int v0 = std::max(0, static_cast<int>(std::floor(lo.y()))), v1 = std::min(d.height - 1, static_cast<int>(std::ceil(hi.y())));
      const Eigen::Matrix3d board_from_depth = depth_from_board.linear().transpose();
      const Eigen::Vector3d origin = board_from_depth * -depth_from_board.translation();  // the camera, board frame
      for (int v = v0; v <= v1; ++v)
        for (int u = u0; u <= u1; ++u) {
          const Eigen::Vector3d r = ray(u, v);
          const double along = n.dot(r);
          if (along <= 1e-6) continue;
          const Eigen::Vector3d q = origin + board_from_depth * (offset / along * r);  // where the ray meets the board
          if (std::abs(q.x()) <= hx && std::abs(q.y()) <= hy) sample(u, v, along);
        }
      return;
    }
    const int w = o_.window_px;
    for (const Eigen::Vector3d& c : board.InnerCorners()) {
      const Eigen::Vector3d p = depth_from_board * c;
      if (p.z() <= 0) continue;
      const Eigen::Vector2d px = d.Project(p);
      const int u0 = static_cast<int>(std::lround(px.x())), v0 = static_cast<int>(std::lround(px.y()));
      for (int v = std::max(0, v0 - w); v <= std::min(d.height - 1, v0 + w); ++v)
        for (int u = std::max(0, u0 - w); u <= std::min(d.width - 1, u0 + w); ++u) sample(u, v, n.dot(ray(u, v)));
    }
  }

  DepthCalibration Fit(int width, int height, const std::vector<DepthCapture>&) override {
    if (!calibration_ || width <= 0 || height <= 0) return {};  // no board seen: the identity
    DepthCalibration out = *calibration_;
    out.Fit();
    return out;
  }

 private:
  BoardCalibOptions o_;
  std::optional<DepthCalibration> calibration_;
};

}  // namespace

void RegisterCalib(Registry& registry) {
  AddVariant<DepthCalibrator, NoCalibration>(registry, "calib.none", "no correction: the device's raw depth", NoOptions{});
  CalibOptions global;
  global.blocks_x = global.blocks_y = 1;
  global.overlap_px = 0;
  global.degree = 1;
  AddVariant<DepthCalibrator, BlockCalibration>(registry, "calib.global_linear",
                                                "one linear function of the measured depth over the whole image (Fig. 7b)",
                                                global);
  global.degree = 2;
  AddVariant<DepthCalibrator, BlockCalibration>(registry, "calib.global_quadratic",
                                                "one quadratic of the measured depth over the whole image (Fig. 7c)", global);
  AddVariant<DepthCalibrator, BlockCalibration>(
      registry, "calib.regional_quadratic",
      "a quadratic per block of 20 x 15, each fitted with 16 px of its neighbours, interpolated (seed 001, Fig. 7d)",
      CalibOptions{});
  AddVariant<DepthCalibrator, BoardCalibration>(
      registry, "calib.regional_quadratic_checkerboard",
      "as calib.regional_quadratic, fitted on the device's own views of a checkerboard: corners by OpenCV, the board's "
      "pose by solvePnP, the depth pixels around each corner against the board's plane (seed 001, Sec. 3.1)",
      BoardCalibOptions{});
  BoardCalibOptions squares;
  squares.sampling = BoardCalibOptions::kSquares;
  AddVariant<DepthCalibrator, BoardCalibration>(
      registry, "calib.regional_quadratic_checkerboard.squares",
      "as calib.regional_quadratic_checkerboard, with every depth pixel on the board's squares against the board plane's "
      "depth along its ray, not only those around its corners",
      squares);
}

}  // namespace kinsim::algorithms
