# Checks of the COLLADA and glTF writers by other programs (CTest names export_*):
#   - xmllint against the COLLADA 1.4.1 schema (Debian opencollada-tools ships it; offline
#     through xml-catalog.xml), and OpenCOLLADA's DAEValidator (links, unique ids and sids);
#   - assimp (`assimp info`, `assimp export`) reads the .dae and the .glb;
#   - the Khronos glTF validator (node, tools/node_modules/gltf-validator): 0 errors, 0 warnings;
#   - Blender 3.4 imports the .dae and the .glb and poses them like Artimate's skinning
#     (label `blender`, slow).
# They run on the samples of sample_models.h, written by export_write_sample at test time.
# A test whose program is missing is disabled (ctest lists it as "Not Run (Disabled)").

add_executable(export_write_sample write_sample.cpp)
target_link_libraries(export_write_sample PRIVATE artimate::rig artimate::model
                      nlohmann_json::nlohmann_json)
target_include_directories(export_write_sample PRIVATE ${PROJECT_SOURCE_DIR}/tests)
artimate_warnings(export_write_sample)

set(_samples "${CMAKE_CURRENT_BINARY_DIR}/samples")
set(_checks "${CMAKE_CURRENT_SOURCE_DIR}")
find_program(ARTIMATE_XMLLINT xmllint)
find_program(ARTIMATE_ASSIMP assimp)
find_program(ARTIMATE_NODE node)
find_program(ARTIMATE_BLENDER blender)
set(ARTIMATE_COLLADA_XSD "/usr/lib/opencollada/collada_schema_1_4_1.xsd" CACHE FILEPATH
    "COLLADA 1.4.1 schema (Debian package opencollada-tools)")
find_program(ARTIMATE_DAE_VALIDATOR DAEValidator PATHS /usr/lib/opencollada NO_DEFAULT_PATH)
set(ARTIMATE_GLTF_VALIDATOR "${PROJECT_SOURCE_DIR}/tools/node_modules/gltf-validator" CACHE PATH
    "npm package gltf-validator (scripts/setup.sh installs it from tools/package.json)")

add_test(NAME export_write_samples COMMAND export_write_sample write ${_samples})
set_tests_properties(export_write_samples PROPERTIES LABELS export TIMEOUT 300
                     FIXTURES_SETUP export_samples)

# export_check(NAME COMMAND ... [REQUIRES file-or-program ...] [LABELS ...] [TIMEOUT s])
function(export_check name)
  cmake_parse_arguments(T "" "TIMEOUT" "COMMAND;REQUIRES;LABELS" ${ARGN})
  add_test(NAME export_${name} COMMAND ${T_COMMAND})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  set_tests_properties(export_${name} PROPERTIES LABELS "export;${T_LABELS}" TIMEOUT ${T_TIMEOUT}
                       FIXTURES_REQUIRED export_samples)
  foreach(r IN LISTS T_REQUIRES)
    if(NOT r OR NOT EXISTS "${r}")
      set_tests_properties(export_${name} PROPERTIES DISABLED TRUE)
    endif()
  endforeach()
endfunction()

