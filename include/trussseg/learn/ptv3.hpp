#pragma once
// Point Transformer V3 (Wu et al., CVPR 2024), the paper's §4.4 network, as Pointcept's PT-v3m1
// with the configuration the paper trained (model.hpp, PTv3Spec): grid sampling, serialization
// (ptv3/serialization.hpp), an embedding stem, an encoder of serialized pooling + transformer
// blocks per stage, a decoder of unpooling + blocks, and a linear head to two classes.
//
// Input as MinkUNet's (minkunet.hpp): each scan's points fall into cells of PTv3Spec::grid metres
// (floor(p / grid), minus the scan's smallest cell so that codes see non-negative coordinates, as
// Pointcept's GridSample makes them); a cell's features are the mean of its points'; every point
// gets its cell's prediction. The two class logits are returned as one binary logit, their
// difference: sigmoid(l1 - l0) is the softmax probability of the structure class, so logit > 0 is
// the argmax and cross-entropy over two classes equals the binary cross-entropy of the difference.
#include <random>

#include "trussseg/learn/model.hpp"
#include "trussseg/learn/ptv3/blocks.hpp"

namespace trussseg::learn {

class PointTransformerV3 : public SegmentationNet {
 public:
  explicit PointTransformerV3(const ModelSpec& spec);
  torch::Tensor forward(const PointBatch& batch) override;
  bool centred_input() const override { return false; }
  /// The network on cells: (N, 4) int batch/x/y/z grid coordinates (unique, >= 0) and (N, C)
  /// features -> (N, 2) class logits.
  torch::Tensor forward_cells(const torch::Tensor& grid, const torch::Tensor& feats);
  /// Parameters of the transformer blocks (xCPE, attention, MLP and their norms: Pointcept's
  /// param_dicts keyword "block"), which its training puts in their own group at a tenth of the
  /// learning rate; and all the others (stem, pooling, unpooling, head).
  std::pair<std::vector<torch::Tensor>, std::vector<torch::Tensor>> block_and_other_parameters();

 private:
  struct Stage {
    ptv3::Pooling pool{nullptr};      // encoder stages after the first
    ptv3::Unpooling unpool{nullptr};  // decoder stages
    std::vector<ptv3::Block> blocks;
  };
  PTv3Spec spec_;
  std::vector<ptv3::SerialOrder> orders_;
  ptv3::Embedding embedding_{nullptr};
  std::vector<Stage> encoder_, decoder_;  // decoder_[s] returns to encoder stage s
  torch::nn::Linear head_{nullptr};
  std::mt19937_64 order_rng_;
};

}  // namespace trussseg::learn
