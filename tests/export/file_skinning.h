#pragma once
// Independent readers of the exported files for the tests: COLLADA through tinyxml2, glTF
// through tinygltf's loader, each with the skinning the format defines (Σ w · joint global ·
// inverse bind matrix · bind shape · v) evaluated at a keyframe from the file's own data.
// Used by tests/rig/export_test.cpp and by export_write_sample (Blender round trips on any
// exported file). Errors throw std::runtime_error.

#include <tinyxml2.h>
// The same configuration as rig/gltf.cpp, which compiles tinygltf's implementation.
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <cstring>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace artimate::test {

inline void require(bool ok, const std::string& what) {
  if (!ok) {
    throw std::runtime_error(what);
  }
}

// ---- COLLADA reading (tinyxml2) -----------------------------------------------------------

using tinyxml2::XMLElement;

inline std::vector<double> numbers(const char* text) {
  std::vector<double> out;
  std::istringstream s(text ? text : "");
  double x;
  while (s >> x) {
    out.push_back(x);
  }
  return out;
}

inline std::vector<std::string> words(const char* text) {
  std::vector<std::string> out;
  std::istringstream s(text ? text : "");
  std::string w;
  while (s >> w) {
    out.push_back(w);
  }
  return out;
}

inline Eigen::Matrix4d matrix_at(const std::vector<double>& v, std::size_t i) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      m(r, c) = v.at(16 * i + std::size_t(4 * r + c));
    }
  }
  return m;
}

inline void collect(XMLElement* e, std::map<std::string, XMLElement*>& ids,
                    std::vector<XMLElement*>& all) {
  for (; e; e = e->NextSiblingElement()) {
    all.push_back(e);
    if (const char* id = e->Attribute("id")) {
      require(ids.count(id) == 0, std::string("duplicate id ") + id);
      ids[id] = e;
    }
    collect(e->FirstChildElement(), ids, all);
  }
}

/// A parsed COLLADA file and the queries the tests need.
struct Dae {
  tinyxml2::XMLDocument doc;
  std::map<std::string, XMLElement*> ids;
  std::vector<XMLElement*> all;

  explicit Dae(const std::string& text) {
    require(doc.Parse(text.c_str(), text.size()) == tinyxml2::XML_SUCCESS,
            std::string("XML does not parse: ") + doc.ErrorStr());
    collect(doc.RootElement(), ids, all);
  }
  XMLElement* root() { return doc.RootElement(); }
  XMLElement* by_id(const std::string& ref) {
    const std::string id = !ref.empty() && ref[0] == '#' ? ref.substr(1) : ref;
    auto it = ids.find(id);
    require(it != ids.end(), "no element with id " + id);
    return it->second;
  }
  std::vector<XMLElement*> named(const std::string& tag) {
    std::vector<XMLElement*> out;
    for (XMLElement* e : all) {
      if (tag == e->Name()) {
        out.push_back(e);
      }
    }
    return out;
  }
  /// The float_array or Name_array of a <source>.
  XMLElement* array_of(const std::string& source_ref) {
    XMLElement* s = by_id(source_ref);
    XMLElement* a = s->FirstChildElement("float_array");
    return a ? a : s->FirstChildElement("Name_array");
  }
  std::vector<double> floats(const std::string& source_ref) {
    return numbers(array_of(source_ref)->GetText());
  }
  /// The source of the input with this semantic under `parent`.
  std::string input(XMLElement* parent, const std::string& semantic) {
    for (XMLElement* i = parent->FirstChildElement("input"); i;
         i = i->NextSiblingElement("input")) {
      if (semantic == i->Attribute("semantic")) {
        return i->Attribute("source");
      }
    }
    throw std::runtime_error("no input " + semantic);
  }
};

/// The scene's joints: sid → node, and the root joint.
struct DaeSkeleton {
  XMLElement* root = nullptr;
  std::map<std::string, XMLElement*> by_sid;
};

