#!/usr/bin/env bash
# The whole test suite: sets up and builds (scripts/setup.sh), then runs ctest.
# Tests that need ../shared skip themselves when it is absent.
#
#   scripts/test.sh             Release build in build/
#   scripts/test.sh --sanitize  AddressSanitizer + UBSan build in build-asan/
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = "--sanitize" ]; then
  export ILNET_SANITIZE=1
  export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
  export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
  build_dir="${ILNET_BUILD_DIR:-build-asan}"
else
  build_dir="${ILNET_BUILD_DIR:-build}"
fi
bash scripts/setup.sh
ctest --test-dir "$build_dir" --output-on-failure -j"$(nproc)"
