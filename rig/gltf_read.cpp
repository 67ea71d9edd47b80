#include "rig/gltf_read.h"

#include "core/error.h"
#include "core/file_io.h"
#include "core/text.h"
#include "rig/gltf.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace artimate::rig {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr std::uint32_t kMagic = 0x46546C67u;     // "glTF"
constexpr std::uint32_t kChunkJson = 0x4E4F534Au; // "JSON"
constexpr std::uint32_t kChunkBin = 0x004E4942u;  // "BIN\0"
constexpr int kFloat = 5126;
constexpr int kUnsignedByte = 5121;
constexpr int kUnsignedShort = 5123;
constexpr int kUnsignedInt = 5125;

std::uint32_t u32_at(std::string_view b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) {
    v = (v << 8) | static_cast<unsigned char>(b[at + static_cast<std::size_t>(i)]);
  }
  return v;
}

int component_size(int type) {
  switch (type) {
  case kUnsignedByte:
    return 1;
  case kUnsignedShort:
    return 2;
  case kUnsignedInt:
  case kFloat:
    return 4;
  default:
    return 0;
  }
}

std::string component_name(int type) {
  switch (type) {
  case kUnsignedByte:
    return "UNSIGNED_BYTE";
  case kUnsignedShort:
    return "UNSIGNED_SHORT";
  case kUnsignedInt:
    return "UNSIGNED_INT";
  case kFloat:
    return "FLOAT";
  default:
    return "component type " + std::to_string(type);
  }
}

int type_width(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  if (type == "MAT4") return 16;
  return 0;
}

/// A decoded accessor: `count` elements of `width` values each, row-major, as doubles.
struct Values {
  std::size_t count = 0;
  int width = 0;
  std::vector<double> v;
  double at(std::size_t i, int c) const { return v[i * static_cast<std::size_t>(width) + static_cast<std::size_t>(c)]; }
};

class GlbReader {
public:
  GlbReader(std::string_view bytes, const fs::path& file) : bytes_(bytes), file_(file) {}

  SkinnedModel read() {
    parse_container();
    return build();
  }

private:
  [[noreturn]] void fail(const std::string& msg) const { throw FormatError(file_, msg); }

  // ---- GLB container ------------------------------------------------------------------

  void parse_container() {
    const std::size_t size = bytes_.size();
    if (size < 12) {
      fail("truncated: " + std::to_string(size) + " bytes, a GLB file starts with a 12-byte header");
    }
    if (u32_at(bytes_, 0) != kMagic) {
      throw FormatError::at_byte(file_, 0, "not a binary glTF file (the first 4 bytes are not 'glTF')");
    }
    const std::uint32_t version = u32_at(bytes_, 4);
    if (version != 2) {
      throw FormatError::at_byte(file_, 4, "GLB version " + std::to_string(version) + ", expected 2");
    }
    const std::uint64_t length = u32_at(bytes_, 8);
    if (length > size) {
      fail("truncated: the GLB header says " + std::to_string(length) + " bytes, the file has " +
           std::to_string(size));
    }
    if (length < size) {
      throw FormatError::at_byte(file_, static_cast<std::int64_t>(length),
                                 std::to_string(size - length) +
                                     " bytes after the end the GLB header gives (" +
                                     std::to_string(length) + " bytes)");
    }
    if (size < 20) {
      fail("truncated: no JSON chunk after the GLB header");
    }
    const std::uint64_t json_length = u32_at(bytes_, 12);
    if (u32_at(bytes_, 16) != kChunkJson) {
      throw FormatError::at_byte(file_, 16, "the first GLB chunk is not of type JSON");
    }
    if (json_length > size - 20) {
      throw FormatError::at_byte(file_, 12,
                                 "truncated: the JSON chunk is " + std::to_string(json_length) +
                                     " bytes, " + std::to_string(size - 20) + " remain");
    }
    std::size_t at = 20 + static_cast<std::size_t>(json_length);
    const std::string_view text = bytes_.substr(20, static_cast<std::size_t>(json_length));
    try {
      doc_ = json::parse(text.begin(), text.end());
    } catch (const json::exception& e) {
      throw FormatError::at_byte(file_, 20, std::string("the JSON chunk is not valid JSON: ") + e.what());
    }
    while (at % 4 != 0 && at < size) {
      ++at; // chunks are 4-byte aligned; tolerate a writer that did not pad
    }
    if (at + 8 <= size) {
      const std::uint64_t bin_length = u32_at(bytes_, at);
      if (u32_at(bytes_, at + 4) != kChunkBin) {
        throw FormatError::at_byte(file_, static_cast<std::int64_t>(at + 4),
                                   "the second GLB chunk is not of type BIN");
      }
      if (bin_length > size - at - 8) {
        throw FormatError::at_byte(file_, static_cast<std::int64_t>(at),
                                   "truncated: the BIN chunk is " + std::to_string(bin_length) +
                                       " bytes, " + std::to_string(size - at - 8) + " remain");
      }
      bin_ = bytes_.substr(at + 8, static_cast<std::size_t>(bin_length));
      has_bin_ = true;
    } else if (at < size) {
      throw FormatError::at_byte(file_, static_cast<std::int64_t>(at),
                                 "truncated: an incomplete chunk header after the JSON chunk");
    }
    if (!doc_.is_object()) {
      fail("the JSON chunk is not a JSON object");
    }
  }

