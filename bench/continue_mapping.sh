#!/usr/bin/env bash
# Issue 14 item 3, continued mapping: a bag mapped in two sessions through the nodelets against
# one uninterrupted run, both with ~optimize at the end (launch/offline_mapping.launch):
#   whole:     every scan, ~optimize;
#   session 1: the bag's first scans (bag_player first_scan/scan_count), no ~optimize (or with
#              it: the "s1 optimized" column); bag_player's ~save_map writes DIR/map, the map
#              file with its record of scans and the robot's pose;
#   session 2: a new roslaunch, so a new Slam whose odometry chain starts anew, with
#              map_file:=session 1's map (mapping mode continues it, starting at the saved pose)
#              and the remaining scans; ~optimize at the end covers both sessions' scans;
#              whole_trajectory:=true writes every pose of both sessions.
# Prints per split the ATE (sparse_nav_offline eval against the reference log) of each, the
# ratio two sessions / whole, the map file's size and the replays' ~optimize answers.
#   Usage: bench/continue_mapping.sh [BAG REFERENCE]   (default: the bundled Intel bag and log)
#   SPLITS="0.5 0.33 0.67" picks where session 1 ends (fraction of the bag's scans; default 0.5)
# Needs a build (bag_player, sparse_nav_offline, the nodelets); not ../shared.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$root/build/bin
bag=${1:-$root/data/intel-odom.bag}
ref=${2:-$root/data/intel-corrected.log.gz}
export PATH=/usr/bin:$PATH
# shellcheck disable=SC1091
set +u; source "$root/build/devel/setup.bash"; set -u
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
ate() { "$bin/sparse_nav_offline" eval "$ref" "$1" 2> /dev/null | awk '$1 == "ATE" && $2 == "rmse" { print $3 }'; }
answer() { python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); print(r.get("optimize",{}).get("message","-").split(";")[0] if r["ok"] else "FAILED: " + r["reason"])' "$1/replay.json" 2> /dev/null || echo "no replay.json"; }
replay() {  # replay OUT [launch args...]
  local out=$1; shift
  local port
  port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  ROS_MASTER_URI=http://127.0.0.1:$port ROS_LOG_DIR=$out.ros ROS_HOME=$out.home \
    roslaunch -p "$port" sparse_nav offline_mapping.launch bag:="$bag" out:="$out" \
    result_timeout:=60 "$@" > "$out.launch.log" 2>&1 || true
}
scans=$(python3 -c 'import rosbag,sys; print(rosbag.Bag(sys.argv[1]).get_message_count(topic_filters=["/scan", "scan"]))' "$bag")
echo "bag $bag ($scans scans), reference $ref; $(date -u '+%F %H:%M UTC'), commit $(git -C "$root" rev-parse --short HEAD), load:$(uptime | sed 's/.*load average://')"
replay "$work/whole"
whole=$(ate "$work/whole/trajectory.tum")
echo "whole run: ATE $whole m, $(wc -l < "$work/whole/trajectory.tum") poses; ~optimize: $(answer "$work/whole")"
echo "| split (session 1 scans) | s1 optimized | whole ATE (m) | two sessions ATE (m) | ratio | session 1 map file | session 2 poses | session 2 ~optimize |"
echo "|---|---|---|---|---|---|---|---|"
for split in ${SPLITS:-0.5}; do
  n1=$(python3 -c "print(round($scans * $split))")
  for optimize1 in false true; do
    s1=$work/s1_${split}_$optimize1 s2=$work/s2_${split}_$optimize1
    replay "$s1" scan_count:="$n1" optimize:="$optimize1"
    replay "$s2" first_scan:="$n1" map_file:="$s1/map" whole_trajectory:=true
    two=$(ate "$s2/trajectory.tum")
    ratio=$(python3 -c "print('%.3f' % ($two / $whole))" 2> /dev/null || echo "-")
    size=$(stat -c %s "$s1/map" 2> /dev/null || echo 0)
    echo "| $split ($n1) | $optimize1 | $whole | $two | $ratio | $((size / 1024)) KiB | $(wc -l < "$s2/trajectory.tum") | $(answer "$s2") |"
  done
done
