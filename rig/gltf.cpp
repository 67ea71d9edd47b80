#include "rig/gltf.h"

#include "core/error.h"
#include "core/file_io.h"
#include "core/text.h"
#include "rig/export_detail.h"

// The one translation unit that compiles tinygltf (Debian's libtinygltf-dev is the header;
// we do not use its shared build so that images and their decoders stay out).
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <utility>
#include <string>
#include <vector>

namespace artimate::rig {

namespace {

constexpr int kArrayBuffer = TINYGLTF_TARGET_ARRAY_BUFFER;
constexpr int kElementArrayBuffer = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;

void put_u8(std::string& out, unsigned v) {
  out.push_back(static_cast<char>(v & 0xFFu));
}
void put_u16(std::string& out, unsigned v) {
  put_u8(out, v);
  put_u8(out, v >> 8);
}
void put_u32(std::string& out, std::uint32_t v) {
  put_u16(out, v & 0xFFFFu);
  put_u16(out, v >> 16);
}
void put_f32(std::string& out, float v) {
  store_f32(out, v, true);
}

// Builds the single binary buffer and its views and accessors.
class Builder {
public:
  explicit Builder(tinygltf::Model& model) : model_(model) {}

  /// A buffer view over `bytes` (4-byte aligned); target 0 = none.
  int view(const std::string& bytes, int target) {
    while (bin_.size() % 4 != 0) {
      bin_.push_back('\0');
    }
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = bin_.size();
    v.byteLength = bytes.size();
    v.target = target;
    bin_ += bytes;
    model_.bufferViews.push_back(v);
    return static_cast<int>(model_.bufferViews.size() - 1);
  }

  int accessor(int view, int component_type, int type, std::size_t count,
               std::vector<double> min = {}, std::vector<double> max = {}) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = component_type;
    a.type = type;
    a.count = count;
    a.minValues = std::move(min);
    a.maxValues = std::move(max);
    model_.accessors.push_back(a);
    return static_cast<int>(model_.accessors.size() - 1);
  }

  /// float32 VEC3/VEC4/SCALAR data (`width` components per element), optionally with min/max.
  int floats(const std::vector<float>& values, int width, int type, int target, bool with_bounds) {
    std::string bytes;
    bytes.reserve(values.size() * 4);
    for (float v : values) {
      put_f32(bytes, v);
    }
    std::vector<double> lo;
    std::vector<double> hi;
    if (with_bounds) {
      lo.assign(static_cast<std::size_t>(width), std::numeric_limits<double>::infinity());
      hi.assign(static_cast<std::size_t>(width), -std::numeric_limits<double>::infinity());
      for (std::size_t i = 0; i < values.size(); ++i) {
        const std::size_t c = i % static_cast<std::size_t>(width);
        lo[c] = std::min(lo[c], double(values[i]));
        hi[c] = std::max(hi[c], double(values[i]));
      }
    }
    return accessor(view(bytes, target), TINYGLTF_COMPONENT_TYPE_FLOAT, type,
                    values.size() / static_cast<std::size_t>(width), lo, hi);
  }

