// bf16 products (learn/precision.hpp): every sparse-convolution layer shape and its gradients within
// a stated tolerance of the fp32 engine (itself tested against libtorch's dense conv3d in
// test_sparse_conv.cpp), a short training run's loss curve within a band of fp32's, the option's
// spelling, and the scope restoring what it found.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <random>

#include "trussseg/core/error.hpp"
#include "trussseg/learn/precision.hpp"
#include "trussseg/learn/sparse/conv.hpp"
#include "voxel_net_fixtures.hpp"

using namespace trussseg;
using namespace trussseg::learn;
using namespace trussseg::learn::fixtures;

namespace {

/// 2000 distinct random sites of a 24^3 grid, one batch.
torch::Tensor sites(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> c(0, 23);
  std::set<std::tuple<int, int, int>> seen;
  std::vector<std::int32_t> out;
  while (seen.size() < 2000) {
    const auto t = std::make_tuple(c(rng), c(rng), c(rng));
    if (seen.insert(t).second) out.insert(out.end(), {0, std::get<0>(t), std::get<1>(t), std::get<2>(t)});
  }
  return torch::from_blob(out.data(), {2000, 4}, torch::kInt32).clone();
}

/// Largest absolute difference relative to the largest magnitude of the fp32 result.
double relative_error(const torch::Tensor& fp32, const torch::Tensor& bf16) {
  return (fp32 - bf16).abs().max().item<double>() / fp32.abs().max().item<double>();
}

struct Pass {
  torch::Tensor out, grad_x, grad_w;
};

/// One layer's output and the gradients of a fixed random linear loss, in `p`.
Pass run_layer(sparse::SparseConv& conv, const sparse::SparseTensor& x, const torch::Tensor& probe, Precision p) {
  const torch::Tensor feats = x.feats.detach().clone().requires_grad_(true);
  conv->weight.mutable_grad() = torch::Tensor();
  torch::Tensor out;
  {
    const PrecisionScope scope(p);
    out = conv->forward(x.with(feats)).feats;
  }
  (out * probe).sum().backward();
  return {out.detach(), feats.grad(), conv->weight.grad().clone()};
}

}  // namespace

TEST(Precision, OptionSpellings) {
  EXPECT_EQ(parse_precision("fp32"), Precision::fp32);
  EXPECT_EQ(parse_precision("bf16"), Precision::bf16);
  EXPECT_EQ(to_string(Precision::bf16), "bf16");
  try {
    parse_precision("fp16");
    ADD_FAILURE() << "fp16 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--precision: 'fp16' is not fp32 or bf16");
  }
}

TEST(Precision, ScopeSetsAndRestores) {
  EXPECT_FALSE(bf16_products());
  {
    const PrecisionScope outer(Precision::bf16);
    EXPECT_TRUE(bf16_products());
    EXPECT_EQ(torch::randn({4, 8}).mm(torch::randn({8, 2})).scalar_type(), torch::kBFloat16) << "autocast's products";
    {
      const PrecisionScope inner(Precision::fp32);
      EXPECT_FALSE(bf16_products());
    }
    EXPECT_TRUE(bf16_products());
  }
  EXPECT_FALSE(bf16_products());
}

// bf16 keeps 8 significant bits: each product term is off by up to 2^-8 relative, and sums of
// hundreds of terms with fp32 accumulation stay within about 1 % of the largest output.
TEST(Precision, EverySparseLayerWithinOnePercentOfFp32) {
  torch::manual_seed(3);
  auto manager = std::make_shared<sparse::CoordinateManager>(sites(1));
  const sparse::SparseTensor fine{torch::randn({2000, 32}), 1, manager};
  sparse::SparseConv down(sparse::SparseConvOptions(32, 48, 2).with_stride(2));
  const sparse::SparseTensor coarse = down->forward(fine);
  struct Case {
    const char* name;
    sparse::SparseConvOptions options;
    const sparse::SparseTensor* input;
  };
  const Case cases[] = {{"submanifold k3", sparse::SparseConvOptions(32, 40, 3), &fine},
                        {"submanifold k5", sparse::SparseConvOptions(32, 16, 5), &fine},
                        {"strided k2", sparse::SparseConvOptions(32, 48, 2).with_stride(2), &fine},
                        {"transposed k2", sparse::SparseConvOptions(48, 24, 2).with_stride(2).as_transposed(), &coarse},
                        {"linear k1", sparse::SparseConvOptions(32, 24, 1), &fine}};
  for (const Case& c : cases) {
    sparse::SparseConv conv(c.options);
    const sparse::SparseTensor x{c.input->feats.detach(), c.input->stride, manager};
    const std::int64_t rows = c.options.transposed ? fine.rows() : conv->forward(x).rows();
    const torch::Tensor probe = torch::randn({rows, c.options.out_channels});
    const Pass a = run_layer(conv, x, probe, Precision::fp32), b = run_layer(conv, x, probe, Precision::bf16);
    EXPECT_EQ(b.out.scalar_type(), torch::kFloat32) << c.name << ": features stay fp32 between layers";
    EXPECT_LT(relative_error(a.out, b.out), 0.01) << c.name;
    EXPECT_LT(relative_error(a.grad_x, b.grad_x), 0.01) << c.name;
    EXPECT_LT(relative_error(a.grad_w, b.grad_w), 0.01) << c.name;
    EXPECT_GT(relative_error(a.out, b.out), 0.0) << c.name << ": the bf16 path was not taken";
  }
}

