pkg_check_modules(CGRAPH REQUIRED IMPORTED_TARGET libcgraph)
find_package(tinyxml2 REQUIRED GLOBAL) # COLLADA writer (rig/collada.cpp; GLOBAL: the tests parse with it); tinygltf is compiled in rig/gltf.cpp
find_package(CGAL 5.5 REQUIRED) # bone heat: AABB tree visibility (rig/weights.cpp)
artimate_add_library(rig
  SOURCES armature.cpp animation.cpp seeds.cpp weights.cpp skinning.cpp export.cpp collada.cpp gltf.cpp
    gltf_read.cpp tet_weights.cpp volume_correction.cpp surface_points.cpp poser.cpp tet_poser.cpp corrective.cpp
  DEPS artimate::mesh
  PRIVATE_DEPS PkgConfig::CGRAPH CGAL::CGAL tinyxml2::tinyxml2 nlohmann_json::nlohmann_json)
target_compile_definitions(artimate_rig PRIVATE ARTIMATE_VERSION="${PROJECT_VERSION}") # asset generator (rig/export.cpp)
