# CLI tests of `artimate` through CTest (names cli_*). Each test runs the program through
# tests/cli/run.cmake, which checks the exit code, stdout/stderr, JSON, PNG headers and that
# nothing was written on failure; round trips go through tests/cli/roundtrip.cmake.
# Tests on third-party files are disabled when ARTIMATE_SHARED_DATA does not hold them;
# tests that render run under `xvfb-run -a`, one at a time (RESOURCE_LOCK xvfb).
if(NOT TARGET artimate)
  return()
endif()

set(_run "${CMAKE_CURRENT_SOURCE_DIR}/run.cmake")
set(_work "${CMAKE_CURRENT_BINARY_DIR}/work")
set(_inputs "${CMAKE_CURRENT_BINARY_DIR}/inputs")
set(_data "${ARTIMATE_SHARED_DATA}")
set(_ema "${ARTIMATE_SHARED_DATA}/ema")
find_program(ARTIMATE_XVFB_RUN xvfb-run)
if(EXISTS "${_ema}/rticulate/0025.pos" AND EXISTS "${_ema}/ematoblender/Example3.tsv"
   AND EXISTS "${_ema}/artk-format/ag500.pos" AND EXISTS "${_ema}/artk-format/ag501.pos"
   AND EXISTS "${ARTIMATE_SHARED_DATA}/labels/artimate-test.lab")
  set(_have_data TRUE)
else()
  set(_have_data FALSE)
  message(STATUS "CLI tests on ../shared/data disabled: not found at ${ARTIMATE_SHARED_DATA}")
endif()

# Bad inputs (and a tiny valid table) made at test time, without third-party data.
add_test(NAME cli_make_inputs
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:artimate> -DINPUTS=${_inputs}
          -DSHARED=${ARTIMATE_SHARED_DATA} -P "${CMAKE_CURRENT_SOURCE_DIR}/make_inputs.cmake")
set_tests_properties(cli_make_inputs PROPERTIES LABELS cli FIXTURES_SETUP cli_inputs)

# artimate_cli_test(NAME ARGS a b ... [CHECK -DKEY=VALUE ...] [SHARED] [INPUTS] [XVFB]
#                   [ENVIRONMENT VAR=value])
#   SHARED: needs ../shared/data; INPUTS: needs the cli_make_inputs fixture; XVFB: renders.
function(artimate_cli_test name)
  cmake_parse_arguments(T "SHARED;INPUTS;XVFB" "" "ARGS;CHECK;ENVIRONMENT" ${ARGN})
  list(JOIN T_ARGS "|" args)
  set(command ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:artimate> "-DARGS=${args}"
      -DWORKDIR=${_work}/${name} ${T_CHECK} -P ${_run})
  if(T_XVFB)
    set(command ${ARTIMATE_XVFB_RUN} -a ${command})
  endif()
  add_test(NAME cli_${name} COMMAND ${command})
  set_tests_properties(cli_${name} PROPERTIES LABELS cli TIMEOUT 120)
  if(T_INPUTS)
    set_tests_properties(cli_${name} PROPERTIES FIXTURES_REQUIRED cli_inputs)
  endif()
  if(T_XVFB)
    set_tests_properties(cli_${name} PROPERTIES RESOURCE_LOCK xvfb)
  endif()
  if(T_ENVIRONMENT)
    set_tests_properties(cli_${name} PROPERTIES ENVIRONMENT "${T_ENVIRONMENT}")
  endif()
  if((T_SHARED AND NOT _have_data) OR (T_XVFB AND NOT ARTIMATE_XVFB_RUN))
    set_tests_properties(cli_${name} PROPERTIES DISABLED TRUE)
  endif()
endfunction()

# ---- help, version, usage errors ------------------------------------------------------------
add_test(NAME cli_help COMMAND artimate --help)
set_tests_properties(cli_help PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "Usage: artimate .*SUBCOMMAND.*ema .*EMA recordings")
add_test(NAME cli_version COMMAND artimate --version)
set_tests_properties(cli_version PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "^artimate ${PROJECT_VERSION}\n$")
# A missing input file is a failure (exit 1), not a crash: WILL_FAIL on the plain command.
add_test(NAME cli_missing_input_fails COMMAND artimate ema info no-such-file.pos)
set_tests_properties(cli_missing_input_fails PROPERTIES LABELS cli WILL_FAIL TRUE)

