// Index operators of PointNet++ against brute-force definitions.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

#include "trussseg/learn/pointnet2_ops.hpp"

using namespace trussseg::learn;

namespace {
std::vector<Eigen::Vector3f> random_points(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<Eigen::Vector3f> p(n);
  for (auto& x : p) x = {u(rng), u(rng), u(rng)};
  return p;
}
}  // namespace

TEST(FarthestPointSample, FirstPointFixedAndEachPickMaximisesDistanceToChosenSet) {
  const auto pts = random_points(300, 1);
  const auto idx = farthest_point_sample(pts, 40);
  ASSERT_EQ(idx.size(), 40u);
  EXPECT_EQ(idx[0], 0);
  for (std::size_t k = 1; k < idx.size(); ++k) {
    // Brute force: distance of every point to its nearest already-chosen point.
    float best = -1;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      float d = std::numeric_limits<float>::infinity();
      for (std::size_t j = 0; j < k; ++j) d = std::min(d, (pts[i] - pts[std::size_t(idx[j])]).norm());
      best = std::max(best, d);
    }
    float got = std::numeric_limits<float>::infinity();
    for (std::size_t j = 0; j < k; ++j) got = std::min(got, (pts[std::size_t(idx[k])] - pts[std::size_t(idx[j])]).norm());
    EXPECT_NEAR(got, best, 1e-6f) << "pick " << k;
  }
  std::vector<std::int64_t> sorted = idx;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end()) << "no point twice";
}

TEST(FarthestPointSample, CornersOfASquareComeInFarthestOrder) {
  const std::vector<Eigen::Vector3f> pts{{0, 0, 0}, {1, 0, 0}, {0.4f, 0.5f, 0}, {1, 1, 0}, {0, 1, 0}};
  const auto idx = farthest_point_sample(pts, 10);
  ASSERT_EQ(idx.size(), 5u);  // clamped to the point count
  EXPECT_EQ(idx[0], 0);
  EXPECT_EQ(idx[1], 3);  // the opposite corner
}

TEST(BallQuery, MatchesBruteForceAndPadsWithFirstHit) {
  const auto pts = random_points(500, 2);
  const auto centres = random_points(30, 3);
  const float r = 0.3f;
  const int ns = 8;
  const auto got = ball_query(pts, centres, r, ns);
  ASSERT_EQ(got.size(), centres.size() * ns);
  for (std::size_t c = 0; c < centres.size(); ++c) {
    std::vector<std::int64_t> hits;
    for (std::size_t i = 0; i < pts.size(); ++i)
      if ((pts[i] - centres[c]).squaredNorm() <= r * r) hits.push_back(std::int64_t(i));
    std::vector<std::int64_t> expect;
    if (hits.empty()) {
      std::size_t nearest = 0;
      for (std::size_t i = 1; i < pts.size(); ++i)
        if ((pts[i] - centres[c]).norm() < (pts[nearest] - centres[c]).norm()) nearest = i;
      expect.assign(ns, std::int64_t(nearest));
    } else {
      for (int k = 0; k < ns; ++k) expect.push_back(k < int(hits.size()) ? hits[std::size_t(k)] : hits[0]);
    }
    std::vector<std::int64_t> row(got.begin() + std::ptrdiff_t(c * ns), got.begin() + std::ptrdiff_t((c + 1) * ns));
    EXPECT_EQ(row, expect) << "centre " << c;
  }
}

TEST(ThreeNN, InverseDistanceWeightsOfKnownGeometry) {
  // Sources at distance 1, 2 and 4 from the target on the axes, plus a far one that must not be used.
  const std::vector<Eigen::Vector3f> src{{10, 0, 0}, {0, 2, 0}, {1, 0, 0}, {0, 0, 4}};
  const std::vector<Eigen::Vector3f> dst{{0, 0, 0}};
  const ThreeNN nn = three_nn(src, dst);
  ASSERT_EQ(nn.index.size(), 1u);
  EXPECT_EQ(nn.index[0][0], 2);
  EXPECT_EQ(nn.index[0][1], 1);
  EXPECT_EQ(nn.index[0][2], 3);
  const float s = 1.f + 0.5f + 0.25f;
  EXPECT_NEAR(nn.weight[0][0], 1.f / s, 1e-6f);
  EXPECT_NEAR(nn.weight[0][1], 0.5f / s, 1e-6f);
  EXPECT_NEAR(nn.weight[0][2], 0.25f / s, 1e-6f);
}

TEST(ThreeNN, CoincidentSourceTakesAllWeightAndFewSourcesRepeat) {
  const std::vector<Eigen::Vector3f> src{{0, 0, 0}, {1, 0, 0}};
  const std::vector<Eigen::Vector3f> dst{{0, 0, 0}, {0.75f, 0, 0}};
  const ThreeNN nn = three_nn(src, dst);
  EXPECT_NEAR(nn.weight[0][0], 1.f, 1e-6f);
  EXPECT_EQ(nn.index[1][0], 1);
  EXPECT_EQ(nn.index[1][2], nn.index[1][1]);  // only two sources: the second repeats
  EXPECT_NEAR(nn.weight[1][0] + nn.weight[1][1] + nn.weight[1][2], 1.f, 1e-6f);
  // d = 0.25 and 0.75 (twice): w ∝ 4, 4/3, 4/3.
  EXPECT_NEAR(nn.weight[1][0], 4.f / (4.f + 8.f / 3.f), 1e-5f);
}