inline DaeSkeleton skeleton(Dae& dae) {
  DaeSkeleton s;
  XMLElement* scene = dae.named("visual_scene").at(0);
  for (XMLElement* n = scene->FirstChildElement("node"); n; n = n->NextSiblingElement("node")) {
    if (std::string(n->Attribute("type")) == "JOINT") {
      require(s.root == nullptr, "two root joints");
      s.root = n;
    }
  }
  if (s.root) {
    s.by_sid[s.root->Attribute("sid")] = s.root;
    for (XMLElement* n = s.root->FirstChildElement("node"); n; n = n->NextSiblingElement("node")) {
      s.by_sid[n->Attribute("sid")] = n;
    }
  }
  return s;
}

inline Eigen::Matrix4d node_matrix(XMLElement* node) {
  return matrix_at(numbers(node->FirstChildElement("matrix")->GetText()), 0);
}

/// Global matrix of every joint node (by sid) at frame k, from the animation channels.
inline std::map<std::string, Eigen::Matrix4d> joint_globals(Dae& dae, std::size_t k) {
  DaeSkeleton s = skeleton(dae);
  std::map<std::string, Eigen::Matrix4d> local;
  for (const auto& [sid, node] : s.by_sid) {
    local[sid] = node_matrix(node);
  }
  for (XMLElement* ch : dae.named("channel")) {
    const std::string target = ch->Attribute("target");
    const std::string id = target.substr(0, target.find('/'));
    require(target.find('/') != std::string::npos &&
                target.substr(target.find('/')) == "/transform",
            "channel target " + target + " is not <id>/transform");
    XMLElement* sampler = dae.by_id(ch->Attribute("source"));
    const std::vector<double> out = dae.floats(dae.input(sampler, "OUTPUT"));
    local[dae.by_id(id)->Attribute("sid")] = matrix_at(out, k);
  }
  const std::string root_sid = s.root->Attribute("sid");
  std::map<std::string, Eigen::Matrix4d> global;
  for (const auto& [sid, m] : local) {
    global[sid] = sid == root_sid ? m : local[root_sid] * m;
  }
  return global;
}

/// The posed vertices of the part whose scene node has this name, skinned from the file.
inline Eigen::MatrixX3d dae_posed(Dae& dae, const std::string& part, std::size_t k) {
  XMLElement* node = nullptr;
  for (XMLElement* n : dae.named("node")) {
    if (part == n->Attribute("name") && std::string(n->Attribute("type")) == "NODE") {
      node = n;
    }
  }
  require(node != nullptr, "no scene node named " + part);
  XMLElement* ic = node->FirstChildElement("instance_controller");
  XMLElement* geometry = nullptr;
  XMLElement* skin = nullptr;
  if (ic) {
    skin = dae.by_id(ic->Attribute("url"))->FirstChildElement("skin");
    geometry = dae.by_id(skin->Attribute("source"));
  } else {
    geometry = dae.by_id(node->FirstChildElement("instance_geometry")->Attribute("url"));
  }
  XMLElement* mesh = geometry->FirstChildElement("mesh");
  const std::vector<double> pos =
      dae.floats(dae.input(mesh->FirstChildElement("vertices"), "POSITION"));
  const Eigen::Index nv = Eigen::Index(pos.size() / 3);
  Eigen::MatrixX3d v(nv, 3);
  for (Eigen::Index i = 0; i < nv; ++i) {
    v.row(i) << pos[std::size_t(3 * i)], pos[std::size_t(3 * i + 1)], pos[std::size_t(3 * i + 2)];
  }
  if (!skin) {
    return v;
  }
  const Eigen::Matrix4d bind_shape =
      matrix_at(numbers(skin->FirstChildElement("bind_shape_matrix")->GetText()), 0);
  XMLElement* joints = skin->FirstChildElement("joints");
  const std::vector<std::string> names = words(dae.array_of(dae.input(joints, "JOINT"))->GetText());
  const std::vector<double> ibm = dae.floats(dae.input(joints, "INV_BIND_MATRIX"));
  std::map<std::string, Eigen::Matrix4d> global = joint_globals(dae, k);
  std::vector<Eigen::Matrix4d> skinning;
  for (std::size_t j = 0; j < names.size(); ++j) {
    require(global.count(names[j]) == 1, "skin joint " + names[j] + " is no joint node");
    skinning.push_back(global[names[j]] * matrix_at(ibm, j) * bind_shape);
  }
  XMLElement* vw = skin->FirstChildElement("vertex_weights");
  const std::vector<double> weights = dae.floats(dae.input(vw, "WEIGHT"));
  const std::vector<double> vcount = numbers(vw->FirstChildElement("vcount")->GetText());
  const std::vector<double> pairs = numbers(vw->FirstChildElement("v")->GetText());
  require(vcount.size() == std::size_t(nv), "vcount does not have one entry per vertex");
  Eigen::MatrixX3d out(nv, 3);
  std::size_t at = 0;
  for (Eigen::Index i = 0; i < nv; ++i) {
    Eigen::Vector4d acc = Eigen::Vector4d::Zero();
    for (int n = 0; n < int(vcount[std::size_t(i)]); ++n, at += 2) {
      const auto joint = std::size_t(pairs[at]);
      const double w = weights[std::size_t(pairs[at + 1])];
      acc += w * (skinning[joint] * v.row(i).transpose().homogeneous());
    }
    out.row(i) = acc.head<3>().transpose();
  }
  return out;
}

