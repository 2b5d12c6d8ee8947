// Feature assembly, the networks (overfit, save/load) and a tiny training run into a model directory.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <filesystem>
#include <functional>
#include <random>
#include <set>

#include "trussseg/core/error.hpp"
#include "trussseg/learn/features.hpp"
#include "trussseg/learn/input.hpp"
#include "trussseg/learn/model.hpp"
#include "trussseg/learn/model_dir.hpp"
#include "trussseg/learn/trainer.hpp"
#include "trussseg/learn/voxelize.hpp"

using namespace trussseg;
using namespace trussseg::learn;
namespace fs = std::filesystem;

namespace {

/// A ground plane (label 0) with a vertical bar (label 1) standing on it, plus NaN rays.
PointCloud bar_on_plane(unsigned seed, int n_plane = 300, int n_bar = 120) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-2.f, 2.f), h(0.1f, 2.f), a(0.f, 6.2831853f);
  std::vector<Eigen::Vector3f> p;
  std::vector<float> label;
  for (int i = 0; i < n_plane; ++i) p.emplace_back(u(rng), u(rng), -1.f), label.push_back(0);
  const Eigen::Vector2f c(0.5f * u(rng), 0.5f * u(rng));
  for (int i = 0; i < n_bar; ++i) {
    const float t = a(rng);
    p.emplace_back(c.x() + 0.08f * std::cos(t), c.y() + 0.08f * std::sin(t), -1.f + h(rng));
    label.push_back(1);
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int i = 0; i < 5; ++i) p.emplace_back(nan, nan, nan), label.push_back(0);
  PointCloud cloud = make_xyz_cloud(p);
  cloud.set_scalar({"label", ScalarKind::Uint, 4, 1}, label);
  return cloud;
}

ScanData bar_scan(unsigned seed) { return prepare_scan(bar_on_plane(seed), NormalsConfig{}, "label", "scan" + std::to_string(seed)); }

ModelSpec small_pointnet(FeatureSet f) {
  ModelSpec s = default_pointnet_spec(f);
  s.arch = PointNetSpec{{16, 16}, {32, 64}, {32, 16}};
  return s;
}

/// A small PointNet (VC) trained fast on tiny scans: batch 2, lr 1e-2.
TrainOptions tiny_training(int points, int epochs) {
  TrainOptions o;
  o.model = small_pointnet(parse_feature_set("VC"));
  o.points = points;
  o.epochs = epochs;
  o.batch = 2;
  o.lr = 1e-2;
  return o;
}

ModelSpec small_pointnet2(FeatureSet f) {
  ModelSpec s;
  s.features = f;
  s.arch = PointNet2Spec{{{64, 0.3f, 8, {16, 16}}, {16, 0.8f, 8, {32, 32}}}, {{32, 16}, {32}}, {16}};
  return s;
}

double train_iou(SegmentationNet& net, const ModelSpec& spec, const ScanData& scan, int points) {
  const std::vector<float> score = predict_scan(net, spec, scan, points, torch::kCPU);
  std::vector<std::uint8_t> pred(score.size());
  for (std::size_t i = 0; i < score.size(); ++i) pred[i] = score[i] >= 0.5f;
  return metrics(confusion(scan.truth, pred)).iou;
}

double overfit(const ModelSpec& spec, int steps) {
  torch::manual_seed(0);
  const ScanData scan = bar_scan(7);
  auto net = make_model(spec);
  torch::optim::Adam optim(net->parameters(), torch::optim::AdamOptions(1e-2));
  std::mt19937_64 rng(0);
  for (int s = 0; s < steps; ++s) {
    net->train();
    BatchBuilder b(spec.features, net->centred_input());
    b.add(scan, sample_points(scan, 256, rng), {}, {}, rng);
    b.add(scan, sample_points(scan, 256, rng), {}, {}, rng);
    const torch::Tensor loss = torch::binary_cross_entropy_with_logits(net->forward(b.batch()), b.truth());
    optim.zero_grad();
    loss.backward();
    optim.step();
  }
  net->eval();
  return train_iou(*net, spec, scan, 256);
}

/// IoU of the structure class counted here, point by point (independent of the metrics module).
double counted_iou(const std::vector<float>& score, const std::vector<std::int8_t>& truth, double threshold) {
  std::size_t tp = 0, fp = 0, fn = 0;
  for (std::size_t i = 0; i < score.size(); ++i) {
    if (truth[i] < 0) continue;
    const bool p = score[i] >= threshold, t = truth[i] > 0;
    tp += p && t, fp += p && !t, fn += !p && t;
  }
  return tp + fp + fn ? double(tp) / double(tp + fp + fn) : 1.0;
}

