artimate_add_library(pipeline
  SOURCES bundle.cpp bundle_read.cpp manifest.cpp compile.cpp config.cpp example.cpp frames.cpp reports.cpp tongue_tets.cpp contact.cpp audit.cpp physics.cpp
    mri_import.cpp render.cpp
  DEPS artimate::core artimate::ema artimate::mesh artimate::model artimate::rig artimate::ik
       artimate::compare artimate::physics artimate::synth artimate::viz nlohmann_json::nlohmann_json
  PRIVATE_DEPS PkgConfig::TOMLPLUSPLUS)
