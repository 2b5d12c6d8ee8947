#include "trussseg/learn/pointnet.hpp"

#include "trussseg/core/error.hpp"

namespace trussseg::learn {

PointNetSeg::PointNetSeg(const ModelSpec& spec) {
  if (spec.pn_local.empty() || spec.pn_global.empty() || spec.pn_head.empty())
    throw InputError("pointnet: the local, global and head MLPs need at least one layer each");
  local_ = register_module("local_mlp",
                           std::make_shared<SharedMlp>(channel_count(spec.features), spec.pn_local, spec.pn_norm));
  global_ = register_module("global_mlp", std::make_shared<SharedMlp>(local_->out_channels(), spec.pn_global, spec.pn_norm));
  const int first = spec.pn_head.front();
  first_local_ = register_module("head_first_local", torch::nn::Linear(local_->out_channels(), first));
  first_global_ = register_module(
      "head_first_global", torch::nn::Linear(torch::nn::LinearOptions(global_->out_channels(), first).bias(false)));
  if (spec.pn_norm == Norm::batch)
    first_bn_ = register_module("head_first_bn", torch::nn::BatchNorm1d(first));
  else
    first_sn_ = register_module("head_first_sn", ScanNorm(first));
  head_ = register_module("head", std::make_shared<SharedMlp>(
                                      first, std::vector<int>(spec.pn_head.begin() + 1, spec.pn_head.end()), spec.pn_norm));
  out_ = register_module("out", torch::nn::Linear(head_->out_channels(), 1));
}

torch::Tensor PointNetSeg::forward(const PointBatch& batch) {
  const auto& qoff = batch.qoffset();
  const torch::Tensor encoder_local = local_->forward(batch.feat, batch.offset);
  const torch::Tensor g = global_->forward(encoder_local, batch.offset);
  const torch::Tensor local = batch.has_query() ? local_->forward(batch.query_feat, qoff) : encoder_local;
  std::vector<torch::Tensor> per_scan;
  per_scan.reserve(qoff.size());
  const torch::Tensor local_part = first_local_->forward(local);
  for (std::size_t b = 0; b < batch.offset.size(); ++b) {
    const std::int64_t e0 = begin_of(batch.offset, b), e1 = batch.offset[b];
    const std::int64_t q0 = begin_of(qoff, b), q1 = qoff[b];
    const torch::Tensor global = std::get<0>(g.slice(0, e0, e1).max(0, /*keepdim=*/true));  // (1, G)
    per_scan.push_back(local_part.slice(0, q0, q1) + first_global_->forward(global));
  }
  const torch::Tensor first = torch::cat(per_scan, 0);
  torch::Tensor h = torch::relu(first_bn_ ? first_bn_->forward(first) : first_sn_->forward(first, qoff));
  return out_->forward(head_->forward(h, qoff)).squeeze(1);
}

}  // namespace trussseg::learn
