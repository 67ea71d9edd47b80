# A project outside the library's source folders that uses an installed Artimate:
#   cmake -S tests/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<install prefix>
# Built and run by the CTest test `consumer_install` (tests/CMakeLists.txt,
# tests/consumer/run.cmake).
cmake_minimum_required(VERSION 3.25)
project(ArtimateConsumer LANGUAGES C CXX) # C: Debian 12's VTK config finds MPI's C component

find_package(Artimate 0.1 REQUIRED CONFIG)

add_executable(artimate_consumer main.cpp)
target_link_libraries(artimate_consumer PRIVATE artimate::ema artimate::pipeline)
target_compile_features(artimate_consumer PRIVATE cxx_std_17)
