// MinkUNet34C: its parameter count against the reference architecture's, scores per point,
// determinism, a tiny overfit, the model.json round trip and refused model directories.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <random>

#include "trussseg/core/error.hpp"
#include "trussseg/learn/input.hpp"
#include "trussseg/learn/minkunet.hpp"
#include "trussseg/learn/model_dir.hpp"
#include "trussseg/learn/voxelize.hpp"
#include "voxel_net_fixtures.hpp"

using namespace trussseg;
using namespace trussseg::learn;
using namespace trussseg::learn::fixtures;
namespace fs = std::filesystem;

namespace {

/// Parameters of MinkowskiEngine's MinkUNet34C (examples/minkunet.py) for `in` input channels and
/// one output, counted from its definition: bias-free convolutions (k^3 * in * out weights), two
/// per BatchNorm channel (scale, shift), BasicBlocks of two k3 convolutions with a k1 + BN
/// shortcut when the widths differ, the final k1 convolution with bias. Independent of the code
/// under test (docs/learning.md gives the same sum).
std::int64_t reference_parameters(std::int64_t in) {
  auto conv = [](std::int64_t k, std::int64_t a, std::int64_t b) { return k * k * k * a * b; };
  auto bn = [](std::int64_t c) { return 2 * c; };
  auto layer = [&](std::int64_t inplanes, std::int64_t planes, int blocks) {
    std::int64_t p = inplanes != planes ? conv(1, inplanes, planes) + bn(planes) : 0;
    for (int b = 0; b < blocks; ++b)
      p += conv(3, b == 0 ? inplanes : planes, planes) + bn(planes) + conv(3, planes, planes) + bn(planes);
    return p;
  };
  const std::int64_t planes[8] = {32, 64, 128, 256, 256, 128, 96, 96};
  const int layers[8] = {2, 3, 4, 6, 2, 2, 2, 2};
  std::int64_t p = conv(5, in, 32) + bn(32);  // conv0p1s1, bn0
  std::int64_t inplanes = 32;
  for (int i = 0; i < 4; ++i) {  // conv{1..4}p*s2 + bn + block{1..4}
    p += conv(2, inplanes, inplanes) + bn(inplanes) + layer(inplanes, planes[i], layers[i]);
    inplanes = planes[i];
  }
  const std::int64_t skip[4] = {planes[2], planes[1], planes[0], 32};  // INIT_DIM for the last
  for (int j = 0; j < 4; ++j) {  // convtr{4..7} + bntr + cat + block{5..8}
    p += conv(2, inplanes, planes[4 + j]) + bn(planes[4 + j]) + layer(planes[4 + j] + skip[j], planes[4 + j], layers[4 + j]);
    inplanes = planes[4 + j];
  }
  return p + 96 * 1 + 1;  // final
}

torch::Tensor scan_logits(SegmentationNet& net, const ModelSpec& spec, const ScanData& scan, bool train) {
  train ? net.train() : net.eval();
  return net.forward(whole_scan(spec, scan));
}

}  // namespace

TEST(MinkUNet, ParameterCountIsTheReferenceArchitectures) {
  EXPECT_EQ(reference_parameters(1), 37846209);  // C: the number in docs/learning.md
  for (const char* f : {"C", "VNC"}) {
    const ModelSpec spec = default_minkunet_spec(parse_feature_set(f));
    auto net = make_model(spec);
    EXPECT_EQ(parameter_count(*net), reference_parameters(channel_count(spec.features))) << f;
  }
}

