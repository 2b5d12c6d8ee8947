#!/usr/bin/env bash
# scripts/lib/splits.sh (docs/guide/evaluation.md): the splits are ten worlds each, disjoint from each other
# and from the retired seeds; a world directory holding another dataset is refused and left as it
# was; bad names fail with one line. Run as: bash splits.sh TRUSSSEG SRCDIR
set -u
T="$1"
SRC="$2"
. "$(dirname "$0")/lib/common.sh"
. "$SRC/scripts/lib/splits.sh"

val="$(split_seeds validation | tr '\n' ' ')"
tst="$(split_seeds test | tr '\n' ' ')"
[ "$(echo $val | wc -w)" -eq 10 ] && [ "$(echo $tst | wc -w)" -eq 10 ] || { echo "FAIL: ten worlds per split"; fail=1; }
for s in $tst; do
  case " $val $SPLIT_RETIRED_SEEDS " in *" $s "*) echo "FAIL: test seed $s is also validation or retired"; fail=1 ;; esac
done
for s in $val; do
  case " $SPLIT_RETIRED_SEEDS " in *" $s "*) echo "FAIL: validation seed $s is retired"; fail=1 ;; esac
done
[ "$(split_scans_per_world ortho-test)" = 100 ] && [ "$(split_scans_per_world tower)" = 20 ] ||
  { echo "FAIL: scans per world"; fail=1; }
[ "$(split_dirs R test crossed-test | sed -n 3p)" = "R/test/default/crossed-test/s1002" ] ||
  { echo "FAIL: split_dirs: $(split_dirs R test crossed-test | sed -n 3p)"; fail=1; }
[ "$(SENSOR=configs/sensors/vlp-16.yaml split_sensor_tag)" = vlp-16 ] || { echo "FAIL: sensor tag"; fail=1; }
# The structure family: nine members per split, different structures, each in its own split only.
fv="$(split_family validation | tr '\n' ' ')" ft="$(split_family test | tr '\n' ' ')"
[ "$(echo $fv | wc -w)" -eq 9 ] && [ "$(echo $ft | wc -w)" -eq 9 ] || { echo "FAIL: nine family members per split"; fail=1; }
for m in $ft; do case " $fv " in *" $m "*) echo "FAIL: family member $m in both splits"; fail=1 ;; esac; done
[ "$(split_scans_per_world family-5003)" = 10 ] || { echo "FAIL: family scans per world"; fail=1; }
[ "$(split_dirs R validation family-5003 | sed -n 2p)" = "R/validation/default/family-5003/s101" ] ||
  { echo "FAIL: family split_dirs"; fail=1; }
split_dirs R validation family-6003 >"$dir/out" 2>"$dir/err"
[ $? -eq 2 ] && [ "$(wc -l <"$dir/err")" -eq 1 ] && grep -q "other split" "$dir/err" ||
  { echo "FAIL: a test member in the validation split was not refused"; fail=1; }

# bad names: status 2, one line naming the name
for call in "split_seeds nonsense" "split_scans_per_world nonsense" "split_dirs R test nonsense"; do
  $call >"$dir/out" 2>"$dir/err"
  rc=$?
  if [ "$rc" -ne 2 ] || [ "$(wc -l <"$dir/err")" -ne 1 ] || ! grep -q nonsense "$dir/err"; then
    echo "FAIL $call: rc=$rc"; sed 's/^/  | /' "$dir/err"; fail=1
  fi
done

# A world directory that holds another seed's scans is refused and left untouched.
world="$dir/splits/validation/default/tower/s100"
check foreign "$T" simulate --scene "$SRC/configs/scenes/unseen/tower.yaml" --count 1 --seed 5 --out "$world"
before="$(md5sum "$world/00000.pcd")"
split_simulate "$T" "$dir/splits" validation tower >"$dir/out" 2>"$dir/err"
rc=$?
if [ "$rc" -ne 2 ] || [ "$(wc -l <"$dir/err")" -ne 1 ] || ! grep -q "holds another dataset" "$dir/err"; then
  echo "FAIL foreign world: rc=$rc"; sed 's/^/  | /' "$dir/err"; fail=1
fi
[ "$(md5sum "$world/00000.pcd")" = "$before" ] && [ ! -e "$world/00001.pcd" ] ||
  { echo "FAIL foreign world: changed"; fail=1; }
exit $fail
