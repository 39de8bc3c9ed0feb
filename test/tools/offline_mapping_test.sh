#!/usr/bin/env bash
# End-to-end test of launch/offline_mapping.launch: the first 200 scans of the bundled Intel log
# as a bag (carmen_to_bag), replayed into the LaserBridge + Slam nodelets by bag_player with
# flow control. Checks the contract: roslaunch exits 0, DIR/{map,map.pgm,map.yaml,
# trajectory.tum} exist, one trajectory line per scan in the bag, no scan dropped; and that the
# nodelet pipeline's trajectory is sparse_nav_offline's on the same bag (ATE between them
# <= 1 cm), both with the batch loop closure (~optimize at the replay's end, the tool's default);
# the same for the scan_tools demo bag (no odometry, no tf). Its own ROS master on a free port, so it can run beside other ROS tests.
# Usage: offline_mapping_test.sh BUILD_BIN_DIR [JUNIT.xml]  (needs the devel space's env, as
# run_tests gives it, or `source build/devel/setup.bash`).
set -uo pipefail
# shellcheck source=junit.sh
source "$(cd "$(dirname "$0")" && pwd)/junit.sh"
junit_begin offline_mapping

bindir=${1:?usage: $0 BUILD_BIN_DIR [JUNIT.xml]}
junit=${2:-}
bindir=$(cd "$bindir" && pwd)
root=$(cd "$(dirname "$0")/../.." && pwd)
log=$root/data/intel-odom.log.gz
scans=200
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT


"$bindir/carmen_to_bag" "$log" "$tmp/head.bag" --max-scans $scans --quiet
if [[ -s $tmp/head.bag ]]; then ok "carmen_to_bag: $scans scans"; else not_ok "carmen_to_bag: $scans scans"; fi

port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_LOG_DIR=$tmp/ros_log ROS_HOME=$tmp/ros_home
out=$tmp/out
timeout 600 roslaunch -p "$port" sparse_nav offline_mapping.launch bag:="$tmp/head.bag" out:="$out" \
  > "$tmp/launch.log" 2>&1
rc=$?
grep -a 'bag_player: .* scans, ' "$tmp/launch.log" | sed 's/^/# /'
if [[ $rc -eq 0 ]]; then ok "roslaunch exits 0"; else not_ok "roslaunch exits 0" "exit $rc: $(tail -c 600 "$tmp/launch.log")"; fi
for f in map map.pgm map.yaml trajectory.tum replay.json; do
  if [[ -s $out/$f ]]; then ok "wrote $f"; else not_ok "wrote $f" "$(grep -a 'ERROR' "$tmp/launch.log" | head -c 600)"; fi
done
lines=$({ wc -l < "$out/trajectory.tum"; } 2> /dev/null)
if [[ $lines -eq $scans ]]; then ok "trajectory.tum: one line per scan ($scans)"
else not_ok "trajectory.tum: one line per scan" "got '$lines', expected $scans"; fi
if grep -qs '"dropped": 0,' "$out/replay.json" && grep -qs "\"results\": $scans," "$out/replay.json" &&
    grep -qs '"ok": true' "$out/replay.json"; then ok "replay.json: $scans results, none dropped"
else not_ok "replay.json: none dropped" "$(cat "$out/replay.json" 2> /dev/null)"; fi
if head -c 2 "$out/map.pgm" 2> /dev/null | grep -q P5 && grep -qs '^image: map.pgm$' "$out/map.yaml" &&
    grep -qs '^resolution: 0.05$' "$out/map.yaml"; then ok "map.pgm / map.yaml in map_server format"
else not_ok "map.pgm / map.yaml" "$(head -c 300 "$out/map.yaml" 2> /dev/null)"; fi
if head -c 8 "$out/map" 2> /dev/null | grep -q 'SNAVMAP'; then ok "map is a sparse map file"
else not_ok "map is a sparse map file"; fi

# Same bag, same trajectory: the offline tool uses the nodelets' conversions and entry point.
"$bindir/sparse_nav_offline" map "$tmp/head.bag" --out "$tmp/offline" --quiet 2> "$tmp/offline.stderr"
ate=$("$bindir/sparse_nav_offline" eval "$tmp/offline/trajectory.tum" "$out/trajectory.tum" \
  2> "$tmp/eval.stderr" | awk '$1 == "ATE" && $2 == "rmse" { print $3 }')
if [[ -n $ate ]] && awk -v a="$ate" 'BEGIN { exit !(a <= 0.01) }'; then
  ok "nodelet pipeline vs sparse_nav_offline on the same bag: ATE $ate m <= 0.01 m"
else
  not_ok "nodelet pipeline vs sparse_nav_offline: ATE <= 0.01 m" "got '$ate': $(cat "$tmp/offline.stderr" "$tmp/eval.stderr" | head -c 300)"
