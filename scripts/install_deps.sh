#!/usr/bin/env bash
# Installs everything sparse_nav needs to build, test and run its demo on Debian 12 (as root).
# Idempotent: apt-get skips what is already installed.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  build-essential cmake clang libclang-rt-14-dev clang-format clang-tidy \
  catkin python3-catkin-pkg python3-empy python3-rospkg python3-rosunit \
  ros-base-dev libroscpp-dev libnodelet-dev libnodeletlib-dev libnodeletlib-tools pluginlib-dev \
  libtf2-dev libtf2-ros-dev libtf2-eigen-dev libtf2-geometry-msgs-dev \
  libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev libstd-msgs-dev libstd-srvs-dev libvisualization-msgs-dev \
  libmove-base-msgs-dev libactionlib-dev libactionlib-msgs-dev \
  librosbag-dev librosbag-storage-dev python3-rosbag python3-rosnode python3-rosmsg \
  librostest-dev python3-rostest python3-roslaunch \
  python3-rostopic python3-rosservice python3-std-msgs python3-geometry-msgs python3-nav-msgs \
  python3-sensor-msgs python3-std-srvs python3-visualization-msgs python3-actionlib-msgs \
  python3-move-base-msgs libdiagnostic-updater-dev libdiagnostic-msgs-dev python3-diagnostic-msgs \
  libcgal-dev libeigen3-dev libnanoflann-dev robin-map-dev libtbb-dev libgmp-dev libmpfr-dev \
  libgtest-dev googletest libbenchmark-dev libpng-dev zlib1g-dev \
  rviz xvfb x11-utils \
  > /dev/null
