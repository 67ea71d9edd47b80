// glTF reader: what rig/gltf.cpp writes reads back as the same SkinnedModel within float32
// precision (vertices bit-exactly as float32, armature exactly, poses and weights to float32
// rounding), so that skinning the model read back reproduces the original's LBS; damaged,
// foreign and incomplete files are FormatErrors naming the file and what is missing.

#include "export/sample_models.h"
#include "helpers.h"

#include "core/error.h"
#include "core/file_io.h"
#include "rig/gltf.h"
#include "rig/gltf_read.h"
#include "rig/skinning.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace artimate {
namespace {

using nlohmann::json;
using rig::SkinnedModel;

std::uint32_t u32(const std::string& b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) {
    v = (v << 8) | static_cast<unsigned char>(b[at + std::size_t(i)]);
  }
  return v;
}

void put_u32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) {
    out.push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
  }
}

/// The JSON and BIN chunks of a GLB (decoded independently of the reader).
std::pair<json, std::string> split_glb(const std::string& glb) {
  const std::uint32_t jl = u32(glb, 12);
  json j = json::parse(glb.substr(20, jl));
  const std::size_t at = 20 + jl;
  std::string bin = glb.size() >= at + 8 ? glb.substr(at + 8, u32(glb, at)) : std::string();
  return {j, bin};
}

/// A GLB from a JSON document and a BIN chunk (padded as the spec requires).
std::string make_glb(const json& j, const std::string& bin) {
  std::string text = j.dump();
  while (text.size() % 4 != 0) {
    text.push_back(' ');
  }
  std::string b = bin;
  while (b.size() % 4 != 0) {
    b.push_back('\0');
  }
  std::string out = "glTF";
  put_u32(out, 2);
  put_u32(out, static_cast<std::uint32_t>(12 + 8 + text.size() + (b.empty() ? 0 : 8 + b.size())));
  put_u32(out, static_cast<std::uint32_t>(text.size()));
  put_u32(out, 0x4E4F534Au);
  out += text;
  if (!b.empty()) {
    put_u32(out, static_cast<std::uint32_t>(b.size()));
    put_u32(out, 0x004E4942u);
    out += b;
  }
  return out;
}

std::string with_json_edit(const std::string& glb, const std::function<void(json&)>& edit) {
  auto [j, bin] = split_glb(glb);
  edit(j);
  return make_glb(j, bin);
}

void expect_same_armature(const rig::Armature& a, const rig::Armature& b) {
  EXPECT_EQ(a.root_node, b.root_node);
  EXPECT_EQ(a.root_position, b.root_position);
  EXPECT_EQ(a.is_root_fixed, b.is_root_fixed);
  EXPECT_EQ(a.is_root_jaw_attached, b.is_root_jaw_attached);
  ASSERT_EQ(a.bones.size(), b.bones.size());
  for (std::size_t i = 0; i < a.bones.size(); ++i) {
    const rig::Bone& x = a.bones[i];
    const rig::Bone& y = b.bones[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.head_node, y.head_node);
    EXPECT_EQ(x.parent, y.parent);
    EXPECT_EQ(x.head, y.head) << x.name; // double precision survives JSON exactly
    EXPECT_EQ(x.tail, y.tail) << x.name;
    EXPECT_EQ(x.length, y.length) << x.name;
    EXPECT_EQ(x.rest_rotation, y.rest_rotation) << x.name;
    EXPECT_EQ(x.is_fixed, y.is_fixed);
    EXPECT_EQ(x.is_jaw_attached, y.is_jaw_attached);
  }
}

