// Writes the seed corpora of the reader fuzzers of issue 17 into <out>/<target>/:
//   make_reader_seeds OUT SOURCE_DIR SHARED_DATA
// Meshes: the shared ArtiSynth tongue (read in place from SHARED_DATA, converted by
// Artimate's writers in every format and encoding) and a tetrahedron built here; volume
// headers built here (NIfTI-1/2 with 4×4×4 voxels, NRRD, MetaImage); the repository's own
// armatures, seeds and configuration; a manifest and sensor maps written here. The shared
// folders themselves are passed to the fuzzers as read-only seed folders as well (see
// fuzz/CMakeLists.txt). Run by the `fuzz_reader_seeds` CTest fixture.
#include "core/file_io.h"
#include "mesh/io.h"

#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

namespace {

namespace fs = std::filesystem;
using namespace artimate;

void put(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
}

void copy_if(const fs::path& from, const fs::path& dir) {
  std::error_code ec;
  if (fs::is_regular_file(from, ec)) {
    fs::create_directories(dir);
    fs::copy_file(from, dir / from.filename(), fs::copy_options::overwrite_existing);
  }
}

mesh::SurfaceMesh tetrahedron() {
  mesh::SurfaceMesh m;
  m.name = "tet";
  m.vertices.resize(4, 3);
  m.vertices << 0, 0, 0, 0.01, 0, 0, 0, 0.01, 0, 0, 0, 0.01;
  m.faces.resize(4, 3);
  m.faces << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  return m;
}

void mesh_seeds(const fs::path& out, const fs::path& shared) {
  std::vector<mesh::SurfaceMesh> meshes = {tetrahedron()};
  const fs::path tongue = shared / "models/artisynth/badintongue.obj";
  std::error_code ec;
  if (fs::is_regular_file(tongue, ec)) {
    meshes.push_back(mesh::read_mesh(tongue).mesh);
  }
  for (const mesh::MeshFormat f : {mesh::MeshFormat::obj, mesh::MeshFormat::off, mesh::MeshFormat::ply,
                                   mesh::MeshFormat::stl, mesh::MeshFormat::vtk, mesh::MeshFormat::vtp}) {
    const fs::path dir = out / ("mesh_" + mesh::to_string(f));
    for (std::size_t i = 0; i < meshes.size(); ++i) {
      for (const mesh::MeshEncoding e : {mesh::MeshEncoding::ascii, mesh::MeshEncoding::binary}) {
        mesh::WriteMeshOptions w;
        w.format = f;
        w.encoding = e;
        w.unit = i == 0 ? LengthUnit::metre : LengthUnit::millimetre;
        const std::string name = std::to_string(i) + (e == mesh::MeshEncoding::ascii ? "-ascii." : "-binary.") +
                                 mesh::to_string(f);
        put(dir, name, mesh::write_mesh_bytes(meshes[i], f, w));
      }
    }
  }
  // Legacy VTK 4.2 layout (per cell a count, then ids) and a triangle strip.
  put(out / "mesh_vtk", "strip-4.2.vtk",
      "# vtk DataFile Version 4.2\nstrip\nASCII\nDATASET POLYDATA\nPOINTS 4 float\n"
      "0 0 0 1 0 0 0 1 0 1 1 0\nTRIANGLE_STRIPS 1 5\n4 0 1 2 3\nPOLYGONS 1 4\n3 0 1 2\n"
      "POINT_DATA 4\n");
}

template <class T>
void poke(std::string& b, std::size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof(T));
}

