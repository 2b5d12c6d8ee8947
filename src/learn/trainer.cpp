#include "trussseg/learn/trainer.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>
#include <numeric>
#include <random>
#include <sstream>

#include "trussseg/core/error.hpp"
#include "trussseg/io/atomic_file.hpp"
#include "trussseg/learn/batchnorm_stats.hpp"
#include "trussseg/learn/blocks.hpp"
#include "trussseg/learn/device.hpp"
#include "trussseg/learn/distributed.hpp"
#include "trussseg/learn/input.hpp"
#include "trussseg/learn/lovasz.hpp"
#include "trussseg/learn/model_dir.hpp"
#include "trussseg/learn/precision.hpp"
#include "trussseg/learn/ptv3.hpp"
#include "trussseg/learn/shard.hpp"

namespace trussseg::learn {

namespace fs = std::filesystem;

std::pair<std::vector<std::size_t>, std::vector<std::size_t>> split_dataset(std::size_t n, double fraction,
                                                                            std::uint64_t seed) {
  if (!(fraction > 0 && fraction < 1)) throw InputError("--val-split: must be in (0, 1)");
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::mt19937_64 rng(seed ^ 0x5eed5eed1177ull);
  std::shuffle(order.begin(), order.end(), rng);
  std::size_t nval = std::size_t(std::llround(double(n) * fraction));
  if (n >= 2) nval = std::clamp<std::size_t>(nval, 1, n - 1);
  std::vector<std::size_t> val(order.begin(), order.begin() + std::ptrdiff_t(std::min(nval, n)));
  std::vector<std::size_t> train(order.begin() + std::ptrdiff_t(std::min(nval, n)), order.end());
  std::sort(val.begin(), val.end());
  std::sort(train.begin(), train.end());
  return {train, val};
}

namespace {

void set_lr(torch::optim::Optimizer& optim, double lr) {
  for (auto& group : optim.param_groups()) group.options().set_lr(lr);
}

/// Point Transformer V3's optimiser as Pointcept trains it: AdamW, the transformer blocks'
/// parameters in a group of their own at a tenth of the rate (its param_dicts, keyword "block").
struct Ptv3Optimizer {
  std::unique_ptr<torch::optim::AdamW> optim;
  std::vector<double> peak;  ///< each group's one-cycle peak rate
};

Ptv3Optimizer make_ptv3_optimizer(PointTransformerV3& net, double lr, double weight_decay) {
  auto [block, other] = net.block_and_other_parameters();
  const auto options = torch::optim::AdamWOptions(lr).weight_decay(weight_decay);
  std::vector<torch::optim::OptimizerParamGroup> groups;
  groups.emplace_back(other, std::make_unique<torch::optim::AdamWOptions>(options));
  groups.emplace_back(block, std::make_unique<torch::optim::AdamWOptions>(torch::optim::AdamWOptions(options).lr(lr / 10)));
  return {std::make_unique<torch::optim::AdamW>(std::move(groups), options), {lr, lr / 10}};
}

/// The optimiser a network trains with. PTv3 trains as Pointcept does (AdamW with the blocks'
/// group, one-cycle schedule, cross-entropy + Lovász-softmax); the other networks as the paper's
/// §6.1.2 (Adam, ReduceLROnPlateau, BCE).
struct NetOptimiser {
  PointTransformerV3* transformer = nullptr;  ///< the network, when it is a PTv3
  Ptv3Optimizer ptv3;
  std::unique_ptr<torch::optim::Optimizer> adam;
  torch::optim::Optimizer& get() { return transformer ? *ptv3.optim : *adam; }
};

NetOptimiser make_optimiser(SegmentationNet& net, const TrainOptions& opt) {
  NetOptimiser o;
  o.transformer = dynamic_cast<PointTransformerV3*>(&net);
  if (o.transformer)
    o.ptv3 = make_ptv3_optimizer(*o.transformer, opt.lr, opt.weight_decay);
  else
    o.adam = std::make_unique<torch::optim::Adam>(net.parameters(), torch::optim::AdamOptions(opt.lr).weight_decay(opt.weight_decay));
  return o;
}

/// One-cycle rate and beta1 of every group at global step `step`.
void set_one_cycle(torch::optim::AdamW& optim, const std::vector<double>& peak, const OneCycleSchedule& schedule, std::int64_t step) {
  auto& groups = optim.param_groups();
  for (std::size_t g = 0; g < groups.size(); ++g) {
    auto& o = static_cast<torch::optim::AdamWOptions&>(groups[g].options());
    o.lr(schedule.lr(peak[g], step));
    o.betas({schedule.momentum(step), std::get<1>(o.betas())});
  }
}

void write_epochs_csv(const fs::path& path, const std::vector<EpochLog>& logs) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "epoch,train_loss,val_loss,val_iou,lr,seconds\n";
    out.precision(8);
    for (const auto& e : logs)
      out << e.epoch << ',' << e.train_loss << ',' << e.val_loss << ',' << e.val_iou << ',' << e.lr << ','
          << e.seconds << '\n';
  });
}