// ---- glTF reading (tinygltf) --------------------------------------------------------------

inline tinygltf::Model load_glb(const std::string& bytes) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err;
  std::string warn;
  const bool ok = loader.LoadBinaryFromMemory(&m, &err, &warn,
                                              reinterpret_cast<const unsigned char*>(bytes.data()),
                                              static_cast<unsigned int>(bytes.size()));
  require(ok && err.empty() && warn.empty(), "tinygltf: " + err + warn);
  return m;
}

inline int components(int type) {
  switch (type) {
  case TINYGLTF_TYPE_SCALAR:
    return 1;
  case TINYGLTF_TYPE_VEC3:
    return 3;
  case TINYGLTF_TYPE_VEC4:
    return 4;
  case TINYGLTF_TYPE_MAT4:
    return 16;
  default:
    throw std::runtime_error("unexpected accessor type " + std::to_string(type));
  }
}

/// Every component of an accessor, in order, as doubles.
inline std::vector<double> read_accessor(const tinygltf::Model& m, int index) {
  const tinygltf::Accessor& a = m.accessors.at(std::size_t(index));
  const tinygltf::BufferView& view = m.bufferViews.at(std::size_t(a.bufferView));
  const std::vector<unsigned char>& data = m.buffers.at(std::size_t(view.buffer)).data;
  const int n = components(a.type);
  const int size = tinygltf::GetComponentSizeInBytes(std::uint32_t(a.componentType));
  const std::size_t stride = view.byteStride ? view.byteStride : std::size_t(n * size);
  require(view.byteOffset + view.byteLength <= data.size(), "buffer view beyond its buffer");
  require(a.count > 0 &&
              a.byteOffset + (a.count - 1) * stride + std::size_t(n * size) <= view.byteLength,
          "accessor beyond its buffer view");
  std::vector<double> out;
  for (std::size_t e = 0; e < a.count; ++e) {
    for (int c = 0; c < n; ++c) {
      const unsigned char* p =
          data.data() + view.byteOffset + a.byteOffset + e * stride + std::size_t(c * size);
      switch (a.componentType) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float f;
        std::memcpy(&f, p, 4);
        out.push_back(f);
        break;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        out.push_back(p[0]);
        break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        out.push_back(p[0] | (p[1] << 8));
        break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        out.push_back(double(std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) |
                             (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24)));
        break;
      default:
        throw std::runtime_error("unexpected component type " + std::to_string(a.componentType));
      }
    }
  }
  return out;
}

inline Eigen::Matrix4d trs(const std::vector<double>& t, const std::vector<double>& r,
                           const std::vector<double>& s) {
  Eigen::Affine3d m = Eigen::Affine3d::Identity();
  const Eigen::Vector3d tv =
      t.empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(t[0], t[1], t[2]);
  const Eigen::Quaterniond q =
      r.empty() ? Eigen::Quaterniond::Identity() : Eigen::Quaterniond(r[3], r[0], r[1], r[2]);
  const Eigen::Vector3d sv =
      s.empty() ? Eigen::Vector3d::Ones() : Eigen::Vector3d(s[0], s[1], s[2]);
  m.translation() = tv;
  m.linear() = q.normalized().toRotationMatrix() * sv.asDiagonal();
  return m.matrix();
}

