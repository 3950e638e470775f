#!/usr/bin/env bash
# make test: the pytest unit suite (no ROS master), every rostest, then the package from an install
# space (install_check.sh). pytest's summary line is repeated last; the exit status is non-zero when
# anything failed.
set -u
cd "$(dirname "$0")/.."
unit_log=$(mktemp -t hybrid_sa_unit.XXXXXX)
trap 'rm -f "$unit_log"' EXIT
python3 -m pytest test/unit -q -p no:cacheprovider 2>&1 | tee "$unit_log"
unit=${PIPESTATUS[0]}
bash test/run_rostests.sh
ros=$?
bash test/install_check.sh
install=$?
echo "unit tests: $(tail -1 "$unit_log")"
[ "$unit" -eq 0 ] && [ "$ros" -eq 0 ] && [ "$install" -eq 0 ]
