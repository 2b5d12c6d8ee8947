#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "trussseg/core/error.hpp"
#include "trussseg/seg/voxel_grid.hpp"
#include "../../src/seg/spatial_hash.hpp"

using namespace trussseg;

TEST(VoxelGrid, CentroidPerOccupiedVoxel) {
  // Two points in voxel (0,0,0), one in (1,0,0), one in (-1,-1,-1) with leaf 0.1.
  std::vector<Eigen::Vector3f> pts{{0.01f, 0.02f, 0.03f}, {0.05f, 0.06f, 0.07f}, {0.15f, 0.0f, 0.0f},
                                   {-0.05f, -0.05f, -0.05f}};
  auto v = voxel_grid_centroids(pts, 0.1f);
  ASSERT_EQ(v.size(), 3u);
  EXPECT_TRUE(v[0].isApprox(Eigen::Vector3f(0.03f, 0.04f, 0.05f), 1e-5f));
  EXPECT_TRUE(v[1].isApprox(pts[2]));
  EXPECT_TRUE(v[2].isApprox(pts[3]));
}

TEST(VoxelGrid, SkipsNaNAndMaskedAndCountsDistinctCells) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 1000; ++i) pts.emplace_back(0.1f * float(i) + 0.05f, 0.05f, 0.05f);  // 1000 cells
  pts.emplace_back(nan, 0, 0);
  EXPECT_EQ(voxel_grid_centroids(pts, 0.1f).size(), 1000u);
  EXPECT_EQ(voxel_grid_centroids(pts, 1.0f).size(), 100u);
  std::vector<std::uint8_t> mask(pts.size(), 0);
  mask[3] = mask[4] = 1;
  EXPECT_EQ(voxel_grid_centroids(pts, 0.1f, mask).size(), 2u);
  EXPECT_TRUE(voxel_grid_centroids({}, 0.1f).empty());
}

TEST(VoxelGrid, BadLeafThrows) {
  std::vector<Eigen::Vector3f> pts{{0, 0, 0}};
  EXPECT_THROW(voxel_grid_centroids(pts, 0.0f), InputError);
  EXPECT_THROW(voxel_grid_centroids(pts, -0.1f), InputError);
}

// The cell index through truncation equals std::floor (clamped to +-2^30, NaN to 0) on every
// float of interest: every 97th bit pattern of the whole float range (both signs, integers and
// fractions, huge and tiny values), the neighbourhoods of integers and of the clamp limits.
TEST(VoxelGrid, CellIndexIsTheClampedFloor) {
  auto oracle = [](float v) {
    if (std::isnan(v)) return 0.0;
    return std::clamp(std::floor(double(v)), -1073741824.0, 1073741824.0);
  };
  auto expect = [&](float v) { ASSERT_EQ(double(detail::cell_index(v)), oracle(v)) << v; };
  for (std::uint64_t b = 0; b <= 0xffffffffull; b += 97) {
    float v;
    const auto bits = std::uint32_t(b);
    std::memcpy(&v, &bits, sizeof v);
    expect(v);
  }
  for (float base : {0.0f, 1.0f, -1.0f, 5.0f, -5.0f, 8388608.0f, -8388608.0f, 16777216.0f, -16777216.0f,
                     1073741824.0f, -1073741824.0f}) {
    float v = base;
    for (int s = 0; s < 64; ++s) v = std::nextafter(v, -INFINITY);
    for (int s = 0; s < 128; ++s, v = std::nextafter(v, INFINITY)) expect(v);
  }
}
