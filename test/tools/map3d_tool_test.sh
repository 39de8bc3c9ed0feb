#!/usr/bin/env bash
# End-to-end test of sparse_nav_offline map3d and eval --se3 on a few synthetic PCD scans
# (make_synthetic_pcds.py: a room, ASCII and binary files, known poses), and the exit-code
# contract (2 for bad usage or unreadable input, one line on stderr).
# Usage: map3d_tool_test.sh PATH/TO/sparse_nav_offline [JUNIT.xml]
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
# shellcheck source=junit.sh
source "$here/junit.sh"
junit_begin map3d_tool

bin=${1:?usage: $0 PATH/TO/sparse_nav_offline [JUNIT.xml]}
junit=${2:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

expect_exit2() {
  local name=$1
  shift
  "$@" > "$tmp/stdout" 2> "$tmp/stderr"
  local rc=$?
  local lines
  lines=$(wc -l < "$tmp/stderr")
  if [[ $rc -ne 2 ]]; then
    not_ok "$name" "exit $rc, expected 2 (stderr: $(head -c 300 "$tmp/stderr"))"
  elif [[ $lines -ne 1 ]] || ! grep -q "^sparse_nav_offline: " "$tmp/stderr"; then
    not_ok "$name" "expected one 'sparse_nav_offline: ...' line on stderr, got $lines"
  else
    ok "$name"
    echo "#   $(cat "$tmp/stderr")"
  fi
}

scans=$tmp/scans
mkdir -p "$scans"
if /usr/bin/python3 "$here/make_synthetic_pcds.py" "$scans" 6; then ok "synthetic PCDs written"
else not_ok "synthetic PCDs written"; fi

if "$bin" map3d --help | grep -q -- '--prior'; then ok "map3d --help"; else not_ok "map3d --help"; fi

for prior in none poses; do
  out=$tmp/out_$prior
  arg=none
  [[ $prior == poses ]] && arg=$scans/poses.tum
  "$bin" map3d "$scans" --out "$out" --prior "$arg" --min-range 0 > "$tmp/map.stdout" \
    2> "$tmp/map.stderr"
  rc=$?
  sed 's/^/# /' "$tmp/map.stdout"
  if [[ $rc -eq 0 ]]; then ok "map3d --prior $prior exits 0"
  else not_ok "map3d --prior $prior exits 0" "exit $rc: $(head -c 300 "$tmp/map.stderr")"; fi
  for f in trajectory.tum map.pcd map.png stats.json; do
    if [[ -s $out/$f ]]; then ok "map3d wrote $f"; else not_ok "map3d wrote $f"; fi
  done
  lines=$(grep -cv '^#' "$out/trajectory.tum" 2> /dev/null)
  if [[ $lines -eq 6 ]]; then ok "trajectory.tum: 6 poses"; else not_ok "trajectory.tum: 6 poses" "got $lines"; fi
  missing=""
  for key in scans registered map_points per_scan_ms median p90 p99 peak_rss_mib per_scan config eps_d voxel; do
    grep -qs "\"$key\":" "$out/stats.json" || missing="$missing $key"
  done
  if [[ -z $missing ]]; then ok "stats.json keys"; else not_ok "stats.json keys" "missing:$missing"; fi
  if head -c 8 "$out/map.png" 2> /dev/null | od -An -c | grep -q 'P   N   G'; then ok "map.png is a PNG"
  else not_ok "map.png is a PNG"; fi
  if head -c 300 "$out/map.pcd" | grep -q '^FIELDS x y z$'; then ok "map.pcd header"; else not_ok "map.pcd header"; fi
  # The synthetic truth is exact: the trajectory must match it to a few centimetres.
  "$bin" eval "$scans/poses.tum" "$out/trajectory.tum" --se3 --json "$tmp/eval.json" \
    > "$tmp/eval.stdout" 2> "$tmp/eval.stderr"
  rc=$?
  sed 's/^/# /' "$tmp/eval.stdout"
  ate=$(awk '$1 == "ATE" && $2 == "rmse" { print $3 }' "$tmp/eval.stdout")
  if [[ $rc -eq 0 && -n $ate ]] && awk -v a="$ate" 'BEGIN { exit !(a < 0.03) }'; then
    ok "--prior $prior: ATE $ate m < 0.03 m"
  else not_ok "--prior $prior: ATE < 0.03 m" "exit $rc, ATE '$ate': $(head -c 200 "$tmp/eval.stderr")"; fi
  rpe=$(awk '$1 == "1" { print $4 }' "$tmp/eval.stdout")
  if [[ -n $rpe ]] && awk -v a="$rpe" 'BEGIN { exit !(a < 0.3) }'; then ok "--prior $prior: RPE(1) $rpe deg < 0.3"
  else not_ok "--prior $prior: RPE(1) < 0.3 deg" "got '$rpe'"; fi
  if grep -qs '"dof": 6' "$tmp/eval.json"; then ok "eval --se3 --json"; else not_ok "eval --se3 --json"; fi
done

# A wrong trajectory must score badly: the check above can fail.
awk '/^#/ { print; next } { $2 = $2 + NR * 0.5; print }' "$tmp/out_none/trajectory.tum" > "$tmp/bad.tum"
bad=$("$bin" eval "$scans/poses.tum" "$tmp/bad.tum" --se3 2> /dev/null | awk '$1 == "ATE" { print $3 }')
if [[ -n $bad ]] && awk -v a="$bad" 'BEGIN { exit !(a > 0.1) }'; then ok "a shifted trajectory scores ATE $bad m"
else not_ok "a shifted trajectory scores badly" "got '$bad'"; fi

# --- the same scans as a PointCloud2 bag (pcd_to_bag beside the tool): the same result ---
p2b=$(dirname "$bin")/pcd_to_bag
if [[ -x $p2b ]]; then
  # (The synthetic poses.tum starts at stamp 0, which a bag cannot hold: evenly stamped.)
  if "$p2b" "$scans" "$tmp/scans.bag" --rate 2 --start 100 --quiet 2> "$tmp/p2b.stderr"
  then ok "pcd_to_bag exits 0"; else not_ok "pcd_to_bag exits 0" "$(head -c 300 "$tmp/p2b.stderr")"; fi
  "$bin" map3d "$tmp/scans.bag" --out "$tmp/out_bag" --min-range 0 > "$tmp/bag.stdout" 2> "$tmp/bag.stderr"
  rc=$?
  sed 's/^/# /' "$tmp/bag.stdout"
  if [[ $rc -eq 0 ]]; then ok "map3d BAG exits 0"
  else not_ok "map3d BAG exits 0" "exit $rc: $(head -c 300 "$tmp/bag.stderr")"; fi
  # Poses (columns 2-8) equal to the PCD folder's; stamps from the bag's headers.
  if cmp -s <(grep -v '^#' "$tmp/out_none/trajectory.tum" | cut -d' ' -f2-) \
            <(grep -v '^#' "$tmp/out_bag/trajectory.tum" | cut -d' ' -f2-); then
    ok "map3d BAG: the same poses as the PCD folder"
  else not_ok "map3d BAG: the same poses as the PCD folder"; fi
  if cmp -s "$tmp/out_none/map.pcd" "$tmp/out_bag/map.pcd"; then ok "map3d BAG: the same map.pcd"
  else not_ok "map3d BAG: the same map.pcd"; fi
  stamps=$(grep -v '^#' "$tmp/out_bag/trajectory.tum" 2> /dev/null | head -n 2 | cut -d' ' -f1 | tr '\n' ' ')
  if [[ -n $stamps ]] && awk -v s="$stamps" 'BEGIN { split(s, t, " "); exit !(t[1] == 100 && t[2] == 100.5) }'
  then ok "map3d BAG: stamps from the messages ($stamps)"
  else not_ok "map3d BAG: stamps from the messages" "got '$stamps', want '100 100.5'"; fi
  if grep -qs '"input": "bag topic cloud"' "$tmp/out_bag/stats.json" ||
     grep -qs '"input": "bag topic /cloud"' "$tmp/out_bag/stats.json"; then ok "stats.json input"
  else not_ok "stats.json input" "$(grep -o '"input": "[^"]*"' "$tmp/out_bag/stats.json")"; fi
  expect_exit2 "map3d: bag without that topic" "$bin" map3d "$tmp/scans.bag" --out "$tmp/o8" --topic nope
  expect_exit2 "map3d: --topic on a folder" "$bin" map3d "$scans" --out "$tmp/o9" --topic cloud
  "$p2b" "$tmp/nope" "$tmp/x.bag" 2> "$tmp/p2b.stderr"
  rc=$?
  if [[ $rc -eq 2 && ! -e $tmp/x.bag ]]; then ok "pcd_to_bag: missing folder exits 2, no bag"
  else not_ok "pcd_to_bag: missing folder exits 2, no bag" "exit $rc"; fi
else
  not_ok "PointCloud2 bags" "no pcd_to_bag beside $bin"
fi

# --- bad usage and unreadable input: exit 2, one line ---
expect_exit2 "map3d: missing directory" "$bin" map3d "$tmp/nope" --out "$tmp/o1"
mkdir -p "$tmp/empty"
expect_exit2 "map3d: no PCD files" "$bin" map3d "$tmp/empty" --out "$tmp/o2"
expect_exit2 "map3d: bad --eps" "$bin" map3d "$scans" --out "$tmp/o3" --eps -1
expect_exit2 "map3d: bad --voxel" "$bin" map3d "$scans" --out "$tmp/o4" --voxel abc
expect_exit2 "map3d: missing --out" "$bin" map3d "$scans"
head -n 3 "$scans/poses.tum" > "$tmp/short.tum"
expect_exit2 "map3d: --prior too short" "$bin" map3d "$scans" --out "$tmp/o5" --prior "$tmp/short.tum"
mkdir -p "$tmp/corrupt"
head -c 2000 "$scans/scan_001.pcd" > "$tmp/corrupt/scan_000.pcd"
expect_exit2 "map3d: truncated binary PCD" "$bin" map3d "$tmp/corrupt" --out "$tmp/o6"
sed 's/DATA binary/DATA binary_compressed/' "$scans/scan_001.pcd" > "$tmp/corrupt/scan_000.pcd"
expect_exit2 "map3d: binary_compressed PCD" "$bin" map3d "$tmp/corrupt" --out "$tmp/o7"
expect_exit2 "eval --se3: count mismatch" "$bin" eval "$scans/poses.tum" "$tmp/short.tum" --se3

junit_end "$junit"
