#!/usr/bin/env bash
# The README's two commands on brand-new minimal Debian roots: for each release, a minbase root
# (mmdebstrap) with only git and make added, the commit under test cloned into it, then `make sim`
# and `make test` inside (chroot). Into the root go only the host's package-client settings (pip
# configuration and what it names, the certificate bundles, apt's extra configuration), nothing of
# the project but the clone. Needs root and mmdebstrap.
#
# Usage: fresh_check.sh [RELEASE ...]            (default: bookworm trixie)
# Cache (outside the clone): $HYBRID_SA_FRESH_CACHE, default ~/.cache/hybrid_sa/fresh-check: the
# root tarballs (rebuilt when older than 7 days), apt's and pip's downloads. Logs of each run:
# $HYBRID_SA_FRESH_CACHE/logs/<release>.log (the whole output, timestamped).
set -euo pipefail
repo=$(git -C "$(dirname "$0")/.." rev-parse --show-toplevel)
commit=$(git -C "$repo" rev-parse HEAD)
cache=${HYBRID_SA_FRESH_CACHE:-$HOME/.cache/hybrid_sa/fresh-check}
releases=("$@")
[ ${#releases[@]} -gt 0 ] || releases=(bookworm trixie)

[ "$(id -u)" -eq 0 ] || { echo "fresh-check: needs root (mmdebstrap, chroot, mounts)" >&2; exit 1; }
mkdir -p "$cache/logs"
command -v mmdebstrap > /dev/null || bash "$repo/tools/apt_install.sh" "$cache/logs/apt-host.log" mmdebstrap
[ -z "$(git -C "$repo" status --porcelain --untracked-files=no)" ] \
  || echo "fresh-check: the tree has uncommitted changes; only commit $commit is checked"
mkdir -p "$cache/logs" "$cache/pip"

root=
mounts=()
cleanup() {
  [ -n "$root" ] || return 0
  # Processes left inside the root (a master, a node) would keep its mounts busy.
  for p in /proc/[0-9]*; do
    [ "$(readlink "$p/root" 2>/dev/null)" = "$root" ] && kill -9 "${p#/proc/}" 2> /dev/null || true
  done
  for ((i = ${#mounts[@]} - 1; i >= 0; i--)); do
    umount "${mounts[i]}" 2> /dev/null || umount -l "${mounts[i]}" 2> /dev/null || true
  done
  mounts=()
  if findmnt -rn -o TARGET | grep -q "^$root/"; then
    echo "fresh-check: $root still has mounts; left in place" >&2
  else
    echo "fresh-check: root size $(du -sh "$root" | cut -f1)"
    rm -rf "$root"
  fi
  root=
}

mnt() {  # mnt TARGET ARGS...: mount and remember for cleanup
  local target=$1; shift
  mkdir -p "$target"
  mount "$@" "$target"
  mounts+=("$target")
}

# Host package-client settings: pip's configuration files and the local paths they name, the
# certificate bundles the environment names, apt.conf.d files no Debian package owns.
pip_files=()
for f in /etc/pip.conf /etc/xdg/pip/pip.conf /etc/xdg/pip/constraints.txt "$HOME/.config/pip/pip.conf" "$HOME/.pip/pip.conf"; do
  [ -f "$f" ] && pip_files+=("$f")
done
pip_dirs=()    # find-links and file:// indexes (with the folder above .../simple, which its links name)
#                bind-mounted read-only at the same path
pip_named=()   # files (a certificate, constraints): copied to /usr/local/share/host-pip, renamed there
for f in "${pip_files[@]}"; do
  while read -r p; do
    if [ -d "$p" ]; then pip_dirs+=("$p"); elif [ -f "$p" ]; then pip_named+=("$p"); fi
  done < <(grep -oE '(file://)?/[^ ]+' "$f" | sed 's#^file://##; s#/simple/*$##' | sort -u)
done
cert_vars=(PIP_CERT SSL_CERT_FILE REQUESTS_CA_BUNDLE CURL_CA_BUNDLE)
apt_extra=()
for f in /etc/apt/apt.conf.d/*; do
  dpkg -S "$f" > /dev/null 2>&1 || apt_extra+=("$f")
done

phase() { printf 'fresh-check %s: %-10s %4d s\n' "$1" "$2" "$3" | tee -a "$cache/logs/summary.txt"; }

# Runs in a subshell with errexit on: any failed step ends it, and its EXIT trap unmounts.
check_release() {
  local rel=$1 tarball="$cache/$1-minbase.tar" log="$cache/logs/$1.log" t0 rc=0
  trap cleanup EXIT
  trap 'exit 130' INT TERM
  t0=$SECONDS
  if [ ! -f "$tarball" ] || [ -n "$(find "$tarball" -mtime +7)" ]; then
    echo "fresh-check $rel: building the minbase root (mmdebstrap)"
    mmdebstrap --quiet --variant=minbase --include=git,make "$rel" "$cache/$rel-minbase.part.tar" \
      > "$log.mmdebstrap" 2>&1 || { tail -20 "$log.mmdebstrap"; return 1; }
    mv "$cache/$rel-minbase.part.tar" "$tarball"
  fi
  root=$(mktemp -d "${TMPDIR:-/var/tmp}/hybrid_sa_fresh_$rel.XXXXXX")
  tar -C "$root" -xf "$tarball"
  printf '127.0.0.1 localhost\n::1 localhost ip6-localhost ip6-loopback\n' > "$root/etc/hosts"
  cp /etc/resolv.conf "$root/etc/resolv.conf"
  mkdir -p "$root/usr/local/share/host-pip"
  for f in "${pip_files[@]}"; do
    mkdir -p "$root$(dirname "$f")"
    cp "$f" "$root$f"
    for n in "${pip_named[@]}"; do sed -i "s#$n#/usr/local/share/host-pip/$(basename "$n")#g" "$root$f"; done
  done
  for n in "${pip_named[@]}"; do cp "$n" "$root/usr/local/share/host-pip/"; done
  for f in "${apt_extra[@]}"; do cp "$f" "$root/etc/apt/apt.conf.d/"; done
  local envs=(HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin LANG=C.UTF-8 TERM=dumb)
  for v in "${cert_vars[@]}"; do
    local file=${!v:-}
    [ -n "$file" ] && [ -f "$file" ] || continue
    cp "$file" "$root/usr/local/share/host-pip/$(basename "$file")"
    envs+=("$v=/usr/local/share/host-pip/$(basename "$file")")
  done
  for v in $(compgen -e | grep -E '^PIP_' || true); do
    [ "$v" = PIP_CERT ] || envs+=("$v=${!v}")
  done
  mnt "$root/proc" -t proc proc
  mnt "$root/sys" -t sysfs sys
  mnt "$root/dev/pts" -t devpts devpts -o newinstance,ptmxmode=0666
  mnt "$root/dev/shm" -t tmpfs tmpfs
  mkdir -p "$cache/apt/$rel/partial"
  mnt "$root/var/cache/apt/archives" --bind "$cache/apt/$rel"
  mnt "$root/root/.cache/pip" --bind "$cache/pip"
  for p in "${pip_dirs[@]}"; do mnt "$root$p" --bind "$p" -o ro; done
  phase "$rel" root $((SECONDS - t0))

  git clone -q --no-hardlinks "$repo" "$root/root/hybrid_sa"
  git -C "$root/root/hybrid_sa" checkout -q "$commit"
  echo "fresh-check $rel: make sim, then make test, in a fresh clone of $commit (log: $log)"
  local t
  for target in sim test; do
    t=$SECONDS
    if ! chroot "$root" /usr/bin/env -i "${envs[@]}" bash -c "cd /root/hybrid_sa && make $target" 2>&1 \
         | while IFS= read -r line; do printf '[%5d s] %s\n' $((SECONDS - t0)) "$line"; done >> "$log"; then
      rc=1
    fi
    [ "$target" != sim ] || grep -E '^\[ *[0-9]+ s\] (apt|venv|build): (done|ready) in ' "$log" \
      | cut -c1-100 | sed "s/^/fresh-check $rel: /" || true
    phase "$rel" "make $target" $((SECONDS - t))
    if [ $rc -ne 0 ]; then
      echo "fresh-check $rel: make $target FAILED; last lines of $log:"; tail -40 "$log"
      grep -E 'rostest failure: ' "$log" | cut -c1-300 | sed "s/^/fresh-check $rel: /" || true
      break
    fi
  done
  [ $rc -ne 0 ] || grep -E '(rostests|unit tests): ' "$log" | tail -2 | sed "s/^/fresh-check $rel: /"
  grep -oE 'rostest near its time-limit: .*' "$log" | sort -u | sed "s/^/fresh-check $rel: /" || true
  cleanup
  phase "$rel" total $((SECONDS - t0))
  return $rc
}

main() {
  : > "$cache/logs/summary.txt"
  local failed=() rel
  for rel in "${releases[@]}"; do
    : > "$cache/logs/$rel.log"
    set +e
    (set -e; check_release "$rel")
    [ $? -eq 0 ] || failed+=("$rel")
    set -e
  done
  [ -z "${HYBRID_SA_FRESH_PUBLISH:-}" ] \
    || python3 "$repo/tools/fresh_summary.py" "$cache/logs" "$commit" "$repo/docs/results/fresh_check/summary.json" "${releases[@]}"
  [ ${#failed[@]} -eq 0 ] || { echo "fresh-check: FAILED on ${failed[*]}"; return 1; }
  echo "fresh-check: passed on ${releases[*]} (commit $commit)"
}
main; exit  # one line: bash has read all of it before a checkout changes this file
