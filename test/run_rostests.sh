#!/usr/bin/env bash
# Runs every rostest of the package in turn (rostest starts its own master); non-zero if any fails.
# Usage: run_rostests.sh [name.test ...]   (default: all of test/rostest/)
set -u
cd "$(dirname "$0")/rostest"
tests=("$@")
[ ${#tests[@]} -gt 0 ] || tests=(*.test)
failed=()
for t in "${tests[@]}"; do
  start=$(date +%s)
  if rostest --text hybrid_sa "$t" > "/tmp/rostest_${t%.test}.log" 2>&1; then
    echo "rostest $t: passed ($(( $(date +%s) - start )) s)"
  else
    echo "rostest $t: FAILED ($(( $(date +%s) - start )) s); last lines of its log:"
    tail -40 "/tmp/rostest_${t%.test}.log"
    failed+=("$t")
  fi
done
echo "rostests: $(( ${#tests[@]} - ${#failed[@]} )) passed, ${#failed[@]} failed ${failed[*]:-}"
[ ${#failed[@]} -eq 0 ]
