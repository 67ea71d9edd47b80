// libFuzzer target: the size fields of an MRI volume header (mesh/volume_header.h), chosen at
// compile time by ARTIMATE_FUZZ_VOLUME_FORMAT (nifti, metaimage, nrrd), and the checks of the
// declared size against the bytes that follow the header and the memory limit. Voxel data
// is never read or allocated here: the checks are what keeps VTK from allocating it.
#include "core/limits.h"
#include "fuzz/fuzz_common.h"
#include "mesh/volume_header.h"

#include <cstdlib>

#ifndef ARTIMATE_FUZZ_VOLUME_FORMAT
#error "define ARTIMATE_FUZZ_VOLUME_FORMAT (nifti, metaimage or nrrd)"
#endif

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  artimate::set_memory_limit_bytes(256ull << 20); // as a small machine would have
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace artimate;
  const mesh::VolumeFormat format = mesh::VolumeFormat::ARTIMATE_FUZZ_VOLUME_FORMAT;
  fuzz::expect_project_errors_only([&] {
    const mesh::VolumeHeader h =
        mesh::parse_volume_header(fuzz::as_bytes(data, size), "fuzz.volume", format);
    const std::uint64_t available = h.data_offset < size ? size - h.data_offset : 0;
    mesh::require_volume_fits(h, "fuzz.volume", h.data_file ? std::nullopt
                                                            : std::optional<std::uint64_t>(available));
    // Past the checks, what the header declares fits the limit: the product is bounded.
    if (h.num_values > memory_limit_bytes()) {
      std::abort();
    }
  });
  return 0;
}