/// Everything the round trip must preserve, at the precision the file stores.
void expect_round_trip(const SkinnedModel& m, const SkinnedModel& r) {
  EXPECT_EQ(r.name, m.name);
  expect_same_armature(m.armature, r.armature);
  EXPECT_EQ(r.jaw_joint_head, m.jaw_joint_head);
  EXPECT_EQ(r.animation.frame_rate_hz, m.animation.frame_rate_hz);
  EXPECT_EQ(r.animation.start_time_s, m.animation.start_time_s);
  ASSERT_EQ(r.parts.size(), m.parts.size());
  ASSERT_EQ(r.weights.size(), m.weights.size());
  for (std::size_t p = 0; p < m.parts.size(); ++p) {
    const mesh::SurfaceMesh& a = m.parts[p];
    const mesh::SurfaceMesh& b = r.parts[p];
    EXPECT_EQ(b.name, a.name);
    ASSERT_EQ(b.vertices.rows(), a.vertices.rows());
    EXPECT_EQ(b.faces, a.faces) << a.name;
    // The frame change is a permutation, so every coordinate is the float32 rounding of the
    // original, exactly.
    for (Eigen::Index v = 0; v < a.vertices.rows(); ++v) {
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(b.vertices(v, c), double(static_cast<float>(a.vertices(v, c))))
            << a.name << " vertex " << v;
      }
    }
    ASSERT_EQ(r.weights[p].has_value(), m.weights[p].has_value()) << a.name;
    if (!m.weights[p]) {
      continue;
    }
    const rig::SkinWeights& wa = *m.weights[p];
    const rig::SkinWeights& wb = *r.weights[p];
    EXPECT_EQ(wb.num_bones, wa.num_bones);
    ASSERT_EQ(wb.vertices.size(), wa.vertices.size());
    const Eigen::MatrixXd da = wa.dense();
    const Eigen::MatrixXd db = wb.dense();
    EXPECT_LE((da - db).cwiseAbs().maxCoeff(), 2e-7) << a.name;
    for (const rig::VertexInfluences& vi : wb.vertices) {
      double sum = 0.0;
      for (int k = 0; k < rig::kMaxInfluences; ++k) {
        sum += vi.weight[k];
        if (k > 0) {
          EXPECT_GE(vi.weight[k - 1], vi.weight[k]);
        }
        if (vi.weight[k] == 0.0) {
          EXPECT_EQ(vi.index[k], 0);
        }
      }
      EXPECT_NEAR(sum, 1.0, 1e-15);
    }
  }
  ASSERT_EQ(r.animation.frames.size(), m.animation.frames.size());
  for (std::size_t k = 0; k < m.animation.frames.size(); ++k) {
    const rig::Pose& a = m.animation.frames[k];
    const rig::Pose& b = r.animation.frames[k];
    ASSERT_EQ(b.bones.size(), a.bones.size());
    for (std::size_t i = 0; i < a.bones.size(); ++i) {
      EXPECT_LE((a.bones[i].head - b.bones[i].head).norm(), 1e-8) << "frame " << k << " bone " << i;
      EXPECT_LE(a.bones[i].rotation.angularDistance(b.bones[i].rotation), 1e-6);
      EXPECT_NEAR(a.bones[i].stretch, b.bones[i].stretch, 1e-6);
      EXPECT_NEAR(a.bones[i].lateral_scale, b.bones[i].lateral_scale, 1e-6);
    }
    EXPECT_LE((a.jaw.rotation - b.jaw.rotation).cwiseAbs().maxCoeff(), 1e-6) << "frame " << k;
    EXPECT_LE((a.jaw.translation - b.jaw.translation).norm(), 1e-8) << "frame " << k;
    EXPECT_NEAR(a.jaw.scale, b.jaw.scale, 1e-6);
  }
  // What matters downstream: the skinned vertices of every part and frame.
  for (std::size_t p = 0; p < m.parts.size(); ++p) {
    for (std::size_t k = 0; k < m.animation.frames.size(); ++k) {
      const Eigen::MatrixX3d expected =
          m.weights[p] ? rig::skin_vertices(m.parts[p].vertices, *m.weights[p], m.armature,
                                            m.animation.frames[k])
                       : m.parts[p].vertices;
      const Eigen::MatrixX3d got =
          r.weights[p] ? rig::skin_vertices(r.parts[p].vertices, *r.weights[p], r.armature,
                                            r.animation.frames[k])
                       : r.parts[p].vertices;
      EXPECT_LE((expected - got).rowwise().norm().maxCoeff(), 1e-6)
          << m.parts[p].name << " frame " << k;
    }
  }
}

std::string what_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const FormatError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("WRONG TYPE: ") + e.what();
  }
  return "NO ERROR";
}

