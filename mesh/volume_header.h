#pragma once
/// \file
/// \brief The sizes an MRI volume's header declares (NIfTI-1/2 and Analyze 7.5, MetaImage,
/// NRRD), read by Artimate before VTK's readers see the file, so that a header declaring
/// more voxels than the file holds or than the memory limit (core/limits.h) allows is
/// refused with a message naming the file, the declared size and the limit — VTK would
/// otherwise try to allocate it (`std::bad_alloc`) or crash.
///
/// Only the fields that size the voxel data are read: the dimensions, the voxel type, the
/// number of components, where the data is (offset, detached file) and whether it is
/// compressed. Everything else is left to VTK's reader.

#include "mesh/mri_volume.h"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string_view>
#include <vector>

namespace artimate::mesh {

/// \brief What a volume header declares about its voxel data.
struct VolumeHeader {
  std::vector<std::int64_t> sizes;   ///< declared size of each axis (spatial, then components)
  std::uint64_t num_values = 0;      ///< product of `sizes` (values stored)
  std::uint64_t num_voxels = 0;      ///< product of the first three sizes (float each in Volume)
  std::uint64_t bytes_per_value = 1; ///< stored size of one value (1 when the type is unknown)
  std::uint64_t data_offset = 0;     ///< where the data starts in the data file, bytes
  std::optional<std::filesystem::path> data_file; ///< detached data; unset: in the header's file
  /// Least bytes one value takes in the data file: bytes_per_value for raw data, 1 for text
  /// (ASCII NRRD), 2 × bytes_per_value for hex, 0 when compressed (no bound from the size).
  double min_file_bytes_per_value = 1.0;
};

/// \brief Parses the header at the start of `bytes` (at least the header; the data may
/// follow or be cut off).
/// \param file names the file in messages and resolves detached data files
/// \throws FormatError naming the file when a size field is missing, not a number or
///         negative, or when the sizes overflow 64 bits
VolumeHeader parse_volume_header(std::string_view bytes, const std::filesystem::path& file,
                                 VolumeFormat format);

/// \brief Throws unless the declared data fits: `available` bytes of data (the data file's
/// size after data_offset) and the memory limit (the stored values plus one float per voxel).
/// \throws FormatError naming the file, the declared size, the file's size or the limit, and
///         how to raise the limit (ARTIMATE_MEMORY_LIMIT, --memory-limit)
void require_volume_fits(const VolumeHeader& header, const std::filesystem::path& file,
                         std::optional<std::uint64_t> available);

/// \brief Reads the header of the volume file `file` (NIfTI, MetaImage or NRRD; gzip-
/// compressed NIfTI through zlib), finds its data and calls require_volume_fits(). Other
/// formats return without checking.
/// \throws FormatError as require_volume_fits(); IoError when the file cannot be read
void check_volume_file(const std::filesystem::path& file, VolumeFormat format);

} // namespace artimate::mesh