  void finish() {
    while (bin_.size() % 4 != 0) {
      bin_.push_back('\0');
    }
    tinygltf::Buffer b;
    b.data.assign(bin_.begin(), bin_.end());
    model_.buffers.push_back(std::move(b));
  }

private:
  tinygltf::Model& model_;
  std::string bin_;
};

std::vector<double> quat_xyzw(const Eigen::Quaterniond& q) {
  return {q.x(), q.y(), q.z(), q.w()};
}

std::vector<double> vec3(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

tinygltf::Value number_array(const double* v, int n) {
  tinygltf::Value::Array a;
  for (int i = 0; i < n; ++i) {
    a.emplace_back(v[i]);
  }
  return tinygltf::Value(std::move(a));
}

tinygltf::Value vec3_value(const Eigen::Vector3d& v) {
  return number_array(v.data(), 3);
}

// What the joints and the animation channels cannot carry exactly (the bone tree, rest
// frames in double precision, node attributes, the frame rate), so that rig/gltf_read.h
// can rebuild the SkinnedModel. Stored as the asset's extras: viewers and the validator
// ignore them, and assimp 5.2 does not read them (as node extras they became node
// metadata holding nested objects, which assimp's SceneCombiner asserts on when it copies
// the scene, e.g. in `assimp export`).
tinygltf::Value artimate_extras(const SkinnedModel& model, bool y_up) {
  const Armature& arm = model.armature;
  using Object = tinygltf::Value::Object;
  tinygltf::Value::Array bones;
  for (const Bone& b : arm.bones) {
    Object o;
    o["name"] = tinygltf::Value(b.name);
    o["head_node"] = tinygltf::Value(b.head_node);
    o["parent"] = tinygltf::Value(b.parent);
    o["head"] = vec3_value(b.head);
    o["tail"] = vec3_value(b.tail);
    o["length"] = tinygltf::Value(b.length);
    double r[9];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        r[3 * i + j] = b.rest_rotation(i, j);
      }
    }
    o["rest_rotation"] = number_array(r, 9); // row-major
    o["is_fixed"] = tinygltf::Value(b.is_fixed);
    o["is_jaw_attached"] = tinygltf::Value(b.is_jaw_attached);
    bones.emplace_back(std::move(o));
  }
  Object root;
  root["name"] = tinygltf::Value(arm.root_node);
  root["position"] = vec3_value(arm.root_position);
  root["is_fixed"] = tinygltf::Value(arm.is_root_fixed);
  root["is_jaw_attached"] = tinygltf::Value(arm.is_root_jaw_attached);
  tinygltf::Value::Array skinned;
  for (const auto& w : model.weights) {
    skinned.emplace_back(w.has_value());
  }
  Object a;
  a["format_version"] = tinygltf::Value(1);
  a["y_up"] = tinygltf::Value(y_up);
  a["root"] = tinygltf::Value(std::move(root));
  a["bones"] = tinygltf::Value(std::move(bones));
  a["jaw_joint_head"] = vec3_value(model.jaw_joint_head);
  a["frame_rate_hz"] = tinygltf::Value(model.animation.frame_rate_hz);
  a["start_time_s"] = tinygltf::Value(model.animation.start_time_s);
  a["part_is_skinned"] = tinygltf::Value(std::move(skinned));
  Object extras;
  extras["artimate"] = tinygltf::Value(std::move(a));
  return tinygltf::Value(std::move(extras));
}

void set_trs(tinygltf::Node& node, const JointTransform& t) {
  if (!t.translation.isZero(0.0)) {
    node.translation = vec3(t.translation);
  }
  const Eigen::Quaterniond q = t.rotation.normalized();
  if (!(q.vec().isZero(0.0) && q.w() == 1.0)) {
    node.rotation = quat_xyzw(q);
  }
  if (!t.scale.isOnes(0.0)) {
    node.scale = vec3(t.scale);
  }
}

} // namespace

Eigen::Matrix3d gltf_from_model(bool y_up) {
  if (!y_up) {
    return Eigen::Matrix3d::Identity();
  }
  Eigen::Matrix3d p;
  p << 0, 1, 0, //
      0, 0, 1,  //
      1, 0, 0;
  return p;
}

