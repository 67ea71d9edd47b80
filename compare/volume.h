#pragma once
/// \file
/// \brief The range of the skinned tongue's V/V0 over an animation (the volumes come from
/// mesh::VolumeMeter, mesh/volume_meter.h).

#include "mesh/volume_meter.h"

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace artimate::compare {


/// \brief Range of the volume ratio V/V0 over an animation.
struct VolumeSeriesStats {
  double rest_volume_m3 = 0.0; ///< V0, m³
  std::size_t num_frames = 0;
  double min_ratio = 0.0;      ///< smallest V/V0
  double max_ratio = 0.0;      ///< largest V/V0
  double mean_ratio = 0.0;     ///< mean of V/V0 over the frames
  std::size_t min_frame = 0;   ///< first frame where V/V0 is smallest
  std::size_t max_frame = 0;   ///< first frame where V/V0 is largest
};

/// \brief Min, max and mean of V/V0 and the frames where min and max occur.
/// \param rest_volume_m3 V0, m³, finite and > 0 (a negative rest volume means inverted faces)
/// \param volumes_m3 per-frame volumes V, m³, finite; at least one frame
/// \throws InputError when V0 is not finite and > 0, the series is empty, or a volume is not
///         finite (naming the frame)
VolumeSeriesStats volume_series_stats(double rest_volume_m3, const std::vector<double>& volumes_m3);

} // namespace artimate::compare