fi

# Issue 14: both results above are the batch loop closure's (the Slam's ~optimize at the
# replay's end, the tool's default pass): replay.json carries the answer, and the front end
# alone (--batch-loops off) is a different trajectory.
"$bindir/sparse_nav_offline" map "$tmp/head.bag" --out "$tmp/front" --batch-loops off --quiet 2> /dev/null
moved=$("$bindir/sparse_nav_offline" eval "$tmp/front/trajectory.tum" "$out/trajectory.tum" \
  2> /dev/null | awk '$1 == "ATE" && $2 == "rmse" { print $3 }')
if grep -qs '"optimize": {' "$out/replay.json" && grep -qs '"message": "200 scans, ' "$out/replay.json" &&
    [[ -n $moved ]] && awk -v a="$moved" 'BEGIN { exit !(a > 0.01) }'; then
  ok "~optimize ran at the replay's end: 200 scans corrected, ATE $moved m from the front end alone"
else
  not_ok "~optimize ran at the replay's end" "moved '$moved': $(grep -a -A 3 '"optimize"' "$out/replay.json" | head -c 400)"
fi

# Issue 17: the same 200 scans with the first stamp at 1 ms (stamps under the Slam's 1 s
# time_jump_tolerance made its time-jump rule throw "Time is out of dual 32-bit range" and the
# nodelet manager die). Through scripts/offline_mapping.sh (roslaunch + the replay.json verdict):
# exit 0, every scan mapped, and the trajectory sparse_nav_offline gives on the same bag.
"$bindir/carmen_to_bag" "$log" "$tmp/early.bag" --max-scans $scans --start-at 0.001 --quiet
timeout 300 bash "$root/scripts/offline_mapping.sh" "$tmp/early.bag" "$tmp/early" \
  > "$tmp/early.log" 2>&1
rc=$?
grep -a 'bag_player: .* scans, ' "$tmp/early.log" | sed 's/^/# /'
lines=$({ wc -l < "$tmp/early/trajectory.tum"; } 2> /dev/null)
first=$(awk 'NR == 1 { print $1 }' "$tmp/early/trajectory.tum" 2> /dev/null)
if [[ $rc -eq 0 && $lines -eq $scans ]] && grep -qs '"dropped": 0,' "$tmp/early/replay.json" &&
    ! grep -aq 'out of dual 32-bit range\|sparse_nav_manager-[0-9]*\] process has died' "$tmp/early.log"; then
  ok "bag from t = 1 ms (first stamp $first): offline_mapping.sh exits 0, $scans lines, none dropped"
else
  not_ok "bag from t = 1 ms: exit 0, $scans lines" "exit $rc, $lines lines: $(grep -a 'ERROR\|died\|what()' "$tmp/early.log" | head -c 800)"
fi
"$bindir/sparse_nav_offline" map "$tmp/early.bag" --out "$tmp/early-offline" --quiet 2> /dev/null
ate=$("$bindir/sparse_nav_offline" eval "$tmp/early-offline/trajectory.tum" "$tmp/early/trajectory.tum" \
  2> /dev/null | awk '$1 == "ATE" && $2 == "rmse" { print $3 }')
if [[ -n $ate ]] && awk -v a="$ate" 'BEGIN { exit !(a <= 0.01) }'; then
  ok "bag from t = 1 ms: nodelets vs sparse_nav_offline ATE $ate m <= 0.01 m"
else not_ok "bag from t = 1 ms: nodelets vs sparse_nav_offline" "got '$ate'"; fi

# Issue 17: a Slam that stops answering mid-replay. The bag: the 200 scans, with odometry (tf
# and odom) only up to the 50th, so from the 51st on the Slam waits for odometry that never
# comes and sends no pose (before: bag_player waited result_timeout for each of the remaining
# 150 scans, the replay hung).
/usr/bin/python3 - "$tmp/head.bag" "$tmp/stops.bag" <<'PY'
import sys
import rosbag
scans = 0
with rosbag.Bag(sys.argv[1]) as src, rosbag.Bag(sys.argv[2], 'w') as dst:
    for topic, msg, t in src.read_messages():
        if topic.lstrip('/') == 'scan':
            scans += 1
        elif topic.lstrip('/') in ('tf', 'odom') and scans >= 50:
            continue
        dst.write(topic, msg, t)
PY
# (a) Answers nothing: give_up_after:=3 scans of result_timeout:=1 s.
start_a=$SECONDS
timeout 120 bash "$root/scripts/offline_mapping.sh" "$tmp/stops.bag" "$tmp/silent" result_timeout:=1 \
  give_up_after:=3 > "$tmp/silent.log" 2>&1
