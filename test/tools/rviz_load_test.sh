#!/usr/bin/env bash
# Each rviz config (rviz/*.rviz) opened as a user opens it, under Xvfb: rviz starts, stays up
# for LOAD_SECONDS, logs no ERROR and no "Failed to load" / plugin failure, and its window takes
# the screen (the saved window state: the 3D view is not a strip beside the docks). A screenshot
# of each is kept in OUT_DIR when given. Its own ROS master on a free port and its own display.
# Usage: rviz_load_test.sh DEVEL_SPACE [JUNIT.xml] [OUT_DIR]
devel=${1:?usage: rviz_load_test.sh DEVEL_SPACE [JUNIT.xml] [OUT_DIR]}
# shellcheck source=/dev/null
source "$devel/setup.bash" || { echo "cannot source $devel/setup.bash" >&2; exit 1; }
set -uo pipefail
# shellcheck source=junit.sh
source "$(cd "$(dirname "$0")" && pwd)/junit.sh"
junit_begin rviz_load
junit=${2:-}
shots=${3:-}
root=$(cd "$(dirname "$0")/../.." && pwd)
load_s=${LOAD_SECONDS:-8}
tmp=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null; done
  sleep 0.5
  for p in "${pids[@]}"; do kill -KILL "$p" 2> /dev/null; done
  rm -rf "$tmp"
}
trap cleanup EXIT

for tool in Xvfb rviz xwininfo; do
  if ! command -v "$tool" > /dev/null; then
    not_ok "$tool installed (scripts/install_deps.sh)"
    junit_end "$junit"
  fi
done

port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_LOG_DIR=$tmp/ros_log ROS_HOME=$tmp/ros_home
roscore -p "$port" > "$tmp/roscore.log" 2>&1 &
pids+=($!)
# A display nobody uses: the first free number from 200 (X locks /tmp/.X<N>-lock).
display=200
while [[ -e /tmp/.X$display-lock ]]; do display=$((display + 1)); done
Xvfb ":$display" -screen 0 1600x1000x24 -nolisten tcp > "$tmp/xvfb.log" 2>&1 &
pids+=($!)
export DISPLAY=:$display
for _ in $(seq 50); do xwininfo -root > /dev/null 2>&1 && break; sleep 0.2; done
for _ in $(seq 50); do rosnode list > /dev/null 2>&1 && break; sleep 0.2; done

for config in "$root"/rviz/*.rviz; do
  name=$(basename "$config" .rviz)
  log=$tmp/$name.log
  rviz -d "$config" > "$log" 2>&1 &
  rviz_pid=$!
  sleep "$load_s"
  if kill -0 "$rviz_pid" 2> /dev/null; then ok "$name.rviz: rviz is up after ${load_s} s"
  else not_ok "$name.rviz: rviz is up after ${load_s} s" "$(tail -c 400 "$log")"; fi
  if errors=$(grep -aE '\[ERROR\]|Failed to load|PluginlibFactory|could not be loaded' "$log"); then
    not_ok "$name.rviz: no error while loading" "$(head -c 600 <<< "$errors")"
  else ok "$name.rviz: no error while loading"; fi
  # The main window: the largest top-level window rviz opened.
  width=$(xwininfo -root -children 2> /dev/null | grep -i 'rviz' |
    grep -oE '[0-9]+x[0-9]+\+' | tr 'x+' '  ' | sort -k1 -n -r | head -n 1 | cut -d' ' -f1)
  if [[ -n $width && $width -ge 1200 ]]; then ok "$name.rviz: the window spans the screen ($width px)"
  else not_ok "$name.rviz: the window spans the screen" "widest rviz window: ${width:-none} px of 1600"; fi
  if [[ -n $shots ]] && command -v import > /dev/null; then
    mkdir -p "$shots" && import -window root "$shots/$name.png" 2> /dev/null
  fi
  kill "$rviz_pid" 2> /dev/null
  for _ in $(seq 25); do kill -0 "$rviz_pid" 2> /dev/null || break; sleep 0.2; done
  kill -KILL "$rviz_pid" 2> /dev/null
done
junit_end "$junit"
