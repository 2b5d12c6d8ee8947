#include "trussseg/seg/mixed_pixels.hpp"

#include <cmath>
#include <cstddef>
#include <string>

#include "padded_ranges.hpp"
#include "trussseg/core/error.hpp"
#include "vector_clones.hpp"

namespace trussseg {
namespace {

/// The test of one side pair (the neighbours `step` before and after the pixel at `at`): a
/// pixel between two steps of the same sign, each above `threshold`, across a gap no wider than
/// max_gap, and flat beyond on both sides (the step from the neighbour outward small against the
/// step at the pixel, or nothing beyond it to step to). NaN neighbours fail every comparison
/// but the flatness one, whose negation they pass. Branch-free (& on the booleans).
[[gnu::always_inline]] inline bool between_steps(const float* at, std::ptrdiff_t step, float threshold,
                                                 const MixedPixelConfig& c) {
  const float r = *at, a = at[-step], b = at[step];
  const float da = r - a, db = b - r;
  const bool steps = (std::abs(da) > threshold) & (std::abs(db) > threshold) & (da * db > 0);
  const bool narrow = std::abs(b - a) <= c.max_gap;
  const bool flat_before = !(std::abs(at[-2 * step] - a) >= c.flat_ratio * std::abs(da));
  const bool flat_after = !(std::abs(at[2 * step] - b) >= c.flat_ratio * std::abs(db));
  return steps & narrow & flat_before & flat_after;
}

/// One row of the padded range image (pw: its row stride): 1 where the pixel is mixed, along the
/// row (one pixel apart) or along the column (one padded row apart). A NaN pixel (no return)
/// fails the step tests through its NaN threshold. In the widest vector lanes the processor has.
TRUSSSEG_VECTOR_CLONES void mixed_in_row(const float* line, std::size_t cols, std::ptrdiff_t pw,
                                         const MixedPixelConfig c, std::uint8_t* __restrict out) {
  for (std::size_t col = 0; col < cols; ++col) {
    const float* at = line + col;
    const float threshold = c.min_step + c.range_step * *at;
    out[col] = between_steps(at, 1, threshold, c) | between_steps(at, pw, threshold, c);
  }
}

}  // namespace

std::vector<std::uint8_t> find_mixed_pixels(std::span<const Eigen::Vector3f> points, int width, int height,
                                            const MixedPixelConfig& config) {
  if (width < 0 || height < 0 || std::size_t(width) * std::size_t(height) != points.size())
    throw InputError("mixed pixels: " + std::to_string(points.size()) + " points are not a " + std::to_string(width) +
                     " x " + std::to_string(height) + " range image");
  // Ranges in an image padded by two NaN pixels on every side (a pixel's test reaches two steps
  // out): a neighbour outside the image reads NaN, as a no-return one does, so the inner loop
  // needs no bounds test (those tests were most of this filter's instructions).
  constexpr int kPad = 2;
  const std::size_t pw = std::size_t(width) + 2 * kPad;
  const std::vector<float> range = detail::padded_ranges(points, width, height, kPad, {});
  std::vector<std::uint8_t> mixed(points.size(), 0);
  for (int row = 0; row < height; ++row)
    mixed_in_row(range.data() + std::size_t(row + kPad) * pw + kPad, std::size_t(width), std::ptrdiff_t(pw), config,
                 mixed.data() + std::size_t(row) * std::size_t(width));
  return mixed;
}

}  // namespace trussseg
