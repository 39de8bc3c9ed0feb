#!/usr/bin/env bash
# SLAM accuracy, speed and memory on the shared CARMEN logs (noisy odometry), three methods:
#   robust = the defaults: correlative search + point-to-line ICP, then batch loop closure;
#   front  = the same front end alone (--batch-loops off);
#   plain  = the poster's loop: odometry prior, then point-to-point ICP against the whole map
#            (--init none --icp point-to-point --batch-loops off).
# "median ms" / "p99 ms" are the front end's per-scan times; "batch ms" is the whole batch pass
# (loop search, optimisation, map rebuild), once per run. Prints a Markdown table (the one in
# bench/RESULTS.md).
#   Usage: bench/slam_datasets.sh [BUILD_DIR] [DATASETS_DIR]
#   Defaults: build, ../shared/datasets. Extra map options: SLAM_OPTS="--eps 0.15".
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
data=${2:-$root/../shared/datasets}
tool=$build/bin/sparse_nav_offline
[ -x "$tool" ] || { echo "build $tool first" >&2; exit 2; }
[ -d "$data" ] || { echo "no datasets at $data" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "| dataset | method | beams | ATE m | RPE(1) m | RPE(1) deg | RPE(50) m | median ms | p99 ms | batch ms | loops | map points | rejected | peak MiB |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for name in ${DATASETS:-intel aces fhw freiburg-101 csail}; do
  for method in ${METHODS:-robust front plain}; do
    opts=${SLAM_OPTS:-}
    [ "$method" = front ] && opts="$opts --batch-loops off"
    [ "$method" = plain ] && opts="$opts --init none --icp point-to-point --batch-loops off"
    out=$work/$name-$method
    # shellcheck disable=SC2086
    "$tool" map "$data/$name-odom.log.gz" --out "$out" --quiet $opts
    "$tool" eval "$data/$name-corrected.log.gz" "$out/trajectory.tum" --json "$out/eval.json" > /dev/null
    /usr/bin/python3 - "$name" "$method" "$out" <<'PY'
import json, sys
name, method, out = sys.argv[1:4]
s = json.load(open(out + "/stats.json"))
e = json.load(open(out + "/eval.json"))
t = s["per_scan_ms"]
b = s.get("batch")
batch_ms = f"{b['ms'] + b['rebuild_ms']:.0f}" if b else "-"
loops = str(b["loops"]) if b else "-"
print(f"| {name} | {method} | {s['beams']} | {e['ate_rmse_m']:.3f} | {e['rpe']['1']['trans_m']:.4f} | "
      f"{e['rpe']['1']['rot_deg']:.3f} | {e['rpe']['50']['trans_m']:.3f} | {t['median']:.3f} | {t['p99']:.3f} | "
      f"{batch_ms} | {loops} | {s['map_points']} | {s['rejected']} | {s['peak_rss_mib']:.1f} |")
PY
  done
done
