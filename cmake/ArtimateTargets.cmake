# artimate_add_library(NAME SOURCES ... [DEPS ...]) adds artimate_NAME and the
# artimate::NAME alias, with the repository root as include directory. Installed: the
# library (export set ArtimateTargets) and the folder's public headers under
# include/artimate/<folder>/, so that `#include "mesh/surface_mesh.h"` reads the same in the
# source tree and against an install (headers named *_detail.h stay private).
function(artimate_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra)
    if(ARTIMATE_WARNINGS_AS_ERRORS)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
endfunction()

function(artimate_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(artimate_${name} ${ARG_SOURCES})
  add_library(artimate::${name} ALIAS artimate_${name})
  set_target_properties(artimate_${name} PROPERTIES EXPORT_NAME ${name}
                        POSITION_INDEPENDENT_CODE ON)
  target_include_directories(artimate_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/artimate>)
  target_compile_features(artimate_${name} PUBLIC cxx_std_17)
  target_link_libraries(artimate_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  artimate_warnings(artimate_${name})
  install(TARGETS artimate_${name} EXPORT ArtimateTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  file(RELATIVE_PATH folder "${PROJECT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}")
  install(DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/"
          DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/artimate/${folder}"
          FILES_MATCHING PATTERN "*.h" PATTERN "*_detail.h" EXCLUDE)
endfunction()
