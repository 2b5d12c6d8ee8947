#include "symmetric_eigen3.hpp"

#include "vector_clones.hpp"

namespace trussseg::detail {
namespace {

// Inlined into each clone, so that each compiles the loop for its own target.
template <bool kWantLargest>
[[gnu::always_inline]] inline void solve_lanes(Eigen3Block& b) {
  for (int i = 0; i < Eigen3Block::kSize; ++i)
    b.ok[i] = symmetric_eigen3_lane<kWantLargest>(b.a00[i], b.a01[i], b.a02[i], b.a11[i], b.a12[i], b.a22[i], b.l0[i],
                                                  b.l1[i], b.l2[i], b.sx[i], b.sy[i], b.sz[i], b.gx[i], b.gy[i], b.gz[i]);
}

}  // namespace

// A block of 16 is one AVX-512 register per variable, two of AVX2, four of SSE2.
TRUSSSEG_VECTOR_CLONES void symmetric_eigen3_block(Eigen3Block& b, bool want_largest) {
  if (want_largest) solve_lanes<true>(b);
  else solve_lanes<false>(b);
}

}  // namespace trussseg::detail
