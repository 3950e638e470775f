#!/usr/bin/env bash
# The package from an install space (make install-check; part of make test): `catkin_make install`
# of a copy of this checkout (its tracked and untracked, not ignored, files) into a temporary
# workspace, then, in an environment that sees only that install space (no checkout, no devel space
# on any path), one trial of the smoke suite through run_experiments and the real sim.launch.
# Non-zero when a file is not installed or not found from the install space, or the trial did not run.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
PY=${PY:-$ROOT/.venv/bin/python3}
tmp=$(mktemp -d -t hybrid_sa_install.XXXXXX)
trap 'status=$?; [ $status -eq 0 ] && rm -rf "$tmp" || echo "install-check: kept $tmp"; exit $status' EXIT
start=$SECONDS

mkdir -p "$tmp/ws/src/hybrid_sa"
(cd "$ROOT" && git ls-files -z -co --exclude-standard -- ':!results' | xargs -0 tar -cf -) \
  | tar -xf - -C "$tmp/ws/src/hybrid_sa"
# A clean environment here too: a sourced devel space would be chained into the install's setup.bash.
(cd "$tmp/ws" && env -i HOME="$HOME" PATH=/usr/local/bin:/usr/bin:/bin catkin_make install -DPYTHON_EXECUTABLE="$PY" \
   -DPython_EXECUTABLE="$PY" -DCATKIN_ENABLE_TESTING=OFF -DCMAKE_INSTALL_PREFIX="$tmp/install" > "$tmp/build.log" 2>&1) \
  || { tail -30 "$tmp/build.log"; echo "install-check: catkin_make install failed"; exit 1; }
rm -rf "$tmp/ws"   # from here on only the install space exists
echo "install-check: installed in $((SECONDS - start)) s"

# A clean environment: the install space's setup.bash and the venv's python, nothing of the checkout.
env -i HOME="$HOME" PATH=/usr/local/bin:/usr/bin:/bin TMP="$tmp" VENV_BIN="$(dirname "$PY")" bash -c '
  set -eu
  set +u; source "$TMP/install/setup.bash"; set -u
  export PATH=$VENV_BIN:$PATH ROS_HOSTNAME=localhost ROS_HOME=$TMP/ros_home
  case "$ROS_PACKAGE_PATH$PYTHONPATH" in *"'"$ROOT"'"*) echo "install-check: the checkout is on a path"; exit 1;; esac
  python3 - <<EOF
import hybrid_sa, hybrid_sa.protocol.params as params, rospkg
share = rospkg.RosPack().get_path("hybrid_sa")
assert hybrid_sa.__file__.startswith("$TMP/install/"), hybrid_sa.__file__
assert params.CONFIG_DIR == "$TMP/install/share/hybrid_sa/config", params.CONFIG_DIR
print("install-check: python package %s, config %s" % (hybrid_sa.__file__, params.CONFIG_DIR))
EOF
  rosrun hybrid_sa run_experiments smoke --only arch=hybrid --out "$TMP/results" --jobs 1 --batch 1 \
    --no-progress --timeout 90
  grep -c ",ok,success," "$TMP/results/smoke/trials.csv" | grep -qx 1 \
    || { cat "$TMP/results/smoke/trials.csv"; echo "install-check: the trial did not succeed"; exit 1; }
'
echo "install-check: passed ($((SECONDS - start)) s)"
