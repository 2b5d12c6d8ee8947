#include "trussseg/learn/model_dir.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "trussseg/core/error.hpp"
#include "trussseg/io/atomic_file.hpp"
#include "trussseg/learn/cpu_allocator.hpp"
#include "trussseg/learn/sparse/conv.hpp"

namespace trussseg::learn {

namespace fs = std::filesystem;

std::string first_line(const c10::Error& e) {
  const std::string what = e.what_without_backtrace();
  return what.substr(0, what.find('\n'));
}

std::shared_ptr<SegmentationNet> make_model_checked(const ModelSpec& spec, const std::string& source) {
  try {
    return make_model(spec);
  } catch (const c10::Error& e) {
    throw InputError(source + ": cannot build the network (" + first_line(e) + ")");
  } catch (const std::bad_alloc&) {
    throw InputError(source + ": cannot build the network (out of memory)");
  }
}

WeightStorage parse_weight_storage(const std::string& name) {
  if (name == "fp32") return WeightStorage::fp32;
  if (name == "bf16") return WeightStorage::bf16;
  throw InputError("--weights: '" + name + "' is not fp32 or bf16");
}

std::string to_string(WeightStorage storage) { return storage == WeightStorage::bf16 ? "bf16" : "fp32"; }

namespace {

// Module::save's layout (own parameters, own buffers, then one archive per child), each
// floating-point tensor narrowed to bf16 when asked.
void write_module(const torch::nn::Module& module, torch::serialize::OutputArchive& archive, WeightStorage storage) {
  auto stored = [storage](const torch::Tensor& t) {
    return storage == WeightStorage::bf16 && t.is_floating_point() ? t.detach().to(torch::kBFloat16) : t;
  };
  for (const auto& p : module.named_parameters(/*recurse=*/false)) archive.write(p.key(), stored(p.value()));
  for (const auto& b : module.named_buffers(/*recurse=*/false)) archive.write(b.key(), stored(b.value()), /*is_buffer=*/true);
  for (const auto& c : module.named_children()) {
    if (!c.value()->is_serializable()) continue;
    torch::serialize::OutputArchive child(archive.compilation_unit());
    write_module(*c.value(), child, storage);
    archive.write(c.key(), child);
  }
}

}  // namespace

void save_weights(torch::nn::Module& module, const fs::path& path, WeightStorage storage) {
  torch::serialize::OutputArchive archive;
  write_module(module, archive, storage);
  write_file_atomically(path, [&](std::ostream& out) {
    try {
      archive.save_to(out);
    } catch (const c10::Error&) {
      throw InputError(path.string() + ": cannot write weights");
    }
  });
}

namespace {

// Module::load's walk, copying each stored tensor into the module's own (Module::load takes the
// stored tensor's storage whole and so misreads bf16 storage; a copy converts it). Throws
// InputError on a tensor whose shape is not the architecture's: copy_ would broadcast it.
void read_module(torch::nn::Module& module, torch::serialize::InputArchive& archive, const fs::path& path,
                 const std::string& prefix) {
  auto take = [&](const std::string& key, torch::Tensor& into, bool is_buffer) {
    torch::Tensor stored;
    archive.read(key, stored, is_buffer);
    if (stored.sizes() != into.sizes())
      throw InputError(path.string() + ": weights do not match this architecture (tensor " + prefix + key + ")");
    torch::NoGradGuard no_grad;
    into.copy_(stored);
  };
  for (auto& p : module.named_parameters(/*recurse=*/false)) take(p.key(), p.value(), false);
  for (auto& b : module.named_buffers(/*recurse=*/false)) take(b.key(), b.value(), true);
  for (const auto& c : module.named_children()) {
    if (!c.value()->is_serializable()) continue;
    torch::serialize::InputArchive child;
    archive.read(c.key(), child);
    read_module(*c.value(), child, path, prefix + c.key() + ".");
  }
}

}  // namespace

void load_weights(torch::nn::Module& module, const fs::path& path, const torch::Device& device) {
  if (!fs::is_regular_file(path)) throw InputError(path.string() + ": no such weights file");
  module.to(device);
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path.string(), device);
    read_module(module, archive, path, "");
  } catch (const c10::Error& e) {
    throw InputError(path.string() + ": weights do not load into this architecture (" + first_line(e) + ")");
  }
}

