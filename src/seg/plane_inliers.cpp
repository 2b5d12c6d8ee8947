#include "plane_inliers.hpp"

#include <cmath>
#include <cstdint>

#include "vector_clones.hpp"

namespace trussseg::detail {

TRUSSSEG_VECTOR_CLONES std::size_t count_near_plane(const float* x, const float* y, const float* z, std::size_t n,
                                                    float nx, float ny, float nz, float d, float thr) {
  // 32-bit counts, as many a register as floats, a chunk of at most 2^31 points at a time.
  std::size_t score = 0;
  for (std::size_t t0 = 0; t0 < n; t0 += std::size_t(1) << 31) {
    const std::size_t t1 = n - t0 < (std::size_t(1) << 31) ? n : t0 + (std::size_t(1) << 31);
    std::uint32_t part = 0;
    for (std::size_t t = t0; t < t1; ++t) part += std::abs(nx * x[t] + (ny * y[t] + nz * z[t]) + d) <= thr;
    score += part;
  }
  return score;
}

}  // namespace trussseg::detail
