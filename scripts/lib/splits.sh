# The evaluation splits of docs/guide/evaluation.md: the one place where their seeds and sizes are
# written down. Sourced (not run) by scripts/table3.sh and scripts/figure7.sh, and by any script
# that reports on a split (a Table 4 script sources it the same way). By hand:
#
#   . scripts/lib/splits.sh
#   split_simulate build/trussseg data/splits test ortho-test      # 10 worlds x 100 scans, resumable
#   build/trussseg evaluate --mode hybrid --data $(split_dirs data/splits test ortho-test)
#
# A world is one `trussseg simulate --seed S` directory: one terrain, one set of trees, one lattice
# placement and one sequence of sensor poses. Environment: SENSOR (a sensor preset or YAML file for
# `simulate --sensor`; unset: simulate's default), which also names the data directories.

# validation: every choice is made here. test: generated, scored and reported, never used to choose.
SPLIT_NAMES="validation test"
# The paper's two test structures (built-in scene presets) and the unseen structures
# (configs/scenes/unseen/NAME.yaml: ortho-test with one key changed).
SPLIT_PAPER_SCENES="ortho-test crossed-test"
SPLIT_UNSEEN_SCENES="tower thin-bars tube angle"
# The structure family (include/trussseg/sim/truss_family.hpp; docs/guide/evaluation.md, "The
# structure family"): scene presets family-N, ortho-test's world around the family's member of
# structure seed N. Nine consecutive seeds hold each of the nine kinds once. The validation split's
# members and the test split's are different structures (seeds 5000-5008 and 6000-6008), each
# scanned only in its own split's worlds.
SPLIT_FAMILY_VALIDATION="$(printf 'family-%s ' $(seq 5000 5008))"
SPLIT_FAMILY_TEST="$(printf 'family-%s ' $(seq 6000 6008))"
SPLIT_FAMILY_VALIDATION="${SPLIT_FAMILY_VALIDATION% }"
SPLIT_FAMILY_TEST="${SPLIT_FAMILY_TEST% }"
# Training members (scripts/train/pointnet2-family.sh): structure seeds 7000-7035 in world seed 9,
# never a split.
# Seeds looked at while choosing things before this protocol: development use only, never a split.
SPLIT_RETIRED_SEEDS="7 77 123 2025"

_split_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"

split_error() {
  echo "splits: $*" >&2
  return 2
}

# split_check SPLIT: fails (exit status 2, one line) unless SPLIT is a split's name.
split_check() {
  case "$1" in
    validation | test) ;;
    *) split_error "'$1' is not a split (one of: $SPLIT_NAMES)" ;;
  esac
}

# split_seeds SPLIT: the world seeds, one per line.
split_seeds() {
  split_check "$1" || return
  case "$1" in
    validation) seq 100 109 ;;
    test) seq 1000 1009 ;;
  esac
}

# split_family SPLIT: the structure family's members of SPLIT, one per line.
split_family() {
  split_check "$1" || return
  case "$1" in
    validation) printf '%s\n' $SPLIT_FAMILY_VALIDATION ;;
    test) printf '%s\n' $SPLIT_FAMILY_TEST ;;
  esac
}

# split_family_check SPLIT SCENE: fails (exit status 2, one line) when SCENE is a family member of
# the other split: a member is scanned in its own split's worlds only.
split_family_check() {
  local other
  case "$1" in validation) other="$SPLIT_FAMILY_TEST" ;; test) other="$SPLIT_FAMILY_VALIDATION" ;; esac
  case " $other " in
    *" $2 "*) split_error "'$2' is a family member of the other split, not of '$1'" ;;
  esac
}

# split_describe SPLIT: "test split (seeds 1000-1009, 10 worlds)", for the tables' headings.
split_describe() {
  split_check "$1" || return
  local seeds
  seeds=($(split_seeds "$1"))
  echo "$1 split (seeds ${seeds[0]}-${seeds[-1]}, ${#seeds[@]} worlds)"
}

