# Sourced by the scripted tests under test/tools: TAP-style "ok - ..." / "not ok - ..." lines,
# and the same cases as a JUnit XML file for catkin's run_tests.
#   junit_begin SUITE            before the first case
#   ok "what"                    a passing case
#   not_ok "what" ["why"]        a failing case (counted in $failures)
#   junit_end [JUNIT.xml]        writes the XML (when a path is given) and the summary line;
#                                exits 1 when a case failed, 0 otherwise
junit_begin() {
  junit_suite=$1
  junit_start=$SECONDS
  failures=0
  cases=()
}
xml_escape() { sed -e 's/&/\&amp;/g' -e 's/</\&lt;/g' -e 's/>/\&gt;/g' -e 's/"/\&quot;/g' <<< "$1"; }
ok() {
  echo "ok - $1"
  cases+=("<testcase classname=\"$junit_suite\" name=\"$(xml_escape "$1")\"/>")
}
not_ok() {
  echo "not ok - $1${2:+: $2}"
  failures=$((failures + 1))
  cases+=("<testcase classname=\"$junit_suite\" name=\"$(xml_escape "$1")\"><failure message=\"$(xml_escape "${2:-failed}")\"/></testcase>")
}
junit_end() {
  local junit=${1:-}
  echo "# $((SECONDS - junit_start)) s"
  if [[ -n $junit ]]; then
    mkdir -p "$(dirname "$junit")"
    {
      echo '<?xml version="1.0" encoding="UTF-8"?>'
      echo "<testsuite name=\"${junit_suite}_test\" tests=\"${#cases[@]}\" failures=\"$failures\" errors=\"0\" time=\"$((SECONDS - junit_start))\">"
      printf '  %s\n' "${cases[@]}"
      echo '</testsuite>'
    } > "$junit"
  fi
  if [[ $failures -gt 0 ]]; then
    echo "${junit_suite}_test: $failures failed"
    exit 1
  fi
  echo "${junit_suite}_test: all passed"
  exit 0
}
