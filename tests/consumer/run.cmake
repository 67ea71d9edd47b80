# CTest driver of `consumer_install`: installs the build into a fresh prefix, configures and
# builds tests/consumer against it with find_package(Artimate), and runs the consumer on an
# EMA file. Variables: BUILD_DIR (the Artimate build), SOURCE_DIR (tests/consumer), WORK
# (scratch folder, emptied first), EMA (an EMA file), GENERATOR, CXX, C, BUILD_TYPE,
# LAUNCHER (ccache or empty).
foreach(var BUILD_DIR SOURCE_DIR WORK EMA GENERATOR CXX C BUILD_TYPE)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "consumer test: ${var} is not set")
  endif()
endforeach()

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer test: ${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${WORK}")
set(prefix "${WORK}/prefix")
string(TIMESTAMP t0 "%s")
run("install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")

# The install is self-contained: the headers are there, and no exported path points back
# into the source tree.
foreach(header core/error.h mesh/surface_mesh.h mesh/decimate.h ema/recording.h pipeline/compile.h)
  if(NOT EXISTS "${prefix}/include/artimate/${header}")
    message(FATAL_ERROR "consumer test: ${header} is not installed under ${prefix}/include/artimate")
  endif()
endforeach()
file(GLOB_RECURSE exported "${prefix}/lib*/cmake/Artimate/*.cmake")
foreach(f IN LISTS exported)
  file(READ "${f}" text)
  get_filename_component(src_root "${SOURCE_DIR}/../.." ABSOLUTE)
  string(FIND "${text}" "${src_root}/" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "consumer test: ${f} refers to the source tree ${src_root}")
  endif()
endforeach()

set(launcher)
if(LAUNCHER)
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER} -DCMAKE_C_COMPILER_LAUNCHER=${LAUNCHER})
endif()
run("configure" ${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${WORK}/build" -G "${GENERATOR}"
    -DCMAKE_BUILD_TYPE=${BUILD_TYPE} -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_C_COMPILER=${C}
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_PACKAGE_PREFER_CONFIG=ON ${launcher})
# It found the installed package, not a build tree.
file(STRINGS "${WORK}/build/CMakeCache.txt" dir_line REGEX "^Artimate_DIR:")
string(FIND "${dir_line}" "${prefix}/" at)
if(at EQUAL -1)
  message(FATAL_ERROR "consumer test: Artimate was not found in the install prefix (${dir_line})")
endif()
run("build" ${CMAKE_COMMAND} --build "${WORK}/build")

run("run" "${WORK}/build/artimate_consumer" "${EMA}" "${WORK}/out")
message(STATUS "${run_output}")
if(NOT run_output MATCHES "channels, [0-9]+ frames at")
  message(FATAL_ERROR "consumer test: the consumer did not report the EMA file:\n${run_output}")
endif()
foreach(file manifest.json model.glb model.dae validation/report.json)
  if(NOT EXISTS "${WORK}/out/default/${file}")
    message(FATAL_ERROR "consumer test: the bundle lacks ${file}")
  endif()
endforeach()
string(TIMESTAMP t1 "%s")
math(EXPR seconds "${t1} - ${t0}")
message(STATUS "consumer test: install, configure, build and run in ${seconds} s")
