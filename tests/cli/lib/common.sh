# Shared helpers of the command-line tests (sourced; not a test itself: tests/cli/lib/ is not globbed).
# The sourcing script sets T (the trussseg binary); this file makes a scratch directory $dir that is
# removed on exit, and counts failures in $fail (exit with it: `exit $fail`).
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
fail=0

# check NAME COMMAND...: the command must succeed.
check() {
  local name="$1"
  shift
  if ! "$@" >"$dir/out" 2>"$dir/err"; then
    echo "FAIL $name: exit $?"
    sed 's/^/  | /' "$dir/err" "$dir/out" | head -8
    fail=1
  fi
}

# expect_ok NAME ARGS...: trussseg ARGS must succeed.
expect_ok() {
  local name="$1"
  shift
  check "$name" "$T" "$@"
}

# expect_fail NAME NEEDLE ARGS...: trussseg ARGS must exit 2 with exactly one stderr line that
# contains NEEDLE (the project's rule for every bad usage and bad input); within EXPECT_TIMEOUT
# seconds if that is set.
expect_fail() {
  local name="$1" needle="$2"
  shift 2
  ${EXPECT_TIMEOUT:+timeout "$EXPECT_TIMEOUT"} "$T" "$@" >"$dir/out" 2>"$dir/err"
  local rc=$?
  local lines
  lines=$(wc -l <"$dir/err")
  if [ "$rc" -ne 2 ] || [ "$lines" -ne 1 ] || ! grep -qF -- "$needle" "$dir/err"; then
    echo "FAIL $name: rc=$rc, $lines stderr lines, wanted exit 2 and one line with '$needle':"
    sed 's/^/  | /' "$dir/err" | head -5
    fail=1
  fi
}

# same NAME DIR1 DIR2: identical file sets and bytes.
same() {
  if ! diff -r "$2" "$3" >/dev/null; then
    echo "FAIL $1: $2 and $3 differ"
    diff -rq "$2" "$3" | head -5
    fail=1
  fi
}

# tiny_sensor FILE: a 16-channel, 64-step sensor (clean model: no effect keys), so that simulated
# scans are small and quick.
tiny_sensor() {
  cat >"$1" <<'YAML'
name: tiny
channels: 16
vertical_fov_deg: 45
horizontal_steps: 64
YAML
}

# tiny_dataset SEED: three scans of ortho-test from the tiny sensor into $dir/data (the sensor's
# YAML in $dir/tiny.yaml), the inputs of the small learning tests; fails the test if it cannot.
tiny_dataset() {
  tiny_sensor "$dir/tiny.yaml"
  "$T" simulate --scene ortho-test --sensor "$dir/tiny.yaml" --seed "$1" --count 3 --out "$dir/data" >/dev/null 2>&1 ||
    { echo "FAIL simulate"; exit 1; }
}

# kill_when FILE COMMAND...: runs COMMAND in the background and kills it (-9) once FILE exists (at
# most 60 s): a run interrupted after its first checkpoint.
kill_when() {
  local file="$1"
  shift
  "$@" >/dev/null 2>&1 &
  local pid=$!
  for _ in $(seq 1 1200); do
    [ -f "$file" ] && break
    sleep 0.05
  done
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
}

# two_worlds COUNT_A COUNT_B: crossed-test worlds of seeds 5 and 6 in $dir/a and $dir/b (sizes differ
# so that a mean over worlds and a mean over clouds differ).
two_worlds() {
  check sim-a "$T" simulate --scene crossed-test --count "$1" --seed 5 --out "$dir/a"
  check sim-b "$T" simulate --scene crossed-test --count "$2" --seed 6 --out "$dir/b"
}
