#include "trussseg/learn/lovasz.hpp"

#include <torch/torch.h>

namespace trussseg::learn {

namespace {

/// Gradient of the Lovász extension of the Jaccard loss at the errors sorted in decreasing order:
/// the Jaccard loss of each prefix minus that of the prefix one shorter.
torch::Tensor lovasz_grad(const torch::Tensor& gt_sorted) {
  const torch::Tensor gts = gt_sorted.sum();
  const torch::Tensor intersection = gts - gt_sorted.cumsum(0);
  const torch::Tensor uni = gts + (1 - gt_sorted).cumsum(0);
  torch::Tensor jaccard = 1 - intersection / uni;
  if (jaccard.numel() > 1) jaccard = torch::cat({jaccard.slice(0, 0, 1), jaccard.slice(0, 1) - jaccard.slice(0, 0, -1)});
  return jaccard;
}

}  // namespace

torch::Tensor lovasz_softmax(const torch::Tensor& probs, const torch::Tensor& labels) {
  if (probs.size(0) == 0) return probs.sum() * 0;
  std::vector<torch::Tensor> losses;
  for (std::int64_t c = 0; c < probs.size(1); ++c) {
    const torch::Tensor fg = (labels == c).to(probs.scalar_type());
    if (fg.sum().item<double>() == 0) continue;
    const torch::Tensor errors = (fg - probs.select(1, c)).abs();
    const auto [sorted, perm] = torch::sort(errors, 0, /*descending=*/true);
    losses.push_back(torch::dot(sorted, lovasz_grad(fg.index_select(0, perm))));
  }
  if (losses.empty()) return probs.sum() * 0;
  return torch::stack(losses).mean();
}

}  // namespace trussseg::learn
