#!/usr/bin/env bash
# End-to-end test of the sparse_nav_offline binary: the map and eval commands on the Intel log
# and on rosbags (the bundled Intel bag, the scan_tools demo bag), carmen_to_bag (found beside
# it), plan on that map and on a small map_server room, and the exit-code contract of
# docs/DESIGN.md (0 ok, 2 bad usage or unreadable input with one
# line on stderr). Usage: offline_tool_test.sh PATH/TO/sparse_nav_offline [JUNIT.xml]
# With JUNIT.xml it also writes a JUnit result file (what catkin_test_results reads).
set -uo pipefail
# shellcheck source=junit.sh
source "$(cd "$(dirname "$0")" && pwd)/junit.sh"
junit_begin offline_tool

bin=${1:?usage: $0 PATH/TO/sparse_nav_offline [JUNIT.xml]}
junit=${2:-}
bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
root=$(cd "$(dirname "$0")/../.." && pwd)
log=$root/data/intel-odom.log.gz
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT


# expect_exit2 NAME CMD...: exit code 2 and exactly one line on stderr, naming the tool
# (sparse_nav_offline, or $tool when set).
expect_exit2() {
  local name=$1
  shift
  local prefix=${tool:-sparse_nav_offline}
  "$@" > "$tmp/stdout" 2> "$tmp/stderr"
  local rc=$?
  local lines
  lines=$(wc -l < "$tmp/stderr")
  if [[ $rc -ne 2 ]]; then
    not_ok "$name" "exit $rc, expected 2 (stderr: $(head -c 300 "$tmp/stderr"))"
  elif [[ $lines -ne 1 ]] || ! grep -q "^$prefix: " "$tmp/stderr"; then
    not_ok "$name" "expected one '$prefix: ...' line on stderr, got $lines: $(head -c 300 "$tmp/stderr")"
  else
    ok "$name"
    echo "#   $(cat "$tmp/stderr")"
  fi
}

# ate REFERENCE TRAJ: the ATE rmse printed by eval, empty on failure.
ate_of() {
  "$bin" eval "$1" "$2" 2> /dev/null | awk '$1 == "ATE" && $2 == "rmse" { print $3 }'
}
# lines_of FILE: its line count, empty when missing.
lines_of() { { wc -l < "$1"; } 2> /dev/null; }

# --- help and usage ---
if "$bin" --help > "$tmp/help" 2>&1 && grep -q '^Usage: ' "$tmp/help" && grep -q ' map ' "$tmp/help" &&
    grep -q ' eval ' "$tmp/help"; then ok "--help"; else not_ok "--help" "$(head -c 300 "$tmp/help")"; fi
"$bin" > "$tmp/stdout" 2> /dev/null
rc=$?
if [[ $rc -eq 2 ]] && grep -q '^Usage: ' "$tmp/stdout"; then ok "no arguments: usage, exit 2"
else not_ok "no arguments" "exit $rc"; fi
if "$bin" map --help | grep -q -- '--eps'; then ok "map --help"; else not_ok "map --help"; fi
if "$bin" eval --help | grep -q -- '--json'; then ok "eval --help"; else not_ok "eval --help"; fi

# --- map on the Intel log ---
out=$tmp/out
map_start=$SECONDS
"$bin" map "$log" --out "$out" > "$tmp/map.stdout" 2> "$tmp/map.stderr"
rc=$?
echo "# map took $((SECONDS - map_start)) s"
sed 's/^/# /' "$tmp/map.stdout"
if [[ $rc -eq 0 ]]; then ok "map exits 0"; else not_ok "map exits 0" "exit $rc: $(cat "$tmp/map.stderr")"; fi
# stderr is not a terminal here: no progress bar, nothing at all.
if [[ ! -s $tmp/map.stderr ]]; then ok "map: quiet stderr when not a TTY"
else not_ok "map: stderr not empty" "$(head -c 300 "$tmp/map.stderr")"; fi
for f in trajectory.tum map.pcd map.png map.pgm map.yaml map stats.json; do
  if [[ -s $out/$f ]]; then ok "map wrote $f"; else not_ok "map wrote $f"; fi
