// make_learned_segmenter, in the learned-methods plugin: the learned methods behind
// `segment/evaluate --method learned`.
#include <charconv>
#include <cmath>
#include <memory>

#include "learn/plugin.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/learn/device.hpp"
#include "trussseg/learn/model_dir.hpp"

namespace trussseg::cli {

CloudSegmenter make_learned_segmenter(const LearnedOptions& options) {
  const torch::Device device = learn::parse_device(options.device);
  auto model = std::make_shared<learn::LoadedModel>(learn::load_model_dir(options.model_dir, device, options.points));
  if (options.votes < 0) throw InputError("--votes: must be at least 1 (0 = the model's own)");
  double threshold = 0;
  if (options.threshold == "pr") {
    threshold = model->threshold_pr;
  } else if (options.threshold == "roc") {
    threshold = model->threshold_roc;
  } else {
    const char* b = options.threshold.data();
    const char* e = b + options.threshold.size();
    auto [p, ec] = std::from_chars(b, e, threshold);
    if (ec != std::errc() || p != e || !(threshold >= 0 && threshold <= 1))
      throw InputError("--threshold: '" + options.threshold + "' is not pr, roc or a number in [0, 1]");
  }
  // PTv3 decides by argmax over its two classes, no threshold (paper §6.1.2): score > 0.5, a tie
  // going to the background as torch.argmax breaks it. A number given explicitly still applies.
  if (std::holds_alternative<learn::PTv3Spec>(model->spec.arch) && (options.threshold == "pr" || options.threshold == "roc"))
    threshold = std::nextafter(0.5, 1.0);
  const int votes = options.votes > 0 ? options.votes : model->votes;
  return [model, threshold, votes](const PointCloud& cloud) {
    CloudDecision d;
    const learn::ScanData scan = learn::prepare_scan(cloud, model->normals, "", "cloud");
    d.score = learn::predict_scan(*model->net, model->spec, scan, model->points, model->device, 0, votes);
    d.pred.resize(d.score.size());
    for (std::size_t i = 0; i < d.score.size(); ++i) d.pred[i] = is_valid(scan.xyz[i]) && d.score[i] >= threshold;
    return d;
  };
}

}  // namespace trussseg::cli
