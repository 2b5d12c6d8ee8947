#pragma once
// What a front end asks for, as one typed value: the method and its settings. The CLI, the ROS
// node, the bag tool and the Python module translate their own options (flags, parameters,
// arguments) into a MethodSpec and hand it to make_segmenter (method/make_segmenter.hpp); every
// rule about which settings go together lives there, once.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "trussseg/core/no_return.hpp"
#include "trussseg/plugin/learned_method.hpp"

namespace trussseg::method {

enum class Method : std::uint8_t { Analytical, Learned };

/// "analytical", "learned".
const char* to_string(Method method);
/// InputError "method: 'x' is not analytical or learned".
Method parse_method(std::string_view name);

struct AnalyticalSpec {
  std::string mode;         ///< a preset (analytical_mode_names()); empty: the config's own, else improved
  std::string config;       ///< a YAML file (configs/analytical/default.yaml documents the keys); empty: none
  std::string config_text;  ///< YAML text instead of a file (Python's dict), named `config` in messages
};

struct MethodSpec {
  Method method = Method::Analytical;
  AnalyticalSpec analytical;       ///< Method::Analytical only
  plugin::LearnedOptions learned;  ///< Method::Learned only (model_dir, threshold, device, precision, points, votes)
  NoReturn no_return = NoReturn::Auto;  ///< which points are no returns, for either method
  /// An Ouster scan in the sensor's staggered column order: its metadata's `pixel_shift_by_row` (one
  /// per row, or a pattern repeated; core/stagger.hpp). The segmenter destaggers each cloud and
  /// returns the decisions in the cloud's own order. Empty: the cloud is destaggered already.
  std::vector<int> pixel_shift_by_row;
  /// The learned-methods plugin to load; empty: $TRUSSSEG_LEARN_PLUGIN, else the one next to the
  /// executable (where the build puts it), else none (a build without libtorch).
  std::filesystem::path plugin_file;
};

/// How a front end spells a spec field (`no_return`, `model`, ...) in its messages: "--no-return"
/// (CLI), "~no_return" (ROS), "no_return" (Python, C++: the default).
struct FieldNames {
  std::string prefix;
  bool dashes = false;  ///< '_' written as '-'
  std::string operator()(std::string_view field) const;
};

/// The spec as the CLI would write it, for reports: "analytical/<mode>", "analytical/<config>[:<mode>]"
/// or "learned/<model dir>[:points=N][:votes=N][:precision=P]".
std::string method_variant(const MethodSpec& spec);

}  // namespace trussseg::method
