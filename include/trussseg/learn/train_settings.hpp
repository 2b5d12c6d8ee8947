#pragma once
// The plain (libtorch-free) part of TrainOptions: what a command line sets. Kept apart so that the
// CLI can hold and show these defaults without including or linking libtorch.
#include <cstdint>
#include <string>

namespace trussseg::learn {

struct TrainSettings {
  int points = 8192;          ///< points per scan fed to the network (sampled or repeated)
  int epochs = 50;            ///< upper bound; early stopping usually ends sooner
  int batch = 4;              ///< scans per optimiser step (paper: 4)
  /// Training samples drawn from each scan per epoch: a block each for block models, a point sample
  /// of the whole scan otherwise. A block holds a small part of a scan, so one block per scan and
  /// epoch leaves most of the labelled points unseen while validation still costs whole scans.
  int samples_per_scan = 1;
  double lr = 1e-3;           ///< Adam's initial rate (PyTorch's default)
  double weight_decay = 0;    ///< Adam's L2 term
  std::uint64_t seed = 0;     ///< weights, split, sampling and augmentation all derive from it
  bool rotate = true;         ///< random yaw augmentation
  float jitter = 0.005f;      ///< coordinate noise sigma (m); 0 disables
  /// Passes averaged (predict_scan's test-time votes) when the best weights score the validation
  /// scans for the thresholds and the reported metrics; recorded in model.json as the model's
  /// default at inference, so the thresholds are used on the scores they were chosen on. The
  /// per-epoch validation loss stays a single pass.
  int votes = 1;
  int early_stop = 10;        ///< epochs without validation-loss improvement (paper)
  /// Voxel networks (MinkUNet34C, PTv3): before every validation, the BatchNorm statistics are
  /// recomputed over this many whole training scans with the epoch's final weights
  /// (learn/batchnorm_stats.hpp); 0 keeps the running averages of the training steps.
  int batchnorm_scans = 8;
  std::string device = "cpu";
  /// "fp32" or "bf16" matrix products (learn/precision.hpp) in training and its validation passes;
  /// recorded in model.json as the model's default at inference.
  std::string precision = "fp32";
  bool resume = false;        ///< continue from out_dir/checkpoint.pt
  /// Weights to start from instead of a random initialisation (fine-tuning: a trained model's
  /// model.pt, same architecture). Optimiser, schedule and epochs start afresh. Empty: random.
  std::string init_weights;
  /// Data-parallel training (learn/distributed.hpp): this process is rank `rank` of `world_size`,
  /// which meet at `master` ("HOST:PORT", where rank 0 listens). 1: a run of its own.
  int world_size = 1;
  int rank = 0;
  std::string master = "127.0.0.1:29500";
  /// Seconds any rank waits for the others (the rendezvous, each all-reduce) before it stops the
  /// run; a rank that dies is noticed at once, one that hangs after this long.
  double dist_timeout = 300;
};

}  // namespace trussseg::learn
