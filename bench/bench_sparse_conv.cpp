// The sparse convolution engine on a simulated OS1-128 scan: the coordinate hash against
// std::unordered_map, then every layer shape of MinkUNet34C (time, effective GFLOP/s, and beside
// it libtorch's dense matrix products of the same gathered shapes, the floor that gathers and
// scatters add to), the two ways of forming gradients, and the whole network. Measures and prints;
// never a test.
//   bench_sparse_conv [VOXEL_M=0.05] [SCENE=ortho-test | FILE.pcd] [SEED=100] [THREADS=0 (libtorch default)] [net]
// A SCENE simulates scan 0 of world SEED; a FILE.pcd is read instead (e.g. a validation scan).
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <unordered_map>

#include <sys/resource.h>

#include "trussseg/io/pcd.hpp"
#include "trussseg/learn/minkunet.hpp"
#include "trussseg/learn/sparse/conv.hpp"
#include "trussseg/learn/voxelize.hpp"
#include "trussseg/sim/pose_sampler.hpp"
#include "trussseg/sim/ray_caster.hpp"
#include "trussseg/sim/scene.hpp"
#include "trussseg/sim/sensor.hpp"

using namespace trussseg;
using namespace trussseg::learn;
using Clock = std::chrono::steady_clock;

namespace {

/// Best of `reps` runs (at least one), in seconds: the machine is shared, the minimum is the
/// least disturbed.
double best_of(int reps, const std::function<void()>& f) {
  double best = 1e30;
  for (int r = 0; r < std::max(reps, 1); ++r) {
    const auto t0 = Clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return best;
}

/// Processor seconds of this process (every thread): on a shared machine the wall time is a time
/// share, the processor time is the work itself.
double cpu_now() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

/// Best wall and best processor time of `reps` runs.
std::pair<double, double> wall_and_cpu(int reps, const std::function<void()>& f) {
  double cpu = 1e30;
  const double wall = best_of(reps, [&] {
    const double c0 = cpu_now();
    f();
    cpu = std::min(cpu, cpu_now() - c0);
  });
  return {wall, cpu};
}

struct Layer {
  const char* name;
  int in_stride, kernel, stride, cin, cout;
  bool transposed;
  int count;  ///< how many layers of MinkUNet34C have this shape
};

// MinkUNet34C (C features, 1 input channel), layer shapes in the order of the forward pass.
const Layer kLayers[] = {
    {"stem k5", 1, 5, 1, 1, 32, false, 1},
    {"down k2s2 1->2", 1, 2, 2, 32, 32, false, 1},
    {"block1 k3", 2, 3, 1, 32, 32, false, 4},
    {"down k2s2 2->4", 2, 2, 2, 32, 32, false, 1},
    {"block2 k3 32-64", 4, 3, 1, 32, 64, false, 1},
    {"block2 k3", 4, 3, 1, 64, 64, false, 5},
    {"down k2s2 4->8", 4, 2, 2, 64, 64, false, 1},
    {"block3 k3 64-128", 8, 3, 1, 64, 128, false, 1},
    {"block3 k3", 8, 3, 1, 128, 128, false, 7},
    {"down k2s2 8->16", 8, 2, 2, 128, 128, false, 1},
    {"block4 k3 128-256", 16, 3, 1, 128, 256, false, 1},
    {"block4 k3", 16, 3, 1, 256, 256, false, 11},
    {"up k2s2 16->8", 16, 2, 2, 256, 256, true, 1},
    {"block5 k3 384-256", 8, 3, 1, 384, 256, false, 1},
    {"block5 k3", 8, 3, 1, 256, 256, false, 3},
    {"up k2s2 8->4", 8, 2, 2, 256, 128, true, 1},
    {"block6 k3 192-128", 4, 3, 1, 192, 128, false, 1},
    {"block6 k3", 4, 3, 1, 128, 128, false, 3},
    {"up k2s2 4->2", 4, 2, 2, 128, 96, true, 1},
    {"block7 k3 128-96", 2, 3, 1, 128, 96, false, 1},
    {"block7 k3", 2, 3, 1, 96, 96, false, 3},
    {"up k2s2 2->1", 2, 2, 2, 96, 96, true, 1},
    {"block8 k3 128-96", 1, 3, 1, 128, 96, false, 1},
    {"block8 k3", 1, 3, 1, 96, 96, false, 3},
};

}  // namespace

int main(int argc, char** argv) {
  const float voxel = argc > 1 ? std::strtof(argv[1], nullptr) : 0.05f;
  const std::string scene_name = argc > 2 ? argv[2] : "ortho-test";
  const std::uint64_t seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 100;
  if (argc > 4 && std::atoi(argv[4]) > 0) torch::set_num_threads(std::atoi(argv[4]));
  // "net": only the whole network (its peak RSS then is the network's, not the layer tables').
  const bool net_only = argc > 5 && std::string(argv[5]) == "net";
  torch::manual_seed(0);

  std::vector<Eigen::Vector3f> points;
  const bool from_file = scene_name.size() > 4 && scene_name.ends_with(".pcd");
  if (from_file) {
    for (const auto& p : read_pcd(scene_name).positions())
      if (p.allFinite()) points.push_back(p);
  } else {
    // One OS1-128 scan of the scene's world `seed` (scan 0), in the sensor frame.
    const SceneSpec spec = load_scene_spec(scene_name);
    const SensorModel sensor = load_sensor_model("os1-128");
    const Scene scene = build_scene(spec, shared_scene_seed(seed));
    const RayCaster caster(scene.mesh);
    const Eigen::Isometry3f pose = sample_sensor_pose(spec, scene, scan_seed(seed, 0, ScanStream::Pose)).transform();
    Scan scan;
    caster.scan(sensor, pose, scan_seed(seed, 0, ScanStream::Noise), scan);
    for (const auto& p : scan.points)
      if (p.allFinite()) points.push_back(p);
  }
  const Voxelization v = voxelize(points, voxel);
  std::vector<std::int32_t> c;
  for (const auto& q : v.voxel) c.insert(c.end(), {0, q.x(), q.y(), q.z()});
  const torch::Tensor coords = torch::from_blob(c.data(), {std::int64_t(v.voxel.size()), 4}, torch::kInt32).clone();
  if (from_file)
    std::printf("%s: %zu returns, %zu voxels of %.3g m; libtorch threads %d\n", scene_name.c_str(), points.size(),
                v.voxel.size(), double(voxel), torch::get_num_threads());
  else
    std::printf("scene %s world %llu, OS1-128 scan 0: %zu returns, %zu voxels of %.3g m; libtorch threads %d\n",
                scene_name.c_str(), static_cast<unsigned long long>(seed), points.size(), v.voxel.size(), double(voxel),
                torch::get_num_threads());
  // The dense product's throughput on this machine (square-ish shapes of the network's middle),
  // the floor any gather-GEMM-scatter pass is measured against.
  {
    const torch::Tensor a = torch::randn({16384, 128}), b = torch::randn({128, 128});
    torch::Tensor c = torch::empty({16384, 128});
    const auto [t, cpu] = wall_and_cpu(10, [&] { at::mm_out(c, a, b); });
    const double flop = 2.0 * 16384 * 128 * 128;
    std::printf("dense GEMM 16384 x 128 x 128: best %.2f ms wall (%.1f GFLOP/s), %.2f ms of processor time (%.1f GFLOP per "
                "processor second)\n", 1e3 * t, flop / t * 1e-9, 1e3 * cpu, flop / cpu * 1e-9);
  }

  // ---- coordinate hash: build + the 27 lookups per voxel of a k3 kernel map.
  if (!net_only) {
    std::vector<std::uint64_t> keys;
    for (const auto& q : v.voxel) keys.push_back(sparse::pack_coord(0, q.x(), q.y(), q.z()));
    std::int64_t found = 0;
    auto lookups = [&](auto&& find) {
      for (const auto& q : v.voxel)
        for (int dx = -1; dx <= 1; ++dx)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dz = -1; dz <= 1; ++dz) found += find(sparse::pack_coord(0, q.x() + dx, q.y() + dy, q.z() + dz)) >= 0;
    };
    const double open_build = best_of(5, [&] {
      sparse::CoordHashTable t(keys.size());
      for (std::size_t i = 0; i < keys.size(); ++i) t.insert(keys[i], std::int32_t(i));
    });
    sparse::CoordHashTable open(keys.size());
    for (std::size_t i = 0; i < keys.size(); ++i) open.insert(keys[i], std::int32_t(i));
    const double open_find = best_of(5, [&] { lookups([&](std::uint64_t k) { return open.find(k); }); });
    const double std_build = best_of(5, [&] {
      std::unordered_map<std::uint64_t, std::int32_t> t;
      t.reserve(keys.size());
      for (std::size_t i = 0; i < keys.size(); ++i) t.emplace(keys[i], std::int32_t(i));
    });
    std::unordered_map<std::uint64_t, std::int32_t> um;
    um.reserve(keys.size());
    for (std::size_t i = 0; i < keys.size(); ++i) um.emplace(keys[i], std::int32_t(i));
    const double std_find = best_of(5, [&] {
      lookups([&](std::uint64_t k) {
        auto it = um.find(k);
        return it == um.end() ? -1 : it->second;
      });
    });
    std::printf("\ncoordinate hash, %zu keys, %zu lookups (k3 neighbourhoods; %lld hits over all runs):\n", keys.size(),
                keys.size() * 27, static_cast<long long>(found));
    std::printf("  open addressing     : build %7.2f ms, lookups %7.2f ms (%.1f ns each)\n", 1e3 * open_build,
                1e3 * open_find, 1e9 * open_find / double(keys.size() * 27));
    std::printf("  std::unordered_map  : build %7.2f ms, lookups %7.2f ms (%.1f ns each)\n", 1e3 * std_build,
                1e3 * std_find, 1e9 * std_find / double(keys.size() * 27));
  }

