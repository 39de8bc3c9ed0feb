#!/usr/bin/env bash
# Targets of issue 3 on one bag: (a) the nodelet pipeline (launch/offline_mapping.launch:
# bag_player -> LaserBridge -> Slam) gives the trajectory `sparse_nav_offline map` gives on the
# same bag (ATE between the two, and the largest position difference); (b) offline_mapping.launch
# finishes in well under the bag's duration (real-time factor = bag duration / wall time, of the
# replay alone and of the whole roslaunch including master start and shutdown). Each launch has
# its own ROS master on a free port.
#   Usage: bench/offline_vs_nodelet.sh [BAG] [REFERENCE_LOG]
#   Defaults: data/intel-odom.bag, data/intel-corrected.log.gz (for the ATE against the truth).
#   REPEAT=3 launches (the timing is noisy on a shared machine; all are printed).
# Needs a build with sparse_nav_offline, bag_player and the nodelets; sources build/devel.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bag=$(realpath "${1:-$root/data/intel-odom.bag}")
ref=${2:-$root/data/intel-corrected.log.gz}
tool=$root/build/bin/sparse_nav_offline
[ -x "$tool" ] || { echo "build $tool first" >&2; exit 2; }
export PATH=/usr/bin:$PATH
# shellcheck disable=SC1091
set +u; source "$root/build/devel/setup.bash"; set -u
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
ate() { "$tool" eval "$1" "$2" 2> /dev/null | awk '$1 == "ATE" && $2 == "rmse" { print $3 }'; }
# Largest position difference between two TUM files of the same scans, line by line.
maxdiff() {
  paste -d' ' "$1" "$2" | awk '{ d = sqrt(($2 - $10)^2 + ($3 - $11)^2); if (d > m) m = d }
    END { printf "%.3g", m }'
}

echo "bag: $bag ($(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(date -u +%F))"
"$tool" map "$bag" --out "$work/offline" --quiet
echo "sparse_nav_offline map: $(grep -o '"scans": [0-9]*' "$work/offline/stats.json"), wall $(grep -o '"wall_s": [0-9.]*' "$work/offline/stats.json" | cut -d' ' -f2) s"
[ -f "$ref" ] && echo "  ATE against $(basename "$ref"): $(ate "$ref" "$work/offline/trajectory.tum") m"

for run in $(seq "${REPEAT:-3}"); do
  out=$work/nodelets-$run
  port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  t0=$(date +%s.%N)
  ROS_MASTER_URI=http://127.0.0.1:$port ROS_LOG_DIR=$work/log ROS_HOME=$work/home \
    roslaunch -p "$port" sparse_nav offline_mapping.launch bag:="$bag" out:="$out" > "$work/launch-$run.log" 2>&1
  t1=$(date +%s.%N)
  python3 - "$out/replay.json" "$t0" "$t1" "$run" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
total = float(sys.argv[3]) - float(sys.argv[2])
print(f"launch {sys.argv[4]}: {r['scans']} scans, {r['results']} results, {r['dropped']} dropped; "
      f"bag {r['bag_duration_s']:.1f} s; replay {r['replay_wall_s']:.2f} s wall "
      f"(real-time factor {r['real_time_factor']:.0f}); whole roslaunch {total:.2f} s "
      f"(real-time factor {r['bag_duration_s'] / total:.0f}); result wait median "
      f"{r['result_wait_ms']['median']:.2f} ms, p99 {r['result_wait_ms']['p99']:.2f} ms")
PY
  echo "  nodelets vs offline: ATE $(ate "$work/offline/trajectory.tum" "$out/trajectory.tum") m, max position difference $(maxdiff "$work/offline/trajectory.tum" "$out/trajectory.tum") m, lines $(wc -l < "$out/trajectory.tum")"
done
[ -f "$ref" ] && echo "  nodelets ATE against $(basename "$ref"): $(ate "$ref" "$work/nodelets-1/trajectory.tum") m"
