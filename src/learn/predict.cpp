#include <torch/torch.h>

#include <algorithm>
#include <numbers>
#include <random>

#include "trussseg/core/error.hpp"
#include "trussseg/learn/blocks.hpp"
#include "trussseg/learn/input.hpp"
#include "trussseg/learn/model_dir.hpp"

namespace trussseg::learn {

namespace {

/// Structure probabilities of a batch's query points, on the CPU, in query order.
torch::Tensor probabilities(SegmentationNet& net, const BatchBuilder& builder, const torch::Device& device) {
  // Logits in fp32 whatever the products' precision (bf16 autocast returns a linear head's in bf16).
  return torch::sigmoid(net.forward(builder.batch().to(device)).to(torch::kFloat32)).to(torch::kCPU).contiguous();
}

/// Block-wise inference: every block of tile_blocks() encodes a sample of its members and scores
/// its core points (the networks normalize query points with the encoder sample's statistics, so
/// the core is scored as the whole block would be). Each block's sample is seeded by its cell, so a
/// point's score depends only on the points of its block (tested), and blocks go through the
/// network a few at a time to bound the memory of a pass. Adds each point's score to `score`.
void add_block_pass(SegmentationNet& net, const ModelSpec& spec, const ScanData& scan, int points,
                    const torch::Device& device, std::uint64_t seed, const Augmentation& aug,
                    const Eigen::Vector2f& shift, std::vector<float>& score) {
  constexpr std::size_t kBlocksPerPass = 8;
  const std::vector<Block> blocks = tile_blocks(scan, spec.block, shift);
  for (std::size_t first = 0; first < blocks.size(); first += kBlocksPerPass) {
    const std::size_t last = std::min(blocks.size(), first + kBlocksPerPass);
    BatchBuilder builder(spec.features, net.centred_input());
    for (std::size_t k = first; k < last; ++k) {
      const Block& b = blocks[k];
      std::mt19937_64 rng(seed ^ (std::uint64_t(b.cell_x) * 0x9e3779b97f4a7c15ull) ^
                          (std::uint64_t(b.cell_y) * 0xc2b2ae3d27d4eb4full));
      builder.add(scan, sample_from(b.members, points, rng, scan.name, /*repeat=*/false), b.core, aug, rng,
                  b.origin());
    }
    const torch::Tensor prob = probabilities(net, builder, device);
    const float* p = prob.data_ptr<float>();
    for (std::size_t k = first; k < last; ++k)
      for (std::int64_t i : blocks[k].core) score[std::size_t(i)] += *p++;
  }
}

/// Whole-scan inference: the encoder sees a sample of the scan, every valid point is scored.
void add_scan_pass(SegmentationNet& net, const ModelSpec& spec, const ScanData& scan, int points,
                   const torch::Device& device, std::uint64_t seed, const Augmentation& aug, std::vector<float>& score) {
  std::mt19937_64 rng(seed);
  BatchBuilder builder(spec.features, net.centred_input());
  // A voxel network encodes every valid point and scores them in the same pass (no query points)
  // unless the scan holds more than `points`; the others encode a fixed-size sample.
  if (spec.voxel_input() && scan.valid.size() <= std::size_t(points))
    builder.add(scan, scan.valid, {}, aug, rng);
  else if (spec.voxel_input())
    builder.add(scan, sample_from(scan.valid, points, rng, scan.name, /*repeat=*/false), scan.valid, aug, rng);
  else
    builder.add(scan, sample_points(scan, points, rng), scan.valid, aug, rng);
  const torch::Tensor prob = probabilities(net, builder, device);
  const float* p = prob.data_ptr<float>();
  for (std::size_t r = 0; r < scan.valid.size(); ++r) score[std::size_t(scan.valid[r])] += p[r];
}

}  // namespace

std::vector<float> predict_scan(SegmentationNet& net, const ModelSpec& spec, const ScanData& scan, int points,
                                const torch::Device& device, std::uint64_t seed, int votes) {
  if (votes < 1) throw InputError("--votes: must be at least 1");
  c10::InferenceMode inference;  // no autograd records, no version counters
  std::vector<float> score(scan.xyz.size(), 0.f);
  for (int v = 0; v < votes; ++v) {
    Augmentation aug;  // no jitter: the sensor's own noise is in the scan
    aug.yaw = 2.f * std::numbers::pi_v<float> * float(v) / float(votes);
    // Vote 0 is the single pass; the others draw other samples (a fixed odd multiplier per vote).
    const std::uint64_t vote_seed = seed + std::uint64_t(v) * 0xd1b54a32d192ed03ull;
    if (spec.block > 0) {
      // Shifts cycle (0, 0), (q, q), (q, 0), (0, q) with q a quarter block: half a core cell.
      const float q = spec.block / 4;
      const int pattern = v % 4;
      const Eigen::Vector2f shift(pattern == 1 || pattern == 2 ? q : 0.f, pattern == 1 || pattern == 3 ? q : 0.f);
      add_block_pass(net, spec, scan, points, device, vote_seed, aug, shift, score);
    } else {
      add_scan_pass(net, spec, scan, points, device, vote_seed, aug, score);
    }
  }
  if (votes > 1)
    for (float& s : score) s /= float(votes);
  return score;
}

}  // namespace trussseg::learn
