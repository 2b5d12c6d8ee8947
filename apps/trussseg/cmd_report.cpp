// `trussseg report merge A.json B.json ... -o all.json`: the reports of `evaluate --shard i/n` joined
// into the report of the whole evaluation (eval/report_merge.hpp).
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "report_files.hpp"
#include "trussseg/core/error.hpp"
#include "trussseg/eval/report_merge.hpp"

namespace trussseg::cli {
namespace {

struct MergeOptions {
  std::vector<std::string> reports;
  std::vector<std::string> out;  ///< -o: .json and/or .csv
};

EvaluationReport read_report(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file + ": cannot read");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file + ": not JSON (" + e.what() + ")");
  }
  return report_from_json(j, file);
}

void merge(const MergeOptions& o) {
  std::string json, csv;
  route_outputs(o.out, {{".json", &json}, {".csv", &csv}});
  std::vector<EvaluationReport> parts;
  for (const auto& f : o.reports) parts.push_back(read_report(f));
  const EvaluationReport whole = merge_shards(std::move(parts), o.reports);
  write_report_files(whole, json, csv);
  std::printf("%s: %zu shards, %zu clouds: mean iou %.4f, pooled iou %.4f\n", whole.variant.c_str(), o.reports.size(),
              whole.clouds.size(), whole.summary.mean.iou, whole.summary.pooled.iou);
}

}  // namespace

void add_report_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("report", "Work on evaluation reports");
  cmd->require_subcommand(1);
  auto options = std::make_shared<MergeOptions>();
  auto* m = cmd->add_subcommand("merge", "Join the reports of `evaluate --shard I/N` (all N, any order) into the "
                                         "report of the whole evaluation");
  m->add_option("reports", options->reports, "the shards' JSON reports")->required();
  m->add_option("-o,--out", options->out, "write the merged report to FILE.json and/or FILE.csv")->required();
  m->callback([options] { merge(*options); });
}

}  // namespace trussseg::cli