/// Brute-force oracles of the two threshold rules: every distinct valid score is tried as the
/// threshold (score >= t is structure) and its F1 / gmean counted from scratch. PR ties go to the
/// lowest threshold, ROC ties to the highest (the documented rules).
struct Oracle {
  double pr = 0, best_f1 = -1, roc = 0, best_gmean = -1;
};
Oracle brute_force_thresholds(const std::vector<float>& score, const std::vector<std::int8_t>& truth) {
  std::set<float> candidates;
  for (std::size_t i = 0; i < score.size(); ++i)
    if (truth[i] >= 0) candidates.insert(score[i]);
  Oracle o;
  for (float t : candidates) {  // ascending
    double tp = 0, fp = 0, fn = 0, tn = 0;
    for (std::size_t i = 0; i < score.size(); ++i) {
      if (truth[i] < 0) continue;
      const bool p = score[i] >= t, y = truth[i] > 0;
      tp += p && y, fp += p && !y, fn += !p && y, tn += !p && !y;
    }
    const double f1 = 2 * tp / (2 * tp + fp + fn), g = std::sqrt(tp / (tp + fn) * (tn / (tn + fp)));
    if (f1 > o.best_f1 + 1e-12) o.best_f1 = f1, o.pr = t;
    if (g >= o.best_gmean - 1e-12) o.best_gmean = g, o.roc = t;
  }
  return o;
}

}  // namespace

TEST(Features, ParseCountsAndCanonicalOrder) {
  EXPECT_EQ(channel_count(parse_feature_set("V")), 3);
  EXPECT_EQ(channel_count(parse_feature_set("N")), 3);
  EXPECT_EQ(channel_count(parse_feature_set("C")), 1);
  EXPECT_EQ(channel_count(parse_feature_set("VN")), 6);
  EXPECT_EQ(channel_count(parse_feature_set("VC")), 4);
  EXPECT_EQ(channel_count(parse_feature_set("NC")), 4);
  EXPECT_EQ(channel_count(parse_feature_set("vnc")), 7);
  EXPECT_EQ(to_string(parse_feature_set("CNV")), "VNC");
  EXPECT_EQ(channel_names(parse_feature_set("CV")), (std::vector<std::string>{"x", "y", "z", "curvature"}));
  EXPECT_THROW(parse_feature_set(""), InputError);
  EXPECT_THROW(parse_feature_set("VV"), InputError);
  EXPECT_THROW(parse_feature_set("VX"), InputError);
}

TEST(Features, AssembledRowsHoldCoordinatesNormalsCurvatureInOrder) {
  const ScanData s = bar_scan(1);
  ASSERT_EQ(s.valid.size(), 420u);  // the 5 NaN rays are not valid
  const std::vector<std::int64_t> idx{0, 350};
  const auto f = assemble_features(s, idx, parse_feature_set("VNC"));
  ASSERT_EQ(f.size(), 14u);
  for (int r = 0; r < 2; ++r) {
    const auto i = std::size_t(idx[std::size_t(r)]);
    EXPECT_FLOAT_EQ(f[std::size_t(r * 7 + 0)], s.xyz[i].x());
    EXPECT_FLOAT_EQ(f[std::size_t(r * 7 + 2)], s.xyz[i].z());
    EXPECT_FLOAT_EQ(f[std::size_t(r * 7 + 3)], s.normal[i].x());
    EXPECT_FLOAT_EQ(f[std::size_t(r * 7 + 6)], s.curvature[i]);
  }
  // The plane point's normal is vertical; the bar point's is horizontal.
  EXPECT_NEAR(std::abs(f[5]), 1.f, 1e-3f);
  EXPECT_LT(std::abs(f[7 + 5]), 0.5f);
  const auto nc = assemble_features(s, idx, parse_feature_set("NC"));
  EXPECT_FLOAT_EQ(nc[0], f[3]);
  EXPECT_FLOAT_EQ(nc[3], f[6]);
}

TEST(Input, SamplingCoversValidPointsOnlyAndCentringIsPerScan) {
  const ScanData s = bar_scan(2);
  std::mt19937_64 rng(1);
  const auto few = sample_points(s, 100, rng);
  std::set<std::int64_t> distinct(few.begin(), few.end());
  EXPECT_EQ(distinct.size(), 100u);
  const auto many = sample_points(s, 1000, rng);  // more than the 420 valid points: repeats
  ASSERT_EQ(many.size(), 1000u);
  for (auto i : many) EXPECT_TRUE(s.xyz[std::size_t(i)].allFinite());
  BatchBuilder b(parse_feature_set("V"), true);
  b.add(s, few, {}, {}, rng);
  const PointBatch pb = b.batch();
  EXPECT_NEAR(pb.coord.mean(0).abs().max().item<float>(), 0.f, 1e-5f);
  EXPECT_TRUE(torch::allclose(pb.coord, pb.feat));
}

TEST(PointNet, OverfitsSeparableScan) { EXPECT_GT(overfit(small_pointnet(parse_feature_set("VC")), 40), 0.9); }

TEST(PointNet2, OverfitsSeparableScan) { EXPECT_GT(overfit(small_pointnet2(parse_feature_set("VC")), 40), 0.9); }

