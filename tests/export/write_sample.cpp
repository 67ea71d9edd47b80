// Test tool for the external-program checks of the COLLADA/glTF writers (tests/export/):
//
//   export_write_sample write DIR
//       writes DIR/<sample>.dae, DIR/<sample>.glb and DIR/<sample>.expect.json (the joint
//       names, the mesh vertex counts, the frame rate and the frames to check) for the
//       samples "tube" and "default" (tests/export/sample_models.h);
//   export_write_sample compare SAMPLE FORMAT POSED.json [TOLERANCE_M]
//       compares the posed vertices another program wrote (tests/export/blender_roundtrip.py:
//       {"frames": {"<k>": {"<mesh>": [[x, y, z], ...]}}}, that program's world frame) with
//       Artimate's own linear blend skinning (rig/skinning.h) of frame k; FORMAT dae or glb
//       says which frame convention the importer used. Default tolerance 1e-5 m (0.01 mm).
//   export_write_sample expect-file MODEL.dae|glb EXPECT.json
//       the same expectations as `write` for any exported file (e.g. what `artimate compile`
//       wrote), read from the file itself; frames: the first, the middle and the last;
//   export_write_sample compare-file MODEL.dae|glb POSED.json [TOLERANCE_M]
//       like compare, but against the skinning the format defines evaluated on the file's
//       own data (export/file_skinning.h) — for files whose model the tool cannot rebuild.
//
// Exit 0 on success, 1 on a mismatch or error (message on stderr).

#include "export/file_skinning.h"
#include "export/sample_models.h"

#include "core/file_io.h"
#include "rig/collada.h"
#include "rig/gltf.h"
#include "rig/skinning.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <exception>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <string>

namespace {

using artimate::rig::SkinnedModel;

SkinnedModel sample(const std::string& name) {
  if (name == "tube") {
    return artimate::test::tube_sample();
  }
  if (name == "default") {
    return artimate::test::default_sample();
  }
  if (name == "tube_vc") {
    return artimate::test::with_volume_correction(artimate::test::tube_sample(), 0);
  }
  if (name == "default_vc") {
    return artimate::test::with_volume_correction(artimate::test::default_sample(), 0);
  }
  throw std::runtime_error("unknown sample '" + name +
                           "' (expected tube, default, tube_vc or default_vc)");
}

int write(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  for (const std::string name : {"tube", "default", "tube_vc", "default_vc"}) {
    const SkinnedModel m = sample(name);
    artimate::rig::write_collada(m, dir / (name + ".dae"));
    artimate::rig::write_gltf(m, dir / (name + ".glb"));
    nlohmann::json expect;
    expect["bones"] = nlohmann::json::array();
    for (const artimate::rig::ExportJoint& j : artimate::rig::export_joints(m.armature)) {
      expect["bones"].push_back(j.name);
    }
    expect["meshes"] = nlohmann::json::object();
    for (const artimate::mesh::SurfaceMesh& p : m.parts) {
      expect["meshes"][p.name] = p.num_vertices();
    }
    expect["fps"] = m.animation.frame_rate_hz;
    expect["frames"] = nlohmann::json::array();
    for (std::size_t k = 0; k < m.animation.frames.size(); ++k) {
      expect["frames"].push_back(k);
    }
    artimate::write_file_atomic(dir / (name + ".expect.json"), expect.dump(2) + "\n");
  }
  return 0;
}

// Blender's glTF importer maps glTF (X, Y, Z) to its (X, −Z, Y); COLLADA is read as written.
Eigen::Matrix3d blender_from_gltf() {
  Eigen::Matrix3d b;
  b << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  return b;
}

// Posed vertices per mesh name at keyframe k, in the importer's frame.
using Expected = std::function<std::map<std::string, Eigen::MatrixX3d>(std::size_t k)>;

int compare_posed(const Expected& expected, std::size_t num_frames,
                  const std::filesystem::path& posed, double tolerance) {
  const nlohmann::json j = nlohmann::json::parse(artimate::read_file(posed));
  const nlohmann::json& frames = j.at("frames");
  if (frames.empty()) {
    throw std::runtime_error(posed.string() + ": no frames");
  }
  double worst = 0.0;
  bool ok = true;
  for (auto it = frames.begin(); it != frames.end(); ++it) {
    const std::size_t k = std::stoul(it.key());
    if (k >= num_frames) {
      throw std::runtime_error(posed.string() + ": frame " + it.key() + " is not in the model");
    }
    for (const auto& [name, want] : expected(k)) {
      if (!it.value().contains(name)) {
        std::cerr << "frame " << k << ": mesh '" << name << "' missing\n";
        ok = false;
        continue;
      }
      const nlohmann::json& got = it.value().at(name);
      if (static_cast<Eigen::Index>(got.size()) != want.rows()) {
        std::cerr << "frame " << k << ": mesh '" << name << "' has " << got.size()
                  << " vertices, expected " << want.rows() << "\n";
        ok = false;
        continue;
      }
      double part_worst = 0.0;
      Eigen::Index at = 0;
      for (Eigen::Index v = 0; v < want.rows(); ++v) {
        const Eigen::Vector3d g(got[v].at(0).get<double>(), got[v].at(1).get<double>(),
                                got[v].at(2).get<double>());
        const double d = (g - want.row(v).transpose()).norm();
        if (d > part_worst) {
          part_worst = d;
          at = v;
        }
      }
      std::cout << "frame " << k << " " << name << ": max deviation " << part_worst * 1e3
                << " mm (vertex " << at << ")\n";
      worst = std::max(worst, part_worst);
      ok = ok && part_worst <= tolerance;
    }
  }
  std::cout << "largest deviation " << worst * 1e3 << " mm, tolerance " << tolerance * 1e3
            << " mm\n";
  if (!ok) {
    std::cerr << "MISMATCH: posed vertices differ from Artimate's skinning\n";
    return 1;
  }
  return 0;
}

int compare(const std::string& name, const std::string& format, const std::filesystem::path& posed,
            double tolerance) {
  if (format != "dae" && format != "glb") {
    throw std::runtime_error("unknown format '" + format + "' (expected dae or glb)");
  }
  const SkinnedModel m = sample(name);
  const Eigen::Matrix3d to_importer =
      format == "glb" ? Eigen::Matrix3d(blender_from_gltf() * artimate::rig::gltf_from_model())
                      : Eigen::Matrix3d::Identity();
  const Expected expected = [&](std::size_t k) {
    std::map<std::string, Eigen::MatrixX3d> out;
    for (std::size_t p = 0; p < m.parts.size(); ++p) {
      Eigen::MatrixX3d v = m.parts[p].vertices;
      // glTF morphs before skinning; COLLADA carries no morph target (written uncorrected).
      for (const SkinnedModel::MorphTarget& t : m.morph_targets) {
        if (format == "glb" && t.part == static_cast<int>(p)) {
          v += t.weights[k] * t.displacements;
        }
      }
      if (m.weights[p]) {
        v = artimate::rig::skin_vertices(v, *m.weights[p], m.armature, m.animation.frames[k]);
      }
      out[m.parts[p].name] = v * to_importer.transpose();
    }
    return out;
  };
  return compare_posed(expected, m.animation.frames.size(), posed, tolerance);
}

// The file parsed by the independent readers of export/file_skinning.h.
struct ParsedFile {
  std::unique_ptr<artimate::test::Dae> dae;
  tinygltf::Model glb;
  artimate::test::FileSummary summary;

