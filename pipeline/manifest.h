#pragma once
/// \file
/// \brief Internal to pipeline/: the bundle's manifest.json parsed and type-checked into
/// plain values, before load_bundle() (pipeline/bundle.h) matches it against model.glb.
///
/// Every member is checked for its JSON type here, so a damaged manifest ends in a
/// FormatError naming the file and the member (or the byte of a syntax error), never in an
/// exception of the JSON library.

#include "pipeline/config.h"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace artimate::pipeline {

struct ManifestPart {
  std::string name;
  PartBinding binding = PartBinding::fixed;
  std::optional<std::int64_t> num_vertices; ///< "vertices", when given
  std::optional<std::int64_t> num_faces;    ///< "faces", when given
  bool is_tongue = false;                   ///< "tongue": true
};

struct ManifestCoil {
  std::string channel; ///< "coil"
  std::string role;    ///< "role", as written ("tongue", "fixed", "jaw", "reference")
  std::string node;    ///< "node" ("" when absent)
  std::optional<Eigen::Vector3d> seed; ///< "seed_m", metres
};

struct ManifestTongueFrame {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< midsagittal plane point, metres
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY(); ///< midsagittal plane normal
  Eigen::Vector3d long_axis = Eigen::Vector3d::UnitX();
  double plane_fit_rms_m = 0.0;
};

struct Manifest {
  std::int64_t format_version = 2;
  double frame_rate_hz = 0.0;               ///< finite, > 0
  std::string name;                         ///< "" when absent
  std::optional<std::int64_t> num_frames;
  std::vector<std::string> files;           ///< the string entries of "files"
  std::optional<std::string> virtual_coils_skinning; ///< "skinning"."virtual_coils"
  std::optional<std::vector<ManifestPart>> parts;    ///< "parts", when given
  std::optional<ManifestTongueFrame> tongue_frame;   ///< "tongue"."midsagittal_plane" ...
  std::vector<ManifestCoil> coils;
};

/// \brief Parses and checks manifest.json's text.
/// \param file names the manifest in messages
/// \throws FormatError naming `file` and the byte (syntax) or the member (type, value)
Manifest parse_manifest(std::string_view text, const std::filesystem::path& file);

} // namespace artimate::pipeline
