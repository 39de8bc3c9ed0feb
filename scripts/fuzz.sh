#!/usr/bin/env bash
# Builds every fuzz/fuzz_<name>.cpp as a libFuzzer target with ASan and UBSan into build/fuzz/,
# then runs each for FUZZ_SECONDS (default 30) on a temporary copy of fuzz/corpus/<name>/, so the
# repository stays clean. Each target names what it links in its first 10 lines, with paths
# relative to the repository root (repeat a line to stay within the column limit):
#   // FUZZ_SOURCES: src/io/line_source.cpp src/io/log_reader.cpp
#   // FUZZ_SOURCES: src/io/carmen_log.cpp
#   // FUZZ_LIBS: -lz
# Usage: scripts/fuzz.sh [name...]   (default: all targets; e.g. scripts/fuzz.sh log_parser)
# Environment: FUZZ_SECONDS, FUZZ_MAX_LEN (default 16384 bytes: a few log lines), CXX_FUZZ.
# Exits non-zero if a target does not build or its run finds a crash; inputs that crashed are
# kept in build/fuzz/artifacts/<name>/.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
seconds=${FUZZ_SECONDS:-30}
max_len=${FUZZ_MAX_LEN:-16384}
cxx=${CXX_FUZZ:-clang++}
out=$root/build/fuzz
mkdir -p "$out"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

failed=()
for src in "$root"/fuzz/fuzz_*.cpp; do
  [ -e "$src" ] || { echo "fuzz.sh: no fuzz/fuzz_*.cpp targets" >&2; exit 1; }
  name=$(basename "$src" .cpp)
  name=${name#fuzz_}
  if [ $# -gt 0 ] && ! printf '%s\n' "$@" | grep -qx "$name"; then continue; fi

  # Only the first 10 lines count, so a later comment cannot change the build.
  sources=$(head -n 10 "$src" | sed -n 's|^// FUZZ_SOURCES:||p' | tr '\n' ' ')
  libs=$(head -n 10 "$src" | sed -n 's|^// FUZZ_LIBS:||p' | tr '\n' ' ')
  if [ -z "${sources// /}" ]; then
    echo "fuzz.sh: $src has no '// FUZZ_SOURCES:' line" >&2
    failed+=("$name (no FUZZ_SOURCES)")
    continue
  fi

  binary=$out/fuzz_$name
  echo "== building $name"
  # shellcheck disable=SC2086  # the source and library lists are meant to split into words
  if ! (cd "$root" && "$cxx" -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined \
      -fno-sanitize-recover=undefined -fno-omit-frame-pointer -Iinclude -I/usr/include/eigen3 \
      "$src" $sources -o "$binary" $libs); then
    failed+=("$name (build)")
    continue
  fi

  corpus=$work/corpus_$name
  mkdir -p "$corpus"
  if [ -d "$root/fuzz/corpus/$name" ]; then cp -R "$root/fuzz/corpus/$name/." "$corpus/"; fi
  artifacts=$out/artifacts/$name
  mkdir -p "$artifacts"

  echo "== running $name for ${seconds}s (max_len $max_len)"
  log=$work/$name.log
  status=0
  "$binary" -max_total_time="$seconds" -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$artifacts/" "$corpus" >"$log" 2>&1 || status=$?
  if [ "$status" != 0 ]; then
    tail -n 60 "$log"
    failed+=("$name (exit $status: see $artifacts)")
  else
    grep -E '^(Done|stat::)' "$log" || tail -n 5 "$log"
  fi
done

if [ ${#failed[@]} -gt 0 ]; then
  printf 'fuzz.sh: FAILED: %s\n' "${failed[@]}" >&2
  exit 1
fi
echo "fuzz.sh: all targets ran clean"
