// Range-image neighbourhoods: the window search keeps exactly the k-1 nearest window points within
// the radius (checked against brute force over the window), and max_candidates keeps the
// angularly nearest pixels whichever image axis is the finer one (the pitch is measured).
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "test_analytical_scenes.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/seg/neighbourhood.hpp"

using namespace trussseg;
namespace tt = trussseg::testing;

namespace {

tt::Scan ground_bars_sphere(int width, int height, float vfov_deg) {
  tt::Scene scene;
  scene.bars.push_back(tt::vertical_bar(3, 0));
  scene.bars.push_back(tt::vertical_bar(-2, 2.5f));
  scene.spheres.push_back({Eigen::Vector3f(-4, -3, 0), 1.5f});
  scene.max_range = 20.0f;
  return tt::cast(scene, width, height, vfov_deg, 0.005f);
}

/// Row and column offset of pixel j from pixel i, columns wrapping around.
std::pair<int, int> pixel_offset(std::size_t i, std::size_t j, int width) {
  const int ri = int(i) / width, ci = int(i) % width, rj = int(j) / width, cj = int(j) % width;
  int dc = cj - ci;
  if (dc > width / 2) dc -= width;
  if (dc < -width / 2) dc += width;
  return {rj - ri, dc};
}

}  // namespace

// Half-windows 2 and 3: 24 and 48 candidates, both within the vector selection's 64.
class RangeImageWindowSizes : public ::testing::TestWithParam<int> {};

TEST_P(RangeImageWindowSizes, KeepsExactlyTheNearestWindowPointsWithinTheRadius) {
  const tt::Scan scan = ground_bars_sphere(512, 128, 45.0f);
  const int k = 10, w = GetParam();
  const RangeImageWindow window{w, 0.5f, true, 0};
  const NeighbourLists lists = knn_range_image(scan.points, {}, scan.width, scan.height, k, window);
  std::size_t checked = 0;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    if (!scan.points[i].allFinite()) {
      EXPECT_EQ(lists.count[i], 0u);
      continue;
    }
    // Brute force: every window pixel within the radius, nearest first.
    std::vector<std::pair<float, std::int32_t>> all;
    const int r = int(i) / scan.width, c = int(i) % scan.width;
    for (int dr = -w; dr <= w; ++dr)
      for (int dc = -w; dc <= w; ++dc) {
        if ((dr == 0 && dc == 0) || r + dr < 0 || r + dr >= scan.height) continue;
        const std::size_t j = std::size_t(r + dr) * scan.width + std::size_t((c + dc + scan.width) % scan.width);
        const float d2 = (scan.points[j] - scan.points[i]).squaredNorm();
        if (d2 <= 0.25f) all.emplace_back(d2, std::int32_t(j));
      }
    std::sort(all.begin(), all.end());
    const auto got = lists.of(i);
    ASSERT_EQ(got.size(), std::min<std::size_t>(k, all.size() + 1)) << i;
    EXPECT_EQ(got[0], std::int32_t(i));
    const std::set<std::int32_t> got_set(got.begin() + 1, got.end());
    // Distances tie only on exact float equality, which noisy points do not produce: the sets match.
    std::set<std::int32_t> want;
    for (std::size_t t = 0; t + 1 < got.size(); ++t) want.insert(all[t].second);
    EXPECT_EQ(got_set, want) << i;
    ++checked;
  }
  EXPECT_GT(checked, 20000u);
}

INSTANTIATE_TEST_SUITE_P(RangeImageNeighbourhood, RangeImageWindowSizes, ::testing::Values(2, 3));

TEST(RangeImageNeighbourhood, CandidatesAreTheAngularlyNearestPixelsOnEitherAxis) {
  // 512 x 128 over 360 x 45 deg: rows are twice as close as columns. 1024 x 64 over 360 x 45 deg:
  // columns are twice as close as rows. The 14 angularly nearest pixels of a 5x5 window are
  // +-2 along the finer axis by +-1 along the coarser one.
  for (const auto& [width, height, rows_finer] : {std::tuple{512, 128, true}, std::tuple{1024, 64, false}}) {
    const tt::Scan scan = ground_bars_sphere(width, height, 45.0f);
    const RangeImageWindow window{2, 0.5f, true, 14};
    // k larger than the candidates: every candidate within the radius is listed.
    const NeighbourLists lists = knn_range_image(scan.points, {}, width, height, 20, window);
    const NeighbourLists whole = knn_range_image(scan.points, {}, width, height, 30, RangeImageWindow{2, 0.5f, true, 0});
    std::size_t coarse_two = 0, full = 0;
    for (std::size_t i = 0; i < scan.points.size(); ++i) {
      for (std::int32_t j : lists.of(i)) {
        const auto [dr, dc] = pixel_offset(i, std::size_t(j), width);
        const int fine = rows_finer ? dr : dc, coarse = rows_finer ? dc : dr;
        EXPECT_LE(std::abs(fine), 2) << width;
        EXPECT_LE(std::abs(coarse), 1) << width;
      }
      full += lists.count[i] == 15;
      for (std::int32_t j : whole.of(i)) {
        const auto [dr, dc] = pixel_offset(i, std::size_t(j), width);
        coarse_two += std::abs(rows_finer ? dc : dr) == 2;
      }
    }
    EXPECT_GT(full, scan.points.size() / 4) << width;  // 14 candidates + the point, where surfaces are smooth
    EXPECT_GT(coarse_two, 0u) << width;                 // the whole window does reach 2 along the coarser axis
  }
}

TEST(RangeImageNeighbourhood, NegativeCandidateCountIsAnInputError) {
  const tt::Scan scan = ground_bars_sphere(64, 16, 45.0f);
  EXPECT_THROW(knn_range_image(scan.points, {}, 64, 16, 10, RangeImageWindow{2, 0.5f, true, -1}), InputError);
}

// others(i) drops the leading entry only where it is i itself (a list built by hand may not
// start with its point), and every list of the range-image search starts with its point.
TEST(RangeImageNeighbourhood, OthersDropsOnlyTheLeadingSelfEntry) {
  NeighbourLists lists;
  lists.k = 3;
  lists.index = {0, 4, 5, /**/ 7, 1, 2, /**/ 2, -1, -1};
  lists.count = {3, 3, 1};
  EXPECT_EQ(std::vector<std::int32_t>(lists.others(0).begin(), lists.others(0).end()), (std::vector<std::int32_t>{4, 5}));
  EXPECT_EQ(std::vector<std::int32_t>(lists.others(1).begin(), lists.others(1).end()), (std::vector<std::int32_t>{7, 1, 2}));
  EXPECT_TRUE(lists.others(2).empty());
  const tt::Scan scan = ground_bars_sphere(256, 32, 30.0f);
  const NeighbourLists knn = knn_range_image(scan.points, {}, 256, 32, 8);
  std::size_t with_points = 0;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    if (knn.count[i] == 0) continue;
    ++with_points;
    ASSERT_EQ(knn.of(i)[0], std::int32_t(i));
    ASSERT_EQ(knn.others(i).size() + 1, knn.of(i).size());
  }
  EXPECT_GT(with_points, scan.points.size() / 4);
}
