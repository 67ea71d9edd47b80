# Google Benchmark targets. Run bench/run_ema_bench.sh for the EMA figures.
find_package(benchmark REQUIRED)

add_executable(ema_bench ema_bench.cpp)
target_link_libraries(ema_bench PRIVATE artimate::ema benchmark::benchmark)
artimate_warnings(ema_bench)

# Rig: IK + LBS per frame and bone heat on a 20k-vertex tongue (bench/run_rig_bench.sh runs it
# beside Blender); the simulated 60 s session for bench/run_compile_bench.sh.
add_executable(rig_bench rig_bench.cpp)
target_link_libraries(rig_bench PRIVATE artimate::ik artimate::rig artimate::model artimate::ema artimate::synth
  benchmark::benchmark nlohmann_json::nlohmann_json)
artimate_warnings(rig_bench)
add_executable(make_compile_session make_compile_session.cpp)
target_link_libraries(make_compile_session PRIVATE artimate::pipeline)
artimate_warnings(make_compile_session)

# mri-import on a synthetic 256³ label volume, per-stage times as counters (docs/mri-import.md).
add_executable(mri_bench mri_bench.cpp)
target_link_libraries(mri_bench PRIVATE artimate::pipeline benchmark::benchmark)
artimate_warnings(mri_bench)

# Volume audit of a 60 s, 200 Hz animation on a ~50,000-tet tongue, TetGen separately, and the
# single-threaded surface-volume baseline (bench/run_audit_bench.sh adds peak memory).
add_executable(audit_bench audit_bench.cpp)
target_link_libraries(audit_bench PRIVATE artimate::compare artimate::model benchmark::benchmark)
artimate_warnings(audit_bench)

# Shape measures per frame of the 5,000-vertex default tongue (issue 7; /tmp/perf-h.md).
add_executable(shape_bench shape_bench.cpp)
target_link_libraries(shape_bench PRIVATE artimate::compare artimate::model benchmark::benchmark)
artimate_warnings(shape_bench)

# FEM reference (issue 12): a warm-started frame on the default tongue's tets, beside one
# CHOLMOD factorisation + solve and one back-substitution of the same matrix (docs/physics.md).
if(CHOLMOD_INCLUDE_DIR AND CHOLMOD_LIBRARY)
  add_executable(physics_bench physics_bench.cpp)
  target_include_directories(physics_bench PRIVATE ${CHOLMOD_INCLUDE_DIR})
  target_link_libraries(physics_bench PRIVATE artimate::physics artimate::model benchmark::benchmark
    ${CHOLMOD_LIBRARY})
  artimate_warnings(physics_bench)
endif()
