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

using C = AnalyticalConfig;
using Member = std::variant<bool C::*, int C::*, float C::*, std::uint64_t C::*, std::string C::*>;

struct Field {
  const char* key;
  Member member;
  const char* doc;
};

// One row per YAML key; to_yaml, the parser and the docs all come from here.
const std::vector<Field>& fields() {
  static const std::vector<Field> f = {
      {"coarse", &C::coarse, "run the coarse step (voxel grid + RANSAC support plane)"},
      {"fine", &C::fine, "run the fine step (region growing + region test)"},
      {"density", &C::density, "run the density filter on the structure points"},
      {"row_step", &C::row_step, "organized input: segment every row_step-th row, the rest from their nearest segmented pixel (1 = all)"},
      {"voxel_leaf", &C::voxel_leaf, "voxel side of the RANSAC input (m); paper modes 0.15"},
      {"ransac_threshold", &C::ransac_threshold, "plane inlier distance = ground slab half-thickness (m); paper modes 0.8"},
      {"ransac_iterations", &C::ransac_iterations, "RANSAC hypotheses (fixed count)"},
      {"ransac_seed", &C::ransac_seed, "RANSAC sampler seed"},
      {"ransac_score_sample", &C::ransac_score_sample, "score hypotheses on at most this many voxels (0 = all)"},
      {"ransac_refine", &C::ransac_refine, "least-squares refit on the inliers"},
      {"plane_to_densest_layer", &C::plane_to_densest_layer, "improved: move the plane onto the densest layer of the slab"},
      {"normals_k", &C::normals_k, "neighbours (point included) for normals, and for region growing unless rg_k"},
      {"normals_window", &C::normals_window, "organized input: half-size of the neighbour window (pixels)"},
      {"normals_max_distance", &C::normals_max_distance, "organized input: farthest window neighbour (m)"},
      {"normals_window_candidates", &C::normals_window_candidates,
       "organized input: search only this many angularly nearest window pixels (0 = whole window)"},
      {"normals_whole_cloud", &C::normals_whole_cloud,
       "normals from neighbourhoods over every point, not only the fine step's domain (authors' code)"},
      {"rg_k", &C::rg_k, "region growing neighbours (point included) within the domain; 0 = the normals' lists"},
      {"rg_seed_normal", &C::rg_seed_normal,
       "region growing compares with the region's seed normal (PCL smooth mode off, authors' code)"},
      {"rg_smoothness_deg", &C::rg_smoothness_deg, "max angle between neighbouring normals in a region (deg)"},
      {"rg_curvature_threshold", &C::rg_curvature_threshold, "curvature above which a point does not propagate"},
      {"rg_min_cluster_size", &C::rg_min_cluster_size, "smaller regions are dropped (points)"},
      {"rg_max_cluster_size", &C::rg_max_cluster_size, "larger regions are dropped (points)"},
      {"cluster_check", &C::cluster_check, "region test: ratio | magnitude | hybrid"},
      {"ratio_threshold", &C::ratio_threshold, "accept a region if lambda1/lambda2 <= this; paper modes 0.3 (wocoarse 0.075)"},
      {"magnitude_threshold", &C::magnitude_threshold, "accept a region if its main-axis extent < this (m); paper modes 1.4 (wocoarse 2)"},
      {"density_radius", &C::density_radius, "density filter radius (m); paper modes 0.25"},
      {"density_min_neighbours", &C::density_min_neighbours, "other structure points (any, density_count_all) needed in the radius; paper modes 10"},
      {"density_reference_range", &C::density_reference_range,
       "range-aware density: required count falls as (ref/range)^2 beyond this range (m); 0 = fixed"},
      {"density_min_floor", &C::density_min_floor, "lowest required count far away (range-aware only)"},
      {"density_count_all", &C::density_count_all,
       "density filter counts every point in the radius, not only structure points (authors' code)"},
      {"shape_classifier", &C::shape_classifier, "improved: classify regions by shape instead of the coarse slab"},
      {"bar_max_width", &C::bar_max_width, "improved: widest bar face (m)"},
      {"support_min_width", &C::support_min_width, "improved: narrowest support surface (m)"},
      {"support_min_fill", &C::support_min_fill, "improved: min filled fraction of a support surface's rectangle (0 = off)"},
      {"planarity_max", &C::planarity_max, "improved: max out-of-plane spread of a bar face (m)"},
      {"vote_rounds", &C::vote_rounds, "improved: label propagation rounds for points outside any region"},
      {"linear_max", &C::linear_max, "improved: neighbourhoods with lambda1/lambda2 below this give no normal"},
      {"component_filter", &C::component_filter, "improved: drop connected groups dominated by non-bar regions (trees)"},
      {"coplanar_tolerance", &C::coplanar_tolerance,
       "improved: regions parallel to and within this distance of the support plane are support (m)"},
      {"ground_snap", &C::ground_snap, "improved: points in no region within this distance of the support plane are background (m; 0 = off)"},
      {"mixed_pixel_filter", &C::mixed_pixel_filter,
       "organized input: drop mixed pixels (between a bar's edge and the background) before every stage"},
      {"mixed_min_step", &C::mixed_min_step, "mixed pixels: both range steps around one exceed this (m) ..."},
      {"mixed_range_step", &C::mixed_range_step, "mixed pixels: ... plus this times its range (m per m)"},
      {"mixed_flat_ratio", &C::mixed_flat_ratio, "mixed pixels: a side is flat where the next step is below this fraction"},
      {"mixed_max_gap", &C::mixed_max_gap, "mixed pixels: the two neighbours lie at most this far apart in range (m)"},
  };
  return f;
}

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
    if (key == "mode") return true;
    for (const auto& f : fields())
      if (key == f.key) return true;
    return false;
  });
  std::string mode = "improved";
  if (auto m = root["mode"]) {
    if (!m.IsScalar()) throw InputError(source_name + ": key 'mode' must be a string");
    mode = m.as<std::string>();
  }
  if (!mode_override.empty()) mode = mode_override;
  AnalyticalConfig c;
  try {
    c = analytical_config_for_mode(mode);
  } catch (const InputError& e) {
    throw InputError(source_name + ": " + e.what());
  }
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (key == "mode") continue;
    const Field* field = nullptr;
    for (const auto& f : fields())
      if (key == f.key) field = &f;
    if (!field) continue;  // cannot happen: check_yaml_keys refused it
    const YAML::Node& v = kv.second;
    if (!v.IsScalar()) throw InputError(source_name + ": key '" + key + "' must be a scalar");
    try {
      std::visit(
          [&](auto member) {
            using T = std::remove_cvref_t<decltype(c.*member)>;
            if constexpr (std::is_same_v<T, float>) {
              const double d = v.as<double>();
              if (!std::isfinite(d)) throw InputError(source_name + ": key '" + key + "' must be finite");
              c.*member = float(d);
            } else {
              c.*member = v.as<T>();
            }
          },
          field->member);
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
  out << "mode: " << c.mode << "\n";
  for (const auto& f : fields()) {
    out << f.key << ": ";
    std::visit(
        [&](auto member) {
          using T = std::remove_cvref_t<decltype(c.*member)>;
          if constexpr (std::is_same_v<T, bool>) out << (c.*member ? "true" : "false");
          else if constexpr (std::is_same_v<T, float>) out << format_float(c.*member);
          else out << c.*member;
        },
        f.member);
    out << "  # " << f.doc << "\n";
  }
  return out.str();
}

}  // namespace trussseg
