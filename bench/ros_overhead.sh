#!/usr/bin/env bash
# ROS overhead of LaserBridge + Slam over the core (bench/ros_overhead.cpp) on the bundled
# Intel log: starts a private ROS master on a free port, runs the benchmark, stops the master.
#   Usage: bench/ros_overhead.sh [BUILD_DIR] [LOG]   (build target ros_overhead first)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
log=${2:-$root/data/intel-odom.log.gz}
export PATH=/usr/bin:$PATH
[ -x "$build/bin/ros_overhead" ] || { echo "build $build/bin/ros_overhead first" >&2; exit 2; }
# shellcheck disable=SC1091
set +u; source "$build/devel/setup.bash"; set -u
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://localhost:$port
export ROS_LOG_DIR=$(mktemp -d)
# Only warnings and errors from the nodelets: their INFO lines would bury the numbers.
echo "log4j.logger.ros=WARN" > "$ROS_LOG_DIR/rosconsole.config"
export ROSCONSOLE_CONFIG_FILE=$ROS_LOG_DIR/rosconsole.config
rosmaster --core -p "$port" > "$ROS_LOG_DIR/master.log" 2>&1 &
master=$!
trap 'kill "$master" 2>/dev/null; wait "$master" 2>/dev/null; rm -rf "$ROS_LOG_DIR"' EXIT
for _ in $(seq 100); do
  rosparam list > /dev/null 2>&1 && break
  sleep 0.1
done
"$build/bin/ros_overhead" "$log" "${@:3}"
