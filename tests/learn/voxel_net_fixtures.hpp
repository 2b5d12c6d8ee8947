#pragma once
// What the tests of the voxel networks (test_minkunet.cpp, test_ptv3.cpp) share: their tiny
// labelled synthetic scans, small model specs, the batch of one whole scan, a parameter count, a
// loop fitting one batch and the checks of a model.json round trip and of saved weights.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "trussseg/core/error.hpp"
#include "trussseg/learn/features.hpp"
#include "trussseg/learn/input.hpp"
#include "trussseg/learn/model.hpp"
#include "trussseg/learn/model_dir.hpp"

namespace trussseg::learn::fixtures {

inline std::int64_t parameter_count(torch::nn::Module& m) {
  std::int64_t n = 0;
  for (const auto& p : m.parameters()) n += p.numel();
  return n;
}

/// A scan of points `p` labelled `label`, with `nan_rays` NaN rays (label 0) after them, as the
/// networks receive it (prepare_scan with default normals).
inline ScanData labelled_scan(std::vector<Eigen::Vector3f> p, std::vector<float> label, int nan_rays,
                              const std::string& name) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int i = 0; i < nan_rays; ++i) p.emplace_back(nan, nan, nan), label.push_back(0);
  PointCloud cloud = make_xyz_cloud(p);
  cloud.set_scalar({"label", ScalarKind::Uint, 4, 1}, label);
  return prepare_scan(cloud, NormalsConfig{}, "label", name);
}

/// Ground (label 0) under two bars (label 1), with NaN rays: voxels of 0.1 m touch each other.
inline ScanData two_bars(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.5f, 1.5f), h(0.1f, 1.5f), a(0.f, 6.2831853f);
  std::vector<Eigen::Vector3f> p;
  std::vector<float> label;
  for (int i = 0; i < 400; ++i) p.emplace_back(u(rng), u(rng), -1.f), label.push_back(0);
  for (const Eigen::Vector2f& c : {Eigen::Vector2f(-0.5f, 0.3f), Eigen::Vector2f(0.6f, -0.4f)})
    for (int i = 0; i < 150; ++i) {
      const float t = a(rng);
      p.emplace_back(c.x() + 0.08f * std::cos(t), c.y() + 0.08f * std::sin(t), -1.f + h(rng));
      label.push_back(1);
    }
  return labelled_scan(std::move(p), std::move(label), 3, "bars" + std::to_string(seed));
}

/// A floor (label 0) and a vertical square tube (label 1) 0.3 m wide, with a NaN ray.
inline ScanData floor_and_tube(unsigned seed, int floor_points = 500) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-2.f, 2.f), h(0.f, 2.f), side(-0.15f, 0.15f);
  std::vector<Eigen::Vector3f> p;
  std::vector<float> label;
  for (int i = 0; i < floor_points; ++i) p.emplace_back(u(rng), u(rng), -1.2f), label.push_back(0);
  for (int i = 0; i < 300; ++i) {
    const float s = side(rng);
    const int face = i % 4;
    const float x = face < 2 ? (face == 0 ? -0.15f : 0.15f) : s, y = face < 2 ? s : (face == 2 ? -0.15f : 0.15f);
    p.emplace_back(0.4f + x, -0.3f + y, -1.0f + h(rng));
    label.push_back(1);
  }
  return labelled_scan(std::move(p), std::move(label), 1, "tube" + std::to_string(seed));
}

/// A narrow, shallow MinkUNet of MinkUNet34C's shape at 0.1 m voxels, for the quick tests.
inline ModelSpec small_minkunet(const std::string& features) {
  ModelSpec s = default_minkunet_spec(parse_feature_set(features));
  MinkUNetSpec& a = std::get<MinkUNetSpec>(s.arch);
  a.voxel = 0.1f;
  a.stem = 8;
  a.encoder_planes = {8, 16, 16, 16};
  a.encoder_blocks = {1, 1, 1, 1};
  a.decoder_planes = {16, 16, 8, 8};
  a.decoder_blocks = {1, 1, 1, 1};
  return s;
}

/// Two stages, one block each: the smallest network of PTv3's layout, at 0.1 m cells.
inline ModelSpec tiny_ptv3(const std::string& features, double drop_path = 0) {
  ModelSpec s = default_ptv3_spec(parse_feature_set(features));
  PTv3Spec& a = std::get<PTv3Spec>(s.arch);
  a.grid = 0.1f;
  a.enc_depths = {1, 1};
  a.enc_channels = {16, 32};
  a.enc_heads = {2, 2};
  a.enc_patch = {48, 48};
  a.dec_depths = {1};
  a.dec_channels = {16};
  a.dec_heads = {2};
  a.dec_patch = {48};
  a.drop_path = drop_path;
  return s;
}

/// Every valid point of one scan as the encoder input (and query), in the sensor frame as the
/// voxel networks take it; `truth` (optional) gets the points' labels.
inline PointBatch whole_scan(const ModelSpec& spec, const ScanData& s, torch::Tensor* truth = nullptr) {
  std::mt19937_64 rng(0);
  BatchBuilder b(spec.features, false);
  b.add(s, s.valid, {}, {}, rng);
  if (truth) *truth = b.truth();
  return b.batch();
}

/// `steps` optimiser steps on one batch in training mode: the loss before the first and, in
/// inference mode, after the last.
inline std::pair<double, double> fit_one_batch(SegmentationNet& net, torch::optim::Optimizer& optim, const PointBatch& batch,
                                               const torch::Tensor& truth, int steps,
                                               const std::function<torch::Tensor(const torch::Tensor&, const torch::Tensor&)>& loss_of) {
  double first = 0;
  for (int step = 0; step < steps; ++step) {
    net.train();
    const torch::Tensor loss = loss_of(net.forward(batch), truth);
    if (step == 0) first = loss.item<double>();
    optim.zero_grad();
    loss.backward();
    optim.step();
  }
  net.eval();
  torch::NoGradGuard no_grad;
  return {first, loss_of(net.forward(batch), truth).item<double>()};
}

/// The description `j` with each (key, value) put in turn is refused naming its source.
inline void expect_json_refusals(const nlohmann::json& j, const std::vector<std::pair<std::string, nlohmann::json>>& bad_values) {
  for (const auto& [key, value] : bad_values) {
    nlohmann::json bad = j;
    bad[key] = value;
    try {
      model_spec_from_json(bad, "model.json");
      ADD_FAILURE() << key << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("model.json: ", 0), 0u) << e.what();
    }
  }
}

/// Weights of `a` (spec `spec`) saved to `file` and loaded into a network built from `back`
/// with another seed give the same scores of `s`.
inline void expect_weights_round_trip(SegmentationNet& a, const ModelSpec& spec, const ModelSpec& back, const ScanData& s,
                                      const std::filesystem::path& file) {
  save_weights(a, file);
  torch::manual_seed(99);
  auto b = make_model(back);
  load_weights(*b, file, torch::kCPU);
  a.eval(), b->eval();
  EXPECT_EQ(predict_scan(a, spec, s, 1 << 20, torch::kCPU), predict_scan(*b, back, s, 1 << 20, torch::kCPU));
}

}  // namespace trussseg::learn::fixtures
