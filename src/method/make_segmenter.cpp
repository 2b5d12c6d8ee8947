#include "trussseg/method/make_segmenter.hpp"

#include <memory>
#include <vector>

#include "trussseg/config/analytical_config_yaml.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/core/stagger.hpp"
#include "trussseg/method/plugin_file.hpp"
#include "trussseg/plugin/learn_plugin.hpp"
#include "trussseg/seg/analytical.hpp"

namespace trussseg::method {
namespace {

const char* const kFields[] = {"method", "mode",      "config", "no_return", "model", "threshold",
                               "device", "precision", "points", "votes", "pixel_shift_by_row"};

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

CloudSegmenter analytical_segmenter(AnalyticalConfig config, NoReturn rule) {
  auto segmenter = std::make_shared<const AnalyticalSegmenter>(std::move(config));
  return [segmenter, rule](const PointCloud& cloud) {
    const std::vector<Eigen::Vector3f> points = positions_of(cloud, rule);
    AnalyticalResult result = segmenter->segment(points, cloud.width, cloud.height);
    CloudDecision d;
    d.pred = std::move(result.pred);
    return d;
  };
}

CloudSegmenter learned_segmenter(const MethodSpec& s, const FieldNames& names) {
  if (s.learned.model_dir.empty())
    throw InputError(names("model") + ": required with " + names("method") + " learned");
  if (!s.analytical.mode.empty() || !s.analytical.config.empty() || !s.analytical.config_text.empty())
    throw InputError(names("mode") + "/" + names("config") + ": only for " + names("method") + " analytical");
  const std::string what = names("method") + " learned";
  const std::filesystem::path file = s.plugin_file.empty() ? learn_plugin_next_to_executable(what) : s.plugin_file;
  try {
    return with_no_returns(plugin::load_learn_plugin(what, file).make_learned_segmenter(s.learned), s.no_return);
  } catch (const InputError& e) {
    throw InputError(spelled(e.what(), names));
  }
}

// The mode's preset, or the config (file or text) with the mode's preset as its base.
AnalyticalConfig preset_or_config(const AnalyticalSpec& a, const FieldNames& names) {
  if (!a.config.empty() && !a.config_text.empty())
    throw InputError(names("config") + ": a file or a text, not both");
  try {
    if (a.config.empty() && a.config_text.empty()) return analytical_config_for_mode(a.mode.empty() ? "improved" : a.mode);
    // Mode and config: the mode's preset is the base and the config's keys override it, as if the
    // config's own `mode:` key named that preset (its own key, if any, must still be a preset).
    if (!a.mode.empty()) parse_analytical_mode(a.mode);  // an unknown mode fails before the file is read
    if (!a.config.empty()) return load_analytical_config(a.config, a.mode);
    return parse_analytical_config(a.config_text, names("config"), a.mode);
  } catch (const InputError& e) {
    throw InputError(spelled(e.what(), names));
  }
}

// Each cloud destaggered before `inner` sees it, its decisions put back in the cloud's order.
CloudSegmenter destaggering(CloudSegmenter inner, std::vector<int> shifts, FieldNames names) {
  return [inner = std::move(inner), shifts = std::move(shifts), names = std::move(names)](const PointCloud& cloud) {
    std::vector<std::size_t> order;
    try {
      order = destagger_order(cloud.width, cloud.height, shifts);
    } catch (const InputError& e) {
      throw InputError(spelled(e.what(), names));
    }
    CloudDecision d = inner(permuted(cloud, order));
    d.pred = unpermuted(d.pred, order);
    if (!d.score.empty()) d.score = unpermuted(d.score, order);  // the analytical methods give none
    for (auto& more : d.more_pred) more = unpermuted(more, order);
    return d;
  };
}

CloudSegmenter segmenter_of(const MethodSpec& s, const FieldNames& names) {
  if (s.method == Method::Learned) return learned_segmenter(s, names);
  if (!s.learned.model_dir.empty()) throw InputError(names("model") + ": only for " + names("method") + " learned");
  if (s.learned.points != 0) throw InputError(names("points") + ": only for " + names("method") + " learned");
  if (!s.learned.precision.empty()) throw InputError(names("precision") + ": only for " + names("method") + " learned");
  return analytical_segmenter(analytical_config(s, names), s.no_return);
}

}  // namespace

std::string spelled(const std::string& message, const FieldNames& names) {
  const std::size_t start = message.starts_with("--") ? 2 : 0;
  const std::size_t end = message.find_first_of(": ", start);
  if (end == std::string::npos) return message;
  std::string field = message.substr(start, end - start);
  for (char& c : field) c = c == '-' ? '_' : c;
  for (const char* known : kFields)
    if (field == known) return names(field) + message.substr(end);
  return message;
}

AnalyticalConfig analytical_config(const MethodSpec& s, const FieldNames& names) {
  AnalyticalConfig c = preset_or_config(s.analytical, names);
  c.no_return = s.no_return;
  return c;
}

CloudSegmenter make_segmenter(const MethodSpec& s, const FieldNames& names) {
  if (s.learned.threshold.find(',') != std::string::npos)
    throw InputError(names("threshold") + ": one threshold only (a comma-separated list is for evaluate)");
  if (s.pixel_shift_by_row.empty()) return segmenter_of(s, names);
  return destaggering(segmenter_of(s, names), s.pixel_shift_by_row, names);
}

}  // namespace trussseg::method
