#pragma once
// Which training samples each rank of a data-parallel run draws, and with which random numbers.
// Rank r of n holds the training scans whose position in the whole training list is r modulo n
// (its shard), shuffles its own draws each epoch, and takes `batch` of them per step. Every rank
// takes the same number of steps (a shorter shard wraps around), so that the all-reduces pair up.
// Each draw's randomness (block, point sample, yaw, jitter) comes from its scan's position in the
// whole list, the epoch and the repetition alone: a scan's samples are the same in any world size.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace trussseg::learn {

/// Positions 0..n-1 that rank `rank` of `world` holds: rank, rank + world, ...
std::vector<std::size_t> shard_positions(std::size_t n, int world, int rank);

struct Draw {
  std::size_t scan = 0;        ///< index into the rank's shard
  std::uint64_t seed = 0;      ///< of this draw's random numbers
};

/// One epoch of a rank: `steps` batches, batch k the draws [k * batch, min((k + 1) * batch, size)).
struct EpochDraws {
  std::vector<Draw> draws;
  std::size_t steps = 0;
};

struct ShardPlan {
  std::size_t total_scans = 0;  ///< training scans of all ranks
  int world = 1, rank = 0;
  int samples_per_scan = 1;
  int batch = 4;                ///< per rank
};

/// The draws of `epoch` (1-based) of the rank's shard of plan.total_scans scans.
EpochDraws plan_epoch(const ShardPlan& plan, std::uint64_t seed, int epoch);

}  // namespace trussseg::learn