artimate_cli_test(version_exit_code ARGS --version
  CHECK -DEXPECT_EXIT=0 "-DSTDOUT_REGEX=^artimate ${PROJECT_VERSION}\n$" -DSTDERR_LINES=0)
artimate_cli_test(help_ema_convert ARGS ema convert --help
  CHECK -DEXPECT_EXIT=0
  "-DSTDOUT_REGEX=--head-correct@@--reference-frame@@--repair@@--max-gap@@--smooth@@--resample@@--force@@--est-ascii@@--big-endian@@--names@@--sensor-map")
artimate_cli_test(help_ema_plot ARGS ema plot --help
  CHECK -DEXPECT_EXIT=0 "-DSTDOUT_REGEX=--channels@@--axes@@--labels@@--width@@--height@@-o,--output")
artimate_cli_test(no_command ARGS
  CHECK -DEXPECT_EXIT=2 "-DSTDERR_REGEX=^artimate: error: ")
artimate_cli_test(ema_without_subcommand ARGS ema
  CHECK -DEXPECT_EXIT=2 "-DSTDERR_REGEX=^artimate: error: ")
artimate_cli_test(unknown_subcommand ARGS ema frobnicate x.pos
  CHECK -DEXPECT_EXIT=2 "-DSTDERR_REGEX=^artimate: error: ")
artimate_cli_test(unknown_option ARGS ema info --bogus x.pos
  CHECK -DEXPECT_EXIT=2 "-DSTDERR_REGEX=^artimate: error: [^\n]*--bogus")
artimate_cli_test(missing_positional ARGS ema info
  CHECK -DEXPECT_EXIT=2 "-DSTDERR_REGEX=^artimate: error: [^\n]*FILE")
artimate_cli_test(bad_format_name ARGS ema info --format xyz x.pos
  CHECK -DEXPECT_EXIT=2 "-DSTDERR_REGEX=^artimate: error: [^\n]*xyz")
artimate_cli_test(names_excludes_sensor_map ARGS ema info x.pos --names a.txt --sensor-map b.csv
  CHECK -DEXPECT_EXIT=2 "-DSTDERR_REGEX=^artimate: error: [^\n]*excludes")
artimate_cli_test(reference_frame_needs_head_correct ARGS ema convert in.pos out.tsv --reference-frame 3
  CHECK -DEXPECT_EXIT=2 "-DSTDERR_REGEX=^artimate: error: [^\n]*requires" -DMUST_NOT_EXIST=out.tsv)
artimate_cli_test(max_gap_needs_repair ARGS ema convert in.pos out.tsv --max-gap 20
  CHECK -DEXPECT_EXIT=2 "-DSTDERR_REGEX=^artimate: error: [^\n]*requires" -DMUST_NOT_EXIST=out.tsv)
artimate_cli_test(est_options_need_est_output INPUTS
  ARGS ema convert ${_inputs}/tiny.csv out.tsv --est-ascii
  CHECK -DEXPECT_EXIT=2 "-DSTDERR_REGEX=^artimate: error: --est-ascii and --big-endian apply to EST output only"
        -DMUST_NOT_EXIST=out.tsv)
artimate_cli_test(head_correct_needs_three_coils INPUTS
  ARGS ema convert ${_inputs}/tiny.csv out.ema --head-correct tt,ul
  CHECK -DEXPECT_EXIT=2 "-DSTDERR_REGEX=^artimate: error: --head-correct: needs at least 3"
        -DMUST_NOT_EXIST=out.ema)
artimate_cli_test(bad_plot_axes INPUTS ARGS ema plot ${_inputs}/tiny.csv -o p.png --axes x,w
  CHECK -DEXPECT_EXIT=2 "-DSTDERR_REGEX=^artimate: error: --axes: unknown axis 'w'" -DMUST_NOT_EXIST=p.png)
