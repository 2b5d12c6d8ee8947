// make_learned_segmenter: the learned methods' inference, which the learned-methods plugin's table
// hands to method::make_segmenter (segment/evaluate --method learned, the node, Python).
#include <charconv>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "trussseg/learn/learned_segmenter.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/learn/device.hpp"
#include "trussseg/learn/model_dir.hpp"
#include "trussseg/learn/precision.hpp"

namespace trussseg::learn {

namespace {

// A threshold given as a number: in [0, 1].
double number_threshold(const std::string& name) {
  double threshold = 0;
  const char* b = name.data();
  const char* e = b + name.size();
  auto [p, ec] = std::from_chars(b, e, threshold);
  if (ec != std::errc() || p != e || !(threshold >= 0 && threshold <= 1))
    throw InputError("--threshold: '" + name + "' is not pr, roc or a number in [0, 1]");
  return threshold;
}

// A threshold as given ("pr", "roc" or a number in [0, 1]) as the score a point must reach.
double resolve_threshold(const std::string& name, const learn::LoadedModel& model) {
  // PTv3 decides by argmax over its two classes, no threshold (paper §6.1.2): score > 0.5, a tie
  // going to the background as torch.argmax breaks it. A number given explicitly still applies.
  const bool argmax = std::holds_alternative<learn::PTv3Spec>(model.spec.arch);
  if (name == "pr") return argmax ? std::nextafter(0.5, 1.0) : model.threshold_pr;
  if (name == "roc") return argmax ? std::nextafter(0.5, 1.0) : model.threshold_roc;
  return number_threshold(name);
}

}  // namespace

plugin::CloudSegmenter make_learned_segmenter(const plugin::LearnedOptions& options) {
  // The options first: loading a model takes seconds.
  if (options.votes < 0 || options.votes > learn::kMaxVotes)
    throw InputError("--votes: must be in [1, 1000] (0 = the model's own)");
  if (options.points < 0 || options.points > learn::kMaxPoints)
    throw InputError("--points: must be in [1, 1048576] (0 = the model's own)");
  for (const auto& name : options.more_thresholds)
    if (name != "pr" && name != "roc") number_threshold(name);
  if (options.threshold != "pr" && options.threshold != "roc") number_threshold(options.threshold);
  const torch::Device device = learn::parse_device(options.device);
  std::optional<learn::Precision> asked;
  if (!options.precision.empty()) asked = learn::parse_precision(options.precision);
  auto model = std::make_shared<learn::LoadedModel>(learn::load_model_dir(options.model_dir, device, options.points, asked));
  const double threshold = resolve_threshold(options.threshold, *model);
  std::vector<double> more;
  for (const auto& name : options.more_thresholds) more.push_back(resolve_threshold(name, *model));
  const int votes = options.votes > 0 ? options.votes : model->votes;
  const learn::Precision precision = model->precision;
  return [model, threshold, more, votes, precision](const PointCloud& cloud) {
    plugin::CloudDecision d;
    const learn::ScanData scan = learn::prepare_scan(cloud, model->normals, "", "cloud");
    {
      const learn::PrecisionScope scope(precision);
      d.score = learn::predict_scan(*model->net, model->spec, scan, model->points, model->device, 0, votes);
    }
    const auto decide = [&](double t) {
      std::vector<std::uint8_t> pred(d.score.size());
      for (std::size_t i = 0; i < d.score.size(); ++i) pred[i] = is_valid(scan.xyz[i]) && d.score[i] >= t;
      return pred;
    };
    d.pred = decide(threshold);
    for (double t : more) d.more_pred.push_back(decide(t));
    return d;
  };
}

}  // namespace trussseg::learn
