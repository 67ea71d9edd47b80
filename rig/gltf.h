#pragma once
/// \file
/// \brief glTF 2.0 binary (`.glb`) writer of a skinned, animated model (web viewers, game
/// engines, Blender); passes the Khronos glTF validator without errors or warnings.
///
/// Layout (see rig/export.h for the joint hierarchy and why it is flat):
///   - frame: glTF is +Y up with the front facing +Z; with GltfOptions::y_up (default) every
///     position, normal and joint is written in the glTF frame (X, Y, Z) = (y, z, x) of the
///     model frame (x forward, y left, z up), gltf_from_model(); metres, float32;
///   - nodes: the root joint (static, a scene root) with the bone and Jaw joints as children
///     (their rest transforms as TRS), then one node per part, each a scene root without a
///     transform (a skinned mesh's node transform is ignored by glTF);
///   - one mesh per part, one triangle primitive: POSITION (with min/max), NORMAL (unit),
///     indices (UNSIGNED_SHORT or UNSIGNED_INT), and for skinned parts JOINTS_0
///     (UNSIGNED_BYTE, or UNSIGNED_SHORT beyond 256 joints) and WEIGHTS_0 (FLOAT, summing
///     to 1 in float32; unused slots joint 0 weight 0);
///   - one skin shared by the skinned parts: joints in export_joints() order, skeleton =
///     the root, inverseBindMatrices = inverse rest transforms (in the glTF frame);
///   - one animation: per bone and the Jaw a translation, rotation and scale channel (its
///     transform relative to the root), LINEAR, at the frame times k / frame_rate_hz
///     seconds (one shared input accessor with min/max); successive rotation quaternions
///     kept in one hemisphere so that interpolation takes the short way;
///   - SkinnedModel::morph_targets (the volume correction, rig/volume_correction.h): POSITION
///     morph targets of their part's primitive (names in the mesh's extras.targetNames)
///     and a `weights` channel on the part's node at the same frame times. Morph targets
///     apply before skinning, so under LBS a displacement D with weight w adds w·D in the
///     rest pose, exactly what the corrector computes.
///   - the asset's `extras.artimate`: what the joints cannot carry exactly (bone
///     tree, rest frames and lengths in double precision, fixed/jaw attributes, the Jaw
///     joint's head, frame rate, which parts are skinned), read back by rig/gltf_read.h.
/// Names are written as given (bones, parts, the model name for the scene, skin and
/// animation). The bytes are deterministic.

#include "rig/export.h"

#include <Eigen/Core>

#include <filesystem>
#include <string>

namespace artimate::rig {

struct GltfOptions {
  /// Convert the model frame (z up, x forward) to glTF's (Y up, +Z forward); false writes
  /// the model frame as it is.
  bool y_up = true;
};

/// \brief The rotation taking model-frame coordinates to glTF-frame ones: (x, y, z) ↦
/// (y, z, x), i.e. rows (0 1 0; 0 0 1; 1 0 0). Identity when `y_up` is false.
Eigen::Matrix3d gltf_from_model(bool y_up = true);

/// \brief The GLB (binary glTF) bytes of `model`.
/// \throws InputError as require_valid_model(), or if there are more than 65,536 joints
std::string gltf_binary(const SkinnedModel& model, const GltfOptions& options = {});

/// \brief Writes gltf_binary() to `path` atomically (temporary file + rename); on any
/// error nothing is written and an existing file is left as it was.
/// \throws InputError as gltf_binary(); IoError if the file cannot be written
void write_gltf(const SkinnedModel& model, const std::filesystem::path& path,
                const GltfOptions& options = {});

} // namespace artimate::rig
