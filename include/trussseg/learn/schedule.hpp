#pragma once
// Learning-rate schedule and stopping rule of the paper's training (§6.1.2).
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>

namespace trussseg::learn {

/// PyTorch's ReduceLROnPlateau in mode "min", threshold_mode "rel", cooldown 0: a value is an
/// improvement if it is below best * (1 - threshold); after more than `patience` epochs without
/// improvement the rate is multiplied by `factor` (not below min_lr; changes smaller than eps are
/// skipped, as in PyTorch) and the count restarts.
class ReduceLrOnPlateau {
 public:
  struct Config {
    double factor = 0.1;      ///< paper §6.1.2
    int patience = 3;         ///< paper §6.1.2
    double threshold = 1e-4;  ///< relative; PyTorch's default and the paper's
    double min_lr = 0;
    double eps = 1e-8;        ///< PyTorch's default
  };
  ReduceLrOnPlateau(double lr, Config config) : lr_(lr), config_(config) {}
  /// Feeds one epoch's validation loss; returns the learning rate for the next epoch.
  double step(double value);
  double lr() const { return lr_; }
  nlohmann::json state() const;
  void load_state(const nlohmann::json& j);

 private:
  double lr_;
  Config config_;
  double best_ = std::numeric_limits<double>::infinity();
  int bad_epochs_ = 0;
};

/// Stops after `patience` consecutive epochs without a strictly lower validation loss.
class EarlyStopping {
 public:
  explicit EarlyStopping(int patience) : patience_(patience) {}
  /// Returns true if the value is a new best.
  bool step(double value);
  bool should_stop() const { return since_best_ >= patience_; }
  double best() const { return best_; }
  int best_epoch() const { return best_epoch_; }
  nlohmann::json state() const;
  void load_state(const nlohmann::json& j);

 private:
  int patience_;
  double best_ = std::numeric_limits<double>::infinity();
  int since_best_ = 0;
  int epoch_ = 0;
  int best_epoch_ = 0;
};

}  // namespace trussseg::learn

namespace trussseg::learn {

/// PyTorch's OneCycleLR (two phases, anneal_strategy "cos", cycle_momentum on), as Pointcept
/// trains Point Transformer V3: the rate rises from max_lr / div to max_lr over the first
/// pct_start of the steps and falls to max_lr / (div * final_div) at the last; Adam's beta1 moves
/// the other way, max_momentum -> base_momentum -> max_momentum. Stateless: step s's values.
class OneCycleSchedule {
 public:
  struct Config {
    double pct_start = 0.04;   ///< Pointcept's PTv3 config
    double div = 10;           ///< initial rate = max / div
    double final_div = 100;    ///< final rate = initial / final_div
    double base_momentum = 0.85, max_momentum = 0.95;  ///< PyTorch's defaults
  };
  /// total_steps >= 1 optimiser steps over the whole training.
  OneCycleSchedule(std::int64_t total_steps, Config config);
  /// The rate of a group whose peak is max_lr at step s (0-based; clamped to the last step).
  double lr(double max_lr, std::int64_t s) const { return anneal(s, max_lr / config_.div, max_lr, max_lr / config_.div / config_.final_div); }
  double momentum(std::int64_t s) const { return anneal(s, config_.max_momentum, config_.base_momentum, config_.max_momentum); }

 private:
  double anneal(std::int64_t s, double start, double peak, double end) const;
  std::int64_t total_;
  Config config_;
};

}  // namespace trussseg::learn
