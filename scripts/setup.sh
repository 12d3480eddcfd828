#!/usr/bin/env bash
# Installs the Debian 12 packages drumseg needs to build, test and make figures.
# Idempotent: installs only what is missing. Needs root (or sudo).
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libeigen3-dev libsundials-dev libfftw3-dev libhdf5-dev
  libgtest-dev libcli11-dev libtomlplusplus-dev
  libplplot-dev plplot-driver-cairo
  hdf5-tools python3
  openmpi-bin libopenmpi-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "setup: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
