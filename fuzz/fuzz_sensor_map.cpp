// libFuzzer target: the sensor-map CSV and the channel-names file of ema/channel_map.h (the
// first byte picks which).
#include "ema/channel_map.h"
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace artimate;
  if (size == 0) {
    return 0;
  }
  const std::string_view bytes = fuzz::as_bytes(data + 1, size - 1);
  fuzz::expect_project_errors_only([&] {
    if (data[0] % 2 == 0) {
      (void)ema::parse_sensor_map_csv(bytes, "fuzz.csv");
    } else {
      (void)ema::parse_names_file(bytes, "fuzz.txt");
    }
  });
  return 0;
}
