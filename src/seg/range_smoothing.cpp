#include "trussseg/seg/range_smoothing.hpp"

#include <cmath>
#include <cstddef>
#include <string>

#include "padded_ranges.hpp"
#include "trussseg/core/error.hpp"
#include "vector_clones.hpp"

namespace trussseg {
namespace {

/// Adds to each pixel's sum the range pair of its offset `o` and -o where that pair continues a
/// smooth surface through it, and 2 to its count, for one row. Column by column: contiguous loads
/// and branch-free sums that the compiler vectorizes, in the widest lanes the processor has (the
/// thresholds in locals and the sums in arrays of their own, so that no store can alias them).
/// One offset a call: with the loop over offsets inside, GCC jams two offsets into one loop that
/// it then does not vectorize.
TRUSSSEG_VECTOR_CLONES void add_pair(const float* __restrict at, std::ptrdiff_t o, std::size_t cols, float tolerance,
                                     float range_tolerance, float* __restrict sum, float* __restrict count) {
  for (std::size_t col = 0; col < cols; ++col) {
    const float r = at[col], pair = at[std::ptrdiff_t(col) + o] + at[std::ptrdiff_t(col) - o];
    const bool ok = std::abs(pair - 2 * r) <= tolerance + range_tolerance * r;  // NaN fails
    sum[col] += ok ? pair : 0.0f;
    count[col] += ok ? 2.0f : 0.0f;
  }
}

}  // namespace

std::vector<Eigen::Vector3f> smooth_ranges(std::span<const Eigen::Vector3f> points, int width, int height,
                                           std::span<const std::uint8_t> excluded, const RangeSmoothingConfig& config,
                                           int row_step) {
  if (width < 0 || height < 0 || std::size_t(width) * std::size_t(height) != points.size())
    throw InputError("range smoothing: " + std::to_string(points.size()) + " points are not a " +
                     std::to_string(width) + " x " + std::to_string(height) + " range image");
  if (!excluded.empty() && excluded.size() != points.size())
    throw InputError("range smoothing: mask size differs from the point count");
  if (config.window < 0 || config.window > RangeSmoothingConfig::kMaxWindow)
    throw InputError("range smoothing: window must be in [0, " + std::to_string(RangeSmoothingConfig::kMaxWindow) +
                     "], got " + std::to_string(config.window));
  if (row_step < 1) throw InputError("range smoothing: row_step must be >= 1, got " + std::to_string(row_step));
  std::vector<Eigen::Vector3f> out(points.begin(), points.end());
  const int pad = config.window;
  if (pad == 0 || points.empty()) return out;
  // Ranges in an image padded by `pad` NaN pixels on every side: a pair member outside the image
  // reads NaN, as a no-return or excluded one does, and NaN fails the pair test.
  const std::size_t pw = std::size_t(width) + 2 * std::size_t(pad);
  const std::vector<float> range = detail::padded_ranges(points, width, height, pad, excluded);
  // One offset of each symmetric pair: the half of the window after the centre in row-major order.
  std::vector<std::ptrdiff_t> offsets;
  for (int dr = 0; dr <= pad; ++dr)
    for (int dc = -pad; dc <= pad; ++dc)
      if (dr > 0 || dc > 0) offsets.push_back(std::ptrdiff_t(dr) * std::ptrdiff_t(pw) + dc);
  const std::size_t cols = std::size_t(width);
  std::vector<float> sums(2 * cols);
  for (int row = 0; row < height; row += row_step) {
    const float* at = range.data() + std::size_t(row + pad) * pw + std::size_t(pad);
    float* sum = sums.data();
    float* count = sums.data() + cols;
    // The sums run in the same order as a pixel-by-pixel loop would.
    for (std::size_t col = 0; col < cols; ++col) sum[col] = at[col], count[col] = 1;
    for (const std::ptrdiff_t o : offsets) add_pair(at, o, cols, config.tolerance, config.range_tolerance, sum, count);
    for (std::size_t col = 0; col < cols; ++col) {
      const float r = at[col];
      if (!std::isfinite(r) || !(r > 0) || count[col] == 1) continue;
      const std::size_t i = std::size_t(row) * cols + col;
      out[i] = points[i] * (sum[col] / count[col] / r);
    }
  }
  return out;
}

}  // namespace trussseg
