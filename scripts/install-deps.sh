#!/usr/bin/env bash
# Installs every build, test and runtime dependency of trussseg from Debian 12's packages.
# Idempotent: re-running it on a machine that has everything is a quick no-op for apt.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

core=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libnanoflann-dev libtbb-dev libembree-dev
  libcli11-dev libyaml-cpp-dev nlohmann-json3-dev liblzf-dev libpng-dev
  libgtest-dev libgmock-dev libbenchmark-dev libsdformat-dev
  clang-14 libclang-rt-14-dev
)
# libgloo-dev: the headers of libtorch's c10d Gloo process group (data-parallel training).
learn=(libtorch-dev libopenblas0-pthread libgloo-dev)
peers=(python3 python3-numpy python3-open3d python3-sklearn python3-png)
# The Python module (python/) and its pytest suites (tests/python); venv, pip, setuptools and wheel: the
# module installed from build/python into a virtual environment (install.pip).
python=(pybind11-dev python3-dev python3-pytest python3-venv python3-pip python3-setuptools python3-wheel)

$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${core[@]}" "${learn[@]}" "${peers[@]}" "${python[@]}"

# ROS 1 (Noetic's core, packaged by Debian): trussseg_node, trussseg_bag and their tests (roscore,
# rospy, rosbag); libroslib-dev: the node finds its package's directory (ros::package); visualization-msgs: ~faces; catkin: the
# node built in a catkin workspace against the installed library (ros.catkin_workspace).
ros=(ros-core libroscpp-dev libroslib-dev libsensor-msgs-dev libvisualization-msgs-dev librosbag-storage-dev
     python3-rospy python3-rosbag python3-sensor-msgs python3-visualization-msgs catkin)
$SUDO apt-get install -y -q --no-install-recommends "${ros[@]}"
