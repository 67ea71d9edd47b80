# pytest suites of the Python module, one CTest per file. They import the package from the
# build tree (PYTHONPATH) and find the CLI and the shared data through the environment.
execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import pytest"
                RESULT_VARIABLE _artimate_no_pytest OUTPUT_QUIET ERROR_QUIET)
if(_artimate_no_pytest)
  message(STATUS "Python tests skipped: pytest not found for ${Python3_EXECUTABLE} (Debian: python3-pytest)")
  return()
endif()
foreach(suite IN ITEMS ema mesh bundle mview)
  add_test(NAME python.${suite}
    COMMAND "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider -rs
            "${CMAKE_CURRENT_SOURCE_DIR}/test_${suite}.py")
  set_tests_properties(python.${suite} PROPERTIES
    LABELS python TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;ARTIMATE_CLI=$<TARGET_FILE:artimate>;ARTIMATE_SHARED_DATA=${ARTIMATE_SHARED_DATA}")
endforeach()
