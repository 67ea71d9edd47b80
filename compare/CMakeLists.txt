find_package(CGAL 5.5 REQUIRED) # Hausdorff distances (compare/hausdorff.cpp)
artimate_add_library(compare
  SOURCES trajectories.cpp volume.cpp report.cpp audit.cpp shape.cpp hausdorff.cpp contact.cpp
  DEPS artimate::ik artimate::ema artimate::mesh nlohmann_json::nlohmann_json
  PRIVATE_DEPS CGAL::CGAL)
