# libFuzzer targets for the EMA and segmentation readers (only with -DARTIMATE_BUILD_FUZZ=ON
# and clang). See fuzz/README.md for the CI commands.
#
# The fuzzers link instrumented copies of the core and ema libraries, compiled from the
# same sources as artimate::core / artimate::ema but with coverage and sanitizers, so that
# the regular libraries (and every other test in the same build folder) stay uninstrumented.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ARTIMATE_BUILD_FUZZ needs clang (libFuzzer); configure with "
                      "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
endif()

set(ARTIMATE_FUZZ_TIME 20 CACHE STRING "Seconds each fuzz_* CTest runs its fuzzer")
set(ARTIMATE_FUZZ_SANITIZERS "address,undefined" CACHE STRING
    "Sanitizers of the fuzz build (besides fuzzer)")
set(_fuzz_compile -fsanitize=fuzzer-no-link,${ARTIMATE_FUZZ_SANITIZERS}
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
set(_fuzz_link -fsanitize=fuzzer,${ARTIMATE_FUZZ_SANITIZERS})

# artimate_fuzz_copy(NAME ORIGINAL DEPS...): NAME built from ORIGINAL's sources, instrumented.
function(artimate_fuzz_copy name original)
  get_target_property(sources ${original} SOURCES)
  get_target_property(source_dir ${original} SOURCE_DIR)
  set(abs)
  foreach(s IN LISTS sources)
    if(IS_ABSOLUTE "${s}")
      list(APPEND abs "${s}")
    else()
      list(APPEND abs "${source_dir}/${s}")
    endif()
  endforeach()
  add_library(${name} STATIC ${abs})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_features(${name} PUBLIC cxx_std_17)
  target_compile_options(${name} PRIVATE ${_fuzz_compile})
  target_link_libraries(${name} PUBLIC ${ARGN})
endfunction()

artimate_fuzz_copy(artimate_fuzz_core artimate_core Eigen3::Eigen)
artimate_fuzz_copy(artimate_fuzz_ema artimate_ema artimate_fuzz_core)

# Seed corpora, written by Artimate's own writers at test time (not third-party data).
add_executable(make_fuzz_seeds make_seeds.cpp)
target_link_libraries(make_fuzz_seeds PRIVATE artimate::ema)
artimate_warnings(make_fuzz_seeds)

set(_corpus "${CMAKE_CURRENT_BINARY_DIR}/corpus")
set(_work "${CMAKE_CURRENT_BINARY_DIR}/work")
set(_artifacts "${CMAKE_CURRENT_BINARY_DIR}/artifacts")
add_test(NAME fuzz_seeds COMMAND make_fuzz_seeds "${_corpus}")
set_tests_properties(fuzz_seeds PROPERTIES LABELS fuzz FIXTURES_SETUP fuzz_corpus)

add_custom_target(artimate_fuzzers)
add_dependencies(artimate_fuzzers make_fuzz_seeds)

# One fuzzer per reader; NAME is the corpus folder and the dictionary fuzz/dict/NAME.dict.
foreach(name ag500 ag501 est ndi table detect lab textgrid)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE artimate_fuzz_ema)
  target_compile_options(fuzz_${name} PRIVATE ${_fuzz_compile})
  target_link_options(fuzz_${name} PRIVATE ${_fuzz_link})
  artimate_warnings(fuzz_${name})
  add_dependencies(artimate_fuzzers fuzz_${name})

  set(_dict_args)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/dict/${name}.dict")
    set(_dict_args "-dict=${CMAKE_CURRENT_SOURCE_DIR}/dict/${name}.dict")
  endif()
  # New inputs go to work/NAME (first folder); seeds stay read-only in corpus/NAME. Crashes
  # are kept as artifacts/NAME-crash-<sha1> for CI to upload.
  add_test(NAME fuzz_${name}
    COMMAND ${CMAKE_COMMAND}
      -DFUZZER=$<TARGET_FILE:fuzz_${name}>
      -DWORK=${_work}/${name}
      -DSEEDS=${_corpus}/${name}
      -DARTIFACTS=${_artifacts}/${name}-
      -DSECONDS=${ARTIMATE_FUZZ_TIME}
      "-DEXTRA=${_dict_args}"
      -P "${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake")
  math(EXPR _timeout "${ARTIMATE_FUZZ_TIME} + 120")
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz FIXTURES_REQUIRED fuzz_corpus
    TIMEOUT ${_timeout})
