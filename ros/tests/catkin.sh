#!/usr/bin/env bash
# ros/ as a catkin package: the library installed (`cmake --install BUILD --component dev`) into a
# scratch prefix, a catkin workspace with ros/ in src/, `catkin_make` (Debian's catkin) building
# trussseg_node against the installed package alone, and the node it built answering --help.
# Run as: bash catkin.sh BUILD SRCDIR
set -eu
build="$1" src="$2"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
command -v catkin_make >/dev/null || { echo "FAIL: catkin_make not found (scripts/install-deps.sh installs catkin)"; exit 1; }
cmake --install "$build" --prefix "$dir/prefix" --component dev >/dev/null
mkdir -p "$dir/ws/src"
ln -s "$src/ros" "$dir/ws/src/trussseg"
# Debian's interpreter, where catkin_pkg lives, even when another python3 is first on PATH.
(cd "$dir/ws" && PATH="/usr/bin:/bin" CMAKE_PREFIX_PATH="$dir/prefix" \
   catkin_make -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 -j1 >"$dir/catkin.log" 2>&1) ||
  { tail -30 "$dir/catkin.log"; exit 1; }
node="$dir/ws/devel/lib/trussseg/trussseg_node"
"$node" --help | grep -q "~no_return" || { echo "FAIL: the workspace's node does not answer --help"; exit 1; }
if ldd "$node" | grep -q "$build"; then echo "FAIL: the workspace's node links the build tree"; exit 1; fi
echo "catkin workspace: $("$node" --help | head -1)"
