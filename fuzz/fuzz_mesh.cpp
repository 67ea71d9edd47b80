// libFuzzer target: one mesh reader of mesh/io.h, chosen at compile time by
// ARTIMATE_FUZZ_MESH_FORMAT (obj, off, ply, stl, vtk, vtp); the bytes go through
// read_mesh_bytes() (format forced, unit given so no inference warning is needed), and a
// successful read is written back in the same format and must read again.
#include "core/limits.h"
#include "fuzz/fuzz_common.h"
#include "mesh/io.h"

#include <cstdlib>
#include <string>

#ifndef ARTIMATE_FUZZ_MESH_FORMAT
#error "define ARTIMATE_FUZZ_MESH_FORMAT (obj, off, ply, stl, vtk or vtp)"
#endif

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // Below libFuzzer's 2 GB malloc limit, so that a declared size over it is refused by the
  // reader's check, as it would be by the default limit on a small machine.
  artimate::set_memory_limit_bytes(256ull << 20);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace artimate;
  const mesh::MeshFormat format = mesh::MeshFormat::ARTIMATE_FUZZ_MESH_FORMAT;
  const std::filesystem::path file = "fuzz." + mesh::to_string(format);
  fuzz::expect_project_errors_only([&] {
    mesh::ReadMeshOptions options;
    options.format = format;
    // Half the inputs infer the unit from the bounding box, half read metres.
    if (size % 2 == 0) {
      options.unit = LengthUnit::metre;
    }
    const mesh::ReadMeshResult r = mesh::read_mesh_bytes(fuzz::as_bytes(data, size), file, options);
    mesh::WriteMeshOptions w;
    w.format = format;
    w.encoding = size % 3 == 0 ? mesh::MeshEncoding::ascii : mesh::MeshEncoding::binary;
    const std::string again = mesh::write_mesh_bytes(r.mesh, format, w);
    mesh::ReadMeshOptions back;
    back.format = format;
    back.unit = LengthUnit::metre;
    back.weld = false;
    const mesh::ReadMeshResult r2 = mesh::read_mesh_bytes(again, file, back);
    if (r2.mesh.num_faces() != r.mesh.num_faces()) {
      std::abort(); // the writer lost or invented faces
    }
  });
  return 0;
}
