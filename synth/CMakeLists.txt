# espeak-ng: pkg-config where its .pc file is installed, else the plain library and header.
pkg_check_modules(ESPEAK_NG QUIET IMPORTED_TARGET espeak-ng)
if(ESPEAK_NG_FOUND)
  set(ARTIMATE_ESPEAK_NG PkgConfig::ESPEAK_NG)
else()
  find_path(ESPEAK_NG_INCLUDE_DIR espeak-ng/speak_lib.h REQUIRED)
  find_library(ESPEAK_NG_LIBRARY espeak-ng REQUIRED)
  add_library(artimate_espeak_ng UNKNOWN IMPORTED)
  set_target_properties(artimate_espeak_ng PROPERTIES
    IMPORTED_LOCATION "${ESPEAK_NG_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${ESPEAK_NG_INCLUDE_DIR}")
  set(ARTIMATE_ESPEAK_NG artimate_espeak_ng)
endif()

artimate_add_library(synth
  SOURCES
    espeak.cpp
    simulate.cpp
    audio.cpp
  DEPS artimate::ema
  PRIVATE_DEPS ${ARTIMATE_ESPEAK_NG} PkgConfig::SNDFILE)