rc=$?
took=$((SECONDS - start_a))
if [[ $rc -eq 1 && $took -le 60 ]] && grep -qs '"ok": false' "$tmp/silent/replay.json" &&
    grep -qs '"results": 50,' "$tmp/silent/replay.json" &&
    grep -qs '"reason": "no result for 3 consecutive scans' "$tmp/silent/replay.json"; then
  ok "Slam silent from scan 51: gives up after 3 scans, offline_mapping.sh exits 1 in ${took} s, replay.json ok false with the reason"
else
  not_ok "Slam silent from scan 51: gives up after 3 scans, exit 1" \
    "exit $rc after ${took} s: $(head -c 700 "$tmp/silent/replay.json" 2> /dev/null) $(grep -a 'ERROR' "$tmp/silent.log" | head -c 300)"
fi

# (b) Gone: the nodelet manager killed while bag_player waits for scan 51's pose (default
# result_timeout 10 s): it must notice within seconds, not after the timeouts.
bash "$root/scripts/offline_mapping.sh" "$tmp/stops.bag" "$tmp/killed" > "$tmp/killed.log" 2>&1 &
wrapper=$!
manager_pid=
# (Not from the launch's output: the nodes' stdout reaches the file only when they exit.)
for _ in $(seq 1 120); do  # up to 60 s for the pipeline to come up
  pid=$(rosnode info /sparse_nav_manager 2> /dev/null | awk '$1 == "Pid:" { print $2 }')
  if [[ -n $pid ]] && kill -0 "$pid" 2> /dev/null && rosnode list 2> /dev/null | grep -qx /bag_player; then
    manager_pid=$pid
    break
  fi
  sleep 0.5
done
sleep 4  # the pipeline is up within 1 s, then the 50 scans with odometry take well under 1 s
killed_at=$SECONDS
if [[ -n $manager_pid ]]; then kill -9 "$manager_pid"; fi
ended=
for _ in $(seq 1 300); do  # up to 30 s
  if ! kill -0 "$wrapper" 2> /dev/null; then ended=1; break; fi
  sleep 0.1
done
took=$((SECONDS - killed_at))
if [[ -z $ended ]]; then
  # Ours to stop: the wrapper's roslaunch (SIGINT shuts its nodes down), then the wrapper.
  pkill -INT -P "$wrapper" 2> /dev/null; sleep 5; kill "$wrapper" 2> /dev/null
fi
wait "$wrapper"
rc=$?
if [[ -n $manager_pid && -n $ended && $rc -eq 1 && $took -le 10 ]] &&
    grep -qs '"ok": false' "$tmp/killed/replay.json" &&
    grep -qs '"reason": "the Slam is gone' "$tmp/killed/replay.json"; then
  ok "Slam killed mid-replay: offline_mapping.sh exits 1 ${took} s after, replay.json ok false, reason given"
else
  not_ok "Slam killed mid-replay: exit 1 within 10 s, replay.json ok false" \
    "manager pid '$manager_pid', ended '${ended}', exit $rc after ${took} s: $(head -c 700 "$tmp/killed/replay.json" 2> /dev/null)"
fi

# A bag without odometry and without tf (the scan_tools demo bag): use_odometry:=false, the
# laser assumed at the base origin by both tools.
demo=$root/data/scan_tools_demo.bag
timeout 600 roslaunch -p "$port" sparse_nav offline_mapping.launch bag:="$demo" out:="$tmp/demo" \
  use_odometry:=false > "$tmp/demo.log" 2>&1
rc=$?
grep -a 'bag_player: .* scans, ' "$tmp/demo.log" | sed 's/^/# /'
lines=$({ wc -l < "$tmp/demo/trajectory.tum"; } 2> /dev/null)
if [[ $rc -eq 0 && $lines -eq 360 ]] && grep -qs '"dropped": 0,' "$tmp/demo/replay.json"; then
  ok "demo bag (no odometry, no tf), use_odometry:=false: 360 lines, none dropped"
else not_ok "demo bag: 360 lines, none dropped" "exit $rc, $lines lines: $(grep -a 'ERROR\|WARN' "$tmp/demo.log" | head -c 600)"; fi
"$bindir/sparse_nav_offline" map "$demo" --out "$tmp/demo-offline" --quiet 2> /dev/null
ate=$("$bindir/sparse_nav_offline" eval "$tmp/demo-offline/trajectory.tum" "$tmp/demo/trajectory.tum" \
  2> /dev/null | awk '$1 == "ATE" && $2 == "rmse" { print $3 }')
if [[ -n $ate ]] && awk -v a="$ate" 'BEGIN { exit !(a <= 0.01) }'; then
  ok "demo bag: nodelets vs sparse_nav_offline ATE $ate m <= 0.01 m"
else not_ok "demo bag: nodelets vs sparse_nav_offline" "got '$ate'"; fi

junit_end "$junit"
