#include "trussseg/learn/ptv3/attention.hpp"

#include <torch/torch.h>

#include <cmath>
#include <map>

#include "trussseg/core/error.hpp"

namespace trussseg::learn::ptv3 {

namespace {
/// Attention scores held at once in inference (elements): 8 M, 32 MB in fp32.
constexpr std::int64_t kScoreBudget = std::int64_t(8) << 20;
}  // namespace

PatchLayout patch_layout(const std::vector<std::int64_t>& counts, std::int64_t k) {
  if (k < 1) throw InputError("patch attention: patch size must be positive");
  PatchLayout l;
  std::int64_t first = 0;  // position of the scan's first point
  for (const std::int64_t n : counts) {
    if (n < 0) throw InputError("patch attention: negative point count");
    if (n == 0) continue;
    const std::int64_t slot0 = std::int64_t(l.pad.size());
    const std::int64_t padded = n <= k ? n : (n + k - 1) / k * k;
    for (std::int64_t s = 0; s < padded; ++s) {
      // A slot past the scan's points takes the point patch_size slots earlier; n > k there, so
      // that slot is a real one of the previous patch.
      const std::int64_t j = s < n ? s : s - k;
      l.pad.push_back(first + j);
    }
    for (std::int64_t i = 0; i < n; ++i) l.unpad.push_back(slot0 + i);
    for (std::int64_t s = 0; s < padded; s += k) l.patch_start.push_back(slot0 + s);
    first += n;
  }
  l.patch_start.push_back(std::int64_t(l.pad.size()));
  return l;
}

torch::Tensor softmax_attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                                AttentionKernel kernel) {
  if (kernel == AttentionKernel::sdpa) return std::get<0>(at::_scaled_dot_product_attention(q, k, v));
  const double scale = 1.0 / std::sqrt(double(q.size(-1)));
  return torch::matmul(torch::softmax(torch::matmul(q * scale, k.transpose(-2, -1)), -1), v);
}

SerializedAttentionImpl::SerializedAttentionImpl(const SerializedAttentionOptions& o) : options_(o) {
  if (o.channels < 1 || o.heads < 1 || o.channels % o.heads != 0)
    throw InputError("patch attention: channels (" + std::to_string(o.channels) + ") must be a positive multiple of heads (" +
                     std::to_string(o.heads) + ")");
  if (o.patch_size < 1) throw InputError("patch attention: patch size must be positive");
  qkv = register_module("qkv", torch::nn::Linear(torch::nn::LinearOptions(o.channels, 3 * o.channels).bias(o.qkv_bias)));
  proj = register_module("proj", torch::nn::Linear(o.channels, o.channels));
}

torch::Tensor SerializedAttentionImpl::forward(const torch::Tensor& feat, const torch::Tensor& order,
                                               const torch::Tensor& inverse, const std::vector<std::int64_t>& counts) {
  const std::int64_t n = feat.size(0), c = options_.channels, h = options_.heads, d = c / h;
  const PatchLayout layout = patch_layout(counts, options_.patch_size);
  if (std::int64_t(layout.unpad.size()) != n || order.numel() != n || inverse.numel() != n)
    throw InputError("patch attention: order, inverse and counts must cover the " + std::to_string(n) + " rows");
  const torch::Device dev = feat.device();
  // Copies: autograd keeps index tensors for the backward pass, after the layout is gone.
  auto to_tensor = [&](const std::vector<std::int64_t>& v) {
    return torch::from_blob(const_cast<std::int64_t*>(v.data()), {std::int64_t(v.size())}, torch::kInt64).to(dev, torch::kInt64, false, true);
  };
  const torch::Tensor slot_rows = order.to(dev).index_select(0, to_tensor(layout.pad));  // row of each slot
  const torch::Tensor qkv_slots = qkv->forward(feat).index_select(0, slot_rows);       // (P, 3C)
  // Patches grouped by length (all full but those of scans shorter than a patch), one batched
  // attention per length.
  std::map<std::int64_t, std::vector<std::int64_t>> by_length;
  for (std::size_t p = 0; p + 1 < layout.patch_start.size(); ++p)
    by_length[layout.patch_start[p + 1] - layout.patch_start[p]].push_back(layout.patch_start[p]);
  std::vector<torch::Tensor> outs, slots;
  for (const auto& [len, starts] : by_length) {
    const torch::Tensor start = to_tensor(starts);
    const torch::Tensor idx = (start.unsqueeze(1) + torch::arange(len, start.options()).unsqueeze(0)).reshape({-1});
    const std::int64_t patches = std::int64_t(starts.size());
    // Without gradients the patches go through a few at a time: the (patches, H, len, len) scores
    // of a whole scan (gigabytes for 1024-point patches) never exist at once, and each chunk
    // reuses the blocks the previous one freed.
    const std::int64_t chunk = torch::GradMode::is_enabled() ? patches : std::max<std::int64_t>(1, kScoreBudget / (h * len * len));
    for (std::int64_t first = 0; first < patches; first += chunk) {
      const std::int64_t m = std::min(chunk, patches - first);
      const torch::Tensor rows = idx.narrow(0, first * len, m * len);
      // (m, len, 3, H, d) -> three (m, H, len, d)
      const torch::Tensor t = qkv_slots.index_select(0, rows).reshape({m, len, 3, h, d}).permute({2, 0, 3, 1, 4});
      const torch::Tensor o = softmax_attention(t[0], t[1], t[2], options_.kernel);  // (m, H, len, d)
      outs.push_back(o.transpose(1, 2).reshape({-1, c}));
    }
    slots.push_back(idx);
  }
  torch::Tensor out_slots = outs.size() == 1 ? outs[0] : torch::cat(outs);
  const torch::Tensor slot_of = slots.size() == 1 ? slots[0] : torch::cat(slots);
  // Row r reads its own slot unpad[inverse[r]]; out_slots is in slot_of's order, so invert it.
  const torch::Tensor where = torch::empty_like(slot_of).index_put_({slot_of}, torch::arange(slot_of.numel(), slot_of.options()));
  const torch::Tensor row_slot = to_tensor(layout.unpad).index_select(0, inverse.to(dev));
  return proj->forward(out_slots.index_select(0, where.index_select(0, row_slot)));
}

}  // namespace trussseg::learn::ptv3
