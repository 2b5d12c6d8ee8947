#include "learn/train_group.hpp"

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "trussseg/core/error.hpp"
#include "trussseg/learn/shard.hpp"

namespace trussseg::cli {

namespace fs = std::filesystem;

RankRun::~RankRun() {
  if (!lead && !dir.empty()) {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
}

RankRun join_rank_run(const TrainRequest& a) {
  RankRun run;
  run.dir = a.out;
  const auto& o = a.opt;
  if (o.world_size < 1) throw InputError("--world-size: must be at least 1");
  if (o.world_size == 1) {
    if (o.rank != 0) throw InputError("--rank " + std::to_string(o.rank) + ": must be 0 without --world-size");
    return run;
  }
  learn::GroupConfig config;
  config.world_size = o.world_size;
  config.rank = o.rank;
  std::tie(config.host, config.port) = learn::parse_master(o.master);
  config.timeout_s = o.dist_timeout;
  run.group = std::make_unique<learn::ProcessGroup>(config);
  run.lead = o.rank == 0;
  if (!run.lead) {
    run.dir = fs::temp_directory_path() / ("trussseg-rank" + std::to_string(o.rank) + "-" + std::to_string(::getpid()));
    fs::create_directories(run.dir);
  }
  // A resumed group starts from rank 0's state: its run description, weights, optimiser and schedule.
  if (o.resume) run.group->share_files(run.dir, {"run.json", "checkpoint.pt", "optimizer.pt", "train_state.json", "model.pt"});
  return run;
}

std::vector<bool> files_to_read(std::size_t files, const std::vector<std::size_t>& train_idx, const RankRun& run) {
  std::vector<bool> read(files, true);
  if (!run.group) return read;
  const int world = run.group->size(), rank = run.group->rank();
  for (std::size_t pos = 0; pos < train_idx.size(); ++pos) read[train_idx[pos]] = false;
  for (std::size_t pos : learn::shard_positions(train_idx.size(), world, rank)) read[train_idx[pos]] = true;
  return read;
}

std::string group_fingerprint(const TrainRequest& a, std::size_t files) {
  const auto& o = a.opt;
  return nlohmann::json{{"model", a.model},       {"features", a.features}, {"files", files},
                        {"val_split", a.val_split}, {"points", o.points},   {"batch", o.batch},
                        {"epochs", o.epochs},     {"lr", o.lr},             {"seed", o.seed},
                        {"resume", o.resume},     {"samples_per_scan", o.samples_per_scan},
                        {"block", a.block},       {"voxel", a.voxel},       {"precision", o.precision}}
      .dump();
}

}  // namespace trussseg::cli
