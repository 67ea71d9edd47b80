#pragma once
/// \file
/// \brief Landmark pairs for registration (MRI model frame → EMA/model frame): reading them
/// from CSV, fitting a rigid or similarity transform (core/rigid.h), and moving meshes and
/// landmarks (seeds) with it.
///
/// CSV layout: `#` comments and blank lines anywhere; a header row naming the columns
/// `name`, `source_x`, `source_y`, `source_z`, `target_x`, `target_y`, `target_z` (also
/// `src_*`/`dst_*`; a unit suffix such as `source_x_mm` sets the unit of that point set)
/// and optionally `weight`; one pair per row; comma, semicolon or tab separated. Without a
/// suffix or an option the coordinates are millimetres.

#include "core/rigid.h"
#include "core/units.h"
#include "mesh/surface_mesh.h"

#include <Eigen/Core>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace artimate::mesh {

/// \brief One landmark seen in both frames.
struct LandmarkPair {
  std::string name;
  Eigen::Vector3d source = Eigen::Vector3d::Zero(); ///< metres, source (MRI model) frame
  Eigen::Vector3d target = Eigen::Vector3d::Zero(); ///< metres, target (EMA/model) frame
  double weight = 1.0;                              ///< ≥ 0, relative
};

struct ReadLandmarkPairsOptions {
  std::optional<LengthUnit> unit; ///< unit of both point sets; overrides header suffixes
};

/// \brief Parses landmark-pair CSV text.
/// \param file names the text in messages
/// \throws FormatError naming `file` and the line for a missing header or column, a row
/// with the wrong number of fields, a non-numeric or non-finite coordinate, a negative
/// weight, an empty or duplicate name, invalid UTF-8, or no pair at all
std::vector<LandmarkPair> parse_landmark_pairs_csv(std::string_view text,
                                                   const std::filesystem::path& file,
                                                   const ReadLandmarkPairsOptions& options = {});

/// \brief Reads a landmark-pair CSV file. \throws IoError, FormatError (as above)
std::vector<LandmarkPair> read_landmark_pairs_csv(const std::filesystem::path& file,
                                                  const ReadLandmarkPairsOptions& options = {});

struct RegisterOptions {
  bool allow_scale = false; ///< fit a similarity (uniform scale) instead of a rigid transform
};

/// \brief The fitted transform and its residual per landmark.
struct LandmarkRegistration {
  RigidTransform transform;       ///< maps source points (metres) onto target points (metres)
  std::vector<std::string> names; ///< landmark names, in input order
  std::vector<double> residuals;  ///< |T(source_i) − target_i| per landmark, metres
  double rms = 0.0;               ///< weighted RMS of the residuals, metres
  double max = 0.0;               ///< largest residual, metres
};

/// \brief Least-squares rigid (or similarity) fit of the pairs (Kabsch / Umeyama).
/// \throws InputError for fewer than 3 pairs, collinear landmarks, a zero total weight or
/// non-finite values (the message names the problem)
LandmarkRegistration fit_landmark_pairs(const std::vector<LandmarkPair>& pairs,
                                        const RegisterOptions& options = {});

/// \brief Copy of `mesh` with vertices and landmarks mapped by `transform`. Orientation is
/// kept (a proper rotation and a positive scale preserve it).
/// \throws InputError if the transform's scale is not positive and finite
SurfaceMesh transform_mesh(const SurfaceMesh& mesh, const RigidTransform& transform);

/// \brief Copies of `landmarks` (seeds) mapped by `transform`, names kept.
std::vector<Landmark> transform_landmarks(const std::vector<Landmark>& landmarks,
                                          const RigidTransform& transform);

} // namespace artimate::mesh
