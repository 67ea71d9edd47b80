# The Snakemake corpus workflow's test: a tiny simulated corpus run with --cores 2.
find_program(ARTIMATE_SNAKEMAKE snakemake)
if(NOT ARTIMATE_SNAKEMAKE)
  message(STATUS "Workflow test skipped: snakemake not found (Debian: snakemake)")
  return()
endif()
add_test(NAME workflow.corpus
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/tests/run_workflow_test.sh" $<TARGET_FILE:artimate>
          "${CMAKE_CURRENT_SOURCE_DIR}/Snakefile" "${CMAKE_CURRENT_BINARY_DIR}/workflow-test")
set_tests_properties(workflow.corpus PROPERTIES LABELS workflow TIMEOUT 600 RUN_SERIAL TRUE)
