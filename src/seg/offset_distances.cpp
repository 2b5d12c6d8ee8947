#include "offset_distances.hpp"

#include "vector_clones.hpp"

namespace trussseg::detail {

TRUSSSEG_VECTOR_CLONES void offset_distances(const float* __restrict x, const float* __restrict y,
                                             const float* __restrict z, std::ptrdiff_t offset, std::size_t n,
                                             float* __restrict d) {
  for (std::size_t i = 0; i < n; ++i) {
    const float dx = x[std::ptrdiff_t(i) + offset] - x[i], dy = y[std::ptrdiff_t(i) + offset] - y[i],
                dz = z[std::ptrdiff_t(i) + offset] - z[i];
    d[i] = dx * dx + dy * dy + dz * dz;
  }
}

}  // namespace trussseg::detail
