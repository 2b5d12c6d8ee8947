#pragma once
// train --world-size N --rank R --master HOST:PORT, in the plugin: this process's place in the
// group. Rank 0 writes the model directory (-o); every other rank keeps its checkpoints in a
// private temporary directory, filled on --resume with rank 0's state, so that the ranks of a
// resumed run need no shared file system.
#include <filesystem>
#include <memory>
#include <vector>

#include "learn_plugin.hpp"
#include "trussseg/learn/distributed.hpp"

namespace trussseg::cli {

struct RankRun {
  std::unique_ptr<learn::ProcessGroup> group;  ///< null: a run of its own
  std::filesystem::path dir;                   ///< where this rank's training writes
  bool lead = true;                            ///< rank 0 (or alone): prints and writes the model
  RankRun() = default;
  RankRun(RankRun&&) = default;
  ~RankRun();  ///< removes a private directory
};

/// Joins the group of a.opt (a.out for a run alone). Throws InputError for a group option out of
/// range or with --bench-steps, EnvironmentError when the group does not form.
RankRun join_rank_run(const TrainRequest& a);

/// Which of the files (training positions `train_idx`, validation `val_idx`, both sorted) this rank
/// reads: every validation scan, and the training scans of its shard.
std::vector<bool> files_to_read(std::size_t files, const std::vector<std::size_t>& train_idx, const RankRun& run);

/// The options that must be the same on every rank, as text (the run settings, data, epochs).
std::string group_fingerprint(const TrainRequest& a, std::size_t files);

}  // namespace trussseg::cli
