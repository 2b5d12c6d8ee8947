#include "padded_ranges.hpp"

#include <cmath>
#include <limits>

#include "vector_clones.hpp"

namespace trussseg::detail {
namespace {

/// Finite as Eigen's allFinite(): |c| <= max fails for NaN and infinity. Branch-free.
[[gnu::always_inline]] inline bool finite(float x, float y, float z) {
  const float max = std::numeric_limits<float>::max();
  return (std::abs(x) <= max) & (std::abs(y) <= max) & (std::abs(z) <= max);
}

/// One row: n points (xyz: their coordinates in a row), their excluded flags (null: none), into
/// out.
TRUSSSEG_VECTOR_CLONES void row_ranges(const float* __restrict xyz, std::size_t n,
                                       const std::uint8_t* __restrict excluded, float* __restrict out) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < n; ++i) {
    const float x = xyz[3 * i], y = xyz[3 * i + 1], z = xyz[3 * i + 2];
    const bool kept = finite(x, y, z) & (excluded == nullptr || excluded[i] == 0);
    out[i] = kept ? std::sqrt(x * x + (y * y + z * z)) : nan;
  }
}

}  // namespace

TRUSSSEG_VECTOR_CLONES void row_coordinates(const float* __restrict xyz, std::size_t n,
                                            const std::uint8_t* __restrict mask, std::int32_t first,
                                            float* __restrict x, float* __restrict y, float* __restrict z,
                                            std::int32_t* __restrict id) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < n; ++i) {
    const float px = xyz[3 * i], py = xyz[3 * i + 1], pz = xyz[3 * i + 2];
    const bool kept = finite(px, py, pz) & (mask == nullptr || mask[i] != 0);
    x[i] = kept ? px : nan, y[i] = kept ? py : nan, z[i] = kept ? pz : nan;
    id[i] = kept ? first + std::int32_t(i) : -1;
  }
}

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
