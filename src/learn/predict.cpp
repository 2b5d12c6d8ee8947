#include <torch/torch.h>

#include <algorithm>
#include <random>

#include "trussseg/learn/blocks.hpp"
#include "trussseg/learn/input.hpp"
#include "trussseg/learn/model_dir.hpp"

namespace trussseg::learn {

namespace {

/// Block-wise inference: every block of tile_blocks() encodes a sample of its members and scores
/// its core points (the networks normalize query points with the encoder sample's statistics, so
/// the core is scored as the whole block would be). Each block's sample is seeded by its cell, so a
/// point's score depends only on the points of its block (tested), and blocks go through the
/// network a few at a time to bound the memory of a pass.
std::vector<float> predict_blocks(SegmentationNet& net, const ModelSpec& spec, const ScanData& scan, int points,
                                  const torch::Device& device, std::uint64_t seed) {
  constexpr std::size_t kBlocksPerPass = 8;
  const std::vector<Block> blocks = tile_blocks(scan, spec.block);
  std::vector<float> score(scan.xyz.size(), 0.f);
  for (std::size_t first = 0; first < blocks.size(); first += kBlocksPerPass) {
    const std::size_t last = std::min(blocks.size(), first + kBlocksPerPass);
    BatchBuilder builder(spec.features, net.centred_input());
    for (std::size_t k = first; k < last; ++k) {
      const Block& b = blocks[k];
      std::mt19937_64 rng(seed ^ (std::uint64_t(b.cell_x) * 0x9e3779b97f4a7c15ull) ^
                          (std::uint64_t(b.cell_y) * 0xc2b2ae3d27d4eb4full));
      builder.add(scan, sample_from(b.members, points, rng, scan.name, /*repeat=*/false), b.core, Augmentation{}, rng,
                  b.origin());
    }
    const torch::Tensor prob = torch::sigmoid(net.forward(builder.batch().to(device))).to(torch::kCPU).contiguous();
    const float* p = prob.data_ptr<float>();
    for (std::size_t k = first; k < last; ++k)
      for (std::int64_t i : blocks[k].core) score[std::size_t(i)] = *p++;
  }
  return score;
}

}  // namespace

std::vector<float> predict_scan(SegmentationNet& net, const ModelSpec& spec, const ScanData& scan, int points,
                                const torch::Device& device, std::uint64_t seed) {
  torch::NoGradGuard no_grad;
  if (spec.block > 0) return predict_blocks(net, spec, scan, points, device, seed);
  std::mt19937_64 rng(seed);
  BatchBuilder builder(spec.features, net.centred_input());
  builder.add(scan, sample_points(scan, points, rng), scan.valid, Augmentation{}, rng);
  const torch::Tensor prob = torch::sigmoid(net.forward(builder.batch().to(device))).to(torch::kCPU).contiguous();
  std::vector<float> score(scan.xyz.size(), 0.f);
  const float* p = prob.data_ptr<float>();
  for (std::size_t r = 0; r < scan.valid.size(); ++r) score[std::size_t(scan.valid[r])] = p[r];
  return score;
}

}  // namespace trussseg::learn
