#!/usr/bin/env bash
# make test: the pytest unit suite (no ROS master), then every rostest. pytest's summary line is
# repeated last; the exit status is non-zero when anything failed.
set -u
cd "$(dirname "$0")/.."
python3 -m pytest test/unit -q -p no:cacheprovider 2>&1 | tee /tmp/hybrid_sa_unit.log
unit=${PIPESTATUS[0]}
bash test/run_rostests.sh
ros=$?
echo "unit tests: $(tail -1 /tmp/hybrid_sa_unit.log)"
[ "$unit" -eq 0 ] && [ "$ros" -eq 0 ]
