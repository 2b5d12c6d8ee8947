#pragma once
// What a front end (the CLI's segment/evaluate, the Python module) shares with the learned methods,
// which live in a plugin loaded on demand (learn_plugin.hpp), so that the front ends build with or
// without libtorch.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "trussseg/core/point_cloud.hpp"

namespace trussseg::plugin {

/// What a method returns for one cloud: pred (1 structure, 0 background) for every point, and
/// optionally a score in [0, 1] per point (empty when the method has none). more_pred holds the
/// decisions at LearnedOptions::more_thresholds, in their order, from the same scores (empty otherwise).
struct CloudDecision {
  std::vector<std::uint8_t> pred;
  std::vector<float> score;
  std::vector<std::vector<std::uint8_t>> more_pred;
};
using CloudSegmenter = std::function<CloudDecision(const PointCloud&)>;

struct LearnedOptions {
  std::string model_dir;
  std::string threshold = "pr";  ///< "pr", "roc" or a number in [0, 1]
  /// Further thresholds of the same kinds, each decided from the one inference pass into
  /// CloudDecision::more_pred (evaluate's `--threshold pr,roc`); every other front end leaves it empty.
  std::vector<std::string> more_thresholds;
  std::string device = "cpu";
  int points = 0;  ///< samples encoded per scan; 0 = the model's own (see learn::load_model_dir)
  int votes = 0;   ///< passes averaged per scan (learn::predict_scan); 0 = the model's own (inference.votes)
  std::string precision;  ///< "fp32" or "bf16" products (learn/precision.hpp); empty = the model's own
};

}  // namespace trussseg::plugin
