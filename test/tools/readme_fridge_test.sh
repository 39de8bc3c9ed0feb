#!/usr/bin/env bash
# The README's "Move to the fridge!" lines, run literally through the ROS command-line tools:
#   roslaunch sparse_nav sim.launch map:=$PWD/data/worlds/flat.map   (here with rviz:=false)
#   rosservice call /planner/go_to_place Fridge
# then the box line of the README (rostopic pub ... /simulator/add_obstacle) and the fridge
# again from the living room, and ~save_place. Checks what a user sees: the service answers
# success, the controller's status ends SUCCEEDED, the robot stands at the fridge
# (ground_truth within 0.10 m), no collision. It fails when a Python message module the tools
# need is missing (scripts/install_deps.sh installs them). Its own ROS master on a free port.
# Usage: readme_fridge_test.sh DEVEL_SPACE [JUNIT.xml]
# It sources DEVEL_SPACE/setup.bash itself, as the README tells a user to: catkin's run_tests
# environment is the one cached at configure time, whose PYTHONPATH lacks the devel space's
# generated Python services (sparse_nav.srv) unless a shell had sourced it before cmake ran.
devel=${1:?usage: readme_fridge_test.sh DEVEL_SPACE [JUNIT.xml]}
# shellcheck source=/dev/null
source "$devel/setup.bash" || { echo "cannot source $devel/setup.bash" >&2; exit 1; }
set -uo pipefail
# shellcheck source=junit.sh
source "$(cd "$(dirname "$0")" && pwd)/junit.sh"
junit_begin readme_fridge

junit=${2:-}
root=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)

port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_LOG_DIR=$tmp/ros_log ROS_HOME=$tmp/ros_home
cd "$root" || exit 1
roslaunch -p "$port" sparse_nav sim.launch map:="$PWD/data/worlds/flat.map" rviz:=false \
  places_file:="$tmp/places.yaml" > "$tmp/launch.log" 2>&1 &
launch=$!
cleanup() {
  kill -INT "$launch" 2> /dev/null
  for _ in $(seq 50); do kill -0 "$launch" 2> /dev/null || break; sleep 0.2; done
  kill -KILL "$launch" 2> /dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT

# The stack is up when the planner answers (its graph is built from the loaded map).
up=0
for _ in $(seq 120); do
  if rosservice call /planner/go_to_place NoSuchPlace > "$tmp/probe.txt" 2>&1 &&
      grep -q "unknown place" "$tmp/probe.txt"; then up=1; break; fi
  sleep 0.5
done
if [[ $up -eq 1 ]]; then ok "sim.launch up: rosservice answers"
else not_ok "sim.launch up" "$(tail -c 400 "$tmp/probe.txt") / $(grep -a ERROR "$tmp/launch.log" | head -c 400)"; fi

# status: the controller's last GoalStatus; waits until it is no longer ACTIVE (or 120 s).
wait_done() {
  for _ in $(seq 240); do
    if timeout 5 rostopic echo -n 1 /controller/status > "$tmp/status.txt" 2>&1 &&
        ! grep -q '^status: 1$' "$tmp/status.txt"; then return 0; fi
    sleep 0.5
  done
  return 1
}
at() {  # at X Y: the ground truth within 0.10 m of (X, Y)
  timeout 10 rostopic echo -n 1 /ground_truth/pose/pose/position > "$tmp/truth.txt" 2>&1
  python3 - "$1" "$2" "$tmp/truth.txt" << 'EOF'
import math, re, sys
text = open(sys.argv[3]).read()
x = float(re.search(r"x: (\S+)", text).group(1)); y = float(re.search(r"y: (\S+)", text).group(1))
d = math.hypot(x - float(sys.argv[1]), y - float(sys.argv[2]))
print("%.3f" % d); sys.exit(0 if d <= 0.10 else 1)
EOF
}
go() {  # go PLACE X Y
  if rosservice call /planner/go_to_place "$1" > "$tmp/go.txt" 2>&1 && grep -q "success: True" "$tmp/go.txt"
  then ok "rosservice call /planner/go_to_place $1: success"
  else not_ok "rosservice call /planner/go_to_place $1" "$(head -c 400 "$tmp/go.txt")"; return; fi
  sleep 1
  if wait_done && grep -q '^status: 3$' "$tmp/status.txt"; then ok "$1: controller SUCCEEDED"
  else not_ok "$1: controller SUCCEEDED" "$(head -c 400 "$tmp/status.txt")"; fi
  if d=$(at "$2" "$3"); then ok "$1: the robot is there ($d m)"; else not_ok "$1: the robot is there" "$d m"; fi
}

go Fridge 6.25 3.6
go LivingRoom 3.5 3.0
if rostopic pub -1 /simulator/add_obstacle geometry_msgs/PointStamped \
    '{header: {frame_id: map}, point: {x: 4.97, y: 2.65}}' > "$tmp/pub.txt" 2>&1
then ok "rostopic pub /simulator/add_obstacle"; else not_ok "rostopic pub" "$(head -c 400 "$tmp/pub.txt")"; fi
sleep 2
go Fridge 6.25 3.6  # the box is in the living room's door to the kitchen: the other way
if timeout 5 rostopic echo -n 1 /collisions > "$tmp/coll.txt" 2>&1 && grep -q '^data: 0$' "$tmp/coll.txt"
then ok "no collision"; else not_ok "no collision" "$(head -c 200 "$tmp/coll.txt")"; fi
if rosservice call /planner/save_place AtTheFridge > "$tmp/save.txt" 2>&1 &&
    grep -q "success: True" "$tmp/save.txt" && grep -q "AtTheFridge:" "$tmp/places.yaml"
then ok "rosservice call /planner/save_place AtTheFridge: written"
else not_ok "save_place" "$(head -c 400 "$tmp/save.txt")"; fi

junit_end "$junit"
