# Shared by the bench/run_*_bench.sh scripts (sourced).

# configure_bench_build SOURCE_DIR BUILD_DIR: configures BUILD_DIR in Release with benchmarks
# on and tests off, unless it is already a build folder (has a CMakeCache.txt).
configure_bench_build() {
  if [ ! -f "$2/CMakeCache.txt" ]; then
    cmake -S "$1" -B "$2" -DCMAKE_BUILD_TYPE=Release -DARTIMATE_BUILD_BENCH=ON \
          -DARTIMATE_BUILD_TESTS=OFF >/dev/null
  fi
}
