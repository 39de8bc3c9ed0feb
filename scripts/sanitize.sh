#!/usr/bin/env bash
# ASan + UBSan: builds the gtests (test/core, test/io and the roscore-free test/ros ones; not
# the rostests, tools or benchmarks) and the libraries they link with
#   -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1 -g1
# in their own build directory, then runs each gtest from the repository root. Fails on any
# failed test and on any sanitizer report (a leak, an out-of-bounds access, a use after free,
# undefined behaviour: UBSan halts on the first). Eigen's and the code's own asserts stay on
# (no NDEBUG), so an out-of-range Eigen index fails here too.
# Usage: scripts/sanitize.sh [gtest_name...]   (default: all; e.g. scripts/sanitize.sh icp_test)
# Environment: SANITIZE_BUILD_DIR (default build-asan), JOBS (default 2). Logs of each test in
# SANITIZE_BUILD_DIR/sanitize_logs/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
export PATH=/usr/bin:$PATH  # catkin's configure needs Debian's python3
build=${SANITIZE_BUILD_DIR:-build-asan}
jobs=${JOBS:-2}
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
start=$(date +%s)

echo "== configure $build (ASan + UBSan)"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Sanitize -DSPARSE_NAV_BENCH=OFF \
  -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -g1 $flags" \
  -DCMAKE_EXE_LINKER_FLAGS_SANITIZE="$flags" -DCMAKE_SHARED_LINKER_FLAGS_SANITIZE="$flags" \
  > "$build.configure.log" 2>&1 || { cat "$build.configure.log"; exit 1; }
echo "== build the gtests"
cmake --build "$build" --target gtests -j"$jobs"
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
  if [ "$status" != 0 ] || grep -qE 'runtime error:|ERROR: (Address|Leak)Sanitizer' "$log"; then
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
echo "sanitize.sh: build $((built - start)) s, run $((end - built)) s"
if [ "$status" != 0 ]; then
  for log in "$logs"/*.log; do
    if grep -qE 'runtime error:|ERROR: (Address|Leak)Sanitizer|\[  FAILED  \]' "$log"; then
      echo "---- $log"
      grep -E -A 30 'runtime error:|ERROR: (Address|Leak)Sanitizer|\[  FAILED  \]' "$log" | head -n 60
    fi
  done
  echo "sanitize.sh: FAILED" >&2
  exit 1
fi
echo "sanitize.sh: all ${#tests[@]} gtests passed with no sanitizer report"
