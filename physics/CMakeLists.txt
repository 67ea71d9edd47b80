# The FEM reference (issue 12). Sparse Cholesky through CHOLMOD (libsuitesparse-dev, Eigen's
# CholmodSupport) when found; otherwise Eigen's SimplicialLDLT (docs/physics.md).
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY cholmod)
artimate_add_library(physics
  SOURCES material.cpp hyperelastic.cpp contact.cpp fem.cpp
  DEPS artimate::core artimate::mesh Eigen3::Eigen)
if(CHOLMOD_INCLUDE_DIR AND CHOLMOD_LIBRARY)
  target_include_directories(artimate_physics PRIVATE ${CHOLMOD_INCLUDE_DIR})
  target_link_libraries(artimate_physics PRIVATE ${CHOLMOD_LIBRARY})
  target_compile_definitions(artimate_physics PRIVATE ARTIMATE_PHYSICS_CHOLMOD)
  message(STATUS "physics: CHOLMOD ${CHOLMOD_LIBRARY}")
else()
  message(STATUS "physics: CHOLMOD not found, using Eigen's SimplicialLDLT")
endif()
