#!/usr/bin/env bash
# sparse_nav as an installed ROS package: installs a built tree into a temporary prefix, then,
# in a clean environment that knows only that prefix (its setup.bash, no source or devel space):
#   - the install space holds the libraries, headers, tools, nodelets.xml, launch, config, rviz
#     and the demo world;
#   - test/downstream, a catkin package with find_package(catkin REQUIRED COMPONENTS sparse_nav),
#     configures against the install space, builds, links the installed libsparse_nav_core and
#     runs (SparsePointMap, Pose2, computeAte, convexHull);
#   - rospack finds the package and its installed nodelets.xml (the five nodelets), and
#     roslaunch resolves sim.launch's files and parameters from the prefix;
#   - a nodelet manager (its own roscore on a free port) loads sparse_nav/LaserBridge and
#     sparse_nav/Planner from the installed library.
# Usage: install_test.sh BUILD_DIR [JUNIT.xml]   (BUILD_DIR built: cmake --build BUILD_DIR)
# Environment: KEEP_TMP=1 keeps the temporary directory (prefix, logs) for a look.
# (ROSCONSOLE_STDOUT_LINE_BUFFERED: the manager's log lines reach its log file at once.)
# The prefix is set by configuring BUILD_DIR with CMAKE_INSTALL_PREFIX=<temporary dir>, and the
# build's own CMAKE_INSTALL_PREFIX is put back at exit. `cmake --install --prefix` alone is not
# enough with catkin: it writes setup.bash & co. to the configured prefix (an absolute
# DESTINATION) and its sparse_navConfig.cmake looks for the libraries there first. Nothing is
# installed outside the temporary prefix (checked). Not inside run_tests: it reconfigures the
# build directory (scripts/test.sh runs it after run_tests).
set -uo pipefail
build=$(cd "${1:?usage: install_test.sh BUILD_DIR [JUNIT.xml]}" && pwd)
junit=${2:-}
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
# shellcheck source=junit.sh
source "$here/junit.sh"
junit_begin install

tmp=$(mktemp -d)
prefix=$tmp/install
pids=()  # the ROS processes started here (by start_ros), stopped in reverse order at exit
stop() {  # stop PID: SIGINT (roscore then stops its master and rosout), then TERM, then KILL
  local pid=$1 sig
  for sig in INT TERM KILL; do
    kill -"$sig" "$pid" 2> /dev/null || return 0
    for _ in $(seq 50); do kill -0 "$pid" 2> /dev/null || return 0; sleep 0.2; done
  done
}
cleanup() {
  local i child
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    children=$(pgrep -P "${pids[i]}" || true)
    stop "${pids[i]}"
    for child in $children; do stop "$child"; done
  done
  if [[ -n ${KEEP_TMP:-} ]]; then echo "install_test: kept $tmp"; else rm -rf "$tmp"; fi
}
trap cleanup EXIT

old_prefix=$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' "$build/CMakeCache.txt")
restore_prefix() {
  cmake -S "$root" -B "$build" -DCMAKE_INSTALL_PREFIX="$old_prefix" > "$tmp/restore.log" 2>&1 ||
    { echo "install_test: could not restore CMAKE_INSTALL_PREFIX=$old_prefix" >&2; cat "$tmp/restore.log" >&2; }
}
trap 'restore_prefix; cleanup' EXIT
if cmake -S "$root" -B "$build" -DCMAKE_INSTALL_PREFIX="$prefix" > "$tmp/configure.log" 2>&1 &&
    cmake --install "$build" > "$tmp/install.log" 2>&1; then
  ok "cmake --install into a temporary prefix ($(grep -c 'Installing:' "$tmp/install.log") files)"
else
  not_ok "cmake --install" "$(tail -c 600 "$tmp/configure.log") $(tail -c 600 "$tmp/install.log")"
  junit_end "$junit"
fi
if outside=$(grep -v "^$prefix/" "$build/install_manifest.txt") && [[ -n $outside ]]; then
  not_ok "nothing installed outside the prefix" "$outside"
else ok "nothing installed outside the prefix"; fi

