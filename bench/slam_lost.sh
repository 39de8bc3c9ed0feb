#!/usr/bin/env bash
# SLAM under strong odometry noise: `sparse_nav_offline map` at its defaults on --level high
# variants of the shared logs (made with ../shared/tools/carmen_noisy_odometry.py) and on the
# shipped mid-noise *-odom.log.gz, scored with `eval` against the *-corrected.log.gz reference.
# Prints a Markdown table with the tracking columns of stats.json (rejected scans, lost
# episodes, relocalizations, whether the run ends registered) when the binary reports them.
#   Usage: bench/slam_lost.sh TOOL [DATASETS_DIR] [WORK_DIR]
#   LEVELS="high mid" SEEDS="1" DATASETS="intel aces ..." control the runs.
#   "mid" is the shipped *-odom.log.gz (mid, seed 1); "high" is made under WORK_DIR (never in
#   DATASETS_DIR) with: carmen_noisy_odometry.py NAME-corrected.log.gz OUT --level high --seed S
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
tool=${1:?usage: bench/slam_lost.sh TOOL [DATASETS_DIR] [WORK_DIR]}
data=${2:-$root/../shared/datasets}
work=${3:-$(mktemp -d)}
noisy=$root/../shared/tools/carmen_noisy_odometry.py
mkdir -p "$work"
echo "| dataset | noise | ATE m | RPE(1) m | RPE(1) deg | RPE(50) m | rejected / scans | lost episodes | lost scans | relocalized | ends registered | median ms | p99 ms | reloc ms max |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for name in ${DATASETS:-intel aces fhw freiburg-101 csail seattle orebro edmonton}; do
  for level in ${LEVELS:-high mid}; do
    for seed in ${SEEDS:-1}; do
      if [ "$level" = mid ]; then
        [ "$seed" = 1 ] || continue
        log=$data/$name-odom.log.gz
      else
        log=$work/$name-$level$seed.log.gz
        [ -f "$log" ] || /usr/bin/python3 "$noisy" "$data/$name-corrected.log.gz" "$log" \
          --level "$level" --seed "$seed" > /dev/null 2>&1
      fi
      out=$work/run-$(basename "$tool")-$name-$level$seed
      "$tool" map "$log" --out "$out" --quiet ${SLAM_OPTS:-}
      "$tool" eval "$data/$name-corrected.log.gz" "$out/trajectory.tum" --json "$out/eval.json" > /dev/null
      /usr/bin/python3 - "$name" "$level seed $seed" "$out" <<'PY'
import json, sys
name, noise, out = sys.argv[1:4]
s = json.load(open(out + "/stats.json"))
e = json.load(open(out + "/eval.json"))
t = s["per_scan_ms"]
tr = s.get("tracking")
if tr:
    lost = str(tr["lost_episodes"]); lost_scans = str(tr["lost_scans"])
    reloc = str(tr["recoveries"]); ends = "yes" if tr["ends_registered"] else "no"
    rms = f"{tr['relocalization_ms_max']:.0f}" if tr["relocalizations"] else "-"
else:
    lost = lost_scans = reloc = ends = rms = "n/a"
print(f"| {name} | {noise} | {e['ate_rmse_m']:.3f} | {e['rpe']['1']['trans_m']:.4f} | "
      f"{e['rpe']['1']['rot_deg']:.3f} | {e['rpe']['50']['trans_m']:.3f} | {s['rejected']} / {s['scans']} | "
      f"{lost} | {lost_scans} | {reloc} | {ends} | {t['median']:.3f} | {t['p99']:.3f} | {rms} |")
PY
    done
  done
done
