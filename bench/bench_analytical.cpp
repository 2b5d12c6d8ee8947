// Latency, per-stage cost, peak memory and IoU of the analytical segmenter, per mode.
//
//   bench_analytical [DIR] [--mode M]... [--config FILE.yaml]... [--repeat R] [--threads T] [--limit N]
//                    [--scene S --count N] [--dump OUT] [--default-malloc]
//
// DIR: a directory of labelled PCD scans (fields x y z label). Without DIR, `--count` scans of
// `--scene` (default ortho-test, 20 scans) are simulated into a temporary directory first.
// Scans are streamed one at a time so the peak RSS is that of segmenting one scan, not of holding
// the dataset. Run under `taskset -c 0` for single-core numbers (also pass --threads 1).
// --repeat R segments each scan R times (default 1, see below); the latencies printed are the median
// and p95 over every pass of every scan.
// --dump OUT writes each scan's predictions (one byte per point) to OUT/<mode>/<scan>.pred, so that
// two builds can be compared decision for decision (diff -r).
// Freed memory is kept in the process between scans (retain_freed_memory(), as the CLI does);
// --default-malloc measures glibc's default policy instead, which returns it to the kernel and
// pays page faults on every scan.
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "trussseg/config/analytical_config_yaml.hpp"
#include "trussseg/core/allocator.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/core/point_cloud.hpp"
#include "trussseg/eval/metrics.hpp"
#include "trussseg/eval/report.hpp"
#include "trussseg/io/pcd.hpp"
#include "trussseg/io/pcd_directory.hpp"
#include "trussseg/seg/analytical.hpp"
#include "trussseg/sim/dataset.hpp"

namespace fs = std::filesystem;
using namespace trussseg;

namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t k = std::min(v.size() - 1, std::size_t(q * double(v.size() - 1) + 0.5));
  return v[k];
}

int usage() {
  std::fprintf(stderr,
               "usage: bench_analytical [DIR] [--mode M]... [--config FILE.yaml]... [--repeat R] [--threads T] [--limit N] "
               "[--scene S] [--count N] [--dump OUT] [--default-malloc]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) try {
  std::string dir, scene = "ortho-test", dump;
  // Runs in the order given: a mode name's preset, or a YAML config file (labelled by its stem).
  std::vector<std::pair<std::string, AnalyticalConfig>> runs;
  // One pass per scan by default: a scanner's stream segments each scan once, with the scan new to
  // the caches, and that is what `trussseg evaluate` times and the README's numbers are. Repeats
  // segment the same scan again from warm caches and pull the median below that steady state;
  // --repeat R > 1 measures the segmenter's own cost with the input already in cache.
  int repeat = 1, threads = 0;
  bool retain = true;  // keep freed memory in the process, as the CLI does (core/allocator.hpp)
  std::size_t limit = 0, count = 20;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw InputError(a + ": missing value");
      return argv[++i];
    };
    if (a == "--mode") {
      const std::string mode = next();
      runs.emplace_back(mode, analytical_config_for_mode(mode));
    } else if (a == "--config") {
      const fs::path file = next();
      runs.emplace_back(file.stem().string(), load_analytical_config(file));
    }
    else if (a == "--repeat") repeat = std::max(1, std::atoi(next().c_str()));
    else if (a == "--threads") threads = std::atoi(next().c_str());
    else if (a == "--limit") limit = std::size_t(std::atoll(next().c_str()));
    else if (a == "--scene") scene = next();
    else if (a == "--dump") dump = next();
    else if (a == "--count") count = std::size_t(std::atoll(next().c_str()));
    else if (a == "--default-malloc") retain = false;
    else if (a == "-h" || a == "--help") return usage();
    else if (!a.empty() && a[0] != '-' && dir.empty()) dir = a;
    else return usage();
  }
  if (retain) retain_freed_memory();
  if (runs.empty())
    for (const auto& mode : analytical_mode_names()) runs.emplace_back(mode, analytical_config_for_mode(mode));
  std::unique_ptr<tbb::global_control> gc;
  if (threads > 0) gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);

  fs::path data = dir;
  fs::path tmp;
  if (dir.empty()) {
    tmp = fs::temp_directory_path() / ("bench_analytical_" + std::to_string(::getpid()));
    DatasetOptions opt;
    opt.scene = load_scene_spec(scene);
    opt.count = count;
    generate_dataset(opt, tmp);
    data = tmp;
    std::printf("simulated %zu scans of %s\n", count, scene.c_str());
  }
  std::vector<fs::path> files = list_pcd_files(data);
  if (limit && files.size() > limit) files.resize(limit);

  std::printf("%zu scans, repeat %d, threads %s\n", files.size(), repeat,
              threads > 0 ? std::to_string(threads).c_str() : "all");
  std::printf("%-20s %8s %8s %9s %9s  per-stage median ms\n", "mode", "mIoU", "pooled", "med_ms", "p95_ms");
  for (const auto& [mode, config] : runs) {
    AnalyticalSegmenter seg(config);
    std::vector<Confusion> per_cloud;
    std::map<std::string, std::vector<double>> stage;
    std::vector<std::string> order;
    for (const auto& f : files) {
      const PointCloud cloud = read_pcd(f);
      const auto pts = cloud.positions();
      const auto truth = structure_truth(cloud);
      const int w = cloud.organized() ? int(cloud.width) : 0, h = cloud.organized() ? int(cloud.height) : 0;
      AnalyticalResult r;
      for (int k = 0; k < repeat; ++k) {
        r = seg.segment(pts, w, h);
        for (const auto& [name, ms] : r.timings.stages()) {
          if (!stage.count(name)) order.push_back(name);
          stage[name].push_back(ms);
        }
      }
      per_cloud.push_back(confusion(truth, r.pred));
      if (!dump.empty()) {
        const fs::path out = fs::path(dump) / mode / (f.stem().string() + ".pred");
        fs::create_directories(out.parent_path());
        std::ofstream(out, std::ios::binary).write(reinterpret_cast<const char*>(r.pred.data()), std::streamsize(r.pred.size()));
      }
    }
    const DatasetMetrics m = summarize(per_cloud);
    std::printf("%-20s %7.2f%% %7.2f%% %9.3f %9.3f ", mode.c_str(), 100 * m.mean.iou, 100 * m.pooled.iou,
                percentile(stage["total"], 0.5), percentile(stage["total"], 0.95));
    for (const auto& name : order)
      if (name != "total") std::printf(" %s=%.3f", name.c_str(), percentile(stage[name], 0.5));
    std::printf("\n");
    std::fflush(stdout);
  }
  std::printf("peak RSS %.1f MB\n", peak_rss_mb());
  if (!tmp.empty()) fs::remove_all(tmp);
  return 0;
} catch (const InputError& e) {
  std::fprintf(stderr, "bench_analytical: %s\n", e.what());
  return 2;
}
