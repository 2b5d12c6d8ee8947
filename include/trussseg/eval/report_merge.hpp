#pragma once
// Sharded evaluation: `evaluate --shard i/n` scores every n-th cloud of a dataset, and the n shard
// reports merge into the report one unsharded run writes (same clouds in the same order, hence the
// same mean and pooled metrics bit for bit; the latency statistics are those of the shards' clouds).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "trussseg/eval/report.hpp"

namespace trussseg {

/// The report that to_json wrote: clouds with their counts, latencies and shard positions; the
/// metrics are recomputed by finalize. Throws InputError naming `source` when a key is missing or
/// has the wrong type.
EvaluationReport report_from_json(const nlohmann::json& json, const std::string& source);

/// The whole evaluation from its shards, in any order: every shard 0..n-1 of one evaluation (same
/// method, variant and directories) exactly once, the clouds in their unsharded order, finalized;
/// peak_rss_mb the largest shard's. Throws InputError naming the file (`sources[k]` for parts[k])
/// of a shard that is missing, repeated, of another evaluation or not a shard at all.
EvaluationReport merge_shards(std::vector<EvaluationReport> parts, const std::vector<std::string>& sources);

}  // namespace trussseg
