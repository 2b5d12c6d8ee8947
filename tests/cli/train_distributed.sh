#!/usr/bin/env bash
# train --world-size/--rank/--master on loopback: a rank killed mid-run (rank 1, or rank 0 that holds
# the store) stops the others within a bounded time with one line and exit 2, rank 0's last checkpoint resumes with the whole group
# (--nproc 2 --resume) to the end; a group that never forms, options that differ between ranks and
# bad group options are refused with one line. The weights of a group against one process:
# tests/learn/test_distributed.cpp. Run as: bash train_distributed.sh TRUSSSEG SRCDIR
set -u
T="$1"
. "$(dirname "$0")/lib/common.sh"
py=/usr/bin/python3
tiny_sensor "$dir/tiny.yaml"
check sim "$T" simulate --scene ortho-test --sensor "$dir/tiny.yaml" --seed 3 --count 5 --out "$dir/data"
# --resume keeps the run's own --block and --points (run.json): `again` is the command without them.
again=(train --model pointnet --features V --batch 2 --threads 1 --early-stop 1000 --data "$dir/data")
train=("${again[@]}" --block 0 --points 128)

free_port() { $py -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }

# lose_rank OUT VICTIM: ranks 0 and 1 of a 60-epoch run into OUT, by hand (rank R's stderr in
# $dir/rankR.err); VICTIM is killed (-9) once OUT has its first checkpoint, and the other rank must
# stop on its own, at its next all-reduce (a dead peer closes its sockets), far sooner than
# --dist-timeout. Sets rc (the survivor's exit code) and took (its seconds after the kill).
lose_rank() {
  local out="$1" victim="$2" at pids=()
  at="127.0.0.1:$(free_port)"
  for r in 0 1; do
    "$T" "${train[@]}" --epochs 60 -o "$out" --world-size 2 --rank $r --master "$at" --dist-timeout 60 \
      >/dev/null 2>"$dir/rank$r.err" &
    pids+=($!)
  done
  for _ in $(seq 1 600); do [ -f "$out/checkpoint.pt" ] && break; sleep 0.1; done
  [ -f "$out/checkpoint.pt" ] || { echo "FAIL: no checkpoint within 60 s"; fail=1; }
  kill -9 "${pids[$victim]}"
  wait "${pids[$victim]}" 2>/dev/null
  local survivor=${pids[$((1 - victim))]} start
  start=$(date +%s)
  ( sleep 30; kill -9 "$survivor" 2>/dev/null ) &
  local watchdog=$!
  wait "$survivor"
  rc=$?
  kill "$watchdog" 2>/dev/null
  took=$(( $(date +%s) - start ))
}

# lost_line NAME RANK: the survivor RANK exited 2 within 20 s, its last stderr line (after rank 0's
# epoch lines) its only error line, naming the lost group and --resume.
lost_line() {
  local err="$dir/rank$2.err" lines
  lines=$(grep -c "error" "$err")
  if [ "$rc" -ne 2 ] || [ "$lines" -ne 1 ] || [ "$took" -gt 20 ] ||
     ! tail -n 1 "$err" | grep -q "rank $2 lost the process group.*--resume"; then
    echo "FAIL $1: rank $2 rc=$rc after ${took} s, $lines error lines, wanted exit 2 and one line within 20 s:"
    sed 's/^/  | /' "$err" | head -5
    fail=1
  fi
}

lose_rank "$dir/m" 1
lost_line lost-rank-1 0
[ -f "$dir/m/checkpoint.pt" ] && [ -f "$dir/m/train_state.json" ] || { echo "FAIL: no resumable checkpoint left"; fail=1; }
done_epochs=$(($(wc -l <"$dir/m/epochs.csv") - 1))
[ "$done_epochs" -lt 60 ] || { echo "FAIL: the run had ended before the kill"; fail=1; }

# The whole group resumes from rank 0's checkpoint (rank 1's own directory is gone) and finishes.
check resume "$T" "${again[@]}" --epochs 60 -o "$dir/m" --nproc 2 --resume
[ -f "$dir/m/model.json" ] && [ ! -e "$dir/m/checkpoint.pt" ] || { echo "FAIL resume: no finished model"; fail=1; }
rows=$(($(wc -l <"$dir/m/epochs.csv") - 1))
[ "$rows" -eq 60 ] || { echo "FAIL resume: $rows epochs in epochs.csv, wanted 60"; fail=1; }
$py -c 'import json,sys; m=json.load(open(sys.argv[1])); assert m["data"]["train_scans"] == 4, m["data"]
assert (m["training"]["world_size"], m["training"]["batch"]) == (2, 2), m["training"]' \
  "$dir/m/model.json" || fail=1

# Rank 0, which also holds the store, killed: rank 1 stops within the same bound.
lose_rank "$dir/k" 0
lost_line lost-rank-0 1

# A group that never forms: rank 0 alone gives up after --dist-timeout.
port=$(free_port)
EXPECT_TIMEOUT=30 expect_fail alone "--master 127.0.0.1:$port: rank 0 could not join the 2 ranks" \
  "${train[@]}" --epochs 1 -o "$dir/alone" --world-size 2 --rank 0 --master "127.0.0.1:$port" --dist-timeout 2
# Ranks started with different options: rank 1 says so; launched together, the launcher exits 2.
"$T" "${train[@]}" --epochs 2 -o "$dir/x" --world-size 2 --rank 0 --master "127.0.0.1:$port" --dist-timeout 20 \
  >/dev/null 2>&1 &
r0=$!
EXPECT_TIMEOUT=30 expect_fail differ "--rank 1: its options or --data differ from rank 0's" \
  "${train[@]}" --epochs 3 -o "$dir/x" --world-size 2 --rank 1 --master "127.0.0.1:$port" --dist-timeout 20
wait "$r0"
[ $? -eq 2 ] || { echo "FAIL differ: rank 0 did not stop with exit 2"; fail=1; }

expect_fail bad-master "--master nohost: must be HOST:PORT" "${train[@]}" -o "$dir/x" --world-size 2 --master nohost
expect_fail bad-rank "--rank 2: must be in [0, 2)" "${train[@]}" -o "$dir/x" --world-size 2 --rank 2
expect_fail nproc-rank "--nproc: not with --world-size or --rank" "${train[@]}" -o "$dir/x" --nproc 2 --rank 1
expect_fail bench "--bench-steps: not with --world-size or --nproc" "${train[@]}" --bench-steps 2 --world-size 2
expect_fail too-many "--world-size 5: more ranks than the 4 training scans" "${train[@]}" -o "$dir/x" --nproc 5
exit $fail