artimate_cli_test(bad_plot_size INPUTS ARGS ema plot ${_inputs}/tiny.csv -o p.png --width 10
  CHECK -DEXPECT_EXIT=2 "-DSTDERR_REGEX=^artimate: error: [^\n]*--width" -DMUST_NOT_EXIST=p.png)

# ---- ema info on every shared EMA file ------------------------------------------------------
artimate_cli_test(info_0025 SHARED ARGS ema info ${_ema}/rticulate/0025.pos
  CHECK "-DSTDOUT_REGEX=format +ag500 [(]layout unit-vector[)]@@channels +12\n@@frames +20\n@@rate +200 Hz@@duration +0[.]100 s@@quality +rms@@\n +12 +ch12 "
        -DSTDERR_LINES=0)
artimate_cli_test(info_0025_sensor_map SHARED
  ARGS ema info ${_ema}/rticulate/0025.pos --sensor-map ${_ema}/rticulate/ptask_sensors_147_1.csv
  CHECK "-DSTDOUT_REGEX=\n +5 +tongue_tip @@\n +6 +upper_jaw_ref @@\n +10 +side_lip @@channel_map = ")
artimate_cli_test(info_0025_json SHARED
  ARGS ema info ${_ema}/rticulate/0025.pos --json --sensor-map ${_ema}/rticulate/ptask_sensors_147_1.csv
  CHECK -DJSON=ON
  "-DJSON_EXPECT=format=ag500@@layout=unit-vector@@num_channels=12@@num_frames=20@@quality=rms@@channels.4.name=tongue_tip@@channels.4.bad_samples=0@@metadata.source_unit=mm")
artimate_cli_test(info_example3 SHARED ARGS ema info ${_ema}/ematoblender/Example3.tsv
  CHECK "-DSTDOUT_REGEX=format +ndi\n@@channels +15\n@@rate +100[.][0-9]+ Hz@@quality +ndi_status@@\n +1 +Sensor 1 ")
artimate_cli_test(info_example3_json SHARED ARGS ema info ${_ema}/ematoblender/Example3.tsv --json
  CHECK -DJSON=ON "-DJSON_EXPECT=format=ndi@@num_channels=15@@quality=ndi_status@@channels.0.name=Sensor 1")
artimate_cli_test(info_artk_ag500 SHARED ARGS ema info ${_ema}/artk-format/ag500.pos
  CHECK "-DSTDOUT_REGEX=format +ag500 [(]layout angles[)]@@channels +12\n@@frames +10\n@@rate +200 Hz")
artimate_cli_test(info_artk_ag501 SHARED ARGS ema info ${_ema}/artk-format/ag501.pos
  CHECK "-DSTDOUT_REGEX=format +ag501@@channels +16\n@@frames +10\n@@rate +250 Hz@@duration +0[.]040 s")
artimate_cli_test(info_artk_ag501_json SHARED ARGS ema info ${_ema}/artk-format/ag501.pos --json
  CHECK -DJSON=ON "-DJSON_EXPECT=format=ag501@@num_channels=16@@num_frames=10@@channels.15.name=ch16")
artimate_cli_test(info_ag500_options SHARED
  ARGS ema info ${_ema}/rticulate/0025.pos --format ag500 --ag500-channels 6 --ag500-rate 100
  CHECK "-DSTDOUT_REGEX=channels +6\n@@frames +40\n@@rate +100 Hz")
artimate_cli_test(info_tiny_csv INPUTS ARGS ema info ${_inputs}/tiny.csv --json
  CHECK -DJSON=ON "-DJSON_EXPECT=format=csv@@num_channels=2@@num_frames=4@@channels.1.name=ul@@channels.0.range_mm.x.0=1.0@@channels.0.range_mm.x.1=2.5")

