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
  double lr = 1e-3;           ///< Adam's initial rate (PyTorch's default)
  double weight_decay = 0;    ///< Adam's L2 term
  std::uint64_t seed = 0;     ///< weights, split, sampling and augmentation all derive from it
  bool rotate = true;         ///< random yaw augmentation
  float jitter = 0.005f;      ///< coordinate noise sigma (m); 0 disables
  int early_stop = 10;        ///< epochs without validation-loss improvement (paper)
  std::string device = "cpu";
  bool resume = false;        ///< continue from out_dir/checkpoint.pt
  /// Weights to start from instead of a random initialisation (fine-tuning: a trained model's
  /// model.pt, same architecture). Optimiser, schedule and epochs start afresh. Empty: random.
  std::string init_weights;
};

}  // namespace trussseg::learn