missing=()
for f in setup.bash lib/libsparse_nav_core.so lib/libsparse_nav_planner.so lib/libsparse_nav_io.so lib/libsparse_nav_ros.so \
    lib/libsparse_nav_nodelets.so include/sparse_nav/core/slam/sparse_point_map.hpp \
    include/sparse_nav/io/map_file.hpp include/sparse_nav/ros/conversions.hpp \
    include/sparse_nav/GoToPlace.h lib/sparse_nav/sparse_nav_offline lib/sparse_nav/carmen_to_bag \
    lib/sparse_nav/bag_player lib/sparse_nav/nav_benchmark share/sparse_nav/package.xml \
    share/sparse_nav/nodelets.xml share/sparse_nav/cmake/sparse_navConfig.cmake \
    share/sparse_nav/launch/sim.launch share/sparse_nav/launch/offline_mapping.launch \
    share/sparse_nav/config/slam.yaml share/sparse_nav/config/places.yaml \
    share/sparse_nav/rviz/navigation.rviz share/sparse_nav/data/worlds/flat.yaml \
    share/sparse_nav/data/worlds/flat.pgm share/sparse_nav/data/worlds/flat.map; do
  [[ -e $prefix/$f ]] || missing+=("$f")
done
if [[ ${#missing[@]} -eq 0 ]]; then ok "the install space holds libraries, headers, tools and share/"
else not_ok "install space complete" "missing: ${missing[*]}"; fi
# Nothing of the source tree's private parts.
if [[ ! -e $prefix/include/sparse_nav/core/planner/site_index.hpp ]] &&
    [[ ! -e $prefix/include/sparse_nav/core/site_index.hpp ]] &&
    ! find "$prefix/include" -name '*.cpp' | grep -q .; then ok "no private header installed"
else not_ok "no private header installed"; fi

# A clean environment: Debian's ROS in /usr plus the prefix's setup.bash; nothing from the
# source tree, its build or devel space (CMAKE_PREFIX_PATH, ROS_PACKAGE_PATH, LD_LIBRARY_PATH).
in_prefix() {
  env -i HOME="$tmp" PATH=/usr/bin:/bin LANG=C.UTF-8 ROS_HOME="$tmp/ros_home" \
    ROS_LOG_DIR="$tmp/ros_log" ROSCONSOLE_STDOUT_LINE_BUFFERED=1 bash -c "source '$prefix/setup.bash' && cd '$tmp' && $1"
}

# The downstream package, built out of its source directory into $tmp.
if in_prefix "cmake -S '$root/test/downstream' -B '$tmp/downstream' -DCMAKE_BUILD_TYPE=Release" \
    > "$tmp/downstream_configure.log" 2>&1; then
  ok "downstream: find_package(catkin REQUIRED COMPONENTS sparse_nav) configures"
else
  not_ok "downstream configures" "$(grep -A5 -i 'error' "$tmp/downstream_configure.log" | head -c 800)"
fi
if grep -q "sparse_nav_DIR=$prefix/share/sparse_nav/cmake" "$tmp/downstream_configure.log" &&
    grep -q "sparse_nav_INCLUDE_DIRS=$prefix/include" "$tmp/downstream_configure.log"; then
  ok "downstream: sparse_nav found in the prefix (config and include dir)"
else
  not_ok "downstream: sparse_nav found in the prefix" "$(grep 'downstream:' "$tmp/downstream_configure.log")"
fi
if in_prefix "cmake --build '$tmp/downstream' -j2" > "$tmp/downstream_build.log" 2>&1; then
  ok "downstream: builds against the installed headers and libraries"
else
  not_ok "downstream builds" "$(grep -B2 -A8 -i 'error' "$tmp/downstream_build.log" | head -c 1200)"
fi
check=$(find "$tmp/downstream" -type f -name downstream_check -perm -u+x | head -n 1)
if [[ -n $check ]] && in_prefix "'$check'" > "$tmp/downstream_run.log" 2>&1 &&
    grep -q "downstream ok" "$tmp/downstream_run.log"; then
  ok "downstream: runs (SparsePointMap, Pose2, computeAte, convexHull)"
else
  not_ok "downstream runs" "$(head -c 600 "$tmp/downstream_run.log" 2> /dev/null)"
fi
if [[ -n $check ]] && in_prefix "ldd '$check'" | grep -q "libsparse_nav_core.so => $prefix/lib/"; then
  ok "downstream: links libsparse_nav_core.so of the prefix"
else
  not_ok "downstream links the prefix's core" "$(in_prefix "ldd '$check'" 2>&1 | grep sparse_nav)"
fi

# The package and its nodelets as ROS sees them from the install space.
if [[ $(in_prefix "rospack find sparse_nav" 2>&1) == "$prefix/share/sparse_nav" ]]; then
  ok "rospack find sparse_nav: the prefix's share/sparse_nav"
else not_ok "rospack find sparse_nav" "$(in_prefix "rospack find sparse_nav" 2>&1)"; fi
plugins=$(in_prefix "rospack plugins --attrib=plugin nodelet" 2>&1)
if grep -qx "sparse_nav $prefix/share/sparse_nav/nodelets.xml" <<< "$plugins"; then
  ok "rospack plugins: sparse_nav's nodelets.xml in the prefix"
else not_ok "rospack plugins --attrib=plugin nodelet" "$(grep sparse_nav <<< "$plugins")"; fi
xml=$(awk '$1 == "sparse_nav" { print $2 }' <<< "$plugins")
n=$(grep -cE 'class name="sparse_nav/(LaserBridge|Slam|Planner|Controller|Simulator)"' "${xml:-/dev/null}")
if [[ $n -eq 5 ]]; then ok "the installed nodelets.xml declares the five sparse_nav nodelets"
else not_ok "the installed nodelets.xml declares the five nodelets" "$n found in ${xml:-nothing}"; fi
if in_prefix "roslaunch --files sparse_nav sim.launch rviz:=false" > "$tmp/files.txt" 2>&1 &&
    ! grep -v "^$prefix/share/sparse_nav/" "$tmp/files.txt" | grep -q . &&
    in_prefix "roslaunch --dump-params sparse_nav sim.launch rviz:=false" > "$tmp/params.txt" 2>&1 &&
    grep -q "$prefix/share/sparse_nav/data/worlds/flat.yaml" "$tmp/params.txt"; then
  ok "roslaunch sparse_nav sim.launch: its files and parameters resolve in the prefix"
else
  not_ok "roslaunch sim.launch resolves in the prefix" "$(head -c 600 "$tmp/files.txt") $(head -c 600 "$tmp/params.txt")"
fi

# A manager loads two nodelets from the installed library (its own master on a free port).
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
uri=http://127.0.0.1:$port
start_ros() {  # start_ros NAME COMMAND...: in the background, logged to $tmp/NAME.log; its pid
  local name=$1
  shift
  in_prefix "echo \$\$ > '$tmp/$name.pid' && export ROS_MASTER_URI=$uri && exec $*" \
    > "$tmp/$name.log" 2>&1 &
  disown
  for _ in $(seq 50); do [[ -s $tmp/$name.pid ]] && break; sleep 0.1; done
  pids+=("$(cat "$tmp/$name.pid")")
}
start_ros roscore roscore -p "$port"
for _ in $(seq 60); do in_prefix "ROS_MASTER_URI=$uri rosparam list" > /dev/null 2>&1 && break; sleep 0.5; done
start_ros manager /usr/lib/nodelet/nodelet manager __name:=manager
manager=$(cat "$tmp/manager.pid")
sleep 1
for nodelet in LaserBridge Planner; do
  start_ros "load_$nodelet" /usr/lib/nodelet/nodelet load "sparse_nav/$nodelet" manager "__name:=$nodelet"
done
loaded=0
for _ in $(seq 60); do
  if grep -q "LaserBridge: base_frame" "$tmp/manager.log" && grep -q "Planner:" "$tmp/manager.log"; then
    loaded=1
    break
  fi
  sleep 0.5
done
# The manager's process maps the library of the prefix (not a devel space's).
if [[ $loaded -eq 1 ]] && grep -q "$prefix/lib/libsparse_nav_nodelets.so" "/proc/$manager/maps"; then
  ok "nodelet manager loads sparse_nav/LaserBridge and sparse_nav/Planner from the prefix"
else
  not_ok "nodelet load from the prefix" "$(grep -ahE 'ERROR|Failed|LaserBridge|Planner' "$tmp"/manager.log "$tmp"/load_*.log | head -c 800)"
fi
junit_end "$junit"
