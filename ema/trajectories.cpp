#include "ema/trajectories.h"

#include "core/error.h"

#include <limits>

namespace artimate::ema {

PointTrajectories to_trajectories(const Recording& rec, const std::vector<std::string>& channels,
                                  const std::vector<std::string>& names) {
  if (!names.empty() && names.size() != channels.size()) {
    throw InputError("trajectories: " + std::to_string(names.size()) + " names for " +
                     std::to_string(channels.size()) + " channels");
  }
  std::vector<int> idx;
  for (const std::string& c : channels) {
    idx.push_back(rec.channel_index(c)); // throws naming the channels
  }
  PointTrajectories t(names.empty() ? channels : names, rec.num_frames(), rec.sample_rate_hz(),
                      rec.time_origin_s(), rec.has_orientation());
  for (std::int64_t f = 0; f < rec.num_frames(); ++f) {
    for (std::size_t k = 0; k < idx.size(); ++k) {
      const int c = idx[k];
      if (!rec.is_valid(f, c)) {
        continue; // stays NaN
      }
      t.position(f, static_cast<int>(k)) = rec.position(f, c);
      if (rec.has_orientation()) {
        t.axis(f, static_cast<int>(k)) = rec.orientation(f, c);
      }
    }
  }
  return t;
}

Recording to_recording(const PointTrajectories& t) {
  Recording r(t.names(), t.num_frames(), t.rate_hz());
  r.set_time_origin_s(t.start_time_s());
  const bool axes = t.has_axes();
  if (axes) {
    r.enable_orientation();
  }
  for (std::int64_t f = 0; f < t.num_frames(); ++f) {
    for (int p = 0; p < t.num_points(); ++p) {
      r.position(f, p) = t.position(f, p);
      r.set_valid(f, p, t.is_valid(f, p));
      if (axes) {
        r.orientation(f, p) = t.axis(f, p);
      }
    }
  }
  return r;
}

} // namespace artimate::ema
