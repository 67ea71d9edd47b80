artimate_add_library(ik
  SOURCES solver.cpp targets.cpp animation.cpp
  DEPS artimate::rig artimate::ema)
