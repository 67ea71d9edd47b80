#include "rig/armature.h"

#include "core/error.h"
#include "core/file_io.h"

#include <graphviz/cgraph.h>

#include <algorithm>
#include <memory>
#include <mutex>
#include <regex>

namespace artimate::rig {

namespace {

// cgraph is not reentrant: its error handler, error level and error count are process-wide,
// and its parser (flex/bison) keeps global state. One parse at a time, from agmemread to
// agclose, holds this mutex; the messages collected meanwhile are that parse's.
std::mutex& cgraph_mutex() {
  static std::mutex m;
  return m;
}

// cgraph reports errors through a process-wide callback; collect them while one parse runs
// (under cgraph_mutex()).
std::string& last_cgraph_error() {
  static std::string message;
  return message;
}

int collect_cgraph_error(char* text) {
  last_cgraph_error() += text ? text : "";
  return 0;
}

struct GraphCloser {
  void operator()(Agraph_t* g) const { agclose(g); }
};

bool truthy(const std::string& v) {
  std::string s = v;
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s == "true" || s == "1" || s == "yes";
}

std::string first_line(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) {
    s.pop_back();
  }
  const auto nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

} // namespace

int ArmatureGraph::find_node(std::string_view name) const {
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].name == name) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

ArmatureGraph parse_armature_dot(std::string_view text, const std::filesystem::path& file) {
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos) {
    throw FormatError(file, "empty file, expected a GraphViz digraph");
  }
  // Declared before `graph`, so agclose() runs while the lock is still held.
  const std::lock_guard<std::mutex> lock(cgraph_mutex());
  last_cgraph_error().clear();
  agusererrf previous = agseterrf(collect_cgraph_error);
  agseterr(AGERR);
  agreseterrors();
  const std::string copy(text);
  std::unique_ptr<Agraph_t, GraphCloser> graph(agmemread(copy.c_str()));
  agseterrf(previous);
  if (!graph || agerrors() > 0) {
    std::string message = first_line(last_cgraph_error());
    if (message.rfind("Error: ", 0) == 0) {
      message.erase(0, 7);
    }
    std::smatch m;
    static const std::regex line_re("line ([0-9]+)");
    if (std::regex_search(message, m, line_re)) {
      throw FormatError::at_line(file, std::stoll(m[1].str()), "GraphViz: " + message);
    }
    throw FormatError(file, "GraphViz could not parse the file" +
                                (message.empty() ? std::string() : ": " + message));
  }
  Agraph_t* g = graph.get();
  if (!agisdirected(g)) {
    throw FormatError(file, "the armature must be a digraph (parent -> child), found an "
                            "undirected graph");
  }

  ArmatureGraph out;
  out.source = file;
  std::vector<Agnode_t*> handles;
  for (Agnode_t* n = agfstnode(g); n; n = agnxtnode(g, n)) {
    ArmatureNode node;
    node.name = agnameof(n);
    for (Agsym_t* sym = agnxtattr(g, AGNODE, nullptr); sym; sym = agnxtattr(g, AGNODE, sym)) {
      const char* value = agxget(n, sym);
      if (value && *value) {
        node.attributes[sym->name] = value;
      }
    }
    if (auto it = node.attributes.find("fixed"); it != node.attributes.end()) {
      node.is_fixed = truthy(it->second);
    }
    if (auto it = node.attributes.find("attach"); it != node.attributes.end()) {
      if (it->second != "jaw" && !it->second.empty()) {
        throw FormatError(file, "node " + node.name + ": attach=\"" + it->second +
                                    "\" is not supported (expected attach=jaw)");
      }
      node.is_jaw_attached = it->second == "jaw";
    }
    out.nodes.push_back(std::move(node));
    handles.push_back(n);
  }
  if (out.nodes.empty()) {
    throw FormatError(file, "the graph has no nodes");
  }
  auto index_of = [&](Agnode_t* n) {
    return static_cast<int>(std::find(handles.begin(), handles.end(), n) - handles.begin());
  };
  std::vector<int> parent(out.nodes.size(), -1);
  for (std::size_t i = 0; i < handles.size(); ++i) {
    for (Agedge_t* e = agfstout(g, handles[i]); e; e = agnxtout(g, e)) {
      const int p = index_of(agtail(e));
      const int c = index_of(aghead(e));
      const std::string edge = out.nodes[p].name + " -> " + out.nodes[c].name;
      if (p == c) {
        throw FormatError(file, "edge " + edge + " is a self loop; the armature must be a tree");
      }
      if (parent[c] == p) {
        throw FormatError(file, "edge " + edge + " appears twice");
      }
      if (parent[c] >= 0) {
        throw FormatError(file, "node " + out.nodes[c].name + " has two parents (" +
                                    out.nodes[parent[c]].name + " and " + out.nodes[p].name +
                                    "); the armature must be a tree");
      }
      parent[c] = p;
      out.edges.emplace_back(p, c);
    }
  }
  std::vector<int> roots;
  for (std::size_t i = 0; i < parent.size(); ++i) {
    if (parent[i] < 0) {
      roots.push_back(static_cast<int>(i));
    }
  }
  if (roots.empty()) {
    throw FormatError(file, "the graph has no root (every node has a parent: there is a "
                            "cycle through " + out.nodes[0].name + ")");
  }
  if (roots.size() > 1) {
    throw FormatError(file, "the graph has " + std::to_string(roots.size()) + " roots (" +
                                out.nodes[roots[0]].name + ", " + out.nodes[roots[1]].name +
                                (roots.size() > 2 ? ", ..." : "") +
                                "); the armature must be a tree with one root");
  }
  // With one root and at most one parent per node, a node not reachable from the root
  // lies on a cycle.
  std::vector<char> reached(out.nodes.size(), 0);
  std::vector<int> stack{roots[0]};
  reached[roots[0]] = 1;
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    for (const auto& [p, c] : out.edges) {
      if (p == n && !reached[c]) {
        reached[c] = 1;
        stack.push_back(c);
      }
    }
  }
  for (std::size_t i = 0; i < reached.size(); ++i) {
    if (!reached[i]) {
      throw FormatError(file, "node " + out.nodes[i].name + " lies on a cycle (" +
                                  out.nodes[parent[i]].name + " -> " + out.nodes[i].name +
                                  " ...); the armature must be a tree");
    }
  }
  // Root first: put the root at index 0 of a stable order is not needed; callers use edges.
  return out;
}