endforeach()

# The glTF reader (rig/gltf_read.cpp): that one source is compiled instrumented into the
# fuzzer, which takes the rest of the rig library uninstrumented (its gltf_read.o is then
# not pulled from the archive). Seed: a small model written by rig::gltf_binary().
add_executable(make_gltf_seed make_gltf_seed.cpp)
target_link_libraries(make_gltf_seed PRIVATE artimate::rig)
artimate_warnings(make_gltf_seed)
add_test(NAME fuzz_gltf_seed COMMAND make_gltf_seed "${_corpus}")
set_tests_properties(fuzz_gltf_seed PROPERTIES LABELS fuzz FIXTURES_SETUP fuzz_gltf_corpus)
add_executable(fuzz_gltf_read gltf_read_fuzz.cpp ${PROJECT_SOURCE_DIR}/rig/gltf_read.cpp)
target_link_libraries(fuzz_gltf_read PRIVATE artimate::rig nlohmann_json::nlohmann_json)
target_compile_options(fuzz_gltf_read PRIVATE ${_fuzz_compile})
target_link_options(fuzz_gltf_read PRIVATE ${_fuzz_link})
artimate_warnings(fuzz_gltf_read)
add_dependencies(artimate_fuzzers fuzz_gltf_read make_gltf_seed)
add_test(NAME fuzz_gltf_read
  COMMAND ${CMAKE_COMMAND}
    -DFUZZER=$<TARGET_FILE:fuzz_gltf_read>
    -DWORK=${_work}/gltf_read
    -DSEEDS=${_corpus}/gltf_read
    -DARTIFACTS=${_artifacts}/gltf_read-
    -DSECONDS=${ARTIMATE_FUZZ_TIME}
    -P "${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake")
math(EXPR _timeout "${ARTIMATE_FUZZ_TIME} + 120")
set_tests_properties(fuzz_gltf_read PROPERTIES LABELS fuzz FIXTURES_REQUIRED fuzz_gltf_corpus
  TIMEOUT ${_timeout})

# Landmark-pair CSV (mesh/landmarks.cpp only: it needs core and Eigen, not VTK or CGAL).
add_library(artimate_fuzz_landmarks STATIC "${PROJECT_SOURCE_DIR}/mesh/landmarks.cpp")
target_include_directories(artimate_fuzz_landmarks PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(artimate_fuzz_landmarks PRIVATE ${_fuzz_compile})
target_link_libraries(artimate_fuzz_landmarks PUBLIC artimate_fuzz_core)
add_executable(fuzz_landmarks fuzz_landmarks.cpp)
target_link_libraries(fuzz_landmarks PRIVATE artimate_fuzz_landmarks)
target_compile_options(fuzz_landmarks PRIVATE ${_fuzz_compile})
target_link_options(fuzz_landmarks PRIVATE ${_fuzz_link})
artimate_warnings(fuzz_landmarks)
add_dependencies(artimate_fuzzers fuzz_landmarks)
file(MAKE_DIRECTORY "${_corpus}/landmarks")
file(WRITE "${_corpus}/landmarks/seed.csv"
  "# seed\nname,source_x,source_y,source_z,target_x,target_y,target_z,weight\n"
  "a,0,0,0,1,2,3,1\nb,10,0,0,1,12,3,1\nc,0,20,0,-19,2,3,0.5\n")
add_test(NAME fuzz_landmarks
  COMMAND ${CMAKE_COMMAND}
    -DFUZZER=$<TARGET_FILE:fuzz_landmarks>
    -DWORK=${_work}/landmarks
    -DSEEDS=${_corpus}/landmarks
    -DARTIFACTS=${_artifacts}/landmarks-
    -DSECONDS=${ARTIMATE_FUZZ_TIME}
    -P "${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake")
set_tests_properties(fuzz_landmarks PROPERTIES LABELS fuzz TIMEOUT ${_timeout})

# ---- the other readers of user files (issue 17) ---------------------------------------------
# Each is its own target, run ARTIMATE_FUZZ_READER_TIME seconds in CI. The reader's sources
# are compiled instrumented into a static library that comes before the regular (uninstru-
# mented) library on the link line, as for fuzz_gltf_read. Seeds: written by
# make_reader_seeds (Artimate's writers, headers built in code, the repository's own files)
# and the shared data folders, read in place (never copied).
set(ARTIMATE_FUZZ_READER_TIME 12 CACHE STRING
    "Seconds each fuzz_* CTest of the issue-17 readers (meshes, volume headers, .dot, CSVs, TOML, manifest) runs")
find_package(MPI COMPONENTS C)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonExecutionModel IOXML IOLegacy)
find_package(ZLIB REQUIRED)
if(NOT TARGET PkgConfig::CGRAPH)
  pkg_check_modules(CGRAPH REQUIRED IMPORTED_TARGET libcgraph)
