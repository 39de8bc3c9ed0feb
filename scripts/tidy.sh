#!/usr/bin/env bash
# clang-tidy (.clang-tidy) on the sources in src/ (and through them the headers in include/ and
# src/), with the compile commands of a configured build (CMAKE_EXPORT_COMPILE_COMMANDS is on).
# Fails on any finding (WarningsAsErrors).
# Usage: scripts/tidy.sh [--base REF] [FILE.cpp...]
#   no argument: every src/**/*.cpp;  --base REF: only the sources changed since the merge base
#   with REF, and the sources that include a changed header directly or through other headers
#   (read from the build's compiler depfiles, CMakeFiles/*/src/**/*.cpp.o.d);  FILE...: those files.
# Environment: BUILD_DIR (default build; must be configured and have generated the service
#   headers, i.e. built once), JOBS (default 2), CLANG_TIDY (default clang-tidy).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
build=${BUILD_DIR:-build}
jobs=${JOBS:-2}
tidy=${CLANG_TIDY:-clang-tidy}
[ -f "$build/compile_commands.json" ] ||
  { echo "tidy.sh: no $build/compile_commands.json: configure and build first" >&2; exit 2; }

files=()
if [ "${1:-}" = "--base" ]; then
  base=$(git merge-base "${2:?--base needs a git ref}" HEAD)
  mapfile -t changed < <(git diff --name-only --diff-filter=d "$base" -- src include)
  for f in "${changed[@]}"; do
    case $f in
      src/*.cpp) files+=("$f") ;;
      *.hpp)  # every source whose object depends on it, by the compiler's depfile
        mapfile -t users < <(grep -rlF "/$f" "$build"/CMakeFiles --include='*.cpp.o.d' |
          sed -E 's#^.*/CMakeFiles/[^/]+\.dir/##; s#\.o\.d$##' | grep '^src/' || true)
        # A build dir that outlived a deleted source keeps its depfile: only existing sources.
        for u in "${users[@]}"; do if [ -f "$u" ]; then files+=("$u"); fi; done ;;
    esac
  done
  if [ ${#files[@]} -eq 0 ]; then echo "tidy.sh: no source changed since $base"; exit 0; fi
  mapfile -t files < <(printf '%s\n' "${files[@]}" | sort -u)
elif [ $# -gt 0 ]; then
  files=("$@")
else
  mapfile -t files < <(find src -name '*.cpp' | sort)
fi

echo "== clang-tidy on ${#files[@]} files ($jobs at a time)"
start=$(date +%s)
log=$(mktemp)
trap 'rm -f "$log"' EXIT
status=0
printf '%s\n' "${files[@]}" |
  xargs -P "$jobs" -n 1 "$tidy" -p "$build" --quiet > "$log" 2>&1 || status=$?
# clang-tidy prints "N warnings generated." for diagnostics it suppressed (system headers).
grep -vE '^[0-9]+ warnings? (and [0-9]+ errors? )?generated\.$|^Suppressed [0-9]+ warnings|^Use -header-filter|^Use -system-headers' "$log" || true
echo "tidy.sh: ${#files[@]} files in $(($(date +%s) - start)) s"
if [ "$status" != 0 ]; then
  echo "tidy.sh: FAILED (findings above; fix them or NOLINT(check) with the reason)" >&2
  exit 1
fi
echo "tidy.sh: clean"
