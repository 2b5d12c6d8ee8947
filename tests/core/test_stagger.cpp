// Staggered clouds (core/stagger.hpp): the destagger permutation against hand-written grids, and
// the method library segmenting a staggered scan as its destaggered self.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "test_analytical_scenes.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/core/stagger.hpp"
#include "trussseg/method/make_segmenter.hpp"

using namespace trussseg;
namespace tt = trussseg::testing;

namespace {

// A 3 x 4 cloud whose x is the point's index, so a permuted cloud shows where each point went.
PointCloud indexed_cloud() {
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 12; ++i) points.emplace_back(float(i), 0.0f, 1.0f);
  return make_xyz_cloud(points, 4, 3);
}

std::vector<float> xs(const PointCloud& c) {
  std::vector<float> x;
  for (const auto& p : c.positions()) x.push_back(p.x());
  return x;
}

}  // namespace

TEST(Stagger, RowsMoveRightByTheirShiftWrapping) {
  // Row 0 shifted by 1, row 1 by -1, row 2 by 6 (= 2 on 4 columns): destaggered[u][(v + s) % 4] = staggered[u][v].
  const std::vector<int> shifts{1, -1, 6};
  const PointCloud d = permuted(indexed_cloud(), destagger_order(4, 3, shifts));
  EXPECT_EQ(xs(d), (std::vector<float>{3, 0, 1, 2, /**/ 5, 6, 7, 4, /**/ 10, 11, 8, 9}));
}

TEST(Stagger, APatternRepeatsDownTheRowsAndUnpermutedUndoesIt) {
  const std::vector<std::size_t> order = destagger_order(4, 4, std::vector<int>{1, 0});
  EXPECT_EQ(order, destagger_order(4, 4, std::vector<int>{1, 0, 1, 0}));
  std::vector<int> values(16);
  for (int i = 0; i < 16; ++i) values[std::size_t(i)] = i;
  std::vector<int> destaggered(16);
  for (std::size_t i = 0; i < 16; ++i) destaggered[i] = values[order[i]];
  EXPECT_EQ(unpermuted(destaggered, order), values);
  // Values that are not one per point are a caller's mistake, never an out-of-bounds write.
  EXPECT_THROW(unpermuted(std::vector<int>(15), order), std::logic_error);
  EXPECT_THROW(unpermuted(std::vector<int>(17), order), std::logic_error);
  EXPECT_THROW(permuted(std::span<const int>(values.data(), 15), order), std::logic_error);
}

TEST(Stagger, RefusesWhatHasNoRowsToShift) {
  EXPECT_THROW(destagger_order(12, 1, std::vector<int>{1}), InputError);     // unorganized
  EXPECT_THROW(destagger_order(4, 3, std::vector<int>{1, 2}), InputError);   // 2 does not divide 3 rows
  EXPECT_THROW(destagger_order(4, 3, std::vector<int>{}), InputError);
}

TEST(Stagger, TheMethodLibrarySegmentsAStaggeredScanAsItsDestaggeredSelf) {
  tt::Scene s;
  s.max_range = 20.0f;
  for (auto [x, y] : {std::pair{3.0f, 0.0f}, {-2.5f, 2.0f}, {0.5f, -3.5f}}) s.bars.push_back(tt::vertical_bar(x, y));
  const tt::Scan scan = tt::cast(s, 512, 64, 45.0f, 0.005f);
  const PointCloud destaggered = make_xyz_cloud(scan.points, 512, 64);
  // Staggered as the driver leaves it, built row by row here: staggered[u][v] = destaggered[u][(v + s) % W].
  const std::vector<int> pattern{6, 2, -2, -6};
  std::vector<Eigen::Vector3f> stag(scan.points.size());
  for (int u = 0; u < 64; ++u)
    for (int v = 0; v < 512; ++v) stag[std::size_t(u * 512 + v)] = scan.points[std::size_t(u * 512 + (v + pattern[u % 4] + 512) % 512)];
  const PointCloud staggered = make_xyz_cloud(stag, 512, 64);

  method::MethodSpec spec;
  const std::vector<std::uint8_t> want = method::make_segmenter(spec)(destaggered).pred;
  ASSERT_GT(std::count(want.begin(), want.end(), 1), 100);
  spec.pixel_shift_by_row = pattern;
  const std::vector<std::uint8_t> got = method::make_segmenter(spec)(staggered).pred;
  for (int u = 0; u < 64; ++u)
    for (int v = 0; v < 512; ++v)
      ASSERT_EQ(got[std::size_t(u * 512 + v)], want[std::size_t(u * 512 + (v + pattern[u % 4] + 512) % 512)]) << u << ", " << v;
  EXPECT_THROW(method::make_segmenter(spec)(make_xyz_cloud(stag)), InputError);  // a flat cloud has no rows
}
