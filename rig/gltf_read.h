#pragma once
/// \file
/// \brief Reader of the glTF 2.0 binary (`.glb`) files written by rig/gltf.h: rebuilds the
/// SkinnedModel (parts, skin weights, armature, animation, Jaw joint) for the viewer, the
/// renderer, the volume audit and synthesis, which start from a bundle's model.glb.
///
/// What comes from where:
///   - parts: one per scene node with a mesh, in scene order, named after the node; vertices
///     (POSITION, float32) converted back to the model frame (rig::gltf_from_model()ᵀ), faces
///     from the indices; landmarks are not stored and come back empty;
///   - weights: from JOINTS_0 / WEIGHTS_0 of parts whose node has the skin (nullopt for
///     static parts), largest first, renormalised to sum 1 in double precision;
///   - armature, Jaw joint head, frame rate and start time: exact (double precision) from the
///     root joint node's `extras.artimate`, which only Artimate's writer puts there;
///   - animation: per frame, the bones' head, rotation, stretch and lateral scale and the
///     jaw's rigid motion from the translation/rotation/scale channels (float32).
/// Hence skinning the model read back reproduces rig/skinning.h's LBS of the original within
/// float32 precision (about 1e-8 m for a tongue-sized model).

#include "rig/export.h"

#include <filesystem>
#include <string_view>

namespace artimate::rig {

/// \brief Parses GLB bytes written by write_gltf() / gltf_binary().
/// \param file names the source in error messages
/// \throws FormatError naming `file` (and the byte offset or the JSON path) when the bytes are
///         not a GLB (magic, version, truncated length, chunk layout), the JSON is not glTF 2.0,
///         the file was not written by Artimate (no `extras.artimate` on node 0, or an
///         unsupported format version), or something the model needs is missing or
///         inconsistent (a skin for a skinned part, an accessor out of its buffer, joints that
///         do not match the bones, an animation channel, a frame time) — the message says what.
SkinnedModel read_gltf_binary(std::string_view bytes, const std::filesystem::path& file);

/// \brief Reads and parses a `.glb` file (see read_gltf_binary()).
/// \throws IoError if the file cannot be read; FormatError as read_gltf_binary()
SkinnedModel read_gltf(const std::filesystem::path& file);

} // namespace artimate::rig
