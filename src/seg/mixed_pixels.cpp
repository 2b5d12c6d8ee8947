#include "trussseg/seg/mixed_pixels.hpp"

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include "trussseg/core/error.hpp"

namespace trussseg {

std::vector<std::uint8_t> find_mixed_pixels(std::span<const Eigen::Vector3f> points, int width, int height,
                                            const MixedPixelConfig& config) {
  if (width < 0 || height < 0 || std::size_t(width) * std::size_t(height) != points.size())
    throw InputError("mixed pixels: " + std::to_string(points.size()) + " points are not a " + std::to_string(width) +
                     " x " + std::to_string(height) + " range image");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Ranges in an image padded by two NaN pixels on every side (a pixel's test reaches two steps
  // out): a neighbour outside the image reads NaN, as a no-return one does, so the inner loop
  // needs no bounds test (those tests were most of this filter's instructions).
  constexpr int kPad = 2;
  const std::size_t pw = std::size_t(width) + 2 * kPad;
  std::vector<float> range(pw * (std::size_t(height) + 2 * kPad), nan);
  for (int row = 0; row < height; ++row)
    for (int col = 0; col < width; ++col) {
      const Eigen::Vector3f& p = points[std::size_t(row) * std::size_t(width) + std::size_t(col)];
      range[std::size_t(row + kPad) * pw + std::size_t(col + kPad)] = p.allFinite() ? p.norm() : nan;
    }
  std::vector<std::uint8_t> mixed(points.size(), 0);
  // Flat side: the step from the neighbour outward is small against the step at the pixel, or
  // there is nothing beyond it to step to (NaN compares false).
  auto flat = [&](float outer, float neighbour, float step) {
    return !(std::abs(outer - neighbour) >= config.flat_ratio * step);
  };
  for (int row = 0; row < height; ++row) {
    const float* line = range.data() + std::size_t(row + kPad) * pw + kPad;
    for (int col = 0; col < width; ++col) {
      const std::size_t i = std::size_t(row) * std::size_t(width) + std::size_t(col);
      const float* at = line + col;
      const float r = *at;
      if (!std::isfinite(r)) continue;
      const float threshold = config.min_step + config.range_step * r;
      // Along the row (one pixel apart), then along the column (one padded row apart).
      for (const std::ptrdiff_t step : {std::ptrdiff_t(1), std::ptrdiff_t(pw)}) {
        const float a = at[-step], b = at[step];
        // NaN neighbours fail every comparison: no step to be between.
        const float da = r - a, db = b - r;
        if (!(std::abs(da) > threshold && std::abs(db) > threshold && da * db > 0)) continue;
        if (!(std::abs(b - a) <= config.max_gap)) continue;
        if (!flat(at[-2 * step], a, std::abs(da)) || !flat(at[2 * step], b, std::abs(db))) continue;
        mixed[i] = 1;
        break;
      }
    }
  }
  return mixed;
}

}  // namespace trussseg