endif()

# artimate_fuzz_sources(NAME SOURCES... DEPS ...): an instrumented static library.
function(artimate_fuzz_sources name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  set(abs)
  foreach(s IN LISTS ARG_SOURCES)
    list(APPEND abs "${PROJECT_SOURCE_DIR}/${s}")
  endforeach()
  add_library(${name} STATIC ${abs})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_features(${name} PUBLIC cxx_std_17)
  target_compile_options(${name} PRIVATE ${_fuzz_compile})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
endfunction()

artimate_fuzz_sources(artimate_fuzz_mesh_io
  SOURCES mesh/io.cpp mesh/io_obj.cpp mesh/io_off.cpp mesh/io_ply.cpp mesh/io_stl.cpp
          mesh/io_vtk.cpp mesh/io_vtk_legacy.cpp
  DEPS artimate_fuzz_core artimate::mesh VTK::CommonCore VTK::CommonDataModel
       VTK::CommonExecutionModel VTK::IOXML VTK::IOLegacy)
artimate_fuzz_sources(artimate_fuzz_volume_header
  SOURCES mesh/volume_header.cpp DEPS artimate_fuzz_core ZLIB::ZLIB)
artimate_fuzz_sources(artimate_fuzz_rig_text
  SOURCES rig/armature.cpp rig/seeds.cpp DEPS artimate_fuzz_core PkgConfig::CGRAPH)
artimate_fuzz_sources(artimate_fuzz_pipeline_text
  SOURCES pipeline/config.cpp pipeline/manifest.cpp
  DEPS artimate_fuzz_ema PkgConfig::TOMLPLUSPLUS nlohmann_json::nlohmann_json)

add_executable(make_reader_seeds make_reader_seeds.cpp)
target_link_libraries(make_reader_seeds PRIVATE artimate::mesh)
artimate_warnings(make_reader_seeds)
add_dependencies(artimate_fuzzers make_reader_seeds)
add_test(NAME fuzz_reader_seeds
  COMMAND make_reader_seeds "${_corpus}" "${PROJECT_SOURCE_DIR}" "${ARTIMATE_SHARED_DATA}")
set_tests_properties(fuzz_reader_seeds PROPERTIES LABELS fuzz FIXTURES_SETUP fuzz_reader_corpus)

# artimate_reader_fuzzer(NAME SOURCE LIB [DEFINE d] [SEEDS dir...])
function(artimate_reader_fuzzer name source lib)
  cmake_parse_arguments(ARG "" "DEFINE" "SEEDS" ${ARGN})
  add_executable(fuzz_${name} ${source})
  target_link_libraries(fuzz_${name} PRIVATE ${lib})
  target_compile_options(fuzz_${name} PRIVATE ${_fuzz_compile})
  target_link_options(fuzz_${name} PRIVATE ${_fuzz_link})
  if(ARG_DEFINE)
    target_compile_definitions(fuzz_${name} PRIVATE ${ARG_DEFINE})
  endif()
  artimate_warnings(fuzz_${name})
  add_dependencies(artimate_fuzzers fuzz_${name})
  set(seeds "${_corpus}/${name}")
  foreach(d IN LISTS ARG_SEEDS)
    string(APPEND seeds "|${d}")
  endforeach()
  set(_dict_args)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/dict/${name}.dict")
    set(_dict_args "-dict=${CMAKE_CURRENT_SOURCE_DIR}/dict/${name}.dict")
  endif()
  add_test(NAME fuzz_${name}
    COMMAND ${CMAKE_COMMAND}
      -DFUZZER=$<TARGET_FILE:fuzz_${name}>
      -DWORK=${_work}/${name}
      "-DSEEDS=${seeds}"
      -DARTIFACTS=${_artifacts}/${name}-
      -DSECONDS=${ARTIMATE_FUZZ_READER_TIME}
      "-DEXTRA=${_dict_args}"
      -P "${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake")
  math(EXPR timeout "${ARTIMATE_FUZZ_READER_TIME} + 120")
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz FIXTURES_REQUIRED fuzz_reader_corpus
    TIMEOUT ${timeout})
