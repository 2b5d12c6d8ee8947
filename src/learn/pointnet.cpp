#include "trussseg/learn/pointnet.hpp"

#include <torch/torch.h>

#include <tuple>

#include "trussseg/core/error.hpp"

namespace trussseg::learn {

PointNetSeg::PointNetSeg(const ModelSpec& model) {
  const PointNetSpec& spec = std::get<PointNetSpec>(model.arch);
  if (spec.local.empty() || spec.global.empty() || spec.head.empty())
    throw InputError("pointnet: the local, global and head MLPs need at least one layer each");
  local_ = register_module("local_mlp",
                           std::make_shared<SharedMlp>(channel_count(model.features), spec.local, spec.norm));
  global_ = register_module("global_mlp", std::make_shared<SharedMlp>(local_->out_channels(), spec.global, spec.norm));
  const int first = spec.head.front();
  first_local_ = register_module("head_first_local", torch::nn::Linear(local_->out_channels(), first));
  first_global_ = register_module(
      "head_first_global", torch::nn::Linear(torch::nn::LinearOptions(global_->out_channels(), first).bias(false)));
  if (spec.norm == Norm::batch)
    first_bn_ = register_module("head_first_bn", torch::nn::BatchNorm1d(first));
  else
    first_sn_ = register_module("head_first_sn", ScanNorm(first));
  head_ = register_module("head", std::make_shared<SharedMlp>(
                                      first, std::vector<int>(spec.head.begin() + 1, spec.head.end()), spec.norm));
  out_ = register_module("out", torch::nn::Linear(head_->out_channels(), 1));
}

torch::Tensor PointNetSeg::forward(const PointBatch& batch) {
  const auto& qoff = batch.qoffset();
  const bool separate = batch.has_query();
  // With separate query points, every normalization takes the statistics of the encoder rows
  // (SharedMlp::forward_pair): in training the points scored are the encoder sample itself, so
  // this is what the weights expect, whether the queries are the whole scan or a block's core.
  torch::Tensor encoder_local, local;
  if (separate)
    std::tie(encoder_local, local) = local_->forward_pair(batch.feat, batch.offset, batch.query_feat, qoff);
  else
    encoder_local = local = local_->forward(batch.feat, batch.offset);
  // The head's first layer: its global part, one row per scan.
  const torch::Tensor global = first_global_->forward(global_->forward_max(encoder_local, batch.offset));
  if (separate && first_sn_ && !torch::GradMode::is_enabled()) return forward_folded(encoder_local, local, global, batch);
  std::vector<torch::Tensor> per_scan, per_scan_encoder;
  per_scan.reserve(qoff.size());
  const torch::Tensor local_part = first_local_->forward(local);
  const torch::Tensor encoder_part = separate ? first_local_->forward(encoder_local) : local_part;
  for (std::size_t b = 0; b < batch.offset.size(); ++b) {
    const torch::Tensor g = global.slice(0, std::int64_t(b), std::int64_t(b) + 1);
    per_scan.push_back(local_part.slice(0, begin_of(qoff, b), qoff[b]) + g);
    if (separate) per_scan_encoder.push_back(encoder_part.slice(0, begin_of(batch.offset, b), batch.offset[b]) + g);
  }
  const torch::Tensor first = torch::cat(per_scan, 0);
  if (!separate || first_bn_) {
    const torch::Tensor h = torch::relu(first_bn_ ? first_bn_->forward(first) : first_sn_->forward(first, qoff));
    return out_->forward(head_->forward(h, qoff)).squeeze(1);
  }
  auto [fe, fq] = first_sn_->forward_pair(torch::cat(per_scan_encoder, 0), batch.offset, first, qoff);
  // The head runs on the encoder rows only for their statistics.
  return out_->forward(head_->forward_pair(torch::relu(fe), batch.offset, torch::relu(fq), qoff).second).squeeze(1);
}

torch::Tensor PointNetSeg::forward_folded(const torch::Tensor& encoder_local, const torch::Tensor& local,
                                          const torch::Tensor& global, const PointBatch& batch) {
  // As forward's ScanNorm path, with the head's first normalization folded into its weights per
  // scan (SharedMlp::forward_pair does the same for the other layers): the query rows go through
  // one matrix product and an in-place ReLU, never through separate normalization passes.
  const auto& qoff = batch.qoffset();
  torch::Tensor e = first_local_->forward(encoder_local);
  torch::Tensor q = torch::empty({local.size(0), e.size(1)}, local.options());
  const torch::Tensor weight_t = first_local_->weight.t();
  for (std::size_t b = 0; b < batch.offset.size(); ++b) {
    const torch::Tensor g = global.slice(0, std::int64_t(b), std::int64_t(b) + 1);
    torch::Tensor rows = e.slice(0, begin_of(batch.offset, b), batch.offset[b]);
    rows.add_(g);  // the scan's global part joins the bias of its rows
    const std::int64_t q0 = begin_of(qoff, b), q1 = qoff[b];
    fold_scan_norm(*first_sn_, rows, weight_t, first_local_->bias + g, local.slice(0, q0, q1), q.slice(0, q0, q1));
  }
  return out_->forward(head_->forward_pair(e.relu_(), batch.offset, q.relu_(), qoff).second).squeeze(1);
}

}  // namespace trussseg::learn
