#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

#include "trussseg/core/error.hpp"
#include "trussseg/seg/density_filter.hpp"
#include "trussseg/seg/neighbourhood.hpp"

using namespace trussseg;

namespace {
/// A centre point and k others on a circle of 0.2 m around it (each sees the centre and 2-4 mates).
void add_ring(std::vector<Eigen::Vector3f>& pts, Eigen::Vector3f c, int k) {
  pts.push_back(c);
  for (int i = 0; i < k; ++i) {
    const float a = 6.2831853f * float(i) / float(k);
    pts.push_back(c + 0.2f * Eigen::Vector3f(std::cos(a), std::sin(a), 0));
  }
}
}  // namespace

TEST(DensityFilter, ConstructedNeighbourhood) {
  // A centre with exactly 10 others at 0.2 m, one point with 9 others at 0.2 m, an isolated point.
  std::vector<Eigen::Vector3f> pts;
  add_ring(pts, {0, 0, 0}, 10);  // index 0 has 10 neighbours; ring points see the centre and 2-4 ring mates
  add_ring(pts, {5, 0, 0}, 9);   // index 11 has 9
  pts.emplace_back(10, 0, 0);
  std::vector<std::uint8_t> keep(pts.size(), 1);
  density_filter(pts, keep, {});
  EXPECT_EQ(keep[0], 1);
  EXPECT_EQ(keep[11], 0);
  EXPECT_EQ(keep.back(), 0);
  for (std::size_t i = 1; i <= 10; ++i) EXPECT_EQ(keep[i], 0);
  // A deselected point is not counted as a neighbour.
  std::vector<std::uint8_t> keep2(pts.size(), 1);
  keep2[1] = 0;
  density_filter(pts, keep2, {});
  EXPECT_EQ(keep2[0], 0);
}

TEST(DensityFilter, CountsMatchBruteForceAndTree) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-2, 2);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 3000; ++i) pts.emplace_back(u(rng), u(rng), 0.3f * u(rng));
  std::vector<std::uint8_t> sel(pts.size(), 1);
  for (std::size_t i = 0; i < sel.size(); i += 7) sel[i] = 0;
  const auto counts = count_neighbours(pts, sel, 0.25f, 1000000);
  KdTree tree(pts, sel);
  std::vector<std::int32_t> found;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!sel[i]) {
      EXPECT_EQ(counts[i], 0);
      continue;
    }
    int brute = 0;
    for (std::size_t j = 0; j < pts.size(); ++j) brute += j != i && sel[j] && (pts[j] - pts[i]).norm() <= 0.25f;
    tree.radius(pts[i], 0.25f, found);
    ASSERT_EQ(counts[i], brute) << i;
    ASSERT_NEAR(double(found.size()) - 1, double(brute), 1.0) << i;  // boundary rounding at exactly r
  }
}

TEST(DensityFilter, RangeAwareThreshold) {
  DensityFilterConfig c;
  c.reference_range = 5.0f;
  EXPECT_EQ(required_neighbours(c, 3.0f), 10);
  EXPECT_EQ(required_neighbours(c, 5.0f), 10);
  EXPECT_EQ(required_neighbours(c, 10.0f), 3);  // ceil(10 / 4)
  EXPECT_EQ(required_neighbours(c, 50.0f), 2);  // floor
  c.reference_range = 0;
  EXPECT_EQ(required_neighbours(c, 50.0f), 10);
  // A far sparse cluster of 4 points survives only with the range-aware threshold.
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 4; ++i) pts.emplace_back(20.0f, 0.1f * float(i), 0.0f);
  std::vector<std::uint8_t> keep(pts.size(), 1);
  density_filter(pts, keep, DensityFilterConfig{});
  EXPECT_EQ(keep[0] + keep[1] + keep[2] + keep[3], 0);
  keep.assign(pts.size(), 1);
  DensityFilterConfig ra;
  ra.reference_range = 4.0f;
  density_filter(pts, keep, ra);
  EXPECT_EQ(keep[0] + keep[1] + keep[2] + keep[3], 4);
  DensityFilterConfig bad;
  bad.radius = -1;
  EXPECT_THROW(density_filter(pts, keep, bad), InputError);
}

TEST(DensityFilter, NeighbourListHintGivesTheSameResult) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-3, 3);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 4000; ++i) pts.emplace_back(u(rng), u(rng), 0.2f * u(rng));
  std::vector<std::uint8_t> keep(pts.size(), 1);
  for (std::size_t i = 0; i < keep.size(); i += 3) keep[i] = 0;
  const NeighbourLists lists = knn_kdtree(pts, {}, 10);
  for (float ref : {0.0f, 2.0f}) {
    DensityFilterConfig c;
    c.min_neighbours = 6;
    c.reference_range = ref;
    std::vector<std::uint8_t> a = keep, b = keep;
    density_filter(pts, a, c);
    density_filter(pts, b, c, &lists);
    EXPECT_EQ(a, b);
    EXPECT_GT(std::count(a.begin(), a.end(), 1), 100);
    EXPECT_LT(std::count(a.begin(), a.end(), 1), std::count(keep.begin(), keep.end(), 1));
  }
}