done
lines=$({ wc -l < "$out/trajectory.tum"; } 2> /dev/null)
if [[ $lines -eq 910 ]]; then ok "trajectory.tum has 910 lines"
else not_ok "trajectory.tum has 910 lines" "got $lines"; fi
missing=""
for key in scans registered rejected too_few_points map_points per_scan_ms median p90 p99 max \
    mean wall_s peak_rss_mib beams filtered valid nan_or_inf below_min max_range config eps_d \
    odometry init icp log format; do
  grep -qs "\"$key\":" "$out/stats.json" || missing="$missing $key"
done
if [[ -z $missing ]]; then ok "stats.json has the keys"; else not_ok "stats.json keys" "missing:$missing"; fi
if grep -qs '"scans": 910,' "$out/stats.json"; then ok "stats.json: 910 scans"
else not_ok "stats.json: 910 scans"; fi
if head -c 8 "$out/map.png" 2> /dev/null | od -An -c | grep -q 'P   N   G'; then ok "map.png is a PNG"
else not_ok "map.png is a PNG"; fi
if grep -qs "^image: map.pgm$" "$out/map.yaml" && grep -qs "^resolution: 0.05$" "$out/map.yaml"; then
  ok "map.yaml"; else not_ok "map.yaml" "$(head -c 300 "$out/map.yaml" 2> /dev/null)"; fi

# --- eval ---
"$bin" eval "$log" "$out/trajectory.tum" --json "$tmp/eval.json" > "$tmp/eval.stdout" 2> "$tmp/eval.stderr"
rc=$?
sed 's/^/# /' "$tmp/eval.stdout"
if [[ $rc -eq 0 ]]; then ok "eval exits 0"; else not_ok "eval exits 0" "exit $rc: $(cat "$tmp/eval.stderr")"; fi
ate=$(awk '$1 == "ATE" && $2 == "rmse" { print $3 }' "$tmp/eval.stdout")
# With the batch loop closure (default) the bundled noisy-odometry log maps to ~0.05 m.
if [[ -n $ate ]] && awk -v a="$ate" 'BEGIN { exit !(a < 0.1) }'; then ok "ATE $ate m < 0.1 m"
else not_ok "ATE below 0.1 m" "got '$ate'"; fi
loops=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['batch']['loops'])" \
  "$out/stats.json" 2> /dev/null)
