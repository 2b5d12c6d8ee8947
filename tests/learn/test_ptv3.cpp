// Point Transformer V3: the paper's configuration (parameter count against one counted from
// Pointcept's layer definitions, a forward/backward pass on a tiny input), scores per cell, a tiny
// network overfitting one scan with the training loss, determinism, the model.json round trip; the
// one-cycle schedule and the Lovász-softmax loss against their definitions.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <random>

#include "trussseg/core/error.hpp"
#include "trussseg/learn/input.hpp"
#include "trussseg/learn/lovasz.hpp"
#include "trussseg/learn/model_dir.hpp"
#include "trussseg/learn/ptv3.hpp"
#include "trussseg/learn/schedule.hpp"
#include "trussseg/learn/trainer.hpp"
#include "trussseg/learn/voxelize.hpp"
#include "voxel_net_fixtures.hpp"

using namespace trussseg;
using namespace trussseg::learn;
using namespace trussseg::learn::fixtures;
namespace fs = std::filesystem;

namespace {

/// Parameters of PT-v3m1 counted from Pointcept's module definitions (Linear: in*out + out,
/// LayerNorm / BatchNorm: 2C, SubMConv3d: k^3 in out (+ out with bias)), not from the code.
std::int64_t reference_parameters(const PTv3Spec& a, std::int64_t in) {
  auto lin = [](std::int64_t i, std::int64_t o) { return i * o + o; };
  auto block = [&](std::int64_t c) {
    return (27 * c * c + c) + lin(c, c) + 2 * c  // cpe: conv k3 with bias, linear, LayerNorm
           + 2 * c + lin(c, 3 * c) + lin(c, c)   // norm1, qkv, proj
           + 2 * c + lin(c, 4 * c) + lin(4 * c, c);  // norm2, mlp
  };
  std::int64_t p = 125 * in * a.enc_channels[0] + 2 * a.enc_channels[0];  // stem conv k5, BN
  for (std::size_t s = 0; s < a.enc_depths.size(); ++s) {
    if (s > 0) p += lin(a.enc_channels[s - 1], a.enc_channels[s]) + 2 * a.enc_channels[s];
    p += a.enc_depths[s] * block(a.enc_channels[s]);
  }
  for (std::size_t s = 0; s < a.dec_depths.size(); ++s) {
    const std::int64_t up = s + 1 < a.dec_channels.size() ? a.dec_channels[s + 1] : a.enc_channels.back();
    const std::int64_t c = a.dec_channels[s];
    p += lin(up, c) + 2 * c + lin(a.enc_channels[s], c) + 2 * c + a.dec_depths[s] * block(c);
  }
  return p + lin(a.dec_channels[0], 2);
}

torch::Tensor ptv3_loss(const torch::Tensor& logit, const torch::Tensor& truth) {
  const torch::Tensor p1 = torch::sigmoid(logit);
  return torch::binary_cross_entropy_with_logits(logit, truth) +
         lovasz_softmax(torch::stack({1 - p1, p1}, 1), (truth > 0.5).to(torch::kInt64));
}

}  // namespace

TEST(Ptv3, PaperConfigurationHasTheReferenceParametersAndTrainsOneStep) {
  const ModelSpec spec = default_ptv3_spec(parse_feature_set("C"));
  const PTv3Spec& a = std::get<PTv3Spec>(spec.arch);
  EXPECT_EQ(a.enc_depths, (std::vector<int>{2, 2, 2, 6, 2}));
  EXPECT_EQ(a.enc_channels, (std::vector<int>{32, 64, 128, 256, 512}));
  EXPECT_EQ(a.enc_heads, (std::vector<int>{2, 4, 8, 16, 32}));
  EXPECT_EQ(a.dec_channels, (std::vector<int>{64, 64, 128, 256}));
  EXPECT_EQ(a.dec_heads, (std::vector<int>{4, 4, 8, 16}));
  EXPECT_EQ(a.enc_patch.front(), 1024);
  EXPECT_DOUBLE_EQ(a.drop_path, 0.3);
  torch::manual_seed(0);
  auto net = make_model(spec);
  EXPECT_EQ(parameter_count(*net), reference_parameters(a, 1));
  // A scan of ~450 cells: fewer than a patch at every stage, and 5 stages deep.
  const ScanData s = floor_and_tube(1, 300);
  torch::Tensor truth;
  const PointBatch batch = whole_scan(spec, s, &truth);
  net->train();
  const torch::Tensor logit = net->forward(batch);
  ASSERT_EQ(logit.size(0), std::int64_t(s.valid.size()));
  const torch::Tensor loss = ptv3_loss(logit, truth);
  ASSERT_TRUE(std::isfinite(loss.item<double>()));
  loss.backward();
  std::int64_t with_grad = 0;
  for (const auto& p : net->parameters()) with_grad += p.grad().defined() && p.grad().abs().sum().item<double>() > 0;
  EXPECT_EQ(with_grad, std::int64_t(net->parameters().size()));
}