# ---- bad inputs: exit 1, one error line naming the file, nothing written -------------------
# name  file  regex for the rest of the line
set(_bad_cases
  "empty|empty.pos|empty.pos: [^\n]*empty"
  "truncated|truncated.pos|truncated.pos: byte [0-9]+: [^\n]*not a multiple"
  "wrong_magic_pos|wrong_magic.pos|wrong_magic.pos: byte [0-9]+: [^\n]*V009"
  "wrong_magic_est|wrong_magic.ema|wrong_magic.ema: [^\n]*unrecognised"
  "non_numeric_est|non_numeric.ema|non_numeric.ema:12: [^\n]*abc"
  "missing|no-such-file.pos|no-such-file.pos: [^\n]*")
foreach(case IN LISTS _bad_cases)
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 name)
  list(GET parts 1 file)
  list(GET parts 2 re)
  artimate_cli_test(info_bad_${name} INPUTS ARGS ema info ${_inputs}/${file}
    CHECK -DEXPECT_EXIT=1 -DSTDERR_LINES=1 -DSTDOUT_EMPTY=ON
          "-DSTDERR_REGEX=^artimate: error: [^\n]*${re}[^\n]*\n$")
  artimate_cli_test(convert_bad_${name} INPUTS ARGS ema convert ${_inputs}/${file} out.tsv
    CHECK -DEXPECT_EXIT=1 -DSTDERR_LINES=1 -DSTDOUT_EMPTY=ON -DMUST_NOT_EXIST=out.tsv
          "-DSTDERR_REGEX=^artimate: error: [^\n]*${re}[^\n]*\n$")
endforeach()
artimate_cli_test(info_bad_truncated_ag500 SHARED INPUTS
  ARGS ema info ${_inputs}/truncated_ag500.pos --format ag500
  CHECK -DEXPECT_EXIT=1 -DSTDERR_LINES=1
        "-DSTDERR_REGEX=^artimate: error: [^\n]*truncated_ag500.pos: byte [0-9]+: [^\n]*336 bytes")
artimate_cli_test(convert_bad_truncated_ag500 SHARED INPUTS
  ARGS ema convert ${_inputs}/truncated_ag500.pos out.pos
  CHECK -DEXPECT_EXIT=1 -DSTDERR_LINES=1 -DMUST_NOT_EXIST=out.pos
        "-DSTDERR_REGEX=^artimate: error: [^\n]*truncated_ag500.pos: ")
artimate_cli_test(convert_unknown_reference_coil INPUTS
  ARGS ema convert ${_inputs}/tiny.csv out.ema --head-correct tt,ul,nose
  CHECK -DEXPECT_EXIT=1 -DSTDERR_LINES=1 -DMUST_NOT_EXIST=out.ema
        "-DSTDERR_REGEX=^artimate: error: [^\n]*nose")
artimate_cli_test(convert_bad_names_file INPUTS
  ARGS ema convert ${_inputs}/tiny.csv out.tsv --names ${_inputs}/empty.pos
  CHECK -DEXPECT_EXIT=1 -DSTDERR_LINES=1 -DMUST_NOT_EXIST=out.tsv
        "-DSTDERR_REGEX=^artimate: error: [^\n]*empty.pos")
artimate_cli_test(convert_unwritable_extension INPUTS ARGS ema convert ${_inputs}/tiny.csv out.xyz
  CHECK -DEXPECT_EXIT=1 -DSTDERR_LINES=1 -DMUST_NOT_EXIST=out.xyz
        "-DSTDERR_REGEX=^artimate: error: [^\n]*xyz")
artimate_cli_test(convert_missing_folder INPUTS ARGS ema convert ${_inputs}/tiny.csv no/such/out.tsv
  CHECK -DEXPECT_EXIT=1 -DSTDERR_LINES=1 "-DSTDERR_REGEX=^artimate: error: [^\n]*does not exist")

# ---- convert: overwrite protection, reports, round trips ------------------------------------
artimate_cli_test(convert_refuses_overwrite INPUTS ARGS ema convert ${_inputs}/tiny.csv out.tsv
  CHECK -DEXPECT_EXIT=1 -DSTDERR_LINES=1 -DPRE_WRITE=out.tsv -DUNCHANGED=out.tsv
        "-DSTDERR_REGEX=^artimate: error: out.tsv: exists; pass --force to overwrite it\n$")
