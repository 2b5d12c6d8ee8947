// trussseg simulate: a labelled dataset of simulated LiDAR scans (see sim/dataset.hpp for the layout).
#include <tbb/global_control.h>

#include <charconv>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "progress.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/sim/bar.hpp"
#include "trussseg/sim/dataset.hpp"
#include "trussseg/sim/scene_presets.hpp"

namespace trussseg::cli {
namespace {

struct SimulateArgs {
  std::string scene = "ortho-test";
  std::string sensor = "os1-128";
  long long count = 0;
  std::string out;
  unsigned long long seed = 0;
  int jobs = 0;
  bool unorganized = false;
  std::string encoding = "binary";
  std::string shard = "0/1";
  std::string label_mode;
  bool force = false;
};

void parse_shard(const std::string& s, DatasetOptions& o) {
  const auto [i, n] = parse_shard_option(s);
  o.shard_index = i;
  o.shard_count = n;
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  auto* cmd = app.add_subcommand("simulate", "Simulate labelled LiDAR scans of a scene into a directory of PCD files");
  cmd->add_option("--scene", args->scene, "Scene preset (" + join_names(scene_preset_names()) + ") or YAML file")
      ->capture_default_str();
  cmd->add_option("--sensor", args->sensor, "Sensor preset (" + join_names(sensor_preset_names()) + ") or YAML file")
      ->capture_default_str();
  cmd->add_option("--count", args->count, "Number of scans in the dataset (all shards together)")->required();
  add_out_option(*cmd, args->out, "Output directory (created; existing valid scans are kept: resume)")->required();
  cmd->add_option("--seed", args->seed, "Dataset seed: every scan derives from (seed, index) alone")
      ->capture_default_str();
  cmd->add_option("--jobs", args->jobs, "Worker threads (0 = all cores); never changes the output")
      ->capture_default_str();
  cmd->add_flag("--unorganized", args->unorganized, "Drop no-return rays and write HEIGHT 1 clouds");
  cmd->add_option("--encoding", args->encoding, "PCD encoding: binary | binary_compressed | ascii")
      ->capture_default_str();
  cmd->add_option("--shard", args->shard, "Write only scans with index % N == I (I/N, 0-based)")->capture_default_str();
  cmd->add_option("--label-mode", args->label_mode, "Override the scene's structure labels: face | bar");
  cmd->add_flag("--force", args->force,
                "Start over: remove the dataset's own files in --out first (a dataset of other settings there "
                "is refused otherwise)");
  cmd->callback([args] {
    if (args->count < 1) throw InputError("--count: must be at least 1");
    require_jobs(args->jobs);
    DatasetOptions o;
    parse_shard(args->shard, o);
    o.encoding = parse_pcd_encoding(args->encoding);
    o.count = static_cast<std::size_t>(args->count);
    o.seed = args->seed;
    o.organized = !args->unorganized;
    o.force = args->force;
    o.scene = load_scene_spec(args->scene);
    o.sensor = load_sensor_model(args->sensor);
    if (!args->label_mode.empty()) {
      const LabelMode mode = parse_label_mode(args->label_mode, "--label-mode");
      if (o.scene.structure) o.scene.structure->labels = mode;
      if (o.scene.random_bars) o.scene.random_bars->labels = mode;
    }
    std::optional<tbb::global_control> limit;
    if (args->jobs > 0)
      limit.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(args->jobs));
    Progress progress("simulate", "scans");
    const DatasetResult r =
        generate_dataset(o, args->out, [&](const DatasetProgress& p) { progress(p.done, p.total, p.resumed); });
    const double t = progress.seconds();
    std::printf("simulate: %zu scans in %s (%zu written, %zu already there) in %.2f s, %.1f scans/s\n", r.scans.size(),
                args->out.c_str(), r.written, r.resumed, t, t > 0 ? static_cast<double>(r.written) / t : 0.0);
  });
}

}  // namespace trussseg::cli
