#pragma once
/// \file
/// \brief Armatures: the editable graph read from GraphViz `.dot` (`ArmatureGraph`) and the
/// validated rest-pose skeleton built from it and the seeds (`Armature`).
///
/// Each edge parent → child of the graph is a bone from the parent's seed (head) to the
/// child's seed (tail), named after the child, as in the 2012 paper's rig. The graph must be
/// a tree with one root. Node attributes: `fixed=true` (the node's seed does not move; its
/// bones are not driven by IK) and `attach=jaw` (the node follows the jaw's rigid motion).

#include "mesh/surface_mesh.h"

#include <Eigen/Geometry>

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace artimate::rig {

struct ArmatureNode {
  std::string name;
  bool is_fixed = false;        ///< attribute fixed=true
  bool is_jaw_attached = false; ///< attribute attach=jaw
  std::map<std::string, std::string> attributes; ///< all non-empty attributes as written
};

/// \brief The armature as written in the `.dot` file: nodes and parent → child edges.
struct ArmatureGraph {
  std::vector<ArmatureNode> nodes;
  std::vector<std::pair<int, int>> edges; ///< (parent, child) node indices
  std::filesystem::path source;           ///< the file it came from, for messages
  int find_node(std::string_view name) const;
};

/// \brief Parses GraphViz text with GraphViz's own cgraph library and checks it is a tree.
/// \throws FormatError naming `file` (and the line, for syntax errors) when the text is not a
///         graph, is undirected, or is not a tree with one root (cycle, two roots, a node
///         with two parents, a self loop, a repeated edge) — the message names the nodes.
ArmatureGraph parse_armature_dot(std::string_view text, const std::filesystem::path& file);
/// \brief Reads and parses a `.dot` file. \throws IoError, FormatError.
ArmatureGraph read_armature_dot(const std::filesystem::path& file);

/// \brief One bone of the rest pose, from its parent node's seed to its own node's seed.
struct Bone {
  std::string name;        ///< the child node's name (e.g. "TTipC")
  std::string head_node;   ///< the parent node's name
  int parent = -1;         ///< index of the parent bone, -1 for bones leaving the root node
  Eigen::Vector3d head = Eigen::Vector3d::Zero(); ///< metres, model frame
  Eigen::Vector3d tail = Eigen::Vector3d::Zero(); ///< metres, model frame
  double length = 0.0;     ///< |tail − head|, metres
  /// Rest orientation: columns are the bone's x, y, z axes in the model frame; y points
  /// head → tail (Blender's convention), x is as close as possible to the model's −y (right).
  Eigen::Matrix3d rest_rotation = Eigen::Matrix3d::Identity();
  bool is_fixed = false;        ///< the child node is fixed
  bool is_jaw_attached = false; ///< the child node follows the jaw
};

/// \brief A validated skeleton in rest pose; bones ordered parents before children.
struct Armature {
  std::string root_node;                          ///< name of the tree's root node
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero(); ///< its seed, metres
  bool is_root_fixed = false;
  bool is_root_jaw_attached = false;
  std::vector<Bone> bones;
  int find_bone(std::string_view name) const;
  /// Indices of the bones whose parent is `bone` (−1: bones leaving the root).
  std::vector<int> children(int bone) const;
};

struct BuildArmatureOptions {
  double min_bone_length = 1e-4; ///< metres; shorter bones are an error (coincident seeds)
};

/// \brief Builds the rest pose from the graph and the seeds (matched by node name).
/// \throws InputError naming the `.dot` file and the node when a node has no seed, or a
///         bone is shorter than `min_bone_length`.
Armature build_armature(const ArmatureGraph& graph, const std::vector<mesh::Landmark>& seeds,
                        const BuildArmatureOptions& options = {});

/// \brief The armature's long axis (for a tongue: root → tip): the unit direction from the
/// root to the bone tail farthest from it; +x for an armature without bones. A model whose
/// front is −x (ArtiSynth's) gets −x.
Eigen::Vector3d long_axis(const Armature& armature);

} // namespace artimate::rig
