// The analytical config as YAML (configs/analytical/*.yaml): parsing, strict key checking and the
// documented dump. At the edge, in trussseg_config, so that the segmenter's core needs no YAML.
#include "trussseg/config/analytical_config_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <sstream>
#include <variant>

#include "trussseg/core/error.hpp"
#include "trussseg/core/shortest_text.hpp"
#include "trussseg/io/read_file.hpp"
#include "yaml_keys.hpp"

namespace trussseg {
namespace {

// Shortest exact text, with ".0" on whole numbers so that the YAML reads as a float.
std::string format_float(float v) {
  std::string s = shortest(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

}  // namespace

AnalyticalConfig parse_analytical_config(const std::string& yaml_text, const std::string& source_name,
                                         std::string_view mode_override) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InputError(source_name + ": not valid YAML (" + e.msg + ", line " + std::to_string(e.mark.line + 1) + ")");
  }
  if (root.IsNull()) return analytical_config_for_mode(mode_override.empty() ? "improved" : mode_override);
  if (!root.IsMap()) throw InputError(source_name + ": expected a map of analytical parameters");
  detail::check_yaml_keys(root, source_name, "", [](const std::string& key) {
    return key == "mode" || find_analytical_config_field(key) != nullptr;
  });
  auto for_mode = [&](const std::string& name) {
    try {
      return analytical_config_for_mode(name);
    } catch (const InputError& e) {
      throw InputError(source_name + ": " + e.what());
    }
  };
  std::string mode = "improved";
  if (auto m = root["mode"]) {
    if (!m.IsScalar()) throw InputError(source_name + ": key 'mode' must be a string");
    mode = m.as<std::string>();
    if (!mode_override.empty()) for_mode(mode);  // a typo in the file is an error even where --mode replaces it
  }
  if (!mode_override.empty()) mode = mode_override;
  AnalyticalConfig c = for_mode(mode);
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (key == "mode") continue;
    const AnalyticalConfigField* field = find_analytical_config_field(key);
    if (!field) continue;  // cannot happen: check_yaml_keys refused it
    const YAML::Node& v = kv.second;
    if (!v.IsScalar()) throw InputError(source_name + ": key '" + key + "' must be a scalar");
    try {
      std::visit(
          [&](auto ref) {
            auto& member = ref(c);
            using T = std::remove_cvref_t<decltype(member)>;
            if constexpr (std::is_same_v<T, float>) {
              const double d = v.as<double>();
              if (!std::isfinite(d)) throw InputError(source_name + ": key '" + key + "' must be finite");
              member = float(d);
            } else if constexpr (std::is_same_v<T, ClusterCheck>) {
              // The name is parsed here, once; the segmenter reads the enum.
              const std::string name = v.as<std::string>();
              try {
                member = parse_cluster_check(name);
              } catch (const InputError&) {
                throw InputError(source_name + ": key '" + key + "': must be ratio, magnitude or hybrid, got '" + name +
                                 "'");
              }
            } else {
              member = v.as<T>();
            }
          },
          field->ref);
    } catch (const YAML::Exception&) {
      throw InputError(source_name + ": key '" + key + "' has a bad value '" + v.Scalar() + "'");
    }
  }
  try {
    validate(c);
  } catch (const InputError& e) {
    throw InputError(source_name + ": " + e.what());
  }
  return c;
}

AnalyticalConfig load_analytical_config(const std::filesystem::path& yaml_file, std::string_view mode) {
  return parse_analytical_config(read_text_file(yaml_file, "YAML file"), yaml_file.string(), mode);
}

std::string to_yaml(const AnalyticalConfig& c) {
  std::ostringstream out;
  out << "# Analytical segmenter parameters (trussseg). Every key is optional: `mode` selects the\n"
         "# base preset, the other keys override it.\n";
  out << "mode: " << to_string(c.mode) << "\n";
  AnalyticalConfig copy = c;  // the table's references are to a mutable config
  for (const auto& f : analytical_config_fields()) {
    out << f.key << ": ";
    std::visit(
        [&](auto ref) {
          const auto& member = ref(copy);
          using T = std::remove_cvref_t<decltype(member)>;
          if constexpr (std::is_same_v<T, bool>) out << (member ? "true" : "false");
          else if constexpr (std::is_same_v<T, float>) out << format_float(member);
          else if constexpr (std::is_same_v<T, ClusterCheck>) out << to_string(member);
          else out << member;
        },
        f.ref);
    out << "  # " << f.doc << "\n";
  }
  return out.str();
}

}  // namespace trussseg
