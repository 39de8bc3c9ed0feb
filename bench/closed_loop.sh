#!/usr/bin/env bash
# Closed-loop benchmark of the whole stack in the simulator (issue 5's targets): for each world,
#  1. `sparse_nav_offline simmap` maps it (the simulator core's robot drives a tour; the same
#     Mapper as the Slam nodelet, odometry only) -> MAP;
#  2. bench/closed_loop.launch runs Simulator + LaserBridge + Slam (localization on MAP) +
#     Planner + Controller, and nav_benchmark sends GOALS seeded random move_base goals, scored
#     against the simulator's ground truth.
# Usage: bench/closed_loop.sh [BUILD_DIR] [OUT_DIR]; env GOALS (50), SPEEDUP (20), WORLDS
# (default: the demo flat, plus ../shared/maps/{cave,maze,warehouse008} when present),
# SIMMAP_OPTS (extra simmap options, e.g. "--seed 2" or "--tour-mode random"), GOAL_SEED (1: the
# goals' seed), BOXES (1: a box the map does not know on the straight line to each goal, where
# a way to the goal keeps 0.4 m from it and the walls; issue 13), PEOPLE (N walking people in the
# simulator, seeded by GOAL_SEED; their contacts are reported apart from collisions),
# LOCKSTEP (1: the simulated clock waits at each scan for the Slam's pose of it, so the result
# does not depend on the machine's load; 0: the clock runs at SPEEDUP whatever the stack does),
# CLOSED_LOOP_PORT (the run's own ROS master; by default a free port picked at start: a fixed
# port collides with other users' launches, whose nodes of the same names replace ours).
set -eo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
out=${2:-$here/bench_out/closed_loop}
goals=${GOALS:-50}
speedup=${SPEEDUP:-20}
port=${CLOSED_LOOP_PORT:-$(python3 -c 'import socket; s=socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])')}
export PATH=/usr/bin:$PATH
# shellcheck disable=SC1091
source "$build/devel/setup.bash"
export ROS_PACKAGE_PATH=$here:${ROS_PACKAGE_PATH:-}
worlds=${WORLDS:-}
if [[ -z $worlds ]]; then
  worlds="$here/data/worlds/flat.yaml"
  for m in cave maze warehouse008; do
    [[ -f $here/../shared/maps/$m.yaml ]] && worlds="$worlds $here/../shared/maps/$m.yaml"
  done
fi
mkdir -p "$out"
for world in $worlds; do
  name=$(basename "$world" .yaml)
  start=auto
  # Every world's map from the coverage tour (the default): the goals are drawn anywhere in the
  # free space, and the flat's places tour leaves a corner unseen (bench/RESULTS.md, session 16).
  [[ $name == flat ]] && start=0.7,0.8,3.14
  echo "== $name: mapping ($start)"
  # shellcheck disable=SC2086
  "$build/bin/sparse_nav_offline" simmap --world "$world" --start "$start" \
    ${SIMMAP_OPTS:-} --out "$out/$name-map"
  start=$(python3 -c "import json,sys; print(','.join('%.4f' % v for v in json.load(open(sys.argv[1]))['start']))" "$out/$name-map/simmap.json")
  echo "== $name: $goals goals from $start"
  ROS_MASTER_URI=http://localhost:$port roslaunch -p "$port" "$here/bench/closed_loop.launch" world:="$world" map:="$out/$name-map/map" \
    start:="$start" out:="$out/$name.json" goals:="$goals" seed:="${GOAL_SEED:-1}" speedup:="$speedup" \
    box_on_line:="$([[ ${BOXES:-0} == 1 ]] && echo true || echo false)" people:="${PEOPLE:-0}" \
    lockstep:="$([[ ${LOCKSTEP:-1} == 1 ]] && echo true || echo false)" > "$out/$name.log" 2>&1 || true
  grep -E "nav_benchmark: .*(reached \(|boxes on the line)" "$out/$name.log" || echo "$name: no summary (see $out/$name.log)"
done
