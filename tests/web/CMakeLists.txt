# `artimate web` (CTest names web_*, label web) and the Blender add-on (blender_addon_*,
# labels blender;web). They use the bundle that tests/export compiles from the embedded
# default (fixture export_compiled: tests/export/compile/default).
#   - web_cli: bad input (no model.glb, segmentation past the audio's end: an error and no
#     site), a bundle without audio (a site whose page says so), usage errors, --serve;
#   - web_site_default: the default's site; web_browser_default: it in headless Chromium
#     (tests/web/viewer_test.js, puppeteer-core from web/node_modules), screenshots in
#     tests/web/screenshots/ of the build folder;
#   - blender_addon_default: blender -b imports the bundle with blender/artimate_bundle and
#     checks markers, frame range and the posed tongue at a frame.
if(NOT TARGET artimate)
  return()
endif()
set(_bundle "${CMAKE_BINARY_DIR}/tests/export/compile/default")
set(_work "${CMAKE_CURRENT_BINARY_DIR}")
find_program(ARTIMATE_CHROMIUM NAMES chromium chromium-browser)
find_program(ARTIMATE_NODE node)
find_program(ARTIMATE_BLENDER blender)

add_test(NAME web_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/web_cli_test.sh $<TARGET_FILE:artimate> ${_bundle}
          ${_work}/cli ${PROJECT_SOURCE_DIR}/tests/cli/lib.sh)
set_tests_properties(web_cli PROPERTIES LABELS "web;cli" TIMEOUT 300
                     FIXTURES_REQUIRED export_compiled FIXTURES_SETUP web_no_audio)

add_test(NAME web_site_default
  COMMAND artimate --quiet web ${_bundle} -o ${_work}/site --force)
set_tests_properties(web_site_default PROPERTIES LABELS web TIMEOUT 300
                     FIXTURES_REQUIRED export_compiled FIXTURES_SETUP web_site)

add_test(NAME web_browser_default
  COMMAND ${ARTIMATE_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.js
          --site ${_work}/site --site-no-audio ${_work}/cli/site-no-audio
          --lab ${_bundle}/segmentation.lab --chromium ${ARTIMATE_CHROMIUM}
          --web-dir ${PROJECT_SOURCE_DIR}/web --screenshots ${_work}/screenshots
          --render-png ${_work}/render/frame_000060_sagittal.png --render-frame 60)
set_tests_properties(web_browser_default PROPERTIES LABELS "web;browser" TIMEOUT 240
                     FIXTURES_REQUIRED "web_site;web_no_audio")
if(NOT ARTIMATE_CHROMIUM OR NOT ARTIMATE_NODE OR
   NOT EXISTS "${PROJECT_SOURCE_DIR}/web/node_modules/puppeteer-core/package.json")
  set_tests_properties(web_browser_default PROPERTIES DISABLED TRUE)
  message(STATUS "web_browser_default disabled: needs chromium, node and web/node_modules (npm ci in web/)")
endif()

add_test(NAME blender_addon_default
  COMMAND ${CMAKE_COMMAND} -DBLENDER=${ARTIMATE_BLENDER}
          -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/blender_addon_test.py
          -DADDON=${PROJECT_SOURCE_DIR}/blender/artimate_bundle.py
          -DCOMPARE=$<TARGET_FILE:export_write_sample> -DBUNDLE=${_bundle} -DSITE=${_work}/site
          -DWORK=${_work}/blender -P ${CMAKE_CURRENT_SOURCE_DIR}/blender_addon.cmake)
set_tests_properties(blender_addon_default PROPERTIES LABELS "web;blender" TIMEOUT 300
                     FIXTURES_REQUIRED "export_compiled;web_site")
if(NOT ARTIMATE_BLENDER)
  set_tests_properties(blender_addon_default PROPERTIES DISABLED TRUE)
endif()

# The IoU reference: `artimate render` of the tongue alone at frame 60, sagittal view.
find_program(ARTIMATE_XVFB_RUN xvfb-run)
add_test(NAME web_render_reference
  COMMAND ${ARTIMATE_XVFB_RUN} -a $<TARGET_FILE:artimate> --quiet render ${_bundle} --frames 60
          --view sagittal --hide mandible,lower_teeth,maxilla,upper_teeth --size 800x600
          --no-scalar-bar --no-csv -o ${_work}/render --force)
set_tests_properties(web_render_reference PROPERTIES LABELS web TIMEOUT 120 RESOURCE_LOCK xvfb
                     FIXTURES_REQUIRED export_compiled FIXTURES_SETUP web_render)
set_tests_properties(web_browser_default PROPERTIES FIXTURES_REQUIRED "web_site;web_no_audio;web_render")
