#!/usr/bin/env bash
# The installed package: `cmake --install BUILD --component dev` into a scratch prefix, a small
# consumer (tests/install/consumer) configured against it with find_package(trussseg CONFIG) alone,
# built, and run on a simulated scan: its decisions must equal `trussseg segment`'s. Run as:
# bash run.sh BUILD SRCDIR
set -eu
build="$1" src="$2"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
cmake --install "$build" --prefix "$dir/prefix" --component dev >/dev/null
test -f "$dir/prefix/lib/cmake/trussseg/trussseg-config.cmake"
test -f "$dir/prefix/include/trussseg/method/make_segmenter.hpp" -a -f "$dir/prefix/include/trussseg/version.hpp"
if grep -rq "$src\|$build" "$dir/prefix/lib/cmake/trussseg/"; then
  echo "FAIL: the installed package names the source or build tree"; exit 1
fi
cmake -S "$src/tests/install/consumer" -B "$dir/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$dir/prefix" >"$dir/configure.log" 2>&1 || { cat "$dir/configure.log"; exit 1; }
cmake --build "$dir/consumer" -j 1 >"$dir/build.log" 2>&1 || { tail -30 "$dir/build.log"; exit 1; }
"$build/trussseg" simulate --scene ortho-test --count 1 --seed 51 --out "$dir/scans" --jobs 1 >/dev/null
"$build/trussseg" segment "$dir/scans/00000.pcd" -o "$dir/seg.pcd" >/dev/null
"$dir/consumer/consumer" "$dir/scans/00000.pcd" "$dir/seg.pcd"
