find_package(Threads REQUIRED)
artimate_add_library(core
  SOURCES error.cpp file_io.cpp limits.cpp parallel.cpp rigid.cpp sha256.cpp text.cpp trajectories.cpp units.cpp
  DEPS Eigen3::Eigen Threads::Threads)
