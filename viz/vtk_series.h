#pragma once
/// \file
/// \brief VTK XML files for ParaView: surfaces (`.vtp`) and tetrahedral volumes (`.vtu`) with
/// named point and cell arrays, and `.pvd` time series that bind them to times in seconds.
///
/// Files are written with VTK's own XML writers (raw appended binary: exact and fast; point
/// coordinates as Float64 unless VtkWriteOptions::float32), so any VTK reader opens them. Positions are written in the unit the caller chooses through
/// `VtkWriteOptions::scale` (metres by default; the bundle writes millimetres and says so in
/// the field data `unit`). Every writer is atomic (core/file_io.h): a file appears complete
/// or not at all.

#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <vector>

namespace artimate::viz {

/// \brief A named data array: `components` values per point (or per cell), row-major,
/// `values.size() == components · count`. Integer-valued data (a bone index) may be stored
/// as `Int32` by setting `integer`.
struct DataArray {
  std::string name;
  int components = 1;
  std::vector<double> values;
  bool integer = false; ///< write as Int32 (values must be integral)
};

struct VtkWriteOptions {
  double scale = 1.0;  ///< positions are multiplied by this (1000 → millimetres)
  std::string unit = "m"; ///< written as field data "unit" (a string array)
  double time_s = 0.0; ///< written as field data "TimeValue" (ParaView reads it)
  bool write_time = false; ///< whether to write TimeValue
  /// Float32 point coordinates and non-integer arrays instead of Float64: half the bytes,
  /// about 7 significant digits (6e-6 mm at 100 mm), plenty for display. Values beyond
  /// float range are an InputError.
  bool float32 = false;
  /// Int32 connectivity and offsets instead of VTK's 64-bit ids (exact whenever the mesh has
  /// fewer than 2^31 corner references; larger meshes keep 64-bit ids).
  bool int32_ids = false;
};

/// \brief Writes a triangle surface as `.vtp`.
/// \param vertices #V×3 positions (metres, model frame)
/// \param faces #F×3 vertex indices
/// \param point_data arrays of #V tuples each; \param cell_data arrays of #F tuples each
/// \throws InputError when an array's size does not match (naming the array), an index is
///         out of range or a value is not finite; IoError when the file cannot be written
void write_vtp(const std::filesystem::path& path, const Eigen::MatrixX3d& vertices,
               const Eigen::MatrixX3i& faces, const std::vector<DataArray>& point_data,
               const std::vector<DataArray>& cell_data, const VtkWriteOptions& options = {});

/// \brief Writes a tetrahedral mesh as `.vtu` (VTK_TETRA cells).
/// \param vertices #V×3 positions (metres), \param tets #T×4 vertex indices
/// \throws as write_vtp()
void write_vtu(const std::filesystem::path& path, const Eigen::MatrixX3d& vertices,
               const Eigen::MatrixX4i& tets, const std::vector<DataArray>& point_data,
               const std::vector<DataArray>& cell_data, const VtkWriteOptions& options = {});

/// \brief One dataset of a `.pvd` collection.
struct PvdEntry {
  double time_s = 0.0; ///< timestep, seconds
  int part = 0;        ///< ParaView's part index (one per surface part)
  std::string name;    ///< the part's name (written as the `name` attribute)
  std::string file;    ///< path relative to the .pvd file, '/' separated
};

/// \brief The text of a `.pvd` collection listing `entries` in the given order.
std::string pvd_text(const std::vector<PvdEntry>& entries);

/// \brief Writes pvd_text() atomically. \throws IoError
void write_pvd(const std::filesystem::path& path, const std::vector<PvdEntry>& entries);

} // namespace artimate::viz
