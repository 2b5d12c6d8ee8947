// The kernels compiled in several vector widths (src/seg/vector_clones.hpp) give the bits of the
// baseline scalar code, whichever clone this processor runs: the scalar references here are
// compiled for the baseline ISA in this file, one value at a time.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "../../src/seg/offset_distances.hpp"
#include "../../src/seg/symmetric_eigen3.hpp"

namespace {

using namespace trussseg::detail;

std::uint32_t bits(float x) { return std::bit_cast<std::uint32_t>(x); }

TEST(VectorClones, EigenBlockIsTheScalarLaneBitForBit) {
  std::mt19937 rng(5);
  std::normal_distribution<float> g(0.0f, 0.05f);
  for (int round = 0; round < 200; ++round) {
    Eigen3Block b;
    for (int i = 0; i < Eigen3Block::kSize; ++i) {
      // Covariances of a few random points, planar in some lanes (a tiny z spread).
      Eigen::Matrix3f c = Eigen::Matrix3f::Zero();
      for (int p = 0; p < 8; ++p) {
        const Eigen::Vector3f d(g(rng), g(rng), (i % 3 == 0 ? 0.01f : 1.0f) * g(rng));
        c += d * d.transpose() / 8.0f;
      }
      b.a00[i] = c(0, 0), b.a01[i] = c(0, 1), b.a02[i] = c(0, 2), b.a11[i] = c(1, 1), b.a12[i] = c(1, 2), b.a22[i] = c(2, 2);
    }
    const Eigen3Block in = b;
    const bool largest = round % 2 == 0;
    symmetric_eigen3_block(b, largest);
    for (int i = 0; i < Eigen3Block::kSize; ++i) {
      Eigen::Matrix3f a;
      a << in.a00[i], in.a01[i], in.a02[i], in.a01[i], in.a11[i], in.a12[i], in.a02[i], in.a12[i], in.a22[i];
      SymmetricEigen3 one;
      ASSERT_EQ(bool(b.ok[i]), symmetric_eigen3_fast(a, largest, one)) << round << " " << i;
      const float got[] = {b.l0[i], b.l1[i], b.l2[i], b.sx[i], b.sy[i], b.sz[i]};
      const float want[] = {one.values[0], one.values[1], one.values[2], one.smallest[0], one.smallest[1], one.smallest[2]};
      for (int v = 0; v < 6; ++v) EXPECT_EQ(bits(got[v]), bits(want[v])) << round << " " << i << " " << v;
      const float got_largest[] = {b.gx[i], b.gy[i], b.gz[i]};
      for (int v = 0; largest && v < 3; ++v) EXPECT_EQ(bits(got_largest[v]), bits(one.largest[v])) << round << " " << i;
    }
  }
}

TEST(VectorClones, OffsetDistancesAreTheScalarOnesBitForBit) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-30.0f, 30.0f);
  const std::size_t n = 1000, offset = 37;
  std::vector<float> x(n + offset), y(n + offset), z(n + offset);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = u(rng), y[i] = u(rng), z[i] = u(rng);
  x[5] = std::numeric_limits<float>::quiet_NaN();
  // Every length up to a few vectors' width: the clones' remainders too.
  for (std::size_t len : {std::size_t(1), std::size_t(7), std::size_t(15), std::size_t(17), std::size_t(33), n}) {
    std::vector<float> d(len);
    offset_distances(x.data(), y.data(), z.data(), std::ptrdiff_t(offset), len, d.data());
    for (std::size_t i = 0; i < len; ++i) {
      const float dx = x[i + offset] - x[i], dy = y[i + offset] - y[i], dz = z[i + offset] - z[i];
      const volatile float want = dx * dx + dy * dy + dz * dz;  // volatile: computed here, scalar
      EXPECT_EQ(bits(d[i]), bits(want)) << len << " " << i;
    }
  }
}

}  // namespace