TEST(Gradients, ReachEveryParameter) {
  ModelSpec bn_pointnet = small_pointnet(parse_feature_set("VNC"));
  std::get<PointNetSpec>(bn_pointnet.arch).norm = Norm::batch;
  for (const ModelSpec& spec : {small_pointnet(parse_feature_set("VNC")), bn_pointnet, small_pointnet2(parse_feature_set("VNC"))}) {
    torch::manual_seed(1);
    auto net = make_model(spec);
    net->train();
    std::mt19937_64 rng(0);
    BatchBuilder b(spec.features, net->centred_input());
    for (unsigned seed : {40u, 41u}) {
      const ScanData s = bar_scan(seed);
      b.add(s, sample_points(s, 200, rng), {}, {}, rng);
    }
    torch::binary_cross_entropy_with_logits(net->forward(b.batch()), b.truth()).backward();
    ASSERT_FALSE(net->named_parameters().is_empty());
    for (const auto& p : net->named_parameters()) {
      ASSERT_TRUE(p.value().grad().defined()) << spec.kind() << " " << p.key();
      EXPECT_GT(p.value().grad().abs().sum().item<double>(), 0.0) << spec.kind() << " " << p.key();
    }
  }
}

TEST(PointNet, ScanNormScoresAScanTheSameAloneInABatchAndInTraining) {
  const ScanData a = bar_scan(50), other = bar_scan(51);
  auto logits = [&](SegmentationNet& net, const ModelSpec& spec, bool with_other, bool train) {
    torch::NoGradGuard no_grad;
    train ? net.train() : net.eval();
    std::mt19937_64 rng(3);
    BatchBuilder b(spec.features, net.centred_input());
    b.add(a, sample_points(a, 200, rng), {}, {}, rng);
    if (with_other) b.add(other, sample_points(other, 200, rng), {}, {}, rng);
    return net.forward(b.batch()).slice(0, 0, 200);
  };
  ModelSpec spec = small_pointnet(parse_feature_set("VC"));
  ASSERT_EQ(std::get<PointNetSpec>(spec.arch).norm, Norm::scan) << "the default";
  torch::manual_seed(2);
  auto net = make_model(spec);
  const torch::Tensor alone = logits(*net, spec, false, false);
  EXPECT_TRUE(torch::allclose(alone, logits(*net, spec, true, false), 1e-4, 1e-5)) << "another scan in the batch";
  EXPECT_TRUE(torch::allclose(alone, logits(*net, spec, true, true), 1e-4, 1e-5)) << "training mode";
  // BatchNorm, for contrast: its training-mode outputs depend on the batch.
  std::get<PointNetSpec>(spec.arch).norm = Norm::batch;
  torch::manual_seed(2);
  auto bn = make_model(spec);
  EXPECT_FALSE(torch::allclose(logits(*bn, spec, false, true), logits(*bn, spec, true, true), 1e-4, 1e-5));
}

TEST(PointNet, QueryPointsTakeTheEncoderSamplesStatistics) {
  // Scored as separate queries, any subset of the encoder sample gets the scores the training pass
  // (encoder = queries) gives it: the normalizations use the encoder rows' statistics.
  const ScanData a = bar_scan(52), other = bar_scan(53);
  const ModelSpec spec = small_pointnet(parse_feature_set("VC"));
  torch::manual_seed(4);
  auto net = make_model(spec);
  net->eval();
  torch::NoGradGuard no_grad;
  std::mt19937_64 rng(5);
  const auto enc_a = sample_points(a, 200, rng), enc_o = sample_points(other, 150, rng);
  BatchBuilder whole(spec.features, net->centred_input());
  whole.add(a, enc_a, {}, {}, rng);
  whole.add(other, enc_o, {}, {}, rng);
  const torch::Tensor all = net->forward(whole.batch());
  // The queries: every third encoder point of each scan (their truth-side statistics differ).
  std::vector<std::int64_t> qa, qo, rows;
  for (std::size_t r = 0; r < enc_a.size(); r += 3) qa.push_back(enc_a[r]), rows.push_back(std::int64_t(r));
  for (std::size_t r = 1; r < enc_o.size(); r += 3) qo.push_back(enc_o[r]), rows.push_back(std::int64_t(200 + r));
  BatchBuilder part(spec.features, net->centred_input());
  part.add(a, enc_a, qa, {}, rng);
  part.add(other, enc_o, qo, {}, rng);
  const torch::Tensor sub = net->forward(part.batch());
  EXPECT_TRUE(torch::allclose(sub, all.index({torch::tensor(rows)}), 1e-4, 1e-5));
}

