// trussseg train, in the learned-methods plugin: fits a learned segmenter (PointNet, PointNet++ or MinkUNet34C) on
// a directory of labelled PCD scans and writes a model directory (see docs/learning.md). The options
// are parsed by the executable (cmd_train.cpp).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>

#include "data_dirs.hpp"
#include "learn/plugin.hpp"
#include "learn/train_group.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/eval/report.hpp"
#include "trussseg/io/atomic_file.hpp"
#include "trussseg/io/pcd.hpp"
#include "trussseg/io/pcd_directory.hpp"
#include "trussseg/learn/device.hpp"
#include "trussseg/learn/model_dir.hpp"
#include "trussseg/learn/trainer.hpp"
#include "trussseg/version.hpp"

namespace trussseg::cli {

namespace fs = std::filesystem;

namespace {

/// Reads dataset.json next to the scans when present, for the model's data description.
nlohmann::json dataset_description(const fs::path& dir) {
  std::ifstream in(dir / "dataset.json");
  if (!in) return nullptr;
  try {
    nlohmann::json j = nlohmann::json::parse(in);
    nlohmann::json d;
    // Scene and sensor by name only: their full specs are in the dataset's own dataset.json.
    for (const char* key : {"scene", "sensor", "seed", "count", "program_version"})
      if (j.contains(key))
        d[key] = j[key].is_object() && j[key].contains("name") ? nlohmann::json(j[key]["name"]) : j[key];
    return d;
  } catch (const nlohmann::json::exception&) {
    return nullptr;
  }
}

/// The scans of --data: each directory's PCD files in name order, the directories in the order given.
std::vector<fs::path> data_files(const std::vector<std::string>& dirs) {
  std::vector<fs::path> files;
  for (auto& dir_files : list_data_dirs(dirs)) files.insert(files.end(), dir_files.begin(), dir_files.end());
  return files;
}

/// "a b c": the directories of --data, for messages.
std::string data_text(const std::vector<std::string>& dirs) {
  std::string text;
  for (const auto& d : dirs) text += (text.empty() ? "" : " ") + d;
  return text;
}

/// train --bench-steps: times optimiser steps on the scans of --data (all of them train; nothing is
/// written) and prints each step's latency summary and the process's peak resident memory.
void bench_train_steps(const TrainRequest& a, const learn::TrainOptions& opt, const NormalsConfig& normals) {
  std::vector<fs::path> files = data_files(a.data);
  if (a.max_scans > 0 && files.size() > a.max_scans) files.resize(a.max_scans);
  if (files.empty()) throw InputError("--data " + data_text(a.data) + ": no PCD scan");
  std::vector<learn::ScanData> train;
  for (const auto& f : files) {
    const PointCloud cloud = read_pcd(f);
    if (!cloud.has(a.label_field)) throw InputError(f.string() + ": no field '" + a.label_field + "' (--label-field)");
    train.push_back(learn::prepare_scan(cloud, normals, a.label_field, f.filename().string()));
  }
  std::vector<double> ms = learn::time_train_steps(train, opt, a.bench_steps);
  for (double& t : ms) t *= 1e3;
  const double mean = std::accumulate(ms.begin(), ms.end(), 0.0) / double(ms.size());
  std::sort(ms.begin(), ms.end());
  const double median = ms.size() % 2 ? ms[ms.size() / 2] : (ms[ms.size() / 2 - 1] + ms[ms.size() / 2]) / 2;
  const double p95 = ms[std::min(ms.size() - 1, std::size_t(std::ceil(0.95 * double(ms.size()))) - 1)];
  std::printf("train step ms (batch %d, %zu steps, %d threads): mean %.2f  median %.2f  p95 %.2f   peak RSS %.1f MB\n",
              opt.batch, ms.size(), torch::get_num_threads(), mean, median, p95, peak_rss_mb());
}

/// model.json's description of a training on `scans` scans of --data, `val` of them for validation;
/// `train` and `val` are the scans loaded (a snapshot loads no training scan) for the mean point count.
nlohmann::json describe_run(const TrainRequest& a, const learn::TrainOptions& opt, const NormalsConfig& normals,
                            const learn::TrainSummary& s, std::size_t scans, const std::vector<learn::ScanData>& train,
                            const std::vector<learn::ScanData>& val, const nlohmann::json& initialized_from,
                            learn::WeightStorage storage) {
  // One directory: its name and dataset.json as before; several: a list of each.
  nlohmann::json dirs = nlohmann::json::array(), datasets = nlohmann::json::array();
  for (const auto& d : a.data) {
    dirs.push_back(fs::path(d).lexically_normal().filename().string());
    datasets.push_back(dataset_description(d));
  }
  nlohmann::json data{{"directory", a.data.size() == 1 ? dirs[0] : dirs},
                      {"label_field", a.label_field},
                      {"scans", scans},
                      {"train_scans", scans - val.size()},
                      {"val_scans", val.size()},
                      {"val_split", a.val_split},
                      {"points_per_scan_mean", 0},
                      {"dataset", a.data.size() == 1 ? datasets[0] : datasets}};
  std::size_t valid = 0;
  for (const auto* set : {&train, &val})
    for (const auto& sc : *set) valid += sc.valid.size();
  data["points_per_scan_mean"] = double(valid) / double(train.size() + val.size());
  nlohmann::json meta = learn::describe_model(opt.model, opt, normals, s, data);
  if (!initialized_from.is_null()) meta["training"]["initialized_from"] = initialized_from;
  meta["program"] = std::string("trussseg ") + kVersion;
  meta["weights"] = learn::to_string(storage);
  return meta;
}

/// Rewrites the weights file `from` of a `spec` network into `to` with `storage`.
void write_weights(const learn::ModelSpec& spec, const fs::path& from, const fs::path& to, learn::WeightStorage storage) {
  const auto net = learn::make_model_checked(spec, from.string());
  learn::load_weights(*net, from, torch::kCPU);
  learn::save_weights(*net, to, storage);
}

/// train --snapshot: the unfinished run in --out, its best weights so far, as a complete model
/// directory; the run itself is only read, so this may run beside it.
void write_snapshot(const TrainRequest& a, const learn::TrainOptions& opt, const NormalsConfig& normals,
                    std::size_t scans, const std::vector<learn::ScanData>& val, const nlohmann::json& initialized_from,
                    learn::WeightStorage storage) {
  const fs::path dir = a.snapshot;
  // Writes a copy of the run's best weights before its description: a snapshot taken while the
  // run improves again describes the weights it holds.
  fs::create_directories(dir);
  write_weights(opt.model, fs::path(a.out) / "model.pt", dir / "model.pt", storage);
  const learn::TrainSummary s = learn::summarize_unfinished(val, opt, a.out, dir / "model.pt");
  nlohmann::json meta = describe_run(a, opt, normals, s, scans, {}, val, initialized_from, storage);
  meta["training"]["unfinished"] = {{"run", fs::path(a.out).lexically_normal().filename().string()},
                                    {"epochs_run", s.epochs.size()}};
  fs::copy_file(fs::path(a.out) / "epochs.csv", dir / "epochs.csv", fs::copy_options::overwrite_existing);
  learn::write_model_dir(dir, meta);
  std::printf("train: %s: snapshot of %s after %zu epochs (best %d), val IoU %.2f %% (PR threshold %.4f), %.2f %% (ROC threshold %.4f)\n",
              dir.c_str(), a.out.c_str(), s.epochs.size(), s.best_epoch, 100 * s.val_at_pr.iou, s.pr.threshold,
              100 * s.val_at_roc.iou, s.roc.threshold);
}

}  // namespace

void run_train(const TrainRequest& a) {
  learn::TrainOptions opt;
  static_cast<learn::TrainSettings&>(opt) = a.opt;
  const bool snapshot = !a.snapshot.empty();
  const learn::WeightStorage storage = learn::parse_weight_storage(a.weights);
  if (snapshot) {
    if (!opt.resume) throw InputError("--snapshot: needs --resume (it describes the unfinished run in --out)");
    if (opt.world_size > 1) throw InputError("--snapshot: one process (it reads the run that rank 0 writes)");
    if (fs::weakly_canonical(a.snapshot) == fs::weakly_canonical(a.out))
      throw InputError("--snapshot " + a.snapshot + ": must not be the run's own directory (--out)");
    // A snapshot replaces a model directory, never files of something else.
    if (fs::exists(a.snapshot) && !fs::is_empty(a.snapshot) && !fs::exists(fs::path(a.snapshot) / "model.json"))
      throw InputError("--snapshot " + a.snapshot + ": exists and is not a model directory");
  }
  learn::set_threads(a.threads);
  learn::parse_device(opt.device);  // fail before the slow loading
  const learn::FeatureSet features = learn::parse_feature_set(a.features);
  if (a.model == "pointnet") {
    opt.model = learn::default_pointnet_spec(features);
  } else if (a.model == "pointnet2") {
    if (!(a.radius_scale > 0)) throw InputError("--radius-scale: must be positive");
    opt.model = learn::default_pointnet2_spec(features, opt.points, a.radius_scale);
  } else if (a.model == "minkunet34c") {
    if (!(a.voxel > 0) || !std::isfinite(a.voxel)) throw InputError("--voxel: must be a positive length");
    opt.model = learn::default_minkunet_spec(features);
    std::get<learn::MinkUNetSpec>(opt.model.arch).voxel = a.voxel;
    // Every point of a crop or scan (an OS1-128 scan has 65536 rays).
    if (!a.points_given) opt.points = 1 << 20;
  } else if (a.model == "ptv3") {
    if (!(a.voxel > 0) || !std::isfinite(a.voxel)) throw InputError("--voxel: must be a positive length");
    opt.model = learn::default_ptv3_spec(features, a.small);
    std::get<learn::PTv3Spec>(opt.model.arch).grid = a.voxel;
    if (!a.points_given) opt.points = 1 << 20;
    // Pointcept's PTv3 optimiser: AdamW, peak rate 0.002, weight decay 0.005.
    if (!a.lr_given) opt.lr = 0.002;
    opt.weight_decay = 0.005;
  } else {
    throw InputError("--model: '" + a.model + "' is not pointnet, pointnet2, minkunet34c or ptv3");
  }
  if (!(a.block >= 0) || !std::isfinite(a.block)) throw InputError("--block: must be >= 0 (0 = whole scans)");
  // A convolution network's output at a site depends on its neighbourhood only: --block crops
  // its training input and inference still sees whole scans.
  if (opt.model.voxel_input()) opt.model.set_train_crop(a.block);
  else opt.model.block = a.block;
  opt.rotate = !a.no_rotate;
  if (a.normals_k < 3) throw InputError("--normals-k: must be at least 3");
  NormalsConfig normals;
  normals.k = a.normals_k;
  nlohmann::json initialized_from;
  if (!a.init.empty()) {
    if (opt.resume) throw InputError("--init: not with --resume (a resumed run keeps its own weights)");
    // The fine-tuned model must be the same network on the same inputs: take the architecture and
    // the normals settings from the directory instead of rebuilding them from the options.
    if (!fs::is_directory(a.init)) throw InputError("--init " + a.init + ": no such directory");
    const learn::LoadedModel base = learn::load_model_dir(a.init, torch::kCPU);
    if (base.spec.kind() != a.model || !(base.spec.features == features))
      throw InputError("--init " + a.init + ": is a " + base.spec.kind() + " (" + learn::to_string(base.spec.features) +
                       ") model, not " + a.model + " (" + learn::to_string(features) + ")");
    // A different --points fine-tunes the same weights at another sample size, with the centroid
    // counts scaled as `segment --points` scales them; without it the base's own size is kept.
    if (!a.points_given) opt.points = base.points;
    opt.model = learn::resample_spec(base.spec, base.points, opt.points);
    if (a.block_given) {
      if (opt.model.voxel_input()) opt.model.set_train_crop(a.block);
      else opt.model.block = a.block;
    }
    normals = base.normals;
    opt.init_weights = (fs::path(a.init) / "model.pt").string();
    const auto& t = base.meta.value("training", nlohmann::json::object());
    initialized_from = {{"model", fs::path(a.init).lexically_normal().filename().string()},
                        {"epochs_run", t.value("epochs_run", 0)},
                        {"seconds", t.value("seconds", 0.0)},
                        {"data", base.meta.value("data", nlohmann::json())}};
    // A base that was itself fine-tuned keeps its own provenance: the chain back to the first run.
    if (t.contains("initialized_from")) initialized_from["initialized_from"] = t["initialized_from"];
  }

  if (a.bench_steps > 0) {
    bench_train_steps(a, opt, normals);
    return;
  }
  if (a.out.empty()) throw InputError("-o/--out: required (the model directory to write; run 'trussseg train --help')");
  const RankRun rank_run = join_rank_run(a);  // rank 0 writes into -o, the others into their own
  const fs::path& out = rank_run.dir;
  opt.group = rank_run.group.get();
  // A run records beside its checkpoints what its options alone cannot rebuild: the network and its
  // input (a fine-tuned network is its base's, not the defaults'), the normals and the base, so that
  // `--resume` (which takes no --init) continues the same network on the same features and the
  // model still describes itself as fine-tuned; removed with the checkpoints when the model is written.
  const fs::path run_path = out / "run.json";
  if (opt.resume && fs::exists(run_path)) {
    if (!a.shape_option_given.empty())
      throw InputError(a.shape_option_given + ": not with --resume (a resumed run keeps its own: " + run_path.string() +
                       ")");
    try {
      std::ifstream in(run_path);
      const nlohmann::json run = nlohmann::json::parse(in);
      opt.model = learn::model_spec_from_json(run.at("architecture"), run_path.string());
      opt.points = learn::json_int(run.at("points"), "points");
      if (opt.points < 1 || opt.points > learn::kMaxPoints) throw InputError(run_path.string() + ": points must be in [1, 1048576]");
      normals = learn::normals_from_json(run.at("normals"));
      initialized_from = run.value("initialized_from", nlohmann::json());
    } catch (const nlohmann::json::exception& e) {
      throw InputError(run_path.string() + ": malformed: " + e.what());
    } catch (const InputError& e) {  // json_int's, which know the key but not the file
      const std::string what = e.what();
      throw InputError(what.rfind(run_path.string(), 0) == 0 ? what : run_path.string() + ": " + what);
    }
    if (opt.model.kind() != a.model || !(opt.model.features == features))
      throw InputError("--resume: " + a.out + " holds a " + opt.model.kind() + " (" +
                       learn::to_string(opt.model.features) + ") run, not " + a.model + " (" +
                       learn::to_string(features) + ")");
  }
  if (opt.resume) learn::check_resumable(opt, out);  // before the slow loading
  std::vector<fs::path> files = data_files(a.data);
  if (a.max_scans > 0 && files.size() > a.max_scans) files.resize(a.max_scans);
  if (files.size() < 2)
    throw InputError("--data " + data_text(a.data) + ": needs at least 2 scans (training and validation)");
  auto [train_idx, val_idx] = learn::split_dataset(files.size(), a.val_split, opt.seed);
  if (opt.group) {
    opt.group->require_same("options", group_fingerprint(a, files.size()),
                            "--rank " + std::to_string(opt.rank) + ": its options or --data differ from rank 0's");
    if (train_idx.size() < std::size_t(opt.world_size))
      throw InputError("--world-size " + std::to_string(opt.world_size) + ": more ranks than the " +
                       std::to_string(train_idx.size()) + " training scans");
  }
  const std::vector<bool> to_read = files_to_read(files.size(), train_idx, rank_run);
  const bool tty = rank_run.lead && ::isatty(::fileno(stderr));
  std::vector<learn::ScanData> train, val;
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (!to_read[i]) continue;  // another rank's training scan
    const bool is_val = std::binary_search(val_idx.begin(), val_idx.end(), i);
    if (snapshot && !is_val) continue;  // a snapshot scores the validation split only
    const PointCloud cloud = read_pcd(files[i]);
    if (!cloud.has(a.label_field))
      throw InputError(files[i].string() + ": no field '" + a.label_field + "' (--label-field)");
    learn::ScanData scan = learn::prepare_scan(cloud, normals, a.label_field, files[i].filename().string());
    (is_val ? val : train).push_back(std::move(scan));
    if (tty) std::fprintf(stderr, "\rtrain: loading scans %zu/%zu", i + 1, files.size());
  }
  if (tty) std::fprintf(stderr, "\n");
  if (snapshot) {
    write_snapshot(a, opt, normals, files.size(), val, initialized_from, storage);
    return;
  }
  char per[64] = "scan";
  if (opt.model.block > 0) std::snprintf(per, sizeof per, "block of %g m", double(opt.model.block));
  if (opt.model.train_crop() > 0)
    std::snprintf(per, sizeof per, "training crop of %g m", double(opt.model.train_crop()));
  if (rank_run.lead)
    std::fprintf(stderr, "train: %s (%s) on %zu scans, %zu for validation, %d points per %s%s\n", a.model.c_str(),
                 learn::to_string(features).c_str(), train_idx.size(), val.size(), opt.points, per,
                 opt.group ? (", " + std::to_string(opt.world_size) + " ranks").c_str() : "");

