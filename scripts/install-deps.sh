#!/usr/bin/env bash
# Installs every system dependency of hurdle from Debian 12 packages.
# Idempotent: packages already present are skipped. Works as root or through sudo.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev
  libpcl-dev
  libopencv-dev
  libcgal-dev
  libembree-dev
  libgtest-dev libgmock-dev
  libbenchmark-dev
  libtbb-dev
  libfcl-dev
  nlohmann-json3-dev
  libcli11-dev
  liburdfdom-dev
  libplplot-dev plplot-driver-cairo
  clang-14 libclang-rt-14-dev libfuzzer-14-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

if [ "$(id -u)" -eq 0 ]; then
  SUDO=""
elif command -v sudo >/dev/null 2>&1; then
  SUDO="sudo"
else
  echo "install-deps: need root or sudo to install: ${missing[*]}" >&2
  exit 1
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