// 40 Adam steps of a small MinkUNet on one scan: the bf16 losses follow fp32's within 15 % (plus
// 0.01) at every step, and both fit the scan.
TEST(Precision, ShortTrainingFollowsFp32) {
  const ModelSpec spec = small_minkunet("VC");
  torch::Tensor truth;
  const PointBatch batch = whole_scan(spec, two_bars(8), &truth);
  auto curve = [&](Precision p) {
    torch::manual_seed(5);
    auto net = make_model(spec);
    torch::optim::Adam optim(net->parameters(), torch::optim::AdamOptions(1e-2));
    net->train();
    std::vector<double> loss;
    for (int step = 0; step < 40; ++step) {
      torch::Tensor logits;
      {
        const PrecisionScope scope(p);
        logits = net->forward(batch).to(torch::kFloat32);
      }
      const torch::Tensor l = torch::binary_cross_entropy_with_logits(logits, truth);
      loss.push_back(l.item<double>());
      optim.zero_grad();
      l.backward();
      optim.step();
    }
    return loss;
  };
  const std::vector<double> fp32 = curve(Precision::fp32), bf16 = curve(Precision::bf16);
  for (std::size_t i = 0; i < fp32.size(); ++i)
    EXPECT_NEAR(bf16[i], fp32[i], 0.15 * fp32[i] + 0.01) << "step " << i;
  EXPECT_LT(bf16.back(), bf16.front() / 10);
  EXPECT_LT(fp32.back(), fp32.front() / 10);
}

// PTv3 in bf16 (its linear layers autocast, its norms fed fp32): the logits of a small network on
// one scan within 5 % of the largest fp32 logit, and a training step runs.
TEST(Precision, Ptv3InBf16FollowsFp32) {
  const ModelSpec spec = tiny_ptv3("C");
  torch::Tensor truth;
  const PointBatch batch = whole_scan(spec, floor_and_tube(2), &truth);
  torch::manual_seed(6);
  auto net = make_model(spec);
  net->eval();
  torch::Tensor fp32, bf16;
  {
    torch::NoGradGuard no_grad;
    fp32 = net->forward(batch);
    const PrecisionScope scope(Precision::bf16);
    bf16 = net->forward(batch).to(torch::kFloat32);
  }
  EXPECT_LT((fp32 - bf16).abs().max().item<double>(), 0.05 * fp32.abs().max().item<double>());
  EXPECT_GT((fp32 - bf16).abs().max().item<double>(), 0.0) << "the bf16 path was not taken";
  net->train();
  torch::Tensor logits;
  {
    const PrecisionScope scope(Precision::bf16);
    logits = net->forward(batch).to(torch::kFloat32);
  }
  torch::binary_cross_entropy_with_logits(logits, truth).backward();
  for (const auto& p : net->parameters())
    if (p.grad().defined()) EXPECT_EQ(p.grad().scalar_type(), torch::kFloat32);
}

// Weights held in bf16 for inference (sparse::Bf16WeightsScope): the network decides exactly as
// one holding the same values in fp32 and casting them for each product, in bf16 and in fp32
// products; convolutions made after the scope closes hold fp32 again.
TEST(Precision, Bf16HeldWeightsDecideAsCastFp32Weights) {
  const ModelSpec spec = small_minkunet("VC");
  const PointBatch batch = whole_scan(spec, two_bars(8));
  torch::manual_seed(7);
  auto fp32_net = make_model(spec);
  std::shared_ptr<SegmentationNet> bf16_net;
  {
    const sparse::Bf16WeightsScope scope;
    bf16_net = make_model(spec);
  }
  auto held = make_model(spec);  // after the scope: fp32 again
  auto conv_weights = [](torch::nn::Module& net) {
    std::vector<torch::Tensor> w;
    for (const auto& m : net.modules())
      if (auto* c = dynamic_cast<sparse::SparseConvImpl*>(m.get())) w.push_back(c->weight);
    return w;
  };
  ASSERT_FALSE(conv_weights(*bf16_net).empty());
  for (const auto& w : conv_weights(*bf16_net)) EXPECT_EQ(w.scalar_type(), torch::kBFloat16);
  for (const auto& w : conv_weights(*held)) EXPECT_EQ(w.scalar_type(), torch::kFloat32);
  {
    torch::NoGradGuard no_grad;
    for (auto& w : conv_weights(*fp32_net)) w.copy_(w.to(torch::kBFloat16));  // values bf16 can hold
    const auto from = fp32_net->named_parameters(), from_buffers = fp32_net->named_buffers();
    for (auto& p : bf16_net->named_parameters()) p.value().copy_(from[p.key()]);
    for (auto& b : bf16_net->named_buffers()) b.value().copy_(from_buffers[b.key()]);
  }
  fp32_net->eval();
  bf16_net->eval();
  torch::NoGradGuard no_grad;
  for (const Precision p : {Precision::bf16, Precision::fp32}) {
    const PrecisionScope scope(p);
    const torch::Tensor a = fp32_net->forward(batch).to(torch::kFloat32), b = bf16_net->forward(batch).to(torch::kFloat32);
    EXPECT_TRUE(torch::equal(a, b)) << to_string(p) << ": largest difference " << (a - b).abs().max().item<double>();
  }
}
