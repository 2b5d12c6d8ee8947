// The window kNN's vector selection (src/seg/window_nearest.hpp) against a stable sort by distance,
// on distances with no point (NaN), points beyond the radius and exact ties.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "../../src/seg/window_nearest.hpp"

namespace {

using namespace trussseg::detail;

TEST(WindowNearest, KeepsTheNearestWithinTheRadiusTiesToTheEarlier) {
  constexpr int kL = kNearestLanes;
  std::mt19937 rng(3);
  const float max_d2 = 1.0f;
  for (int candidates : {1, 7, 24, 32, 33, 48, 64})
    for (int keep : {1, 3, 7, 16}) {
      // Distances on a coarse grid (many exact ties), a few NaN and a few beyond the radius.
      std::vector<std::vector<float>> d(static_cast<std::size_t>(candidates), std::vector<float>(kL));
      for (auto& row : d)
        for (float& x : row) {
          const int u = int(rng() % 40);
          x = u < 3 ? std::numeric_limits<float>::quiet_NaN() : float(u % 14) * 0.1f;
        }
      std::vector<const float*> dist;
      for (const auto& row : d) dist.push_back(row.data());
      std::uint64_t mask[kL];
      std::uint32_t marked[kL];
      float threshold[kL];
      nearest_candidates(dist.data(), 0, candidates, keep, max_d2, mask, marked, threshold);
      for (int l = 0; l < kL; ++l) {
        std::vector<int> order;
        for (int s = 0; s < candidates; ++s)
          if (d[std::size_t(s)][l] <= max_d2) order.push_back(s);
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return d[std::size_t(a)][l] < d[std::size_t(b)][l]; });
        const std::size_t n = std::min(order.size(), std::size_t(keep));
        const float t = n == std::size_t(keep) ? d[std::size_t(order[n - 1])][l] : std::numeric_limits<float>::infinity();
        EXPECT_EQ(threshold[l], t) << candidates << " " << keep << " " << l;
        std::uint64_t want = 0, at_threshold = 0;
        for (std::size_t j = 0; j < n; ++j) want |= std::uint64_t(1) << order[j];
        for (int s = 0; s < candidates; ++s)
          if (d[std::size_t(s)][l] == t) at_threshold |= std::uint64_t(1) << s;
        // Every kept one is marked; the others marked lie at the threshold, after the kept ties.
        EXPECT_EQ(mask[l] & want, want) << candidates << " " << keep << " " << l;
        EXPECT_EQ(int(marked[l]), std::popcount(mask[l]));
        const std::uint64_t extra = mask[l] & ~want;
        EXPECT_EQ(extra & ~at_threshold, 0u) << candidates << " " << keep << " " << l;
        const std::uint64_t kept_ties = want & at_threshold;
        if (extra != 0 && kept_ties != 0) {
          EXPECT_GT(std::countr_zero(extra), 63 - std::countl_zero(kept_ties));
        }
      }
    }
}

}  // namespace
