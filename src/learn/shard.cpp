#include "trussseg/learn/shard.hpp"

#include <algorithm>
#include <random>

namespace trussseg::learn {

std::vector<std::size_t> shard_positions(std::size_t n, int world, int rank) {
  std::vector<std::size_t> out;
  for (std::size_t i = std::size_t(rank); i < n; i += std::size_t(world)) out.push_back(i);
  return out;
}

EpochDraws plan_epoch(const ShardPlan& p, std::uint64_t seed, int epoch) {
  const std::size_t world = std::size_t(p.world), per = std::size_t(p.samples_per_scan);
  const std::size_t own = p.total_scans > std::size_t(p.rank) ? (p.total_scans - std::size_t(p.rank) + world - 1) / world : 0;
  const std::size_t longest = (p.total_scans + world - 1) / world;  // rank 0's shard
  std::vector<Draw> mine(own * per);
  for (std::size_t k = 0; k < mine.size(); ++k) {
    const std::size_t scan = k % std::max<std::size_t>(own, 1), repetition = k / std::max<std::size_t>(own, 1);
    // Keyed by the scan's position in the whole list, so any world size draws the same samples.
    std::seed_seq key{std::uint64_t(seed), std::uint64_t(seed >> 32), std::uint64_t(epoch),
                      std::uint64_t(scan * world + std::size_t(p.rank)), std::uint64_t(repetition)};
    std::mt19937_64 gen(key);
    mine[k] = {scan, gen()};
  }
  std::mt19937_64 order(seed * 1000003ull + std::uint64_t(epoch) + 7919ull * std::uint64_t(p.rank));
  std::shuffle(mine.begin(), mine.end(), order);
  EpochDraws e;
  // A shorter shard repeats its first draws up to the longest shard's count.
  for (std::size_t k = 0; k < longest * per && !mine.empty(); ++k) e.draws.push_back(mine[k % mine.size()]);
  e.steps = (e.draws.size() + std::size_t(p.batch) - 1) / std::size_t(p.batch);
  return e;
}

}  // namespace trussseg::learn
