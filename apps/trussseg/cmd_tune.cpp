// trussseg tune: searches the analytical method's parameters on a labelled dataset to maximise mean
// IoU and writes the best config. Easy parameter adjustment is the analytical method's selling
// point, so the search is deliberately simple and transparent: coordinate descent with
// multiplicative steps that halve when a full pass finds no improvement. Trials change the config's
// fields in place (analytical_config_fields()), so every key of the YAML files is tunable without
// this command knowing the struct, and without a YAML round trip per trial.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <limits>
#include <sstream>
#include <variant>

#include <tbb/parallel_for.h>

#include "commands.hpp"
#include "data_dirs.hpp"
#include "trussseg/config/analytical_config_yaml.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/core/shortest_text.hpp"
#include "trussseg/eval/metrics.hpp"
#include "trussseg/io/atomic_file.hpp"
#include "trussseg/io/cloud_checks.hpp"
#include "trussseg/io/pcd.hpp"
#include "trussseg/seg/analytical.hpp"

namespace trussseg::cli {
namespace {

// Parameters that shape the decisions; seeds, iteration counts and stage switches are left alone.
const char* const kDefaultParameters =
    "voxel_leaf,ransac_threshold,normals_k,rg_smoothness_deg,rg_curvature_threshold,rg_min_cluster_size,"
    "ratio_threshold,magnitude_threshold,density_radius,density_min_neighbours,bar_max_width,support_min_width,"
    "planarity_max";

struct TuneOptions {
  std::vector<std::string> data;  ///< one or more directories, scored as one set
  std::string out, mode = "improved", config, label_field = "label", parameters = kDefaultParameters;
  std::size_t limit = 40;
  int trials = 80;
  double step = 0.25;
};

struct Sample {
  std::vector<Eigen::Vector3f> points;
  std::vector<std::int8_t> truth;
  std::uint32_t width = 0, height = 0;  // 0 x 0: unorganized
};

// The clouds of every --data directory; with --limit, that many of each, spread over the directory
// rather than its first scans. A directory given twice would weigh its clouds twice: refused.
std::vector<Sample> load_samples(const TuneOptions& o) {
  std::vector<std::filesystem::path> files;
  for (const auto& dir_files : list_data_dirs(o.data)) {
    const std::size_t n = dir_files.size();
    if (o.limit > 0 && n > o.limit)
      for (std::size_t i = 0; i < o.limit; ++i) files.push_back(dir_files[i * n / o.limit]);
    else
      files.insert(files.end(), dir_files.begin(), dir_files.end());
  }
  std::vector<Sample> samples;
  for (const auto& f : files) {
    const PointCloud cloud = read_pcd(f);
    require_valid_points(cloud, f.string());
    Sample s;
    s.points = cloud.positions();
    s.truth = structure_truth_of(cloud, o.label_field, f.string());
    if (cloud.organized()) {
      s.width = cloud.width;
      s.height = cloud.height;
    }
    samples.push_back(std::move(s));
  }
  return samples;
}

double mean_iou(const AnalyticalConfig& config, const std::vector<Sample>& samples) {
  const AnalyticalSegmenter segmenter(config);
  std::vector<Confusion> counts(samples.size());
  tbb::parallel_for(std::size_t(0), samples.size(), [&](std::size_t i) {
    const auto result = segmenter.segment(samples[i].points, samples[i].width, samples[i].height);
    counts[i] = confusion(samples[i].truth, result.pred);
  });
  return summarize(counts).mean.iou;
}

// A numeric field's value as the search sees it: a float as the decimal text the YAML file
// holds (its shortest form), so that steps from it are those from the written value.
double value_of(const AnalyticalConfigField& field, AnalyticalConfig c) {
  return std::visit(
      [&](auto ref) -> double {
        const auto v = ref(c);
        using T = std::remove_cvref_t<decltype(v)>;
        if constexpr (std::is_same_v<T, float>) return std::stod(shortest(v));
        else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::uint64_t>) return double(v);
        else return std::numeric_limits<double>::quiet_NaN();  // not numeric: refused before the search
      },
      field.ref);
}

// Sets one numeric field; false where the value does not fit the field's type (not a candidate).
bool set_value(const AnalyticalConfigField& field, AnalyticalConfig& c, double value) {
  return std::visit(
      [&](auto ref) -> bool {
        auto& v = ref(c);
        using T = std::remove_cvref_t<decltype(v)>;
        if constexpr (std::is_same_v<T, float>) {
          v = float(value);
          return std::isfinite(v);
        } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::uint64_t>) {
          const double r = std::round(value);
          // [min, 2^digits): exactly the values of T (2^digits itself is a double, T's max is not).
          if (!(r >= double(std::numeric_limits<T>::min()) && r < std::ldexp(1.0, std::numeric_limits<T>::digits))) return false;
          v = T(r);
          return true;
        } else {
          return false;
        }
      },
      field.ref);
}