# *_vc: the same models with the tongue's volume correction as a glTF morph target (a
# `weights` channel); COLLADA is written uncorrected.
foreach(sample tube default tube_vc default_vc)
  # The schema imports the W3C's xml.xsd by URL: a catalog resolves it locally (no network).
  export_check(collada_xsd_${sample}
    COMMAND ${CMAKE_COMMAND} -E env XML_CATALOG_FILES=${_checks}/xml-catalog.xml
            ${ARTIMATE_XMLLINT} --nonet --noout --schema ${ARTIMATE_COLLADA_XSD}
            ${_samples}/${sample}.dae
    REQUIRES "${ARTIMATE_XMLLINT}" "${ARTIMATE_COLLADA_XSD}")
  # OpenCOLLADA's coherency checks: every URI resolves, ids unique, sids unique per scope.
  export_check(collada_coherency_${sample}
    COMMAND ${ARTIMATE_DAE_VALIDATOR} ${_samples}/${sample}.dae --check-links --check-unique-ids
            --check-unique-sids
    REQUIRES "${ARTIMATE_DAE_VALIDATOR}")
  foreach(format dae glb)
    export_check(assimp_${format}_${sample}
      COMMAND ${CMAKE_COMMAND} -DASSIMP=${ARTIMATE_ASSIMP} -DFILE=${_samples}/${sample}.${format}
              -DEXPECT=${_samples}/${sample}.expect.json -DWORK=${_samples}/assimp-${sample}-${format}
              -P ${_checks}/assimp_check.cmake
      REQUIRES "${ARTIMATE_ASSIMP}")
  endforeach()
  export_check(gltf_validator_${sample}
    COMMAND ${ARTIMATE_NODE} ${_checks}/validate_gltf.js ${_samples}/${sample}.glb --no-warnings
            --validator ${ARTIMATE_GLTF_VALIDATOR}
    REQUIRES "${ARTIMATE_NODE}" "${ARTIMATE_GLTF_VALIDATOR}/package.json")
endforeach()

# Blender round trips: import, pose every frame, compare with rig::skin_vertices (0.01 mm);
# default_vc.glb against the corrected vertices skin(rest + α·D).
foreach(format dae glb dae_vc glb_vc)
  if(format MATCHES "_vc$")
    string(REPLACE "_vc" "" format "${format}")
    set(_sample default_vc)
  else()
    set(_sample default)
  endif()
  export_check(blender_${format}_${_sample}
    COMMAND ${CMAKE_COMMAND} -DBLENDER=${ARTIMATE_BLENDER} -DSCRIPT=${_checks}/blender_roundtrip.py
            -DCOMPARE=$<TARGET_FILE:export_write_sample> -DSAMPLE=${_sample} -DFORMAT=${format}
            -DDIR=${_samples} -P ${_checks}/blender_roundtrip.cmake
    REQUIRES "${ARTIMATE_BLENDER}" LABELS blender TIMEOUT 300)
endforeach()

# The same checks (except Blender's, which needs the model to skin) on what `artimate compile`
# writes for the embedded default: out/default/model.dae and model.glb.
if(TARGET artimate)
  set(_bundle "${CMAKE_CURRENT_BINARY_DIR}/compile/default")
  add_test(NAME export_compile_default
           COMMAND artimate --quiet compile --out ${CMAKE_CURRENT_BINARY_DIR}/compile --force)
  set_tests_properties(export_compile_default PROPERTIES LABELS export TIMEOUT 300
                       FIXTURES_SETUP export_compiled)
  add_test(NAME export_compile_collada_xsd
    COMMAND ${CMAKE_COMMAND} -E env XML_CATALOG_FILES=${_checks}/xml-catalog.xml
            ${ARTIMATE_XMLLINT} --nonet --noout --schema ${ARTIMATE_COLLADA_XSD} ${_bundle}/model.dae)
  add_test(NAME export_compile_collada_coherency
    COMMAND ${ARTIMATE_DAE_VALIDATOR} ${_bundle}/model.dae --check-links --check-unique-ids
            --check-unique-sids)
  add_test(NAME export_compile_gltf_validator
    COMMAND ${ARTIMATE_NODE} ${_checks}/validate_gltf.js ${_bundle}/model.glb --no-warnings
            --validator ${ARTIMATE_GLTF_VALIDATOR})
  foreach(format dae glb)
    add_test(NAME export_compile_assimp_${format}
      COMMAND ${CMAKE_COMMAND} -DASSIMP=${ARTIMATE_ASSIMP} -DFILE=${_bundle}/model.${format}
              -DMESHES=5 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/compile/assimp-${format}
              -P ${_checks}/assimp_check.cmake)
  endforeach()
  # Blender poses the compiled files as the formats define (skinning evaluated on the files'
  # own data by export/file_skinning.h): first, middle and last frame.
  foreach(format dae glb)
    add_test(NAME export_compile_blender_${format}
      COMMAND ${CMAKE_COMMAND} -DBLENDER=${ARTIMATE_BLENDER} -DSCRIPT=${_checks}/blender_roundtrip.py
              -DCOMPARE=$<TARGET_FILE:export_write_sample> -DMODEL=${_bundle}/model.${format}
              -P ${_checks}/blender_roundtrip.cmake)
    set_tests_properties(export_compile_blender_${format} PROPERTIES LABELS "export;blender"
                         TIMEOUT 300 FIXTURES_REQUIRED export_compiled)
    if(NOT ARTIMATE_BLENDER)
      set_tests_properties(export_compile_blender_${format} PROPERTIES DISABLED TRUE)
    endif()
  endforeach()
  foreach(t collada_xsd collada_coherency gltf_validator assimp_dae assimp_glb)
    set_tests_properties(export_compile_${t} PROPERTIES LABELS export TIMEOUT 120
                         FIXTURES_REQUIRED export_compiled)
  endforeach()
  foreach(pair "collada_xsd;${ARTIMATE_XMLLINT}" "collada_xsd;${ARTIMATE_COLLADA_XSD}"
          "collada_coherency;${ARTIMATE_DAE_VALIDATOR}" "gltf_validator;${ARTIMATE_NODE}"
          "gltf_validator;${ARTIMATE_GLTF_VALIDATOR}/package.json" "assimp_dae;${ARTIMATE_ASSIMP}"
          "assimp_glb;${ARTIMATE_ASSIMP}")
    list(GET pair 0 t)
    list(GET pair 1 r)
    if(NOT r OR NOT EXISTS "${r}")
      set_tests_properties(export_compile_${t} PROPERTIES DISABLED TRUE)
    endif()
  endforeach()