namespace {
/// A length for people: 6 -> "6", 2.5 -> "2.5".
std::string trimmed(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

nlohmann::json normals_to_json(const NormalsConfig& n) {
  return {{"k", n.k}, {"window", n.window}, {"max_distance", n.max_distance}};
}

NormalsConfig normals_from_json(const nlohmann::json& j) {
  NormalsConfig n;
  n.k = json_int(j.at("k"), "normals.k");
  n.window = json_int(j.at("window"), "normals.window");
  n.max_distance = j.at("max_distance").get<float>();
  return n;
}

nlohmann::json describe_model(const ModelSpec& spec, const TrainOptions& o, const NormalsConfig& normals,
                              const TrainSummary& s, const nlohmann::json& data) {
  auto metrics_json = [](const Metrics& m) {
    return nlohmann::json{{"precision", m.precision}, {"recall", m.recall}, {"f1", m.f1}, {"iou", m.iou}};
  };
  nlohmann::json epochs = nlohmann::json::array();
  for (const auto& e : s.epochs)
    epochs.push_back({{"epoch", e.epoch}, {"train_loss", e.train_loss}, {"val_loss", e.val_loss},
                      {"val_iou", e.val_iou}, {"lr", e.lr}, {"seconds", e.seconds}});
  double total_seconds = 0;
  for (const auto& e : s.epochs) total_seconds += e.seconds;
  // Point Transformer V3 trains with Pointcept's recipe (trainer.hpp), the others with the paper's.
  const bool transformer = std::holds_alternative<PTv3Spec>(spec.arch);
  const OneCycleSchedule::Config cycle;
  const nlohmann::json one_cycle{{"name", "OneCycleLR"}, {"max_lr", o.lr}, {"pct_start", cycle.pct_start},
                                 {"div_factor", cycle.div}, {"final_div_factor", cycle.final_div}, {"anneal_strategy", "cos"},
                                 {"steps", "per optimiser step over all epochs_max"}};
  const nlohmann::json plateau{{"name", "ReduceLROnPlateau"}, {"factor", o.plateau.factor}, {"patience", o.plateau.patience},
                               {"threshold", o.plateau.threshold}, {"threshold_mode", "rel"}};
  return {
      {"format", "trussseg-model"},
      {"format_version", 1},
      {"architecture", to_json(spec)},
      {"parameters", s.parameters},
      {"input",
       {{"features", to_string(spec.features)},
        {"channels", channel_names(spec.features)},
        {"points", o.points},
        {"coordinates", std::holds_alternative<PointNet2Spec>(spec.arch)
                            ? "centred on the encoder sample's centroid, metres, unscaled"
                        : spec.voxel_input()
                            ? "sensor frame, metres, unnormalized, in voxels of " + trimmed(spec.voxel()) +
                                  " m side (floor(p / voxel)); a voxel's features are the mean of its points' features, every point scores as its voxel"
                            : (spec.block > 0 ? "sensor frame shifted to the block's centre in x and y, metres, unnormalized"
                                              : "sensor frame, metres, unnormalized")},
        {"normals", normals_to_json(normals)}}},
      {"training",
       {{"epochs_max", o.epochs}, {"epochs_run", int(s.epochs.size())}, {"best_epoch", s.best_epoch},
        {"batch", o.batch}, {"samples_per_scan", o.samples_per_scan}, {"lr", o.lr}, {"weight_decay", o.weight_decay}, {"seed", o.seed},
        {"loss", transformer ? "cross-entropy + Lovasz-softmax" : "binary cross-entropy"},
        {"optimizer", transformer ? "AdamW, the transformer blocks at a tenth of the rate" : "Adam"},
        {"scheduler", transformer ? one_cycle : plateau},
        {"early_stopping_patience", o.early_stop},
        {"batchnorm_recomputed_over_scans", spec.voxel_input() ? o.batchnorm_scans : 0},
        {"augmentation", {{"yaw_rotation", o.rotate}, {"jitter_sigma_m", o.jitter}}},
        {"device", o.device}, {"precision", o.precision}, {"seconds", total_seconds}, {"history", epochs}}},
      {"data", data},
      {"inference", {{"votes", o.votes}, {"precision", o.precision}}},
      {"thresholds",
       {{"pr", {{"threshold", s.pr.threshold}, {"f1", s.pr.value}}},
        {"roc", {{"threshold", s.roc.threshold}, {"gmean", s.roc.value}}}}},
      {"validation",
       {{"best_val_loss", s.best_val_loss},
        {"mean_at_0.5", metrics_json(s.val_at_half)},
        {"mean_at_pr", metrics_json(s.val_at_pr)},
        {"mean_at_roc", metrics_json(s.val_at_roc)}}},
  };
}

namespace {

/// "- fine-tuned from A (...); A was fine-tuned from B (...); ..." down the recorded chain, or "".
std::string fine_tuning_line(const nlohmann::json& training) {
  std::string line;
  std::string previous;
  for (const nlohmann::json* f = training.contains("initialized_from") ? &training["initialized_from"] : nullptr; f;
       f = f->contains("initialized_from") ? &(*f)["initialized_from"] : nullptr) {
    const std::string name = f->value("model", std::string("?"));
    line += (line.empty() ? "- fine-tuned from " : "; " + previous + " was fine-tuned from ") + name + " (" +
            std::to_string(f->value("epochs_run", 0)) + " epochs, " + std::to_string(int(f->value("seconds", 0.0))) +
            " s, data " + f->value("data", nlohmann::json()).dump() + ")";
    previous = name;
  }
  return line.empty() ? line : line + "; the other lines describe this run\n";
}

/// "Adam lr 0.001, ReduceLROnPlateau (0.1, patience 3)" or the one-cycle recipe, as model.json records it.
std::string schedule_line(const nlohmann::json& t) {
  std::ostringstream o;
  const nlohmann::json& sch = t.value("scheduler", nlohmann::json::object());
  o << t.value("optimizer", std::string("Adam")) << ", ";
  if (sch.value("name", std::string()) == "OneCycleLR")
    o << "one-cycle schedule to a peak rate of " << t["lr"].get<double>() << " (warm-up " << sch.value("pct_start", 0.0) * 100
      << " % of the steps, cosine)";
  else
    o << "lr " << t["lr"].get<double>() << ", ReduceLROnPlateau (" << sch.value("factor", 0.1) << ", patience "
      << sch.value("patience", 3) << ")";
  return o.str();
}

std::string model_card(const nlohmann::json& m) {
  std::ostringstream o;
  const auto& a = m["architecture"];
  const auto& t = m["training"];
  const auto& v = m["validation"];
  // Keys that models from before them lack: one pass, one sample per scan and epoch.
  const int votes = m.contains("inference") ? m["inference"].value("votes", 1) : 1;
  const int samples = t.value("samples_per_scan", 1);
  auto pct = [](const nlohmann::json& x) {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(2);
    s << 100.0 * x.get<double>() << " %";
    return s.str();
  };
  o << "# Model card: " << a["kind"].get<std::string>() << " (" << m["input"]["features"].get<std::string>() << ")\n\n"
    << "Binary segmentation of lattice-structure points (1) against everything else (0) in LiDAR scans,\n"
    << "after Soler Mora et al. (CMES 2025), §6. Built and documented by `trussseg train`; see docs/learning.md.\n\n"
    << "## Use\n\n    trussseg segment --method learned --model <this directory> --threshold pr|roc|<number> ...\n\n"
    << (a["kind"] == "ptv3" ? std::string("- decides by argmax over its two classes (score > 0.5), as the paper's PTv3: `--threshold pr` and\n"
                                          "  `roc` decide at 0.5; the rules' thresholds below are recorded for comparison only\n")
                            : std::string())
    << (m.contains("parameters") ? "- " + std::to_string(m["parameters"].get<std::int64_t>()) + " trainable parameters\n\n" : std::string())
    << "## Input\n\n"
    << "- features: " << m["input"]["features"].get<std::string>() << " (channels: " << m["input"]["channels"].dump() << ")\n"
    << "- " << m["input"]["points"].get<int>()
    << (a.contains("block_m") ? " points per block of " + trimmed(a["block_m"].get<double>()) +
                                    " m x " + trimmed(a["block_m"].get<double>()) +
                                    " m (all heights) are encoded; every valid point gets a score from the block centred on it"
                              : std::string(" points per scan are encoded; every valid point gets a score"))
    << "\n"
    << (votes > 1 ? "- scores: the mean of " + std::to_string(votes) +
                        " passes (turned about the vertical, resampled, tiling shifted; thresholds chosen on such scores)\n"
                  : std::string())
    << "- coordinates: " << m["input"]["coordinates"].get<std::string>() << "\n"
    << "- normals and curvature: PCA of k = " << m["input"]["normals"]["k"].get<int>() << " neighbours\n\n"
    << "## Training\n\n"
    << "- data: " << m["data"].dump() << "\n"
    << "- epochs run: " << t["epochs_run"].get<int>() << " (best " << t["best_epoch"].get<int>() << ", at most "
    << t["epochs_max"].get<int>() << "), batch " << t["batch"].get<int>()
    << (samples > 1 ? ", " + std::to_string(samples) + " samples per scan and epoch" : std::string())
    << ", " << schedule_line(t) << ", early stopping after " << t["early_stopping_patience"].get<int>() << "\n"
    << "- loss: " << t.value("loss", std::string("binary cross-entropy")) << "\n"
    << "- augmentation: yaw rotation " << (t["augmentation"]["yaw_rotation"].get<bool>() ? "on" : "off")
    << ", jitter sigma " << t["augmentation"]["jitter_sigma_m"].get<double>() << " m\n"
    << (t.value("batchnorm_recomputed_over_scans", 0) > 0
            ? "- BatchNorm statistics recomputed over " + std::to_string(t["batchnorm_recomputed_over_scans"].get<int>()) +
                  " whole training scans before each validation (the saved model's statistics)\n"
            : std::string())
    << fine_tuning_line(t)
    << "- seed " << t["seed"].get<std::uint64_t>() << ", device " << t["device"].get<std::string>() << ", "
    << t.value("precision", std::string("fp32")) << " products, "
    << int(t["seconds"].get<double>()) << " s of training\n"
    << (t.contains("unfinished") ? "- a snapshot of the unfinished run " + t["unfinished"].value("run", std::string("?")) +
                                       ": its best weights after " + std::to_string(t["unfinished"].value("epochs_run", 0)) +
                                       " epochs\n"
                                 : std::string())
    << "- weights stored in " << m.value("weights", std::string("fp32")) << "\n\n"
    << "## Validation (held-out training-distribution scans, mean over scans)\n\n"
    << "| threshold rule | threshold | precision | recall | F1 | IoU |\n|---|---|---|---|---|---|\n";
  for (const auto& [name, key, thr] :
       {std::tuple{"0.5", "mean_at_0.5", 0.5}, std::tuple{"PR (max F1)", "mean_at_pr", m["thresholds"]["pr"]["threshold"].get<double>()},
        std::tuple{"ROC (max gmean)", "mean_at_roc", m["thresholds"]["roc"]["threshold"].get<double>()}}) {
    const auto& x = v[key];
    o << "| " << name << " | " << thr << " | " << pct(x["precision"]) << " | " << pct(x["recall"]) << " | "
      << pct(x["f1"]) << " | " << pct(x["iou"]) << " |\n";
  }
  o << "\n## Limits\n\nTrained on simulated scans only; thresholds come from the validation split of the same\n"
    << "distribution. Not a safety component: check the segmentation before a robot relies on it.\n";
  return o.str();
}

}  // namespace

void write_model_dir(const fs::path& dir, const nlohmann::json& meta) {
  write_file_atomically(dir / "model.json", [&](std::ostream& out) { out << meta.dump(2) << '\n'; });
  write_file_atomically(dir / "MODEL_CARD.md", [&](std::ostream& out) { out << model_card(meta); });
}

ModelSpec resample_spec(const ModelSpec& spec, int trained_points, int points) {
  if (trained_points < 1) throw InputError("input.points: the trained sample size must be at least 1");
  if (points < 1 || points > kMaxPoints)
    throw InputError("--points: must be in [1, 1048576] (0 = the model's own sample size)");
  ModelSpec out = spec;
  if (auto* a = std::get_if<PointNet2Spec>(&out.arch))
    for (auto& level : a->sa)
      level.npoint = std::max(1, int(std::lround(double(level.npoint) * points / trained_points)));
  return out;
}

LoadedModel load_model_dir(const fs::path& dir, const torch::Device& device, int points,
                           std::optional<Precision> precision) {
  const fs::path json_path = dir / "model.json";
  if (!fs::is_directory(dir)) throw InputError("--model " + dir.string() + ": no such directory");
  if (!fs::is_regular_file(json_path)) throw InputError("--model " + dir.string() + ": no model.json");
  LoadedModel m;
  try {
    std::ifstream in(json_path);
    m.meta = nlohmann::json::parse(in);
    if (m.meta.value("format", "") != "trussseg-model") throw InputError(json_path.string() + ": not a trussseg model");
    m.spec = model_spec_from_json(m.meta.at("architecture"), json_path.string());
    const auto& input = m.meta.at("input");
    m.points = json_int(input.at("points"), "input.points");
    if (m.points < 1 || m.points > kMaxPoints) throw InputError(json_path.string() + ": input.points must be in [1, 1048576]");
    m.normals = normals_from_json(input.at("normals"));
    m.threshold_pr = m.meta.at("thresholds").at("pr").at("threshold").get<double>();
    m.threshold_roc = m.meta.at("thresholds").at("roc").at("threshold").get<double>();
    // Models from before test-time voting have no "inference" key: a single pass.
    if (m.meta.contains("inference")) m.votes = json_int(m.meta["inference"].value("votes", nlohmann::json(1)), "inference.votes");
    if (m.votes < 1 || m.votes > kMaxVotes) throw InputError(json_path.string() + ": inference.votes must be in [1, 1000]");
    // Models from before the bf16 products were computed in fp32.
    if (m.meta.contains("inference")) {
      const std::string p = m.meta["inference"].value("precision", std::string("fp32"));
      if (p != "fp32" && p != "bf16") throw InputError(json_path.string() + ": inference.precision must be fp32 or bf16");
      m.precision = parse_precision(p);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(json_path.string() + ": malformed model description: " + e.what());
  } catch (const InputError& e) {  // json_int's, which know the key but not the file
    const std::string what = e.what();
    if (what.rfind(json_path.string(), 0) == 0) throw;
    throw InputError(json_path.string() + ": " + what);
  }
  if (points != 0) {  // resample_spec refuses a negative count; at the trained count it changes nothing
    m.spec = resample_spec(m.spec, m.points, points);
    m.points = points;
  }
  if (precision) m.precision = *precision;
  m.device = device;
  {
    const sparse::Bf16WeightsScope bf16_weights(m.precision == Precision::bf16 && device.is_cpu());
    m.net = make_model_checked(m.spec, json_path.string());
  }
  load_weights(*m.net, dir / "model.pt", device);
  release_cpu_cache();
  m.net->eval();
  return m;
}

}  // namespace trussseg::learn
