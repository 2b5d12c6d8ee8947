#include "window_nearest.hpp"

#include <limits>
#include <utility>

#include "vector_clones.hpp"

namespace trussseg::detail {
namespace {

constexpr int kL = kNearestLanes;

// Min and max only, no index per slot: the K smallest distances of each lane kept sorted (an
// insertion network; K a constant, so that it unrolls), then every candidate compared with the
// largest of them. One loop over the lanes per candidate, with nothing else inside: the form
// GCC vectorizes (one pixel a lane), inlined into each clone of nearest_candidates and
// vectorized there for its target (Clang does not clone templates). Compiled without GCC's
// unroll-and-jam (CMakeLists.txt), which fuses two candidates' loops into one it leaves scalar.
template <int K>
[[gnu::always_inline]] inline void nearest(const float* const* dist, std::size_t c, int candidates, float max_d2,
                                           std::uint64_t* mask, std::uint32_t* marked, float* threshold) {
  const float inf = std::numeric_limits<float>::infinity();
  float sorted[K][kL];
  for (int j = 0; j < K; ++j)
    for (int l = 0; l < kL; ++l) sorted[j][l] = inf;
  for (int s = 0; s < candidates; ++s) {
    const float* __restrict d = dist[s] + c;
    for (int l = 0; l < kL; ++l) {
      float v = d[l] <= max_d2 ? d[l] : inf;  // NaN and too far: infinity
      for (int j = 0; j < K; ++j) {
        const float lo = min_value(sorted[j][l], v);
        v = max_value(sorted[j][l], v);
        sorted[j][l] = lo;
      }
    }
  }
  float t[kL];
  std::uint32_t m[2][kL], n[kL];  // 32-bit halves of the mask: lanes as wide as the distances
  for (int l = 0; l < kL; ++l) t[l] = sorted[K - 1][l], m[0][l] = m[1][l] = 0, n[l] = 0;
  for (int s = 0; s < candidates; ++s) {
    const float* __restrict d = dist[s] + c;
    const std::uint32_t bit = std::uint32_t(1) << (s & 31);
    std::uint32_t* __restrict half = m[s >> 5];
#pragma GCC unroll 1  // unrolled, the lanes were left to the outer loop, which does not vectorize
    for (int l = 0; l < kL; ++l) {
      const bool in = (d[l] <= t[l]) & (d[l] <= max_d2);  // & : no branch
      half[l] |= in ? bit : 0u;
      n[l] += in;
    }
  }
  for (int l = 0; l < kL; ++l)
    mask[l] = std::uint64_t(m[1][l]) << 32 | m[0][l], marked[l] = n[l], threshold[l] = t[l];
}

template <std::size_t... K>
[[gnu::always_inline]] inline void nearest_of(std::index_sequence<K...>, const float* const* dist, std::size_t c, int candidates, int keep,
                float max_d2, std::uint64_t* mask, std::uint32_t* marked, float* threshold) {
  ((keep == int(K) + 1 ? nearest<int(K) + 1>(dist, c, candidates, max_d2, mask, marked, threshold) : void()), ...);
}

}  // namespace

TRUSSSEG_VECTOR_CLONES void nearest_candidates(const float* const* dist, std::size_t c, int candidates, int keep,
                                               float max_d2, std::uint64_t* mask, std::uint32_t* marked,
                                               float* threshold) {
  nearest_of(std::make_index_sequence<kNearestMaxKeep>{}, dist, c, candidates, keep, max_d2, mask, marked, threshold);
}

}  // namespace trussseg::detail
