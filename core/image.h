#pragma once
/// A plain row-major image of T: no ownership tricks, no padding, cheap to move.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/check.h"

namespace kinsim {

/// One 8-bit RGB pixel.
struct Rgb8 {
  uint8_t r = 0, g = 0, b = 0;
};

template <typename T>
class Image {
 public:
  Image() = default;
  Image(int width, int height, T fill = T()) : width_(width), height_(height) {
    KINSIM_DEMAND(width >= 0 && height >= 0);
    data_.assign(static_cast<size_t>(width) * height, fill);
  }
  Image(const Image&) = default;
  Image& operator=(const Image&) = default;
  /// A moved-from image is empty (0 x 0), not a size without pixels.
  Image(Image&& other) noexcept
      : width_(std::exchange(other.width_, 0)), height_(std::exchange(other.height_, 0)), data_(std::move(other.data_)) {}
  Image& operator=(Image&& other) noexcept {
    width_ = std::exchange(other.width_, 0);
    height_ = std::exchange(other.height_, 0);
    data_ = std::move(other.data_);
    other.data_.clear();
    return *this;
  }

  int width() const { return width_; }
  int height() const { return height_; }
  size_t size() const { return data_.size(); }
  bool empty() const { return data_.empty(); }

  T& operator()(int u, int v) { return data_[static_cast<size_t>(v) * width_ + u]; }
  const T& operator()(int u, int v) const { return data_[static_cast<size_t>(v) * width_ + u]; }
  T* data() { return data_.data(); }
  const T* data() const { return data_.data(); }
  T* row(int v) { return data_.data() + static_cast<size_t>(v) * width_; }
  const T* row(int v) const { return data_.data() + static_cast<size_t>(v) * width_; }
  void Fill(T value) { std::fill(data_.begin(), data_.end(), value); }

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<T> data_;
};

}  // namespace kinsim
