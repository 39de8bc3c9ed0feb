#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/CMakeLists.txt: fuzz/fuzz_<name>.cpp with the io sources it
# exercises, ASan and UBSan) with clang in their own build directory, then runs each for
# FUZZ_SECONDS (default 30) on a temporary copy of fuzz/corpus/<name>/, so the repository stays
# clean.
# Usage: scripts/fuzz.sh [name...]   (default: all targets; e.g. scripts/fuzz.sh log_parser)
# Environment: FUZZ_SECONDS, FUZZ_MAX_LEN (default 16384 bytes: a few log lines),
#   FUZZ_BUILD_DIR (default build-fuzz), CXX_FUZZ (default clang++), JOBS (default 2).
# Exits non-zero if a target does not build or its run finds a crash; inputs that crashed are
# kept in FUZZ_BUILD_DIR/artifacts/<name>/.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
export PATH=/usr/bin:$PATH  # catkin's configure needs Debian's python3
seconds=${FUZZ_SECONDS:-30}
max_len=${FUZZ_MAX_LEN:-16384}
build=${FUZZ_BUILD_DIR:-build-fuzz}
cxx=${CXX_FUZZ:-clang++}

echo "== configure $build (SPARSE_NAV_FUZZ, $cxx)"
cmake -S . -B "$build" -DCMAKE_CXX_COMPILER="$cxx" -DSPARSE_NAV_FUZZ=ON \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCATKIN_ENABLE_TESTING=OFF -DSPARSE_NAV_BENCH=OFF \
  > "$build.configure.log" 2>&1 || { cat "$build.configure.log"; exit 1; }
targets=()
while read -r name _; do
  if [ $# -gt 0 ] && ! printf '%s\n' "$@" | grep -qx "$name"; then continue; fi
  targets+=("fuzz_$name")
done < "$build/fuzzers.txt"
[ ${#targets[@]} -gt 0 ] || { echo "fuzz.sh: no target matches: $*" >&2; exit 1; }
echo "== build ${targets[*]}"
cmake --build "$build" -j"${JOBS:-2}" --target "${targets[@]}"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

failed=()
while read -r name binary; do
  if [ $# -gt 0 ] && ! printf '%s\n' "$@" | grep -qx "$name"; then continue; fi
  corpus=$work/corpus_$name
  mkdir -p "$corpus"
  if [ -d "fuzz/corpus/$name" ]; then cp -R "fuzz/corpus/$name/." "$corpus/"; fi
  artifacts=$root/$build/artifacts/$name
  mkdir -p "$artifacts"

  echo "== running $name for ${seconds}s (max_len $max_len)"
  log=$work/$name.log
  status=0
  "$binary" -max_total_time="$seconds" -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$artifacts/" "$corpus" > "$log" 2>&1 || status=$?
  if [ "$status" != 0 ]; then
    tail -n 60 "$log"
    failed+=("$name (exit $status: see $artifacts)")
  else
    grep -E '^(Done|stat::)' "$log" || tail -n 5 "$log"
  fi
done < "$build/fuzzers.txt"

if [ ${#failed[@]} -gt 0 ]; then
  printf 'fuzz.sh: FAILED: %s\n' "${failed[@]}" >&2
  exit 1
fi
echo "fuzz.sh: all targets ran clean"
