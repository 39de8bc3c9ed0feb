#!/usr/bin/env bash
# Runs rostests (test/ros/NAME.test) of a sanitizer build with the nodelet managers started with
# the sanitizer's runtime preloaded: Debian's /usr/lib/nodelet/nodelet is not instrumented, but
# the nodelets' library it loads is, and its runtime must come first in the process. Used by
# scripts/sanitize.sh (ASan + UBSan, the fault suites) and scripts/tsan.sh (ThreadSanitizer).
# The caller sets ASAN_OPTIONS / UBSAN_OPTIONS / TSAN_OPTIONS, with log_path=LOG_DIR/<prefix>,
# so that each process writes its reports to LOG_DIR/<prefix>.<pid>; after each rostest those
# files are renamed LOG_DIR/NAME.<prefix>.<pid>.txt. Each rostest's output: LOG_DIR/NAME.rostest.log.
# Usage: scripts/rostest_preloaded.sh BUILD_DIR RUNTIME.so LOG_DIR NAME...
# Exits 1 when a rostest failed (the reports are the caller's to count).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:?BUILD_DIR}" && pwd)
runtime=${2:?RUNTIME.so}
logs=${3:?LOG_DIR}
shift 3
[ -f "$runtime" ] || { echo "rostest_preloaded.sh: no sanitizer runtime $runtime" >&2; exit 2; }
mkdir -p "$logs"
export PATH=/usr/bin:$PATH  # catkin and the ROS tools need Debian's python3

# A catkin workspace of one file, first on CMAKE_PREFIX_PATH: roslaunch resolves
# pkg="nodelet" type="nodelet" to its lib/nodelet/nodelet, which starts the real manager with
# the runtime preloaded.
# The nodelets' library is preloaded too: GCC's sanitizers symbolize with libbacktrace, which
# knows only the objects loaded at its first report (one can come before class_loader's dlopen),
# so the frames of a library dlopen'ed later (ours, tf2_ros) would print as <null> and no
# suppression could name them. class_loader accepts a plugin library loaded before it (an
# "ALERT" at debug level).
nodelets=$build/devel/lib/libsparse_nav_nodelets.so
[ -f "$nodelets" ] || { echo "rostest_preloaded.sh: build $nodelets first" >&2; exit 2; }
wrap=$build/preload_wrap
mkdir -p "$wrap/lib/nodelet"
touch "$wrap/.catkin"
cat > "$wrap/lib/nodelet/nodelet" << WRAPPER
#!/bin/sh
LD_PRELOAD="$runtime $nodelets" exec /usr/lib/nodelet/nodelet "\$@"
WRAPPER
chmod +x "$wrap/lib/nodelet/nodelet"

set +u
# shellcheck source=/dev/null
source "$build/devel/setup.bash"
set -u
export CMAKE_PREFIX_PATH=$wrap:$CMAKE_PREFIX_PATH
export ROS_HOME=$build/preload_ros_home ROS_LOG_DIR=$build/preload_ros_home/log

failed=()
for t in "$@"; do
  echo "== rostest $t"
  t0=$(date +%s)
  # A gtest that failed counts even when rostest says it passed (a test node that died or was
  # killed before it wrote its results).
  if rostest --text "$root/test/ros/$t.test" > "$logs/$t.rostest.log" 2>&1 &&
    ! grep -q '^\[  FAILED  \]' "$logs/$t.rostest.log"; then
    echo "   passed ($(($(date +%s) - t0)) s)"
  else
    echo "   FAILED ($(($(date +%s) - t0)) s): $logs/$t.rostest.log"
    failed+=("$t")
  fi
  # Label this test's report files (one per process: the manager and the test node).
  for f in "$logs"/*; do
    case $f in *.txt | *.log) continue ;; esac
    [ -f "$f" ] && mv "$f" "$logs/$t.$(basename "$f").txt"
  done
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "rostest_preloaded.sh: FAILED: ${failed[*]}" >&2
  exit 1
fi