  // ---- checked JSON access ------------------------------------------------------------

  const json& member(const json& o, const std::string& where, const char* key) const {
    if (!o.is_object()) {
      fail(where + " is not a JSON object");
    }
    const auto it = o.find(key);
    if (it == o.end()) {
      fail(where + " has no '" + key + "'");
    }
    return *it;
  }
  const json* optional_member(const json& o, const std::string& where, const char* key) const {
    if (!o.is_object()) {
      fail(where + " is not a JSON object");
    }
    const auto it = o.find(key);
    return it == o.end() ? nullptr : &*it;
  }
  const json& array(const json& o, const std::string& where, const char* key) const {
    const json& a = member(o, where, key);
    if (!a.is_array()) {
      fail(where + "." + key + " is not an array");
    }
    return a;
  }
  /// Element `index` of the top-level array `key` (e.g. "accessors").
  const json& top(const char* key, std::int64_t index, const std::string& who) const {
    const json* a = optional_member(doc_, "the glTF JSON", key);
    if (a == nullptr || !a->is_array() || index < 0 ||
        static_cast<std::uint64_t>(index) >= a->size()) {
      fail(who + " refers to " + key + "[" + std::to_string(index) + "], which does not exist");
    }
    return (*a)[static_cast<std::size_t>(index)];
  }
  std::int64_t integer(const json& v, const std::string& what) const {
    if (!v.is_number_integer()) {
      fail(what + " is not an integer");
    }
    if (v.is_number_unsigned()) {
      const std::uint64_t u = v.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
        fail(what + " is out of range");
      }
      return static_cast<std::int64_t>(u);
    }
    return v.get<std::int64_t>();
  }
  std::int64_t index_member(const json& o, const std::string& where, const char* key) const {
    const std::int64_t i = integer(member(o, where, key), where + "." + key);
    if (i < 0) {
      fail(where + "." + key + " is negative (" + std::to_string(i) + ")");
    }
    return i;
  }
  double number(const json& v, const std::string& what) const {
    if (!v.is_number()) {
      fail(what + " is not a number");
    }
    const double d = v.get<double>();
    if (!std::isfinite(d)) {
      fail(what + " is not finite");
    }
    return d;
  }
  bool boolean(const json& v, const std::string& what) const {
    if (!v.is_boolean()) {
      fail(what + " is not true or false");
    }
    return v.get<bool>();
  }
  std::string string(const json& v, const std::string& what) const {
    if (!v.is_string()) {
      fail(what + " is not a string");
    }
    return v.get<std::string>();
  }
  std::vector<double> numbers(const json& v, std::size_t n, const std::string& what) const {
    if (!v.is_array() || v.size() != n) {
      fail(what + " is not an array of " + std::to_string(n) + " numbers");
    }
    std::vector<double> out(n);
    for (std::size_t i = 0; i < n; ++i) {
      out[i] = number(v[i], what + "[" + std::to_string(i) + "]");
    }
    return out;
  }
  Eigen::Vector3d vec3(const json& v, const std::string& what) const {
    const std::vector<double> a = numbers(v, 3, what);
    return {a[0], a[1], a[2]};
  }

  // ---- accessors ----------------------------------------------------------------------

  /// Decodes accessor `index` (used for `who`), which must have `type` and one of the
  /// component types in `components`.
  Values values(std::int64_t index, const std::string& who, const std::string& type,
                std::initializer_list<int> components) const {
    const std::string where = "accessors[" + std::to_string(index) + "] (" + who + ")";
    const json& a = top("accessors", index, who);
    if (optional_member(a, where, "sparse") != nullptr) {
      fail(where + " is sparse, which Artimate does not write");
    }
    const int width = type_width(string(member(a, where, "type"), where + ".type"));
    if (width != type_width(type) || string(member(a, where, "type"), where + ".type") != type) {
      fail(where + " has type " + string(member(a, where, "type"), where + ".type") +
           ", expected " + type);
    }
    const std::int64_t ct = integer(member(a, where, "componentType"), where + ".componentType");
    if (std::find(components.begin(), components.end(), ct) == components.end()) {
      std::string list;
      for (int c : components) {
        list += (list.empty() ? "" : " or ") + component_name(c);
      }
      fail(where + " has " + component_name(static_cast<int>(ct)) + " components, expected " + list);
    }
    const int csize = component_size(static_cast<int>(ct));
    const std::uint64_t count = static_cast<std::uint64_t>(index_member(a, where, "count"));
    std::uint64_t offset = 0;
    if (optional_member(a, where, "byteOffset") != nullptr) {
      offset = static_cast<std::uint64_t>(index_member(a, where, "byteOffset"));
    }
    const std::int64_t view_index = index_member(a, where, "bufferView");
    const std::string vwhere = "bufferViews[" + std::to_string(view_index) + "] (" + who + ")";
    const json& view = top("bufferViews", view_index, where);
    if (index_member(view, vwhere, "buffer") != 0) {
      fail(vwhere + " is not in buffer 0 (the GLB's BIN chunk)");
    }
    if (!has_bin_) {
      fail(vwhere + ": the file has no BIN chunk");
    }
    std::uint64_t view_offset = 0;
    if (optional_member(view, vwhere, "byteOffset") != nullptr) {
      view_offset = static_cast<std::uint64_t>(index_member(view, vwhere, "byteOffset"));
    }
    const std::uint64_t view_length = static_cast<std::uint64_t>(index_member(view, vwhere, "byteLength"));
    const std::uint64_t bin = bin_.size();
    if (view_offset > bin || view_length > bin - view_offset) {
      fail(vwhere + " (bytes " + std::to_string(view_offset) + " + " + std::to_string(view_length) +
           ") runs past the BIN chunk's " + std::to_string(bin) + " bytes");
    }
    const std::uint64_t element = static_cast<std::uint64_t>(csize) * static_cast<std::uint64_t>(width);
    std::uint64_t stride = element;
    if (const json* s = optional_member(view, vwhere, "byteStride")) {
      const std::int64_t st = integer(*s, vwhere + ".byteStride");
      if (st < static_cast<std::int64_t>(element) || st > 252) {
        fail(vwhere + ".byteStride is " + std::to_string(st) + ", expected " +
             std::to_string(element) + "..252");
      }
      stride = static_cast<std::uint64_t>(st);
    }
    if (count > 0) {
      // offset + stride·(count − 1) + element ≤ view_length, without overflow.
      if (offset > view_length || count - 1 > (view_length - offset) / stride ||
          stride * (count - 1) + element > view_length - offset) {
        fail(where + ": " + std::to_string(count) + " elements at byte " + std::to_string(offset) +
             " do not fit " + vwhere + " (" + std::to_string(view_length) + " bytes)");
      }
    }
    Values out;
    out.count = static_cast<std::size_t>(count);
    out.width = width;
    out.v.resize(out.count * static_cast<std::size_t>(width));
    const char* base = bin_.data() + view_offset + offset;
    for (std::size_t i = 0; i < out.count; ++i) {
      const char* e = base + i * stride;
      for (int c = 0; c < width; ++c) {
        const char* p = e + c * csize;
        double x = 0.0;
        switch (ct) {
        case kFloat:
          x = load_f32(p, true);
          break;
        case kUnsignedByte:
          x = static_cast<unsigned char>(*p);
          break;
        case kUnsignedShort:
          x = static_cast<unsigned char>(p[0]) | (static_cast<unsigned char>(p[1]) << 8);
          break;
        default:
          x = static_cast<double>(u32_at(std::string_view(p, 4), 0));
          break;
        }
        out.v[i * static_cast<std::size_t>(width) + static_cast<std::size_t>(c)] = x;
      }
    }
    return out;
  }

  // ---- the model ----------------------------------------------------------------------

  Armature read_armature(const json& a) const {
    Armature arm;
    const json& root = member(a, "extras.artimate", "root");
    arm.root_node = string(member(root, "extras.artimate.root", "name"), "extras.artimate.root.name");
    arm.root_position = vec3(member(root, "extras.artimate.root", "position"),
                             "extras.artimate.root.position");
    arm.is_root_fixed = boolean(member(root, "extras.artimate.root", "is_fixed"),
                                "extras.artimate.root.is_fixed");
    arm.is_root_jaw_attached = boolean(member(root, "extras.artimate.root", "is_jaw_attached"),
                                       "extras.artimate.root.is_jaw_attached");
    const json& bones = array(a, "extras.artimate", "bones");
    if (bones.empty()) {
      fail("extras.artimate.bones is empty (the armature needs at least one bone)");
    }
    for (std::size_t i = 0; i < bones.size(); ++i) {
      const std::string w = "extras.artimate.bones[" + std::to_string(i) + "]";
      const json& b = bones[i];
      Bone bone;
      bone.name = string(member(b, w, "name"), w + ".name");
      bone.head_node = string(member(b, w, "head_node"), w + ".head_node");
      const std::int64_t parent = integer(member(b, w, "parent"), w + ".parent");
      if (parent < -1 || parent >= static_cast<std::int64_t>(i)) {
        fail(w + ".parent is " + std::to_string(parent) + ", expected −1 or an earlier bone (< " +
             std::to_string(i) + ")");
      }
      bone.parent = static_cast<int>(parent);
      bone.head = vec3(member(b, w, "head"), w + ".head");
      bone.tail = vec3(member(b, w, "tail"), w + ".tail");
      bone.length = number(member(b, w, "length"), w + ".length");
      const std::vector<double> r = numbers(member(b, w, "rest_rotation"), 9, w + ".rest_rotation");
      for (int row = 0; row < 3; ++row) {
        for (int col = 0; col < 3; ++col) {
          bone.rest_rotation(row, col) = r[static_cast<std::size_t>(3 * row + col)];
        }
      }
      bone.is_fixed = boolean(member(b, w, "is_fixed"), w + ".is_fixed");
      bone.is_jaw_attached = boolean(member(b, w, "is_jaw_attached"), w + ".is_jaw_attached");
      arm.bones.push_back(std::move(bone));
    }
    return arm;
  }

  std::string node_name(const json& node, const std::string& where) const {
    const json* n = optional_member(node, where, "name");
    return n == nullptr ? std::string() : string(*n, where + ".name");
  }

  SkinnedModel build() {
    const json& asset = member(doc_, "the glTF JSON", "asset");
    const std::string version = string(member(asset, "asset", "version"), "asset.version");
    if (version != "2.0") {
      fail("asset.version is '" + version + "', expected '2.0'");
    }
    const json& nodes = array(doc_, "the glTF JSON", "nodes");
    if (nodes.empty()) {
      fail("no nodes (expected the root joint, the bones, the Jaw and the parts)");
    }
    const json* extras = optional_member(asset, "asset", "extras");
    const json* ours = extras != nullptr && extras->is_object()
                           ? optional_member(*extras, "asset.extras", "artimate")
                           : nullptr;
    if (ours == nullptr) {
      fail("not written by Artimate: asset has no extras.artimate (the armature, rest "
           "frames and frame rate that rig::write_gltf stores there)");
    }
    const json& a = *ours;
    const std::int64_t format_version =
        integer(member(a, "extras.artimate", "format_version"), "extras.artimate.format_version");
    if (format_version != 1) {
      fail("extras.artimate.format_version is " + std::to_string(format_version) +
           ", this reader knows version 1");
    }
    SkinnedModel model;
    model.armature = read_armature(a);
    const Armature& arm = model.armature;
    model.jaw_joint_head = vec3(member(a, "extras.artimate", "jaw_joint_head"),
                                "extras.artimate.jaw_joint_head");
    model.animation.frame_rate_hz =
        number(member(a, "extras.artimate", "frame_rate_hz"), "extras.artimate.frame_rate_hz");
    if (!(model.animation.frame_rate_hz > 0.0)) {
      fail("extras.artimate.frame_rate_hz is " + std::to_string(model.animation.frame_rate_hz) +
           ", expected > 0");
    }
    model.animation.start_time_s =
        number(member(a, "extras.artimate", "start_time_s"), "extras.artimate.start_time_s");
    const bool y_up = boolean(member(a, "extras.artimate", "y_up"), "extras.artimate.y_up");
    const Eigen::Matrix3d to_model = gltf_from_model(y_up).transpose();
    const json& skinned_flags = array(a, "extras.artimate", "part_is_skinned");

    // Joints: node 0 the root, nodes 1..B+1 the bones and the Jaw, in skin order.
    const std::vector<ExportJoint> joints = export_joints(arm);
    const std::size_t nb = arm.bones.size();
    const std::size_t root = nb + 1;
    if (nodes.size() < root + 1) {
      fail(std::to_string(nodes.size()) + " nodes, expected at least " + std::to_string(root + 1) +
           " (the root joint, " + std::to_string(nb) + " bones and the Jaw)");
    }
    for (std::size_t j = 0; j < root; ++j) {
      const std::string w = "nodes[" + std::to_string(j + 1) + "]";
      const std::string n = node_name(nodes[j + 1], w);
      if (n != joints[j].name) {
        fail(w + " is named '" + n + "', expected joint '" + joints[j].name + "'");
      }
    }
    if (node_name(nodes[0], "nodes[0]") != arm.root_node) {
      fail("nodes[0] is named '" + node_name(nodes[0], "nodes[0]") + "', expected the root joint '" +
           arm.root_node + "'");
    }

    // Scene: the root joint, then the part nodes.
    std::int64_t scene_index = 0;
    if (const json* s = optional_member(doc_, "the glTF JSON", "scene")) {
      scene_index = integer(*s, "scene");
    }
    const json& scene = top("scenes", scene_index, "the default scene");
    const std::string sw = "scenes[" + std::to_string(scene_index) + "]";
    if (const json* n = optional_member(scene, sw, "name")) {
      model.name = string(*n, sw + ".name");
    }
    const json& scene_nodes = array(scene, sw, "nodes");
    if (scene_nodes.empty() || integer(scene_nodes[0], sw + ".nodes[0]") != 0) {
      fail(sw + ".nodes does not start with the root joint (node 0)");
    }
    if (skinned_flags.size() != scene_nodes.size() - 1) {
      fail("extras.artimate.part_is_skinned has " + std::to_string(skinned_flags.size()) +
           " entries for " + std::to_string(scene_nodes.size() - 1) + " part nodes in " + sw);
    }
    bool skin_checked = false;
    for (std::size_t p = 1; p < scene_nodes.size(); ++p) {
      const std::int64_t ni = integer(scene_nodes[p], sw + ".nodes[" + std::to_string(p) + "]");
      const std::string nw = "nodes[" + std::to_string(ni) + "]";
      const json& node = top("nodes", ni, sw);
      const bool skinned =
          boolean(skinned_flags[p - 1], "extras.artimate.part_is_skinned[" + std::to_string(p - 1) + "]");
      mesh::SurfaceMesh part;
      part.name = node_name(node, nw);
      const std::string who = "part '" + part.name + "' (" + nw + ")";
      const std::int64_t mi = index_member(node, nw, "mesh");
      const json& m = top("meshes", mi, nw);
      const std::string mw = "meshes[" + std::to_string(mi) + "]";
      const json& prims = array(m, mw, "primitives");
      if (prims.size() != 1) {
        fail(mw + " (" + who + ") has " + std::to_string(prims.size()) + " primitives, expected 1");
      }
      const json& prim = prims[0];
      const std::string pw = mw + ".primitives[0]";
      if (const json* mode = optional_member(prim, pw, "mode")) {
        if (integer(*mode, pw + ".mode") != 4) {
          fail(pw + ".mode is not TRIANGLES (4)");
        }
      }
      const json& attributes = member(prim, pw, "attributes");
      const Values pos = values(index_member(attributes, pw + ".attributes", "POSITION"),
                                who + " POSITION", "VEC3", {kFloat});
      part.vertices.resize(static_cast<Eigen::Index>(pos.count), 3);
      for (std::size_t v = 0; v < pos.count; ++v) {
        const Eigen::Vector3d g(pos.at(v, 0), pos.at(v, 1), pos.at(v, 2));
        part.vertices.row(static_cast<Eigen::Index>(v)) = (to_model * g).transpose();
      }
      const Values idx = values(index_member(prim, pw, "indices"), who + " indices", "SCALAR",
                                {kUnsignedByte, kUnsignedShort, kUnsignedInt});
      if (idx.count % 3 != 0) {
        fail(who + ": " + std::to_string(idx.count) + " indices, not a multiple of 3");
      }
      part.faces.resize(static_cast<Eigen::Index>(idx.count / 3), 3);
      for (std::size_t i = 0; i < idx.count; ++i) {
        if (idx.v[i] >= static_cast<double>(pos.count)) {
          fail(who + ": index " + std::to_string(static_cast<std::uint64_t>(idx.v[i])) + " (entry " +
               std::to_string(i) + ") beyond its " + std::to_string(pos.count) + " vertices");
        }
        part.faces(static_cast<Eigen::Index>(i / 3), static_cast<Eigen::Index>(i % 3)) =
            static_cast<int>(idx.v[i]);
      }

      const json* skin = optional_member(node, nw, "skin");
      if (skinned && skin == nullptr) {
        fail(who + " is skinned (extras.artimate.part_is_skinned) but its node has no skin");
      }
      if (!skinned && skin != nullptr) {
        fail(who + " is static (extras.artimate.part_is_skinned) but its node has a skin");
      }
      std::optional<SkinWeights> weights;
      if (skinned) {
        const std::int64_t si = integer(*skin, nw + ".skin");
        if (!skin_checked) {
          check_skin(si, nb);
          skin_checked = true;
        }
        weights = read_weights(attributes, pw + ".attributes", who, pos.count, nb);
      }
      if (const json* targets = optional_member(prim, pw, "targets")) {
        if (!targets->is_array()) {
          fail(pw + ".targets (" + who + ") is not an array of morph targets");
        }
        for (std::size_t ti = 0; ti < targets->size(); ++ti) {
          SkinnedModel::MorphTarget mt;
          mt.name = "morph" + std::to_string(ti);
          if (const json* extras = optional_member(m, mw, "extras")) {
            if (const json* tn = optional_member(*extras, mw + ".extras", "targetNames")) {
              if (tn->is_array() && tn->size() == targets->size()) {
                mt.name = string((*tn)[ti], mw + ".extras.targetNames[" + std::to_string(ti) + "]");
              }
            }
          }
          mt.part = static_cast<int>(model.parts.size());
          const std::string tw = pw + ".targets[" + std::to_string(ti) + "]";
          const Values d = values(index_member((*targets)[ti], tw, "POSITION"),
                                  who + " morph target POSITION", "VEC3", {kFloat});
          if (d.count != pos.count) {
            fail(who + ": the morph target has " + std::to_string(d.count) + " displacements for " +
                 std::to_string(pos.count) + " vertices");
          }
          mt.displacements.resize(static_cast<Eigen::Index>(d.count), 3);
          for (std::size_t v = 0; v < d.count; ++v) {
            const Eigen::Vector3d g(d.at(v, 0), d.at(v, 1), d.at(v, 2));
            mt.displacements.row(static_cast<Eigen::Index>(v)) = (to_model * g).transpose();
          }
          morph_nodes_.push_back(ni);
          morph_slots_.push_back({ti, targets->size()});
          model.morph_targets.push_back(std::move(mt));
        }
      }
      model.parts.push_back(std::move(part));
      model.weights.push_back(std::move(weights));
    }
    if (model.parts.empty()) {
      fail(sw + " has no part nodes (meshes)");
    }

    read_animation(model);

    try {
      require_valid_model(model);
    } catch (const InputError& e) {
      fail(std::string("the model read back is not valid: ") + e.what());
    }
    return model;
  }

  void check_skin(std::int64_t si, std::size_t nb) const {
    const std::string w = "skins[" + std::to_string(si) + "]";
    const json& skin = top("skins", si, "a part node");
    const json& joints = array(skin, w, "joints");
    if (joints.size() != nb + 2) {
      fail(w + " has " + std::to_string(joints.size()) + " joints, expected " +
           std::to_string(nb + 2) + " (the bones, the Jaw, the root)");
    }
    for (std::size_t j = 0; j < joints.size(); ++j) {
      const std::int64_t expected = j == nb + 1 ? 0 : static_cast<std::int64_t>(j + 1);
      if (integer(joints[j], w + ".joints[" + std::to_string(j) + "]") != expected) {
        fail(w + ".joints[" + std::to_string(j) + "] is not node " + std::to_string(expected) +
             " (joints are the bones, the Jaw, then the root)");
      }
    }
  }

  SkinWeights read_weights(const json& attributes, const std::string& aw, const std::string& who,
                           std::size_t nv, std::size_t nb) const {
    const json* jw = optional_member(attributes, aw, "JOINTS_0");
    const json* ww = optional_member(attributes, aw, "WEIGHTS_0");
    if (jw == nullptr || ww == nullptr) {
      fail(who + " is skinned but has no " + std::string(jw == nullptr ? "JOINTS_0" : "WEIGHTS_0"));
    }
    const Values js = values(integer(*jw, aw + ".JOINTS_0"), who + " JOINTS_0", "VEC4",
                             {kUnsignedByte, kUnsignedShort});
    const Values ws = values(integer(*ww, aw + ".WEIGHTS_0"), who + " WEIGHTS_0", "VEC4", {kFloat});
    if (js.count != nv || ws.count != nv) {
      fail(who + ": " + std::to_string(js.count) + " JOINTS_0 and " + std::to_string(ws.count) +
           " WEIGHTS_0 entries for " + std::to_string(nv) + " vertices");
    }
    SkinWeights out;
    out.num_bones = static_cast<int>(nb);
    out.vertices.resize(nv);
    for (std::size_t v = 0; v < nv; ++v) {
      std::vector<std::pair<int, double>> list;
      for (int k = 0; k < 4; ++k) {
        const double w = ws.at(v, k);
        if (!(w >= 0.0) || !std::isfinite(w)) {
          fail(who + ": vertex " + std::to_string(v) + " has weight " + std::to_string(w) +
               " in slot " + std::to_string(k) + ", expected a finite value ≥ 0");
        }
        if (w == 0.0) {
          continue;
        }
        const int j = static_cast<int>(js.at(v, k));
        if (j > static_cast<int>(nb)) {
          fail(who + ": vertex " + std::to_string(v) + " has weight on joint " + std::to_string(j) +
               ", expected a bone (0.." + std::to_string(nb - 1) + ") or the Jaw (" +
               std::to_string(nb) + ")");
        }
        auto it = std::find_if(list.begin(), list.end(), [j](const auto& e) { return e.first == j; });
        if (it == list.end()) {
          list.emplace_back(j, w);
        } else {
          it->second += w;
        }
      }
      if (list.empty()) {
        fail(who + ": vertex " + std::to_string(v) + " has no positive weight");
      }
      std::sort(list.begin(), list.end(), [](const auto& x, const auto& y) {
        return x.second != y.second ? x.second > y.second : x.first < y.first;
      });
      double total = 0.0;
      for (const auto& e : list) {
        total += e.second;
      }
      VertexInfluences& vi = out.vertices[v];
      for (std::size_t k = 0; k < list.size(); ++k) {
        vi.index[k] = list[k].first;
        vi.weight[k] = list[k].second / total;
      }
    }
    return out;
  }

  void read_animation(SkinnedModel& model) const {
    const Armature& arm = model.armature;
    const std::size_t nb = arm.bones.size();
    const json& animations = array(doc_, "the glTF JSON", "animations");
    if (animations.empty()) {
      fail("no animation (expected one with the bones' and the Jaw's channels)");
    }
    const json& anim = animations[0];
    const json& channels = array(anim, "animations[0]", "channels");
    const json& samplers = array(anim, "animations[0]", "samplers");
    // Output accessor per (joint, path): translation 0, rotation 1, scale 2.
    std::vector<std::array<std::int64_t, 3>> outputs(nb + 1, {-1, -1, -1});
    std::int64_t input = -1;
    std::vector<std::int64_t> morph_inputs(morph_nodes_.size(), -1);
    std::vector<std::int64_t> morph_outputs(morph_nodes_.size(), -1);
    for (std::size_t c = 0; c < channels.size(); ++c) {
      const std::string cw = "animations[0].channels[" + std::to_string(c) + "]";
      const json& target = member(channels[c], cw, "target");
      const json* node = optional_member(target, cw + ".target", "node");
      if (node == nullptr) {
        continue;
      }
      const std::int64_t n = integer(*node, cw + ".target.node");
      const std::string path = string(member(target, cw + ".target", "path"), cw + ".target.path");
      if (path == "weights") {
        if (std::find(morph_nodes_.begin(), morph_nodes_.end(), n) == morph_nodes_.end()) {
          fail(cw + " animates the weights of node " + std::to_string(n) +
               ", which has no morph target");
        }
        const std::int64_t si = index_member(channels[c], cw, "sampler");
        if (si >= static_cast<std::int64_t>(samplers.size())) {
          fail(cw + ".sampler is " + std::to_string(si) + ", the animation has " +
               std::to_string(samplers.size()) + " samplers");
        }
        const std::string smw = "animations[0].samplers[" + std::to_string(si) + "]";
        for (std::size_t t = 0; t < morph_nodes_.size(); ++t) {
          if (morph_nodes_[t] == n) {
            morph_inputs[t] = index_member(samplers[static_cast<std::size_t>(si)], smw, "input");
            morph_outputs[t] = index_member(samplers[static_cast<std::size_t>(si)], smw, "output");
          }
        }
        continue;
      }
      const int slot = path == "translation" ? 0 : path == "rotation" ? 1 : path == "scale" ? 2 : -1;
      if (n < 1 || n > static_cast<std::int64_t>(nb + 1) || slot < 0) {
        continue; // not a joint channel this reader needs
      }
      const std::int64_t si = index_member(channels[c], cw, "sampler");
      if (si >= static_cast<std::int64_t>(samplers.size())) {
        fail(cw + ".sampler is " + std::to_string(si) + ", the animation has " +
             std::to_string(samplers.size()) + " samplers");
      }
      const json& sampler = samplers[static_cast<std::size_t>(si)];
      const std::string smw = "animations[0].samplers[" + std::to_string(si) + "]";
      const std::int64_t in = index_member(sampler, smw, "input");
      if (input < 0) {
        input = in;
      } else if (in != input) {
        fail(smw + ".input is accessor " + std::to_string(in) + ", expected the shared frame times (" +
             std::to_string(input) + ")");
      }
      outputs[static_cast<std::size_t>(n - 1)][static_cast<std::size_t>(slot)] =
          index_member(sampler, smw, "output");
    }
    const std::vector<ExportJoint> joints = export_joints(arm);
    for (std::size_t j = 0; j <= nb; ++j) {
      for (int s = 0; s < 3; ++s) {
        if (outputs[j][static_cast<std::size_t>(s)] < 0) {
          static const char* names[] = {"translation", "rotation", "scale"};
          fail("animations[0] has no " + std::string(names[s]) + " channel for joint '" +
               joints[j].name + "' (node " + std::to_string(j + 1) + ")");
        }
      }
    }
    const Values times = values(input, "frame times", "SCALAR", {kFloat});
    const std::size_t nf = times.count;
    if (nf == 0) {
      fail("the animation has no frames");
    }
    for (std::size_t k = 0; k < nf; ++k) {
      const float expected = static_cast<float>(double(k) / model.animation.frame_rate_hz);
      if (static_cast<float>(times.v[k]) != expected) {
        fail("frame time " + std::to_string(k) + " is " + format_float(static_cast<float>(times.v[k])) +
             " s, expected " + format_float(expected) + " s (frame / frame_rate_hz)");
      }
    }
    for (std::size_t t = 0; t < morph_nodes_.size(); ++t) {
      const std::string who = "morph target '" + model.morph_targets[t].name + "' (node " +
                              std::to_string(morph_nodes_[t]) + ")";
      if (morph_outputs[t] < 0) {
        fail("animations[0] has no weights channel for " + who);
      }
      if (morph_inputs[t] != input) {
        fail(who + ": its weights sampler's input is accessor " + std::to_string(morph_inputs[t]) +
             ", expected the shared frame times (" + std::to_string(input) + ")");
      }
      // Per frame, one weight per target of the node.
      const auto [slot, per_frame] = morph_slots_[t];
      const Values w = values(morph_outputs[t], who + " weights", "SCALAR", {kFloat});
      if (w.count != nf * per_frame) {
        fail(who + ": " + std::to_string(w.count) + " weights for " + std::to_string(nf) +
             " frame times × " + std::to_string(per_frame) + " targets");
      }
      model.morph_targets[t].weights.resize(nf);
      for (std::size_t k = 0; k < nf; ++k) {
        model.morph_targets[t].weights[k] = w.v[k * per_frame + slot];
      }
    }
    const std::vector<JointTransform> rest = joint_rest_transforms(arm, model.jaw_joint_head);
    const JointTransform& root = rest[nb + 1];
    const Eigen::Matrix3d forward = forward_joint_axes();
    model.animation.frames.assign(nf, rest_pose(arm));
    for (std::size_t j = 0; j <= nb; ++j) {
      const std::string who = "joint '" + joints[j].name + "'";
      const Values t = values(outputs[j][0], who + " translation", "VEC3", {kFloat});
      const Values r = values(outputs[j][1], who + " rotation", "VEC4", {kFloat});
      const Values s = values(outputs[j][2], who + " scale", "VEC3", {kFloat});
      if (t.count != nf || r.count != nf || s.count != nf) {
        fail(who + ": " + std::to_string(t.count) + "/" + std::to_string(r.count) + "/" +
             std::to_string(s.count) + " translation/rotation/scale keys for " +
             std::to_string(nf) + " frame times");
      }
      for (std::size_t k = 0; k < nf; ++k) {
        const Eigen::Vector3d lt(t.at(k, 0), t.at(k, 1), t.at(k, 2));
        Eigen::Quaterniond lq(r.at(k, 3), r.at(k, 0), r.at(k, 1), r.at(k, 2));
        const double norm = lq.norm();
        if (!std::isfinite(norm) || norm < 0.5 || norm > 1.5) {
          fail(who + ", frame " + std::to_string(k) + ": rotation quaternion of norm " +
               std::to_string(norm) + ", expected 1");
        }
        lq.coeffs() /= norm;
        const Eigen::Vector3d ls(s.at(k, 0), s.at(k, 1), s.at(k, 2));
        const Eigen::Vector3d head = root.translation + root.rotation * lt;
        const Eigen::Quaterniond q = (root.rotation * lq).normalized();
        rig::Pose& pose = model.animation.frames[k];
        if (j < nb) {
          if (std::abs(ls.x() - ls.z()) > 1e-6 * std::abs(ls.x())) {
            fail(who + ", frame " + std::to_string(k) + ": scale x " + std::to_string(ls.x()) +
                 " and z " + std::to_string(ls.z()) + " differ (a bone's lateral scale is one value)");
          }
          BoneState& b = pose.bones[j];
          b.head = head;
          b.rotation = q;
          b.stretch = ls.y();
          b.lateral_scale = ls.x();
        } else {
          if (std::abs(ls.x() - ls.y()) > 1e-6 * std::abs(ls.x()) ||
              std::abs(ls.x() - ls.z()) > 1e-6 * std::abs(ls.x())) {
            fail(who + ", frame " + std::to_string(k) + ": non-uniform scale (" + std::to_string(ls.x()) +
                 ", " + std::to_string(ls.y()) + ", " + std::to_string(ls.z()) +
                 "), the jaw scales uniformly");
          }
          // Jaw joint G = jaw ∘ T(h)·F, so jaw = G ∘ (T(h)·F)⁻¹ (see joint_pose_transforms()).
          RigidTransform& jaw = pose.jaw;
          jaw.rotation = q.toRotationMatrix() * forward.transpose();
          jaw.scale = ls.x();
          jaw.translation = head - jaw.scale * (jaw.rotation * model.jaw_joint_head);
        }
      }
    }
  }

  std::vector<std::int64_t> morph_nodes_; ///< node of each morph target read, in model order
  /// Per morph target read: its index among its node's targets, and their count.
  std::vector<std::pair<std::size_t, std::size_t>> morph_slots_;
  std::string_view bytes_;
  fs::path file_;
  json doc_;
  std::string_view bin_;
  bool has_bin_ = false;
};

} // namespace

SkinnedModel read_gltf_binary(std::string_view bytes, const std::filesystem::path& file) {
  return GlbReader(bytes, file).read();
}

SkinnedModel read_gltf(const std::filesystem::path& file) {
  const std::string bytes = read_file(file);
  return read_gltf_binary(bytes, file);
}

} // namespace artimate::rig