// ---- round trips ------------------------------------------------------------------------

TEST(GltfReadTest, tube_sample_round_trips_within_float32) {
  const SkinnedModel m = test::tube_sample();
  const SkinnedModel r = rig::read_gltf_binary(rig::gltf_binary(m), "tube.glb");
  expect_round_trip(m, r);
}

TEST(GltfReadTest, default_model_round_trips_through_a_file) {
  const SkinnedModel m = test::default_sample();
  test::ScratchDir dir;
  const auto path = dir.path() / "model.glb";
  rig::write_gltf(m, path);
  const SkinnedModel r = rig::read_gltf(path);
  expect_round_trip(m, r);
}

TEST(GltfReadTest, model_frame_without_y_up_round_trips) {
  const SkinnedModel m = test::tube_sample();
  rig::GltfOptions o;
  o.y_up = false;
  expect_round_trip(m, rig::read_gltf_binary(rig::gltf_binary(m, o), "tube.glb"));
}

TEST(GltfReadTest, static_parts_read_as_nullopt_and_jaw_parts_bound_to_the_jaw) {
  const SkinnedModel m = test::tube_sample();
  const SkinnedModel r = rig::read_gltf_binary(rig::gltf_binary(m), "tube.glb");
  ASSERT_EQ(r.parts.size(), 3u);
  EXPECT_EQ(r.parts[2].name, "palate");
  EXPECT_FALSE(r.weights[2].has_value());
  ASSERT_TRUE(r.weights[1].has_value());
  for (const rig::VertexInfluences& vi : r.weights[1]->vertices) {
    EXPECT_EQ(vi.index[0], rig::jaw_influence(r.armature));
    EXPECT_EQ(vi.weight[0], 1.0);
    EXPECT_EQ(vi.count(), 1);
  }
}

// ---- bad input ---------------------------------------------------------------------------

TEST(GltfReadTest, truncated_files_are_format_errors_naming_the_file) {
  const std::string glb = rig::gltf_binary(test::tube_sample());
  for (std::size_t n : {std::size_t(0), std::size_t(11), std::size_t(12), std::size_t(19),
                        std::size_t(40), glb.size() / 2, glb.size() - 1}) {
    const std::string w = what_of([&] { rig::read_gltf_binary(glb.substr(0, n), "cut.glb"); });
    EXPECT_EQ(w.rfind("cut.glb", 0), 0u) << n << ": " << w;
    EXPECT_NE(w.find("truncated"), std::string::npos) << n << ": " << w;
  }
}

TEST(GltfReadTest, files_that_are_not_ours_are_format_errors) {
  EXPECT_NE(what_of([] { rig::read_gltf_binary("<?xml version=\"1.0\"?><COLLADA/>", "m.glb"); })
                .find("m.glb: byte 0: not a binary glTF file"),
            std::string::npos);
  // A valid glTF 2.0 GLB from someone else (no Artimate extras).
  const json foreign = {{"asset", {{"version", "2.0"}}},
                        {"nodes", json::array({{{"name", "Cube"}}})},
                        {"scenes", json::array({{{"nodes", {0}}}})}};
  const std::string w = what_of([&] { rig::read_gltf_binary(make_glb(foreign, ""), "cube.glb"); });
  EXPECT_EQ(w.rfind("cube.glb: not written by Artimate", 0), 0u) << w;
  // glTF 1.0.
  const json old = {{"asset", {{"version", "1.0"}}}, {"nodes", json::array()}};
  EXPECT_NE(what_of([&] { rig::read_gltf_binary(make_glb(old, ""), "old.glb"); })
                .find("asset.version is '1.0', expected '2.0'"),
            std::string::npos);
  // Not JSON in the JSON chunk.
  std::string broken = rig::gltf_binary(test::tube_sample());
  broken[20] = '#';
  EXPECT_NE(what_of([&] { rig::read_gltf_binary(broken, "b.glb"); }).find("not valid JSON"),
            std::string::npos);
}

