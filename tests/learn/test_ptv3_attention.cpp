// PTv3 serialized patch attention against naive attention written from its definition: one
// softmax per head over the members of the point's patch, members read off the order directly
// (a patch of patch_size consecutive positions; a scan's last, short patch replaced by its last
// patch_size points, which is what Pointcept's padding amounts to; a scan of at most patch_size
// points is one patch).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <numeric>
#include <random>

#include "trussseg/core/error.hpp"
#include "trussseg/learn/ptv3/attention.hpp"

using namespace trussseg;
using namespace trussseg::learn::ptv3;

namespace {

/// Rows of each scan are contiguous in `rows`; a random order inside each scan.
struct Ordering {
  torch::Tensor order, inverse;
};

Ordering random_order(const std::vector<std::int64_t>& counts, unsigned seed) {
  std::vector<std::int64_t> order;
  std::mt19937 rng(seed);
  std::int64_t first = 0;
  for (std::int64_t n : counts) {
    std::vector<std::int64_t> o(static_cast<std::size_t>(n));
    std::iota(o.begin(), o.end(), first);
    std::shuffle(o.begin(), o.end(), rng);
    order.insert(order.end(), o.begin(), o.end());
    first += n;
  }
  const std::int64_t n = std::int64_t(order.size());
  torch::Tensor t = torch::tensor(order, torch::kInt64);
  torch::Tensor inv = torch::empty({n}, torch::kInt64);
  for (std::int64_t k = 0; k < n; ++k) inv[order[std::size_t(k)]] = k;
  return {t, inv};
}

/// Naive patch attention: for every point, its members' q, k, v from the module's weights.
torch::Tensor naive(SerializedAttention& m, const torch::Tensor& feat, const Ordering& o, const std::vector<std::int64_t>& counts,
                    std::int64_t k) {
  const auto& opt = m->options();
  const std::int64_t c = opt.channels, h = opt.heads, d = c / h;
  const torch::Tensor qkv = torch::matmul(feat, m->qkv->weight.t()) + m->qkv->bias;
  torch::Tensor out = torch::zeros({feat.size(0), c}, torch::kFloat64);
  std::int64_t first = 0;
  for (std::int64_t n : counts) {
    for (std::int64_t i = 0; i < n; ++i) {
      std::int64_t lo = 0, hi = n;
      if (n > k) {
        lo = i / k * k;
        hi = lo + k;
        if (hi > n) { hi = n; lo = n - k; }
      }
      const std::int64_t row = o.order[first + i].item<std::int64_t>();
      for (std::int64_t head = 0; head < h; ++head) {
        std::vector<double> logits;
        for (std::int64_t j = lo; j < hi; ++j) {
          const std::int64_t r2 = o.order[first + j].item<std::int64_t>();
          double dot = 0;
          for (std::int64_t e = 0; e < d; ++e)
            dot += qkv[row][head * d + e].item<double>() * qkv[r2][c + head * d + e].item<double>();
          logits.push_back(dot / std::sqrt(double(d)));
        }
        const double mx = *std::max_element(logits.begin(), logits.end());
        double z = 0;
        for (double& l : logits) z += (l = std::exp(l - mx));
        for (std::int64_t j = lo; j < hi; ++j) {
          const std::int64_t r2 = o.order[first + j].item<std::int64_t>();
          for (std::int64_t e = 0; e < d; ++e)
            out[row][head * d + e] += logits[std::size_t(j - lo)] / z * qkv[r2][2 * c + head * d + e].item<double>();
        }
      }
    }
    first += n;
  }
  return torch::matmul(out, m->proj->weight.t().to(torch::kFloat64)) + m->proj->bias.to(torch::kFloat64);
}

SerializedAttention make(int c, int h, int k) {
  torch::manual_seed(5);
  SerializedAttention m(SerializedAttentionOptions(c, h, k));
  // Non-zero biases, so that a missing bias would show.
  torch::NoGradGuard g;
  m->qkv->bias.uniform_(-0.5, 0.5);
  m->proj->bias.uniform_(-0.5, 0.5);
  return m;
}

}  // namespace

TEST(Ptv3Attention, LayoutPadsTheLastPatchWithThePointsOnePatchEarlier) {
  const PatchLayout a = patch_layout({7}, 3);
  EXPECT_EQ(a.pad, (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6, 4, 5}));
  EXPECT_EQ(a.unpad, (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(a.patch_start, (std::vector<std::int64_t>{0, 3, 6, 9}));
  // A scan no longer than a patch is one short patch; a scan of exactly k patches is not padded.
  const PatchLayout b = patch_layout({2, 7, 3}, 3);
  EXPECT_EQ(b.pad, (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 6, 7, 9, 10, 11}));
  EXPECT_EQ(b.unpad, (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 11, 12, 13}));
  EXPECT_EQ(b.patch_start, (std::vector<std::int64_t>{0, 2, 5, 8, 11, 14}));
  EXPECT_THROW(patch_layout({3}, 0), InputError);
}

