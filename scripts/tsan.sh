#!/usr/bin/env bash
# ThreadSanitizer run of Artimate's multi-threaded parts on a small case (issue 17):
#   scripts/tsan.sh [BUILD_DIR]      (default build-tsan; clang, -fsanitize=thread)
# - core/parallel.h's parallel_for (core_tests ParallelTest.*),
# - bone-heat weights (rig_tests *Weights*), run in parallel per bone,
# - VTK writing: `artimate compile --vtk` writes the frames' .vtp files in parallel
#   (pipeline/bundle.cpp, 2 threads here), and
# - the volume audit: `artimate audit --threads 2` (compare/audit.cpp's parallel_for).
# The embedded default is the small case. Any TSan report fails the run (halt_on_error).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build-tsan}"
jobs="${ARTIMATE_JOBS:-2}"
launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DARTIMATE_BUILD_BENCH=OFF "${launcher[@]}" \
  "-DCMAKE_CXX_FLAGS=-fsanitize=thread -fno-omit-frame-pointer" \
  "-DCMAKE_C_FLAGS=-fsanitize=thread -fno-omit-frame-pointer" \
  "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread" "-DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=thread"
cmake --build "$build" -j"$jobs" --target core_tests rig_tests artimate

export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 ${TSAN_OPTIONS:-}"
start=$(date +%s)
"$build/tests/core_tests" --gtest_filter='ParallelTest.*'
"$build/tests/rig_tests" --gtest_filter='*Weights*'
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
exe="$(pwd)/$build/apps/artimate"
(cd "$work" && OMP_NUM_THREADS=2 "$exe" -q compile --out out --vtk --vtk-every 4)
(cd "$work" && "$exe" -q audit out/default --out audit --threads 2 --no-plots)
echo "tsan.sh: ThreadSanitizer clean ($(( $(date +%s) - start )) s of runs)"