nlohmann::json logs_to_json(const std::vector<EpochLog>& logs) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& e : logs)
    a.push_back({{"epoch", e.epoch}, {"train_loss", e.train_loss}, {"val_loss", e.val_loss}, {"val_iou", e.val_iou},
                 {"lr", e.lr}, {"seconds", e.seconds}});
  return a;
}

std::vector<EpochLog> logs_from_json(const nlohmann::json& a) {
  std::vector<EpochLog> logs;
  for (const auto& e : a)
    logs.push_back({e.at("epoch").get<int>(), e.at("train_loss").get<double>(), e.at("val_loss").get<double>(),
                    e.at("val_iou").get<double>(), e.at("lr").get<double>(), e.at("seconds").get<double>()});
  return logs;
}

void save_optimizer(torch::optim::Optimizer& optim, const fs::path& path) {
  torch::serialize::OutputArchive archive;
  optim.save(archive);
  write_file_atomically(path, [&](std::ostream& out) { archive.save_to(out); });
}

void load_optimizer(torch::optim::Optimizer& optim, const fs::path& path, const torch::Device& device) {
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path.string(), device);
    optim.load(archive);
  } catch (const c10::Error& e) {
    throw InputError(path.string() + ": not this run's optimiser state (" + first_line(e) + ")");
  }
}

/// One training sample of a scan into the batch: a random block, a crop or a point sample of the
/// whole scan as the network takes them, turned and jittered.
void add_training_sample(BatchBuilder& builder, const ScanData& scan, const TrainOptions& opt, std::mt19937_64& rng) {
  Augmentation aug;
  if (opt.rotate) aug.yaw = std::uniform_real_distribution<float>(0.f, 2.f * std::numbers::pi_v<float>)(rng);
  aug.jitter = opt.jitter;
  if (opt.model.block > 0) {
    const Block b = random_block(scan, opt.model.block, rng);
    builder.add(scan, sample_from(b.members, opt.points, rng, scan.name, /*repeat=*/false), {}, aug, rng, b.origin());
  } else if (opt.model.voxel_input()) {
    // Voxel networks see every point of a crop (or scan), at most `points`, never repeated; a
    // crop keeps the sensor-frame coordinates, so its voxels are the whole scan's voxels.
    const float crop = opt.model.train_crop();
    const std::vector<std::int64_t>& pool = crop > 0 ? random_block(scan, crop, rng).members : scan.valid;
    builder.add(scan, sample_from(pool, opt.points, rng, scan.name, /*repeat=*/false), {}, aug, rng);
  } else {
    builder.add(scan, sample_points(scan, opt.points, rng), {}, aug, rng);
  }
}

/// Forward, loss, backward and update of one batch; returns the loss. The loss is BCE (paper
/// §6.1.2), plus Lovász-softmax for PTv3 as Pointcept trains it (`lovasz`).
double optimiser_step(SegmentationNet& model, torch::optim::Optimizer& optim, const BatchBuilder& builder,
                      const torch::Device& device, bool lovasz, Precision precision, ProcessGroup* group = nullptr) {
  torch::Tensor logits;
  {
    // The forward pass in the chosen precision; autograd runs the backward in the types it recorded.
    const PrecisionScope scope(precision);
    logits = model.forward(builder.batch().to(device)).to(torch::kFloat32);
  }
  const torch::Tensor truth = builder.truth().to(device);
  torch::Tensor loss = torch::binary_cross_entropy_with_logits(logits, truth);
  if (lovasz) {
    // Two-class cross-entropy is the BCE of the logit difference; Lovász-softmax on the two
    // class probabilities it implies.
    const torch::Tensor p1 = torch::sigmoid(logits);
    loss = loss + lovasz_softmax(torch::stack({1 - p1, p1}, 1), (truth > 0.5).to(torch::kInt64));
  }
  optim.zero_grad();
  loss.backward();
  if (group) group->average_gradients(model);  // every rank then takes the same step
  optim.step();
  return loss.item<double>();
}