ArmatureGraph read_armature_dot(const std::filesystem::path& file) {
  return parse_armature_dot(read_file(file), file);
}

int Armature::find_bone(std::string_view name) const {
  for (std::size_t i = 0; i < bones.size(); ++i) {
    if (bones[i].name == name) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

std::vector<int> Armature::children(int bone) const {
  std::vector<int> out;
  for (std::size_t i = 0; i < bones.size(); ++i) {
    if (bones[i].parent == bone) {
      out.push_back(static_cast<int>(i));
    }
  }
  return out;
}

Armature build_armature(const ArmatureGraph& graph, const std::vector<mesh::Landmark>& seeds,
                        const BuildArmatureOptions& options) {
  const std::string where = graph.source.empty() ? std::string("armature") : graph.source.string();
  auto seed_of = [&](const ArmatureNode& node) -> Eigen::Vector3d {
    for (const auto& s : seeds) {
      if (s.name == node.name) {
        if (!s.position.allFinite()) {
          throw InputError(where + ": node " + node.name + ": its seed is not finite");
        }
        return s.position;
      }
    }
    std::string names;
    for (const auto& s : seeds) {
      names += (names.empty() ? "" : ", ") + s.name;
    }
    throw InputError(where + ": node " + node.name + " has no seed (seeds: " +
                     (names.empty() ? std::string("none") : names) + ")");
  };

  std::vector<int> parent_of(graph.nodes.size(), -1);
  for (const auto& [p, c] : graph.edges) {
    parent_of[c] = p;
  }
  int root = -1;
  for (std::size_t i = 0; i < parent_of.size(); ++i) {
    if (parent_of[i] < 0) {
      root = static_cast<int>(i);
    }
  }
  if (root < 0) {
    throw InputError(where + ": armature graph has no root");
  }

  Armature arm;
  const ArmatureNode& root_node = graph.nodes[root];
  arm.root_node = root_node.name;
  arm.root_position = seed_of(root_node);
  arm.is_root_fixed = root_node.is_fixed;
  arm.is_root_jaw_attached = root_node.is_jaw_attached;

  // Breadth-first from the root so parents precede children; bone of node n = edge into n.
  std::vector<int> bone_of_node(graph.nodes.size(), -1);
  std::vector<int> queue{root};
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const int n = queue[q];
    for (const auto& [p, c] : graph.edges) {
      if (p != n) {
        continue;
      }
      const ArmatureNode& child = graph.nodes[c];
      Bone bone;
      bone.name = child.name;
      bone.head_node = graph.nodes[p].name;
      bone.parent = bone_of_node[p];
      bone.head = seed_of(graph.nodes[p]);
      bone.tail = seed_of(child);
      bone.length = (bone.tail - bone.head).norm();
      if (!(bone.length >= options.min_bone_length)) {
        throw InputError(where + ": bone " + bone.head_node + " -> " + bone.name + " is " +
                         std::to_string(bone.length * 1e3) + " mm long (seeds coincide; at least " +
                         std::to_string(options.min_bone_length * 1e3) + " mm needed)");
      }
      const Eigen::Vector3d y = (bone.tail - bone.head) / bone.length;
      // Roll: x towards the model's right (−y) where possible, else towards +x (forward).
      Eigen::Vector3d ref(0.0, -1.0, 0.0);
      if (std::abs(y.dot(ref)) > 0.95) {
        ref = Eigen::Vector3d(1.0, 0.0, 0.0);
      }
      const Eigen::Vector3d x = (ref - ref.dot(y) * y).normalized();
      const Eigen::Vector3d z = x.cross(y);
      bone.rest_rotation.col(0) = x;
      bone.rest_rotation.col(1) = y;
      bone.rest_rotation.col(2) = z;
      bone.is_fixed = child.is_fixed;
      bone.is_jaw_attached = child.is_jaw_attached;
      bone_of_node[c] = static_cast<int>(arm.bones.size());
      arm.bones.push_back(std::move(bone));
      queue.push_back(c);
    }
  }
  return arm;
}

Eigen::Vector3d long_axis(const Armature& armature) {
  Eigen::Vector3d best = Eigen::Vector3d::UnitX();
  double best_d = 0.0;
  for (const Bone& b : armature.bones) {
    const Eigen::Vector3d d = b.tail - armature.root_position;
    if (d.norm() > best_d) {
      best_d = d.norm();
      best = d / d.norm();
    }
  }
  return best;
}

} // namespace artimate::rig