TEST(Ptv3, EveryValidPointScoresAsItsCellAndTheAttentionKernelsAgree) {
  ModelSpec spec = tiny_ptv3("VC");
  std::get<PTv3Spec>(spec.arch).enc_patch = {16, 16};  // several patches, padded ones among them
  const ScanData s = floor_and_tube(2);
  torch::manual_seed(1);
  auto net = make_model(spec);
  net->eval();
  const std::vector<float> score = predict_scan(*net, spec, s, 1 << 20, torch::kCPU);
  const Voxelization v = voxelize(s.xyz, 0.1f);
  std::map<std::int64_t, float> of_cell;
  for (std::size_t i = 0; i < score.size(); ++i) {
    if (!s.xyz[i].allFinite()) {
      EXPECT_EQ(score[i], 0.f);
      continue;
    }
    const auto [it, fresh] = of_cell.try_emplace(v.inverse[i], score[i]);
    if (!fresh) {
      EXPECT_EQ(it->second, score[i]) << i;
    }
  }
  ModelSpec sdpa = spec;
  std::get<PTv3Spec>(sdpa.arch).attention = "sdpa";
  torch::manual_seed(1);
  auto net2 = make_model(sdpa);
  net2->eval();
  const std::vector<float> score2 = predict_scan(*net2, sdpa, s, 1 << 20, torch::kCPU);
  for (std::size_t i = 0; i < score.size(); ++i) EXPECT_NEAR(score[i], score2[i], 1e-4) << i;
}

TEST(Ptv3, TinyNetworkOverfitsOneScan) {
  const ModelSpec spec = tiny_ptv3("VC");
  const ScanData s = floor_and_tube(3);
  torch::manual_seed(0);
  auto net = make_model(spec);
  torch::optim::AdamW optim(net->parameters(), torch::optim::AdamWOptions(5e-3).weight_decay(0.005));
  torch::Tensor truth;
  const PointBatch batch = whole_scan(spec, s, &truth);
  const auto [first, last] = fit_one_batch(*net, optim, batch, truth, 40, ptv3_loss);
  EXPECT_LT(last, first / 5) << "loss " << first << " -> " << last;
}

TEST(Ptv3, DeterministicForASeed) {
  const ModelSpec spec = tiny_ptv3("VNC", 0.3);  // DropPath and the order shuffle draw in training
  const ScanData s = floor_and_tube(4);
  const PointBatch batch = whole_scan(spec, s);
  auto run = [&](std::uint64_t seed, bool train) {
    torch::manual_seed(seed);
    auto net = make_model(spec);
    train ? net->train() : net->eval();
    return net->forward(batch);
  };
  EXPECT_TRUE(torch::equal(run(7, true), run(7, true)));
  EXPECT_TRUE(torch::equal(run(7, false), run(7, false)));
  EXPECT_FALSE(torch::equal(run(7, false), run(8, false)));
}

TEST(Ptv3, ModelJsonRoundTripAndWeights) {
  ModelSpec spec = tiny_ptv3("NC");
  std::get<PTv3Spec>(spec.arch).crop = 5;
  std::get<PTv3Spec>(spec.arch).orders = {"hilbert", "z-trans"};
  const nlohmann::json j = to_json(spec);
  EXPECT_EQ(j.at("kind"), "ptv3");
  const ModelSpec back = model_spec_from_json(j, "spec");
  EXPECT_EQ(to_json(back), j);
  EXPECT_EQ(to_json(model_spec_from_json(to_json(default_ptv3_spec(parse_feature_set("C"))), "spec")).at("enc_depths"),
            nlohmann::json({2, 2, 2, 6, 2}));
  const fs::path dir = fs::path(TRUSSSEG_BINARY_DIR) / "learn_test_ptv3_io";
  fs::create_directories(dir);
  torch::manual_seed(3);
  auto a = make_model(spec);
  const ScanData s = floor_and_tube(5);
  a->train();
  a->forward(whole_scan(spec, s));  // running statistics move off their initial values
  expect_weights_round_trip(*a, spec, back, s, dir / "w.pt");
  fs::remove_all(dir);
  expect_json_refusals(j, {{"grid_m", 0}, {"enc_depths", {1}}, {"enc_heads", {3, 2}}, {"orders", {"peano"}},
                           {"attention", "flash"}, {"drop_path", 1.5}, {"dec_patch", "wide"}});
}