artimate_cli_test(convert_force_overwrites INPUTS ARGS ema convert ${_inputs}/tiny.csv out.tsv --force
  CHECK -DEXPECT_EXIT=0 -DPRE_WRITE=out.tsv -DCHANGED=out.tsv -DMUST_EXIST=out.tsv
        "-DSTDERR_REGEX=wrote out.tsv")
artimate_cli_test(convert_reports SHARED
  ARGS ema convert ${_ema}/rticulate/0025.pos out.ema --head-correct ch01,ch02,ch06 --repair
       --max-gap 20 --smooth 30 --resample 100
  CHECK -DMUST_EXIST=out.ema -DSTDOUT_EMPTY=ON
  "-DSTDERR_REGEX=read [^\n]*0025.pos: ag500, 12 channels x 20 frames at 200 Hz@@repair: 0 gaps filled [(]0 samples[)], 0 gaps left@@head correction: 3 reference coils, residual max [0-9]+[.][0-9]+ mm, 0 frames not fitted@@smoothing: zero-phase Butterworth order [0-9]+, cutoff 30 Hz@@resampled: 200 Hz -> 100 Hz, 10 frames@@wrote out.ema: est, 12 channels x 10 frames at 100 Hz")
artimate_cli_test(convert_quiet SHARED
  ARGS --quiet ema convert ${_ema}/rticulate/0025.pos out.ema --head-correct ch01,ch02,ch06
  CHECK -DMUST_EXIST=out.ema -DSTDERR_LINES=0 -DSTDOUT_EMPTY=ON)
artimate_cli_test(convert_quiet_after_subcommand INPUTS
  ARGS ema convert ${_inputs}/tiny.csv out.pos -q
  CHECK -DMUST_EXIST=out.pos -DSTDERR_LINES=0)
artimate_cli_test(convert_json SHARED
  ARGS -q ema convert ${_ema}/rticulate/0025.pos out.ema --head-correct ch01,ch02,ch06
       --reference-frame 0 --resample 100 --json
  CHECK -DMUST_EXIST=out.ema -DJSON=ON -DSTDERR_LINES=0
  "-DJSON_EXPECT=format_in=ag500@@format_out=est@@num_frames_in=20@@num_frames_out=10@@preprocessing.head_correction.reference_coils.2=ch06@@preprocessing.head_correction.reference=frame 0@@preprocessing.head_correction.frames_without_fit=0@@preprocessing.resampling.to_hz=100.0")
artimate_cli_test(convert_ndi_repair SHARED
  ARGS ema convert ${_ema}/ematoblender/Example3.tsv out.pos --repair --max-gap 30
  CHECK -DMUST_EXIST=out.pos "-DSTDERR_REGEX=repair: [0-9]+ gaps filled@@wrote out.pos: ag501, 15 channels")

foreach(rt IN ITEMS "0025|rticulate/0025.pos" "artk_ag500|artk-format/ag500.pos"
                    "artk_ag501|artk-format/ag501.pos")
  string(REPLACE "|" ";" parts "${rt}")
  list(GET parts 0 name)
  list(GET parts 1 file)
  add_test(NAME cli_roundtrip_${name}
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:artimate> -DINPUT=${_ema}/${file}
            -DWORKDIR=${_work}/roundtrip_${name} -P "${CMAKE_CURRENT_SOURCE_DIR}/roundtrip.cmake")
  set_tests_properties(cli_roundtrip_${name} PROPERTIES LABELS cli TIMEOUT 120)
  if(NOT _have_data)
    set_tests_properties(cli_roundtrip_${name} PROPERTIES DISABLED TRUE)
  endif()
endforeach()
add_test(NAME cli_roundtrip_tiny
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:artimate> -DINPUT=${_inputs}/tiny.csv
          -DWORKDIR=${_work}/roundtrip_tiny -P "${CMAKE_CURRENT_SOURCE_DIR}/roundtrip.cmake")
set_tests_properties(cli_roundtrip_tiny PROPERTIES LABELS cli FIXTURES_REQUIRED cli_inputs)