  // ---- kernel maps of the network's shapes, built once per pass.
  if (!net_only) {
  auto manager = std::make_shared<sparse::CoordinateManager>(coords);
  std::printf("\nkernel maps (built once per forward pass, shared by every layer of the shape and the backward pass):\n");
  for (const Layer& l : kLayers) {
    const int lo = l.transposed ? l.in_stride / l.stride : l.in_stride, hi = l.transposed ? l.in_stride : l.in_stride * l.stride;
    const auto t0 = Clock::now();
    const std::size_t before = manager->kernel_maps_built();
    const sparse::KernelMap& km = manager->kernel_map(lo, hi, l.kernel);
    if (manager->kernel_maps_built() == before) continue;
    std::printf("  stride %2d -> %2d, k%d: %7lld -> %7lld sites, %8lld pairs, %.2f ms\n", lo, hi, l.kernel,
                static_cast<long long>(km.in_rows), static_cast<long long>(km.out_rows), static_cast<long long>(km.start.back()),
                1e3 * std::chrono::duration<double>(Clock::now() - t0).count());
  }

  // ---- every layer shape: forward, forward + backward (custom Function and plain autograd ops),
  // and the dense GEMMs of the gathered shapes alone; milliseconds of processor time.
  std::printf("\n%-18s %4s %4s %8s | %8s %7s | %8s %8s | %8s %7s | %5s\n", "layer", "cin", "cout", "pairs", "fwd ms",
              "GFLOP/s", "f+b cust", "f+b auto", "GEMM ms", "GFLOP/s", "x");
  double total_fwd = 0, total_fb = 0, total_gemm = 0, total_flop = 0;
  for (const Layer& l : kLayers) {
    const int lo = l.transposed ? l.in_stride / l.stride : l.in_stride, hi = l.transposed ? l.in_stride : l.in_stride * l.stride;
    const sparse::KernelMap& km = manager->kernel_map(lo, hi, l.kernel);
    const std::int64_t rows_in = l.transposed ? km.out_rows : km.in_rows;
    const torch::Tensor x = torch::randn({rows_in, l.cin});
    const torch::Tensor w = torch::randn({km.volume(), l.cin, l.cout}) * 0.05;
    const double flop = 2.0 * double(km.start.back()) * l.cin * l.cout;
    const int reps = flop > 2e9 ? 2 : 4;
    // Processor time: on the shared machine the wall time of a layer is mostly the other jobs'.
    const double fwd = wall_and_cpu(reps, [&] {
                         torch::NoGradGuard g;
                         sparse::convolve(x, w, km, l.transposed);
                       }).second;
    auto fb = [&](sparse::ConvBackward b) {
      const torch::Tensor xg = x.clone().requires_grad_(), wg = w.clone().requires_grad_();
      return wall_and_cpu(reps, [&] { sparse::convolve(xg, wg, km, l.transposed, b).sum().backward(); }).second;
    };
    const double fb_custom = fb(sparse::ConvBackward::custom), fb_auto = fb(sparse::ConvBackward::autograd);
    // The same products on already gathered rows (the floor of a gather-GEMM-scatter pass).
    std::vector<torch::Tensor> gathered;
    for (int u = 0; u < km.volume(); ++u) gathered.push_back(torch::randn({km.pairs(u), l.cin}));
    const double gemm = wall_and_cpu(reps, [&] {
                          torch::NoGradGuard g;
                          for (int u = 0; u < km.volume(); ++u) gathered[std::size_t(u)].mm(w[u]);
                        }).second;
    std::printf("%-18s %4d %4d %8lld | %8.2f %7.1f | %8.2f %8.2f | %8.2f %7.1f | %5.2f\n", l.name, l.cin, l.cout,
                static_cast<long long>(km.start.back()), 1e3 * fwd, flop / fwd * 1e-9, 1e3 * fb_custom, 1e3 * fb_auto,
                1e3 * gemm, flop / gemm * 1e-9, fwd / gemm);
    total_fwd += l.count * fwd;
    total_fb += l.count * fb_custom;
    total_gemm += l.count * gemm;
    total_flop += l.count * flop;
  }
  std::printf("all convolutions of the network (shapes x their counts, %.1f GFLOP): forward %.1f ms (GEMMs alone %.1f ms, x%.2f), "
              "forward + backward %.1f ms\n",
              1e-9 * total_flop, 1e3 * total_fwd, 1e3 * total_gemm, total_fwd / total_gemm, 1e3 * total_fb);

  }

  // ---- the whole network: inference, and one training step's forward + backward.
  const torch::Tensor feats = torch::randn({coords.size(0), 1});
  ModelSpec ms = default_minkunet_spec(parse_feature_set("C"));
  std::get<MinkUNetSpec>(ms.arch).voxel = voxel;
  MinkUNet net(ms);
  net.eval();
  const auto [infer, infer_cpu] = wall_and_cpu(3, [&] {
    torch::NoGradGuard g;
    net.forward_voxels(coords, feats);
  });
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("MinkUNet34C inference %.1f ms wall, %.1f ms of processor time, peak RSS so far %.0f MB\n", 1e3 * infer,
              1e3 * infer_cpu, double(usage.ru_maxrss) / 1024.0);
  std::fflush(stdout);
  net.train();
  const auto [step, step_cpu] = wall_and_cpu(2, [&] { net.forward_voxels(coords, feats).sum().backward(); });
  std::printf("MinkUNet34C on the scan's %lld voxels: inference %.1f ms, training forward + backward %.1f ms wall, "
              "%.1f ms of processor time (maps and BatchNorm included)\n",
              static_cast<long long>(coords.size(0)), 1e3 * infer, 1e3 * step, 1e3 * step_cpu);
  return 0;
}
