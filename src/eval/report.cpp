#include "trussseg/eval/report.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <string>

#include "trussseg/core/error.hpp"

namespace trussseg {

LatencyStats summarize_latency(std::vector<double> samples) {
  LatencyStats s;
  if (samples.empty()) return s;
  std::sort(samples.begin(), samples.end());
  const std::size_t n = samples.size();
  s.mean = std::accumulate(samples.begin(), samples.end(), 0.0) / double(n);
  s.median = n % 2 ? samples[n / 2] : 0.5 * (samples[n / 2 - 1] + samples[n / 2]);
  // Nearest-rank percentile: the smallest sample with at least 95 % of the samples at or below it.
  const std::size_t rank = static_cast<std::size_t>(std::ceil(0.95 * double(n)));
  s.p95 = samples[std::max<std::size_t>(rank, 1) - 1];
  s.max = samples.back();
  return s;
}

void finalize(EvaluationReport& report) {
  std::vector<Confusion> counts;
  std::vector<std::vector<Confusion>> per_set(report.data.size());
  std::vector<double> latencies;
  for (auto& c : report.clouds) {
    if (c.set >= per_set.size())
      throw InputError(c.file + ": set " + std::to_string(c.set) + " is not one of the report's " +
                       std::to_string(per_set.size()) + " directories");
    c.metrics = metrics(c.counts);
    counts.push_back(c.counts);
    per_set[c.set].push_back(c.counts);
    latencies.push_back(c.latency_ms);
  }
  report.summary = summarize(counts);
  report.sets.assign(per_set.size(), DatasetMetrics{});
  for (std::size_t s = 0; s < per_set.size(); ++s)
    if (!per_set[s].empty()) report.sets[s] = summarize(per_set[s]);
  report.latency = summarize_latency(std::move(latencies));
}

namespace {
nlohmann::json metrics_json(const Metrics& m) {
  return {{"precision", m.precision}, {"recall", m.recall}, {"f1", m.f1}, {"iou", m.iou}};
}

// RFC 4180: a field holding a comma, quote or line break is quoted, its quotes doubled (directory
// and file names are the only free text of the CSV).
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char ch : text) quoted += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return quoted + "\"";
}

nlohmann::json pooled_json(const DatasetMetrics& d) {
  nlohmann::json pooled = metrics_json(d.pooled);
  pooled["tp"] = d.pooled_counts.tp;
  pooled["fp"] = d.pooled_counts.fp;
  pooled["tn"] = d.pooled_counts.tn;
  pooled["fn"] = d.pooled_counts.fn;
  return pooled;
}
}  // namespace

nlohmann::json to_json(const EvaluationReport& r) {
  nlohmann::json clouds = nlohmann::json::array();
  for (const auto& c : r.clouds) {
    nlohmann::json j = metrics_json(c.metrics);
    j["file"] = c.file;
    j["points"] = c.points;
    j["valid"] = c.valid;
    j["tp"] = c.counts.tp;
    j["fp"] = c.counts.fp;
    j["tn"] = c.counts.tn;
    j["fn"] = c.counts.fn;
    j["latency_ms"] = c.latency_ms;
    j["set"] = c.set;
    if (r.shard.count > 1) j["index"] = c.index;
    clouds.push_back(std::move(j));
  }
  nlohmann::json sets = nlohmann::json::array();
  for (std::size_t s = 0; s < r.sets.size() && s < r.data.size(); ++s)
    sets.push_back({{"data", r.data[s]},
                    {"clouds", r.sets[s].per_cloud.size()},
                    {"mean", metrics_json(r.sets[s].mean)},
                    {"pooled", pooled_json(r.sets[s])}});
  nlohmann::json j = {{"method", r.method},
          {"variant", r.variant},
          {"data", r.data},
          {"clouds", std::move(clouds)},
          {"mean", metrics_json(r.summary.mean)},
          {"pooled", pooled_json(r.summary)},
          {"sets", std::move(sets)},
          {"latency_ms",
           {{"mean", r.latency.mean}, {"median", r.latency.median}, {"p95", r.latency.p95}, {"max", r.latency.max}}},
          {"peak_rss_mb", r.peak_rss_mb}};
  if (r.shard.count > 1) j["shard"] = {{"index", r.shard.index}, {"count", r.shard.count}, {"clouds", r.shard.clouds}};
  return j;
}

std::string to_csv(const EvaluationReport& r) {
  std::ostringstream out;
  out.precision(9);
  out << "file,points,valid,tp,fp,tn,fn,precision,recall,f1,iou,latency_ms,data\n";
  for (const auto& c : r.clouds) {
    out << csv_field(c.file) << ',' << c.points << ',' << c.valid << ',' << c.counts.tp << ',' << c.counts.fp << ','
        << c.counts.tn << ',' << c.counts.fn << ',' << c.metrics.precision << ',' << c.metrics.recall << ','
        << c.metrics.f1 << ',' << c.metrics.iou << ',' << c.latency_ms << ','
        << csv_field(c.set < r.data.size() ? r.data[c.set] : std::string()) << '\n';
  }
  return out.str();
}

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;  // Linux reports kilobytes
}

}  // namespace trussseg
