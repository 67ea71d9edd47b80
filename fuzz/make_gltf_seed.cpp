// Writes the seed corpus of fuzz_gltf_read into <out>/gltf_read/: a small skinned, animated
// model built in code (a one-bone box with a jaw-bound and a static part, two frames) and
// written by rig::gltf_binary(). Run by the `fuzz_gltf_seed` CTest fixture.
#include "rig/gltf.h"

#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

namespace {

using namespace artimate;

mesh::SurfaceMesh box(const std::string& name, double x0, double z0) {
  mesh::SurfaceMesh m;
  m.name = name;
  m.vertices.resize(8, 3);
  for (int i = 0; i < 8; ++i) {
    m.vertices.row(i) << x0 + 0.01 * (i & 1), 0.01 * ((i >> 1) & 1), z0 + 0.01 * ((i >> 2) & 1);
  }
  m.faces.resize(12, 3);
  m.faces << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, //
      2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
  return m;
}

rig::SkinnedModel seed_model() {
  rig::SkinnedModel m;
  m.name = "seed";
  rig::Armature& a = m.armature;
  a.root_node = "Root";
  a.is_root_fixed = true;
  rig::Bone b;
  b.name = "Tip";
  b.head_node = "Root";
  b.head = Eigen::Vector3d(0, 0.005, 0.005);
  b.tail = Eigen::Vector3d(0.01, 0.005, 0.005);
  b.length = 0.01;
  b.rest_rotation << 0, 1, 0, -1, 0, 0, 0, 0, 1; // y along +x, x along −y, z up
  a.root_position = b.head;
  a.bones.push_back(b);
  m.parts = {box("tongue", 0.0, 0.0), box("jaw", 0.0, -0.02), box("palate", 0.0, 0.02)};
  rig::SkinWeights w;
  w.num_bones = 1;
  w.vertices.resize(8);
  for (int i = 0; i < 8; ++i) {
    w.vertices[static_cast<std::size_t>(i)].weight[0] = 1.0;
  }
  m.weights.emplace_back(w);
  m.weights.emplace_back(rig::jaw_weights(8, a));
  m.weights.emplace_back(std::nullopt);
  m.jaw_joint_head = Eigen::Vector3d(0.01, 0, -0.02);
  m.animation.frame_rate_hz = 100.0;
  m.animation.frames.push_back(rig::rest_pose(a));
  rig::Pose p = rig::rest_pose(a);
  p.bones[0].rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())) *
                        p.bones[0].rotation;
  p.bones[0].stretch = 1.2;
  p.bones[0].lateral_scale = 1.0 / std::sqrt(1.2);
  p.jaw.rotation = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  m.animation.frames.push_back(p);
  return m;
}

} // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_gltf_seed CORPUS_DIR\n";
    return 2;
  }
  try {
    const std::filesystem::path dir = std::filesystem::path(argv[1]) / "gltf_read";
    std::filesystem::create_directories(dir);
    const std::string bytes = rig::gltf_binary(seed_model());
    std::ofstream out(dir / "seed.glb", std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return out ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "make_gltf_seed: " << e.what() << "\n";
    return 1;
  }
}