void volume_seeds(const fs::path& out) {
  // NIfTI-1 single file, uint8 4×4×4, 1 mm, sform.
  std::string n1(352, '\0');
  poke<std::int32_t>(n1, 0, 348);
  const std::int16_t dims[8] = {3, 4, 4, 4, 1, 1, 1, 1};
  std::memcpy(n1.data() + 40, dims, sizeof dims);
  poke<std::int16_t>(n1, 70, 2);
  poke<std::int16_t>(n1, 72, 8);
  const float pixdim[8] = {1, 1, 1, 1, 1, 1, 1, 1};
  std::memcpy(n1.data() + 76, pixdim, sizeof pixdim);
  poke<float>(n1, 108, 352.0f);
  n1[123] = 2;
  poke<std::int16_t>(n1, 254, 1);
  std::memcpy(n1.data() + 344, "n+1\0", 4);
  put(out / "nifti", "uint8.nii", n1 + std::string(64, '\1'));
  std::string pair = n1.substr(0, 348);
  std::memcpy(pair.data() + 344, "ni1\0", 4);
  put(out / "nifti", "pair.hdr", pair);
  // NIfTI-2, int16 4×4×2.
  std::string n2(544, '\0');
  poke<std::int32_t>(n2, 0, 540);
  std::memcpy(n2.data() + 4, "n+2\0\r\n\032\n", 8);
  poke<std::int16_t>(n2, 12, 4);
  poke<std::int16_t>(n2, 14, 16);
  const std::int64_t dims2[8] = {3, 4, 4, 2, 1, 1, 1, 1};
  std::memcpy(n2.data() + 16, dims2, sizeof dims2);
  poke<std::int64_t>(n2, 168, 544);
  put(out / "nifti", "int16.nii", n2 + std::string(64, '\2'));

  put(out / "nrrd", "raw.nrrd",
      "NRRD0004\n# seed\ntype: unsigned char\ndimension: 3\nsizes: 4 4 4\nspacings: 1 1 1.5\n"
      "encoding: raw\nendian: little\nkey:=value\n\n" + std::string(64, '\1'));
  put(out / "nrrd", "ascii.nrrd",
      "NRRD0004\ntype: short\ndimension: 2\nsizes: 2 3\nencoding: ascii\n\n1 2 3 4 5 6\n");
  put(out / "nrrd", "detached.nhdr",
      "NRRD0005\ntype: float\ndimension: 3\nsizes: 8 8 8\nencoding: gzip\ndata file: detached.raw.gz\n");

  put(out / "metaimage", "local.mha",
      "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
      "Offset = -2 -2 -2\nElementSpacing = 1 1 1\nTransformMatrix = 1 0 0 0 1 0 0 0 1\n"
      "DimSize = 4 4 4\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n" + std::string(64, '\1'));
  put(out / "metaimage", "channels.mha",
      "NDims = 2\nDimSize = 3 2\nElementNumberOfChannels = 2\nElementType = MET_FLOAT\n"
      "CompressedData = False\nElementDataFile = LOCAL\n" + std::string(48, '\0'));
}

void text_seeds(const fs::path& out, const fs::path& source) {
  copy_if(source / "data/default_armature.dot", out / "armature");
  copy_if(source / "tests/data/artisynth/armature.dot", out / "armature");
  put(out / "armature", "tiny.dot", "digraph t { r [fixed=true]; a [attach=jaw]; r -> a; a -> b; }\n");

  copy_if(source / "tests/data/artisynth/seeds.csv", out / "seeds_csv");
  put(out / "seeds_csv", "mm.csv", "# unit: mm\nname,x,y,z,role\nroot,0,0,0,tongue\ntip,10,0,5,tongue\njaw,5,0,-10,jaw\n");

  put(out / "sensor_map", "map.csv", std::string(1, '\0') +
      "channel,sensor_notes,sensor_location\n1,,Right ear\n2,,Left ear\n3,,Tongue back\n5,,Tongue tip\n");
  put(out / "sensor_map", "names.txt", std::string(1, '\1') + "1 tongue_tip\n2 tongue_mid\n3 ul\n");
  put(out / "sensor_map", "plain.txt", std::string(1, '\1') + "tt\ntm\ntb\n");

  copy_if(source / "tests/data/artisynth/artimate.toml.in", out / "config");
  put(out / "config", "small.toml",
      "name = \"s\"\n[model]\nunit = \"mm\"\nseeds = \"seeds.csv\"\narmature = \"a.dot\"\n"
      "[[model.parts]]\nname = \"tongue\"\nfile = \"t.obj\"\nbinding = \"skinned\"\n"
      "[ema]\nfile = \"r.pos\"\nformat = \"ag501\"\nreference_coils = [\"a\", \"b\", \"c\"]\n"
      "[ik]\n[output]\nskinning = \"lbs\"\nvtk = false\n");

  put(out / "manifest", "v2.json", R"({"format": "artimate-bundle", "format_version": 2, "name": "default",
 "units": {"length": "m", "time": "s"}, "frame_rate_hz": 100.0, "num_frames": 40, "start_time_s": 0.0,
 "skinning": {"virtual_coils": "dqs"},
 "parts": [{"name": "tongue", "binding": "skinned", "vertices": 8, "faces": 12, "tongue": true},
           {"name": "mandible", "binding": "jaw"}, {"name": "maxilla", "binding": "fixed"}],
 "coils": [{"coil": "tt", "role": "tongue", "node": "tip", "seed_m": [0.01, 0.0, 0.02]},
           {"coil": "ref", "role": "reference"}],
 "tongue": {"part": "tongue", "midsagittal_plane": {"point_m": [0, 0, 0], "normal": [0, 1, 0]},
            "plane_fit_rms_mm": 0.1, "long_axis": [1, 0, 0]},
 "files": ["manifest.json", "model.glb"]})");
  put(out / "manifest", "v1.json",
      R"({"format":"artimate-bundle","format_version":1,"units":{"length":"m","time":"s"},"frame_rate_hz":200})");
}

} // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: make_reader_seeds OUT SOURCE_DIR SHARED_DATA\n";
    return 2;
  }
  try {
    const fs::path out = argv[1];
    mesh_seeds(out, argv[3]);
    volume_seeds(out);
    text_seeds(out, argv[2]);
  } catch (const std::exception& e) {
    std::cerr << "make_reader_seeds: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