# ---- plot -----------------------------------------------------------------------------------
artimate_cli_test(plot_0025 SHARED XVFB
  ARGS ema plot ${_ema}/rticulate/0025.pos -o plot.png --width 800 --height 500
       --sensor-map ${_ema}/rticulate/ptask_sensors_147_1.csv --channels tongue_tip,tongue_mid
  CHECK -DPNG=plot.png -DPNG_WIDTH=800 -DPNG_HEIGHT=500 "-DSTDERR_REGEX=wrote plot.png: 800x500, 2 channels")
artimate_cli_test(plot_example3_labels SHARED XVFB
  ARGS ema plot ${_ema}/ematoblender/Example3.tsv -o plot.png --axes x,z
       --labels ${_data}/labels/artimate-test.lab
  CHECK -DPNG=plot.png -DPNG_WIDTH=1200 -DPNG_HEIGHT=800 "-DSTDERR_REGEX=tier 'phones' [(]9 items[)]")
artimate_cli_test(plot_tiny INPUTS XVFB ARGS -q ema plot ${_inputs}/tiny.csv -o tiny.png
  CHECK -DPNG=tiny.png -DPNG_WIDTH=1200 -DPNG_HEIGHT=800 -DSTDERR_LINES=0)
artimate_cli_test(plot_unknown_channel INPUTS XVFB
  ARGS ema plot ${_inputs}/tiny.csv -o p.png --channels tt,nose
  CHECK -DEXPECT_EXIT=1 -DSTDERR_LINES=1 -DMUST_NOT_EXIST=p.png
        "-DSTDERR_REGEX=^artimate: error: no channel named 'nose' [(]channels: tt, ul[)]")
artimate_cli_test(plot_bad_labels INPUTS XVFB
  ARGS ema plot ${_inputs}/tiny.csv -o p.png --labels ${_inputs}/bad.lab
  CHECK -DEXPECT_EXIT=1 -DSTDERR_LINES=1 -DMUST_NOT_EXIST=p.png
        "-DSTDERR_REGEX=^artimate: error: [^\n]*bad.lab:5: [^\n]*zero")
artimate_cli_test(plot_bad_input INPUTS XVFB ARGS ema plot ${_inputs}/truncated.pos -o p.png
  CHECK -DEXPECT_EXIT=1 -DSTDERR_LINES=1 -DMUST_NOT_EXIST=p.png
        "-DSTDERR_REGEX=^artimate: error: [^\n]*truncated.pos: byte ")
artimate_cli_test(plot_without_display INPUTS ARGS ema plot ${_inputs}/tiny.csv -o p.png
  ENVIRONMENT "DISPLAY="
  CHECK -DEXPECT_EXIT=1 -DSTDERR_LINES=1 -DMUST_NOT_EXIST=p.png
        "-DSTDERR_REGEX=^artimate: error: [^\n]*xvfb-run")
# Every 0025.pos sample has an RMS above 0, none above 1000 (file units).
artimate_cli_test(info_max_rms_all SHARED ARGS ema info ${_ema}/rticulate/0025.pos --max-rms 0
  CHECK "-DSTDOUT_REGEX=bad samples +240 of 240 [(]100[.]0%[)]@@quality +rms [(]RMS checked[)]")
artimate_cli_test(info_max_rms_none SHARED ARGS ema info ${_ema}/rticulate/0025.pos --max-rms 1000
  CHECK "-DSTDOUT_REGEX=bad samples +0 of 240 [(]0[.]0%[)]")

# ---- example and compile (tests/cli/compile_cli_test.sh) ------------------------------------
foreach(case default config bad_dot two_roots missing_seed unknown_coil open_tongue
        empty_recording bad_config vtk vtk_frames vtk_default bad_vtk_frames bad_vtk_every
        skinning bad_skinning smooth_targets bad_smooth_targets fit_layout volume_correction)
  add_test(NAME cli_compile_${case}
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/compile_cli_test.sh" $<TARGET_FILE:artimate>
            "${_work}/compile_${case}" ${case})
  set_tests_properties(cli_compile_${case} PROPERTIES LABELS cli TIMEOUT 300)
