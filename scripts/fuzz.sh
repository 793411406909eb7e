#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz, clang-14 with ASan + UBSan, in
# build-fuzz/) and runs each for a bounded time from its committed seed corpus
# tests/fuzz/corpus/<target>/. New inputs go to a temporary folder: the
# committed corpus is only read. Exits non-zero naming the target and the
# input that crashed, leaked, hit undefined behaviour or asked for too much
# memory.
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]
#     SECONDS_PER_TARGET  default 10; 0 only replays the committed corpus
#     TARGET              default all: fuzz_box_file fuzz_otb_meta
#                         fuzz_toolkit_annotations fuzz_tfjs fuzz_tflite
#                         fuzz_matconvnet fuzz_eval_files fuzz_dataset_files
#   FUZZ_KEEP=DIR keeps what the fuzzers add (DIR/<target>/) instead of
#   throwing it away; add what you want kept to tests/fuzz/corpus/.
#   ILNET_FUZZ_NO_BUILD=1 runs the targets already in build-fuzz/.
#   ILNET_FUZZ_BUILD_DIR=DIR builds in DIR instead of build-fuzz/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-10}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_box_file fuzz_otb_meta fuzz_toolkit_annotations fuzz_tfjs fuzz_tflite
                                     fuzz_matconvnet fuzz_eval_files fuzz_dataset_files)
build_dir="${ILNET_FUZZ_BUILD_DIR:-build-fuzz}"
if ! command -v clang++-14 >/dev/null; then
  echo "fuzz.sh: clang++-14 is missing (scripts/setup.sh installs clang-14 and libclang-rt-14-dev)" >&2
  exit 1
fi
[ -f /root/.ccache_env ] && . /root/.ccache_env
if [ -z "${ILNET_FUZZ_NO_BUILD:-}" ]; then
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 \
    -DILNET_FUZZ=ON -DILNET_BUILD_TESTS=OFF -DILNET_BUILD_BENCHMARKS=OFF -DILNET_BUILD_PYTHON=OFF >/tmp/ilnet-fuzz-configure.$$.log 2>&1 ||
    { cat /tmp/ilnet-fuzz-configure.$$.log >&2; echo "fuzz.sh: configuring $build_dir failed" >&2; exit 1; }
  rm -f /tmp/ilnet-fuzz-configure.$$.log
  cmake --build "$build_dir" --target "${targets[@]}" -j"$(nproc)"
fi

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0:handle_abort=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
artifacts="$build_dir/fuzz-artifacts"
mkdir -p "$artifacts"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
failed=()
for t in "${targets[@]}"; do
  seeds="tests/fuzz/corpus/$t"
  [ -d "$seeds" ] || { echo "fuzz.sh: no seed corpus $seeds" >&2; exit 1; }
  new="${FUZZ_KEEP:+$FUZZ_KEEP/$t}"
  new="${new:-$work/$t}"
  mkdir -p "$new"
  log="$artifacts/$t.log"
  dict=()
  [ -f "tests/fuzz/$t.dict" ] && dict=(-dict="tests/fuzz/$t.dict")
  if [ "$seconds" = 0 ]; then
    args=(-runs=0)
  else
    args=(-max_total_time="$seconds" -print_final_stats=1)
  fi
  # -rss_limit_mb / -malloc_limit_mb: a parser must bound its memory by its
  # input (a few KB here), so 1 GiB of requests is a bug, not a big model.
  if "$build_dir/tests/fuzz/$t" "${args[@]}" "${dict[@]}" -timeout=10 -rss_limit_mb=1536 -malloc_limit_mb=1024 \
       -max_len=16384 -artifact_prefix="$artifacts/$t-" "$new" "$seeds" >"$log" 2>&1; then
    echo "fuzz.sh: $t ok ($(ls "$seeds" | wc -l) seeds; $(grep -E '^(stat::number_of_executed_units|#[0-9]+.*DONE)' "$log" | tail -1))"
  else
    crash="$(grep -oE "Test unit written to [^ ]+" "$log" | tail -1 | sed 's/Test unit written to //')"
    same=""
    if [ -n "$crash" ]; then  # a committed input that fails again: name it
      for f in "$seeds"/*; do cmp -s "$f" "$crash" && same=" (= $f)" && break; done
    fi
    echo "fuzz.sh: $t FAILED on input ${crash:-(see log)}$same; log $log; reproduce: $build_dir/tests/fuzz/$t ${crash:-$seeds}" >&2
    grep -E "ERROR: |SUMMARY: |runtime error|fuzz harness|uncaught exception|terminate called" "$log" | head -5 >&2 || true
    failed+=("$t")
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz.sh: ${#failed[@]} target(s) failed: ${failed[*]}" >&2
  exit 1
fi
echo "fuzz.sh: all ${#targets[@]} targets passed (${seconds}s each)"
