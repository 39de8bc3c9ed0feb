#!/usr/bin/env bash
# End-to-end test of the sparse_nav_offline binary: the map and eval commands on the Intel log,
# and the exit-code contract of docs/DESIGN.md (0 ok, 2 bad usage or unreadable input with one
# line on stderr). Usage: offline_tool_test.sh PATH/TO/sparse_nav_offline [JUNIT.xml]
# With JUNIT.xml it also writes a JUnit result file (what catkin_test_results reads).
set -uo pipefail

bin=${1:?usage: $0 PATH/TO/sparse_nav_offline [JUNIT.xml]}
junit=${2:-}
bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
root=$(cd "$(dirname "$0")/../.." && pwd)
log=$root/data/intel-odom.log.gz
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
start=$SECONDS

cases=()  # JUnit <testcase> elements
xml_escape() { sed -e 's/&/\&amp;/g' -e 's/</\&lt;/g' -e 's/>/\&gt;/g' -e 's/"/\&quot;/g' <<< "$1"; }
ok() {
  echo "ok - $1"
  cases+=("<testcase classname=\"offline_tool\" name=\"$(xml_escape "$1")\"/>")
}
not_ok() {
  echo "not ok - $1${2:+: $2}"
  failures=$((failures + 1))
  cases+=("<testcase classname=\"offline_tool\" name=\"$(xml_escape "$1")\"><failure message=\"$(xml_escape "${2:-failed}")\"/></testcase>")
}

# expect_exit2 NAME CMD...: exit code 2 and exactly one line on stderr, naming the tool.
expect_exit2() {
  local name=$1
  shift
  "$@" > "$tmp/stdout" 2> "$tmp/stderr"
  local rc=$?
  local lines
  lines=$(wc -l < "$tmp/stderr")
  if [[ $rc -ne 2 ]]; then
    not_ok "$name" "exit $rc, expected 2 (stderr: $(head -c 300 "$tmp/stderr"))"
  elif [[ $lines -ne 1 ]] || ! grep -q '^sparse_nav_offline: ' "$tmp/stderr"; then
    not_ok "$name" "expected one 'sparse_nav_offline: ...' line on stderr, got $lines: $(head -c 300 "$tmp/stderr")"
  else
    ok "$name"
    echo "#   $(cat "$tmp/stderr")"
  fi
}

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
if [[ -n $ate ]] && awk -v a="$ate" 'BEGIN { exit !(a < 0.3) }'; then ok "ATE $ate m < 0.3 m"
else not_ok "ATE below 0.3 m" "got '$ate'"; fi
missing=""
for key in ate_rmse_m ate_mean_m ate_max_m rpe '"1"' '"10"' '"50"' trans_m rot_deg pairs scans; do
  [[ $key == \"* ]] || key="\"$key\""
  grep -qs "$key:" "$tmp/eval.json" || missing="$missing $key"
done
if [[ -z $missing ]]; then ok "eval --json keys"; else not_ok "eval --json keys" "missing:$missing"; fi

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
expect_exit2 "eval: one argument" "$bin" eval "$log"

# --- eval with mismatched input ---
head -n 900 "$out/trajectory.tum" 2> /dev/null > "$tmp/short.tum"
expect_exit2 "eval: wrong line count" "$bin" eval "$log" "$tmp/short.tum"
if grep -q '900' "$tmp/stderr" && grep -q '910' "$tmp/stderr"; then ok "eval names both counts"
else not_ok "eval names both counts" "$(cat "$tmp/stderr")"; fi
expect_exit2 "eval: missing TUM" "$bin" eval "$log" "$tmp/no-such.tum"
expect_exit2 "eval: missing log" "$bin" eval "$tmp/no-such.log" "$out/trajectory.tum"

echo "# $((SECONDS - start)) s"
if [[ -n $junit ]]; then
  mkdir -p "$(dirname "$junit")"
  {
    echo '<?xml version="1.0" encoding="UTF-8"?>'
    echo "<testsuite name=\"offline_tool_test\" tests=\"${#cases[@]}\" failures=\"$failures\" errors=\"0\" time=\"$((SECONDS - start))\">"
    printf '  %s\n' "${cases[@]}"
    echo '</testsuite>'
  } > "$junit"
fi
if [[ $failures -gt 0 ]]; then
  echo "offline_tool_test: $failures failed"
  exit 1
fi
echo "offline_tool_test: all passed"
