#!/usr/bin/env bash
# Issue 14, ~optimize: the five shared logs as bags (carmen_to_bag), replayed through the
# nodelets (launch/offline_mapping.launch, ~optimize at the end), against `sparse_nav_offline
# map LOG` (the CARMEN log, batch pass on) and `map BAG` (the same bag, batch pass on). Prints
# per log the ATE against the reference of: the log; the bag offline; the nodelets after
# ~optimize; the nodelets' front end alone (`map BAG --batch-loops off`, what the Slam published
# during the run); the ~optimize answer and the replay's real-time factor.
#   Usage: bench/optimize_bags.sh [LOG ...]   (default: intel aces fhw freiburg-101 csail)
# Needs ../shared/datasets and a build (sparse_nav_offline, carmen_to_bag, bag_player, nodelets).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
data=$root/../shared/datasets
bin=$root/build/bin
export PATH=/usr/bin:$PATH
# shellcheck disable=SC1091
set +u; source "$root/build/devel/setup.bash"; set -u
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
ate() { "$bin/sparse_nav_offline" eval "$1" "$2" 2> /dev/null | awk '$1 == "ATE" && $2 == "rmse" { print $3 }'; }
logs=("$@")
[ ${#logs[@]} -gt 0 ] || logs=(intel aces fhw freiburg-101 csail)
echo "| log | scans | map LOG | map BAG | nodelets + ~optimize | nodelets vs map BAG | front end alone (as published) | ~optimize | replay real-time factor |"
echo "|---|---|---|---|---|---|---|---|---|"
for name in "${logs[@]}"; do
  log=$data/$name-odom.log.gz ref=$data/$name-corrected.log.gz w=$work/$name
  mkdir -p "$w"
  # csail's stamps repeat (six digits): carmen_to_bag refuses it without --rate (README).
  rate=(); [ "$name" = csail ] && rate=(--rate 5)
  "$bin/carmen_to_bag" "$log" "$w/x.bag" --quiet "${rate[@]}"
  "$bin/sparse_nav_offline" map "$log" --out "$w/log" --quiet
  "$bin/sparse_nav_offline" map "$w/x.bag" --out "$w/bag" --quiet
  "$bin/sparse_nav_offline" map "$w/x.bag" --out "$w/front" --batch-loops off --quiet
  port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  ROS_MASTER_URI=http://127.0.0.1:$port ROS_LOG_DIR=$w/log_ros ROS_HOME=$w/home \
    roslaunch -p "$port" sparse_nav offline_mapping.launch bag:="$w/x.bag" out:="$w/nodelets" \
    result_timeout:=60 > "$w/launch.log" 2>&1 || true
  answer=$(python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); print(r.get("optimize",{}).get("message","-").split(";")[0], "|", round(r["real_time_factor"]))' "$w/nodelets/replay.json" 2> /dev/null || echo "- | -")
  echo "| $name | $(wc -l < "$w/log/trajectory.tum") | $(ate "$ref" "$w/log/trajectory.tum") | $(ate "$ref" "$w/bag/trajectory.tum") | $(ate "$ref" "$w/nodelets/trajectory.tum") | $(ate "$w/bag/trajectory.tum" "$w/nodelets/trajectory.tum") | $(ate "$ref" "$w/front/trajectory.tum") | $answer |"
done
