// libFuzzer target: landmark-pair CSV (mesh/landmarks.h), then the fit when it parses.
#include "fuzz/fuzz_common.h"
#include "mesh/landmarks.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace artimate;
  fuzz::expect_project_errors_only([&] {
    const auto pairs = mesh::parse_landmark_pairs_csv(fuzz::as_bytes(data, size), "fuzz.csv");
    if (pairs.size() >= 3) {
      (void)mesh::fit_landmark_pairs(pairs);
    }
  });
  return 0;
}
