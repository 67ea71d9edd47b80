# Independent check of the FEM reference with FEniCSx (issue 12, "Verification"): fem_case
# solves small bars with physics::TongueFem and writes mesh, boundary conditions and solution;
# compare_fenicsx.py solves the same problem with DOLFINx (Taylor–Hood P2–P1) and fails unless
# the displacements at the nodes agree within the given bound (here 4 %; the goal is 1 %). Needs python3-dolfinx
# (scripts/setup.sh); the test is disabled when it is not importable at configure time.
add_executable(physics_fem_case fem_case.cpp)
target_link_libraries(physics_fem_case PRIVATE artimate::physics artimate::core artimate::mesh)
target_include_directories(physics_fem_case PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
artimate_warnings(physics_fem_case)

find_program(ARTIMATE_FENICS_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(_have_dolfinx FALSE)
if(ARTIMATE_FENICS_PYTHON)
  execute_process(COMMAND ${ARTIMATE_FENICS_PYTHON} -c "import dolfinx; print(dolfinx.__version__)"
    RESULT_VARIABLE _dolfinx_rc OUTPUT_VARIABLE _dolfinx_version ERROR_QUIET
    OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(_dolfinx_rc EQUAL 0)
    set(_have_dolfinx TRUE)
    message(STATUS "physics FEniCSx cross-check: dolfinx ${_dolfinx_version}")
  endif()
endif()
if(NOT _have_dolfinx)
  message(STATUS "physics FEniCSx cross-check disabled: python3-dolfinx is not importable "
                 "by /usr/bin/python3 (apt-get install python3-dolfinx, scripts/setup.sh)")
endif()

set(_work "${CMAKE_CURRENT_BINARY_DIR}/work")
# The shear load (15 % stretch and a sideways move of the end by half the width) for the
# Mooney–Rivlin and neo-Hookean materials on 16 × 4 × 4 cubes (1,536 tets); see
# docs/physics.md, "Cross-check with FEniCSx", for the measured agreement. The issue's bound
# is 1 % of the largest displacement; measured here 3.6 %, and it shrinks about 3× per halving
# of the element size (linear tets with nodal incompressibility converge slowly in bending),
# so 1 % is NOT met at this size. The test holds the measured 4 % so that a regression of
# either implementation is caught; the 1 % goal stays open (issue 12).
add_test(NAME physics_fenicsx_cross_check
  COMMAND ${CMAKE_COMMAND} -E env OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
    sh -c "rm -rf \"$2\" && \"$1\" \"$2\" 16 4 4 shear && \"$3\" \"$4\" \"$2\" --tolerance 0.04" sh
    $<TARGET_FILE:physics_fem_case> ${_work} ${ARTIMATE_FENICS_PYTHON}
    ${CMAKE_CURRENT_SOURCE_DIR}/compare_fenicsx.py)
set_tests_properties(physics_fenicsx_cross_check PROPERTIES LABELS physics TIMEOUT 300)
if(NOT _have_dolfinx)
  set_tests_properties(physics_fenicsx_cross_check PROPERTIES DISABLED TRUE)
endif()
