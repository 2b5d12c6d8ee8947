#!/usr/bin/env bash
# Builds the paper authors' analytical segmenter (package analytical_rs_seg of the public
# repository github.com/Urwik/rs_seg_methods) as an independent comparison peer, without ROS,
# together with rs_seg_compare (scripts/peer/rs_seg_compare.cpp), which runs it on trussseg's
# scans and scores both implementations' decisions point by point (docs/results/peer-rs-seg.md).
#
#   scripts/peer/build-rs-seg-methods.sh <rs_seg_methods source folder> [build folder]
#
# Fetches nothing: the source folder is a checkout of rs_seg_methods (or of its analytical_rs_seg
# package alone). It is never modified: the package is copied into the build folder (default
# ${TMPDIR:-/tmp}/rs-seg-peer) and two things are patched in the copy, as the package needs
# outside a catkin workspace: its CMake switch ROS_BUILD_ENABLE is turned off, and utils.hpp gets
# the <Eigen/Eigenvalues> include it relies on ROS headers to provide. The peer links PCL, which is
# no dependency of trussseg: install it first (apt-get install libpcl-dev). Prints the path of
# rs_seg_compare on its last line.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
usage() { echo "usage: $0 <rs_seg_methods source folder> [build folder]" >&2; exit 2; }
[ $# -ge 1 ] && [ $# -le 2 ] || usage
src="$1"
if [ -d "$src/analytical_rs_seg" ]; then src="$src/analytical_rs_seg"; fi
for f in CMakeLists.txt include/utils.hpp src/ground_filter.cpp config/config.yaml; do
  [ -f "$src/$f" ] || { echo "$0: $1: not an rs_seg_methods checkout (no analytical_rs_seg/$f)" >&2; exit 2; }
done
[ -f /usr/include/pcl-1.13/pcl/point_types.h ] || ls -d /usr/include/pcl-1.* >/dev/null 2>&1 ||
  { echo "$0: PCL headers not found: apt-get install libpcl-dev" >&2; exit 2; }
build="${2:-${TMPDIR:-/tmp}/rs-seg-peer}"
mkdir -p "$build"
build="$(cd "$build" && pwd -P)"

# A fresh patched copy, staged: it replaces the previous one only if it differs, so that an
# unchanged source is not recompiled.
stage="$build/staged.$$"
rm -rf "$stage"
cp -r "$src" "$stage"
sed -i 's/^\( *set(ROS_BUILD_ENABLE\) TRUE)/\1 FALSE)/' "$stage/CMakeLists.txt"
grep -q 'set(ROS_BUILD_ENABLE FALSE)' "$stage/CMakeLists.txt" ||
  { echo "$0: could not switch ROS_BUILD_ENABLE off in $src/CMakeLists.txt" >&2; exit 1; }
if ! grep -q '<Eigen/Eigenvalues>' "$stage/include/utils.hpp"; then
  sed -i '0,/^#include <pcl\/point_types.h>/s//#include <Eigen\/Eigenvalues>\n&/' "$stage/include/utils.hpp"
  grep -q '<Eigen/Eigenvalues>' "$stage/include/utils.hpp" ||
    { echo "$0: could not add <Eigen/Eigenvalues> to $src/include/utils.hpp" >&2; exit 1; }
fi
pkg="$build/analytical_rs_seg"
if diff -r -q "$stage" "$pkg" >/dev/null 2>&1; then
  rm -rf "$stage"
else
  rm -rf "$pkg"
  mv "$stage" "$pkg"
fi

# A small superproject: the peer's own CMake builds its library rs_ground_filter, ours adds the
# driver next to it (the peer sets its include paths per directory, so they are repeated here).
mkdir -p "$build/super"
cmp -s "$here/rs_seg_compare.cpp" "$build/super/rs_seg_compare.cpp" || cp "$here/rs_seg_compare.cpp" "$build/super/"
cat > "$build/super/CMakeLists.txt.new.$$" <<CMAKE
cmake_minimum_required(VERSION 3.16)
project(rs_seg_peer C CXX)  # C: Debian's VTK (through PCL) needs MPI::MPI_C
set(CMAKE_CXX_STANDARD 17)
add_subdirectory("$pkg" peer)
find_package(PCL REQUIRED COMPONENTS common io search kdtree)
find_package(yaml-cpp REQUIRED)
add_executable(rs_seg_compare rs_seg_compare.cpp)
target_include_directories(rs_seg_compare PRIVATE "$pkg/include" \${PCL_INCLUDE_DIRS})
target_link_libraries(rs_seg_compare PRIVATE rs_ground_filter \${PCL_LIBRARIES} yaml-cpp)
CMAKE
if cmp -s "$build/super/CMakeLists.txt.new.$$" "$build/super/CMakeLists.txt"; then rm "$build/super/CMakeLists.txt.new.$$"
else mv "$build/super/CMakeLists.txt.new.$$" "$build/super/CMakeLists.txt"; fi
launcher=()
if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S "$build/super" -B "$build/out" -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" -Wno-dev >/dev/null
cmake --build "$build/out" -j "${JOBS:-2}" --target rs_seg_compare
echo "$build/out/rs_seg_compare"