TEST(PointNet, FoldedInferenceEqualsTheAutogradComposition) {
  // Without autograd, SharedMlp and the PointNet head fold each normalization into the layer's
  // weights (per scan for ScanNorm, once for BatchNorm's running statistics) and take the global
  // max before normalizing. The reference is the same module with autograd on, which runs the plain
  // composition of libtorch's operations (linear, normalization, ReLU, max).
  const ScanData a = bar_scan(54), other = bar_scan(55);
  for (const Norm norm : {Norm::scan, Norm::batch}) {
    ModelSpec spec = small_pointnet(parse_feature_set("VC"));
    std::get<PointNetSpec>(spec.arch).norm = norm;
    torch::manual_seed(6);
    auto net = make_model(spec);
    // Non-trivial BatchNorm statistics and affine parameters (fresh ones are 0/1: folding them
    // would be an identity and prove nothing); negative scales exercise the min branch of the max.
    {
      torch::NoGradGuard no_grad;
      for (auto& b : net->named_buffers())
        if (b.key().find("running_var") != std::string::npos) b.value().uniform_(0.5, 2.0);
        else if (b.key().find("running_mean") != std::string::npos) b.value().uniform_(-0.5, 0.5);
      for (auto& p : net->named_parameters())
        if (p.key().find("bn") != std::string::npos || p.key().find("sn") != std::string::npos) p.value().uniform_(-1.0, 1.5);
    }
    net->eval();
    std::mt19937_64 rng(7);
    const auto enc_a = sample_points(a, 180, rng), enc_o = sample_points(other, 140, rng);
    BatchBuilder b(spec.features, net->centred_input());
    b.add(a, enc_a, a.valid, {}, rng);  // queries: every valid point, as in inference
    b.add(other, enc_o, other.valid, {}, rng);
    const PointBatch batch = b.batch();
    const torch::Tensor reference = net->forward(batch).detach();  // autograd on
    ASSERT_TRUE(torch::GradMode::is_enabled());
    torch::Tensor folded;
    {
      c10::InferenceMode inference;
      folded = net->forward(batch);
    }
    ASSERT_EQ(folded.sizes(), reference.sizes());
    EXPECT_TRUE(torch::allclose(folded, reference, 1e-4, 1e-4))
        << to_string(norm) << ": max |diff| " << (folded - reference).abs().max().item<double>();
    // The max over rows saw both signs of scale.
    if (norm == Norm::scan) {
      std::size_t negative = 0;
      for (auto& p : net->named_parameters())
        if (p.key().find("global_mlp") != std::string::npos && p.key().find("weight") != std::string::npos &&
            p.key().find("sn") != std::string::npos)
          negative += (p.value() < 0).sum().item<std::int64_t>();
      EXPECT_GT(negative, 0u);
    }
  }
}

TEST(ModelSpec, NormIsRecordedAndOlderPointNetDescriptionsMeanBatchNorm) {
  const ModelSpec spec = small_pointnet(parse_feature_set("VC"));
  nlohmann::json j = to_json(spec);
  EXPECT_EQ(j.at("norm"), "scan");
  EXPECT_EQ(std::get<PointNetSpec>(model_spec_from_json(j, "spec").arch).norm, Norm::scan);
  j.erase("norm");
  EXPECT_EQ(std::get<PointNetSpec>(model_spec_from_json(j, "spec").arch).norm, Norm::batch);
  j["norm"] = "group";
  EXPECT_THROW(model_spec_from_json(j, "spec"), InputError);
}

TEST(PointNet2, PredictionsOfEveryPointFromOneEncodedSample) {
  torch::manual_seed(1);
  const ModelSpec spec = small_pointnet2(parse_feature_set("VNC"));
  auto net = make_model(spec);
  net->eval();
  const ScanData s = bar_scan(3);
  const auto score = predict_scan(*net, spec, s, 128, torch::kCPU);
  ASSERT_EQ(score.size(), s.xyz.size());
  for (std::size_t i = 0; i < score.size(); ++i)
    if (!s.xyz[i].allFinite()) EXPECT_EQ(score[i], 0.f) << i;
  // 128 of the 420 valid points are encoded; every valid point is a query, interpolated from the
  // encoded ones alone: scored as the only query of a batch with the same encoder sample, each
  // point gets the same score (no query sees another), and the scores vary from point to point.
  std::mt19937_64 rng(0);  // predict_scan's default seed, single pass
  const std::vector<std::int64_t> sample = sample_points(s, 128, rng);
  std::set<float> distinct;
  for (std::size_t r = 0; r < s.valid.size(); r += 37) {
    const std::int64_t i = s.valid[r];
    std::mt19937_64 unused(0);
    BatchBuilder one(spec.features, net->centred_input());
    one.add(s, sample, {i}, {}, unused);
    const float alone = torch::sigmoid(net->forward(one.batch())).item<float>();
    EXPECT_NEAR(alone, score[std::size_t(i)], 1e-5f) << "point " << i;
    distinct.insert(score[std::size_t(i)]);
  }
  EXPECT_GT(distinct.size(), 5u);
  // Same seed, same sample, same scores; another seed, another sample, other scores.
  EXPECT_EQ(predict_scan(*net, spec, s, 128, torch::kCPU), score);
  EXPECT_NE(predict_scan(*net, spec, s, 128, torch::kCPU, 1), score);
}

