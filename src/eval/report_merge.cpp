#include "trussseg/eval/report_merge.hpp"

#include <algorithm>

#include "trussseg/core/error.hpp"

namespace trussseg {

namespace {

CloudEvaluation cloud_from_json(const nlohmann::json& j) {
  CloudEvaluation c;
  c.file = j.at("file").get<std::string>();
  c.set = j.at("set").get<std::size_t>();
  c.points = j.at("points").get<std::size_t>();
  c.valid = j.at("valid").get<std::size_t>();
  c.counts = {j.at("tp").get<std::uint64_t>(), j.at("fp").get<std::uint64_t>(), j.at("tn").get<std::uint64_t>(),
              j.at("fn").get<std::uint64_t>()};
  c.latency_ms = j.at("latency_ms").get<double>();
  c.index = j.value("index", std::size_t(0));
  return c;
}

std::string shard_name(const Shard& s) { return std::to_string(s.index) + "/" + std::to_string(s.count); }

// A part that does not belong with the first: another evaluation, or no shard of this one.
void check_same_evaluation(const EvaluationReport& first, const EvaluationReport& part, std::size_t parts,
                           const std::string& source) {
  if (part.shard.count < 2) throw InputError(source + ": not a shard (written without evaluate --shard)");
  if (part.shard.count != first.shard.count || part.shard.count != parts)
    throw InputError(source + ": shard " + shard_name(part.shard) + ", but " + std::to_string(parts) +
                     " reports to merge");
  if (part.shard.clouds != first.shard.clouds)
    throw InputError(source + ": a shard of an evaluation of " + std::to_string(part.shard.clouds) + " clouds, not " +
                     std::to_string(first.shard.clouds));
  if (part.method != first.method || part.variant != first.variant || part.data != first.data)
    throw InputError(source + ": a shard of another evaluation (method, variant or --data differ)");
}

}  // namespace

EvaluationReport report_from_json(const nlohmann::json& j, const std::string& source) {
  try {
    EvaluationReport r;
    r.method = j.at("method").get<std::string>();
    r.variant = j.at("variant").get<std::string>();
    r.data = j.at("data").get<std::vector<std::string>>();
    for (const auto& c : j.at("clouds")) r.clouds.push_back(cloud_from_json(c));
    r.peak_rss_mb = j.at("peak_rss_mb").get<double>();
    if (j.contains("shard")) {
      const auto& s = j["shard"];
      r.shard = {s.at("index").get<std::size_t>(), s.at("count").get<std::size_t>(), s.at("clouds").get<std::size_t>()};
    }
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": not an evaluation report (" + e.what() + ")");
  }
}

EvaluationReport merge_shards(std::vector<EvaluationReport> parts, const std::vector<std::string>& sources) {
  if (parts.empty() || parts.size() != sources.size()) throw InputError("report merge: no report to merge");
  std::vector<std::string> seen(parts.size());  // the file of each shard index
  EvaluationReport whole = parts.front();
  whole.clouds.clear();
  whole.shard = {};
  for (std::size_t k = 0; k < parts.size(); ++k) {
    auto& part = parts[k];
    check_same_evaluation(parts.front(), part, parts.size(), sources[k]);
    if (part.shard.index >= part.shard.count) throw InputError(sources[k] + ": shard " + shard_name(part.shard) + " out of range");
    if (!seen[part.shard.index].empty())
      throw InputError(sources[k] + ": shard " + shard_name(part.shard) + " again (also " + seen[part.shard.index] + ")");
    seen[part.shard.index] = sources[k];
    for (auto& c : part.clouds) {
      if (c.index % part.shard.count != part.shard.index)
        throw InputError(sources[k] + ": cloud " + std::to_string(c.index) + " is not one of shard " + shard_name(part.shard));
      whole.clouds.push_back(std::move(c));
    }
    whole.peak_rss_mb = std::max(whole.peak_rss_mb, part.peak_rss_mb);
  }
  // The unsharded order, so that the mean is summed as the unsharded run sums it.
  std::sort(whole.clouds.begin(), whole.clouds.end(), [](const auto& a, const auto& b) { return a.index < b.index; });
  const std::size_t total = parts.front().shard.clouds;
  if (whole.clouds.size() != total)
    throw InputError("report merge: the shards hold " + std::to_string(whole.clouds.size()) + " clouds, the evaluation " +
                     std::to_string(total));
  for (std::size_t i = 0; i < total; ++i)
    if (whole.clouds[i].index != i)
      throw InputError("report merge: cloud " + std::to_string(i) + " is in no shard, another in two");
  finalize(whole);
  return whole;
}

}  // namespace trussseg