/// Global matrix of every node at keyframe k (animated nodes from the animation's outputs).
inline std::vector<Eigen::Matrix4d> node_globals(const tinygltf::Model& m, std::size_t k) {
  std::vector<std::vector<double>> t(m.nodes.size());
  std::vector<std::vector<double>> r(m.nodes.size());
  std::vector<std::vector<double>> s(m.nodes.size());
  for (std::size_t n = 0; n < m.nodes.size(); ++n) {
    t[n] = m.nodes[n].translation;
    r[n] = m.nodes[n].rotation;
    s[n] = m.nodes[n].scale;
    require(m.nodes[n].matrix.empty(), "node " + std::to_string(n) + " has a matrix");
  }
  for (const tinygltf::AnimationChannel& ch : m.animations.at(0).channels) {
    if (ch.target_path == "weights") {
      continue; // morph target weights: see morph_weights()
    }
    const tinygltf::AnimationSampler& sm = m.animations[0].samplers.at(std::size_t(ch.sampler));
    const std::vector<double> out = read_accessor(m, sm.output);
    const std::size_t w = ch.target_path == "rotation" ? 4 : 3;
    std::vector<double> value(out.begin() + std::ptrdiff_t(w * k),
                              out.begin() + std::ptrdiff_t(w * k + w));
    auto& dst = ch.target_path == "translation" ? t : ch.target_path == "rotation" ? r : s;
    dst[std::size_t(ch.target_node)] = value;
  }
  std::vector<Eigen::Matrix4d> global(m.nodes.size(), Eigen::Matrix4d::Identity());
  // Parents first: walk from the scene roots.
  std::function<void(int, const Eigen::Matrix4d&)> walk = [&](int n,
                                                              const Eigen::Matrix4d& parent) {
    const auto i = std::size_t(n);
    global[i] = parent * trs(t[i], r[i], s[i]);
    for (int c : m.nodes[i].children) {
      walk(c, global[i]);
    }
  };
  for (int n : m.scenes.at(0).nodes) {
    walk(n, Eigen::Matrix4d::Identity());
  }
  return global;
}

/// Morph target weights of mesh node `node` at keyframe k: the animation's `weights` channel
/// for the node, else the mesh's default weights, else zeros (one per target).
inline std::vector<double> morph_weights(const tinygltf::Model& m, int node, std::size_t k) {
  const tinygltf::Mesh& mesh = m.meshes.at(std::size_t(m.nodes.at(std::size_t(node)).mesh));
  const std::size_t nt = mesh.primitives.at(0).targets.size();
  std::vector<double> w = mesh.weights;
  w.resize(nt, 0.0);
  for (const tinygltf::AnimationChannel& ch : m.animations.at(0).channels) {
    if (ch.target_path == "weights" && ch.target_node == node) {
      const tinygltf::AnimationSampler& sm = m.animations[0].samplers.at(std::size_t(ch.sampler));
      const std::vector<double> out = read_accessor(m, sm.output);
      require(out.size() >= nt * (k + 1), "weights channel too short");
      w.assign(out.begin() + std::ptrdiff_t(nt * k), out.begin() + std::ptrdiff_t(nt * (k + 1)));
    }
  }
  return w;
}