  explicit ParsedFile(const std::filesystem::path& file) {
    const std::string ext = artimate::lower_extension(file);
    if (ext == "dae") {
      dae = std::make_unique<artimate::test::Dae>(artimate::read_file(file));
      summary = artimate::test::summarize(*dae);
    } else if (ext == "glb") {
      glb = artimate::test::load_glb(artimate::read_file(file));
      summary = artimate::test::summarize(glb);
    } else {
      throw std::runtime_error(file.string() + ": expected a .dae or .glb file");
    }
  }
};

int expect_file(const std::filesystem::path& file, const std::filesystem::path& out) {
  const ParsedFile f(file);
  const std::vector<double>& t = f.summary.times;
  if (t.size() < 2 || !(t.back() > t.front())) {
    throw std::runtime_error(file.string() + ": needs at least two keyframes");
  }
  // The frame rate from the keyframe times (float32 in glTF): rounded when it is whole.
  double fps = double(t.size() - 1) / (t.back() - t.front());
  if (std::abs(fps - std::round(fps)) < 1e-3 * fps) {
    fps = std::round(fps);
  }
  nlohmann::json expect;
  expect["bones"] = f.summary.joints;
  expect["meshes"] = nlohmann::json::object();
  for (const auto& [name, count] : f.summary.meshes) {
    expect["meshes"][name] = count;
  }
  expect["fps"] = fps;
  expect["frames"] = {0, (t.size() - 1) / 2, t.size() - 1};
  artimate::write_file_atomic(out, expect.dump(2) + "\n");
  return 0;
}

int compare_file(const std::filesystem::path& file, const std::filesystem::path& posed,
                 double tolerance) {
  ParsedFile f(file);
  const Expected expected = [&](std::size_t k) {
    std::map<std::string, Eigen::MatrixX3d> out;
    for (const auto& [name, count] : f.summary.meshes) {
      if (f.dae) {
        out[name] = artimate::test::dae_posed(*f.dae, name, k);
      } else {
        out[name] = artimate::test::glb_posed(f.glb, artimate::test::node_named(f.glb, name), k) *
                    blender_from_gltf().transpose();
      }
    }
    return out;
  };
  return compare_posed(expected, f.summary.times.size(), posed, tolerance);
}

} // namespace

int main(int argc, char** argv) {
  try {
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "write" && argc == 3) {
      return write(argv[2]);
    }
    if (mode == "compare" && (argc == 5 || argc == 6)) {
      return compare(argv[2], argv[3], argv[4], argc == 6 ? std::stod(argv[5]) : 1e-5);
    }
    if (mode == "expect-file" && argc == 4) {
      return expect_file(argv[2], argv[3]);
    }
    if (mode == "compare-file" && (argc == 4 || argc == 5)) {
      return compare_file(argv[2], argv[3], argc == 5 ? std::stod(argv[4]) : 1e-5);
    }
    std::cerr << "usage: export_write_sample write DIR\n"
                 "       export_write_sample compare tube|default dae|glb POSED.json [TOL_M]\n"
                 "       export_write_sample expect-file MODEL EXPECT.json\n"
                 "       export_write_sample compare-file MODEL POSED.json [TOL_M]\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "export_write_sample: error: " << e.what() << "\n";
    return 1;
  }
}