TEST(GltfReadTest, a_skinned_part_without_skin_is_a_format_error) {
  const std::string glb = rig::gltf_binary(test::tube_sample());
  const std::string no_skin = with_json_edit(glb, [](json& j) {
    for (json& n : j["nodes"]) {
      n.erase("skin");
    }
  });
  const std::string w = what_of([&] { rig::read_gltf_binary(no_skin, "noskin.glb"); });
  EXPECT_EQ(w.rfind("noskin.glb: ", 0), 0u) << w;
  EXPECT_NE(w.find("part 'tube'"), std::string::npos) << w;
  EXPECT_NE(w.find("has no skin"), std::string::npos) << w;

  const std::string no_weights = with_json_edit(glb, [](json& j) {
    j["meshes"][0]["primitives"][0]["attributes"].erase("WEIGHTS_0");
  });
  EXPECT_NE(what_of([&] { rig::read_gltf_binary(no_weights, "x.glb"); }).find("has no WEIGHTS_0"),
            std::string::npos);
}

/// The POSITION accessor of the first mesh.
int position_of(const json& j) {
  return j["meshes"][0]["primitives"][0]["attributes"]["POSITION"].get<int>();
}

TEST(GltfReadTest, missing_or_inconsistent_pieces_are_named) {
  const std::string glb = rig::gltf_binary(test::tube_sample());
  struct Case {
    std::function<void(json&)> edit;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {[](json& j) { j.erase("animations"); }, "has no 'animations'"},
      {[](json& j) { j["animations"][0]["channels"].erase(0); }, "no translation channel for joint"},
      {[](json& j) { j["nodes"][1]["name"] = "Other"; }, "nodes[1] is named 'Other', expected joint"},
      {[](json& j) { j["accessors"][position_of(j)]["count"] = 100000; }, "do not fit"},
      {[](json& j) {
         j["bufferViews"][j["accessors"][position_of(j)]["bufferView"].get<int>()]["byteLength"] =
             1u << 30;
       },
       "runs past the BIN chunk"},
      {[](json& j) { j["asset"]["extras"]["artimate"]["format_version"] = 7; },
       "format_version is 7"},
      {[](json& j) { j["asset"]["extras"]["artimate"]["bones"][1]["parent"] = 5; },
       "bones[1].parent is 5"},
      {[](json& j) { j["asset"]["extras"]["artimate"]["frame_rate_hz"] = 30.0; },
       "frame time 1 is"},
      {[](json& j) { j["asset"]["extras"]["artimate"]["root"].erase("position"); },
       "extras.artimate.root has no 'position'"},
      {[](json& j) { j["meshes"][0]["primitives"][0]["indices"] = 999; },
       "refers to accessors[999], which does not exist"},
  };
  for (const Case& c : cases) {
    const std::string w = what_of([&] { rig::read_gltf_binary(with_json_edit(glb, c.edit), "e.glb"); });
    EXPECT_EQ(w.rfind("e.glb: ", 0), 0u) << w;
    EXPECT_NE(w.find(c.expected), std::string::npos) << "expected '" << c.expected << "' in: " << w;
  }
}

// ---- morph targets (the volume correction) ------------------------------------------------

