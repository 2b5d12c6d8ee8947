#include "trussseg/seg/region_growing.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

#include "trussseg/core/error.hpp"

namespace trussseg {

Regions grow_regions(const Normals& normals, const NeighbourLists& neighbours, const RegionGrowingConfig& config) {
  if (!(config.smoothness_deg >= 0) || !(config.smoothness_deg <= 180))
    throw InputError("rg_smoothness_deg: must be in [0, 180]");
  if (!(config.curvature_threshold >= 0)) throw InputError("rg_curvature_threshold: must be >= 0");
  if (config.min_cluster_size < 1 || config.max_cluster_size < config.min_cluster_size)
    throw InputError("rg_min_cluster_size / rg_max_cluster_size: need 1 <= min <= max");
  const std::size_t n = normals.normal.size();
  if (normals.curvature.size() != n || neighbours.count.size() != n)
    throw InputError("region growing: normals and neighbour lists differ in size");

  // Seeds by increasing curvature, ties by index. Curvature is a non-negative float, whose bit
  // pattern orders like its value, so a stable LSD radix sort on the 32 bits does it in O(n); the
  // comparison sort it replaces was a fifth of the improved mode's region growing. Three passes of
  // 11 bits, not two of 16: each pass clears and sums 2^11 counters instead of 2^16 (those were a
  // tenth of this function's instructions on a 32 768-point scan), and any digit width of a
  // stable LSD sort gives the same order.
  std::vector<std::int32_t> order;
  order.reserve(n);
  std::vector<std::uint32_t> key;
  key.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (normals.normal[i].allFinite() && std::isfinite(normals.curvature[i])) {
      order.push_back(std::int32_t(i));
      float v = std::max(0.0f, normals.curvature[i]) + 0.0f;  // +0.0f folds -0 into +0
      std::uint32_t bits;
      std::memcpy(&bits, &v, sizeof bits);
      key.push_back(bits);
    }
  {
    std::vector<std::int32_t> tmp_order(order.size());
    std::vector<std::uint32_t> tmp_key(key.size());
    constexpr int kBits = 11, kPasses = 3;
    constexpr std::uint32_t kMask = (1u << kBits) - 1;
    constexpr std::size_t kCounts = kMask + 2;
    // The three digits' histograms in one read of the keys.
    std::vector<std::uint32_t> counts(kPasses * kCounts, 0);
    for (std::uint32_t k : key)
      for (int p = 0; p < kPasses; ++p) ++counts[std::size_t(p) * kCounts + ((k >> (p * kBits)) & kMask) + 1];
    for (int p = 0; p < kPasses && !key.empty(); ++p) {
      const int shift = p * kBits;
      std::uint32_t* count = counts.data() + std::size_t(p) * kCounts;
      // Every key has the same digit here: the stable pass would leave the order as it is.
      if (count[((key[0] >> shift) & kMask) + 1] == key.size()) continue;
      for (std::size_t b = 1; b < kCounts; ++b) count[b] += count[b - 1];
      for (std::size_t t = 0; t < key.size(); ++t) {
        const std::uint32_t slot = count[(key[t] >> shift) & kMask]++;
        tmp_order[slot] = order[t];
        tmp_key[slot] = key[t];
      }
      order.swap(tmp_order);
      key.swap(tmp_key);
    }
  }

  const float cos_thr = std::cos(config.smoothness_deg * 3.14159265358979f / 180.0f);
  // Growth label, including dropped regions. Points that can never join (no finite normal or
  // curvature) start out consumed, so the growth loop tests one label per neighbour.
  constexpr std::int32_t kNever = std::numeric_limits<std::int32_t>::max();
  std::vector<std::int32_t> segment(n, kNever);
  for (std::int32_t i : order) segment[std::size_t(i)] = -1;
  Regions out;
  out.label.assign(n, -1);
  // PCL's queue of points to grow from is the members list without the points whose curvature
  // stops growth (the seed always grows), in the same order: one list serves as both.
  std::vector<std::int32_t> members;
  members.reserve(n);
  std::int32_t next = 0;
  for (std::int32_t seed : order) {
    if (segment[std::size_t(seed)] >= 0) continue;
    const std::int32_t id = next++;
    segment[std::size_t(seed)] = id;
    members.assign(1, seed);
    for (std::size_t q = 0; q < members.size(); ++q) {
      const std::int32_t cur = members[q];
      if (q > 0 && !(normals.curvature[std::size_t(cur)] < config.curvature_threshold)) continue;
      const Eigen::Vector3f& nc = normals.normal[std::size_t(config.compare_with_seed ? seed : cur)];
      // cur itself is in the region already: its own entry would be skipped below.
      for (std::int32_t nb : neighbours.others(std::size_t(cur))) {
        if (nb < 0 || segment[std::size_t(nb)] >= 0) continue;
        const Eigen::Vector3f& nn = normals.normal[std::size_t(nb)];
        if (std::abs(nc.dot(nn)) < cos_thr) continue;
        segment[std::size_t(nb)] = id;
        members.push_back(nb);
      }
    }
    const auto size = std::int64_t(members.size());
    if (size >= config.min_cluster_size && size <= config.max_cluster_size) {
      const auto cid = std::int32_t(out.clusters.size());
      for (std::int32_t m : members) out.label[std::size_t(m)] = cid;
      out.clusters.push_back(members);
    }
  }
  return out;
}

}  // namespace trussseg
