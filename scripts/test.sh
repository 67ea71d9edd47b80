#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds Artimate and runs every test:
# the GoogleTest suites and CLI tests (GCC, Release), then the libFuzzer targets for a
# bounded time each (clang, separate build folder), then a representative subset of the unit
# and CLI tests under AddressSanitizer + UndefinedBehaviorSanitizer (clang, build-asan; budget
# and subset in docs/reliability.md). The sanitizer stage is opt-in (ARTIMATE_ASAN=1) until its
# time has been measured on the CI machine.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${ARTIMATE_JOBS:-2}"

bash scripts/setup.sh

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs"
ctest --test-dir build -j"$jobs" --output-on-failure --timeout 900

if [ -f fuzz/CMakeLists.txt ]; then
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DARTIMATE_BUILD_FUZZ=ON -DARTIMATE_BUILD_TESTS=OFF -DARTIMATE_BUILD_BENCH=OFF
  cmake --build build-fuzz -j"$jobs" --target artimate_fuzzers
  ctest --test-dir build-fuzz -L fuzz -j"$jobs" --output-on-failure
fi

# AddressSanitizer + UndefinedBehaviorSanitizer stage (docs/reliability.md: ~10 min on 2 cores).
# The subset (docs/reliability.md): the unit tests of core, ema, the mesh readers, checks and
# MRI volumes (not remeshing, repair or TetGen), armature, seeds, weights, skinning, the glTF
# reader, ik, configuration and manifest; the CLI tests of bad and worst-case inputs.
if [ "${ARTIMATE_ASAN:-0}" = 1 ]; then
  asan="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
  CC=clang CXX=clang++ cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DARTIMATE_BUILD_BENCH=OFF "-DCMAKE_CXX_FLAGS=$asan" "-DCMAKE_C_FLAGS=$asan" \
    "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined" \
    "-DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=address,undefined"
  cmake --build build-asan -j"$jobs" --target core_tests ema_tests mesh_tests rig_tests ik_tests \
    pipeline_tests artimate
  # detect_leaks=0: GraphViz's cgraph and VTK keep process-lifetime allocations.
  ASAN_OPTIONS="detect_leaks=0:abort_on_error=1:${ASAN_OPTIONS:-}" \
  UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}" \
    ctest --test-dir build-asan -j"$jobs" --output-on-failure --timeout 600 \
      -R '^(Segmentation|Est|Pos|Filter|Table|Recording|Detect|ChannelMap|Repair|Orientation|HeadCorrect|Ndi|Text|Rigid|Parallel|FileIo|Limits|Error|Sha256|MeshIo|MeshMeasures|MeshCheck|MeshWeld|MeshUnits|MriVolume|VolumeHeader|MeshReaderLimits|TriangleTree|Laplacian|Landmarks|Armature|Seeds|Skinning|GltfRead|Ik|Targets|Config|Manifest|BoneHeat)Test[.]|^cli_(info_bad|convert_bad|limits_|mesh_bad_inputs|missing_input|help|version)'
fi
