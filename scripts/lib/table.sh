# What scripts/table3.sh and scripts/table4.sh share before their own work: no arguments, the
# split, the binary and the directories from the environment, the heading line, the load average
# at the start, and the simulation of the split's worlds. Sourced (not run) after
# scripts/lib/splits.sh, from the repository root:
#
#   . scripts/lib/splits.sh
#   . scripts/lib/table.sh
#   table_setup table3 "the split fixes the scans; see the header of $0" "$@"
#   table_simulate $SPLIT_PAPER_SCENES
#
# Environment (defaults in brackets): SPLIT [test], TRUSSSEG [build/trussseg], DATA [data/splits],
# OUT [out/NAME], SENSOR (see splits.sh).

# table_setup NAME HINT [ARGS...]: exits with status 2 and one line (NAME: ... (HINT)) if any ARGS
# are given, the split is unknown or there is no binary; else sets split, T, data, out and
# load_before and prints the heading line on stderr.
table_setup() {
  local name="$1" hint="$2"
  shift 2
  [ $# -eq 0 ] || { echo "$name: takes no arguments ($hint)" >&2; exit 2; }
  split="${SPLIT:-test}"
  split_check "$split" || exit 2
  T="${TRUSSSEG:-build/trussseg}"
  data="${DATA:-data/splits}"
  out="${OUT:-out/$name}"
  [ -x "$T" ] || { echo "$name: $T: no trussseg binary (build it: bash scripts/build.sh)" >&2; exit 2; }
  echo "$name: $(split_describe "$split"), sensor ${SENSOR:-the default of simulate}" >&2
  load_before="$(cut -d' ' -f1-3 /proc/loadavg)"
  _table_name="$name"
}

# table_simulate SCENE...: simulates the worlds of each SCENE in the split that are not complete
# (split_simulate resumes), one progress line per scene.
table_simulate() {
  local scene
  for scene in "$@"; do
    echo "$_table_name: simulating $scene ($(split_scans_per_world "$scene") scans per world)" >&2
    split_simulate "$T" "$data" "$split" "$scene"
  done
}
