#include "trussseg/learn/mlp.hpp"

#include <torch/nn/functional/activation.h>
#include <torch/torch.h>

#include "trussseg/core/error.hpp"
#include "trussseg/learn/batch.hpp"

namespace trussseg::learn {

ScanNormImpl::ScanNormImpl(int channels) {
  weight_ = register_parameter("weight", torch::ones({channels}));
  bias_ = register_parameter("bias", torch::zeros({channels}));
}

namespace {
/// Per-channel mean and 1 / standard deviation of the rows of r, both (1, channels).
std::pair<torch::Tensor, torch::Tensor> moments(const torch::Tensor& r) {
  const torch::Tensor mean = r.mean(0, /*keepdim=*/true);
  return {mean, torch::rsqrt((r - mean).pow(2).mean(0, /*keepdim=*/true) + 1e-5)};
}
}  // namespace

torch::Tensor ScanNormImpl::forward(const torch::Tensor& x, const std::vector<std::int64_t>& offset) {
  if (offset.empty() || offset.back() != x.size(0))
    throw std::logic_error("ScanNorm: the scan offsets do not cover the rows");
  std::vector<torch::Tensor> parts;
  parts.reserve(offset.size());
  std::int64_t begin = 0;
  for (std::int64_t end : offset) {
    const torch::Tensor s = x.slice(0, begin, end);
    const auto [mean, inv_std] = moments(s);
    parts.push_back((s - mean) * inv_std);
    begin = end;
  }
  return torch::cat(parts, 0) * weight_ + bias_;
}

std::pair<torch::Tensor, torch::Tensor> ScanNormImpl::forward_pair(const torch::Tensor& reference,
                                                                  const std::vector<std::int64_t>& ref_offset,
                                                                  const torch::Tensor& x,
                                                                  const std::vector<std::int64_t>& offset) {
  if (ref_offset.empty() || ref_offset.back() != reference.size(0) || offset.size() != ref_offset.size() ||
      offset.back() != x.size(0))
    throw std::logic_error("ScanNorm: the scan offsets do not cover the rows");
  std::vector<torch::Tensor> ref_parts, parts;
  ref_parts.reserve(offset.size());
  parts.reserve(offset.size());
  std::int64_t rb = 0, xb = 0;
  for (std::size_t b = 0; b < offset.size(); ++b) {
    const torch::Tensor r = reference.slice(0, rb, ref_offset[b]);
    const auto [mean, inv_std] = moments(r);
    ref_parts.push_back((r - mean) * inv_std);
    parts.push_back((x.slice(0, xb, offset[b]) - mean) * inv_std);
    rb = ref_offset[b];
    xb = offset[b];
  }
  return {torch::cat(ref_parts, 0) * weight_ + bias_, torch::cat(parts, 0) * weight_ + bias_};
}

std::pair<torch::Tensor, torch::Tensor> ScanNormImpl::affine(const torch::Tensor& rows) const {
  // var_mean: one pass for both moments, the population variance as moments() takes it.
  const auto [var, mean] = torch::var_mean(rows, {0}, /*unbiased=*/false, /*keepdim=*/true);
  const torch::Tensor scale = torch::rsqrt(var + 1e-5) * weight_;
  return {scale, bias_ - mean * scale};
}

namespace {
void check_offsets(const std::vector<std::int64_t>& offset, const torch::Tensor& x) {
  if (offset.empty() || offset.back() != x.size(0))
    throw std::logic_error("SharedMlp: the scan offsets do not cover the rows");
}
}  // namespace

SharedMlp::SharedMlp(int in_channels, const std::vector<int>& widths, Norm norm) : out_(in_channels) {
  for (std::size_t i = 0; i < widths.size(); ++i) {
    linear_.push_back(register_module("linear" + std::to_string(i), torch::nn::Linear(out_, widths[i])));
    if (norm == Norm::batch)
      bn_.push_back(register_module("bn" + std::to_string(i), torch::nn::BatchNorm1d(widths[i])));
    else
      sn_.push_back(register_module("sn" + std::to_string(i), ScanNorm(widths[i])));
    out_ = widths[i];
  }
}

void fold_scan_norm(const ScanNormImpl& norm, torch::Tensor encoder, const torch::Tensor& weight_t,
                    const torch::Tensor& bias, const torch::Tensor& query_in, torch::Tensor query_out) {
  const auto [scale, shift] = norm.affine(encoder);
  // The query rows take the encoder rows' normalization, folded into this scan's weights.
  if (query_in.size(0) > 0) torch::addmm_out(query_out, bias * scale + shift, query_in, weight_t * scale);
  encoder.mul_(scale).add_(shift);
}

bool SharedMlp::folded() const {
  // BatchNorm folds only with its running statistics (eval mode); ScanNorm's statistics are the
  // rows' own in training and inference alike.
  return !torch::GradMode::is_enabled() && (bn_.empty() || !is_training());
}

std::pair<torch::Tensor, torch::Tensor> SharedMlp::layer_affine(std::size_t i, const torch::Tensor& rows) const {
  if (!bn_.empty()) {
    const auto& bn = bn_[i];
    const torch::Tensor scale = bn->weight * torch::rsqrt(bn->running_var + bn->options.eps());
    return {scale, bn->bias - bn->running_mean * scale};
  }
  return sn_[i]->affine(rows);
}

torch::Tensor SharedMlp::forward_layers(torch::Tensor x, const std::vector<std::int64_t>& offset, std::size_t layers) {
  if (!folded()) {
    for (std::size_t i = 0; i < layers; ++i) {
      x = linear_[i]->forward(x);
      x = torch::relu(bn_.empty() ? sn_[i]->forward(x, offset) : bn_[i]->forward(x));
    }
    return x;
  }
  if (bn_.empty()) check_offsets(offset, x);
  for (std::size_t i = 0; i < layers; ++i) {
    auto& lin = linear_[i];
    if (!bn_.empty()) {  // one affine map for every row: fold it into the weights
      const auto [scale, shift] = layer_affine(i, {});
      x = torch::addmm(lin->bias * scale + shift, x, lin->weight.t() * scale).relu_();
      continue;
    }
    torch::Tensor y = lin->forward(x);
    std::int64_t begin = 0;
    for (std::int64_t end : offset) {
      torch::Tensor rows = y.slice(0, begin, end);
      const auto [scale, shift] = layer_affine(i, rows);
      rows.mul_(scale).add_(shift);
      begin = end;
    }
    x = y.relu_();
  }
  return x;
}

torch::Tensor SharedMlp::forward(torch::Tensor x, const std::vector<std::int64_t>& offset) {
  return forward_layers(std::move(x), offset, linear_.size());
}

torch::Tensor SharedMlp::forward_max(torch::Tensor x, const std::vector<std::int64_t>& offset) {
  check_offsets(offset, x);
  std::vector<torch::Tensor> per_scan;
  per_scan.reserve(offset.size());
  if (!folded()) {
    const torch::Tensor y = forward(std::move(x), offset);
    std::int64_t begin = 0;
    for (std::int64_t end : offset) {
      per_scan.push_back(std::get<0>(y.slice(0, begin, end).max(0, /*keepdim=*/true)));
      begin = end;
    }
    return torch::cat(per_scan, 0);
  }
  const std::size_t last = linear_.size() - 1;
  const torch::Tensor y = linear_[last]->forward(forward_layers(std::move(x), offset, last));
  std::int64_t begin = 0;
  for (std::int64_t end : offset) {
    const torch::Tensor rows = y.slice(0, begin, end);
    const auto [scale, shift] = layer_affine(last, rows);
    // Normalization and ReLU are monotonic per channel: increasing where scale >= 0, else decreasing.
    const torch::Tensor extreme = torch::where(scale >= 0, rows.amax(0, /*keepdim=*/true), rows.amin(0, /*keepdim=*/true));
    per_scan.push_back((extreme * scale + shift).relu_());
    begin = end;
  }
  return torch::cat(per_scan, 0);
}

std::pair<torch::Tensor, torch::Tensor> SharedMlp::forward_pair(torch::Tensor encoder,
                                                               const std::vector<std::int64_t>& enc_offset,
                                                               torch::Tensor query,
                                                               const std::vector<std::int64_t>& query_offset) {
  if (folded() && bn_.empty()) return forward_pair_folded(std::move(encoder), enc_offset, std::move(query), query_offset);
  if (folded()) return {forward(std::move(encoder)), forward(std::move(query))};  // BatchNorm: each its own rows
  for (std::size_t i = 0; i < linear_.size(); ++i) {
    encoder = linear_[i]->forward(encoder);
    query = linear_[i]->forward(query);
    if (bn_.empty()) {
      auto [e, q] = sn_[i]->forward_pair(encoder, enc_offset, query, query_offset);
      encoder = torch::relu(e);
      query = torch::relu(q);
    } else {
      encoder = torch::relu(bn_[i]->forward(encoder));
      query = torch::relu(bn_[i]->forward(query));
    }
  }
  return {encoder, query};
}

std::pair<torch::Tensor, torch::Tensor> SharedMlp::forward_pair_folded(torch::Tensor encoder,
                                                                      const std::vector<std::int64_t>& enc_offset,
                                                                      torch::Tensor query,
                                                                      const std::vector<std::int64_t>& query_offset) {
  check_offsets(enc_offset, encoder);
  check_offsets(query_offset, query);
  if (enc_offset.size() != query_offset.size()) throw std::logic_error("SharedMlp: encoder and query scans differ");
  for (std::size_t i = 0; i < linear_.size(); ++i) {
    auto& lin = linear_[i];
    torch::Tensor e = lin->forward(encoder);
    torch::Tensor q = torch::empty({query.size(0), e.size(1)}, query.options());
    const torch::Tensor weight_t = lin->weight.t();
    for (std::size_t b = 0; b < enc_offset.size(); ++b) {
      const std::int64_t q0 = begin_of(query_offset, b), q1 = query_offset[b];
      fold_scan_norm(*sn_[i], e.slice(0, begin_of(enc_offset, b), enc_offset[b]), weight_t, lin->bias,
                     query.slice(0, q0, q1), q.slice(0, q0, q1));
    }
    encoder = e.relu_();
    query = q.relu_();
  }
  return {encoder, query};
}

}  // namespace trussseg::learn
