#!/usr/bin/env bash
# ThreadSanitizer on the rostests of the threaded nodelets (Slam, Planner, Controller): builds
# the nodelets library and those tests with -fsanitize=thread in their own build directory, then
# runs each rostest with the nodelet managers (Debian's /usr/lib/nodelet/nodelet, which is not
# instrumented) started with libtsan preloaded (scripts/rostest_preloaded.sh), so the nodelets' threads (timers, callbacks,
# service calls, the Slam's worker) are checked where they really run. Reports go to
# TSAN_BUILD_DIR/tsan_logs/tsan.<pid>; scripts/tsan.supp silences what comes from Debian's
# uninstrumented roscpp/boost (their atomics and locks are invisible to TSan).
# Not in CI (scripts/test.sh): it takes longer than the CI budget allows (README, "Tests").
# Run it before each release of a change to a nodelet's threads.
# Usage: scripts/tsan.sh [rostest_name...]
#   (default: slam_pipeline slam_services slam_online_loops slam_localization slam_two_lasers planner
#    controller_node sim_navigation fault_injection_io fault_injection; the names of
#    test/ros/NAME.test)
# Environment: TSAN_BUILD_DIR (default build-tsan), JOBS (default 2), TSAN_EXTRA_OPTIONS (added to
#   TSAN_OPTIONS, e.g. print_suppressions=1: each log then ends with how often each line matched).
# Exits 1 when a rostest fails or any (unsuppressed) ThreadSanitizer report was written.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
export PATH=/usr/bin:$PATH  # catkin and the ROS tools need Debian's python3
build=${TSAN_BUILD_DIR:-build-tsan}
jobs=${JOBS:-2}
if [ $# -gt 0 ]; then tests=("$@"); else
  tests=(slam_pipeline slam_services slam_online_loops slam_localization slam_two_lasers planner controller_node
    sim_navigation fault_injection_io fault_injection)
fi
libtsan=$(g++ -print-file-name=libtsan.so)
start=$(date +%s)

echo "== configure $build (TSan)"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Tsan -DSPARSE_NAV_BENCH=OFF -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
  -DCMAKE_CXX_FLAGS_TSAN="-O1 -g1 -fsanitize=thread -fno-omit-frame-pointer" \
  -DCMAKE_EXE_LINKER_FLAGS_TSAN="-fsanitize=thread" \
  -DCMAKE_SHARED_LINKER_FLAGS_TSAN="-fsanitize=thread -Wl,-Bsymbolic-functions" \
  > "$build.configure.log" 2>&1 || { cat "$build.configure.log"; exit 1; }
targets=(sparse_nav_nodelets)
for t in "${tests[@]}"; do targets+=("${t}_test"); done
echo "== build ${targets[*]}"
cmake --build "$build" -j"$jobs" --target "${targets[@]}"
built=$(date +%s)

# -Bsymbolic-functions: the uninstrumented manager binary exports its own copies of inline
# functions (boost::detail::sp_counted_base::release, ros::SerializedMessage::~SerializedMessage);
# without it our libraries' calls bind to those, and the reference counts of our own shared_ptrs
# turn invisible to TSan (hundreds of false reports of a free racing with a use).

logs=$root/$build/tsan_logs
rm -rf "$logs"
mkdir -p "$logs"
export TSAN_OPTIONS="suppressions=$root/scripts/tsan.supp log_path=$logs/tsan second_deadlock_stack=1 report_signal_unsafe=0 halt_on_error=0 ${TSAN_EXTRA_OPTIONS:-}"
failed=0
bash scripts/rostest_preloaded.sh "$build" "$libtsan" "$logs" "${tests[@]}" || failed=1
end=$(date +%s)

reports=$(cat "$logs"/*.tsan.*.txt 2> /dev/null | grep -c '^WARNING: ThreadSanitizer' || true)
echo "tsan.sh: build $((built - start)) s, rostests $((end - built)) s; $reports report(s)"
if [ "$reports" -gt 0 ]; then
  # One line per report: its kind and the first frame in sparse_nav's code.
  for f in "$logs"/*.tsan.*.txt; do
    awk -v file="$(basename "$f")" '
      /^WARNING: ThreadSanitizer/ { kind = $0; sub(/^WARNING: ThreadSanitizer: /, "", kind); want = 1; next }
      want && /#[0-9]+ / && /sparse_nav/ { print file ": " kind " at " $3 " " $4; want = 0 }' "$f"
  done | sort | uniq -c | sort -rn | head -n 40
fi
if [ "$failed" != 0 ] || [ "$reports" -gt 0 ]; then
  echo "tsan.sh: FAILED: a rostest failed (above) or $reports report(s) in $logs" >&2
  exit 1
fi
echo "tsan.sh: ${#tests[@]} rostests passed with no ThreadSanitizer report"
