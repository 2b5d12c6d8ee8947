#pragma once
// PointNet segmentation (Qi et al. 2017) without the input/feature transform networks: the scans
// share the sensor's vertical axis, so the only invariance worth learning is rotation about it,
// which augmentation provides.
#include "trussseg/learn/model.hpp"
#include "trussseg/learn/mlp.hpp"

namespace trussseg::learn {

/// local = MLP_local(feat); global = max over the scan's encoder points of MLP_global(local);
/// logit = head([local(query), global]). The head's first layer is split into a local and a global
/// part (W [l; g] = W_l l + W_g g), so that the global part is computed once per scan and the cost
/// per query point does not depend on the 1024-wide global vector. Normalization: PointNetSpec::norm;
/// with ScanNorm, query points are normalized with their scan's encoder-sample statistics.
class PointNetSeg : public SegmentationNet {
 public:
  explicit PointNetSeg(const ModelSpec& spec);
  torch::Tensor forward(const PointBatch& batch) override;
  bool centred_input() const override { return false; }

 private:
  torch::Tensor forward_folded(const torch::Tensor& encoder_local, const torch::Tensor& local,
                               const torch::Tensor& global, const PointBatch& batch);
  std::shared_ptr<SharedMlp> local_, global_, head_;
  torch::nn::Linear first_local_{nullptr}, first_global_{nullptr};
  torch::nn::BatchNorm1d first_bn_{nullptr};  // Norm::batch
  ScanNorm first_sn_{nullptr};                // Norm::scan
  torch::nn::Linear out_{nullptr};
};

}  // namespace trussseg::learn
