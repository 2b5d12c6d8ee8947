#pragma once
// The Lovász-softmax loss (Berman et al., CVPR 2018): a convex surrogate of 1 - IoU per class,
// the second term of Point Transformer V3's training loss (Pointcept's LovaszLoss, multiclass,
// over the classes present in the labels).
#include <torch/types.h>

namespace trussseg::learn {

/// probs (N, K) class probabilities, labels (N) int64 in [0, K). Mean over the classes present in
/// `labels` of the Lovász extension of the Jaccard loss applied to |1[label = c] - probs[:, c]|.
/// 0 for no points. For probabilities of exactly 0 or 1 it equals the mean of 1 - IoU.
torch::Tensor lovasz_softmax(const torch::Tensor& probs, const torch::Tensor& labels);

}  // namespace trussseg::learn