# split_scans_per_world SCENE: 100 for the paper's structures (10 x 100 = 1000 scans, as the paper's
# section 6.1.3), 20 for the unseen ones, 10 for the family's members (100 per member).
split_scans_per_world() {
  case " $SPLIT_PAPER_SCENES " in *" $1 "*) echo 100; return ;; esac
  case " $SPLIT_UNSEEN_SCENES " in *" $1 "*) echo 20; return ;; esac
  case " $SPLIT_FAMILY_VALIDATION $SPLIT_FAMILY_TEST " in *" $1 "*) echo 10; return ;; esac
  split_error "'$1' is not a scene of the splits (one of: $SPLIT_PAPER_SCENES $SPLIT_UNSEEN_SCENES, or a member of split_family)"
}

# split_scene_arg SCENE: what `simulate --scene` takes for it.
split_scene_arg() {
  split_scans_per_world "$1" >/dev/null || return
  case " $SPLIT_UNSEEN_SCENES " in
    *" $1 "*) echo "$_split_root/configs/scenes/unseen/$1.yaml" ;;
    *) echo "$1" ;;
  esac
}

# split_sensor_tag: the sensor's part of a data directory's path ("default" when SENSOR is unset).
split_sensor_tag() {
  local s="${SENSOR:-default}"
  s="$(basename "$s")"
  echo "${s%.yaml}"
}

# split_dirs ROOT SPLIT SCENE: the world directories of SCENE in SPLIT, in seed order, one per line.
split_dirs() {
  local root="$1" split="$2" scene="$3" seed
  split_scans_per_world "$scene" >/dev/null || return
  split_family_check "$split" "$scene" || return
  for seed in $(split_seeds "$split"); do
    echo "$root/$split/$(split_sensor_tag)/$scene/s$seed"
  done
}

# split_simulate TRUSSSEG ROOT SPLIT SCENE: simulates every world of SCENE in SPLIT that is not
# complete (simulate resumes: valid scans are kept). A directory that already holds a dataset of
# another scene, sensor, seed or count is refused, never overwritten or mixed: remove it, or choose
# another ROOT.
split_simulate() {
  local T="$1" root="$2" split="$3" scene="$4"
  local count scene_arg seed dir probe
  count="$(split_scans_per_world "$scene")" || return
  split_family_check "$split" "$scene" || return
  [ -z "${COUNT:-}" ] || count="$COUNT"  # a quick look: fewer scans per world (its own ROOT)
  scene_arg="$(split_scene_arg "$scene")" || return
  local sensor_args=()
  [ -z "${SENSOR:-}" ] || sensor_args=(--sensor "$SENSOR")
  for seed in $(split_seeds "$split"); do
    dir="$root/$split/$(split_sensor_tag)/$scene/s$seed"
    if [ -f "$dir/dataset.json" ]; then
      # What this world's dataset.json would say, from one probe scan in a scratch directory.
      probe="$(mktemp -d)"
      "$T" simulate --scene "$scene_arg" "${sensor_args[@]}" --count 1 --seed "$seed" --jobs 1 \
        --out "$probe" 2> >(grep -v '^simulate: ' >&2) >/dev/null || { rm -rf "$probe"; return 2; }
      if ! /usr/bin/python3 - "$dir/dataset.json" "$probe/dataset.json" "$count" <<'PY'; then
import json, sys
old, new = (json.load(open(p)) for p in sys.argv[1:3])
new["count"] = int(sys.argv[3])
keys = ("scene", "sensor", "seed", "count", "encoding", "organized")
sys.exit(0 if all(old.get(k) == new.get(k) for k in keys) else 1)
PY
        rm -rf "$probe"
        split_error "$dir holds another dataset (scene, sensor, seed or count differ from $split/$scene seed $seed): remove it"
        return
      fi
      rm -rf "$probe"
    fi
    # Its progress lines are dropped (one world is seconds); its errors are kept.
    "$T" simulate --scene "$scene_arg" "${sensor_args[@]}" --count "$count" --seed "$seed" --out "$dir" \
      2> >(grep -v '^simulate: ' >&2) >/dev/null || return
  done
}

# split_sensor_name DIR: the sensor model's name recorded in a dataset directory.
split_sensor_name() {
  /usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["sensor"]["name"])' "$1/dataset.json"
}
