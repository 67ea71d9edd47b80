#include "compare/volume.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace artimate::compare {

namespace {

std::string number(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

} // namespace

VolumeSeriesStats volume_series_stats(double rest_volume_m3,
                                      const std::vector<double>& volumes_m3) {
  if (!std::isfinite(rest_volume_m3) || rest_volume_m3 <= 0.0) {
    throw InputError("volume_series_stats: rest volume " + number(rest_volume_m3) +
                     " m³; expected a finite volume > 0 (a negative one means inverted faces)");
  }
  if (volumes_m3.empty()) {
    throw InputError("volume_series_stats: no frames; expected at least one volume");
  }
  for (std::size_t f = 0; f < volumes_m3.size(); ++f) {
    if (!std::isfinite(volumes_m3[f])) {
      throw InputError("volume_series_stats: volume of frame " + std::to_string(f) + " is " +
                       number(volumes_m3[f]) + " m³; expected a finite volume");
    }
  }
  VolumeSeriesStats s;
  s.rest_volume_m3 = rest_volume_m3;
  s.num_frames = volumes_m3.size();
  s.min_ratio = s.max_ratio = volumes_m3[0] / rest_volume_m3;
  double sum = 0.0;
  for (std::size_t f = 0; f < volumes_m3.size(); ++f) {
    const double r = volumes_m3[f] / rest_volume_m3;
    sum += r;
    // Strict comparisons keep the first frame of a tie.
    if (r < s.min_ratio) {
      s.min_ratio = r;
      s.min_frame = f;
    }
    if (r > s.max_ratio) {
      s.max_ratio = r;
      s.max_frame = f;
    }
  }
  s.mean_ratio = sum / static_cast<double>(volumes_m3.size());
  return s;
}

} // namespace artimate::compare
