#!/usr/bin/env bash
# Installs every system package ilnet needs (Debian bookworm, apt-get; the list
# is scripts/apt-packages.txt, installed by scripts/install_packages.sh) and
# builds it in build/ (Release). Idempotent and non-interactive: packages
# already installed are not touched, and the build is incremental.
#
#   ILNET_BUILD_DIR=dir   build somewhere else (default: build)
#   ILNET_SANITIZE=1      AddressSanitizer + UBSan build (default dir: build-asan)
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install_packages.sh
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