TEST(MinkUNet, EveryValidPointScoresAsItsVoxel) {
  torch::manual_seed(1);
  const ModelSpec spec = default_minkunet_spec(parse_feature_set("VC"));  // the full network, 0.05 m
  auto net = make_model(spec);
  net->eval();
  const ScanData s = two_bars(1);
  const std::vector<float> score = predict_scan(*net, spec, s, 1 << 20, torch::kCPU);
  ASSERT_EQ(score.size(), s.xyz.size());
  const Voxelization v = voxelize(s.xyz, 0.05f);
  std::map<std::int64_t, float> of_voxel;
  for (std::size_t i = 0; i < score.size(); ++i) {
    if (!s.xyz[i].allFinite()) {
      EXPECT_EQ(score[i], 0.f);
      continue;
    }
    // Untrained logits are wide (the last layer's Kaiming fan-out is 1), so 0 and 1 do occur.
    EXPECT_TRUE(score[i] >= 0.f && score[i] <= 1.f) << i;
    const auto [it, fresh] = of_voxel.try_emplace(v.inverse[i], score[i]);
    if (!fresh) EXPECT_EQ(it->second, score[i]) << "point " << i << " and another of its voxel";
  }
  EXPECT_LT(of_voxel.size(), s.valid.size()) << "some voxels hold several points";
}

TEST(MinkUNet, DeterministicForASeed) {
  const ModelSpec spec = small_minkunet("VNC");
  const ScanData s = two_bars(2);
  torch::manual_seed(7);
  auto a = make_model(spec);
  torch::manual_seed(7);
  auto b = make_model(spec);
  for (bool train : {true, false}) {
    const torch::Tensor la = scan_logits(*a, spec, s, train), lb = scan_logits(*b, spec, s, train);
    EXPECT_TRUE(torch::equal(la, lb)) << (train ? "training" : "inference");
  }
  torch::manual_seed(8);
  auto c = make_model(spec);
  EXPECT_FALSE(torch::equal(scan_logits(*a, spec, s, false), scan_logits(*c, spec, s, false))) << "another seed";
}

TEST(MinkUNet, TinyNetworkOverfitsOneScan) {
  const ModelSpec spec = small_minkunet("VC");
  const ScanData s = two_bars(3);
  torch::manual_seed(0);
  auto net = make_model(spec);
  torch::optim::Adam optim(net->parameters(), torch::optim::AdamOptions(1e-2));
  torch::Tensor truth;
  const PointBatch batch = whole_scan(spec, s, &truth);
  auto bce = [](const torch::Tensor& logit, const torch::Tensor& t) { return torch::binary_cross_entropy_with_logits(logit, t); };
  const auto [first, last] = fit_one_batch(*net, optim, batch, truth, 30, bce);
  EXPECT_LT(last, first / 10) << "loss " << first << " -> " << last;
}

TEST(MinkUNet, ModelJsonRoundTripAndWeights) {
  ModelSpec spec = small_minkunet("NC");
  std::get<MinkUNetSpec>(spec.arch).crop = 6;
  const nlohmann::json j = to_json(spec);
  EXPECT_EQ(j.at("kind"), "minkunet34c");
  const ModelSpec back = model_spec_from_json(j, "spec");
  EXPECT_EQ(to_json(back), j);
  EXPECT_EQ(to_json(model_spec_from_json(to_json(default_minkunet_spec(parse_feature_set("C"))), "spec")).at("encoder_blocks"),
            nlohmann::json({2, 3, 4, 6}));
  const fs::path dir = fs::path(TRUSSSEG_BINARY_DIR) / "learn_test_minkunet_io";
  fs::create_directories(dir);
  torch::manual_seed(3);
  auto a = make_model(spec);
  const ScanData s = two_bars(4);
  scan_logits(*a, spec, s, true);  // running statistics move off their initial values
  expect_weights_round_trip(*a, spec, back, s, dir / "w.pt");
  // Other widths do not load; malformed descriptions are refused naming the source.
  ModelSpec other = spec;
  std::get<MinkUNetSpec>(other.arch).decoder_planes.back() = 12;
  auto c = make_model(other);
  EXPECT_THROW(load_weights(*c, dir / "w.pt", torch::kCPU), InputError);
  expect_json_refusals(j, {{"voxel_m", 0}, {"encoder_blocks", {1, 1}}, {"stem", -3}, {"decoder_planes", "wide"}});
  fs::remove_all(dir);
}
