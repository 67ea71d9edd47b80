// libFuzzer target: the TOML configuration (pipeline/config.h, toml++); a configuration
// that parses is written back with to_toml() and must parse again.
#include "fuzz/fuzz_common.h"
#include "pipeline/config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace artimate;
  fuzz::expect_project_errors_only([&] {
    const pipeline::Config c = pipeline::parse_config(fuzz::as_bytes(data, size), "/fuzz/in.toml");
    const std::string again = pipeline::to_toml(c, "/fuzz");
    (void)pipeline::parse_config(again, "/fuzz/again.toml");
  });
  return 0;
}
