#!/usr/bin/env bash
# The README's two commands, in one script:
#   bash scripts/run.sh demo   install what is missing, build, run the demo into out/demo
#   bash scripts/run.sh test   install what is missing, build, run the whole test suite
#   bash scripts/run.sh sanitize   the same suite built with address+undefined sanitizers
# Environment: JOBS (default: nproc).
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-demo}"
jobs="${JOBS:-$(nproc)}"

bash scripts/install-deps.sh

build() {  # build DIR [cmake args...]
  local dir="$1"
  shift
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
  cmake --build "$dir" -j "$jobs"
}

case "$mode" in
  demo)
    build build
    # The paper's world, its semantic map, amcl vs semantic+ side by side: video, snapshots,
    # semantic map picture and report.md in out/demo (README, "Two commands").
    ./build/apps/semloc demo -o out/demo
    ;;
  test)
    build build
    (cd build && ctest --output-on-failure -j "$jobs")
    ;;
  sanitize)
    build build-asan -DSEMLOC_SANITIZE=ON -DSEMLOC_BUILD_BENCH=OFF
    # Mesa's llvmpipe keeps allocations for the process lifetime; they are not ours. Processes
    # that start GL run the leak check once before Mesa starts (render/egl_context.cc).
    (cd build-asan && ASAN_OPTIONS=detect_leaks=1 \
      LSAN_OPTIONS=suppressions="$PWD/../scripts/lsan_mesa.supp" \
      UBSAN_OPTIONS=print_stacktrace=1 ctest --output-on-failure -j "$jobs")
    ;;
  *)
    echo "usage: bash scripts/run.sh demo|test|sanitize" >&2
    exit 2
    ;;
esac