TEST(Ptv3, OneCycleFollowsPyTorchsFormula) {
  // total 100 steps, pct_start 0.04: the peak at step 3 (0.04 * 100 - 1), the floor at step 99.
  const OneCycleSchedule s(100, {});
  EXPECT_NEAR(s.lr(0.002, 0), 0.0002, 1e-12);
  EXPECT_NEAR(s.lr(0.002, 3), 0.002, 1e-12);
  EXPECT_NEAR(s.lr(0.002, 99), 0.002 / 1000, 1e-12);
  // Halfway down the cosine ((51 - 3) / (99 - 3) = 0.5): the mean of its two ends.
  EXPECT_NEAR(s.lr(0.002, 51), (0.002 + 0.000002) / 2, 1e-12);
  EXPECT_NEAR(s.momentum(0), 0.95, 1e-12);
  EXPECT_NEAR(s.momentum(3), 0.85, 1e-12);
  EXPECT_NEAR(s.momentum(51), 0.90, 1e-12);
  EXPECT_NEAR(s.lr(0.0002, 500), 0.0002 / 1000, 1e-12);  // past the end: the last step's
  for (std::int64_t k = 4; k < 99; ++k) EXPECT_LE(s.lr(0.002, k + 1), s.lr(0.002, k));
}

TEST(Ptv3, LovaszSoftmaxIsOneMinusIoUOnHardProbabilities) {
  // Labels 1 1 1 0 0 0, predictions 1 1 0 1 0 0: IoU(1) = 2 / 4, IoU(0) = 2 / 4.
  const torch::Tensor labels = torch::tensor({1, 1, 1, 0, 0, 0}, torch::kInt64);
  const torch::Tensor pred = torch::tensor({1.f, 1.f, 0.f, 1.f, 0.f, 0.f});
  const torch::Tensor probs = torch::stack({1 - pred, pred}, 1);
  EXPECT_NEAR(lovasz_softmax(probs, labels).item<double>(), 0.5, 1e-6);
  // Only class 0 present, predictions all right but one: 1 - 4 / 5.
  const torch::Tensor zeros = torch::zeros({5}, torch::kInt64);
  const torch::Tensor p2 = torch::tensor({0.f, 0.f, 0.f, 0.f, 1.f});
  EXPECT_NEAR(lovasz_softmax(torch::stack({1 - p2, p2}, 1), zeros).item<double>(), 0.2, 1e-6);
  // Soft probabilities: convex in between, and a perfect prediction costs nothing.
  EXPECT_NEAR(lovasz_softmax(torch::stack({1 - labels.to(torch::kFloat), labels.to(torch::kFloat)}, 1), labels).item<double>(), 0, 1e-7);
}

TEST(Ptv3, TrainsWithTheOneCycleScheduleAndResumesLikeAnUninterruptedRun) {
  const fs::path a = fs::path(TRUSSSEG_BINARY_DIR) / "learn_test_ptv3_resume_a";
  const fs::path b = fs::path(TRUSSSEG_BINARY_DIR) / "learn_test_ptv3_resume_b";
  fs::remove_all(a);
  fs::remove_all(b);
  std::vector<ScanData> train{floor_and_tube(20, 200), floor_and_tube(21, 200)}, val{floor_and_tube(22, 200)};
  TrainOptions o;
  o.model = tiny_ptv3("C", 0.3);
  o.points = 1 << 20;
  o.epochs = 2;
  o.batch = 1;
  o.lr = 0.002;
  o.weight_decay = 0.005;
  o.jitter = 0;
  const TrainSummary full = train_model(train, val, o, a);
  ASSERT_EQ(full.epochs.size(), 2u);
  // 4 steps in all; the rate logged after epoch e is that of its last step, 2e - 1.
  const OneCycleSchedule cycle(4, {});
  EXPECT_NEAR(full.epochs[0].lr, cycle.lr(0.002, 1), 1e-12);
  EXPECT_NEAR(full.epochs[1].lr, cycle.lr(0.002, 3), 1e-12);
  TrainCallbacks stop;
  stop.on_epoch = [](const EpochLog&) { throw std::runtime_error("interrupt"); };
  EXPECT_THROW(train_model(train, val, o, b, stop), std::runtime_error);
  o.resume = true;
  const TrainSummary resumed = train_model(train, val, o, b);
  ASSERT_EQ(resumed.epochs.size(), 2u);
  EXPECT_NEAR(resumed.epochs[1].val_loss, full.epochs[1].val_loss, 1e-5);
  EXPECT_NEAR(resumed.epochs[1].train_loss, full.epochs[1].train_loss, 1e-5);
  fs::remove_all(a);
  fs::remove_all(b);
}