/// Posed vertices (glTF frame) of mesh node `node` at keyframe k, morphed then skinned from
/// the file (glTF's order).
inline Eigen::MatrixX3d glb_posed(const tinygltf::Model& m, int node, std::size_t k) {
  const tinygltf::Node& n = m.nodes.at(std::size_t(node));
  const tinygltf::Primitive& prim = m.meshes.at(std::size_t(n.mesh)).primitives.at(0);
  const std::vector<double> pos = read_accessor(m, prim.attributes.at("POSITION"));
  const Eigen::Index nv = Eigen::Index(pos.size() / 3);
  Eigen::MatrixX3d v(nv, 3);
  for (Eigen::Index i = 0; i < nv; ++i) {
    v.row(i) << pos[std::size_t(3 * i)], pos[std::size_t(3 * i + 1)], pos[std::size_t(3 * i + 2)];
  }
  const std::vector<double> mw = morph_weights(m, node, k);
  for (std::size_t t = 0; t < prim.targets.size(); ++t) {
    const std::vector<double> d = read_accessor(m, prim.targets[t].at("POSITION"));
    require(d.size() == pos.size(), "morph target size");
    for (Eigen::Index i = 0; i < nv; ++i) {
      for (int c = 0; c < 3; ++c) {
        v(i, c) += mw[t] * d[std::size_t(3 * i + c)];
      }
    }
  }
  if (n.skin < 0) {
    return v;
  }
  const tinygltf::Skin& skin = m.skins.at(std::size_t(n.skin));
  const std::vector<double> ibm = read_accessor(m, skin.inverseBindMatrices);
  const std::vector<Eigen::Matrix4d> global = node_globals(m, k);
  std::vector<Eigen::Matrix4d> skinning;
  for (std::size_t j = 0; j < skin.joints.size(); ++j) {
    Eigen::Matrix4d inv;
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) {
        inv(r, c) = ibm[16 * j + std::size_t(4 * c + r)]; // column-major
      }
    }
    skinning.push_back(global[std::size_t(skin.joints[j])] * inv);
  }
  const std::vector<double> joints = read_accessor(m, prim.attributes.at("JOINTS_0"));
  const std::vector<double> weights = read_accessor(m, prim.attributes.at("WEIGHTS_0"));
  Eigen::MatrixX3d out(nv, 3);
  for (Eigen::Index i = 0; i < nv; ++i) {
    Eigen::Vector4d acc = Eigen::Vector4d::Zero();
    for (std::size_t c = 0; c < 4; ++c) {
      const std::size_t at = std::size_t(4 * i) + c;
      acc += weights[at] * (skinning[std::size_t(joints[at])] * v.row(i).transpose().homogeneous());
    }
    out.row(i) = acc.head<3>().transpose();
  }
  return out;
}

inline int node_named(const tinygltf::Model& m, const std::string& name) {
  for (std::size_t n = 0; n < m.nodes.size(); ++n) {
    if (m.nodes[n].name == name) {
      return int(n);
    }
  }
  throw std::runtime_error("no node " + name);
}

// ---- summaries, for checks by other programs ----------------------------------------------

/// What an exported file holds: joint names, scene meshes with vertex counts, keyframe times.
struct FileSummary {
  std::vector<std::string> joints;
  std::vector<std::pair<std::string, Eigen::Index>> meshes;
  std::vector<double> times; ///< seconds
};

inline FileSummary summarize(Dae& dae) {
  FileSummary f;
  DaeSkeleton s = skeleton(dae);
  require(s.root != nullptr, "no root joint");
  f.joints.push_back(s.root->Attribute("name"));
  for (XMLElement* n = s.root->FirstChildElement("node"); n; n = n->NextSiblingElement("node")) {
    f.joints.push_back(n->Attribute("name"));
  }
  XMLElement* scene = dae.named("visual_scene").at(0);
  for (XMLElement* n = scene->FirstChildElement("node"); n; n = n->NextSiblingElement("node")) {
    if (std::string(n->Attribute("type")) == "NODE") {
      f.meshes.emplace_back(n->Attribute("name"), dae_posed(dae, n->Attribute("name"), 0).rows());
    }
  }
  const std::vector<XMLElement*> samplers = dae.named("sampler");
  require(!samplers.empty(), "no animation sampler");
  f.times = dae.floats(dae.input(samplers[0], "INPUT"));
  return f;
}

inline FileSummary summarize(const tinygltf::Model& m) {
  FileSummary f;
  require(m.skins.size() == 1, "expected one skin");
  for (int j : m.skins[0].joints) {
    f.joints.push_back(m.nodes.at(std::size_t(j)).name);
  }
  for (const tinygltf::Node& n : m.nodes) {
    if (n.mesh >= 0) {
      const tinygltf::Primitive& prim = m.meshes.at(std::size_t(n.mesh)).primitives.at(0);
      f.meshes.emplace_back(
          n.name, Eigen::Index(m.accessors.at(std::size_t(prim.attributes.at("POSITION"))).count));
    }
  }
  require(m.animations.size() == 1 && !m.animations[0].samplers.empty(), "expected one animation");
  f.times = read_accessor(m, m.animations[0].samplers[0].input);
  return f;
}

} // namespace artimate::test