TEST(PointNet2, InferenceInSlicesOfRowsScoresAsTheWholeScanPass) {
  // More query points than one slice of the inference path (8192 rows): predict_scan (inference
  // mode, slices) against one forward pass of the whole scan with autograd on (no slices).
  torch::manual_seed(2);
  const ModelSpec spec = small_pointnet2(parse_feature_set("VNC"));
  auto net = make_model(spec);
  net->eval();
  const ScanData s = prepare_scan(bar_on_plane(4, 15000, 3000), NormalsConfig{}, "label", "big");
  ASSERT_GT(s.valid.size(), 2 * 8192u);
  const auto score = predict_scan(*net, spec, s, 512, torch::kCPU);
  std::mt19937_64 rng(0);  // predict_scan's default seed, single pass
  BatchBuilder whole(spec.features, net->centred_input());
  whole.add(s, sample_points(s, 512, rng), s.valid, {}, rng);
  const torch::Tensor p = torch::sigmoid(net->forward(whole.batch())).detach().contiguous();
  ASSERT_EQ(p.size(0), std::int64_t(s.valid.size()));
  const float* whole_score = p.data_ptr<float>();
  for (std::size_t r = 0; r < s.valid.size(); ++r)
    ASSERT_NEAR(score[std::size_t(s.valid[r])], whole_score[r], 1e-6f) << "row " << r;
}

TEST(ModelIo, SaveLoadRoundTripGivesIdenticalOutputs) {
  const fs::path dir = fs::path(TRUSSSEG_BINARY_DIR) / "learn_test_roundtrip";
  fs::create_directories(dir);
  for (const ModelSpec& spec : {small_pointnet(parse_feature_set("VN")), small_pointnet2(parse_feature_set("C"))}) {
    torch::manual_seed(3);
    auto a = make_model(spec);
    {
      // One training step so that the BatchNorm running statistics differ from their initial values.
      const ScanData s = bar_scan(4);
      std::mt19937_64 rng(0);
      BatchBuilder b(spec.features, a->centred_input());
      b.add(s, sample_points(s, 200, rng), {}, {}, rng);
      a->train();
      a->forward(b.batch());
    }
    save_weights(*a, dir / "w.pt");
    const ModelSpec back = model_spec_from_json(to_json(spec), "spec");
    torch::manual_seed(99);
    auto b = make_model(back);
    load_weights(*b, dir / "w.pt", torch::kCPU);
    a->eval();
    b->eval();
    const ScanData s = bar_scan(5);
    EXPECT_EQ(predict_scan(*a, spec, s, 200, torch::kCPU), predict_scan(*b, back, s, 200, torch::kCPU)) << spec.kind();
    // A different architecture does not load silently.
    ModelSpec other = spec;
    if (auto* pn = std::get_if<PointNetSpec>(&other.arch)) pn->head = {8};
    else std::get<PointNet2Spec>(other.arch).head = {8};
    auto c = make_model(other);
    EXPECT_THROW(load_weights(*c, dir / "w.pt", torch::kCPU), InputError);
  }
  fs::remove_all(dir);
}

TEST(ModelIo, Bf16StorageHalvesTheFileAndLoadsTheRoundedWeightsAsFp32) {
  const fs::path dir = fs::path(TRUSSSEG_BINARY_DIR) / "learn_test_bf16_weights";
  fs::create_directories(dir);
  const ModelSpec spec = small_pointnet2(parse_feature_set("VC"));
  torch::manual_seed(8);
  auto a = make_model(spec);
  save_weights(*a, dir / "fp32.pt");
  save_weights(*a, dir / "bf16.pt", WeightStorage::bf16);
  // Two bytes a floating-point value instead of four; the archive's bookkeeping stays.
  std::int64_t values = 0;
  for (const auto& t : a->parameters()) values += t.numel();
  for (const auto& t : a->buffers()) values += t.is_floating_point() ? t.numel() : 0;
  const auto saved = std::int64_t(fs::file_size(dir / "fp32.pt")) - std::int64_t(fs::file_size(dir / "bf16.pt"));
  EXPECT_GE(saved, 2 * values - 4096);
  EXPECT_LE(saved, 2 * values + 4096);
  torch::manual_seed(99);
  auto b = make_model(spec);
  load_weights(*b, dir / "bf16.pt", torch::kCPU);
  // The saved module is untouched; the loaded one holds its weights rounded to bf16, in fp32.
  const auto pa = a->named_parameters(), pb = b->named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) {
    EXPECT_EQ(pa[i].value().scalar_type(), torch::kFloat32);
    EXPECT_EQ(pb[i].value().scalar_type(), torch::kFloat32) << pb[i].key();
    EXPECT_TRUE(torch::equal(pb[i].value(), pa[i].value().to(torch::kBFloat16).to(torch::kFloat32))) << pb[i].key();
  }
  EXPECT_EQ(parse_weight_storage("bf16"), WeightStorage::bf16);
  EXPECT_THROW(parse_weight_storage("fp16"), InputError);
  fs::remove_all(dir);
}