TEST(Ptv3Attention, OnePatchIsPlainFullSoftmaxAttention) {
  const std::vector<std::int64_t> counts{19};
  SerializedAttention m = make(8, 2, 32);
  torch::manual_seed(1);
  const torch::Tensor feat = torch::randn({19, 8});
  const Ordering o = random_order(counts, 2);
  const torch::Tensor got = m->forward(feat, o.order, o.inverse, counts);
  // Full attention needs no order at all.
  const torch::Tensor qkv = m->qkv->forward(feat).reshape({19, 3, 2, 4}).permute({1, 2, 0, 3});  // (3, H, N, d)
  const torch::Tensor att = torch::softmax(torch::matmul(qkv[0], qkv[1].transpose(1, 2)) / 2.0, -1);
  const torch::Tensor want = m->proj->forward(torch::matmul(att, qkv[2]).permute({1, 0, 2}).reshape({19, 8}));
  EXPECT_TRUE(torch::allclose(got, want, 1e-5, 1e-5)) << (got - want).abs().max();
}

TEST(Ptv3Attention, PatchesEqualANaiveLoopAndPaddingIsNeverWrittenBack) {
  // Scans of 13 (two full patches and a padded one), 3 (shorter than a patch) and 10 (exactly two).
  const std::vector<std::int64_t> counts{13, 3, 10};
  SerializedAttention m = make(6, 3, 5);
  torch::manual_seed(3);
  const torch::Tensor feat = torch::randn({26, 6});
  const Ordering o = random_order(counts, 4);
  const torch::Tensor want = naive(m, feat.to(torch::kFloat64).to(torch::kFloat32), o, counts, 5);
  for (AttentionKernel kernel : {AttentionKernel::matmul, AttentionKernel::sdpa}) {
    SerializedAttentionOptions opt = m->options();
    opt.kernel = kernel;
    SerializedAttention m2(opt);
    torch::NoGradGuard g;
    auto target = m2->named_parameters();
    for (const auto& item : m->named_parameters()) target[item.key()].copy_(item.value());
    const torch::Tensor got = m2->forward(feat, o.order, o.inverse, counts).to(torch::kFloat64);
    EXPECT_TRUE(torch::allclose(got, want, 1e-4, 1e-4)) << int(kernel) << ": " << (got - want).abs().max();
  }
}

// Inference runs a scan's patches a few at a time (here 8 heads x 1024^2 scores: one patch per
// chunk); the result is the one pass over all patches that training makes.
TEST(Ptv3Attention, InferenceInChunksOfPatchesEqualsTheWholePass) {
  const std::vector<std::int64_t> counts{3 * 1024 + 100, 700};
  SerializedAttention m = make(16, 8, 1024);
  torch::manual_seed(5);
  const torch::Tensor feat = torch::randn({counts[0] + counts[1], 16});
  const Ordering o = random_order(counts, 6);
  const torch::Tensor whole = m->forward(feat, o.order, o.inverse, counts).detach();
  torch::NoGradGuard no_grad;
  const torch::Tensor chunked = m->forward(feat, o.order, o.inverse, counts);
  EXPECT_TRUE(torch::allclose(chunked, whole, 1e-5, 1e-6)) << (chunked - whole).abs().max();
}

TEST(Ptv3Attention, GradientsStayInsideThePatch) {
  const std::vector<std::int64_t> counts{12};
  SerializedAttention m = make(4, 1, 4);
  const torch::Tensor feat = torch::randn({12, 4}).requires_grad_(true);
  const Ordering o = random_order(counts, 9);
  const torch::Tensor out = m->forward(feat, o.order, o.inverse, counts);
  // The point at position 5 sits in the patch of positions 4..7.
  const std::int64_t row = o.order[5].item<std::int64_t>();
  out[row].sum().backward();
  for (std::int64_t pos = 0; pos < 12; ++pos) {
    const double g = feat.grad()[o.order[pos].item<std::int64_t>()].abs().sum().item<double>();
    if (pos >= 4 && pos < 8) {
      EXPECT_GT(g, 0) << pos;
    } else {
      EXPECT_EQ(g, 0) << pos;
    }
  }
}

TEST(Ptv3Attention, RefusesBadShapes) {
  EXPECT_THROW(SerializedAttention(SerializedAttentionOptions(6, 4, 8)), InputError);
  SerializedAttention m = make(4, 2, 4);
  const Ordering o = random_order({5}, 1);
  EXPECT_THROW(m->forward(torch::randn({5, 4}), o.order, o.inverse, {4}), InputError);
}
