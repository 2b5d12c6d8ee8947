#pragma once
// Serialized patch attention of Point Transformer V3: along one serialization order the points of
// each scan are cut into patches of `patch_size` consecutive points, and multi-head softmax
// attention runs inside each patch (PTv3's SerializedAttention, Pointcept, without relative
// position encoding: the xCPE of every block supplies position).
#include <torch/nn/module.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

#include <cstdint>
#include <vector>

namespace trussseg::learn::ptv3 {

/// How the patches of a scan fill `patch_size` slots, as Pointcept pads them. A scan of at most
/// patch_size points is one patch of its own length. A longer one is padded to a multiple of
/// patch_size: the missing slots of its last patch repeat the points that sit patch_size
/// positions earlier along the order (the same slots of the previous patch), so every patch is
/// full and holds no point twice. Slots are numbered scan after scan.
struct PatchLayout {
  /// For every slot, the position along the order (0 .. N-1, scans contiguous) of its point.
  std::vector<std::int64_t> pad;
  /// For every position, its own (first) slot: outputs are read back from these only, so the
  /// output of a repeated point is never written back.
  std::vector<std::int64_t> unpad;
  /// Slot where each patch begins, and the slot count at the end (Pointcept's cu_seqlens).
  std::vector<std::int64_t> patch_start;
};

/// `counts`: points of each scan, in the order the scans appear along the serialization.
PatchLayout patch_layout(const std::vector<std::int64_t>& counts, std::int64_t patch_size);

/// softmax(q k^T / sqrt(d)) v for (..., L, d) tensors.
enum class AttentionKernel {
  matmul,  ///< q k^T, softmax, times v: three libtorch calls
  sdpa,    ///< at::_scaled_dot_product_attention (libtorch 1.13's, composite on the CPU)
};
torch::Tensor softmax_attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                                AttentionKernel kernel = AttentionKernel::matmul);

struct SerializedAttentionOptions {
  SerializedAttentionOptions(int c, int h, int patch) : channels(c), heads(h), patch_size(patch) {}
  int channels, heads, patch_size;
  bool qkv_bias = true;  ///< PTv3's default
  AttentionKernel kernel = AttentionKernel::matmul;
};

/// qkv linear (C -> 3C), per-patch multi-head attention, output linear (C -> C).
class SerializedAttentionImpl : public torch::nn::Module {
 public:
  explicit SerializedAttentionImpl(const SerializedAttentionOptions& options);
  /// feat (N, C) in row order; order (N) int64: the row at each position of the serialization;
  /// inverse (N): the position of each row; counts: points per scan along the order.
  torch::Tensor forward(const torch::Tensor& feat, const torch::Tensor& order, const torch::Tensor& inverse,
                        const std::vector<std::int64_t>& counts);
  const SerializedAttentionOptions& options() const { return options_; }
  torch::nn::Linear qkv{nullptr}, proj{nullptr};

 private:
  SerializedAttentionOptions options_;
};
TORCH_MODULE(SerializedAttention);

}  // namespace trussseg::learn::ptv3
