#pragma once
// A shared (per-point) MLP: Linear + normalization + ReLU per layer, over rows of a (rows, C) tensor.
#include <torch/nn/module.h>
#include <torch/nn/modules/batchnorm.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

#include <string>
#include <utility>
#include <vector>

#include "trussseg/learn/model_spec.hpp"  // Norm

namespace trussseg::learn {

/// Per-channel normalization over the rows of each scan of a batch, then a learned scale and shift.
class ScanNormImpl : public torch::nn::Module {
 public:
  explicit ScanNormImpl(int channels);
  /// x: (rows, channels); scan b owns rows [offset[b-1], offset[b]).
  torch::Tensor forward(const torch::Tensor& x, const std::vector<std::int64_t>& offset);
  /// Both normalized with the statistics of `reference` (per scan): a scan's query points take the
  /// statistics of its encoder sample, which in training are the statistics of the points scored,
  /// whatever subset of the scan the queries are. Returns (reference, x) normalized.
  std::pair<torch::Tensor, torch::Tensor> forward_pair(const torch::Tensor& reference,
                                                       const std::vector<std::int64_t>& ref_offset,
                                                       const torch::Tensor& x, const std::vector<std::int64_t>& offset);
  /// The per-channel (scale, shift), each (1, channels), with which forward normalizes the rows of
  /// one scan: forward(rows) == rows * scale + shift. Lets inference fold the normalization into the
  /// layer before it instead of running it as separate passes over the rows.
  std::pair<torch::Tensor, torch::Tensor> affine(const torch::Tensor& rows) const;

 private:
  torch::Tensor weight_, bias_;
};
TORCH_MODULE(ScanNorm);

/// One scan's rows of a layer at inference, its ScanNorm folded in: the normalization's (scale,
/// shift) comes from `encoder` (the scan's encoder rows of x W^T + b, normalized in place); the
/// scan's query rows `query_in` go through one matrix product with the weights and `bias` scaled by
/// it into `query_out`. ReLU is left to the caller (one pass over all scans).
void fold_scan_norm(const ScanNormImpl& norm, torch::Tensor encoder, const torch::Tensor& weight_t,
                    const torch::Tensor& bias, const torch::Tensor& query_in, torch::Tensor query_out);

class SharedMlp : public torch::nn::Module {
 public:
  SharedMlp(int in_channels, const std::vector<int>& widths, Norm norm = Norm::batch);
  /// `offset` (the scans' row ends) is needed by Norm::scan only.
  torch::Tensor forward(torch::Tensor x, const std::vector<std::int64_t>& offset = {});
  /// The encoder rows and the query rows of a batch through the same layers, each normalization
  /// taking the encoder rows' statistics (ScanNorm::forward_pair; BatchNorm uses its own).
  std::pair<torch::Tensor, torch::Tensor> forward_pair(torch::Tensor encoder, const std::vector<std::int64_t>& enc_offset,
                                                       torch::Tensor query, const std::vector<std::int64_t>& query_offset);
  /// Per scan, the channel-wise max over its rows of forward(x, offset): (scans, out_channels).
  /// Without autograd the last layer's output is never materialized normalized: the max of
  /// relu(a y + b) over rows is relu(a max(y) + b) for a >= 0 and relu(a min(y) + b) otherwise.
  torch::Tensor forward_max(torch::Tensor x, const std::vector<std::int64_t>& offset);
  int out_channels() const { return out_; }

  /// The per-channel (scale, shift) that layer i's normalization applies to its rows (one scan's
  /// rows for ScanNorm; BatchNorm's running statistics, the module being in eval mode).
  std::pair<torch::Tensor, torch::Tensor> layer_affine(std::size_t i, const torch::Tensor& rows) const;

 private:
  /// Without autograd (inference), each layer's normalization is folded into its linear map
  /// (one matrix product and an in-place ReLU per layer); the same values up to rounding.
  bool folded() const;
  torch::Tensor forward_layers(torch::Tensor x, const std::vector<std::int64_t>& offset, std::size_t layers);
  std::pair<torch::Tensor, torch::Tensor> forward_pair_folded(torch::Tensor encoder,
                                                              const std::vector<std::int64_t>& enc_offset,
                                                              torch::Tensor query,
                                                              const std::vector<std::int64_t>& query_offset);

  std::vector<torch::nn::Linear> linear_;
  std::vector<torch::nn::BatchNorm1d> bn_;  // one per layer with Norm::batch
  std::vector<ScanNorm> sn_;                // one per layer with Norm::scan
  int out_;
};

}  // namespace trussseg::learn