  learn::TrainCallbacks cb;
  const int epochs = opt.epochs;
  if (rank_run.lead) cb.on_step = [&](int epoch, int step, int steps, double loss) {
    if (!tty) return;
    const int width = 30, filled = steps > 0 ? width * step / steps : width;
    std::fprintf(stderr, "\repoch %d/%d [%s%s] %d/%d loss %.4f ", epoch, epochs,
                 std::string(std::size_t(filled), '#').c_str(), std::string(std::size_t(width - filled), '.').c_str(),
                 step, steps, loss);
  };
  if (rank_run.lead) cb.on_epoch = [&](const learn::EpochLog& e) {
    std::fprintf(stderr, "%sepoch %d/%d: train loss %.4f, val loss %.4f, val IoU %.2f %%, lr %.1e, %.1f s\n",
                 tty ? "\r\033[K" : "", e.epoch, epochs, e.train_loss, e.val_loss, 100 * e.val_iou, e.lr, e.seconds);
  };
  if (!opt.resume) {
    nlohmann::json run{{"architecture", learn::to_json(opt.model)},
                       {"points", opt.points},
                       {"normals", learn::normals_to_json(normals)}};
    if (!initialized_from.is_null()) run["initialized_from"] = initialized_from;
    fs::create_directories(out);
    write_file_atomically(run_path, [&](std::ostream& o) { o << run.dump(2) << '\n'; });
  }
  const learn::TrainSummary s = learn::train_model(train, val, opt, out, cb);
  if (!rank_run.lead) return;  // rank 0 writes the model
  const fs::path best = fs::path(a.out) / "model.pt";
  if (storage != learn::WeightStorage::fp32) write_weights(opt.model, best, best, storage);
  nlohmann::json meta = describe_run(a, opt, normals, s, files.size(), train, val, initialized_from, storage);
  if (opt.group) meta["training"]["world_size"] = opt.world_size;  // `batch` is then each rank's
  learn::write_model_dir(a.out, meta);
  fs::remove(run_path);
  std::printf(
      "train: %s: best epoch %d of %zu, val IoU %.2f %% (PR threshold %.4f), %.2f %% (ROC threshold %.4f), %.0f s\n",
      a.out.c_str(), s.best_epoch, s.epochs.size(), 100 * s.val_at_pr.iou, s.pr.threshold, 100 * s.val_at_roc.iou,
      s.roc.threshold, s.seconds);
}


}  // namespace trussseg::cli