TEST(ModelIo, ResampledSpecScalesCentroidCountsAndTakesTheSameWeights) {
  const ModelSpec spec = small_pointnet2(parse_feature_set("VC"));  // npoint 64, 16 at 128 samples
  const ModelSpec dense = resample_spec(spec, 128, 384);
  auto sa = [](const ModelSpec& m) { return std::get<PointNet2Spec>(m.arch).sa; };
  ASSERT_EQ(sa(dense).size(), sa(spec).size());
  EXPECT_EQ(sa(dense)[0].npoint, 192);
  EXPECT_EQ(sa(dense)[1].npoint, 48);
  EXPECT_EQ(sa(dense)[0].radius, sa(spec)[0].radius);  // balls keep their metric size
  EXPECT_EQ(sa(resample_spec(spec, 128, 100))[1].npoint, 13);  // 12.5 rounds away from zero
  EXPECT_EQ(sa(resample_spec(spec, 128, 1))[1].npoint, 1);     // never below one centroid
  EXPECT_THROW(resample_spec(spec, 128, 0), InputError);
  const ModelSpec pn = small_pointnet(parse_feature_set("VC"));
  EXPECT_EQ(to_json(resample_spec(pn, 128, 512)), to_json(pn));
  // The centroid counts are not parameters: the trained weights load into the denser network,
  // which scores every point from its larger sample, and at the trained size it is the same net.
  const fs::path dir = fs::path(TRUSSSEG_BINARY_DIR) / "learn_test_resample";
  fs::create_directories(dir);
  torch::manual_seed(5);
  auto a = make_model(spec);
  save_weights(*a, dir / "w.pt");
  auto b = make_model(dense);
  load_weights(*b, dir / "w.pt", torch::kCPU);
  auto same = make_model(resample_spec(spec, 128, 128));
  load_weights(*same, dir / "w.pt", torch::kCPU);
  a->eval(), b->eval(), same->eval();
  const ScanData s = bar_scan(6);
  const std::vector<float> base = predict_scan(*a, spec, s, 128, torch::kCPU);
  EXPECT_EQ(predict_scan(*same, spec, s, 128, torch::kCPU), base);
  const std::vector<float> more = predict_scan(*b, dense, s, 384, torch::kCPU);
  ASSERT_EQ(more.size(), base.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < more.size(); ++i) {
    if (!s.xyz[i].allFinite()) continue;
    EXPECT_TRUE(more[i] > 0.f && more[i] < 1.f) << i;
    differ += more[i] != base[i];
  }
  EXPECT_GT(differ, 0u);  // the larger sample was used, not the trained one
  fs::remove_all(dir);
}

TEST(Training, TinyRunWritesALoadableModelDirWithItsThresholds) {
  const fs::path dir = fs::path(TRUSSSEG_BINARY_DIR) / "learn_test_train";
  fs::remove_all(dir);
  std::vector<ScanData> train{bar_scan(10), bar_scan(11)}, val{bar_scan(12)};
  const TrainOptions o = tiny_training(200, 3);
  std::vector<int> seen;
  TrainCallbacks cb;
  cb.on_epoch = [&](const EpochLog& e) { seen.push_back(e.epoch); };
  const TrainSummary s = train_model(train, val, o, dir, cb);
  EXPECT_EQ(seen, (std::vector<int>{1, 2, 3}));
  EXPECT_TRUE(fs::exists(dir / "model.pt"));
  EXPECT_TRUE(fs::exists(dir / "epochs.csv"));
  EXPECT_FALSE(fs::exists(dir / "checkpoint.pt")) << "finished runs leave no checkpoint";
  write_model_dir(dir, describe_model(o.model, o, NormalsConfig{}, s, {{"scans", 3}}));
  const LoadedModel m = load_model_dir(dir, torch::kCPU);
  EXPECT_DOUBLE_EQ(m.threshold_pr, s.pr.threshold);
  EXPECT_DOUBLE_EQ(m.threshold_roc, s.roc.threshold);
  EXPECT_EQ(m.points, 200);
  EXPECT_EQ(m.spec.kind(), "pointnet");
  EXPECT_TRUE(fs::exists(dir / "MODEL_CARD.md"));
  // The loaded model's validation scores: the stored thresholds are the best F1 and the best
  // gmean over every candidate (brute force here), and the reported IoU is the one counted here.
  const auto score = predict_scan(*m.net, m.spec, val[0], m.points, torch::kCPU, o.seed + 0);
  const Oracle best = brute_force_thresholds(score, val[0].truth);
  EXPECT_DOUBLE_EQ(m.threshold_pr, best.pr);
  EXPECT_DOUBLE_EQ(m.threshold_roc, best.roc);
  EXPECT_NEAR(s.pr.value, best.best_f1, 1e-9);
  EXPECT_NEAR(counted_iou(score, val[0].truth, m.threshold_pr), s.val_at_pr.iou, 1e-9);
  EXPECT_THROW(load_model_dir(dir / "missing", torch::kCPU), InputError);
  // An inference-time sample size overrides the trained one (0 keeps it); negative is refused.
  EXPECT_EQ(load_model_dir(dir, torch::kCPU, 400).points, 400);
  EXPECT_EQ(load_model_dir(dir, torch::kCPU, 0).points, 200);
  EXPECT_THROW(load_model_dir(dir, torch::kCPU, -1), InputError);
  fs::remove_all(dir);
}

