#pragma once
// Training of a segmentation network (paper §6.1.2): BCE loss, Adam, ReduceLROnPlateau, early
// stopping on the validation loss, then decision thresholds from the validation scores. Point
// Transformer V3 trains as its authors' Pointcept does instead: cross-entropy + Lovász-softmax,
// AdamW (the blocks' parameters at a tenth of the rate), a one-cycle schedule per step.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "trussseg/eval/metrics.hpp"
#include "trussseg/learn/features.hpp"
#include "trussseg/learn/model.hpp"
#include "trussseg/learn/schedule.hpp"
#include "trussseg/learn/train_settings.hpp"

namespace trussseg::learn { class ProcessGroup; }

namespace trussseg::learn {

/// The settings of train_settings.hpp plus what no command line sets: the network and the schedule.
struct TrainOptions : TrainSettings {
  ModelSpec model;
  ReduceLrOnPlateau::Config plateau;
  /// Data-parallel training (distributed.hpp): this rank's group, not owned; `train` is then this
  /// rank's shard of the training scans (shard.hpp) and `val` all the validation scans. Null: alone.
  ProcessGroup* group = nullptr;
};

struct EpochLog {
  int epoch = 0;  ///< 1-based
  double train_loss = 0, val_loss = 0, val_iou = 0, lr = 0, seconds = 0;
};

struct TrainCallbacks {
  std::function<void(int epoch, int step, int steps, double loss)> on_step;
  std::function<void(const EpochLog&)> on_epoch;
};

struct TrainSummary {
  std::vector<EpochLog> epochs;
  int best_epoch = 0;
  double best_val_loss = 0;
  ThresholdChoice pr, roc;          ///< from the pooled validation points
  Metrics val_at_half, val_at_pr, val_at_roc;  ///< mean over validation scans
  double seconds = 0;               ///< this run's wall time (not counting earlier runs of a resume)
  std::int64_t parameters = 0;      ///< trainable parameters of the network
};

/// Seeded random split of n items: (train indices, validation indices). At least one of each when
/// n >= 2 and 0 < fraction < 1. Throws InputError naming --val-split for fractions outside (0, 1).
std::pair<std::vector<std::size_t>, std::vector<std::size_t>> split_dataset(std::size_t n, double fraction,
                                                                            std::uint64_t seed);

/// Wall seconds of each of `steps` optimiser steps of train_model's loop (the same samples, loss and
/// Adam update, from options.init_weights when set), after one untimed warm-up step; writes
/// nothing. Table 4's training latency.
std::vector<double> time_train_steps(const std::vector<ScanData>& train, const TrainOptions& options, int steps);

/// The unfinished training in out_dir that train_model with options.resume continues: throws
/// InputError naming the directory when there is none, when its state is malformed, or when
/// `options` differ from the interrupted run's in anything that shapes the network or its steps
/// (architecture, points, batch, samples per scan, learning rate, weight decay, seed, augmentation);
/// epochs, patience, the device and the final votes may change. Cheap: call it before loading the data.
void check_resumable(const TrainOptions& options, const std::filesystem::path& out_dir);

/// Trains into out_dir: checkpoint.pt + train_state.json after every epoch (atomically; removed when
/// training completes), best weights in model.pt, epochs.csv. In a group every rank writes these
/// into its own out_dir, and only rank 0 chooses the thresholds (the others return no summary). Writes no model.json: the caller adds
/// the description it knows (data, command) with write_model_dir().
TrainSummary train_model(const std::vector<ScanData>& train, const std::vector<ScanData>& val,
                         const TrainOptions& options, const std::filesystem::path& out_dir,
                         const TrainCallbacks& callbacks = {});

/// The unfinished training in out_dir described as train_model would describe it if it stopped now:
/// its epochs so far and its best weights so far, as copied to `weights` (out_dir's model.pt may be
/// replaced meanwhile), with their thresholds and validation metrics on `val` (the run's own
/// validation split). Reads the run and writes nothing, so it may run beside the training. Throws
/// InputError as check_resumable does.
TrainSummary summarize_unfinished(const std::vector<ScanData>& val, const TrainOptions& options,
                                  const std::filesystem::path& out_dir, const std::filesystem::path& weights);

}  // namespace trussseg::learn
