#include "trussseg/learn/mlp.hpp"

#include <torch/nn/functional/activation.h>

#include "trussseg/core/error.hpp"

namespace trussseg::learn {

Norm parse_norm(const std::string& name, const std::string& source) {
  if (name == "batch") return Norm::batch;
  if (name == "scan") return Norm::scan;
  throw InputError(source + ": normalization '" + name + "' is not batch or scan");
}

std::string to_string(Norm norm) { return norm == Norm::batch ? "batch" : "scan"; }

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

torch::Tensor SharedMlp::forward(torch::Tensor x, const std::vector<std::int64_t>& offset) {
  for (std::size_t i = 0; i < linear_.size(); ++i) {
    x = linear_[i]->forward(x);
    x = torch::relu(bn_.empty() ? sn_[i]->forward(x, offset) : bn_[i]->forward(x));
  }
  return x;
}

std::pair<torch::Tensor, torch::Tensor> SharedMlp::forward_pair(torch::Tensor encoder,
                                                               const std::vector<std::int64_t>& enc_offset,
                                                               torch::Tensor query,
                                                               const std::vector<std::int64_t>& query_offset) {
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

}  // namespace trussseg::learn