TEST(Training, SamplesPerScanDrawEveryScanThatManyTimesAnEpoch) {
  const fs::path dir = fs::path(TRUSSSEG_BINARY_DIR) / "learn_test_train_samples";
  fs::remove_all(dir);
  std::vector<ScanData> train{bar_scan(30), bar_scan(31), bar_scan(32)}, val{bar_scan(33)};
  TrainOptions o = tiny_training(64, 1);
  o.samples_per_scan = 3;
  int steps_seen = 0, steps_announced = 0;
  TrainCallbacks cb;
  cb.on_step = [&](int, int step, int steps, double) { steps_seen = step, steps_announced = steps; };
  const TrainSummary s = train_model(train, val, o, dir, cb);
  EXPECT_EQ(steps_announced, 5) << "3 scans x 3 samples in batches of 2";
  EXPECT_EQ(steps_seen, 5);
  EXPECT_EQ(describe_model(o.model, o, NormalsConfig{}, s, {})["training"]["samples_per_scan"], 3);
  o.samples_per_scan = 0;
  EXPECT_THROW(train_model(train, val, o, dir, cb), InputError);
  fs::remove_all(dir);
}

TEST(Training, TimedStepsRefuseWhatTrainingRefusesWithTheSameMessages) {
  // Each input is refused before anything is built or written, word for word as the CLI reports
  // it (tests/cli/train.sh), by train_model and by time_train_steps alike.
  const fs::path dir = fs::path(TRUSSSEG_BINARY_DIR) / "learn_test_train_refusals";
  auto message = [](const std::function<void()>& f) {
    try { f(); } catch (const InputError& e) { return std::string(e.what()); }
    return std::string("accepted");
  };
  ScanData unlabelled = bar_scan(42);
  unlabelled.truth.clear();
  const std::vector<std::pair<std::function<void(std::vector<ScanData>&, TrainOptions&)>, std::string>> cases{
      {[](auto& t, auto&) { t.clear(); }, "train: no training scan"},
      {[&](auto& t, auto&) { t.push_back(unlabelled); }, "scan42: no labels"},
      {[](auto&, auto& o) { o.points = 0; }, "--points: must be at least 1"},
      {[](auto&, auto& o) { o.model.block = -1; }, "--block: must be >= 0 (0 = whole scans)"},
      {[](auto&, auto& o) { o.batch = 0; }, "--batch: must be at least 1"},
  };
  const std::vector<ScanData> val{bar_scan(41)};
  for (const auto& [spoil, expected] : cases) {
    std::vector<ScanData> train{bar_scan(40)};
    TrainOptions o = tiny_training(64, 1);
    spoil(train, o);
    EXPECT_EQ(message([&] { train_model(train, val, o, dir); }), expected);
    EXPECT_EQ(message([&] { time_train_steps(train, o, 1); }), expected);
  }
  const std::vector<ScanData> train{bar_scan(40)};
  EXPECT_EQ(message([&] { train_model(train, {}, tiny_training(64, 1), dir); }),
            "train: no validation scan (use more scans or a larger --val-split)");
  EXPECT_EQ(message([&] { time_train_steps(train, tiny_training(64, 1), 0); }), "--bench-steps: must be at least 1");
  EXPECT_FALSE(fs::exists(dir));
}

TEST(Training, VotedThresholdsAreChosenOnVotedScoresAndBecomeTheModelsDefault) {
  const fs::path dir = fs::path(TRUSSSEG_BINARY_DIR) / "learn_test_train_votes";
  fs::remove_all(dir);
  std::vector<ScanData> train{bar_scan(20), bar_scan(21)}, val{bar_scan(22)};
  TrainOptions o = tiny_training(64, 2);  // fewer points than a scan holds, so that the votes' draws differ
  o.votes = 3;
  const TrainSummary s = train_model(train, val, o, dir, {});
  write_model_dir(dir, describe_model(o.model, o, NormalsConfig{}, s, {{"scans", 3}}));
  const LoadedModel m = load_model_dir(dir, torch::kCPU);
  EXPECT_EQ(m.votes, 3);
  // The stored thresholds are the best F1 and gmean (brute force here) on the three-vote
  // validation scores, which differ from a single pass's, and the reported IoU is counted here.
  const auto voted = predict_scan(*m.net, m.spec, val[0], m.points, torch::kCPU, o.seed + 0, 3);
  const Oracle best = brute_force_thresholds(voted, val[0].truth);
  EXPECT_DOUBLE_EQ(m.threshold_pr, best.pr);
  EXPECT_DOUBLE_EQ(m.threshold_roc, best.roc);
  EXPECT_NEAR(counted_iou(voted, val[0].truth, m.threshold_pr), s.val_at_pr.iou, 1e-9);
  EXPECT_NE(predict_scan(*m.net, m.spec, val[0], m.points, torch::kCPU, o.seed + 0, 1), voted);
  // A model.json from before voting (no "inference") is a single-pass model; a nonsense count is refused.
  nlohmann::json meta = m.meta;
  meta.erase("inference");
  write_model_dir(dir, meta);
  EXPECT_EQ(load_model_dir(dir, torch::kCPU).votes, 1);
  meta["inference"] = {{"votes", 0}};
  write_model_dir(dir, meta);
  EXPECT_THROW(load_model_dir(dir, torch::kCPU), InputError);
  fs::remove_all(dir);
}

