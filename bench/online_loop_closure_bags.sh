#!/usr/bin/env bash
# Issue 14 item 1, online loop closure: the five shared logs as bags (carmen_to_bag), replayed
# through the nodelets (launch/offline_mapping.launch) twice in the same run: loop_closure:=false
# (the baseline: the front end alone during the run, ~optimize at the end) and
# loop_closure:=true (the online back end during the run, ~optimize at the end). Prints per log
# the ATE (m) against the log's corrected poses of:
#   map LOG              sparse_nav_offline map on the CARMEN log (batch pass on): the reference
#   online final         the Slam's trajectory at the bag's end, before ~optimize (online.tum)
#   + ~optimize          the final trajectory after ~optimize (trajectory.tum), and its
#                        difference to map LOG in %
#   as published         each scan's pose as the Slam published it when the scan came
#                        (published.tum), loop closure off and on
# and the corrections made, the worker's time per loop search and per solve (the Slam's log),
# the scan callback's latency p99 (the ~optimize answer) and the replay's real-time factor, off
# and on.
# "worker at the end": the back end's scans and busy time when ~optimize came (it may lag behind
# a replay that runs hundreds of times faster than real time).
#   Usage: [MAX_RATE=R] bench/online_loop_closure_bags.sh [LOG ...]
#   (default: intel aces fhw freiburg-101 csail; MAX_RATE: bag_player's max_rate, no faster than
#   R times real time, both replays; default 0 = as fast as the Slam answers)
# Needs ../shared/datasets and a build (sparse_nav_offline, carmen_to_bag, bag_player, nodelets).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
data=$root/../shared/datasets
bin=$root/build/bin
export PATH=/usr/bin:$PATH
# shellcheck disable=SC1091
set +u; source "$root/build/devel/setup.bash"; set -u
work=${KEEP_DIR:-$(mktemp -d)}
[ -n "${KEEP_DIR:-}" ] || trap 'rm -rf "$work"' EXIT
ate() { "$bin/sparse_nav_offline" eval "$1" "$2" 2> /dev/null | awk '$1 == "ATE" && $2 == "rmse" { print $3 }'; }
# The ~optimize answer's "latency p50 A ms, p99 B ms" -> B; the replay's real-time factor.
p99() { python3 -c 'import json,re,sys; m=re.search(r"p99 ([0-9.]+) ms", json.load(open(sys.argv[1])).get("optimize",{}).get("message","")); print(m.group(1) if m else "-")' "$1" 2> /dev/null || echo -; }
rtf() { python3 -c 'import json,sys; print(round(json.load(open(sys.argv[1]))["real_time_factor"]))' "$1" 2> /dev/null || echo -; }
pct() { python3 -c 'import sys; a, b = float(sys.argv[1]), float(sys.argv[2]); print("%+.1f %%" % (100 * (a - b) / b))' "$1" "$2" 2> /dev/null || echo -; }
replay() {  # bag out loop_closure
  local port
  port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  ROS_MASTER_URI=http://127.0.0.1:$port ROS_LOG_DIR=$2.ros ROS_HOME=$2.home \
    roslaunch -p "$port" sparse_nav offline_mapping.launch bag:="$1" out:="$2" \
    loop_closure:="$3" max_rate:="${MAX_RATE:-0}" result_timeout:=60 > "$2.launch.log" 2>&1 || true
}
logs=("$@")
[ ${#logs[@]} -gt 0 ] || logs=(intel aces fhw freiburg-101 csail)
echo "| log | scans | map LOG | online final | + ~optimize | vs map LOG | as published, off | as published, on | corrections | loop search ms mean / max | solve ms mean / max | worker at the end | callback p99 ms off / on | real-time factor off / on |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for name in "${logs[@]}"; do
  log=$data/$name-odom.log.gz ref=$data/$name-corrected.log.gz w=$work/$name
  mkdir -p "$w"
  # csail's stamps repeat (six digits): carmen_to_bag refuses it without --rate (README).
  rate=(); [ "$name" = csail ] && rate=(--rate 5)
  "$bin/carmen_to_bag" "$log" "$w/x.bag" --quiet "${rate[@]}"
  "$bin/sparse_nav_offline" map "$log" --out "$w/log" --quiet
  replay "$w/x.bag" "$w/off" false
  replay "$w/x.bag" "$w/on" true
  ref_ate=$(ate "$ref" "$w/log/trajectory.tum")
  final=$(ate "$ref" "$w/on/trajectory.tum")
  worker=$(grep -a "online back end" "$w/on.launch.log" | tail -1 || true)
  corrections=$(grep -ac "online back end: correction" "$w/on.launch.log" || true)
  search=$(sed -n 's/.* \([0-9]*\) loop searches \([0-9.]*\) ms mean \([0-9.]*\) max.*/\2 \/ \3 (\1)/p' <<< "$worker")
  atend=$(sed -n 's/.*at ~optimize: \([0-9]*\) scans, .* busy \([0-9.]*\) s .*/\1 scans, busy \2 s/p' <<< "$worker")
  solve=$(sed -n 's/.* \([0-9]*\) solves \([0-9.]*\) ms mean \([0-9.]*\) max.*/\2 \/ \3 (\1)/p' <<< "$worker")
  echo "| $name | $(wc -l < "$w/log/trajectory.tum") | $ref_ate | $(ate "$ref" "$w/on/online.tum") | $final | $(pct "$final" "$ref_ate") | $(ate "$ref" "$w/off/published.tum") | $(ate "$ref" "$w/on/published.tum") | $corrections | ${search:--} | ${solve:--} | ${atend:--} | $(p99 "$w/off/replay.json") / $(p99 "$w/on/replay.json") | $(rtf "$w/off/replay.json") / $(rtf "$w/on/replay.json") |"
done
