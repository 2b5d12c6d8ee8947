#!/usr/bin/env bash
# Hostile but realistic use: special files as inputs and outputs, bad option values, repeated
# YAML keys, non-UTF-8 names, datasets of other settings, corrupt scans, stale temporaries.
# Every refusal is exit 2 with one printable line naming the file or option.
# Run as: bash hostile.sh TRUSSSEG SRCDIR
set -u
T="$1"
. "$(dirname "$0")/lib/common.sh"

# A small labelled scan to work on.
tiny_sensor "$dir/tiny.yaml"
sim() { "$T" simulate --scene ortho-test --sensor "$dir/tiny.yaml" "$@"; }
check make_scan sim --count 2 --seed 1 --out "$dir/d"
scan="$dir/d/00000.pcd"

# ---- special files as inputs: refused at once (a FIFO used to block forever)
mkfifo "$dir/fifo.pcd"
for cmd in info segment render; do
  extra=()
  [ "$cmd" = segment ] && extra=(-o "$dir/fifo-out.pcd")
  [ "$cmd" = render ] && extra=(-o "$dir/fifo-out.png")
  timeout 20 "$T" $cmd "$dir/fifo.pcd" "${extra[@]}" >"$dir/out" 2>"$dir/err"
  rc=$?
  if [ "$rc" -ne 2 ] || ! grep -qF "fifo.pcd: not a regular file (a FIFO)" "$dir/err"; then
    echo "FAIL fifo_$cmd: rc=$rc $(cat "$dir/err")"
    fail=1
  fi
done
expect_fail dev_zero "/dev/zero: not a regular file (a character device)" info /dev/zero
ln -s "$dir/loop_b" "$dir/loop_a"
ln -s "$dir/loop_a" "$dir/loop_b"
expect_fail symlink_loop "loop_a: too many levels of symbolic links" info "$dir/loop_a"

# ---- --config naming a directory, with and without --mode
mkdir "$dir/confdir"
expect_fail config_dir "confdir: is a directory" segment --config "$dir/confdir" "$scan" -o "$dir/x.pcd"
expect_fail config_dir_mode "confdir: is a directory" segment --mode hybrid --config "$dir/confdir" "$scan" -o "$dir/x.pcd"

# ---- repeated YAML keys
printf 'voxel_leaf: 0.1\nvoxel_leaf: 0.2\n' >"$dir/twice.yaml"
expect_fail yaml_twice "twice.yaml: key 'voxel_leaf' is given twice" segment --config "$dir/twice.yaml" "$scan" -o "$dir/x.pcd"
printf 'name: t\nchannels: 16\nchannels: 8\nhorizontal_steps: 64\n' >"$dir/sensor-twice.yaml"
expect_fail sensor_twice "key 'channels' is given twice" simulate --count 1 --out "$dir/x" --sensor "$dir/sensor-twice.yaml"
printf 'density_radius: 1e-30\n' >"$dir/tiny-radius.yaml"
expect_fail tiny_radius "density_radius" segment --config "$dir/tiny-radius.yaml" "$scan" -o "$dir/x.pcd"

# ---- integer options: no wrapping
expect_fail shard_wrap "--shard" simulate --count 2 --out "$dir/x" --shard 0/4294967297
expect_fail shard_sign "--shard" simulate --count 2 --out "$dir/x" --shard -1/2
expect_fail seed_negative "--seed" simulate --count 1 --out "$dir/x" --seed -1
expect_fail truss_seed_negative "--seed" truss --scene ortho-test --seed -5 -o "$dir/x.ply"
expect_fail jobs_huge "--jobs" simulate --count 1 --out "$dir/x" --jobs 99999
[ -e "$dir/x" ] && { echo "FAIL bad options created $dir/x"; fail=1; }

# ---- info --json with a non-UTF-8 field name and path: valid JSON, the bytes replaced
bad_name="$dir/$(printf 'n\xff')"
printf 'FIELDS x y z \xff\xfe\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 1\nDATA ascii\n1 2 3 4\n' >"$bad_name.pcd"
check info_json_utf8 "$T" info --json "$bad_name.pcd"
python3 -c 'import json,sys; json.load(open(sys.argv[1], encoding="utf-8"))' "$dir/out" ||
  { echo "FAIL info_json_utf8: not valid UTF-8 JSON: $(head -c 300 "$dir/out")"; fail=1; }
# ... and messages about such a file are printable.
printf '\xef\xbb\xbf\x89PNG\r\n' >"$bad_name-2.pcd"
expect_fail printable "\\xff-2.pcd: " info "$bad_name-2.pcd"
LC_ALL=C grep -q '[^[:print:]]' "$dir/err" && { echo "FAIL printable: raw bytes in $(od -c "$dir/err" | head -3)"; fail=1; }

