#!/usr/bin/env bash
# The 3D sparse map (sparse_nav_offline map3d) on ../shared/datasets/balm-realworld: eps_D 0.2 m
# and 2 m, each with the constant-velocity prior (--prior none) and with the dataset's own poses
# as the motion prior (--prior poses.tum, increments only, as odometry would be), scored with
# eval --se3 against poses.tum (the dataset's lidar-inertial odometry: not surveyed truth). Then
# the map growth when the first 20 scans are driven again (forwards, then backwards).
# Prints one markdown table row per run. Usage: bench/map3d_balm.sh [BIN_DIR] [DATA_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$root/build/bin}/sparse_nav_offline
data=${2:-$root/../shared/datasets/balm-realworld}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
py=/usr/bin/python3

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load $(cut -d' ' -f1-3 /proc/loadavg), $(date -u '+%Y-%m-%d %H:%M UTC')"
echo
echo "| eps_D | prior | registered | map points | wall ms median / p90 / p99 | CPU ms median / p90 / p99 | peak RSS MiB | ATE m | RPE(1) m / deg | RPE(10) m / deg |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for eps in 0.2 2; do
  for prior in none poses.tum; do
    arg=$prior
    [[ $prior == poses.tum ]] && arg=$data/poses.tum
    out=$tmp/run_${eps}_$prior
    "$bin" map3d "$data" --out "$out" --eps "$eps" --prior "$arg" --stamps "$data/poses.tum" --quiet
    "$bin" eval "$data/poses.tum" "$out/trajectory.tum" --se3 --json "$out/eval.json" > /dev/null
    $py - "$out/stats.json" "$out/eval.json" "$eps" "$prior" << 'PY'
import json, sys
s, e = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
t, c = s["per_scan_ms"], s["cpu_ms"]
r1, r10 = e["rpe"]["1"], e["rpe"]["10"]
print(f"| {sys.argv[3]} | {sys.argv[4]} | {s['registered']}/{s['scans']} | {s['map_points']} "
      f"| {t['median']:.1f} / {t['p90']:.1f} / {t['p99']:.1f} "
      f"| {c['median']:.1f} / {c['p90']:.1f} / {c['p99']:.1f} | {s['peak_rss_mib']:.0f} "
      f"| {e['ate_rmse_m']:.4f} | {r1['trans_m']:.4f} / {r1['rot_deg']:.3f} "
      f"| {r10['trans_m']:.4f} / {r10['rot_deg']:.3f} |")
PY
    if [[ $eps == 0.2 && $prior == none ]]; then stages=$out/stats.json; cp "$stages" "$tmp/stages.json"; fi
  done
done

$py - "$tmp/stages.json" << 'PY'
import json, statistics, sys
s = json.load(open(sys.argv[1]))
scans = s["per_scan"][1:]  # the first scan only seeds the map
parts = ", ".join(f"{k} {statistics.median(e['stage_ms'][k] for e in scans):.1f}"
                  for k in ("subsample", "search", "coarse", "fine", "insert"))
print(f"\neps_D 0.2, no prior: stage medians (ms, wall) {parts}; read_ms median "
      f"{s['read_ms']['median']:.1f}, p90 {s['read_ms']['p90']:.1f}; mean registration points "
      f"{s['mean_icp_points']:.0f}")
PY

# Map growth: scans 0-19, then the same 20 again backwards (a continuous path), eps_D 0.2 m.
mkdir -p "$tmp/first20" "$tmp/redrive"
for i in $(seq 0 19); do
  n=$(printf %03d "$i")
  r=$(printf %03d $((19 - i)))
  ln -s "$data/scan_$n.pcd" "$tmp/first20/a_$n.pcd"
  ln -s "$data/scan_$n.pcd" "$tmp/redrive/a_$n.pcd"
  ln -s "$data/scan_$r.pcd" "$tmp/redrive/b_$n.pcd"
done
"$bin" map3d "$tmp/first20" --out "$tmp/f20" --quiet
"$bin" map3d "$tmp/redrive" --out "$tmp/rd" --quiet
$py - "$tmp/f20/stats.json" "$tmp/rd/stats.json" << 'PY'
import json, sys
a, b = (json.load(open(p))["map_points"] for p in sys.argv[1:3])
print(f"\nre-driving the first 20 scans (backwards): {a} -> {b} map points ({100.0 * (b - a) / a:+.2f} %)")
PY