endif()

# `artimate compile --volume-correction` of the embedded default: model.glb carries the
# correction as a morph target with a weights channel (validator: 0 errors and warnings;
# Blender plays it as the file defines, morph then skin), model.dae stays uncorrected, and
# the manifest and report say so.
if(TARGET artimate)
  set(_vc_bundle "${CMAKE_CURRENT_BINARY_DIR}/compile-vc/default")
  add_test(NAME export_compile_vc_default
           COMMAND artimate --quiet compile --volume-correction
                   --out ${CMAKE_CURRENT_BINARY_DIR}/compile-vc --force)
  set_tests_properties(export_compile_vc_default PROPERTIES LABELS export TIMEOUT 300
                       FIXTURES_SETUP export_compiled_vc)
  add_test(NAME export_compile_vc_bundle
    COMMAND python3 -c "
import json, sys
b = sys.argv[1]
m = json.load(open(b + '/manifest.json'))
r = json.load(open(b + '/validation/report.json'))
assert m['options']['volume_correction'] is True, m['options']
assert m['skinning']['model.dae'] == 'lbs, uncorrected', m['skinning']
assert 'morph target' in m['skinning']['model.glb'], m['skinning']
v = r['volume_correction']
assert v['enabled'] and v['analysis']['frames_not_converged'] == 0, v
assert abs(v['analysis']['ratio_after']['min'] - 1) <= 0.01 and abs(v['analysis']['ratio_after']['max'] - 1) <= 0.01, v
assert v['virtual_vs_targets_rmse_mm']['growth'] <= 0.1, v
g = json.loads(open(b + '/model.glb', 'rb').read()[20:20 + int.from_bytes(open(b + '/model.glb', 'rb').read()[12:16], 'little')])
assert any(c['target']['path'] == 'weights' for c in g['animations'][0]['channels']), 'no weights channel'
print('volume-corrected bundle ok')
" ${_vc_bundle})
  add_test(NAME export_compile_vc_gltf_validator
    COMMAND ${ARTIMATE_NODE} ${_checks}/validate_gltf.js ${_vc_bundle}/model.glb --no-warnings
            --validator ${ARTIMATE_GLTF_VALIDATOR})
  add_test(NAME export_compile_vc_blender_glb
    COMMAND ${CMAKE_COMMAND} -DBLENDER=${ARTIMATE_BLENDER} -DSCRIPT=${_checks}/blender_roundtrip.py
            -DCOMPARE=$<TARGET_FILE:export_write_sample> -DMODEL=${_vc_bundle}/model.glb
            -P ${_checks}/blender_roundtrip.cmake)
  set_tests_properties(export_compile_vc_bundle export_compile_vc_gltf_validator
                       PROPERTIES LABELS export TIMEOUT 120 FIXTURES_REQUIRED export_compiled_vc)
  set_tests_properties(export_compile_vc_blender_glb PROPERTIES LABELS "export;blender"
                       TIMEOUT 300 FIXTURES_REQUIRED export_compiled_vc)
  if(NOT ARTIMATE_BLENDER)
    set_tests_properties(export_compile_vc_blender_glb PROPERTIES DISABLED TRUE)
  endif()
  if(NOT ARTIMATE_NODE OR NOT EXISTS "${ARTIMATE_GLTF_VALIDATOR}/package.json")
    set_tests_properties(export_compile_vc_gltf_validator PROPERTIES DISABLED TRUE)
  endif()
endif()

# The same checks on a compile of the real ArtiSynth head-and-neck model (../shared/data:
# badintongue.obj, badinjaw.obj, lowerteeth.obj, badinmaxilla.obj, upperteeth.obj, metres)
# driven by a real AG500 recording (rticulate 0025.pos) with the coil layout fitted to the
# seeds, DQS analysis and vtk/. The seeds, armature and configuration template are the
# project's own (tests/data/artisynth/); the configuration gets the data paths at configure
# time. Disabled when the shared data is absent.
set(_artisynth_data "${ARTIMATE_SHARED_DATA}/models/artisynth")
set(_artisynth_ema "${ARTIMATE_SHARED_DATA}/ema/rticulate")
if(TARGET artimate)
  set(ARTISYNTH_INPUTS "${PROJECT_SOURCE_DIR}/tests/data/artisynth")
  set(_artisynth_out "${CMAKE_CURRENT_BINARY_DIR}/compile-artisynth")
  set(_artisynth_bundle "${_artisynth_out}/artisynth")
  configure_file(${ARTISYNTH_INPUTS}/artimate.toml.in
                 ${CMAKE_CURRENT_BINARY_DIR}/artisynth/artimate.toml @ONLY)
  set(_have_artisynth TRUE)
  foreach(f ${_artisynth_data}/badintongue.obj ${_artisynth_data}/badinjaw.obj
          ${_artisynth_data}/lowerteeth.obj ${_artisynth_data}/badinmaxilla.obj
          ${_artisynth_data}/upperteeth.obj ${_artisynth_ema}/0025.pos
          ${_artisynth_ema}/ptask_sensors_147_1.csv)
    if(NOT EXISTS "${f}")
      set(_have_artisynth FALSE)
    endif()
  endforeach()
  add_test(NAME export_compile_artisynth
           COMMAND artimate --quiet compile ${CMAKE_CURRENT_BINARY_DIR}/artisynth/artimate.toml
                   --out ${_artisynth_out} --force)
  set_tests_properties(export_compile_artisynth PROPERTIES LABELS export TIMEOUT 300
                       FIXTURES_SETUP export_artisynth)
  # What the bundle must hold: 5 parts, 20 frames, every coil tracked, a fitted layout, the
  # DQS analysis reported, and vtk/ every 5th frame (4 frames × 5 parts + model.pvd).
  add_test(NAME export_compile_artisynth_bundle
    COMMAND python3 -c "
import json, os, sys
b = sys.argv[1]
m = json.load(open(b + '/manifest.json'))
r = json.load(open(b + '/validation/report.json'))
assert m['num_frames'] == 20 and len(m['parts']) == 5, m
assert m['parts'][0] == {'name': 'tongue', 'binding': 'skinned', 'tongue': True, 'vertices': 370, 'faces': 736}, m['parts'][0]
assert m['skinning']['exports'] == 'lbs' and m['skinning']['vtk'] == 'dqs', m['skinning']
assert r['ik']['layout_fit_rms_mm'] < 5.0, r['ik']
assert r['ik']['unreached_targets'] == 0, r['ik']
assert r['weights']['fallback_components'] == 0, r['weights']
for c in r['virtual_vs_targets']['coils']:
    assert c['max_mm'] < 0.05, c
assert 0.99 < r['tongue_volume']['min_ratio'] <= r['tongue_volume']['max_ratio'] < 1.01, r['tongue_volume']
vtk = sorted(os.listdir(b + '/vtk'))
assert len(vtk) == 21 and 'model.pvd' in vtk and 'tongue_000015.vtp' in vtk, vtk
print('artisynth bundle ok')
" ${_artisynth_bundle})
  add_test(NAME export_compile_artisynth_collada_xsd
    COMMAND ${CMAKE_COMMAND} -E env XML_CATALOG_FILES=${_checks}/xml-catalog.xml
            ${ARTIMATE_XMLLINT} --nonet --noout --schema ${ARTIMATE_COLLADA_XSD}
            ${_artisynth_bundle}/model.dae)
  add_test(NAME export_compile_artisynth_collada_coherency
    COMMAND ${ARTIMATE_DAE_VALIDATOR} ${_artisynth_bundle}/model.dae --check-links
            --check-unique-ids --check-unique-sids)
  add_test(NAME export_compile_artisynth_gltf_validator
    COMMAND ${ARTIMATE_NODE} ${_checks}/validate_gltf.js ${_artisynth_bundle}/model.glb
            --no-warnings --validator ${ARTIMATE_GLTF_VALIDATOR})
  foreach(format dae glb)
    add_test(NAME export_compile_artisynth_assimp_${format}
      COMMAND ${CMAKE_COMMAND} -DASSIMP=${ARTIMATE_ASSIMP} -DFILE=${_artisynth_bundle}/model.${format}
              -DMESHES=5 -DWORK=${_artisynth_out}/assimp-${format} -P ${_checks}/assimp_check.cmake)
    add_test(NAME export_compile_artisynth_blender_${format}
      COMMAND ${CMAKE_COMMAND} -DBLENDER=${ARTIMATE_BLENDER} -DSCRIPT=${_checks}/blender_roundtrip.py
              -DCOMPARE=$<TARGET_FILE:export_write_sample>
              -DMODEL=${_artisynth_bundle}/model.${format} -P ${_checks}/blender_roundtrip.cmake)
  endforeach()
  foreach(pair "bundle;${_have_artisynth}"
          "collada_xsd;${ARTIMATE_XMLLINT}" "collada_xsd;${ARTIMATE_COLLADA_XSD}"
          "collada_coherency;${ARTIMATE_DAE_VALIDATOR}" "gltf_validator;${ARTIMATE_NODE}"
          "gltf_validator;${ARTIMATE_GLTF_VALIDATOR}/package.json" "assimp_dae;${ARTIMATE_ASSIMP}"
          "assimp_glb;${ARTIMATE_ASSIMP}" "blender_dae;${ARTIMATE_BLENDER}"
          "blender_glb;${ARTIMATE_BLENDER}")
    list(GET pair 0 t)
    list(GET pair 1 r)
    set(_labels export)
    set(_timeout 120)
    if(t MATCHES "^blender")
      set(_labels "export;blender")
      set(_timeout 300)
    endif()
    set_tests_properties(export_compile_artisynth_${t} PROPERTIES LABELS "${_labels}"
                         TIMEOUT ${_timeout} FIXTURES_REQUIRED export_artisynth)
    if(NOT _have_artisynth OR (NOT r STREQUAL "TRUE" AND (NOT r OR NOT EXISTS "${r}")))
      set_tests_properties(export_compile_artisynth_${t} PROPERTIES DISABLED TRUE)
    endif()
  endforeach()
  if(NOT _have_artisynth)
    set_tests_properties(export_compile_artisynth PROPERTIES DISABLED TRUE)
    message(STATUS "ArtiSynth export tests disabled: no ${_artisynth_data} or ${_artisynth_ema}")
  endif()
endif()