# ---- huge coordinates and COUNT > 1
H='FIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\n'
printf "${H}WIDTH 2\nDATA ascii\n1e20 0 0 1\n1 2 3 0\n" >"$dir/huge.pcd"
expect_fail huge_segment "huge.pcd: point 0 has a coordinate beyond +-1e6 m" segment "$dir/huge.pcd" -o "$dir/x.pcd"
expect_fail huge_render "huge.pcd: point 0 has a coordinate beyond +-1e6 m" render "$dir/huge.pcd" -o "$dir/x.png"
printf "${H}WIDTH 2\nDATA ascii\ninf 0 0 1\n-inf 2 3 0\n" >"$dir/inf.pcd"
expect_fail all_inf "inf.pcd: every point has an infinite coordinate" segment "$dir/inf.pcd" -o "$dir/x.pcd"
printf 'FIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 3\nWIDTH 1\nDATA ascii\n1 2 3 1 2 3\n' >"$dir/label3.pcd"
mkdir "$dir/label3" && cp "$dir/label3.pcd" "$dir/label3/"
expect_fail label_count "label3.pcd: label field 'label' has COUNT 3" evaluate --data "$dir/label3"
mkdir "$dir/nolabel"
printf 'FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n' >"$dir/nolabel/a.pcd"
expect_fail no_label "nolabel/a.pcd: cloud has no label field 'label'" evaluate --data "$dir/nolabel"

# ---- outputs: symbolic links are written through (as cp does), special files refused
echo old >"$dir/target.pcd"
ln -s "$dir/target.pcd" "$dir/link.pcd"
check segment_through_link "$T" segment "$scan" -o "$dir/link.pcd"
[ -L "$dir/link.pcd" ] || { echo "FAIL link replaced by a file"; fail=1; }
head -c 200 "$dir/target.pcd" | grep -aq '^FIELDS x y z label pred$' || { echo "FAIL link target not written"; fail=1; }
mkfifo "$dir/out.fifo"
expect_fail output_fifo "out.fifo: exists and is not a regular file" segment "$scan" -o "$dir/out.fifo"
mkfifo "$dir/out-fifo.png"  # render writes .png names only
expect_fail render_fifo "out-fifo.png: exists and is not a regular file" render "$scan" -o "$dir/out-fifo.png"
[ -p "$dir/out.fifo" ] && [ -p "$dir/out-fifo.png" ] || { echo "FAIL the FIFO was replaced"; fail=1; }

# ---- stale temporaries of a killed segment DIR -o OUT are removed, a live writer's are kept
mkdir "$dir/segout"
touch "$dir/segout/.00000.pcd.tmp-999999999-1-0" "$dir/segout/.00001.pcd.tmp-$$-1-0"
check segment_dir "$T" segment "$dir/d" -o "$dir/segout"
[ -e "$dir/segout/.00000.pcd.tmp-999999999-1-0" ] && { echo "FAIL stale temporary kept"; fail=1; }
[ -e "$dir/segout/.00001.pcd.tmp-$$-1-0" ] || { echo "FAIL a live writer's temporary removed"; fail=1; }

# ---- datasets: other settings refused, --force starts over, verify checks the manifest
expect_fail other_seed "holds a dataset made with other settings (seed 1, not 2)" simulate --sensor "$dir/tiny.yaml" --count 2 --seed 2 --out "$dir/d"
expect_fail other_encoding "encoding" simulate --sensor "$dir/tiny.yaml" --count 2 --seed 1 --encoding ascii --out "$dir/d"
check verify_ok "$T" verify "$dir/d"
printf 'garbage' >>"$dir/d/00001.pcd"
"$T" verify "$dir/d" >"$dir/out" 2>"$dir/err"
rc=$?
if [ "$rc" -ne 2 ] || ! grep -qF "00001.pcd: differs from the manifest" "$dir/err"; then
  echo "FAIL verify_corrupt: rc=$rc $(cat "$dir/err")"
  fail=1
fi
check resume_redoes_corrupt sim --count 2 --seed 1 --out "$dir/d"
grep -q "1 written, 1 already there" "$dir/out" || { echo "FAIL resume_redoes_corrupt: $(cat "$dir/out")"; fail=1; }
check verify_again "$T" verify "$dir/d"
check force sim --count 2 --seed 2 --encoding ascii --out "$dir/d" --force
head -c 300 "$dir/d/00000.pcd" | grep -aq '^DATA ascii' || { echo "FAIL force: not rewritten"; fail=1; }
expect_fail verify_nothing "dataset.json: no such file" verify "$dir/segout"

[ "$fail" -eq 0 ] && echo "hostile: ok"
exit "$fail"
