// trussseg evaluate: runs a method over a labelled dataset and reports the paper's metrics.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "data_dirs.hpp"
#include "methods.hpp"
#include "progress.hpp"
#include "report_files.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/eval/report.hpp"
#include "trussseg/io/cloud_checks.hpp"
#include "trussseg/io/pcd.hpp"

namespace trussseg::cli {
namespace {

struct EvaluateOptions {
  MethodOptions method;
  std::vector<std::string> data;  ///< one or more directories, scored as one set
  std::vector<std::string> out;   ///< -o: reports, .json and/or .csv
  std::string json, csv, label_field = "label";
  std::size_t limit = 0;
  std::string shard;  ///< "i/n": every n-th cloud from the i-th (empty: all)
  bool per_cloud = false;
};

void print_report(const EvaluationReport& r, bool per_cloud) {
  if (per_cloud) {
    std::printf("%-24s %9s %9s %9s %9s %10s\n", "cloud", "precision", "recall", "f1", "iou", "ms");
    for (const auto& c : r.clouds) {
      // Several directories: the directory's own name tells clouds of the same file name apart.
      std::filesystem::path dir(r.data[c.set]);
      if (dir.filename().empty()) dir = dir.parent_path();  // "worlds/s1/"
      const std::string name = r.data.size() == 1 ? c.file : (dir.filename() / c.file).string();
      std::printf("%-24s %9.4f %9.4f %9.4f %9.4f %10.2f\n", name.c_str(), c.metrics.precision, c.metrics.recall,
                  c.metrics.f1, c.metrics.iou, c.latency_ms);
    }
  }
  const auto& m = r.summary.mean;
  const auto& p = r.summary.pooled;
  if (r.data.size() == 1) {
    std::printf("%s on %s (%zu clouds)\n", r.variant.c_str(), r.data.front().c_str(), r.clouds.size());
  } else {
    std::printf("%s on %zu directories (%zu clouds)\n", r.variant.c_str(), r.data.size(), r.clouds.size());
    std::printf("%-32s %7s %9s %11s\n", "directory", "clouds", "mean iou", "pooled iou");
    for (std::size_t s = 0; s < r.data.size(); ++s)
      std::printf("%-32s %7zu %9.4f %11.4f\n", r.data[s].c_str(), r.sets[s].per_cloud.size(), r.sets[s].mean.iou,
                  r.sets[s].pooled.iou);
  }
  std::printf("%-8s %9s %9s %9s %9s\n", "", "precision", "recall", "f1", "iou");
  std::printf("%-8s %9.4f %9.4f %9.4f %9.4f\n", "mean", m.precision, m.recall, m.f1, m.iou);
  std::printf("%-8s %9.4f %9.4f %9.4f %9.4f\n", "pooled", p.precision, p.recall, p.f1, p.iou);
  std::printf("latency ms: mean %.2f  median %.2f  p95 %.2f   peak RSS %.1f MB\n", r.latency.mean, r.latency.median,
              r.latency.p95, r.peak_rss_mb);
}

struct ListedCloud {
  std::size_t set = 0, index = 0;  ///< its directory; its position among all the clouds
  std::filesystem::path file;
};

// The clouds to score: each directory's PCD files in name order, the first `limit` of each (0 = all),
// those of `shard` alone (every shard.count-th from shard.index; shard.clouds is set to the count of
// all). A directory given twice would count its clouds twice, so it is refused.
std::vector<ListedCloud> list_clouds(const EvaluateOptions& o, Shard& shard) {
  std::vector<ListedCloud> clouds;
  auto per_dir = list_data_dirs(o.data);
  std::size_t index = 0;
  for (std::size_t s = 0; s < per_dir.size(); ++s) {
    auto& files = per_dir[s];
    if (o.limit > 0 && files.size() > o.limit) files.resize(o.limit);
    for (auto& f : files)
      if (index++ % shard.count == shard.index) clouds.push_back({s, index - 1, std::move(f)});
  }
  shard.clouds = index;
  if (clouds.empty() && shard.count > 1)
    throw InputError("--shard " + std::to_string(shard.index) + "/" + std::to_string(shard.count) + ": no cloud in it (" +
                     std::to_string(index) + " clouds in all)");
  return clouds;
}

// `{threshold}` in -o's file names: each threshold's report goes to its own file, named by the
// threshold as given (pr, roc, 0.5). Required with several thresholds, so that none overwrites another.
constexpr std::string_view kThresholdPlaceholder = "{threshold}";

std::string output_path(const std::string& templ, const std::string& threshold) {
  std::string path = templ;
  for (std::size_t at = path.find(kThresholdPlaceholder); at != std::string::npos;
       at = path.find(kThresholdPlaceholder, at + threshold.size()))
    path.replace(at, kThresholdPlaceholder.size(), threshold);
  return path;
}

void run(const EvaluateOptions& o) {
  // Several thresholds: one inference pass, one full report per threshold from its scores.
  MethodOptions method = o.method;
  const std::vector<std::string> thresholds = evaluate_thresholds(method);
  const bool several = thresholds.size() > 1;
  if (several)
    for (const auto* path : {&o.json, &o.csv})
      if (!path->empty() && path->find(kThresholdPlaceholder) == std::string::npos)
        throw InputError("-o " + *path +
                         ": several thresholds need {threshold} in the file name, one file per threshold");
  Shard shard;
  if (!o.shard.empty()) std::tie(shard.index, shard.count) = parse_shard_option(o.shard);
  const auto files = list_clouds(o, shard);
  const CloudSegmenter segment = make_segmenter(method);

  std::vector<EvaluationReport> reports(thresholds.size());
  for (std::size_t k = 0; k < reports.size(); ++k) {
    reports[k].method = method.method;
    // One threshold: the variant as it always was; several: each report says which it is.
    reports[k].variant = method_variant(method) + (several ? ":threshold=" + thresholds[k] : "");
    reports[k].data = o.data;
    reports[k].shard = shard;
  }
  Progress progress("evaluate", "clouds");  // on stderr: the table and reports stay on stdout
  std::size_t done = 0;
  for (const auto& [set, index, f] : files) {
    const PointCloud cloud = read_pcd(f);
    require_valid_points(cloud, f.string());
    const auto truth = structure_truth_of(cloud, o.label_field, f.string());

    const auto start = std::chrono::steady_clock::now();
    const CloudDecision decision = segment(cloud);
    const auto stop = std::chrono::steady_clock::now();
    if (decision.more_pred.size() != thresholds.size() - 1)
      throw std::logic_error("evaluate: the segmenter decided " + std::to_string(decision.more_pred.size() + 1) +
                             " thresholds, " + std::to_string(thresholds.size()) + " asked for");

    CloudEvaluation e;
    e.file = f.filename().string();
    e.set = set;
    e.index = index;
    e.points = cloud.size();
    for (auto t : truth) e.valid += t >= 0;
    e.latency_ms = std::chrono::duration<double, std::milli>(stop - start).count();  // the one pass's
    for (std::size_t k = 0; k < reports.size(); ++k) {
      e.counts = confusion(truth, k == 0 ? decision.pred : decision.more_pred[k - 1]);
      reports[k].clouds.push_back(e);
    }
    progress(++done, files.size(), 0);
  }
  const double rss = peak_rss_mb();
  for (std::size_t k = 0; k < reports.size(); ++k) {
    EvaluationReport& report = reports[k];
    finalize(report);
    report.peak_rss_mb = rss;
    write_report_files(report, output_path(o.json, thresholds[k]), output_path(o.csv, thresholds[k]));
  }
  for (std::size_t k = 0; k < reports.size(); ++k) {
    if (several) std::printf("%sthreshold %s\n", k ? "\n" : "", thresholds[k].c_str());
    print_report(reports[k], o.per_cloud);
  }
}

}  // namespace

void add_evaluate_command(CLI::App& app) {
  auto options = std::make_shared<EvaluateOptions>();
  auto* cmd = app.add_subcommand(
      "evaluate", "Evaluate a method on a labelled dataset: precision, recall, F1, IoU, latency, memory");
  add_method_options(*cmd, options->method);
  cmd->add_option("--data", options->data,
                  "directories of labelled PCD files (several: one set, e.g. the worlds of a split; the mean and "
                  "pooled metrics are over all their clouds, the JSON's `sets` has each directory's)")
      ->required();
  cmd->add_option("-o,--out", options->out,
                  "write the report to FILE.json (JSON) and/or FILE.csv (one row per cloud); {threshold} in the "
                  "name: the threshold (required with several)");
  cmd->add_option("--json", options->json)->group("");  // former spellings of -o FILE.json, FILE.csv
  cmd->add_option("--csv", options->csv)->group("");
  cmd->add_option("--label-field", options->label_field, "ground-truth field (structure = value > 0)")
      ->capture_default_str();
  cmd->add_option("--limit", options->limit, "evaluate only the first N clouds of each directory (0 = all)");
  cmd->add_option("--shard", options->shard,
                  "I/N: score every N-th cloud from the I-th (0-based) of the whole list; `report merge` joins "
                  "the N reports into the unsharded one");
  cmd->add_flag("--per-cloud", options->per_cloud, "print a row per cloud");
  cmd->callback([options] {
    route_outputs(options->out, {{".json", &options->json}, {".csv", &options->csv}});
    run(*options);
  });
}

}  // namespace trussseg::cli
