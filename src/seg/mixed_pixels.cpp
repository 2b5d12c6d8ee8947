#include "trussseg/seg/mixed_pixels.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "trussseg/core/error.hpp"

namespace trussseg {

std::vector<std::uint8_t> find_mixed_pixels(std::span<const Eigen::Vector3f> points, int width, int height,
                                            const MixedPixelConfig& config) {
  if (width < 0 || height < 0 || std::size_t(width) * std::size_t(height) != points.size())
    throw InputError("mixed pixels: " + std::to_string(points.size()) + " points are not a " + std::to_string(width) +
                     " x " + std::to_string(height) + " range image");
  const std::size_t n = points.size();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> range(n);
  for (std::size_t i = 0; i < n; ++i) range[i] = points[i].allFinite() ? points[i].norm() : nan;
  std::vector<std::uint8_t> mixed(n, 0);
  // Range of the pixel k steps from (row, col) along (dr, dc); NaN outside the image or without return.
  auto at = [&](int row, int col) {
    return row < 0 || row >= height || col < 0 || col >= width ? nan : range[std::size_t(row) * std::size_t(width) + std::size_t(col)];
  };
  // Flat side: the step from the neighbour outward is small against the step at the pixel, or
  // there is nothing beyond it to step to (NaN compares false).
  auto flat = [&](float outer, float neighbour, float step) {
    return !(std::abs(outer - neighbour) >= config.flat_ratio * step);
  };
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col) {
      const std::size_t i = std::size_t(row) * std::size_t(width) + std::size_t(col);
      const float r = range[i];
      if (!std::isfinite(r)) continue;
      const float threshold = config.min_step + config.range_step * r;
      for (const auto& [dr, dc] : {std::pair{0, 1}, std::pair{1, 0}}) {
        const float a = at(row - dr, col - dc), b = at(row + dr, col + dc);
        // NaN neighbours fail every comparison: no step to be between.
        const float da = r - a, db = b - r;
        if (!(std::abs(da) > threshold && std::abs(db) > threshold && da * db > 0)) continue;
        if (!(std::abs(b - a) <= config.max_gap)) continue;
        if (!flat(at(row - 2 * dr, col - 2 * dc), a, std::abs(da)) || !flat(at(row + 2 * dr, col + 2 * dc), b, std::abs(db)))
          continue;
        mixed[i] = 1;
        break;
      }
    }
  }
  return mixed;
}

}  // namespace trussseg
