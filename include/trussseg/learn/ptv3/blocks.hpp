#pragma once
// The layers of Point Transformer V3 (Wu et al., CVPR 2024) as Pointcept's PT-v3m1 defines them:
// the serialized points of one resolution, the transformer block (xCPE, pre-norm attention and
// MLP, DropPath), serialized pooling and unpooling, and the embedding stem.
#include <torch/nn/module.h>
#include <torch/nn/modules/batchnorm.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/modules/normalization.h>
#include <torch/nn/pimpl.h>

#include <memory>
#include <random>
#include <vector>

#include "trussseg/learn/ptv3/attention.hpp"
#include "trussseg/learn/ptv3/serialization.hpp"
#include "trussseg/learn/sparse/conv.hpp"

namespace trussseg::learn::ptv3 {

/// The points (voxels) of one resolution and their serializations.
struct SerializedPoints {
  torch::Tensor feat;  ///< (N, C)
  /// (N, 4) int32 on the CPU: batch, x, y, z in cells of this resolution (>= 0), rows grouped by
  /// nothing in particular; the sparse convolutions' sites, one per row.
  torch::Tensor grid;
  std::shared_ptr<sparse::CoordinateManager> manager;  ///< sites = rows of grid, at stride 1
  int depth = 1;                                       ///< bits per axis of the codes
  std::vector<SerialOrder> orders;
  torch::Tensor code;     ///< (orders, N) int64 serialization codes (batch in the high bits)
  torch::Tensor order;    ///< (orders, N) int64: row at each position of each order
  torch::Tensor inverse;  ///< (orders, N) int64: position of each row in each order
  std::vector<std::int64_t> counts;  ///< rows of each batch index present, by increasing index
  sparse::SparseTensor sparse() const { return {feat, 1, manager}; }
};

/// Serializes grid coordinates (N, 4) (batch, x, y, z >= 0, unique) in `orders`, depth from the
/// largest coordinate (PTv3's adaptive depth). Kernel maps go on feat's device.
SerializedPoints serialize_points(const torch::Tensor& grid, const torch::Tensor& feat, const std::vector<SerialOrder>& orders);

/// Permutes the orders of `p` (PTv3's shuffle_orders, once per forward pass in training).
void shuffle_orders(SerializedPoints& p, std::mt19937_64& rng);

/// DropPath as PTv3 applies it to point features: each row's residual branch is zeroed with
/// probability p in training (the survivors scaled by 1 / (1 - p)); identity at inference.
torch::Tensor drop_path(const torch::Tensor& x, double p, bool training);

/// Pointcept's BatchNorm1d for PTv3: eps 1e-3, momentum 0.01.
torch::nn::BatchNorm1d ptv3_batch_norm(int channels);

struct BlockOptions {
  BlockOptions(int c, int h, int patch) : channels(c), heads(h), patch_size(patch) {}
  int channels, heads, patch_size;
  int order_index = 0;      ///< which serialization order the attention reads (block i: i % orders)
  double mlp_ratio = 4;
  double drop_path = 0;
  AttentionKernel kernel = AttentionKernel::matmul;
};

/// x + xCPE(x) (submanifold conv k3 with bias, linear, LayerNorm); x + DropPath(attn(LN(x)));
/// x + DropPath(MLP(LN(x))) with MLP = linear C -> ratio C, GELU, linear back.
class BlockImpl : public torch::nn::Module {
 public:
  explicit BlockImpl(const BlockOptions& options);
  torch::Tensor forward(const SerializedPoints& p);

  sparse::SparseConv cpe_conv{nullptr};
  torch::nn::Linear cpe_linear{nullptr}, fc1{nullptr}, fc2{nullptr};
  torch::nn::LayerNorm cpe_norm{nullptr}, norm1{nullptr}, norm2{nullptr};
  SerializedAttention attn{nullptr};

 private:
  BlockOptions options_;
};
TORCH_MODULE(Block);

/// Parents of one stride-2 pooling: each point's parent cell is its first order's code shifted
/// right by 3 bits (one level up the octree); parents are numbered by increasing code.
struct PoolingParents {
  torch::Tensor cluster;  ///< (N) int64: parent of each row
  torch::Tensor head;     ///< (M) int64: the smallest row of each parent
};
PoolingParents pooling_parents(const SerializedPoints& p);

/// Serialized pooling, stride 2: linear projection, max over each parent cell's rows, BatchNorm,
/// GELU (Pointcept's order of operations). The parents' codes are the children's shifted by 3
/// bits, so their orders need no re-encoding.
class PoolingImpl : public torch::nn::Module {
 public:
  PoolingImpl(int in, int out);
  /// The coarser points and, for unpooling, the parent of every row of `p`.
  std::pair<SerializedPoints, torch::Tensor> forward(const SerializedPoints& p);
  torch::nn::Linear proj{nullptr};
  torch::nn::BatchNorm1d norm{nullptr};
};
TORCH_MODULE(Pooling);

/// Serialized unpooling: both sides through linear + BatchNorm + GELU, then each fine row adds its
/// parent's projected features to its own (the skip).
class UnpoolingImpl : public torch::nn::Module {
 public:
  UnpoolingImpl(int in, int skip, int out);
  /// coarse: features of the parents; fine: the finer points (the skip); cluster: parent of each
  /// fine row. Returns the fine points' new features.
  torch::Tensor forward(const torch::Tensor& coarse, const SerializedPoints& fine, const torch::Tensor& cluster);
  torch::nn::Linear proj{nullptr}, proj_skip{nullptr};
  torch::nn::BatchNorm1d norm{nullptr}, norm_skip{nullptr};
};
TORCH_MODULE(Unpooling);

/// Stem: submanifold conv k5 (no bias) -> channels, BatchNorm, GELU.
class EmbeddingImpl : public torch::nn::Module {
 public:
  EmbeddingImpl(int in, int channels, int kernel = 5);
  torch::Tensor forward(const SerializedPoints& p);
  sparse::SparseConv conv{nullptr};
  torch::nn::BatchNorm1d norm{nullptr};
};
TORCH_MODULE(Embedding);

}  // namespace trussseg::learn::ptv3
