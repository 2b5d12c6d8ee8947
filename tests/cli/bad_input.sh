#!/usr/bin/env bash
# Every kind of bad input or bad usage ends with exit code 2 and exactly one line on stderr that
# names the file (or the option); --help and --version exit 0. Run as: bash bad_input.sh TRUSSSEG SRCDIR
set -u
T="$1"
. "$(dirname "$0")/lib/common.sh"



# bad NAME NEEDLE CONTENT(printf format): writes the file and expects info to reject it.
bad() {
  local f="$dir/$1.pcd"
  printf "$3" >"$f"
  expect_fail "$1" "$f: " info "$f"
  grep -qF -- "$2" "$dir/err" || { echo "FAIL $1: message lacks '$2': $(cat "$dir/err")"; fail=1; }
}

H='FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n'
bad empty "empty file" ''
bad not_pcd "unknown header key" 'hello world\n'
# Other kinds of file are named: the message says what the file is.
bad ply_file "a PLY file, not a PCD file" 'ply\nformat ascii 1.0\nelement vertex 0\nend_header\n'
bad png_file "a PNG image, not a PCD file" '\x89PNG\r\n\x1a\n'
bad bag_file "a rosbag, not a PCD file" '#ROSBAG V2.0\n'
bad truncated_header "no DATA" "${H}WIDTH 1\n"
bad points_mismatch "POINTS 3 does not equal" "${H}WIDTH 2\nHEIGHT 1\nPOINTS 3\nDATA ascii\n1 2 3\n4 5 6\n"
bad short_binary "truncated" "${H}WIDTH 2\nPOINTS 2\nDATA binary\n\x00\x00\x80\x3f"
bad short_ascii "truncated" "${H}WIDTH 2\nDATA ascii\n1 2 3\n"
bad bad_number "not a valid F4" "${H}WIDTH 1\nDATA ascii\n1 2 abc\n"
bad unknown_type "unknown TYPE" 'FIELDS x y z\nSIZE 4 4 4\nTYPE F F X\nWIDTH 1\nDATA ascii\n1 2 3\n'
bad unknown_size "SIZE 16" 'FIELDS x y z\nSIZE 4 4 16\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n'
bad missing_z "no 'z' field" 'FIELDS x y\nSIZE 4 4\nTYPE F F\nWIDTH 1\nDATA ascii\n1 2\n'
bad missing_fields "missing FIELDS" 'SIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n'
bad count_mismatch "COUNT has 2 values" "${H}COUNT 1 1\nWIDTH 1\nDATA ascii\n1 2 3\n"
bad type_mismatch "TYPE has 2 values" 'FIELDS x y z\nSIZE 4 4 4\nTYPE F F\nWIDTH 1\nDATA ascii\n1 2 3\n'
bad unknown_data "DATA 'zip'" "${H}WIDTH 1\nDATA zip\n"
bad huge_header "truncated" "${H}WIDTH 4294967295\nHEIGHT 4294967295\nDATA binary\nxyz"
bad huge_count "absurdly large" "${H}COUNT 1 1 2000000000\nWIDTH 1\nDATA binary\n"
bad lzf_sizes "does not equal" "${H}WIDTH 1\nDATA binary_compressed\n\x0d\x00\x00\x00\x0b\x00\x00\x00\x0b\x00\x00\x80\x3f\x00\x00\x00\x40\x00\x00\x40\x40"
bad lzf_truncated "truncated" "${H}WIDTH 1\nDATA binary_compressed\n\xff\x00\x00\x00\x0c\x00\x00\x00\x0b"
bad lzf_corrupt "corrupt" "${H}WIDTH 1\nDATA binary_compressed\n\x03\x00\x00\x00\x0c\x00\x00\x00\x20\xff\x00"
bad lzf_missing "size words" "${H}WIDTH 1\nDATA binary_compressed\n\x03\x00"

# A good compressed file next to the corrupt ones proves the byte strings above are well-formed.
printf "${H}WIDTH 1\nDATA binary_compressed\n\x0d\x00\x00\x00\x0c\x00\x00\x00\x0b\x00\x00\x80\x3f\x00\x00\x00\x40\x00\x00\x40\x40" >"$dir/good.pcd"
expect_ok good_compressed info "$dir/good.pcd"
grep -q "bbox max: 1 2 3" "$dir/out" || { echo "FAIL good_compressed: $(cat "$dir/out")"; fail=1; }

# Files that are not there or not files.
expect_fail missing_file "$dir/nope.pcd: no such file" info "$dir/nope.pcd"
expect_fail directory "$dir: is a directory" info "$dir"

# Usage errors.
expect_fail no_subcommand "subcommand" ""
expect_fail unknown_subcommand "subcommand" frobnicate
expect_fail unknown_option "--bogus" info --bogus "$dir/good.pcd"
expect_fail info_without_file "file" info
expect_fail empty_label_field "--label-field" info --label-field "" "$dir/good.pcd"
expect_ok help --help
expect_ok version --version
grep -q "^trussseg [0-9]" "$dir/out" || { echo "FAIL version output: $(cat "$dir/out")"; fail=1; }
expect_ok info_help info --help
# A usage error points at the help of its own subcommand, where the options are listed.
expect_fail subcommand_help "run 'trussseg info --help'" info --bogus "$dir/good.pcd"
expect_fail segment_help "run 'trussseg segment --help'" segment "$dir/good.pcd"
grep -qF -- "-o,--out" "$dir/err" || grep -qF -- "--out is required" "$dir/err" ||
  { echo "FAIL segment_help: the message does not name -o/--out: $(cat "$dir/err")"; fail=1; }
expect_fail top_help "run 'trussseg --help'" frobnicate

[ "$fail" -eq 0 ] && echo "bad input: ok"
exit "$fail"
