#include "padded_ranges.hpp"

#include <cmath>
#include <limits>

#include "vector_clones.hpp"

namespace trussseg::detail {
namespace {

/// One row: n points (xyz: their coordinates in a row), their excluded flags (null: none), into
/// out. Finite as Eigen's allFinite() (|c| <= max fails for NaN and infinity), branch-free.
TRUSSSEG_VECTOR_CLONES void row_ranges(const float* __restrict xyz, std::size_t n,
                                       const std::uint8_t* __restrict excluded, float* __restrict out) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), max = std::numeric_limits<float>::max();
  for (std::size_t i = 0; i < n; ++i) {
    const float x = xyz[3 * i], y = xyz[3 * i + 1], z = xyz[3 * i + 2];
    const bool finite = (std::abs(x) <= max) & (std::abs(y) <= max) & (std::abs(z) <= max);
    const bool kept = finite & (excluded == nullptr || excluded[i] == 0);
    out[i] = kept ? std::sqrt(x * x + (y * y + z * z)) : nan;
  }
}

}  // namespace

std::vector<float> padded_ranges(std::span<const Eigen::Vector3f> points, int width, int height, int pad,
                                 std::span<const std::uint8_t> excluded) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "points as one array of coordinates");
  const std::size_t pw = std::size_t(width) + 2 * std::size_t(pad), w = std::size_t(width);
  std::vector<float> range(pw * (std::size_t(height) + 2 * std::size_t(pad)), std::numeric_limits<float>::quiet_NaN());
  for (std::size_t row = 0; row < std::size_t(height); ++row)
    row_ranges(points.data()->data() + 3 * row * w, w, excluded.empty() ? nullptr : excluded.data() + row * w,
               range.data() + (row + std::size_t(pad)) * pw + std::size_t(pad));
  return range;
}

}  // namespace trussseg::detail
