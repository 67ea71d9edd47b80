# The Python module `artimate` (pybind11 over the C++ library). Skipped with one message when
# pybind11 or NumPy is missing; everything else builds.
#
# Build tree: ${CMAKE_BINARY_DIR}/python/artimate/ holds the package (the extension
# _artimate, __init__.py, the .pyi stub), so `PYTHONPATH=<build>/python python3 -c "import
# artimate"` works. `cmake --install` copies the package into the interpreter's site folder
# (Python3_SITEARCH below the install prefix, or ARTIMATE_PYTHON_INSTALL_DIR).

# Debian's interpreter is the one its python3-numpy and pybind11-dev packages belong to; a
# pyenv or conda interpreter earlier on PATH usually lacks NumPy. Pass -DPython3_EXECUTABLE to
# build for another interpreter.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the artimate module")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
if(NOT Python3_FOUND OR NOT Python3_NumPy_FOUND)
  message(STATUS "Python module skipped: no Python 3 interpreter with development headers and NumPy (python3-dev, python3-numpy)")
  return()
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "Python module skipped: pybind11 not found (Debian: pybind11-dev)")
  return()
endif()

set(ARTIMATE_PYTHON_PACKAGE_DIR "${CMAKE_BINARY_DIR}/python/artimate")
pybind11_add_module(artimate_python MODULE
  src/module.cpp
  src/errors.cpp
  src/ema.cpp
  src/mesh.cpp
  src/bundle.cpp)
set_target_properties(artimate_python PROPERTIES
  OUTPUT_NAME _artimate
  LIBRARY_OUTPUT_DIRECTORY "${ARTIMATE_PYTHON_PACKAGE_DIR}")
target_include_directories(artimate_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(artimate_python PRIVATE
  artimate::ema artimate::mesh artimate::pipeline artimate::compare
  nlohmann_json::nlohmann_json PkgConfig::TOMLPLUSPLUS)
target_compile_definitions(artimate_python PRIVATE ARTIMATE_VERSION="${PROJECT_VERSION}")
artimate_warnings(artimate_python)

# The pure-Python parts of the package, copied beside the extension.
set(ARTIMATE_PYTHON_FILES __init__.py __init__.pyi py.typed)
foreach(f IN LISTS ARTIMATE_PYTHON_FILES)
  configure_file(artimate/${f} "${ARTIMATE_PYTHON_PACKAGE_DIR}/${f}" COPYONLY)
endforeach()

if(NOT ARTIMATE_PYTHON_INSTALL_DIR)
  # The interpreter's site folder relative to its prefix (Debian: lib/python3.11/dist-packages
  # below /usr/local), so that the install prefix moves it.
  execute_process(
    COMMAND "${Python3_EXECUTABLE}" -c
      "import os, sysconfig; p = sysconfig.get_paths(); print(os.path.relpath(p['platlib'], p['data']))"
    OUTPUT_VARIABLE _artimate_site OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(ARTIMATE_PYTHON_INSTALL_DIR "${_artimate_site}" CACHE STRING
      "Where `cmake --install` puts the artimate package, relative to the install prefix")
endif()
install(TARGETS artimate_python LIBRARY DESTINATION "${ARTIMATE_PYTHON_INSTALL_DIR}/artimate")
foreach(f IN LISTS ARTIMATE_PYTHON_FILES)
  install(FILES artimate/${f} DESTINATION "${ARTIMATE_PYTHON_INSTALL_DIR}/artimate")
endforeach()

if(ARTIMATE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
