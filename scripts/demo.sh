#!/usr/bin/env bash
# Demo on a fresh Debian 12 machine (as root): installs the dependencies, builds the offline
# tool, maps the bundled Intel Research Lab log (noisy odometry) and scores the trajectory
# against the reference. Output in OUT (default demo_out/): map.png, map.pgm/.yaml, map.pcd,
# trajectory.tum, stats.json, map (the sparse map file); then plans across the lab on that map
# with the Voronoi planner: OUT/plan/plan.png, plan.json.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash scripts/install_deps.sh
export PATH=/usr/bin:$PATH
build=${BUILD_DIR:-build}
out=${OUT:-demo_out}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$build" --target sparse_nav_offline -j"${JOBS:-2}"
"$build/bin/sparse_nav_offline" map data/intel-odom.log.gz --out "$out"
"$build/bin/sparse_nav_offline" eval data/intel-corrected.log.gz "$out/trajectory.tum"
"$build/bin/sparse_nav_offline" plan --map "$out/map" --from 16.35,-20.05 --to -5.95,3.55 \
  --out "$out/plan"
echo "demo: map picture in $out/map.png, statistics in $out/stats.json, plan in $out/plan/plan.png"
