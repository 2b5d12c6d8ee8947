#!/usr/bin/env bash
# Builds a libFuzzer target with clang-14 into build-fuzz/ and fuzzes it for a bounded time
# (default 600 s). Usage: bash fuzz/run.sh [SECONDS] [TARGET]
#   TARGET: fuzz_pcd (default; the PCD parser), fuzz_analytical (structured clouds through the
#   analytical segmenter), fuzz_config (YAML through the method, scene and sensor parsers),
#   fuzz_model (model.json / run.json architectures), fuzz_cloud2 (PointCloud2 conversion of the node).
# The committed seeds (fuzz/corpus/ for fuzz_pcd, fuzz/corpus_TARGET/ for the others) are
# read, new inputs go to build-fuzz/corpus-TARGET/, and any finding is saved as
# build-fuzz/TARGET-crash-* (or -timeout-*, -oom-*); reproduce with build-fuzz/fuzz/TARGET FILE.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-600}"
target="${2:-fuzz_pcd}"
jobs="${TRUSSSEG_JOBS:-$(nproc)}"

case "$target" in
  fuzz_pcd) seeds=fuzz/corpus; extra=(-max_len=8192 -timeout=10 -dict=fuzz/pcd.dict) ;;
  # 120 s per input (wall clock, with room for a loaded shared machine): a linear pass over the largest
  # decoded cloud (40 000 points) takes about a second under the sanitizers, a quadratic one on
  # 40 000 identical points minutes.
  fuzz_analytical) seeds=fuzz/corpus_analytical; extra=(-max_len=4096 -timeout=120 -report_slow_units=20) ;;
  fuzz_config) seeds=fuzz/corpus_config; extra=(-max_len=4096 -timeout=120 -report_slow_units=20) ;;
  fuzz_model) seeds=fuzz/corpus_model; extra=(-max_len=4096 -timeout=20 -dict=fuzz/model.dict) ;;
  fuzz_cloud2) seeds=fuzz/corpus_cloud2; extra=(-max_len=8192 -timeout=20) ;;
  *) echo "fuzz/run.sh: unknown target '$target' (fuzz_pcd, fuzz_analytical, fuzz_config, fuzz_model, fuzz_cloud2)" >&2
     exit 2 ;;
esac

CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DTRUSSSEG_BUILD_FUZZ=ON -DTRUSSSEG_BUILD_TESTS=OFF -DTRUSSSEG_BUILD_BENCH=OFF -DTRUSSSEG_WITH_TORCH=OFF >/dev/null
cmake --build build-fuzz -j "$jobs" --target "$target"

mkdir -p "build-fuzz/corpus-$target"
log="build-fuzz/$target.log"
start=$(date +%s)
status=0
# rss_limit catches allocations driven by a lying header; max_len keeps executions fast. The
# analytical target limits TBB to one thread itself, so a run is one job on one core.
ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=0 UBSAN_OPTIONS=print_stacktrace=1 \
  "build-fuzz/fuzz/$target" -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=1024 \
  "${extra[@]}" -artifact_prefix="build-fuzz/$target-" -print_final_stats=1 \
  "build-fuzz/corpus-$target" "$seeds" 2>&1 | tee "$log" | grep -vE '^#[0-9]+\s+(NEW|REDUCE|pulse)' || status=$?
end=$(date +%s)
echo "last status: $(grep -E '^#[0-9]+' "$log" | tail -1)"
echo "$target ran for $((end - start)) s (asked for $seconds s); log in $log"
if ls build-fuzz/"$target"-crash-* build-fuzz/"$target"-leak-* build-fuzz/"$target"-oom-* build-fuzz/"$target"-timeout-* >/dev/null 2>&1; then
  echo "FINDINGS:"
  ls build-fuzz/"$target"-crash-* build-fuzz/"$target"-leak-* build-fuzz/"$target"-oom-* build-fuzz/"$target"-timeout-* 2>/dev/null
  exit 1
fi
exit "$status"
