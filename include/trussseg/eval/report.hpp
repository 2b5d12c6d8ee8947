#pragma once
// The result of evaluating one method on a dataset: per-cloud counts and metrics, their mean and
// pooled totals, latency statistics and peak memory. One JSON/CSV schema for every method, so the
// analytical and learned methods are compared with the same code. A report may cover several
// dataset directories (one per simulated world of an evaluation split, docs/guide/evaluation.md): its
// mean and pooled metrics are over all their clouds, and each directory has its own as well.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "trussseg/eval/metrics.hpp"

namespace trussseg {

struct CloudEvaluation {
  std::string file;           ///< file name relative to its dataset directory
  std::size_t set = 0;        ///< index of that directory in EvaluationReport::data
  std::size_t points = 0;     ///< all points (organized: width * height)
  std::size_t valid = 0;      ///< points with finite x, y, z
  Confusion counts;
  Metrics metrics;
  double latency_ms = 0;      ///< segmentation alone, file I/O excluded
  std::size_t index = 0;      ///< position in the unsharded run's cloud list (all directories)
};

struct LatencyStats {
  double mean = 0, median = 0, p95 = 0, max = 0;
};
/// Mean, median and 95th percentile (nearest-rank) of the samples; zeros when empty.
LatencyStats summarize_latency(std::vector<double> samples_ms);

/// Part `index` of `count` of an evaluation that is spread over processes or machines: the clouds
/// whose position in the whole list is index modulo count (worlds interleave, so shards are alike).
struct Shard {
  std::size_t index = 0, count = 1;  ///< count 1: the whole evaluation
  std::size_t clouds = 0;            ///< clouds of the whole evaluation (a shard's: so a merge knows all came)
};

struct EvaluationReport {
  std::string method;       ///< "analytical" or "learned"
  std::string variant;      ///< analytical mode or model directory
  std::vector<std::string> data;  ///< dataset directories as given, in order
  std::vector<CloudEvaluation> clouds;
  DatasetMetrics summary;         ///< over every cloud of every directory
  std::vector<DatasetMetrics> sets;  ///< one per directory of `data` (a directory without clouds: zeros)
  LatencyStats latency;
  double peak_rss_mb = 0;
  Shard shard;  ///< which part of the evaluation this report holds
};

/// Fills summary, sets and latency from clouds. Throws InputError when there is no cloud or a
/// cloud's set is not an index into data.
void finalize(EvaluationReport& report);

/// Keys: method, variant, data[] (directories), clouds[] (each with `set`, the index of its directory),
/// mean{precision,recall,f1,iou}, pooled{tp,fp,tn,fn,precision,recall,f1,iou},
/// sets[]{data,clouds,mean,pooled} (per directory), latency_ms{mean,median,p95,max}, peak_rss_mb;
/// a shard's report (shard.count > 1) also shard{index,count,clouds} and each cloud's `index`.
nlohmann::json to_json(const EvaluationReport& report);
/// One row per cloud: file,points,valid,tp,fp,tn,fn,precision,recall,f1,iou,latency_ms,data
/// (data: the cloud's directory as given).
std::string to_csv(const EvaluationReport& report);

/// Peak resident set size of this process so far (MB), from getrusage.
double peak_rss_mb();

}  // namespace trussseg
