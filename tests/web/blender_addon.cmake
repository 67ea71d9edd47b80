# cmake -DBLENDER=blender -DSCRIPT=blender_addon_test.py -DADDON=artimate_bundle.py
#       -DCOMPARE=export_write_sample -DBUNDLE=dir -DSITE=site -DWORK=dir -P blender_addon.cmake
# The add-on test: expectations from model.glb (export_write_sample expect-file), Blender
# imports the bundle through the add-on and poses it, then the posed meshes are compared with
# model.glb's own skinning (compare-file, 0.01 mm).
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (exit ${rc}):\n${out}\n${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/user-scripts)
set(ENV{BLENDER_USER_SCRIPTS} ${WORK}/user-scripts)
run("expect-file" ${COMPARE} expect-file ${BUNDLE}/model.glb ${WORK}/expect.json)
run("Blender import through the add-on"
    ${BLENDER} -b --factory-startup --python-exit-code 1 --python ${SCRIPT}
    -- ${BUNDLE} --addon ${ADDON} --site-data ${SITE}/data.js --expect ${WORK}/expect.json
    --out ${WORK}/posed.json)
string(REGEX MATCHALL "blender_addon_test: [^\n]*" lines "${out}")
foreach(l IN LISTS lines)
  message(STATUS "${l}")
endforeach()
run("comparison with model.glb's own skinning" ${COMPARE} compare-file ${BUNDLE}/model.glb ${WORK}/posed.json)
message(STATUS "${out}")
