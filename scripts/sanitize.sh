#!/usr/bin/env bash
# ASan + UBSan: builds the gtests (test/core, test/io and the roscore-free test/ros ones), the
# nodelets and the fault-injection rostests (fault_injection, fault_injection_io: the whole stack
# under faults), and the libraries they link, with
#   -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1 -g1
# in their own build directory, then runs each gtest from the repository root, then the fault
# rostests with the (uninstrumented) nodelet manager started with libasan preloaded
# (scripts/rostest_preloaded.sh). Fails on any failed test and on any sanitizer report (a leak,
# an out-of-bounds access, a use after free, undefined behaviour: UBSan halts on the first).
# Eigen's and the code's own asserts stay on (no NDEBUG), so an out-of-range Eigen index fails
# here too. In the rostests LeakSanitizer is off: the manager's roscpp, pluginlib and class_loader
# keep what they allocate until exit, which roslaunch's SIGINT cuts short.
# Usage: scripts/sanitize.sh [gtest_name...]   (default: all gtests and the fault rostests; with
#   names, only those gtests, e.g. scripts/sanitize.sh icp_test)
#   SANITIZE_ROSTESTS="NAME..." chooses the rostests ("" for none).
# Environment: SANITIZE_BUILD_DIR (default build-asan), JOBS (default 2). Logs of each test in
# SANITIZE_BUILD_DIR/sanitize_logs/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
export PATH=/usr/bin:$PATH  # catkin's configure needs Debian's python3
build=${SANITIZE_BUILD_DIR:-build-asan}
jobs=${JOBS:-2}
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
# The first line of any sanitizer report (UBSan, ASan, LeakSanitizer).
export report_re='runtime error:|ERROR: (Address|Leak)Sanitizer'
start=$(date +%s)

echo "== configure $build (ASan + UBSan)"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Sanitize -DSPARSE_NAV_BENCH=OFF \
  -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -g1 $flags" \
  -DCMAKE_EXE_LINKER_FLAGS_SANITIZE="$flags" -DCMAKE_SHARED_LINKER_FLAGS_SANITIZE="$flags" \
  > "$build.configure.log" 2>&1 || { cat "$build.configure.log"; exit 1; }
if [ $# -gt 0 ]; then rostests=${SANITIZE_ROSTESTS:-}; else
  rostests=${SANITIZE_ROSTESTS-fault_injection fault_injection_io}
fi
rostest_targets=()
for t in $rostests; do rostest_targets+=("${t}_test"); done
[ -z "$rostests" ] || rostest_targets+=(sparse_nav_nodelets)
echo "== build the gtests ${rostest_targets[*]}"
cmake --build "$build" --target gtests "${rostest_targets[@]}" -j"$jobs"
built=$(date +%s)

# detect_leaks=1: LeakSanitizer works in this environment (no ptrace restriction seen on the CI
# machine or locally); a leak fails the test. halt_on_error: the first report ends the test with
# a non-zero exit code. UBSan's stack traces need print_stacktrace=1.
export ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export LSAN_OPTIONS=suppressions=$root/scripts/lsan.supp:print_suppressions=0
logs=$build/sanitize_logs
rm -rf "$logs"
mkdir -p "$logs"

tests=()
while read -r binary; do
  name=$(basename "$binary")
  if [ $# -gt 0 ] && ! printf '%s\n' "$@" | grep -qx "$name"; then continue; fi
  tests+=("$binary")
done < "$build/gtests.txt"
[ ${#tests[@]} -gt 0 ] || { echo "sanitize.sh: no gtest matches: $*" >&2; exit 1; }

echo "== run ${#tests[@]} gtests ($jobs at a time)"
run_one() {  # run_one BINARY: exit 0 when the test passed without any sanitizer report
  local binary=$1 name log status=0
  name=$(basename "$binary")
  log=$logs/$name.log
  "$binary" --gtest_brief=1 > "$log" 2>&1 || status=$?
  if [ "$status" != 0 ] || grep -qE "$report_re" "$log"; then
    echo "FAILED $name (exit $status): $log"
    return 1
  fi
  echo "ok     $name"
}
export -f run_one
export logs
status=0
printf '%s\n' "${tests[@]}" | xargs -P "$jobs" -I{} bash -c 'run_one {}' || status=$?
end=$(date +%s)
echo "sanitize.sh: build $((built - start)) s, gtests $((end - built)) s"

rostest_failed=0
rostest_reports=0
if [ -n "$rostests" ]; then
  echo "== rostests under ASan + UBSan: $rostests"
  rlogs=$(cd "$build" && pwd)/sanitize_logs/rostests  # absolute: roslaunch runs nodes in ROS_HOME
  # log_path: each process's reports in its own file (rostest_preloaded.sh labels them).
  ASAN_OPTIONS="detect_leaks=0:halt_on_error=1:abort_on_error=0:detect_stack_use_after_return=1:log_path=$rlogs/asan" \
    UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:log_path=$rlogs/asan" \
    bash scripts/rostest_preloaded.sh "$build" "$(g++ -print-file-name=libasan.so)" "$rlogs" \
    $rostests || rostest_failed=1
  rostest_reports=$(cat "$rlogs"/* 2> /dev/null | grep -cE "$report_re" || true)
  echo "sanitize.sh: rostests $(($(date +%s) - end)) s, $rostest_reports sanitizer report(s)"
  if [ "$rostest_reports" -gt 0 ]; then
    for f in "$rlogs"/*; do
      grep -qE "$report_re" "$f" || continue
      echo "---- $f"
      grep -E -A 30 "$report_re" "$f" | head -n 60
    done
  fi
  if [ "$rostest_failed" != 0 ]; then
    for t in $rostests; do tail -n 30 "$rlogs/$t.rostest.log"; done
  fi
fi
if [ "$status" != 0 ]; then
  for log in "$logs"/*.log; do
    if grep -qE "$report_re|\\[  FAILED  \\]" "$log"; then
      echo "---- $log"
      grep -E -A 30 "$report_re|\\[  FAILED  \\]" "$log" | head -n 60
    fi
  done
  echo "sanitize.sh: FAILED" >&2
  exit 1
fi
if [ "$rostest_failed" != 0 ] || [ "$rostest_reports" -gt 0 ]; then
  echo "sanitize.sh: FAILED: the rostests ($rostests) failed or wrote reports (above)" >&2
  exit 1
fi
echo "sanitize.sh: all ${#tests[@]} gtests${rostests:+ and the rostests $rostests} passed with no sanitizer report"
