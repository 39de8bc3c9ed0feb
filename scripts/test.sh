#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine (as root): installs the dependencies, builds
# everything (library, tools, tests, benchmarks), runs every gtest and rostest through catkin's
# run_tests, installs into a temporary prefix and builds a downstream package against it
# (test/tools/install_test.sh), runs the gtests again under ASan + UBSan (scripts/sanitize.sh,
# its own build in build-asan), then the libFuzzer targets for a bounded time (scripts/fuzz.sh, build-fuzz); checks that the core stays
# ROS-free, that every C++ file is clang-format clean and that src/ is clang-tidy clean
# (scripts/tidy.sh, .clang-tidy). Fails on any failure.
#   Environment: BUILD_DIR (default build), JOBS (default 2), FUZZ_SECONDS (default 30).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash scripts/install_deps.sh
# ROS 1 tools need Debian's python3 (with catkin_pkg), not a pyenv one earlier on PATH.
export PATH=/usr/bin:$PATH
build=${BUILD_DIR:-build}
jobs=${JOBS:-2}

echo "== configure"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release > "$build.configure.log" 2>&1 ||
  { cat "$build.configure.log"; exit 1; }
echo "== build"
cmake --build "$build" -j"$jobs"
cmake --build "$build" --target tests -j"$jobs"

echo "== core stays ROS-free"
if grep -rnE '#include[[:space:]]*[<"](ros/|tf2_ros/|sensor_msgs/|nav_msgs/|geometry_msgs/|nodelet/|pluginlib/|rosbag/)' \
    include/sparse_nav/core src/core; then
  echo "ROS headers in the core library" >&2
  exit 1
fi

echo "== clang-format (.clang-format)"
if ! find include src test bench fuzz \( -name '*.cpp' -o -name '*.hpp' \) -print0 |
    xargs -0 clang-format --dry-run -Werror; then
  echo "clang-format: the files above are not formatted (clang-format -i FILE)" >&2
  exit 1
fi

echo "== clang-tidy (.clang-tidy) ($((SECONDS / 60)) min so far)"
bash scripts/tidy.sh

echo "== tests ($((SECONDS / 60)) min so far)"
rm -rf "$build/test_results"
# run_tests runs every test even when one fails; catkin_test_results then sums them up.
cmake --build "$build" --target run_tests -j1 > "$build/run_tests.log" 2>&1 || true
grep -E '^\[ *(OK|FAILED|PASSED) *\]|tests? ran|FAILED TEST' "$build/run_tests.log" | tail -n 40 || true

echo "== install test (temporary prefix, test/downstream)"
# After run_tests, not in it: it reads the whole build tree. Its JUnit file is summed up below.
bash test/tools/install_test.sh "$build" "$build/test_results/sparse_nav/install_test.xml" || true
catkin_test_results --verbose "$build/test_results" | tail -n 30
summary=$(catkin_test_results "$build/test_results" | tail -n 1) || {
  echo "$summary"
  exit 1
}
# "Summary: N tests, E errors, F failures, S skipped" -> the plain closing line CI reads.
read -r total errors failures skipped < <(echo "$summary" | grep -oE '[0-9]+' | head -n 4 | xargs)
[ "${total:-0}" -gt 0 ] || { echo "no test ran" >&2; exit 1; }

echo "== sanitizers: ASan + UBSan on the gtests ($((SECONDS / 60)) min so far)"
bash scripts/sanitize.sh

echo "== fuzz (${FUZZ_SECONDS:-30} s per target) ($((SECONDS / 60)) min so far)"
bash scripts/fuzz.sh
echo "test.sh: all passed in $((SECONDS / 60)) min $((SECONDS % 60)) s"
echo "$((total - errors - failures - skipped)) passed, $((errors + failures)) failed, $skipped skipped"
