# The browser viewer (web/): the page's sources (src/) are bundled with three.js by esbuild
# (pinned in package.json / package-lock.json; `npm ci` here, which scripts/setup.sh runs) into
# one classic script, viewer.js, and embedded with index.html into the library, so that
# `artimate web` needs nothing beside the binary and the site nothing from the network.
set(ARTIMATE_ESBUILD "${CMAKE_CURRENT_SOURCE_DIR}/node_modules/.bin/esbuild" CACHE FILEPATH
    "esbuild from web/node_modules (run `npm ci` in web/; scripts/setup.sh does)")
if(NOT EXISTS "${ARTIMATE_ESBUILD}")
  message(FATAL_ERROR "web/: ${ARTIMATE_ESBUILD} is missing: run `npm ci` in "
          "${CMAKE_CURRENT_SOURCE_DIR} (scripts/setup.sh does it)")
endif()

set(_viewer_sources
  src/viewer.js src/clock.js src/colour.js src/midsagittal.js src/timeline.js src/views.js)
set(_viewer_js "${CMAKE_CURRENT_BINARY_DIR}/viewer.js")
add_custom_command(OUTPUT ${_viewer_js}
  COMMAND ${ARTIMATE_ESBUILD} ${CMAKE_CURRENT_SOURCE_DIR}/src/viewer.js --bundle --format=iife
          --minify --legal-comments=eof --target=es2020 --log-level=warning --outfile=${_viewer_js}
  DEPENDS ${_viewer_sources} package-lock.json
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "Bundling the web viewer (three.js + web/src) with esbuild"
  VERBATIM)

set(_assets_cpp "${CMAKE_CURRENT_BINARY_DIR}/generated/web_assets.cpp")
add_custom_command(OUTPUT ${_assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${_assets_cpp}
          "-DFILES=index.html=${CMAKE_CURRENT_SOURCE_DIR}/src/index.html|viewer.js=${_viewer_js}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${_viewer_js} src/index.html embed.cmake
  COMMENT "Embedding the web viewer's files"
  VERBATIM)

artimate_add_library(web
  SOURCES site.cpp serve.cpp ${_assets_cpp}
  DEPS artimate::core artimate::pipeline
  PRIVATE_DEPS nlohmann_json::nlohmann_json artimate::synth artimate::compare artimate::rig)
