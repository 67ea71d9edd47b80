// libFuzzer target: the seeds CSV of a model (rig/seeds.h).
#include "fuzz/fuzz_common.h"
#include "rig/seeds.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace artimate;
  fuzz::expect_project_errors_only([&] {
    const auto entries = rig::parse_seeds_csv(fuzz::as_bytes(data, size), "fuzz.csv");
    (void)rig::seed_landmarks(entries);
  });
  return 0;
}
