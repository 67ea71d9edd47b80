// libFuzzer target: the glTF reader of rig/gltf_read.h (GLB container, JSON, accessors,
// Artimate's extras, animation); a successful read is written back with rig::gltf_binary()
// and must read again.
#include "fuzz/fuzz_common.h"
#include "rig/gltf.h"
#include "rig/gltf_read.h"

#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace artimate;
  const std::string_view bytes = fuzz::as_bytes(data, size);
  const std::filesystem::path file = "fuzz.glb";
  fuzz::expect_project_errors_only([&] {
    const rig::SkinnedModel m = rig::read_gltf_binary(bytes, file);
    // The reader checked the model (require_valid_model), so writing it must work and the
    // result must read back.
    const std::string again = rig::gltf_binary(m);
    const rig::SkinnedModel r = rig::read_gltf_binary(again, "again.glb");
    if (r.parts.size() != m.parts.size() || r.armature.bones.size() != m.armature.bones.size() ||
        r.animation.frames.size() != m.animation.frames.size()) {
      std::abort();
    }
  });
  return 0;
}