std::string gltf_binary(const SkinnedModel& model, const GltfOptions& options) {
  require_valid_model(model);
  const Armature& arm = model.armature;
  const std::vector<ExportJoint> joints = export_joints(arm);
  if (joints.size() > 65536) {
    throw InputError("glTF export of model '" + model.name + "': " + std::to_string(joints.size()) +
                     " joints (at most 65,536 fit JOINTS_0 as UNSIGNED_SHORT)");
  }
  // Morph targets: shaped like their part, one finite weight per frame; a part's targets
  // are written in model order.
  std::vector<std::vector<std::size_t>> morph_of_part(model.parts.size());
  for (std::size_t t = 0; t < model.morph_targets.size(); ++t) {
    const SkinnedModel::MorphTarget& mt = model.morph_targets[t];
    const std::string who = "glTF export of model '" + model.name + "': morph target '" + mt.name + "'";
    if (mt.part < 0 || mt.part >= static_cast<int>(model.parts.size())) {
      throw InputError(who + " is on part " + std::to_string(mt.part) + ", expected 0.." +
                       std::to_string(model.parts.size() - 1));
    }
    if (mt.displacements.rows() != model.parts[static_cast<std::size_t>(mt.part)].num_vertices() ||
        !mt.displacements.allFinite()) {
      throw InputError(who + ": " + std::to_string(mt.displacements.rows()) +
                       " displacement rows for " +
                       std::to_string(model.parts[static_cast<std::size_t>(mt.part)].num_vertices()) +
                       " vertices, or a non-finite displacement");
    }
    if (mt.weights.size() != model.animation.frames.size()) {
      throw InputError(who + ": " + std::to_string(mt.weights.size()) + " weights for " +
                       std::to_string(model.animation.frames.size()) + " frames");
    }
    for (std::size_t k = 0; k < mt.weights.size(); ++k) {
      if (!std::isfinite(mt.weights[k])) {
        throw InputError(who + ": weight of frame " + std::to_string(k) + " is not finite");
      }
    }
    morph_of_part[static_cast<std::size_t>(mt.part)].push_back(t);
  }
  const std::vector<JointTransform> rest = joint_rest_transforms(arm, model.jaw_joint_head);
  const std::size_t root = joints.size() - 1;
  const Eigen::Matrix3d p = gltf_from_model(options.y_up);
  const std::string name = model.name.empty() ? "model" : model.name;

  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = detail::authoring_tool();
  m.asset.extras = artimate_extras(model, options.y_up);
  Builder b(m);

  // Nodes: root (0), bones and the Jaw (1 .. root), then the parts.
  {
    tinygltf::Node n;
    n.name = joints[root].name;
    JointTransform r = rest[root];
    r.translation = p * r.translation;
    r.rotation = Eigen::Quaterniond(p * rest[root].rotation.toRotationMatrix());
    set_trs(n, r);
    for (std::size_t j = 0; j < root; ++j) {
      n.children.push_back(static_cast<int>(j + 1));
    }
    m.nodes.push_back(n);
  }
  for (std::size_t j = 0; j < root; ++j) {
    tinygltf::Node n;
    n.name = joints[j].name;
    set_trs(n, detail::relative_to(rest[root], rest[j]));
    m.nodes.push_back(n);
  }

  // Skin: joint j is node j + 1, the root node 0.
  bool any_skin = false;
  for (const auto& w : model.weights) {
    any_skin = any_skin || w.has_value();
  }
  if (any_skin) {
    tinygltf::Skin skin;
    skin.name = name;
    skin.skeleton = 0;
    std::vector<float> ibm;
    for (std::size_t j = 0; j < joints.size(); ++j) {
      skin.joints.push_back(j == root ? 0 : static_cast<int>(j + 1));
      // IBM = (P ∘ rest)⁻¹ = rest⁻¹ · Pᵀ: takes glTF-frame mesh points to the joint's axes.
      Eigen::Affine3d to_model = Eigen::Affine3d::Identity();
      to_model.linear() = p.transpose();
      const Eigen::Matrix4d a = (rest[j].matrix().inverse(Eigen::Isometry) * to_model).matrix();
      for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r) {
          ibm.push_back(r == 3 ? (c == 3 ? 1.0f : 0.0f) : static_cast<float>(a(r, c)));
        }
      }
    }
    skin.inverseBindMatrices = b.floats(ibm, 16, TINYGLTF_TYPE_MAT4, 0, false);
    m.skins.push_back(skin);
  }

  // Meshes.
  const std::vector<std::string> names = detail::part_names(model);
  const bool small_joints = joints.size() <= 256;
  std::vector<int> scene_nodes{0};
  std::vector<int> part_nodes;
  for (std::size_t pi = 0; pi < model.parts.size(); ++pi) {
    const mesh::SurfaceMesh& part = model.parts[pi];
    const Eigen::Index nv = part.num_vertices();
    std::vector<float> pos;
    std::vector<float> nrm;
    pos.reserve(static_cast<std::size_t>(3 * nv));
    nrm.reserve(static_cast<std::size_t>(3 * nv));
    const Eigen::MatrixX3d normals = detail::export_normals(part);
    for (Eigen::Index v = 0; v < nv; ++v) {
      const Eigen::Vector3d x = p * part.vertices.row(v).transpose();
      const Eigen::Vector3d n = p * normals.row(v).transpose();
      for (int c = 0; c < 3; ++c) {
        pos.push_back(static_cast<float>(x(c)));
        nrm.push_back(static_cast<float>(n(c)));
      }
    }
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes["POSITION"] = b.floats(pos, 3, TINYGLTF_TYPE_VEC3, kArrayBuffer, true);
    prim.attributes["NORMAL"] = b.floats(nrm, 3, TINYGLTF_TYPE_VEC3, kArrayBuffer, false);
    if (model.weights[pi]) {
      const auto influences = detail::merged_influences(*model.weights[pi]);
      std::string jbytes;
      std::vector<float> w;
      w.reserve(influences.size() * 4);
      for (const auto& list : influences) {
        float wf[4] = {0, 0, 0, 0};
        int jf[4] = {0, 0, 0, 0};
        for (std::size_t k = 0; k < list.size() && k < 4; ++k) {
          jf[k] = list[k].first;
          wf[k] = static_cast<float>(list[k].second);
        }
        // The validator wants the float32 weights to sum to 1: give the rounding to the
        // largest weight.
        wf[0] = static_cast<float>(1.0 - (double(wf[1]) + double(wf[2]) + double(wf[3])));
        for (int k = 0; k < 4; ++k) {
          if (small_joints) {
            put_u8(jbytes, static_cast<unsigned>(jf[k]));
          } else {
            put_u16(jbytes, static_cast<unsigned>(jf[k]));
          }
          w.push_back(wf[k]);
        }
      }
      const int jview = b.view(jbytes, kArrayBuffer);
      prim.attributes["JOINTS_0"] =
          b.accessor(jview,
                     small_joints ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE
                                  : TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                     TINYGLTF_TYPE_VEC4, static_cast<std::size_t>(nv));
      prim.attributes["WEIGHTS_0"] = b.floats(w, 4, TINYGLTF_TYPE_VEC4, kArrayBuffer, false);
    }
    // 65535 is the primitive-restart value of UNSIGNED_SHORT indices: avoid it.
    const bool short_indices = nv <= 65535;
    std::string ibytes;
    for (Eigen::Index f = 0; f < part.num_faces(); ++f) {
      for (int c = 0; c < 3; ++c) {
        const auto idx = static_cast<std::uint32_t>(part.faces(f, c));
        if (short_indices) {
          put_u16(ibytes, idx);
        } else {
          put_u32(ibytes, idx);
        }
      }
    }
    prim.indices = b.accessor(b.view(ibytes, kElementArrayBuffer),
                              short_indices ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
                                            : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                              TINYGLTF_TYPE_SCALAR, static_cast<std::size_t>(3 * part.num_faces()));
    tinygltf::Mesh mesh;
    mesh.name = names[pi];
    if (!morph_of_part[pi].empty()) {
      // POSITION morph targets (the validator wants their min/max); rest weights 0, the
      // animation's `weights` channel drives them. Normals are left unmorphed.
      tinygltf::Value::Array target_names;
      for (const std::size_t t : morph_of_part[pi]) {
        const SkinnedModel::MorphTarget& mt = model.morph_targets[t];
        std::vector<float> d;
        d.reserve(static_cast<std::size_t>(3 * nv));
        for (Eigen::Index v = 0; v < nv; ++v) {
          const Eigen::Vector3d x = p * mt.displacements.row(v).transpose();
          for (int c = 0; c < 3; ++c) {
            d.push_back(static_cast<float>(x(c)));
          }
        }
        prim.targets.push_back({{"POSITION", b.floats(d, 3, TINYGLTF_TYPE_VEC3, kArrayBuffer, true)}});
        mesh.weights.push_back(0.0);
        target_names.emplace_back(mt.name);
      }
      tinygltf::Value::Object extras;
      extras["targetNames"] = tinygltf::Value(std::move(target_names));
      mesh.extras = tinygltf::Value(std::move(extras));
    }
    mesh.primitives.push_back(prim);
    m.meshes.push_back(mesh);

    tinygltf::Node node;
    node.name = names[pi];
    node.mesh = static_cast<int>(m.meshes.size() - 1);
    if (model.weights[pi]) {
      node.skin = 0;
    }
    m.nodes.push_back(node);
    scene_nodes.push_back(static_cast<int>(m.nodes.size() - 1));
    part_nodes.push_back(static_cast<int>(m.nodes.size() - 1));
  }

  // Animation: translation, rotation, scale of every bone and the Jaw, root-relative.
  const Animation& anim = model.animation;
  const std::size_t nf = anim.frames.size();
  std::vector<std::vector<JointTransform>> local(root, std::vector<JointTransform>(nf));
  for (std::size_t k = 0; k < nf; ++k) {
    const std::vector<JointTransform> posed =
        joint_pose_transforms(arm, model.jaw_joint_head, anim.frames[k]);
    for (std::size_t j = 0; j < root; ++j) {
      local[j][k] = detail::relative_to(rest[root], posed[j]);
    }
  }
  std::vector<float> times(nf);
  for (std::size_t k = 0; k < nf; ++k) {
    times[k] = static_cast<float>(anim.time_s(k));
  }
  tinygltf::Animation animation;
  animation.name = name;
  const int input = b.floats(times, 1, TINYGLTF_TYPE_SCALAR, 0, true);
  for (std::size_t j = 0; j < root; ++j) {
    std::vector<float> t;
    std::vector<float> r;
    std::vector<float> s;
    Eigen::Quaterniond previous = Eigen::Quaterniond::Identity();
    for (std::size_t k = 0; k < nf; ++k) {
      const JointTransform& l = local[j][k];
      Eigen::Quaterniond q = l.rotation.normalized();
      if (k > 0 && q.dot(previous) < 0.0) {
        q.coeffs() = -q.coeffs();
      }
      previous = q;
      for (int c = 0; c < 3; ++c) {
        t.push_back(static_cast<float>(l.translation(c)));
        s.push_back(static_cast<float>(l.scale(c)));
      }
      for (double c : quat_xyzw(q)) {
        r.push_back(static_cast<float>(c));
      }
    }
    const std::pair<const char*, int> channels[] = {
        {"translation", b.floats(t, 3, TINYGLTF_TYPE_VEC3, 0, false)},
        {"rotation", b.floats(r, 4, TINYGLTF_TYPE_VEC4, 0, false)},
        {"scale", b.floats(s, 3, TINYGLTF_TYPE_VEC3, 0, false)},
    };
    for (const auto& [path, output] : channels) {
      tinygltf::AnimationSampler sampler;
      sampler.input = input;
      sampler.output = output;
      sampler.interpolation = "LINEAR";
      animation.samplers.push_back(sampler);
      tinygltf::AnimationChannel channel;
      channel.sampler = static_cast<int>(animation.samplers.size() - 1);
      channel.target_node = static_cast<int>(j + 1);
      channel.target_path = path;
      animation.channels.push_back(channel);
    }
  }
  for (std::size_t pi = 0; pi < model.parts.size(); ++pi) {
    if (morph_of_part[pi].empty()) {
      continue;
    }
    // Output: per frame, one weight per target of the part (glTF's layout).
    std::vector<float> w;
    w.reserve(nf * morph_of_part[pi].size());
    for (std::size_t k = 0; k < nf; ++k) {
      for (const std::size_t t : morph_of_part[pi]) {
        w.push_back(static_cast<float>(model.morph_targets[t].weights[k]));
      }
    }
    tinygltf::AnimationSampler sampler;
    sampler.input = input;
    sampler.output = b.floats(w, 1, TINYGLTF_TYPE_SCALAR, 0, false);
    sampler.interpolation = "LINEAR";
    animation.samplers.push_back(sampler);
    tinygltf::AnimationChannel channel;
    channel.sampler = static_cast<int>(animation.samplers.size() - 1);
    channel.target_node = part_nodes[pi];
    channel.target_path = "weights";
    animation.channels.push_back(channel);
  }
  m.animations.push_back(animation);

  tinygltf::Scene scene;
  scene.name = name;
  scene.nodes = scene_nodes;
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  b.finish();

  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&m, out, false, true)) {
    throw IoError("glTF export of model '" + name + "': tinygltf failed to serialise the model");
  }
  return out.str();
}

void write_gltf(const SkinnedModel& model, const std::filesystem::path& path,
                const GltfOptions& options) {
  const std::string bytes = gltf_binary(model, options);
  write_file_atomic(path, bytes);
}

} // namespace artimate::rig
