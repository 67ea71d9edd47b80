// libFuzzer target: a bundle's manifest.json (pipeline/manifest.h, nlohmann::json): syntax
// and every member's type must end in FormatError, never in a JSON library exception.
#include "fuzz/fuzz_common.h"
#include "pipeline/manifest.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace artimate;
  fuzz::expect_project_errors_only(
      [&] { (void)pipeline::parse_manifest(fuzz::as_bytes(data, size), "manifest.json"); });
  return 0;
}
