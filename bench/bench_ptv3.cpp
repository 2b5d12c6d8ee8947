// Point Transformer V3 on one labelled scan: whole-scan inference time (best of REPS, no
// gradients) of the paper's configuration and of the CPU-sized one, with each attention kernel
// (matmul + softmax, and libtorch's _scaled_dot_product_attention), and one training step
// (forward, loss, backward) of each configuration. Random weights: time does not depend on them.
// Measures and prints; never a test.
//   bench_ptv3 SCAN.pcd [REPS=3] [FEATURES=C] [THREADS=0 (libtorch default)]
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>

#include "trussseg/io/pcd.hpp"
#include "trussseg/learn/features.hpp"
#include "trussseg/learn/input.hpp"
#include "trussseg/learn/model_dir.hpp"
#include "trussseg/learn/ptv3.hpp"
#include "trussseg/learn/voxelize.hpp"

using namespace trussseg;
using namespace trussseg::learn;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_ptv3 SCAN.pcd [REPS=3] [FEATURES=C] [THREADS=0]\n");
    return 2;
  }
  const int reps = argc > 2 ? std::atoi(argv[2]) : 3;
  const FeatureSet features = parse_feature_set(argc > 3 ? argv[3] : "C");
  if (argc > 4 && std::atoi(argv[4]) > 0) torch::set_num_threads(std::atoi(argv[4]));
  const ScanData scan = prepare_scan(read_pcd(argv[1]), NormalsConfig{}, "label", argv[1]);
  std::printf("scan %s: %zu valid points, %zu cells of 0.05 m, %d threads\n", argv[1], scan.valid.size(),
              voxelize(scan.xyz, 0.05f).voxel.size(), torch::get_num_threads());
  std::mt19937_64 rng(0);
  BatchBuilder builder(features, false);
  builder.add(scan, scan.valid, {}, {}, rng);
  const PointBatch batch = builder.batch();
  const torch::Tensor truth = builder.truth();
  for (const bool small : {false, true}) {
    for (const char* kernel : {"matmul", "sdpa"}) {
      ModelSpec spec = default_ptv3_spec(features, small);
      std::get<PTv3Spec>(spec.arch).attention = kernel;
      torch::manual_seed(0);
      auto net = make_model(spec);
      std::int64_t params = 0;
      for (const auto& p : net->parameters()) params += p.numel();
      net->eval();
      double best = 1e30;
      for (int r = 0; r < std::max(reps, 1); ++r) {
        torch::NoGradGuard no_grad;
        const auto t0 = Clock::now();
        net->forward(batch);
        best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
      }
      std::printf("%-5s %-6s %9lld parameters: inference %8.1f ms per scan\n", small ? "small" : "paper", kernel,
                  static_cast<long long>(params), 1e3 * best);
      if (std::string(kernel) == "matmul") {
        net->train();
        const auto t0 = Clock::now();
        const torch::Tensor loss = torch::binary_cross_entropy_with_logits(net->forward(batch), truth);
        loss.backward();
        std::printf("%-5s %-6s training step (forward, BCE, backward) %8.1f ms per scan\n", small ? "small" : "paper", kernel,
                    1e3 * std::chrono::duration<double>(Clock::now() - t0).count());
      }
    }
  }
  return 0;
}