endforeach()

# ---- mri-import and mesh tools (tests/cli/mesh_cli_test.sh; cases needing ../shared/data skip
# inside the script when it is absent) --------------------------------------------------------
foreach(case mri_import_labels mri_import_head mri_import_surface bad_inputs mesh_tools
        mesh_register mesh_tetrahedralize mesh_decimate)
  add_test(NAME cli_mesh_${case}
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/mesh_cli_test.sh" $<TARGET_FILE:artimate>
            "${_work}/mesh_${case}" "${ARTIMATE_SHARED_DATA}" ${case})
  set_tests_properties(cli_mesh_${case} PROPERTIES LABELS cli TIMEOUT 300)
endforeach()
artimate_cli_test(help_mri_import ARGS mri-import --help
  CHECK -DEXPECT_EXIT=0
  "-DSTDOUT_REGEX=--label@@--threshold@@--keep-components@@--smooth-passband@@--target-faces@@--edge-length FLOAT[^\n]*\n[^\n]*mm@@--unit@@--json@@-o,--output")
artimate_cli_test(help_mesh ARGS mesh --help
  CHECK -DEXPECT_EXIT=0 "-DSTDOUT_REGEX=check@@repair@@remesh@@convert@@tetrahedralize@@register")

# ---- render and view (tests/cli/render_cli_test.sh, under xvfb-run; no_display unsets
# DISPLAY itself) ------------------------------------------------------------------------------
foreach(case render identical viewer no_model frame_range unknown_measure no_display)
  add_test(NAME cli_render_${case}
    COMMAND ${ARTIMATE_XVFB_RUN} -a bash "${CMAKE_CURRENT_SOURCE_DIR}/render_cli_test.sh"
            $<TARGET_FILE:artimate> "${_work}/render_${case}" ${case})
  set_tests_properties(cli_render_${case} PROPERTIES LABELS "cli;xvfb" TIMEOUT 300
    RESOURCE_LOCK xvfb)
  if(NOT ARTIMATE_XVFB_RUN)
    set_tests_properties(cli_render_${case} PROPERTIES DISABLED TRUE)
  endif()
endforeach()

# ---- audit (tests/cli/audit_cli_test.sh; the artisynth case skips inside the script when
# ../shared/data is absent; plots render through xvfb-run when there is no display) -----------
foreach(case default artisynth open_tongue self_intersecting tetgen_failure bad_bundle
        frames_out_of_range usage)
  add_test(NAME cli_audit_${case}
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/audit_cli_test.sh" $<TARGET_FILE:artimate>
            "${_work}/audit_${case}" "${ARTIMATE_SHARED_DATA}" ${case})
  set_tests_properties(cli_audit_${case} PROPERTIES LABELS cli TIMEOUT 300 RESOURCE_LOCK xvfb
    SKIP_REGULAR_EXPRESSION "SKIPPED:")
endforeach()

# ---- physics (tests/cli/physics_cli_test.sh; plots render through xvfb-run) -----------------
foreach(case default bad_input)
  add_test(NAME cli_physics_${case}
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/physics_cli_test.sh" $<TARGET_FILE:artimate>
            "${_work}/physics_${case}" "${ARTIMATE_SHARED_DATA}" ${case})
  set_tests_properties(cli_physics_${case} PROPERTIES LABELS cli TIMEOUT 600 RESOURCE_LOCK xvfb
    SKIP_REGULAR_EXPRESSION "SKIPPED:")
endforeach()

# ---- declared sizes and damaged manifests (tests/cli/limits_cli_test.sh, issue 17) ----------
foreach(case mri_nifti mri_metaimage mri_nrrd mesh_counts manifest)
  add_test(NAME cli_limits_${case}
    COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/limits_cli_test.sh" $<TARGET_FILE:artimate>
            "${_work}/limits_${case}" ${case})
  set_tests_properties(cli_limits_${case} PROPERTIES LABELS "cli;limits" TIMEOUT 120)
endforeach()
