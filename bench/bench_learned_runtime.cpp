// Where the learned methods' CPU time goes: per whole-scan inference and per training step of the
// voxel networks, wall and processor time and minor page faults, in fp32 or bf16, with libtorch's
// own allocator or the caching one (learn/cpu_allocator.hpp); and the rate of bare matrix products
// of the networks' shapes in both precisions. Measures and prints; never a test.
//
//   bench_learned_runtime gemm [THREADS]
//   bench_learned_runtime MODEL SCAN.pcd [VOXEL=0.1] [PRECISION=fp32] [THREADS=2] [STEPS=4] [CROP=8]
//
// MODEL: minkunet34c, ptv3 or ptv3-small (features C). The caching allocator is on unless the
// environment sets TRUSSSEG_CPU_CACHE=0: run both in one interleaved loop to compare.
#include <sys/resource.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <string>
#include <vector>

#include "trussseg/io/pcd.hpp"
#include "trussseg/learn/cpu_allocator.hpp"
#include "trussseg/learn/device.hpp"
#include "trussseg/learn/model_dir.hpp"
#include "trussseg/learn/precision.hpp"
#include "trussseg/learn/trainer.hpp"

using namespace trussseg;
using namespace trussseg::learn;

namespace {

struct Usage {
  double wall = 0, cpu = 0;
  long faults = 0;
};

Usage now() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  return {wall, double(t.tv_sec) + 1e-9 * double(t.tv_nsec), u.ru_minflt};
}

Usage operator-(const Usage& a, const Usage& b) { return {a.wall - b.wall, a.cpu - b.cpu, a.faults - b.faults}; }

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

/// GFLOP/s of (m x k) @ (k x n) in `dtype`, best of five after a warm-up.
double gemm_rate(std::int64_t m, std::int64_t k, std::int64_t n, torch::Dtype dtype, bool transposed_a) {
  const torch::Tensor a = transposed_a ? torch::randn({k, m}).to(dtype).t() : torch::randn({m, k}).to(dtype);
  const torch::Tensor b = torch::randn({k, n}).to(dtype);
  torch::Tensor c = torch::empty({m, n}, torch::TensorOptions().dtype(dtype));
  at::mm_out(c, a, b);
  double best = 1e30;
  for (int r = 0; r < 5; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    at::mm_out(c, a, b);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return 2.0 * double(m) * double(k) * double(n) / best * 1e-9;
}

void gemm_table() {
  std::printf("| m x k x n | fp32 GFLOP/s | bf16 GFLOP/s | bf16, A transposed (weight gradients) |\n|---|---|---|---|\n");
  const std::int64_t shapes[][3] = {{158646, 96, 96}, {98290, 128, 96}, {53474, 384, 256}, {23014, 256, 256},
                                    {72030, 64, 64},  {16384, 128, 128}, {417228, 1, 32},  {96, 158646, 96}};
  for (const auto& s : shapes)
    std::printf("| %lld x %lld x %lld | %.1f | %.1f | %.1f |\n", static_cast<long long>(s[0]), static_cast<long long>(s[1]),
                static_cast<long long>(s[2]), gemm_rate(s[0], s[1], s[2], torch::kFloat32, false),
                gemm_rate(s[0], s[1], s[2], torch::kBFloat16, false), gemm_rate(s[0], s[1], s[2], torch::kBFloat16, true));
}

ModelSpec spec_for(const std::string& model, float voxel, float crop) {
  const FeatureSet c = parse_feature_set("C");
  ModelSpec s;
  if (model == "minkunet34c") {
    s = default_minkunet_spec(c);
    std::get<MinkUNetSpec>(s.arch).voxel = voxel;
  } else if (model == "ptv3" || model == "ptv3-small") {
    s = default_ptv3_spec(c, model == "ptv3-small");
    std::get<PTv3Spec>(s.arch).grid = voxel;
  } else {
    std::fprintf(stderr, "bench_learned_runtime: unknown model '%s'\n", model.c_str());
    std::exit(2);
  }
  s.set_train_crop(crop);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const bool cached = install_cpu_cache();
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_learned_runtime gemm [THREADS] | MODEL SCAN.pcd [VOXEL] [PRECISION] [THREADS] [STEPS] [CROP]\n");
    return 2;
  }
  const std::string model = argv[1];
  if (model == "gemm") {
    set_threads(argc > 2 ? std::atoi(argv[2]) : 1);
    std::printf("bare matrix products, %d libtorch threads, caching allocator %s\n", torch::get_num_threads(), cached ? "on" : "off");
    gemm_table();
    return 0;
  }
  if (argc < 3) return 2;
  const float voxel = argc > 3 ? std::strtof(argv[3], nullptr) : 0.1f;
  const Precision precision = parse_precision(argc > 4 ? argv[4] : "fp32");
  set_threads(argc > 5 ? std::atoi(argv[5]) : 2);
  const int steps = std::max(2, argc > 6 ? std::atoi(argv[6]) : 4);
  const float crop = argc > 7 ? std::strtof(argv[7], nullptr) : 8.f;

  const ScanData scan = prepare_scan(read_pcd(argv[2]), NormalsConfig{}, "label", argv[2]);
  TrainOptions opt;
  opt.model = spec_for(model, voxel, crop);
  opt.points = 1 << 20;
  opt.precision = to_string(precision);
  torch::manual_seed(0);
  auto net = make_model(opt.model);
  net->eval();
  std::printf("%s, %s, voxel %.3g m, %zu returns, %d threads, caching allocator %s\n", model.c_str(), to_string(precision).c_str(),
              double(voxel), scan.valid.size(), torch::get_num_threads(), cached ? "on" : "off");

  auto infer = [&] {
    const PrecisionScope scope(precision);
    predict_scan(*net, opt.model, scan, opt.points, torch::kCPU);
  };
  infer();  // warm-up: the allocator's blocks, oneDNN's kernels
  std::vector<double> wall;
  Usage total{};
  for (int r = 0; r < steps; ++r) {
    const Usage b = now();
    infer();
    const Usage d = now() - b;
    wall.push_back(d.wall);
    total.cpu += d.cpu, total.faults += d.faults;
  }
  std::sort(wall.begin(), wall.end());
  std::printf("inference: median %.1f ms wall, %.1f ms processor, %.0f minor faults per scan, peak RSS %.0f MB\n",
              1e3 * wall[wall.size() / 2], 1e3 * total.cpu / steps, double(total.faults) / steps, peak_rss_mb());
  std::fflush(stdout);

  // A training step (crops of the scan, batch 4, Adam) as train_model takes it. Processor time: the
  // difference of a run of `steps` steps and one of one step, so that building the network and its
  // optimiser state cancel out. Page faults: those of the second run alone divided by its steps
  // (its warm-up included): the first run has filled the allocator with blocks of every size the
  // second asks for, so a difference of the two would count the first run's faults against it.
  const std::vector<ScanData> train{scan};
  auto run = [&](int n) {
    const Usage b = now();
    const std::vector<double> s = time_train_steps(train, opt, n);
    return std::pair{now() - b, s};
  };
  const auto [one, one_s] = run(1);
  const auto [many, many_s] = run(steps);
  std::vector<double> step_wall = many_s;
  std::sort(step_wall.begin(), step_wall.end());
  std::printf("training step (batch 4, %g m crops): median %.1f ms wall, %.1f ms processor, %.0f minor faults per step, "
              "peak RSS %.0f MB\n",
              double(crop), 1e3 * step_wall[step_wall.size() / 2], 1e3 * (many.cpu - one.cpu) / (steps - 1),
              double(many.faults) / (steps + 1), peak_rss_mb());
  return 0;
}