if [[ -n $loops ]] && [[ $loops -gt 100 ]]; then ok "batch loop closure kept $loops loops"
else not_ok "batch loop closure kept > 100 loops" "got '$loops'"; fi
missing=""
for key in ate_rmse_m ate_mean_m ate_max_m rpe '"1"' '"10"' '"50"' trans_m rot_deg pairs scans; do
  [[ $key == \"* ]] || key="\"$key\""
  grep -qs "$key:" "$tmp/eval.json" || missing="$missing $key"
done
if [[ -z $missing ]]; then ok "eval --json keys"; else not_ok "eval --json keys" "missing:$missing"; fi

# --- strong odometry noise: the bundled --level high log (data/SOURCES.md) ends registered ---
# Before issue 12 the front end took a wrong registration on it that the rest of the run
# inherited (ATE 7.9 m); now the search window follows the pose's uncertainty.
hout=$tmp/high
"$bin" map "$root/data/intel-odomhigh.log.gz" --out "$hout" --quiet > /dev/null 2> "$tmp/high.stderr"
rc=$?
if [[ $rc -eq 0 ]]; then ok "map (high noise) exits 0"
else not_ok "map (high noise) exits 0" "exit $rc: $(head -c 300 "$tmp/high.stderr")"; fi
track=$(/usr/bin/python3 -c "
import json, sys
s = json.load(open(sys.argv[1]))
t = s['tracking']
print(s['rejected'], s['scans'], int(t['ends_registered']), t['state_at_end'], t['lost_episodes'],
      t['lost_scans'], t['recoveries'], len(t['episodes']))" "$hout/stats.json" 2> /dev/null)
read -r hrej hscans hend hstate hlost hlost_scans hrec heps <<< "$track"
if [[ $hend == 1 && $hstate == tracking ]]; then ok "high noise: the run ends registered (tracking)"
else not_ok "high noise: the run ends registered" "tracking: '$track'"; fi
if [[ -n $hrej ]] && (( hrej * 50 <= hscans )); then ok "high noise: $hrej of $hscans scans rejected (<= 2 %)"
else not_ok "high noise: <= 2 % of scans rejected" "got '$hrej' of '$hscans'"; fi
if [[ -n $heps && $heps -eq $hlost ]] && (( hrec <= hlost )); then ok "stats.json tracking: episodes listed"
else not_ok "stats.json tracking: episodes listed" "'$track'"; fi
hate=$(ate_of "$root/data/intel-corrected.log.gz" "$hout/trajectory.tum")
if [[ -n $hate ]] && awk -v a="$hate" 'BEGIN { exit !(a < 0.3) }'; then ok "high noise: ATE $hate m < 0.3 m"
else not_ok "high noise: ATE below 0.3 m" "got '$hate'"; fi

# --- unreadable input: exit 2, one line on stderr ---
expect_exit2 "map: missing log" "$bin" map "$tmp/no-such.log" --out "$tmp/o1"
head -c 10000 "$log" > "$tmp/truncated.log.gz"
expect_exit2 "map: truncated gzip" "$bin" map "$tmp/truncated.log.gz" --out "$tmp/o2"
: > "$tmp/empty.log"
expect_exit2 "map: empty file" "$bin" map "$tmp/empty.log" --out "$tmp/o3"
expect_exit2 "map: a PNG is not a log" "$bin" map "$out/map.png" --out "$tmp/o4"
printf 'PARAM robot_frontlaser_offset 0.0\n' > "$tmp/noscans.log"
expect_exit2 "map: a log without scans" "$bin" map "$tmp/noscans.log" --out "$tmp/o5"
: > "$tmp/a-file"
expect_exit2 "map: --out is a file" "$bin" map "$log" --out "$tmp/a-file"

# --- bad usage: exit 2, one line on stderr ---
expect_exit2 "unknown command" "$bin" frobnicate
expect_exit2 "map: no arguments" "$bin" map
expect_exit2 "map: missing --out" "$bin" map "$log"
expect_exit2 "map: --out without value" "$bin" map "$log" --out
expect_exit2 "map: unknown option" "$bin" map "$log" --out "$tmp/o6" --bogus
expect_exit2 "map: --eps not a number" "$bin" map "$log" --out "$tmp/o6" --eps abc
expect_exit2 "map: --eps out of range" "$bin" map "$log" --out "$tmp/o6" --eps -1
expect_exit2 "map: bad --odometry" "$bin" map "$log" --out "$tmp/o6" --odometry maybe
expect_exit2 "map: two logs" "$bin" map "$log" "$log" --out "$tmp/o6"
expect_exit2 "map: bad --batch-loops" "$bin" map "$log" --out "$tmp/o6" --batch-loops maybe
expect_exit2 "map: the removed --loop-closure" "$bin" map "$log" --out "$tmp/o6" --loop-closure on
if grep -q -- '--loop-closure was removed' "$tmp/stderr" && grep -q -- '--batch-loops' "$tmp/stderr"; then
  ok "map: --loop-closure names what to use instead"
else not_ok "map: --loop-closure names what to use instead" "$(head -c 300 "$tmp/stderr")"; fi
expect_exit2 "eval: one argument" "$bin" eval "$log"

# --- eval with mismatched input ---
head -n 900 "$out/trajectory.tum" 2> /dev/null > "$tmp/short.tum"
expect_exit2 "eval: wrong line count" "$bin" eval "$log" "$tmp/short.tum"
if grep -q '900' "$tmp/stderr" && grep -q '910' "$tmp/stderr"; then ok "eval names both counts"
else not_ok "eval names both counts" "$(cat "$tmp/stderr")"; fi
expect_exit2 "eval: missing TUM" "$bin" eval "$log" "$tmp/no-such.tum"
expect_exit2 "eval: missing log" "$bin" eval "$tmp/no-such.log" "$out/trajectory.tum"

# --- plan: on a small map_server map and on the sparse map just built ---
cat > "$tmp/places.yaml" << 'PLACES'
# Named places in the map frame (m, rad)
places:
  Hall: [16.35, -20.05, 0.0]
  Lab: [-5.95, 3.55, 1.57]
PLACES
# A 10 x 10 m room (0.1 m cells) with a wall at x = 5 from y = 0 to 9; free elsewhere.
python3 - "$tmp/room.pgm" "$tmp/room.yaml" << 'PY'
import sys
w = h = 100
rows = []
for j in range(h):  # image row 0 is the top (highest y)
    y = h - 1 - j
    rows.append(bytes(0 if x in (0, w - 1) or y in (0, h - 1) or (x == 50 and y < 90) else 254
                      for x in range(w)))
open(sys.argv[1], "wb").write(b"P5\n%d %d\n255\n" % (w, h) + b"".join(rows))
open(sys.argv[2], "w").write("image: room.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\n"
                             "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
PY
"$bin" plan --map "$tmp/room.yaml" --from 2,2 --to 8,2 --out "$tmp/plan1" > "$tmp/plan.stdout" 2> "$tmp/plan.stderr"
rc=$?
sed 's/^/# /' "$tmp/plan.stdout"
if [[ $rc -eq 0 ]]; then ok "plan exits 0"; else not_ok "plan exits 0" "exit $rc: $(cat "$tmp/plan.stderr")"; fi
for f in plan.png plan.json; do
  if [[ -s $tmp/plan1/$f ]]; then ok "plan wrote $f"; else not_ok "plan wrote $f"; fi
done
missing=""
for key in success reason path length_m length_unshortcut_m min_clearance_m sites graph_vertices \
    graph_edges voronoi_ms hull_ms prune_ms graph_ms astar_ms total_ms; do
  grep -qs "\"$key\":" "$tmp/plan1/plan.json" || missing="$missing $key"
done
if [[ -z $missing ]]; then ok "plan.json has the keys"; else not_ok "plan.json keys" "missing:$missing"; fi
if grep -qs '"success": true' "$tmp/plan1/plan.json"; then ok "plan.json: success"; else not_ok "plan.json: success"; fi
# Around the wall's end at y = 9: longer than 2 x 7 m.
len=$(sed -n 's/^ *"length_m": \([0-9.]*\),*$/\1/p' "$tmp/plan1/plan.json" 2> /dev/null)
if [[ -n $len ]] && awk -v l="$len" 'BEGIN { exit !(l > 14.0 && l < 18.0) }'; then ok "plan goes around the wall ($len m)"
else not_ok "plan goes around the wall" "length '$len'"; fi
if head -c 8 "$tmp/plan1/plan.png" 2> /dev/null | od -An -c | grep -q 'P   N   G'; then ok "plan.png is a PNG"
else not_ok "plan.png is a PNG"; fi

# The sparse map file from 'map', with place names.
"$bin" plan --map "$out/map" --places "$tmp/places.yaml" --from Hall --to Lab --shortcut off \
  --out "$tmp/plan2" > "$tmp/plan.stdout" 2> "$tmp/plan.stderr"
rc=$?
sed 's/^/# /' "$tmp/plan.stdout"
if [[ $rc -eq 0 ]] && grep -qs '"map_source": "sparse_map"' "$tmp/plan2/plan.json"; then
  ok "plan across the Intel lab on the sparse map file"
else not_ok "plan across the Intel lab on the sparse map file" "exit $rc: $(cat "$tmp/plan.stderr")"; fi
clearance=$(sed -n 's/^ *"min_clearance_m": \([0-9.]*\),*$/\1/p' "$tmp/plan2/plan.json" 2> /dev/null)
if [[ -n $clearance ]] && awk -v c="$clearance" 'BEGIN { exit !(c >= 0.25) }'; then ok "Intel plan keeps 0.25 m ($clearance m)"
else not_ok "Intel plan keeps 0.25 m" "min_clearance_m '$clearance'"; fi

# No path: the goal is outside the room. Exit 1, plan.json with the reason, one stderr line.
"$bin" plan --map "$tmp/room.yaml" --from 2,2 --to 20,20 --out "$tmp/plan3" > /dev/null 2> "$tmp/plan.stderr"
rc=$?
if [[ $rc -eq 1 ]]; then ok "plan: unreachable goal exits 1"; else not_ok "plan: unreachable goal exits 1" "exit $rc"; fi
if grep -qs '"success": false' "$tmp/plan3/plan.json" && grep -qs '"reason": "goal' "$tmp/plan3/plan.json"; then
  ok "plan.json says why"; else not_ok "plan.json says why" "$(head -c 300 "$tmp/plan3/plan.json" 2> /dev/null)"; fi
if [[ $(wc -l < "$tmp/plan.stderr") -eq 1 ]]; then ok "plan failure: one line on stderr"
else not_ok "plan failure: one line on stderr" "$(cat "$tmp/plan.stderr")"; fi
# No path: the gap above the wall (1.0 m between the wall cells' centres) is too narrow for a
# robot of radius 0.6 m.
"$bin" plan --map "$tmp/room.yaml" --from 2,2 --to 8,2 --robot-radius 0.6 --out "$tmp/plan4" > /dev/null 2>&1
rc=$?
if [[ $rc -eq 1 ]] && grep -qs '"status": "no_path"' "$tmp/plan4/plan.json"; then ok "plan: robot wider than the gap: no_path, exit 1"
else not_ok "plan: robot wider than the gap: no_path, exit 1" "exit $rc: $(grep -s '"status"' "$tmp/plan4/plan.json")"; fi

# Bad input: exit 2 with one line.
expect_exit2 "plan: missing map" "$bin" plan --map "$tmp/no-such.yaml" --from 0,0 --to 1,1 --out "$tmp/p5"
expect_exit2 "plan: bad map file" "$bin" plan --map "$out/map.png" --from 0,0 --to 1,1 --out "$tmp/p5"
head -c 100 "$out/map" > "$tmp/truncated.map" 2> /dev/null
expect_exit2 "plan: truncated sparse map" "$bin" plan --map "$tmp/truncated.map" --from 0,0 --to 1,1 --out "$tmp/p5"
expect_exit2 "plan: unknown place" "$bin" plan --map "$tmp/room.yaml" --places "$tmp/places.yaml" --from Hall --to Attic --out "$tmp/p5"
if grep -q "Attic" "$tmp/stderr"; then ok "plan names the unknown place"; else not_ok "plan names the unknown place" "$(cat "$tmp/stderr")"; fi
expect_exit2 "plan: place name without --places" "$bin" plan --map "$tmp/room.yaml" --from Hall --to 1,1 --out "$tmp/p5"
printf 'places:\n  Hall: [1, 2]\n' > "$tmp/bad-places.yaml"
expect_exit2 "plan: bad places file" "$bin" plan --map "$tmp/room.yaml" --places "$tmp/bad-places.yaml" --from 0,0 --to 1,1 --out "$tmp/p5"
if grep -q "bad-places.yaml:2:" "$tmp/stderr"; then ok "places error names file:line"; else not_ok "places error names file:line" "$(cat "$tmp/stderr")"; fi
expect_exit2 "plan: missing --to" "$bin" plan --map "$tmp/room.yaml" --from 0,0 --out "$tmp/p5"
expect_exit2 "plan: bad --robot-radius" "$bin" plan --map "$tmp/room.yaml" --from 0,0 --to 1,1 --robot-radius -1 --out "$tmp/p5"
expect_exit2 "plan: bad --shortcut" "$bin" plan --map "$tmp/room.yaml" --from 0,0 --to 1,1 --shortcut maybe --out "$tmp/p5"
if "$bin" plan --help | grep -q -- '--robot-radius'; then ok "plan --help"; else not_ok "plan --help"; fi
# --- simmap: map the demo flat in simulation ---
"$bin" simmap --world "$root/data/worlds/flat.yaml" --start 0.7,0.8,3.14 --tour "$root/config/places.yaml" \
  --out "$tmp/sim" --quiet > /dev/null 2> "$tmp/sim.stderr"
rc=$?
if [[ $rc -eq 0 ]]; then ok "simmap on the flat exits 0"; else not_ok "simmap on the flat exits 0" "exit $rc: $(cat "$tmp/sim.stderr")"; fi
est_lines=$(lines_of "$tmp/sim/trajectory.tum")
gt_lines=$(lines_of "$tmp/sim/ground_truth.tum")
if [[ $est_lines -gt 500 && $est_lines -eq $gt_lines ]]; then ok "simmap: trajectory and ground truth, one line per scan ($est_lines)"
else not_ok "simmap: trajectory and ground truth, one line per scan" "$est_lines vs $gt_lines"; fi
legs=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['legs_reached'])" "$tmp/sim/simmap.json" 2> /dev/null)
if [[ $legs == 9 ]]; then ok "simmap: 9/9 tour legs"; else not_ok "simmap: 9/9 tour legs" "got '$legs'"; fi
ate=$("$bin" eval "$tmp/sim/ground_truth.tum" "$tmp/sim/trajectory.tum" --json "$tmp/sim/eval.json" > /dev/null 2>&1 &&
  /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['ate_rmse_m'])" "$tmp/sim/eval.json")
if [[ -n $ate ]] && awk -v a="$ate" 'BEGIN { exit !(a < 0.06) }'; then ok "simmap: the flat's trajectory within 0.06 m ATE ($ate)"
else not_ok "simmap: the flat's trajectory within 0.06 m ATE" "ate '$ate'"; fi
expect_exit2 "simmap: the removed --loop-closure" "$bin" simmap --world "$root/data/worlds/flat.yaml" --start 0.7,0.8,3.14 --out "$tmp/sim2" --loop-closure off
expect_exit2 "simmap: bad --tour-mode" "$bin" simmap --world "$root/data/worlds/flat.yaml" --start 0.7,0.8,3.14 --out "$tmp/sim2" --tour-mode maybe
expect_exit2 "simmap: --coverage-cell below 0.1 m" "$bin" simmap --world "$root/data/worlds/flat.yaml" --start 0.7,0.8,3.14 --out "$tmp/sim2" --coverage-cell 0
expect_exit2 "simmap: --degenerate-prior outside [0, 1]" "$bin" simmap --world "$root/data/worlds/flat.yaml" --start 0.7,0.8,3.14 --out "$tmp/sim2" --degenerate-prior 2
expect_exit2 "map: --degenerate-prior outside [0, 1]" "$bin" map "$root/data/intel-odom.log.gz" --out "$tmp/dp" --degenerate-prior -1
# Coverage tour: every leg reached.
"$bin" simmap --world "$root/data/worlds/flat.yaml" --start 0.7,0.8,3.14 --tour-mode coverage --out "$tmp/cov" --quiet > /dev/null 2> "$tmp/cov.stderr"
cov=$(/usr/bin/python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(j['legs_reached'], j['legs'])" "$tmp/cov/simmap.json" 2> /dev/null)
read -r cov_reached cov_legs <<< "$cov"
if [[ -n $cov_legs && $cov_legs -ge 3 && $cov_reached == "$cov_legs" ]]; then ok "simmap coverage tour: $cov_reached/$cov_legs legs"
else not_ok "simmap coverage tour: every leg reached" "got '$cov' $(tail -3 "$tmp/cov.stderr")"; fi
# --- rosbag input (the nodelets' conversions; no roscore) ---
ibag=$root/data/intel-odom.bag
demo=$root/data/scan_tools_demo.bag
"$bin" map "$ibag" --out "$tmp/bag" --quiet > "$tmp/bag.stdout" 2> "$tmp/bag.stderr"
rc=$?
if [[ $rc -eq 0 ]]; then ok "map on the Intel bag exits 0"; else not_ok "map on the Intel bag" "exit $rc: $(cat "$tmp/bag.stderr")"; fi
lines=$(lines_of "$tmp/bag/trajectory.tum")
if [[ $lines -eq 910 ]]; then ok "Intel bag: 910 trajectory lines"; else not_ok "Intel bag: 910 trajectory lines" "got $lines"; fi
for f in map.pcd map.png map.pgm map.yaml map stats.json; do
  if [[ -s $tmp/bag/$f ]]; then ok "Intel bag: wrote $f"; else not_ok "Intel bag: wrote $f"; fi
done
if grep -qs '"odometry_source": "tf odom -> base_link"' "$tmp/bag/stats.json" && grep -qs '"skipped_no_odometry": 0,' "$tmp/bag/stats.json"; then
  ok "Intel bag: odometry from tf, none skipped"; else not_ok "Intel bag: odometry from tf" "$(grep -A6 '"bag"' "$tmp/bag/stats.json")"; fi
if [[ ! -s $tmp/bag.stderr ]]; then ok "Intel bag: nothing on stderr"; else not_ok "Intel bag: stderr" "$(head -c 300 "$tmp/bag.stderr")"; fi
ate=$(ate_of "$log" "$tmp/bag/trajectory.tum")
# The float32 beam angles of a LaserScan shift beams by < 1e-7 rad, which alone moves this run
# from 0.085 to about 0.19 m (bench/RESULTS.md); the bound is the tool test's usual one.
if [[ -n $ate ]] && awk -v a="$ate" 'BEGIN { exit !(a < 0.3) }'; then ok "Intel bag: ATE $ate m < 0.3 m against the reference"
else not_ok "Intel bag: ATE below 0.3 m" "got '$ate'"; fi
ate=$(ate_of "$tmp/bag/trajectory.tum" "$tmp/bag/trajectory.tum")
if [[ $ate == 0.0000 ]]; then ok "eval with a TUM reference: a trajectory against itself is 0"
else not_ok "eval with a TUM reference" "got '$ate'"; fi
"$bin" map "$ibag" --out "$tmp/bag-topic" --quiet --odom-topic odom 2> "$tmp/stderr"
ate=$(ate_of "$tmp/bag/trajectory.tum" "$tmp/bag-topic/trajectory.tum")
# Odometry sampled at the scan stamps: the topic and tf give the same prior, so the same run.
if [[ $ate == 0.0000 ]]; then ok "Intel bag: --odom-topic odom gives the tf run's trajectory"
else not_ok "Intel bag: --odom-topic odom" "ATE against the tf run '$ate': $(head -c 300 "$tmp/stderr")"; fi

"$bin" map "$demo" --out "$tmp/demo" --quiet > /dev/null 2> "$tmp/demo.stderr"
rc=$?
if [[ $rc -eq 0 ]]; then ok "map on the scan_tools demo bag (no odometry, no tf) exits 0"
else not_ok "map on the demo bag" "exit $rc: $(cat "$tmp/demo.stderr")"; fi
lines=$(lines_of "$tmp/demo/trajectory.tum")
if [[ $lines -eq 360 ]]; then ok "demo bag: 360 trajectory lines"; else not_ok "demo bag: 360 trajectory lines" "got $lines"; fi
if grep -q 'no odometry in the bag' "$tmp/demo.stderr"; then ok "demo bag: says on stderr that it runs without odometry"
else not_ok "demo bag: no-odometry note" "$(cat "$tmp/demo.stderr")"; fi
points=$(grep -o '"map_points": [0-9]*' "$tmp/demo/stats.json" 2> /dev/null | grep -o '[0-9]*$')
if [[ -n $points && $points -gt 20 ]]; then ok "demo bag: $points map points"; else not_ok "demo bag: map points" "got '$points'"; fi

expect_exit2 "map: bag without the scan topic" "$bin" map "$ibag" --out "$tmp/o7" --scan-topic nope
if grep -q '/scan (sensor_msgs/LaserScan)' "$tmp/stderr"; then ok "missing topic: the message lists the bag's topics"
else not_ok "missing topic: list of topics" "$(cat "$tmp/stderr")"; fi
expect_exit2 "map: --scan-topic on a CARMEN log" "$bin" map "$log" --out "$tmp/o7" --scan-topic scan
expect_exit2 "map: --odom-topic that is not Odometry" "$bin" map "$ibag" --out "$tmp/o7" --odom-topic scan
head -c 300000 "$ibag" > "$tmp/truncated.bag"
expect_exit2 "map: truncated bag" "$bin" map "$tmp/truncated.bag" --out "$tmp/o8"

# --- carmen_to_bag ---
c2b=$(dirname "$bin")/carmen_to_bag
if [[ -x $c2b ]]; then
  if "$c2b" --help | grep -q -- '--max-scans'; then ok "carmen_to_bag --help"; else not_ok "carmen_to_bag --help"; fi
  "$c2b" "$log" "$tmp/head.bag" --max-scans 200 --quiet 2> "$tmp/stderr"
  rc=$?
  if [[ $rc -eq 0 ]] && head -c 12 "$tmp/head.bag" | grep -q '#ROSBAG V2.0'; then ok "carmen_to_bag: 200 scans to a bag"
  else not_ok "carmen_to_bag: 200 scans" "exit $rc: $(cat "$tmp/stderr")"; fi
  "$bin" map "$tmp/head.bag" --out "$tmp/head" --quiet 2> /dev/null
  lines=$(lines_of "$tmp/head/trajectory.tum")
  if [[ $lines -eq 200 ]]; then ok "carmen_to_bag: the 200-scan bag maps to 200 lines"
  else not_ok "carmen_to_bag: 200-scan bag" "got $lines lines"; fi
  "$c2b" "$log" "$tmp/full.bag" --quiet
  if cmp -s "$tmp/full.bag" "$ibag"; then ok "carmen_to_bag remakes data/intel-odom.bag byte for byte"
  else not_ok "carmen_to_bag remakes data/intel-odom.bag" "the bundled bag differs from a fresh conversion"; fi
  tool=carmen_to_bag
  expect_exit2 "carmen_to_bag: no arguments" "$c2b"
  expect_exit2 "carmen_to_bag: missing log" "$c2b" "$tmp/no-such.log" "$tmp/x.bag"
  expect_exit2 "carmen_to_bag: bad --max-scans" "$c2b" "$log" "$tmp/x.bag" --max-scans 0
  expect_exit2 "carmen_to_bag: stamps must be > 0" "$c2b" "$log" "$tmp/x.bag" --time-offset -1e6
  expect_exit2 "carmen_to_bag: --start-at with --time-offset" "$c2b" "$log" "$tmp/x.bag" --start-at 0.001 --time-offset 1
  expect_exit2 "carmen_to_bag: --start-at 0" "$c2b" "$log" "$tmp/x.bag" --start-at 0
  if "$c2b" "$log" "$tmp/early.bag" --max-scans 3 --start-at 0.001 2> "$tmp/stderr" | grep -q ' 0\.001 \.\. '; then
    ok "carmen_to_bag --start-at 0.001: the first stamp is 1 ms"
  else not_ok "carmen_to_bag --start-at 0.001" "$(cat "$tmp/stderr")"; fi
  # A log whose stamps repeat (as csail's six-digit "1.13486e+09" ones do): refused, and
  # --rate restamps it (scan k at first + k / rate).
  zcat "$log" | head -n 400 | awk '$1 == "FLASER" { $(NF) = "1.13486e+09"; $(NF - 2) = "1.13486e+09" } { print }' > "$tmp/coarse.log"
  expect_exit2 "carmen_to_bag: repeated stamps refused" "$c2b" "$tmp/coarse.log" "$tmp/x.bag"
  if grep -q 'repeat the stamp of the scan before.*--rate' "$tmp/stderr"; then ok "carmen_to_bag: repeated stamps: the reason and --rate"
  else not_ok "carmen_to_bag: repeated stamps: the reason" "$(cat "$tmp/stderr")"; fi
  if "$c2b" "$tmp/coarse.log" "$tmp/restamped.bag" --rate 4 2> "$tmp/stderr" | grep -q ' 1134860000\.000 \.\. '; then
    ok "carmen_to_bag --rate 4: the coarse log restamped from its first stamp"
  else not_ok "carmen_to_bag --rate 4" "$(cat "$tmp/stderr")"; fi
  expect_exit2 "carmen_to_bag: bad --rate" "$c2b" "$log" "$tmp/x.bag" --rate 0
  if [[ ! -e $tmp/x.bag ]] && ! ls "$tmp"/x.bag.partial-* > /dev/null 2>&1; then ok "carmen_to_bag: a failed run leaves no file"
  else not_ok "carmen_to_bag: a failed run leaves no file" "$(ls "$tmp")"; fi
  unset tool
else
  not_ok "carmen_to_bag built" "$c2b missing"
fi

junit_end "$junit"
