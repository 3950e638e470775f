#!/usr/bin/env bash
# Installs those of the Debian packages named as arguments that this machine does not have.
# Usage: apt_install.sh LOG PACKAGE...   apt's output goes to LOG; a failure names the package.
# dpkg-query exits 1 for a package the machine has never seen, so its status is read per line.
set -u
log=$1; shift
missing=()
while read -r pkg; do
  [ -n "$pkg" ] && missing+=("$pkg")
done < <(comm -13 \
  <(dpkg-query -W -f='${Package} ${db:Status-Status}\n' "$@" 2>/dev/null | awk '$2 == "installed" {print $1}' | sort -u) \
  <(printf '%s\n' "$@" | sort -u))
[ ${#missing[@]} -eq 0 ] && exit 0

if [ "$(id -u)" -eq 0 ]; then
  sudo=()
elif command -v sudo > /dev/null; then
  sudo=(sudo)
else
  echo "apt: these Debian packages are missing and installing them needs root: ${missing[*]}" >&2
  echo "apt: run 'make' as root, or install sudo and allow this user to use it" >&2
  exit 1
fi

mkdir -p "$(dirname "$log")"
start=$SECONDS
echo "apt: installing ${#missing[@]} packages: ${missing[*]} (log: $log)"
if ! { "${sudo[@]}" apt-get update && DEBIAN_FRONTEND=noninteractive "${sudo[@]}" \
       apt-get install -y --no-install-recommends "${missing[@]}"; } > "$log" 2>&1; then
  echo "apt: failed; apt's errors (whole output in $log):" >&2
  grep -E '^(E|W): ' "$log" | tail -15 >&2   # apt's E: lines name the package it could not install
  exit 1
fi
echo "apt: done in $((SECONDS - start)) s ($(grep -c '^Setting up ' "$log") packages set up)"
