#include "methods.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>

#include "learn_plugin.hpp"
#include "trussseg/config/analytical_config_yaml.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/core/no_return.hpp"
#include "trussseg/io/read_file.hpp"
#include "trussseg/seg/analytical.hpp"

namespace trussseg::cli {

void add_method_options(CLI::App& cmd, MethodOptions& o) {
  cmd.add_option("--method", o.method, "segmentation method")
      ->check(CLI::IsMember({"analytical", "learned"}))
      ->capture_default_str();
  cmd.add_option("--mode", o.mode, "analytical mode (default: the config's, else 'improved')");
  cmd.add_option("--config", o.config, "analytical YAML config (see configs/analytical/)");
  cmd.add_option("--no-return", o.no_return,
                 "which points are no returns: auto (NaN, and points at exactly the origin), nan (NaN only) or zero "
                 "(auto's, and points whose range field is 0)")
      ->check(CLI::IsMember({"auto", "nan", "zero"}))
      ->capture_default_str();
  cmd.add_option("--model", o.learned.model_dir, "learned model directory (see models/)");
  cmd.add_option("--threshold", o.learned.threshold, "learned decision threshold: pr, roc or a value in [0,1]; evaluate takes several, "
                 "comma-separated (pr,roc), scored from one inference pass")
      ->capture_default_str();
  cmd.add_option("--device", o.learned.device, "learned inference device: cpu or cuda[:N]")->capture_default_str();
  cmd.add_option("--precision", o.learned.precision,
                 "learned: fp32 or bf16 matrix products (bf16: fp32 accumulation, weights and statistics; default: the "
                 "model's own, inference.precision in model.json)");
  cmd.add_option("--points", o.learned.points,
                 "learned: samples encoded per scan (default: the model's training count); more resolve thin bars "
                 "better and cost latency");
  cmd.add_option("--votes", o.learned.votes,
                 "learned: passes averaged per scan, each turned, resampled and (block models) with a shifted "
                 "tiling; latency grows with it (0 = the model's own, which its thresholds were chosen with)")
      ->capture_default_str();
}

namespace {

// The cloud's positions, its no returns set to NaN (its range field read under NoReturn::Zero);
// `marked` counts the points the rule set.
std::vector<Eigen::Vector3f> positions_of(const PointCloud& cloud, NoReturn rule, std::size_t* marked = nullptr) {
  std::vector<Eigen::Vector3f> points = cloud.positions();
  const Field* range = rule == NoReturn::Zero ? cloud.find("range") : nullptr;
  const std::vector<float> ranges = range && range->spec.count == 1 ? cloud.scalar("range") : std::vector<float>{};
  const std::size_t n = mark_no_returns(points, rule, ranges);
  if (marked) *marked = n;
  return points;
}

// The learned method sees the cloud with its no returns as NaN, copied only when it has some.
CloudSegmenter with_no_returns(CloudSegmenter learned, NoReturn rule) {
  return [learned = std::move(learned), rule](const PointCloud& cloud) {
    std::size_t marked = 0;
    const std::vector<Eigen::Vector3f> points = positions_of(cloud, rule, &marked);
    if (marked == 0) return learned(cloud);
    PointCloud copy = cloud;
    copy.set_positions(points);
    return learned(copy);
  };
}

AnalyticalConfig analytical_config(const MethodOptions& o) {
  if (o.config.empty()) return analytical_config_for_mode(o.mode.empty() ? "improved" : o.mode);
  // --mode with --config: the mode's preset is the base and the file's keys override it, exactly as
  // if the file's own `mode:` key named that preset.
  if (!o.mode.empty()) analytical_config_for_mode(o.mode);  // rejects an unknown mode before the file is read
  return load_analytical_config(o.config, o.mode);
}

}  // namespace

CloudSegmenter make_segmenter(const MethodOptions& o) {
  if (o.learned.threshold.find(',') != std::string::npos)
    throw InputError("--threshold: one threshold only (a comma-separated list is for evaluate)");
  NoReturn rule;
  try {
    rule = parse_no_return(o.no_return);
  } catch (const InputError&) {
    throw InputError("--no-return: '" + o.no_return + "' is not auto, nan or zero");
  }
  if (o.method == "learned") {
    if (o.learned.model_dir.empty()) throw InputError("--model: required with --method learned");
    if (!o.mode.empty() || !o.config.empty()) throw InputError("--mode/--config: only for --method analytical");
    return with_no_returns(learn_plugin("--method learned").make_learned_segmenter(o.learned), rule);
  }
  if (!o.learned.model_dir.empty()) throw InputError("--model: only for --method learned");
  if (o.learned.points != 0) throw InputError("--points: only for --method learned");
  if (!o.learned.precision.empty()) throw InputError("--precision: only for --method learned");
  AnalyticalConfig config = analytical_config(o);
  config.no_return = rule;
  auto segmenter = std::make_shared<AnalyticalSegmenter>(config);
  return [segmenter, rule](const PointCloud& cloud) {
    const auto points = positions_of(cloud, rule);
    AnalyticalResult result = segmenter->segment(points, cloud.width, cloud.height);
    CloudDecision d;
    d.pred = std::move(result.pred);
    return d;
  };
}

std::vector<std::string> evaluate_thresholds(MethodOptions& o) {
  std::vector<std::string> names;
  const std::string& list = o.learned.threshold;
  for (std::size_t start = 0;;) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    names.push_back(list.substr(start, comma - start));
    if (comma == list.size()) break;
    start = comma + 1;
  }
  if (names.size() == 1) return names;  // one threshold: as it always was (the plugin checks it)
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i].empty()) throw InputError("--threshold: empty item in '" + list + "'");
    for (std::size_t j = 0; j < i; ++j)
      if (names[j] == names[i]) throw InputError("--threshold: '" + names[i] + "' given twice");
  }
  if (o.method != "learned")
    throw InputError("--threshold: several thresholds need --method learned (--method analytical has none)");
  o.learned.threshold = names.front();
  o.learned.more_thresholds.assign(names.begin() + 1, names.end());
  return names;
}

std::string method_variant(const MethodOptions& o) {
  if (o.method == "learned")
    return "learned/" + o.learned.model_dir + (o.learned.points > 0 ? ":points=" + std::to_string(o.learned.points) : "") +
           (o.learned.votes > 0 ? ":votes=" + std::to_string(o.learned.votes) : "") +
           (o.learned.precision.empty() ? "" : ":precision=" + o.learned.precision);
  if (!o.config.empty()) return "analytical/" + o.config + (o.mode.empty() ? "" : ":" + o.mode);
  return "analytical/" + (o.mode.empty() ? std::string("improved") : o.mode);
}

}  // namespace trussseg::cli