TEST(GltfReadTest, a_volume_correction_morph_target_round_trips_and_replays_the_corrected_frames) {
  std::vector<Eigen::MatrixX3d> corrected;
  const SkinnedModel m = test::with_volume_correction(test::tube_sample(), 0, &corrected);
  ASSERT_EQ(m.morph_targets.size(), 2u);
  ASSERT_EQ(corrected.size(), m.animation.frames.size());
  const std::string glb = rig::gltf_binary(m);
  const SkinnedModel r = rig::read_gltf_binary(glb, "tube_vc.glb");
  expect_round_trip(m, r);
  ASSERT_EQ(r.morph_targets.size(), 2u);
  EXPECT_EQ(r.morph_targets[0].name, "volume_correction_inflate");
  EXPECT_EQ(r.morph_targets[1].name, "volume_correction_deflate");
  bool any = false;
  for (std::size_t t = 0; t < 2; ++t) {
    const rig::SkinnedModel::MorphTarget& a = m.morph_targets[t];
    const rig::SkinnedModel::MorphTarget& b = r.morph_targets[t];
    EXPECT_EQ(b.part, 0);
    ASSERT_EQ(b.displacements.rows(), a.displacements.rows());
    // ±s times unit normals times the mask (metres per unit weight), rounded to float32.
    EXPECT_LE((a.displacements - b.displacements).cwiseAbs().maxCoeff(),
              1e-7 * a.displacements.cwiseAbs().maxCoeff());
    ASSERT_EQ(b.weights.size(), a.weights.size());
    for (std::size_t k = 0; k < a.weights.size(); ++k) {
      EXPECT_EQ(b.weights[k], double(float(a.weights[k])));
      EXPECT_GE(a.weights[k], 0.0); // players clamp weights to [0, 1]
      EXPECT_LE(a.weights[k], 1.0);
      any = any || a.weights[k] != 0.0;
    }
  }
  EXPECT_TRUE(any); // the bent and twisted frames need a correction
  // glTF order, morph then skin, on what was read back: the corrected frames of
  // rig::VolumeCorrector within float32 precision.
  for (std::size_t k = 0; k < r.animation.frames.size(); ++k) {
    Eigen::MatrixX3d morphed = r.parts[0].vertices;
    for (const rig::SkinnedModel::MorphTarget& b : r.morph_targets) {
      morphed += b.weights[k] * b.displacements;
    }
    const Eigen::MatrixX3d posed =
        rig::skin_vertices(morphed, *r.weights[0], r.armature, r.animation.frames[k]);
    EXPECT_LE((posed - corrected[k]).rowwise().norm().maxCoeff(), 1e-6) << "frame " << k;
  }
  // The JSON: the targets on the tube's mesh with min/max, rest weights 0, a weights channel.
  const json j = split_glb(glb).first;
  const json& prim = j["meshes"][0]["primitives"][0];
  ASSERT_EQ(prim["targets"].size(), 2u);
  EXPECT_TRUE(j["accessors"][prim["targets"][0]["POSITION"].get<int>()].contains("min"));
  EXPECT_EQ(j["meshes"][0]["weights"], json::array({0.0, 0.0}));
  EXPECT_EQ(j["meshes"][0]["extras"]["targetNames"],
            json::array({"volume_correction_inflate", "volume_correction_deflate"}));
  int weight_channels = 0;
  for (const json& c : j["animations"][0]["channels"]) {
    weight_channels += c["target"]["path"] == "weights" ? 1 : 0;
  }
  EXPECT_EQ(weight_channels, 1);
  // A model without morph targets reads back without any.
  EXPECT_TRUE(rig::read_gltf_binary(rig::gltf_binary(test::tube_sample()), "t.glb").morph_targets.empty());
}

TEST(GltfReadTest, a_weights_channel_without_its_target_is_a_format_error) {
  const std::string glb = rig::gltf_binary(test::with_volume_correction(test::tube_sample(), 0));
  const std::string w = what_of([&] {
    rig::read_gltf_binary(with_json_edit(glb, [](json& j) {
                            for (json& c : j["animations"][0]["channels"]) {
                              if (c["target"]["path"] == "weights") {
                                c["target"]["path"] = "skip";
                              }
                            }
                          }),
                          "e.glb");
  });
  EXPECT_NE(w.find("no weights channel for morph target 'volume_correction_inflate'"), std::string::npos) << w;
}

TEST(GltfWriteTest, bad_morph_targets_are_input_errors_and_nothing_changes) {
  SkinnedModel m = test::with_volume_correction(test::tube_sample(), 0);
  const SkinnedModel before = m;
  m.morph_targets[0].weights.pop_back();
  EXPECT_THROW(rig::gltf_binary(m), InputError);
  m = before;
  m.morph_targets[0].part = 7;
  EXPECT_THROW(rig::gltf_binary(m), InputError);
  m = before;
  m.morph_targets[0].displacements(0, 0) = std::nan("");
  EXPECT_THROW(rig::gltf_binary(m), InputError);
  EXPECT_EQ(before.morph_targets.size(), 2u);
}

TEST(GltfReadTest, a_missing_file_is_an_io_error) {
  test::ScratchDir dir;
  EXPECT_THROW(rig::read_gltf(dir.path() / "none.glb"), IoError);
}

} // namespace
} // namespace artimate
