cmake_minimum_required(VERSION 3.25)
# C is enabled because Debian 12's VTK config needs find_package(MPI COMPONENTS C).
project(Artimate VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Articulatory animation from EMA recordings")

option(ARTIMATE_BUILD_TESTS "Build the GoogleTest suite and CLI tests" ON)
option(ARTIMATE_BUILD_BENCH "Build the Google Benchmark targets" ON)
option(ARTIMATE_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(ARTIMATE_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(ARTIMATE_BUILD_PYTHON "Build the Python module (skipped when pybind11 is missing)" ON)
set(ARTIMATE_SHARED_DATA "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder of third-party test data (../shared/data); tests skip where it is absent")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(ArtimateTargets)
include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(TOMLPLUSPLUS REQUIRED IMPORTED_TARGET tomlplusplus)

add_subdirectory(core)
add_subdirectory(ema)
add_subdirectory(mesh)
add_subdirectory(synth)
add_subdirectory(data)
add_subdirectory(rig)
add_subdirectory(ik)
add_subdirectory(physics)
add_subdirectory(compare)
add_subdirectory(viz)
add_subdirectory(pipeline)
add_subdirectory(web)
add_subdirectory(apps)

if(ARTIMATE_BUILD_TESTS OR ARTIMATE_BUILD_FUZZ)
  enable_testing()
endif()
if(ARTIMATE_BUILD_TESTS)
  add_subdirectory(tests)
  add_subdirectory(workflow)
endif()
if(ARTIMATE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(ARTIMATE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(ARTIMATE_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

install(EXPORT ArtimateTargets NAMESPACE artimate:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Artimate)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/ArtimateConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/ArtimateConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Artimate)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/ArtimateConfigVersion.cmake"
  COMPATIBILITY SameMajorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/ArtimateConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/ArtimateConfigVersion.cmake"
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Artimate)
