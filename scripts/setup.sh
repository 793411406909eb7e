#!/usr/bin/env bash
# Installs every system package ilnet needs (Debian bookworm, apt-get) and
# builds it in build/ (Release). Idempotent and non-interactive: packages
# already installed are not touched, and the build is incremental.
#
#   ILNET_BUILD_DIR=dir   build somewhere else (default: build)
#   ILNET_SANITIZE=1      AddressSanitizer + UBSan build (default dir: build-asan)
set -euo pipefail
cd "$(dirname "$0")/.."

# The package list is one file, one package a line ('#' starts a comment).
mapfile -t packages < <(sed -e 's/#.*//' -e 's/[[:space:]]//g' -e '/^$/d' scripts/apt-packages.txt)

# A node with npm installed outside Debian (nvm, NodeSource) is used as it is.
if command -v npm >/dev/null 2>&1 && ! dpkg-query -W -f='${Status}' npm 2>/dev/null | grep -q "install ok installed"; then
  filtered=()
  for p in "${packages[@]}"; do [[ $p == nodejs || $p == npm ]] || filtered+=("$p"); done
  packages=("${filtered[@]}")
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  "${sudo_cmd[@]}" apt-get update -q
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

bash scripts/fetch_models.sh

# The independent reference for the imported models: TensorFlow.js (pure JS).
if [ ! -d tests/reference/node_modules/@tensorflow/tfjs ]; then
  echo "setup: installing the tfjs reference (tests/reference)"
  (cd tests/reference && npm ci --no-audit --no-fund --loglevel=error)
fi

sanitize=OFF
default_dir=build
if [ "${ILNET_SANITIZE:-0}" = 1 ]; then sanitize=ON; default_dir=build-asan; fi
build_dir="${ILNET_BUILD_DIR:-$default_dir}"
build_type=Release
[ "$sanitize" = ON ] && build_type=RelWithDebInfo
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="$build_type" -DILNET_SANITIZE="$sanitize" >/dev/null
cmake --build "$build_dir" -j"$(nproc)"
echo "setup: built $build_dir/ilnet"
