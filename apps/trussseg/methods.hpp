#pragma once
// Choosing a segmentation method from command-line options, shared by segment, evaluate and tune.
#include <string>
#include <vector>

#include "learned_method.hpp"

namespace CLI {
class App;
}

namespace trussseg::cli {

struct MethodOptions {
  std::string method = "analytical";  ///< analytical | learned
  std::string mode;                   ///< analytical mode (empty: the config's, else the default mode)
  std::string config;                 ///< analytical YAML config
  std::string no_return = "auto";     ///< auto | nan | zero (core/no_return.hpp)
  LearnedOptions learned;
};

/// Adds --method, --mode, --config, --no-return, --model, --threshold, --device, ... to a subcommand.
void add_method_options(CLI::App& cmd, MethodOptions& options);
/// Builds the segmenter once (loading configs/models); throws InputError naming the bad option.
/// One threshold only: a list in --threshold is refused (evaluate_thresholds takes it apart first).
CloudSegmenter make_segmenter(const MethodOptions& options);
/// evaluate's `--threshold pr,roc,0.5`: the items in order, moving all but the first into
/// options.learned.more_thresholds (CloudDecision::more_pred). Throws InputError for an empty or
/// repeated item, or for several with --method analytical, which has no threshold.
std::vector<std::string> evaluate_thresholds(MethodOptions& options);
/// "analytical/<mode>" or "learned/<model dir>", for reports.
std::string method_variant(const MethodOptions& options);

}  // namespace trussseg::cli
