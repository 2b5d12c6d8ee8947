#pragma once
// The CLI's method options (segment, evaluate, tune), translated into a method::MethodSpec: the
// rules about which go together are the method library's (trussseg/method/make_segmenter.hpp).
#include <string>
#include <vector>

#include "learned_method.hpp"
#include "trussseg/method/make_segmenter.hpp"

namespace CLI {
class App;
}

namespace trussseg::cli {

struct MethodOptions {
  std::string method = "analytical";  ///< analytical | learned
  std::string mode;                   ///< analytical mode (empty: the config's, else the default mode)
  std::string config;                 ///< analytical YAML config
  std::string no_return = "auto";     ///< auto | nan | zero (core/no_return.hpp)
  std::vector<int> pixel_shift_by_row;  ///< a staggered Ouster scan's row shifts (core/stagger.hpp)
  std::string sensor_metadata;        ///< an Ouster metadata JSON to read them from instead
  LearnedOptions learned;
};

/// How the CLI spells the spec's fields in messages: --no-return, --model, ...
inline const method::FieldNames kOptionNames{"--", true};

/// Adds --method, --mode, --config, --no-return, --model, --threshold, --device, ... to a subcommand.
void add_method_options(CLI::App& cmd, MethodOptions& options);
/// The options as the method library's spec (InputError naming the option).
method::MethodSpec method_spec(const MethodOptions& options);
/// method::make_segmenter of the options: builds the segmenter once (loading configs/models);
/// throws InputError naming the bad option. One threshold only: a list in --threshold is refused
/// (evaluate_thresholds takes it apart first).
CloudSegmenter make_segmenter(const MethodOptions& options);
/// evaluate's `--threshold pr,roc,0.5`: the items in order, moving all but the first into
/// options.learned.more_thresholds (CloudDecision::more_pred). Throws InputError for an empty or
/// repeated item, or for several with --method analytical, which has no threshold.
std::vector<std::string> evaluate_thresholds(MethodOptions& options);
/// "analytical/<mode>" or "learned/<model dir>", for reports.
std::string method_variant(const MethodOptions& options);

}  // namespace trussseg::cli
