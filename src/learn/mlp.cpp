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

torch::Tensor ScanNormImpl::forward(const torch::Tensor& x, const std::vector<std::int64_t>& offset) {
  if (offset.empty() || offset.back() != x.size(0))
    throw std::logic_error("ScanNorm: the scan offsets do not cover the rows");
  std::vector<torch::Tensor> parts;
  parts.reserve(offset.size());
  std::int64_t begin = 0;
  for (std::int64_t end : offset) {
    const torch::Tensor s = x.slice(0, begin, end);
    const torch::Tensor centred = s - s.mean(0, /*keepdim=*/true);
    const torch::Tensor var = centred.pow(2).mean(0, /*keepdim=*/true);
    parts.push_back(centred * torch::rsqrt(var + 1e-5));
    begin = end;
  }
  return torch::cat(parts, 0) * weight_ + bias_;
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

}  // namespace trussseg::learn
