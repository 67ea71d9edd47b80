# The `artimate` command line: one file per subcommand family (see apps/commands.h).
configure_file(version.h.in "${CMAKE_CURRENT_BINARY_DIR}/generated/apps/version.h" @ONLY)

add_executable(artimate
  main.cpp
  cli.cpp
  ema_commands.cpp
  example_commands.cpp
  compile_commands.cpp
  audit_commands.cpp
  physics_commands.cpp
  mesh_commands.cpp
  render_commands.cpp
  web_commands.cpp)
target_include_directories(artimate PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/generated")
target_link_libraries(artimate PRIVATE
  artimate::ema
  artimate::pipeline
  artimate::viz
  artimate::web
  CLI11::CLI11
  nlohmann_json::nlohmann_json)
target_compile_features(artimate PRIVATE cxx_std_17)
artimate_warnings(artimate)
install(TARGETS artimate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
