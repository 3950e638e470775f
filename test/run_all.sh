#!/usr/bin/env bash
# make test: ruff's lint and format checks (ruff.toml), the pytest unit suite (on every core, pytest-xdist; no ROS master; it checks the
# layer contract, .importlinter), every rostest, the package from an install
# space (install_check.sh), then the docs' generated blocks against docs/results/ (make docs-check).
# The rostests' count, failed cases and tests near their time-limit, then pytest's summary line, are
# repeated last (a CI log shows its end); the exit status is non-zero when anything failed.
set -u
cd "$(dirname "$0")/.."
unit_log=$(mktemp -t hybrid_sa_unit.XXXXXX)
ros_log=$(mktemp -t hybrid_sa_rostests.XXXXXX)
trap 'rm -f "$unit_log" "$ros_log"' EXIT
ruff check . && ruff format --check .
lint=$?
python3 -m pytest test/unit -q -p no:cacheprovider -n auto 2>&1 | tee "$unit_log"
unit=${PIPESTATUS[0]}
bash test/run_rostests.sh 2>&1 | tee "$ros_log"
ros=${PIPESTATUS[0]}
bash test/install_check.sh
install=$?
python3 -m hybrid_sa.campaigns.publish docs --check
docs=$?
grep -E '^(rostests: |rostest failure: |rostest near its time-limit: )' "$ros_log" || true
[ "$lint" -eq 0 ] || echo "lint: ruff check or ruff format --check failed (make format rewrites the tree)"
echo "unit tests: $(tail -1 "$unit_log")"
[ "$lint" -eq 0 ] && [ "$unit" -eq 0 ] && [ "$ros" -eq 0 ] && [ "$install" -eq 0 ] && [ "$docs" -eq 0 ]
