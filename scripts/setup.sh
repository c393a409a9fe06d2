#!/usr/bin/env bash
# Installs the Debian packages ringshear builds against, if any is missing. Idempotent: on a machine
# that already has them it only checks. Needs root (or sudo) on a fresh machine.
set -euo pipefail
packages=(build-essential cmake git libeigen3-dev libnlopt-cxx-dev libfccp-dev catch2 libtomlplusplus-dev
          libcli11-dev libfmt-dev gnuplot-nox libopenmpi-dev openmpi-bin clang-format)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi
echo "setup: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