TEST(DensityFilter, CountAllCountsPointsThatAreNotKept) {
  // A kept point with 10 others at 0.2 m that are not kept (the ground at a bar foot), and one
  // with 9: only counting every point (PCL RadiusOutlierRemoval given indices, count_all) keeps
  // the first, and neither way keeps the second.
  std::vector<Eigen::Vector3f> pts;
  add_ring(pts, {0, 0, 0}, 10);
  add_ring(pts, {5, 0, 0}, 9);
  std::vector<std::uint8_t> keep(pts.size(), 0);
  keep[0] = keep[11] = 1;
  std::vector<std::uint8_t> only_kept = keep, all = keep;
  density_filter(pts, only_kept, {});
  EXPECT_EQ(only_kept[0], 0);
  EXPECT_EQ(only_kept[11], 0);
  DensityFilterConfig c;
  c.count_all = true;
  density_filter(pts, all, c);
  EXPECT_EQ(all[0], 1);
  EXPECT_EQ(all[11], 0);
  EXPECT_EQ(std::count(all.begin(), all.end(), 1), 1);  // points not kept stay out
  // The neighbour-list shortcut gives the same answer.
  NeighbourLists lists = knn_kdtree(pts, {}, 12);
  std::vector<std::uint8_t> hinted = keep;
  density_filter(pts, hinted, c, &lists);
  EXPECT_EQ(hinted, all);
}

TEST(DensityFilter, AbsentPointsAreNeitherKeptNorCounted) {
  // The ring of 10 around index 0 with one ring point absent (present = 0): the centre has 9
  // neighbours left and goes, kept or counted (count_all) alike; the absent point itself is
  // cleared. The same as that point being a NaN ray.
  std::vector<Eigen::Vector3f> pts;
  add_ring(pts, {0, 0, 0}, 10);
  std::vector<std::uint8_t> present(pts.size(), 1);
  present[3] = 0;
  for (const bool count_all : {false, true}) {
    DensityFilterConfig c;
    c.count_all = count_all;
    std::vector<std::uint8_t> keep(pts.size(), 1), full = keep;
    if (count_all) std::fill(keep.begin() + 1, keep.end(), 0), full = keep;
    density_filter(pts, full, c);
    EXPECT_EQ(full[0], 1) << "all 10 neighbours there";
    density_filter(pts, keep, c, nullptr, present);
    EXPECT_EQ(keep[0], 0) << count_all;
    EXPECT_EQ(keep[3], 0);
    std::vector<Eigen::Vector3f> nan = pts;
    nan[3] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
    std::vector<std::uint8_t> as_nan(pts.size(), 1);
    if (count_all) std::fill(as_nan.begin() + 1, as_nan.end(), 0);
    density_filter(nan, as_nan, c);
    EXPECT_EQ(keep, as_nan);
  }
  std::vector<std::uint8_t> keep(pts.size(), 1);
  EXPECT_THROW(density_filter(pts, keep, {}, nullptr, std::vector<std::uint8_t>(3, 1)), InputError);
}

TEST(DensityFilter, FewUnsettledPointsAreCountedAsByBruteForce) {
  // Clumps settled by their neighbour lists, and a few points with no lists (isolated ones, and
  // pairs 0.2 m apart) left to the grid: fewer than 1/64 of the counted points, so the grid is
  // built over the cells they search only. The result must be the brute-force one.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.05f, 0.05f);
  std::vector<Eigen::Vector3f> pts;
  for (int c = 0; c < 40; ++c)
    for (int i = 0; i < 60; ++i) pts.emplace_back(float(c) + u(rng), u(rng), u(rng));
  const std::size_t clumps = pts.size();
  for (int i = 0; i < 15; ++i) pts.emplace_back(float(5 * i), 10.0f, 0.0f);  // isolated
  for (int i = 0; i < 10; ++i) {                                            // pairs, 0.2 m apart
    pts.emplace_back(float(3 * i), -10.0f, 1.0f);
    pts.emplace_back(float(3 * i) + 0.2f, -10.0f, 1.0f);
  }
  std::vector<std::uint8_t> listed(pts.size(), 0);
  std::fill(listed.begin(), listed.begin() + std::ptrdiff_t(clumps), 1);
  const NeighbourLists lists = knn_kdtree(pts, listed, 8);
  DensityFilterConfig c;
  c.radius = 0.25f;
  c.min_neighbours = 1;
  std::vector<std::uint8_t> keep(pts.size(), 1), want(pts.size(), 0);
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (std::size_t j = 0; j < pts.size() && !want[i]; ++j) want[i] = j != i && (pts[j] - pts[i]).norm() <= c.radius;
  density_filter(pts, keep, c, &lists);
  EXPECT_EQ(keep, want);
  EXPECT_EQ(std::count(keep.begin() + std::ptrdiff_t(clumps), keep.end(), 1), 20);  // the pairs stay
}
