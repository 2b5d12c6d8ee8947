#include "trussseg/learn/ptv3.hpp"

#include <torch/torch.h>

#include <numeric>

#include "trussseg/learn/batch_cells.hpp"

namespace trussseg::learn {

using ptv3::Block;
using ptv3::BlockOptions;
using ptv3::SerializedPoints;

namespace {

/// Pointcept's torch.linspace(0, drop_path, blocks).
std::vector<double> linspace(double hi, int n) {
  std::vector<double> v(std::size_t(std::max(n, 0)));
  for (int i = 0; i < n; ++i) v[std::size_t(i)] = n == 1 ? 0 : hi * double(i) / double(n - 1);
  return v;
}

ptv3::AttentionKernel kernel_of(const std::string& name) {
  return name == "sdpa" ? ptv3::AttentionKernel::sdpa : ptv3::AttentionKernel::matmul;
}

}  // namespace

PointTransformerV3::PointTransformerV3(const ModelSpec& spec) : spec_(std::get<PTv3Spec>(spec.arch)) {
  check_ptv3_spec(spec_, "ptv3");
  for (const auto& o : spec_.orders) orders_.push_back(ptv3::parse_serial_order(o));
  const int n = int(spec_.enc_depths.size());
  const auto kernel = kernel_of(spec_.attention);
  embedding_ = register_module("embedding", ptv3::Embedding(channel_count(spec.features), spec_.enc_channels[0], spec_.stem_kernel));
  const std::vector<double> enc_dp = linspace(spec_.drop_path, std::accumulate(spec_.enc_depths.begin(), spec_.enc_depths.end(), 0));
  std::size_t b = 0;
  for (int s = 0; s < n; ++s) {
    Stage st;
    const std::string name = "enc" + std::to_string(s);
    if (s > 0) st.pool = register_module(name + "_down", ptv3::Pooling(spec_.enc_channels[std::size_t(s - 1)], spec_.enc_channels[std::size_t(s)]));
    for (int i = 0; i < spec_.enc_depths[std::size_t(s)]; ++i, ++b) {
      BlockOptions o(spec_.enc_channels[std::size_t(s)], spec_.enc_heads[std::size_t(s)], spec_.enc_patch[std::size_t(s)]);
      o.order_index = i;
      o.mlp_ratio = spec_.mlp_ratio;
      o.drop_path = enc_dp[b];
      o.kernel = kernel;
      st.blocks.push_back(register_module(name + "_block" + std::to_string(i), Block(o)));
    }
    encoder_.push_back(std::move(st));
  }
  // Decoder stage s unpools from stage s + 1 (the last encoder stage's width for the deepest);
  // drop path rates run the other way, as Pointcept reverses each stage's slice.
  const std::vector<double> dec_dp = linspace(spec_.drop_path, std::accumulate(spec_.dec_depths.begin(), spec_.dec_depths.end(), 0));
  decoder_.resize(std::size_t(n - 1));
  std::vector<int> dec_in(spec_.dec_channels);
  dec_in.push_back(spec_.enc_channels.back());
  for (int s = n - 2; s >= 0; --s) {
    Stage& st = decoder_[std::size_t(s)];
    const std::string name = "dec" + std::to_string(s);
    const int c = spec_.dec_channels[std::size_t(s)];
    st.unpool = register_module(name + "_up", ptv3::Unpooling(dec_in[std::size_t(s + 1)], spec_.enc_channels[std::size_t(s)], c));
    const std::size_t first = std::size_t(std::accumulate(spec_.dec_depths.begin(), spec_.dec_depths.begin() + s, 0));
    const int depth = spec_.dec_depths[std::size_t(s)];
    for (int i = 0; i < depth; ++i) {
      BlockOptions o(c, spec_.dec_heads[std::size_t(s)], spec_.dec_patch[std::size_t(s)]);
      o.order_index = i;
      o.mlp_ratio = spec_.mlp_ratio;
      o.drop_path = dec_dp[first + std::size_t(depth - 1 - i)];
      o.kernel = kernel;
      st.blocks.push_back(register_module(name + "_block" + std::to_string(i), Block(o)));
    }
  }
  head_ = register_module("head", torch::nn::Linear(n > 1 ? spec_.dec_channels[0] : spec_.enc_channels[0], 2));
}

std::pair<std::vector<torch::Tensor>, std::vector<torch::Tensor>> PointTransformerV3::block_and_other_parameters() {
  std::vector<torch::Tensor> block, other;
  for (const auto& item : named_parameters()) (item.key().find("_block") != std::string::npos ? block : other).push_back(item.value());
  return {block, other};
}

torch::Tensor PointTransformerV3::forward_cells(const torch::Tensor& grid, const torch::Tensor& feats) {
  const bool shuffle = is_training() && spec_.shuffle_orders;
  // Each training pass seeds the order shuffle from libtorch's generator, so that a seeded
  // generator (torch::manual_seed, as the trainer sets per epoch) fixes the shuffle too.
  if (shuffle) order_rng_.seed(std::uint64_t(torch::randint(std::int64_t(1) << 62, {1}, torch::kInt64).item<std::int64_t>()));
  SerializedPoints p = ptv3::serialize_points(grid, feats, orders_);
  if (shuffle) ptv3::shuffle_orders(p, order_rng_);
  p.feat = embedding_->forward(p);
  std::vector<std::pair<SerializedPoints, torch::Tensor>> skips;  // finer points, parent of each row
  for (auto& st : encoder_) {
    if (st.pool) {
      auto [q, cluster] = st.pool->forward(p);
      if (shuffle) ptv3::shuffle_orders(q, order_rng_);
      skips.emplace_back(std::move(p), std::move(cluster));
      p = std::move(q);
    }
    for (auto& blk : st.blocks) p.feat = blk->forward(p);
  }
  for (int s = int(decoder_.size()) - 1; s >= 0; --s) {
    Stage& st = decoder_[std::size_t(s)];
    auto [fine, cluster] = std::move(skips.back());
    skips.pop_back();
    fine.feat = st.unpool->forward(p.feat, fine, cluster);
    p = std::move(fine);
    for (auto& blk : st.blocks) p.feat = blk->forward(p);
  }
  return head_->forward(p.feat);
}

torch::Tensor PointTransformerV3::forward(const PointBatch& batch) {
  // Cells of each scan shifted so that the scan's smallest cell is 0 on every axis (serialization
  // codes take non-negative coordinates).
  const CellOptions o{spec_.grid, CellOrigin::scan_minimum, "ptv3", "cells"};
  const BatchCells cells = batch_cells(batch, o);
  const torch::Tensor logits2 = forward_cells(cells.grid, cells.feat);
  return point_scores(cells, batch, logits2.select(1, 1) - logits2.select(1, 0), o);
}

}  // namespace trussseg::learn
