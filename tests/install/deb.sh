#!/usr/bin/env bash
# The Debian package: `cpack -G DEB` of the build, unpacked into a scratch root (dpkg-deb -x, no
# root needed), and the trussseg it holds run from there: --help, a simulated scan segmented (pred
# equal to the build's own trussseg's), and a learned segmentation through the plugin installed next
# to it, where a build with libtorch puts it. Run as: bash deb.sh BUILD SRCDIR
set -eu
build="$1" src="$2"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
(cd "$dir" && cpack --config "$build/CPackConfig.cmake" -G DEB -B "$dir/pkg" >"$dir/cpack.log" 2>&1) ||
  { tail -20 "$dir/cpack.log"; exit 1; }
deb=$(ls "$dir"/pkg/trussseg_*.deb)
dpkg-deb -f "$deb" Package Version Depends | sed 's/^/  /'
dpkg-deb -x "$deb" "$dir/unpacked"
# The package installs under the prefix usr (CPACK_PACKAGING_INSTALL_PREFIX), relative to the root.
prefix="$dir/unpacked/usr"
t="$prefix/bin/trussseg"
"$t" --help | grep -q segment
test -f "$prefix/lib/cmake/trussseg/trussseg-config.cmake"
"$t" simulate --scene ortho-test --count 1 --seed 52 --out "$dir/scans" --jobs 1 >/dev/null
"$t" segment "$dir/scans/00000.pcd" -o "$dir/seg.pcd" >/dev/null
"$build/trussseg" segment "$dir/scans/00000.pcd" -o "$dir/seg-build.pcd" >/dev/null
cmp "$dir/seg.pcd" "$dir/seg-build.pcd"
if [ -f "$build/libtrussseg_learn_plugin.so" ]; then
  test -f "$prefix/bin/libtrussseg_learn_plugin.so"
  env -u TRUSSSEG_LEARN_PLUGIN "$t" segment "$dir/scans/00000.pcd" -o "$dir/learned.pcd" --method learned \
    --model "$src/models/pointnet-vnc" --votes 1 >/dev/null
fi
echo "the package's trussseg segments as the build's"