// The grid searches against the brute-force definitions, written out here as the oracles: the
// per-point loops the operators replaced. Exact equality, on clouds with the ties and layouts
// of scans: lattice coordinates (many equal distances), duplicates, thin slabs, far outliers.
namespace {

std::vector<std::int64_t> fps_oracle(const std::vector<Eigen::Vector3f>& points, int m) {
  std::vector<std::int64_t> chosen;
  std::vector<float> dist(points.size(), std::numeric_limits<float>::infinity());
  std::size_t current = 0;
  for (int k = 0; k < std::min<int>(m, int(points.size())); ++k) {
    chosen.push_back(std::int64_t(current));
    std::size_t next = 0;
    float best = -1.f;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const float d = (points[i] - points[current]).squaredNorm();
      if (d < dist[i]) dist[i] = d;
      if (dist[i] > best) best = dist[i], next = i;
    }
    current = next;
  }
  return chosen;
}

std::vector<std::int64_t> ball_oracle(const std::vector<Eigen::Vector3f>& points,
                                      const std::vector<Eigen::Vector3f>& centres, float radius, int ns) {
  std::vector<std::int64_t> out;
  for (const auto& c : centres) {
    std::vector<std::int64_t> hits;
    std::size_t nearest = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const float d = (points[i] - c).squaredNorm();
      if (d <= radius * radius) hits.push_back(std::int64_t(i));
      if (d < (points[nearest] - c).squaredNorm()) nearest = i;
    }
    if (hits.empty()) hits.push_back(std::int64_t(nearest));
    for (int k = 0; k < ns; ++k) out.push_back(k < int(hits.size()) ? hits[std::size_t(k)] : hits[0]);
  }
  return out;
}

/// The three smallest (squared distance, index) pairs, by a full sort.
std::vector<std::array<std::int64_t, 3>> three_nn_oracle(const std::vector<Eigen::Vector3f>& src,
                                                         const std::vector<Eigen::Vector3f>& dst) {
  std::vector<std::array<std::int64_t, 3>> out;
  for (const auto& t : dst) {
    std::vector<std::pair<float, std::int64_t>> all;
    for (std::size_t s = 0; s < src.size(); ++s) all.emplace_back((src[s] - t).squaredNorm(), std::int64_t(s));
    std::sort(all.begin(), all.end());
    out.push_back({all[0].second, all[1].second, all[2].second});
  }
  return out;
}

/// Scan-like clouds: a uniform box, a lattice with duplicates (ties), a thin slab with outliers.
std::vector<std::vector<Eigen::Vector3f>> hard_clouds(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::uniform_int_distribution<int> cell(-6, 6);
  std::vector<Eigen::Vector3f> box(n), lattice(n), slab(n);
  for (std::size_t i = 0; i < n; ++i) {
    box[i] = {20 * u(rng), 20 * u(rng), 3 * u(rng)};
    lattice[i] = Eigen::Vector3f(float(cell(rng)), float(cell(rng)), float(cell(rng))) * 0.25f;
    slab[i] = {30 * u(rng), 0.05f * u(rng), 8 * u(rng)};
  }
  slab[n / 2] = {900, -700, 40};  // an outlier stretches the grid
  return {box, lattice, slab};
}

}  // namespace

TEST(FarthestPointSample, SameChoicesAsThePerPointLoop) {
  for (const auto& cloud : hard_clouds(3000, 11)) EXPECT_EQ(farthest_point_sample(cloud, 400), fps_oracle(cloud, 400));
}

TEST(BallQuery, GridGivesTheBruteForceSetsInOrder) {
  int case_no = 0;
  for (const auto& cloud : hard_clouds(4000, 12)) {
    std::vector<Eigen::Vector3f> centres(cloud.begin(), cloud.begin() + 300);
    centres.push_back({500, 500, 500});  // nothing in its ball: the nearest point
    for (float radius : {0.25f, 0.4f, 3.2f})
      EXPECT_EQ(ball_query(cloud, centres, radius, 32), ball_oracle(cloud, centres, radius, 32))
          << "cloud " << case_no << " radius " << radius;
    ++case_no;
  }
}

TEST(ThreeNN, GridFindsTheBruteForceNeighboursAndWeights) {
  int case_no = 0;
  for (const auto& cloud : hard_clouds(3000, 13)) {
    const std::vector<Eigen::Vector3f> src(cloud.begin(), cloud.begin() + 700);
    std::vector<Eigen::Vector3f> dst(cloud.begin() + 700, cloud.end());
    dst.push_back({-2000, 30, 1});  // far outside the sources' box
    const ThreeNN nn = three_nn(src, dst);
    EXPECT_EQ(nn.index, three_nn_oracle(src, dst)) << "cloud " << case_no;
    for (std::size_t t = 0; t < dst.size(); ++t) {
      // The weights of the brute force's formula from the oracle's neighbours, to the last bit.
      std::array<float, 3> w;
      float sum = 0;
      for (int k = 0; k < 3; ++k)
        sum += (w[std::size_t(k)] = 1.f / (std::sqrt((src[std::size_t(nn.index[t][std::size_t(k)])] - dst[t]).squaredNorm()) + 1e-8f));
      for (float& x : w) x /= sum;
      ASSERT_EQ(nn.weight[t], w) << "cloud " << case_no << " target " << t;
    }
    ++case_no;
  }
}
