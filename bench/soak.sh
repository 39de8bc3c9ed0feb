#!/usr/bin/env bash
# Soak benchmark (issue 17; not in CI): SOAK_HOURS (8) of simulated time in all, at SPEEDUP (20x:
# 8 h in ~25 min wall when the machine keeps up), split evenly over the demo flat and WORLD2
# (../shared/maps/maze.yaml). Per world: mapping (the Slam nodelet in mapping mode, goals within
# 3 m so that it explores step by step, drawn where its map shows observed free space, as a user
# would pick them in rviz: GOALS_ON_MAP=0 draws them anywhere; a quarter of the world's time),
# then localization on the map `sparse_nav_offline simmap` builds of it (as bench/closed_loop.sh;
# three quarters), both with a box on the line to each goal (BOXES=1) and PEOPLE (3) walking
# people. nav_benchmark sends seeded random move_base goals until the phase's sim time is used
# up; soak_monitor.py samples the manager's RSS and CPU, the Slam's ~stats and every
# ~callback_exceptions every SAMPLE (10) wall s. soak_report.py prints the table (first vs last
# hour: RSS, Slam ms per scan, manager CPU ms per scan; goals, collisions, aborts by reason,
# exceptions).
# ONLY (all): the phases to run, by name (e.g. ONLY=maze-localization; each world's map is made).
# MAP_KEEPS_UP (1): mapping with Slam forget_seen_through and hold_in_free_space (people and
# removed boxes leave no walls; 0: the Slam's defaults).
# LOCKSTEP (1): the simulated clock waits at each scan for the Slam's pose of it, so goals and
# aborts do not depend on the machine's load; where the stack cannot keep up with SPEEDUP the
# run takes longer than 25 min (each phase prints its wall time). LOCKSTEP_LAG (1): the clock runs
# on to the next scan while the Slam works on the last one and stops there until it is answered
# (the estimate at most one scan old); 0 stops at each scan (as bench/closed_loop.sh).
# Usage: bench/soak.sh [BUILD_DIR] [OUT_DIR]  (needs sparse_nav_nodelets, nav_benchmark and
# sparse_nav_offline built). Its own ROS master on SOAK_PORT, by default a free port picked at
# start (a fixed port once collided with another user's launch: nodes of the same name replace
# each other).
set -eo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
out=${2:-$here/bench_out/soak}
hours=${SOAK_HOURS:-8}
speedup=${SPEEDUP:-20}
port=${SOAK_PORT:-$(python3 -c 'import socket; s=socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])')}
world2=${WORLD2:-$here/../shared/maps/maze.yaml}
export PATH=/usr/bin:$PATH
# shellcheck disable=SC1091
source "$build/devel/setup.bash"
export ROS_PACKAGE_PATH=$here:${ROS_PACKAGE_PATH:-}
export ROS_MASTER_URI=http://localhost:$port
mkdir -p "$out"
per_world=$(python3 -c "print($hours * 3600 / 2)")
mapping_s=$(python3 -c "print(round($per_world / 4))")
localization_s=$(python3 -c "print(round($per_world * 3 / 4))")
box=$([[ ${BOXES:-1} == 1 ]] && echo true || echo false)
echo "soak: $hours sim h at ${speedup}x: per world $mapping_s s mapping + $localization_s s localization"

run_phase() {  # NAME WORLD START MAP(or "") SIM_S MAX_GOAL_DISTANCE GOALS_ON_MAP
  local name=$1 world=$2 start=$3 map=$4 sim_s=$5 dist=$6 on_map=$7
  [[ -z ${ONLY:-} || " $ONLY " == *" $name "* ]] || return 0
  ran+=("$name=$out/$name")
  echo "== $name ($(date +%H:%M:%S)): $sim_s sim s"
  local t0=$SECONDS
  roslaunch -p "$port" "$here/bench/soak.launch" world:="$world" map:="$map" start:="$start" \
    out:="$out/$name.json" seed:="${GOAL_SEED:-1}" speedup:="$speedup" sim_duration:="$sim_s" \
    max_goal_distance:="$dist" goals_on_map:="$on_map" box_on_line:="$box" people:="${PEOPLE:-3}" \
    lockstep:="$([[ ${LOCKSTEP:-1} == 1 ]] && echo true || echo false)" \
    lockstep_lag:="${LOCKSTEP_LAG:-1}" \
    map_keeps_up:="$([[ ${MAP_KEEPS_UP:-1} == 1 ]] && echo true || echo false)" \
    > "$out/$name.log" 2>&1 &
  local launch=$!
  python3 "$here/bench/soak_monitor.py" --out "$out/$name.csv" --period "${SAMPLE:-10}" \
    > "$out/$name.monitor.log" 2>&1 &
  local monitor=$!
  wait "$launch" || true
  echo "$name: $((SECONDS - t0)) s wall for $sim_s sim s"
  kill "$monitor" 2>/dev/null || true
  wait "$monitor" 2>/dev/null || true
  grep -E "nav_benchmark: .*reached \(" "$out/$name.log" || echo "$name: no summary (see $out/$name.log)"
}

ran=()
for world in "$here/data/worlds/flat.yaml" "$world2"; do
  name=$(basename "$world" .yaml)
  start=auto
  # Every world's map from the coverage tour (the default): the goals are drawn anywhere in the
  # free space, and the flat's places tour leaves a corner unseen (bench/RESULTS.md, session 16).
  [[ $name == flat ]] && start=0.7,0.8,3.14
  # The localization map first (offline, seconds): its start pose is the phases' start.
  "$build/bin/sparse_nav_offline" simmap --world "$world" --start "$start" \
    --out "$out/$name-map" > "$out/$name-simmap.log" 2>&1
  start=$(python3 -c "import json,sys; print(','.join('%.4f' % v for v in json.load(open(sys.argv[1]))['start']))" "$out/$name-map/simmap.json")
  run_phase "$name-mapping" "$world" "$start" "" "$mapping_s" 3.0 \
    "$([[ ${GOALS_ON_MAP:-1} == 1 ]] && echo true || echo false)"
  run_phase "$name-localization" "$world" "$start" "$out/$name-map/map" "$localization_s" 0.0 false
done
python3 "$here/bench/soak_report.py" "${ran[@]}" | tee "$out/report.md"
