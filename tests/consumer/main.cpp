// artimate_consumer EMA_FILE OUT_DIR: reads an EMA recording with the installed library and
// compiles the embedded default model into OUT_DIR/default/ — what a program outside the
// source tree sees of Artimate through find_package(Artimate).
#include "ema/read.h"
#include "ema/recording.h"
#include "pipeline/compile.h"

#include <exception>
#include <iostream>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: artimate_consumer EMA_FILE OUT_DIR\n";
    return 2;
  }
  try {
    const artimate::ema::Recording recording = artimate::ema::read_recording(argv[1]);
    std::cout << argv[1] << ": " << recording.num_channels() << " channels, "
              << recording.num_frames() << " frames at " << recording.sample_rate_hz() << " Hz\n";
    const artimate::pipeline::CompileResult result = artimate::pipeline::compile_default(argv[2]);
    std::cout << "compiled the default into " << result.bundle_dir.string() << ": "
              << result.files.size() << " files\n";
    for (const auto& file : result.files) {
      std::cout << "  " << file << '\n';
    }
  } catch (const std::exception& e) {
    std::cerr << "artimate_consumer: error: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
