#include "trussseg/seg/range_smoothing.hpp"

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include "trussseg/core/error.hpp"

namespace trussseg {

std::vector<Eigen::Vector3f> smooth_ranges(std::span<const Eigen::Vector3f> points, int width, int height,
                                           std::span<const std::uint8_t> excluded, const RangeSmoothingConfig& config) {
  if (width < 0 || height < 0 || std::size_t(width) * std::size_t(height) != points.size())
    throw InputError("range smoothing: " + std::to_string(points.size()) + " points are not a " +
                     std::to_string(width) + " x " + std::to_string(height) + " range image");
  if (!excluded.empty() && excluded.size() != points.size())
    throw InputError("range smoothing: mask size differs from the point count");
  if (config.window < 0 || config.window > 8)
    throw InputError("range smoothing: window must be in [0, 8], got " + std::to_string(config.window));
  std::vector<Eigen::Vector3f> out(points.begin(), points.end());
  const int pad = config.window;
  if (pad == 0 || points.empty()) return out;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Ranges in an image padded by `pad` NaN pixels on every side: a pair member outside the image
  // reads NaN, as a no-return or excluded one does, and NaN fails the pair test.
  const std::size_t pw = std::size_t(width) + 2 * std::size_t(pad);
  std::vector<float> range(pw * (std::size_t(height) + 2 * std::size_t(pad)), nan);
  for (int row = 0; row < height; ++row)
    for (int col = 0; col < width; ++col) {
      const std::size_t i = std::size_t(row) * std::size_t(width) + std::size_t(col);
      const Eigen::Vector3f& p = points[i];
      if (p.allFinite() && (excluded.empty() || !excluded[i]))
        range[std::size_t(row + pad) * pw + std::size_t(col + pad)] = p.norm();
    }
  // One offset of each symmetric pair: the half of the window after the centre in row-major order.
  std::vector<std::ptrdiff_t> offsets;
  for (int dr = 0; dr <= pad; ++dr)
    for (int dc = -pad; dc <= pad; ++dc)
      if (dr > 0 || dc > 0) offsets.push_back(std::ptrdiff_t(dr) * std::ptrdiff_t(pw) + dc);
  for (int row = 0; row < height; ++row) {
    const float* line = range.data() + std::size_t(row + pad) * pw + std::size_t(pad);
    for (int col = 0; col < width; ++col) {
      const float* at = line + col;
      const float r = *at;
      if (!std::isfinite(r) || !(r > 0)) continue;
      const float tol = config.tolerance + config.range_tolerance * r;
      float sum = r;
      int n = 1;
      for (const std::ptrdiff_t o : offsets) {
        const float pair = at[o] + at[-o];
        if (std::abs(pair - 2 * r) <= tol) sum += pair, n += 2;  // NaN fails
      }
      if (n == 1) continue;
      const std::size_t i = std::size_t(row) * std::size_t(width) + std::size_t(col);
      out[i] = points[i] * (sum / float(n) / r);
    }
  }
  return out;
}

}  // namespace trussseg