bool is_numeric(const AnalyticalConfigField& field) {
  return std::visit(
      [](auto ref) {
        using T = std::remove_cvref_t<decltype(ref(std::declval<AnalyticalConfig&>()))>;
        return std::is_same_v<T, float> || std::is_same_v<T, int> || std::is_same_v<T, std::uint64_t>;
      },
      field.ref);
}

bool is_integer(const AnalyticalConfigField& field) {
  return !std::holds_alternative<AnalyticalConfigField::Ref<float>>(field.ref);
}

void run(const TuneOptions& o) {
  if (o.trials < 1) throw InputError("--trials: must be at least 1");
  if (!(o.step > 0 && o.step < 1)) throw InputError("--step: must be in (0, 1)");
  AnalyticalConfig best = o.config.empty() ? analytical_config_for_mode(o.mode) : load_analytical_config(o.config);

  std::vector<const AnalyticalConfigField*> keys;
  std::stringstream list(o.parameters);
  for (std::string key; std::getline(list, key, ',');) {
    if (key.empty()) continue;
    const AnalyticalConfigField* field = find_analytical_config_field(key);
    if (!field) throw InputError("--parameters: unknown parameter '" + key + "'");
    if (!is_numeric(*field)) throw InputError("--parameters: '" + key + "' is not numeric");
    keys.push_back(field);
  }
  if (keys.empty()) throw InputError("--parameters: no parameter to tune");

  const auto samples = load_samples(o);
  double best_iou = mean_iou(best, samples);
  const double start_iou = best_iou;
  std::cout << "tune: " << samples.size() << " clouds, start mean IoU " << best_iou << "\n";

  int trials = 1;
  double step = o.step;
  while (trials < o.trials && step > 0.01) {
    bool improved = false;
    for (const AnalyticalConfigField* field : keys) {
      const std::string key = field->key;
      for (double direction : {+1.0, -1.0}) {
        if (trials >= o.trials) break;
        const double current = value_of(*field, best);
        double candidate = current * (1 + direction * step);
        if (is_integer(*field)) {
          candidate = std::round(candidate);
          if (candidate == current) candidate = current + direction;
        }
        AnalyticalConfig trial_config = best;
        try {
          if (!set_value(*field, trial_config, candidate)) continue;
          validate(trial_config);
        } catch (const InputError&) {
          continue;  // outside the parameter's valid range: not a candidate
        }
        ++trials;
        const double iou = mean_iou(trial_config, samples);
        if (iou > best_iou + 1e-6) {
          std::cout << "tune: trial " << trials << ": " << key << " " << current << " -> " << candidate
                    << "  mean IoU " << iou << "\n";
          best = trial_config;
          best_iou = iou;
          improved = true;
          break;
        }
      }
    }
    if (!improved) step *= 0.5;
  }

  std::ostringstream header;
  std::string data;
  for (const auto& d : o.data) data += (data.empty() ? "" : " ") + d;
  header << "# Tuned by `trussseg tune` on " << data << " (" << samples.size() << " clouds, " << trials
         << " trials): mean IoU " << start_iou << " -> " << best_iou << "\n";
  write_file_atomically(o.out, [&](std::ostream& out) { out << header.str() << to_yaml(best); });
  std::cout << "tune: best mean IoU " << best_iou << " (from " << start_iou << "), config written to " << o.out << "\n";
}

}  // namespace

void add_tune_command(CLI::App& app) {
  auto o = std::make_shared<TuneOptions>();
  auto* cmd = app.add_subcommand("tune", "Search the analytical parameters on a labelled dataset for the best mean IoU");
  cmd->add_option("--data", o->data,
                 "directories of labelled PCD files (several: one set, e.g. the worlds of a split; the mean IoU is "
                 "over all their clouds)")
      ->required();
  cmd->add_option("-o,--out", o->out, "where to write the best config (YAML)")->required();
  cmd->add_option("--mode", o->mode, "starting preset")->capture_default_str();
  cmd->add_option("--config", o->config, "starting config file (instead of --mode)");
  cmd->add_option("--parameters", o->parameters, "comma-separated config keys to search")->capture_default_str();
  cmd->add_option("--limit", o->limit, "clouds used of each directory (spread over it; 0 = all)")->capture_default_str();
  cmd->add_option("--trials", o->trials, "configurations evaluated")->capture_default_str();
  cmd->add_option("--step", o->step, "initial relative step")->capture_default_str();
  cmd->add_option("--label-field", o->label_field, "ground-truth field")->capture_default_str();
  cmd->callback([o] { run(*o); });
}

}  // namespace trussseg::cli
