#include "methods.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>

#include "trussseg/core/error.hpp"
#include "trussseg/io/sensor_metadata.hpp"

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
  CLI::Option* shifts = cmd.add_option("--pixel-shift-by-row", o.pixel_shift_by_row,
                 "the clouds are staggered Ouster scans with these row shifts (the sensor metadata's "
                 "pixel_shift_by_row, one per row or a repeated pattern, e.g. 12,4,-4,-12): each is destaggered "
                 "to segment, its decisions written in its own order")
                 ->delimiter(',');
  cmd.add_option("--sensor-metadata", o.sensor_metadata,
                 "the clouds are staggered Ouster scans: read --pixel-shift-by-row from this sensor metadata JSON")
      ->excludes(shifts);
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

method::MethodSpec method_spec(const MethodOptions& o) {
  method::MethodSpec s;
  try {
    s.method = method::parse_method(o.method);
    s.no_return = parse_no_return(o.no_return);
  } catch (const InputError& e) {
    throw InputError(method::spelled(e.what(), kOptionNames));
  }
  s.analytical.mode = o.mode;
  s.analytical.config = o.config;
  s.pixel_shift_by_row = o.sensor_metadata.empty() ? o.pixel_shift_by_row : read_pixel_shift_by_row(o.sensor_metadata);
  s.learned = o.learned;
  return s;
}

CloudSegmenter make_segmenter(const MethodOptions& o) { return method::make_segmenter(method_spec(o), kOptionNames); }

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

std::string method_variant(const MethodOptions& o) { return method::method_variant(method_spec(o)); }

}  // namespace trussseg::cli
