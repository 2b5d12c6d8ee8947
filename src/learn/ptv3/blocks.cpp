#include "trussseg/learn/ptv3/blocks.hpp"

#include <torch/torch.h>

#include <algorithm>

#include "trussseg/core/error.hpp"

namespace trussseg::learn::ptv3 {

namespace {

/// Rows of each batch index present, by increasing index (the order serializations put scans in).
std::vector<std::int64_t> batch_counts(const torch::Tensor& grid) {
  const std::int32_t* g = grid.data_ptr<std::int32_t>();
  std::vector<std::int64_t> per;
  for (std::int64_t i = 0; i < grid.size(0); ++i) {
    const std::int32_t b = g[4 * i];
    if (std::size_t(b) >= per.size()) per.resize(std::size_t(b) + 1, 0);
    ++per[std::size_t(b)];
  }
  std::vector<std::int64_t> counts;
  for (std::int64_t c : per)
    if (c > 0) counts.push_back(c);
  return counts;
}

/// inverse[order[k]] = k for each row of a (orders, N) permutation.
torch::Tensor invert(const torch::Tensor& order) {
  const torch::Tensor pos = torch::arange(order.size(1), order.options()).unsqueeze(0).expand_as(order).contiguous();
  return torch::empty_like(order).scatter_(1, order, pos);
}

/// Under bf16 products (learn/precision.hpp) a linear layer's output is bf16; the norms take fp32
/// (libtorch 1.13's CPU layer_norm and batch_norm refuse bf16 input with fp32 parameters) and
/// their statistics stay fp32. A no-op in fp32.
torch::Tensor fp32(const torch::Tensor& x) { return x.to(torch::kFloat32); }

}  // namespace

SerializedPoints serialize_points(const torch::Tensor& grid_in, const torch::Tensor& feat, const std::vector<SerialOrder>& orders) {
  if (orders.empty()) throw InputError("ptv3: at least one serialization order");
  SerializedPoints p;
  p.grid = grid_in.to(torch::kCPU, torch::kInt32).contiguous();
  if (p.grid.dim() != 2 || p.grid.size(1) != 4) throw InputError("ptv3: grid coordinates must be (N, 4) batch, x, y, z");
  const std::int64_t n = p.grid.size(0);
  if (feat.size(0) != n) throw InputError("ptv3: one feature row per grid row");
  if (n > 0 && p.grid.select(1, 0).min().item<std::int32_t>() < 0) throw InputError("ptv3: negative batch index");
  const std::int64_t max_coord = n > 0 ? p.grid.slice(1, 1, 4).max().item<std::int32_t>() : 0;
  p.depth = serialization_depth(max_coord);
  p.orders = orders;
  p.feat = feat;
  p.code = torch::empty({std::int64_t(orders.size()), n}, torch::kInt64);
  p.order = torch::empty_like(p.code);
  p.inverse = torch::empty_like(p.code);
  const std::span<const std::int32_t> c(p.grid.data_ptr<std::int32_t>(), std::size_t(4 * n));
  for (std::size_t k = 0; k < orders.size(); ++k) {
    const Serialization s = serialize(c, orders[k], p.depth);
    std::copy(s.code.begin(), s.code.end(), p.code[std::int64_t(k)].data_ptr<std::int64_t>());
    std::copy(s.order.begin(), s.order.end(), p.order[std::int64_t(k)].data_ptr<std::int64_t>());
    std::copy(s.inverse.begin(), s.inverse.end(), p.inverse[std::int64_t(k)].data_ptr<std::int64_t>());
  }
  p.counts = batch_counts(p.grid);
  p.manager = std::make_shared<sparse::CoordinateManager>(p.grid, feat.device());
  return p;
}

void shuffle_orders(SerializedPoints& p, std::mt19937_64& rng) {
  std::vector<std::int64_t> perm(p.orders.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = std::int64_t(i);
  std::shuffle(perm.begin(), perm.end(), rng);
  std::vector<SerialOrder> orders;
  for (std::int64_t i : perm) orders.push_back(p.orders[std::size_t(i)]);
  const torch::Tensor idx = torch::tensor(perm, torch::kInt64);
  p.orders = orders;
  p.code = p.code.index_select(0, idx);
  p.order = p.order.index_select(0, idx);
  p.inverse = p.inverse.index_select(0, idx);
}

torch::Tensor drop_path(const torch::Tensor& x, double p, bool training) {
  if (!training || p <= 0) return x;
  const double keep = 1 - p;
  const torch::Tensor mask = torch::bernoulli(torch::full({x.size(0), 1}, keep, x.options()));
  return x * mask / keep;
}

torch::nn::BatchNorm1d ptv3_batch_norm(int channels) {
  return torch::nn::BatchNorm1d(torch::nn::BatchNormOptions(channels).eps(1e-3).momentum(0.01));
}

BlockImpl::BlockImpl(const BlockOptions& o) : options_(o) {
  const int c = o.channels;
  cpe_conv = register_module("cpe_conv", sparse::SparseConv(sparse::SparseConvOptions(c, c, 3).with_bias()));
  cpe_linear = register_module("cpe_linear", torch::nn::Linear(c, c));
  cpe_norm = register_module("cpe_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({c})));
  norm1 = register_module("norm1", torch::nn::LayerNorm(torch::nn::LayerNormOptions({c})));
  SerializedAttentionOptions ao(c, o.heads, o.patch_size);
  ao.kernel = o.kernel;
  attn = register_module("attn", SerializedAttention(ao));
  norm2 = register_module("norm2", torch::nn::LayerNorm(torch::nn::LayerNormOptions({c})));
  const int hidden = int(double(c) * o.mlp_ratio);
  fc1 = register_module("fc1", torch::nn::Linear(c, hidden));
  fc2 = register_module("fc2", torch::nn::Linear(hidden, c));
}

torch::Tensor BlockImpl::forward(const SerializedPoints& p) {
  torch::Tensor x = p.feat;
  x = x + cpe_norm->forward(fp32(cpe_linear->forward(cpe_conv->forward(p.sparse()).feats)));
  const std::int64_t k = options_.order_index % std::int64_t(p.orders.size());
  const torch::Tensor a = attn->forward(norm1->forward(fp32(x)), p.order[k], p.inverse[k], p.counts);
  x = x + drop_path(a, options_.drop_path, is_training());
  const torch::Tensor m = fc2->forward(torch::gelu(fc1->forward(norm2->forward(fp32(x)))));
  return x + drop_path(m, options_.drop_path, is_training());
}

PoolingParents pooling_parents(const SerializedPoints& p) {
  const std::int64_t n = p.code.size(1);
  const torch::Tensor parent_code = torch::div(p.code[0], 8, "floor");
  const auto [unique, cluster, counts] = torch::_unique2(parent_code, /*sorted=*/true, /*return_inverse=*/true, false);
  const std::int64_t m = unique.numel();
  const torch::Tensor head = torch::full({m}, n, torch::kInt64).scatter_reduce(0, cluster, torch::arange(n, torch::kInt64), "amin");
  return {cluster, head};
}

PoolingImpl::PoolingImpl(int in, int out) {
  proj = register_module("proj", torch::nn::Linear(in, out));
  norm = register_module("norm", ptv3_batch_norm(out));
}

std::pair<SerializedPoints, torch::Tensor> PoolingImpl::forward(const SerializedPoints& p) {
  const PoolingParents parents = pooling_parents(p);
  const std::int64_t m = parents.head.numel();
  SerializedPoints q;
  q.orders = p.orders;
  q.depth = std::max(0, p.depth - 1);
  q.grid = p.grid.index_select(0, parents.head).contiguous();
  std::int32_t* g = q.grid.data_ptr<std::int32_t>();
  for (std::int64_t i = 0; i < m; ++i)
    for (int a = 1; a < 4; ++a) g[4 * i + a] >>= 1;
  q.code = torch::div(p.code.index_select(1, parents.head), 8, "floor");
  q.order = torch::argsort(q.code, /*dim=*/std::int64_t(1));
  q.inverse = invert(q.order);
  q.counts = batch_counts(q.grid);
  q.manager = std::make_shared<sparse::CoordinateManager>(q.grid, p.feat.device());
  const torch::Tensor x = proj->forward(p.feat);
  const torch::Tensor cl = parents.cluster.to(x.device());
  const torch::Tensor pooled = torch::zeros({m, x.size(1)}, x.options())
                                   .scatter_reduce(0, cl.unsqueeze(1).expand_as(x), x, "amax", /*include_self=*/false);
  q.feat = torch::gelu(norm->forward(fp32(pooled)));
  return {std::move(q), parents.cluster};
}

UnpoolingImpl::UnpoolingImpl(int in, int skip, int out) {
  proj = register_module("proj", torch::nn::Linear(in, out));
  norm = register_module("norm", ptv3_batch_norm(out));
  proj_skip = register_module("proj_skip", torch::nn::Linear(skip, out));
  norm_skip = register_module("norm_skip", ptv3_batch_norm(out));
}

torch::Tensor UnpoolingImpl::forward(const torch::Tensor& coarse, const SerializedPoints& fine, const torch::Tensor& cluster) {
  const torch::Tensor up = torch::gelu(norm->forward(fp32(proj->forward(coarse))));
  const torch::Tensor skip = torch::gelu(norm_skip->forward(fp32(proj_skip->forward(fine.feat))));
  return skip + up.index_select(0, cluster.to(up.device()));
}

EmbeddingImpl::EmbeddingImpl(int in, int channels, int kernel) {
  conv = register_module("conv", sparse::SparseConv(sparse::SparseConvOptions(in, channels, kernel)));
  norm = register_module("norm", ptv3_batch_norm(channels));
}

torch::Tensor EmbeddingImpl::forward(const SerializedPoints& p) {
  return torch::gelu(norm->forward(fp32(conv->forward(p.sparse()).feats)));
}

}  // namespace trussseg::learn::ptv3
