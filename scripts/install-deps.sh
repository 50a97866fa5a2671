#!/usr/bin/env bash
# Installs every dependency of hurdle: Debian 12 packages (apt-get), then the JavaScript that
# report.html inlines (three.js, pinned with its integrity hash in tools/report/package-lock.json)
# into .cache/npm with `npm ci`. Nothing is downloaded by the build afterwards.
# Idempotent: packages already present are skipped. Works as root or through sudo.
set -euo pipefail
cd "$(dirname "$0")/.."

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
  chromium
)
# npm for the report's three.js; a Node.js that ships its own npm (e.g. NodeSource's) is kept.
if ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
else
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
fi

# three.js for report.html: the lock file's exact version and hash, into .cache/npm (git
# ignores .cache/); CMake finds .cache/npm/node_modules/three/build/three.min.js.
npm_dir=.cache/npm
if [ -f "$npm_dir/node_modules/three/build/three.min.js" ] &&
  cmp -s tools/report/package-lock.json "$npm_dir/package-lock.json"; then
  echo "install-deps: three.js present in $npm_dir"
else
  echo "install-deps: npm ci of tools/report (three.js) into $npm_dir"
  mkdir -p "$npm_dir"
  cp tools/report/package.json tools/report/package-lock.json "$npm_dir/"
  npm ci --prefix "$npm_dir" --ignore-scripts --no-audit --no-fund --loglevel=error
fi
