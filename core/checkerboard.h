#pragma once
/// A printed checkerboard's geometry, as its user knows it: `cols` x `rows` squares of
/// `square_m`, in its own frame's z = 0 plane, centred, within a white margin one square wide
/// (OpenCV's detector needs the white border). The first square (most negative x and y) is
/// black. The simulator draws it; calibration finds its inner corners.

#include <vector>

#include <Eigen/Core>

namespace kinsim {

struct Checkerboard {
  int cols = 8;
  int rows = 6;
  double square_m = 0.1;

  /// The (cols - 1) x (rows - 1) inner corners, row by row along +x, rows along +y (m).
  std::vector<Eigen::Vector3d> InnerCorners() const {
    std::vector<Eigen::Vector3d> corners;
    corners.reserve(static_cast<size_t>((cols - 1) * (rows - 1)));
    for (int j = 1; j < rows; ++j)
      for (int i = 1; i < cols; ++i)
        corners.emplace_back((i - 0.5 * cols) * square_m, (j - 0.5 * rows) * square_m, 0.0);
    return corners;
  }
  /// The board's full extent with its margin (m).
  Eigen::Vector2d Size() const { return {(cols + 2) * square_m, (rows + 2) * square_m}; }
};

}  // namespace kinsim