/// The checks training (train_model) and its timed steps (time_train_steps, which pass `val` null
/// and their step count) share, in the order the user meets them: the scans, then the options a
/// training sample is drawn with. Options only training uses are checked there.
void check_training_input(const std::vector<ScanData>& train, const std::vector<ScanData>* val, const TrainOptions& opt,
                          const int* bench_steps = nullptr) {
  if (train.empty()) throw InputError("train: no training scan");
  if (val && val->empty()) throw InputError("train: no validation scan (use more scans or a larger --val-split)");
  for (const auto* set : {&train, val})
    if (set)
      for (const auto& s : *set)
        if (s.truth.empty()) throw InputError(s.name + ": no labels");
  if (bench_steps && *bench_steps < 1) throw InputError("--bench-steps: must be at least 1");
  if (opt.points < 1) throw InputError("--points: must be at least 1");
  if (!(opt.model.block >= 0) || !std::isfinite(opt.model.block)) throw InputError("--block: must be >= 0 (0 = whole scans)");
  if (opt.batch < 1) throw InputError("--batch: must be at least 1");
}

}  // namespace

std::vector<double> time_train_steps(const std::vector<ScanData>& train, const TrainOptions& opt, int steps) {
  check_training_input(train, nullptr, opt, &steps);
  const Precision precision = parse_precision(opt.precision);
  const torch::Device device = parse_device(opt.device);
  torch::manual_seed(opt.seed);
  auto net = make_model(opt.model);
  net->to(device);
  if (!opt.init_weights.empty()) load_weights(*net, opt.init_weights, device);
  NetOptimiser net_optim = make_optimiser(*net, opt);
  torch::optim::Optimizer& optim = net_optim.get();
  net->train();
  std::mt19937_64 rng(opt.seed * 1000003ull);
  std::size_t next = 0;
  std::vector<double> seconds;
  // Step 0 warms the allocator and the optimiser's state up and is not counted.
  for (int step = 0; step <= steps; ++step) {
    const auto t0 = std::chrono::steady_clock::now();
    BatchBuilder builder(opt.model.features, net->centred_input());
    for (int k = 0; k < opt.batch; ++k) add_training_sample(builder, train[next++ % train.size()], opt, rng);
    const double l = optimiser_step(*net, optim, builder, device, net_optim.transformer != nullptr, precision);
    if (!std::isfinite(l)) throw std::runtime_error("training diverged (non-finite loss) in a timed step");
    if (step > 0) seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return seconds;
}

namespace {

/// Scores of every point of a scan and the BCE loss over its valid points.
struct ScanEval {
  std::vector<float> score;
  double loss = 0;
};

ScanEval evaluate_scan(SegmentationNet& net, const ModelSpec& spec, const ScanData& scan, int points,
                       const torch::Device& device, Precision precision, std::uint64_t seed, int votes = 1) {
  ScanEval r;
  {
    const PrecisionScope scope(precision);
    r.score = predict_scan(net, spec, scan, points, device, seed, votes);
  }
  double loss = 0;
  for (std::int64_t i : scan.valid) {
    const double p = std::clamp(double(r.score[std::size_t(i)]), 1e-7, 1 - 1e-7);
    loss -= scan.truth[std::size_t(i)] > 0 ? std::log(p) : std::log(1 - p);
  }
  r.loss = loss / double(scan.valid.size());
  return r;
}

// What makes a resumed run the same run: the network and every setting that shapes the steps (the
// world size too: each step averages the batches of all ranks).
// Epochs, patience, the device and the votes of the final threshold choice may change between
// sessions (a longer or shorter run, another machine, thresholds on averaged scores).
nlohmann::json run_settings(const TrainOptions& o) {
  return {{"architecture", to_json(o.model)}, {"points", o.points},   {"batch", o.batch},
          {"samples_per_scan", o.samples_per_scan}, {"lr", o.lr},     {"weight_decay", o.weight_decay},
          {"seed", o.seed},     {"rotate", o.rotate}, {"jitter", o.jitter}, {"world_size", o.world_size}};
}

// A resumed run whose options differ from the interrupted one would train another network or
// another schedule on its weights without a word; refuse it, naming the first setting that differs.
void check_same_run(const nlohmann::json& saved, const TrainOptions& o, const fs::path& out_dir) {
  const nlohmann::json now = run_settings(o);
  for (const auto& [key, value] : now.items()) {
    if (!saved.contains(key) || saved[key] == value) continue;
    const std::string what = key == "architecture" ? "another architecture (--model, --features, --radius-scale, --voxel, --small, --block)"
                                                   : key + " " + saved[key].dump() + ", not " + value.dump();
    throw InputError("--resume: " + out_dir.filename().string() + " was started with " + what);
  }
}

// The state of the unfinished run in out_dir, checked against `o` (check_resumable).
nlohmann::json resumable_state(const TrainOptions& o, const fs::path& out_dir) {
  const fs::path state_path = out_dir / "train_state.json";
  if (!fs::exists(state_path) || !fs::exists(out_dir / "checkpoint.pt") || !fs::exists(out_dir / "optimizer.pt"))
    throw InputError("--resume: " + out_dir.filename().string() + " has no unfinished training to resume");
  nlohmann::json state;
  try {
    std::ifstream in(state_path);
    state = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(state_path.filename().string() + ": malformed training state: " + e.what());
  }
  // States written before the settings were recorded carry none: nothing to compare.
  if (state.contains("settings")) check_same_run(state["settings"], o, out_dir);
  return state;
}

std::vector<std::uint8_t> threshold_scores(const std::vector<float>& s, double t) {
  std::vector<std::uint8_t> pred(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) pred[i] = s[i] >= t ? 1 : 0;
  return pred;
}

// Every file of the unfinished run loads into the network and optimiser it continues, the best
// weights so far (model.pt) into a second copy: a corrupt file is refused before the first step,
// not after the epochs that follow it.
void load_resumed(SegmentationNet& net, torch::optim::Optimizer& optim, const TrainOptions& opt, const fs::path& out_dir,
                  const torch::Device& device) {
  load_weights(net, out_dir / "checkpoint.pt", device);
  load_optimizer(optim, out_dir / "optimizer.pt", device);
  const auto best = make_model_checked(opt.model, out_dir.string());
  load_weights(*best, out_dir / "model.pt", device);
}


// Thresholds and validation metrics of the best weights (best_path), loaded into `net`.
TrainSummary summarize_best_weights(SegmentationNet& net, const std::vector<ScanData>& val, const TrainOptions& opt,
                                    const fs::path& best_path, const std::vector<EpochLog>& logs,
                                    const EarlyStopping& stop, const torch::Device& device, Precision precision) {
  load_weights(net, best_path, device);
  net.eval();
  TrainSummary summary;
  summary.epochs = logs;
  summary.best_epoch = stop.best_epoch();
  summary.best_val_loss = stop.best();
  for (const auto& p : net.parameters()) summary.parameters += p.numel();
  std::vector<std::vector<float>> scores(val.size());
  std::vector<float> pooled_scores;
  std::vector<std::int8_t> pooled_truth;
  for (std::size_t v = 0; v < val.size(); ++v) {
    scores[v] = evaluate_scan(net, opt.model, val[v], opt.points, device, precision, opt.seed + v, opt.votes).score;
    for (std::int64_t i : val[v].valid) {
      pooled_scores.push_back(scores[v][std::size_t(i)]);
      pooled_truth.push_back(val[v].truth[std::size_t(i)]);
    }
  }
  summary.pr = threshold_max_f1(pooled_scores, pooled_truth);
  summary.roc = threshold_max_gmean(pooled_scores, pooled_truth);
  auto mean_metrics = [&](double t) {
    std::vector<Confusion> per;
    for (std::size_t v = 0; v < val.size(); ++v) per.push_back(confusion(val[v].truth, threshold_scores(scores[v], t)));
    return summarize(per).mean;
  };
  summary.val_at_half = mean_metrics(0.5);
  summary.val_at_pr = mean_metrics(summary.pr.threshold);
  summary.val_at_roc = mean_metrics(summary.roc.threshold);
  return summary;
}
// This rank's part of the epochs: all of them when alone.
ShardPlan shard_plan(const TrainOptions& o, std::size_t local_scans) {
  ShardPlan p;
  p.samples_per_scan = o.samples_per_scan;
  p.batch = o.batch;
  p.total_scans = local_scans;
  if (o.group) {
    p.world = o.group->size();
    p.rank = o.group->rank();
    p.total_scans = std::size_t(o.group->sum({double(local_scans)})[0]);
    if (shard_positions(p.total_scans, p.world, p.rank).size() != local_scans)
      throw std::logic_error("train: rank " + std::to_string(p.rank) + " holds another shard than its own");
  }
  return p;
}

}  // namespace

void check_resumable(const TrainOptions& options, const fs::path& out_dir) {
  resumable_state(options, out_dir);
  const auto net = make_model_checked(options.model, out_dir.string());
  NetOptimiser optim = make_optimiser(*net, options);
  load_resumed(*net, optim.get(), options, out_dir, torch::kCPU);
}

TrainSummary train_model(const std::vector<ScanData>& train, const std::vector<ScanData>& val,
                         const TrainOptions& opt, const fs::path& out_dir, const TrainCallbacks& cb) {
  const auto t_start = std::chrono::steady_clock::now();
  check_training_input(train, &val, opt);
  if (opt.votes < 1) throw InputError("--votes: must be at least 1");
  if (opt.samples_per_scan < 1) throw InputError("--samples-per-scan: must be at least 1");
  if (opt.epochs < 1) throw InputError("--epochs: must be at least 1");
  if (opt.batchnorm_scans < 0) throw InputError("--bn-scans: must be >= 0");
  if (!(opt.lr > 0)) throw InputError("--lr: must be positive");
  const Precision precision = parse_precision(opt.precision);
  const torch::Device device = parse_device(opt.device);
  fs::create_directories(out_dir);

  torch::manual_seed(opt.seed);
  auto net = make_model_checked(opt.model, out_dir.string());
  net->to(device);
  NetOptimiser net_optim = make_optimiser(*net, opt);
  const PointTransformerV3* transformer = net_optim.transformer;
  Ptv3Optimizer& ptv3_optim = net_optim.ptv3;
  torch::optim::Optimizer& optim = net_optim.get();
  ReduceLrOnPlateau plateau(opt.lr, opt.plateau);
  EarlyStopping stop(opt.early_stop);
  std::vector<EpochLog> logs;

  const fs::path ckpt = out_dir / "checkpoint.pt", optim_ckpt = out_dir / "optimizer.pt",
                 state_path = out_dir / "train_state.json", best_path = out_dir / "model.pt";
  if (!opt.init_weights.empty() && !opt.resume) load_weights(*net, opt.init_weights, device);
  if (opt.resume) {
    const nlohmann::json state = resumable_state(opt, out_dir);
    try {
      plateau.load_state(state.at("plateau"));
      stop.load_state(state.at("early_stopping"));
      logs = logs_from_json(state.at("epochs"));
    } catch (const nlohmann::json::exception& e) {
      throw InputError(state_path.filename().string() + ": malformed training state: " + e.what());
    }
    load_resumed(*net, optim, opt, out_dir, device);
  }

  SegmentationNet& model = *net;
  ProcessGroup* group = opt.group;
  if (group) group->broadcast_state(*net);  // one set of weights, whatever each rank loaded
  const ShardPlan plan = shard_plan(opt, train.size());
  const std::size_t steps = plan_epoch(plan, opt.seed, 1).steps;
  const OneCycleSchedule one_cycle(std::int64_t(steps) * opt.epochs, {});
  for (int epoch = int(logs.size()) + 1; epoch <= opt.epochs && !stop.should_stop(); ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!transformer) set_lr(optim, plateau.lr());
    // PTv3 draws in its forward pass (DropPath, the order shuffle): a generator seeded per epoch
    // makes a resumed run draw what the uninterrupted one drew.
    if (transformer) torch::manual_seed(opt.seed * 1000003ull + std::uint64_t(epoch) + 7919ull * std::uint64_t(plan.rank));
    net->train();
    // Each scan appears samples_per_scan times, anywhere in the epoch; each draw has its own generator.
    const EpochDraws draws = plan_epoch(plan, opt.seed, epoch);
    double loss_sum = 0;
    std::size_t loss_count = 0;
    for (std::size_t step = 0; step < steps; ++step) {
      BatchBuilder builder(opt.model.features, net->centred_input());
      for (std::size_t k = step * std::size_t(opt.batch); k < std::min(draws.draws.size(), (step + 1) * std::size_t(opt.batch)); ++k) {
        std::mt19937_64 rng(draws.draws[k].seed);
        add_training_sample(builder, train[draws.draws[k].scan], opt, rng);
      }
      if (transformer)
        set_one_cycle(*ptv3_optim.optim, ptv3_optim.peak, one_cycle, std::int64_t(epoch - 1) * std::int64_t(steps) + std::int64_t(step));
      const double l = optimiser_step(model, optim, builder, device, transformer != nullptr, precision, group);
      if (!std::isfinite(l)) throw std::runtime_error("training diverged (non-finite loss) in epoch " + std::to_string(epoch));
      loss_sum += l;
      ++loss_count;
      if (cb.on_step) cb.on_step(epoch, int(step + 1), int(steps), loss_sum / double(loss_count));
    }

    if (opt.model.voxel_input()) recompute_batchnorm_stats(model, opt.model, train, opt.batchnorm_scans, device, precision);
    if (group) group->average_buffers(*net);  // the ranks' BatchNorm statistics, so all validate alike
    net->eval();
    // A group's ranks score every world-th validation scan each and add up.
    double val_loss = 0, val_iou = 0;
    for (std::size_t v = std::size_t(plan.rank); v < val.size(); v += std::size_t(plan.world)) {
      const ScanEval e = evaluate_scan(model, opt.model, val[v], opt.points, device, precision, opt.seed + v);
      val_loss += e.loss;
      val_iou += metrics(confusion(val[v].truth, threshold_scores(e.score, 0.5))).iou;
    }
    if (group) {
      const std::vector<double> sums = group->sum({val_loss, val_iou, loss_sum, double(loss_count)});
      val_loss = sums[0], val_iou = sums[1], loss_sum = sums[2], loss_count = std::size_t(sums[3]);
    }
    val_loss /= double(val.size());
    val_iou /= double(val.size());

    const double lr_now = transformer ? optim.param_groups()[0].options().get_lr() : plateau.lr();
    EpochLog log{epoch, loss_sum / double(std::max<std::size_t>(loss_count, 1)), val_loss, val_iou, lr_now, 0};
    if (stop.step(val_loss)) save_weights(*net, best_path);
    plateau.step(val_loss);
    log.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    logs.push_back(log);
    write_epochs_csv(out_dir / "epochs.csv", logs);
    save_weights(*net, ckpt);
    save_optimizer(optim, optim_ckpt);
    const nlohmann::json state{{"plateau", plateau.state()}, {"early_stopping", stop.state()}, {"epochs", logs_to_json(logs)},
                               {"settings", run_settings(opt)}};
    write_file_atomically(state_path, [&](std::ostream& out) { out << state.dump(2) << '\n'; });
    if (cb.on_epoch) cb.on_epoch(log);
  }

  if (group && group->rank() > 0) {
    for (const auto& p : {ckpt, optim_ckpt, state_path}) fs::remove(p);
    return {};  // rank 0 chooses the thresholds and writes the model
  }
  TrainSummary summary = summarize_best_weights(*net, val, opt, best_path, logs, stop, device, precision);
  for (const auto& p : {ckpt, optim_ckpt, state_path}) fs::remove(p);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return summary;
}

TrainSummary summarize_unfinished(const std::vector<ScanData>& val, const TrainOptions& opt, const fs::path& out_dir,
                                  const fs::path& weights) {
  const auto t_start = std::chrono::steady_clock::now();
  if (val.empty()) throw InputError("train: no validation scan (use more scans or a larger --val-split)");
  const nlohmann::json state = resumable_state(opt, out_dir);
  EarlyStopping stop(opt.early_stop);
  std::vector<EpochLog> logs;
  try {
    stop.load_state(state.at("early_stopping"));
    logs = logs_from_json(state.at("epochs"));
  } catch (const nlohmann::json::exception& e) {
    throw InputError((out_dir / "train_state.json").string() + ": malformed training state: " + e.what());
  }
  const torch::Device device = parse_device(opt.device);
  const auto net = make_model_checked(opt.model, out_dir.string());
  TrainSummary summary =
      summarize_best_weights(*net, val, opt, weights, logs, stop, device, parse_precision(opt.precision));
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return summary;
}

}  // namespace trussseg::learn