endfunction()

set(_shared "${ARTIMATE_SHARED_DATA}")
foreach(f obj off ply stl vtk vtp)
  set(_extra_seeds)
  if(f STREQUAL "obj")
    set(_extra_seeds SEEDS "${_shared}/models/artisynth")
  endif()
  artimate_reader_fuzzer(mesh_${f} fuzz_mesh.cpp artimate_fuzz_mesh_io
    DEFINE ARTIMATE_FUZZ_MESH_FORMAT=${f} ${_extra_seeds})
endforeach()
artimate_reader_fuzzer(nifti fuzz_volume_header.cpp artimate_fuzz_volume_header
  DEFINE ARTIMATE_FUZZ_VOLUME_FORMAT=nifti)
artimate_reader_fuzzer(metaimage fuzz_volume_header.cpp artimate_fuzz_volume_header
  DEFINE ARTIMATE_FUZZ_VOLUME_FORMAT=metaimage SEEDS "${_shared}/mri/vtk-headmr")
artimate_reader_fuzzer(nrrd fuzz_volume_header.cpp artimate_fuzz_volume_header
  DEFINE ARTIMATE_FUZZ_VOLUME_FORMAT=nrrd)
artimate_reader_fuzzer(armature fuzz_armature.cpp artimate_fuzz_rig_text)
artimate_reader_fuzzer(seeds_csv fuzz_seeds_csv.cpp artimate_fuzz_rig_text)
artimate_reader_fuzzer(sensor_map fuzz_sensor_map.cpp artimate_fuzz_ema SEEDS "${_shared}/ema/rticulate")
artimate_reader_fuzzer(config fuzz_config.cpp artimate_fuzz_pipeline_text)
artimate_reader_fuzzer(manifest fuzz_manifest.cpp artimate_fuzz_pipeline_text)
# config.cpp (to_toml) names the skinning method with rig::to_string: the uninstrumented rig.
target_link_libraries(fuzz_config PRIVATE artimate::rig)
target_link_libraries(fuzz_manifest PRIVATE artimate::rig)
# VTK 9.1's XML reader allocates the block table of a zlib-compressed array from the count in
# the data's compression header (vtkXMLDataParser::ReadCompressionHeader), 3.6 GB for a
# damaged one: found by fuzz_mesh_vtp within seconds and not fixed yet (docs/reliability.md),
# so the target is built but left out of CI until read_vtp checks those headers itself.
set_tests_properties(fuzz_mesh_vtp PROPERTIES DISABLED TRUE)
