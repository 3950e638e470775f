#!/usr/bin/env bash
# Runs every rostest of the package in turn (rostest starts its own master); non-zero if any fails.
# Usage: run_rostests.sh [name.test ...]   (default: all of test/rostest/, folder by folder)
# A rostest is named by its file name (faults_live.test) wherever it is in test/rostest/'s folders by node or
# feature (faults/faults_live.test, as a path, does as well): every .test file has a name of its own, by which
# rostest finds it in the package.
set -u
cd "$(dirname "$0")/rostest"
names=("$@")
[ ${#names[@]} -gt 0 ] || mapfile -t names < <(find . -name '*.test' -type f | sed 's|^\./||' | sort)
tests=()
for t in "${names[@]}"; do
  name=$(basename "$t"); [[ $name == *.test ]] || name=$name.test
  found=$(find . -name "$name" -type f | sed 's|^\./||')
  [ -n "$found" ] && [ "$(wc -l <<< "$found")" -eq 1 ] \
    || { echo "run_rostests.sh: no rostest (or more than one) named $name under test/rostest/" >&2; exit 2; }
  tests+=("$found")
done
# Logs and the tests' result folders go to a directory of this run alone, so two runs on one
# machine never share a file; it is kept only when something failed.
own_tmp=
if [ -z "${HYBRID_SA_TEST_TMP:-}" ]; then
  own_tmp=1; HYBRID_SA_TEST_TMP=$(mktemp -d -t hybrid_sa_rostest.XXXXXX)
fi
export HYBRID_SA_TEST_TMP
# rostest writes its result files under ROS_HOME (~/.ros/test_results): one per run as well.
export ROS_HOME=$HYBRID_SA_TEST_TMP/ros_home
failed=()
summary=()
# "rostest failure: <file> <case>: <message> | <failing line>" for each failed case of a log: rosunit
# prints a case as "[pkg.rosunit-node/case][FAILURE]---", its message, its traceback, a line of dashes.
failed_cases() {
  awk -v t="$1" '
    match($0, /\]\[(FAILURE|ERROR)\]-*$/) { n = split(substr($0, 1, RSTART - 1), p, "/"); name = p[n]
      msg = ""; last = ""; inside = 1; next }
    inside && /^-+$/ { gsub(/^ +/, "", last); printf "rostest failure: %s %s: %s | %s\n", t, name, msg, last
      inside = 0; next }
    inside && NF { if (msg == "") msg = $0; else last = $0 }' "$2" | head -10
  # no failed case: the test node itself failed (a time-out, a crash); rostest says why on "ERROR: ..."
  grep -q '\]\[\(FAILURE\|ERROR\)\]' "$2" || echo "rostest failure: $1: no case failed; \
$(grep -m1 -E '^(ERROR|FAILURE): ' "$2" || echo "its log ends: $(tail -1 "$2")")"
}
# A passing test that used most of its time-limit fails on a slower or busier machine: named at the end.
near_limit=()
# (the sum of its test nodes' time-limits, which rostest runs one after another)
time_limit() { grep -o 'time-limit="[0-9.]*"' "$1" | tr -dc '0-9.\n' | awk '{ s += $1 } END { if (NR) printf "%d", s }'; }
for path in "${tests[@]}"; do
  t=$(basename "$path")
  start=$(date +%s)
  log="$HYBRID_SA_TEST_TMP/rostest_${t%.test}.log"
  # rostest's exit status alone is not trusted: its summary must say SUCCESS with at least one test
  # (a test node named like a launched node replaces it and runs nothing).
  if rostest hybrid_sa "$t" > "$log" 2>&1 && grep -q 'RESULT: SUCCESS' "$log" \
     && ! grep -qE '^ \* TESTS: 0$' "$log"; then
    took=$(( $(date +%s) - start )); limit=$(time_limit "$path")
    echo "rostest $t: passed ($took s)"
    [ -z "$limit" ] || [ $(( took * 10 )) -lt $(( limit * 7 )) ] \
      || near_limit+=("rostest near its time-limit: $t took $took s of its ${limit} s")
  else
    echo "rostest $t: FAILED ($(( $(date +%s) - start )) s); last lines of its log:"
    grep -E "FAIL|ERROR|Error|Traceback|assert" "$log" | head -30; tail -25 "$log"
    failed+=("$t")
    summary+=("$(failed_cases "$t" "$log")")
  fi
done
echo "rostests: $(( ${#tests[@]} - ${#failed[@]} )) passed, ${#failed[@]} failed ${failed[*]:-}"
[ ${#summary[@]} -eq 0 ] || printf '%s\n' "${summary[@]}"
[ ${#near_limit[@]} -eq 0 ] || printf '%s\n' "${near_limit[@]}"
if [ ${#failed[@]} -eq 0 ]; then [ -z "$own_tmp" ] || rm -rf "$HYBRID_SA_TEST_TMP"; else echo "rostest logs: $HYBRID_SA_TEST_TMP"; exit 1; fi