TEST(Training, ResumeContinuesFromTheCheckpointLikeAnUninterruptedRun) {
  const fs::path a = fs::path(TRUSSSEG_BINARY_DIR) / "learn_test_resume_a";
  const fs::path b = fs::path(TRUSSSEG_BINARY_DIR) / "learn_test_resume_b";
  fs::remove_all(a);
  fs::remove_all(b);
  std::vector<ScanData> train{bar_scan(20), bar_scan(21)}, val{bar_scan(22)};
  TrainOptions o;
  o.model = small_pointnet(parse_feature_set("C"));
  o.points = 150;
  o.epochs = 2;
  o.batch = 1;
  const TrainSummary full = train_model(train, val, o, a);
  // Interrupted after one epoch: stop in the callback, then resume.
  TrainCallbacks stop;
  stop.on_epoch = [](const EpochLog&) { throw std::runtime_error("interrupt"); };
  EXPECT_THROW(train_model(train, val, o, b, stop), std::runtime_error);
  EXPECT_TRUE(fs::exists(b / "checkpoint.pt"));
  o.resume = true;
  // Resumed with another sample size or batch, the run would continue other training on these
  // weights (a PointNet's shapes depend on neither): refused, the state left as it was.
  TrainOptions other = o;
  other.points = 151;
  EXPECT_THROW(train_model(train, val, other, b), InputError);
  other = o;
  other.batch = 2;
  EXPECT_THROW(train_model(train, val, other, b), InputError);
  other = o;
  other.epochs = 3;  // a longer run is the same run
  const TrainSummary resumed = train_model(train, val, other, b);
  ASSERT_EQ(resumed.epochs.size(), 3u);
  EXPECT_NEAR(resumed.epochs[1].val_loss, full.epochs[1].val_loss, 1e-5);
  EXPECT_THROW(train_model(train, val, o, b), InputError) << "nothing left to resume";
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(Training, InitWeightsStartFromTheTrainedModel) {
  const fs::path a = fs::path(TRUSSSEG_BINARY_DIR) / "learn_test_init_a";
  const fs::path b = fs::path(TRUSSSEG_BINARY_DIR) / "learn_test_init_b";
  const fs::path c = fs::path(TRUSSSEG_BINARY_DIR) / "learn_test_init_c";
  for (const auto& d : {a, b, c}) fs::remove_all(d);
  std::vector<ScanData> train{bar_scan(30), bar_scan(31)}, val{bar_scan(32)};
  TrainOptions o;
  o.model = small_pointnet(parse_feature_set("VC"));
  o.points = 200;
  o.batch = 2;
  o.lr = 1e-2;
  o.epochs = 4;
  const TrainSummary base = train_model(train, val, o, a);
  o.epochs = 1;
  const TrainSummary scratch = train_model(train, val, o, b);
  o.init_weights = (a / "model.pt").string();
  const TrainSummary tuned = train_model(train, val, o, c);
  EXPECT_LT(tuned.epochs[0].val_loss, scratch.epochs[0].val_loss);
  // The start is the base model's best weights: with a step too small to move them, the first
  // epoch's validation loss (same validation draws, seeded per scan) is the base's best one.
  fs::remove_all(c);
  o.lr = 1e-12;
  const TrainSummary still = train_model(train, val, o, c);
  EXPECT_NEAR(still.epochs[0].val_loss, base.best_val_loss, 1e-6 * base.best_val_loss);
  EXPECT_GT(std::abs(scratch.epochs[0].val_loss - base.best_val_loss), 1e-3);
  // Weights of another architecture are refused with the file's name.
  std::get<PointNetSpec>(o.model.arch).head = {8};
  EXPECT_THROW(train_model(train, val, o, c), InputError);
  for (const auto& d : {a, b, c}) fs::remove_all(d);
}

TEST(Split, SeededDisjointAndCovering) {
  auto [t, v] = split_dataset(10, 0.2, 5);
  EXPECT_EQ(v.size(), 2u);
  EXPECT_EQ(t.size(), 8u);
  std::vector<std::size_t> all(t);
  all.insert(all.end(), v.begin(), v.end());
  std::sort(all.begin(), all.end());
  for (std::size_t i = 0; i < 10; ++i) EXPECT_EQ(all[i], i);
  EXPECT_EQ(split_dataset(10, 0.2, 5).second, v);
  EXPECT_EQ(split_dataset(2, 0.2, 0).second.size(), 1u);
  EXPECT_THROW(split_dataset(10, 1.5, 0), InputError);
}

TEST(Voxelize, GroupsPointsByCellAndSkipsNaN) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Eigen::Vector3f> p{{0.1f, 0.1f, 0.1f}, {0.4f, 0.2f, 0.3f}, {-0.1f, 0, 0}, {nan, 0, 0}, {0.6f, 0, 0}};
  const Voxelization v = voxelize(p, 0.5f);
  ASSERT_EQ(v.voxel.size(), 3u);
  EXPECT_EQ(v.inverse, (std::vector<std::int64_t>{0, 0, 1, -1, 2}));
  EXPECT_EQ(v.voxel[1], Eigen::Vector3i(-1, 0, 0));
  EXPECT_EQ(v.representative, (std::vector<std::int64_t>{0, 2, 4}));
  EXPECT_THROW(voxelize(p, 0.f), InputError);
}
