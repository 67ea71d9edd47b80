#pragma once
/// \file
/// \brief The one conversion between the file-level `Recording` and the in-memory
/// `PointTrajectories` (core/trajectories.h) the rest of Artimate works on.

#include "core/trajectories.h"
#include "ema/recording.h"

#include <string>
#include <vector>

namespace artimate::ema {

/// \brief The channels `channels` of `recording` as points named `names` (the channel names
/// when `names` is empty): positions where the sample is valid and finite, NaN elsewhere;
/// unit axes from the orientations when the recording has them (NaN where invalid).
/// Same rate, time origin and frame count as the recording.
/// \throws InputError for an unknown channel (listing the channels) or a names list of
///         another length
PointTrajectories to_trajectories(const Recording& recording, const std::vector<std::string>& channels,
                                  const std::vector<std::string>& names = {});

/// \brief A recording with one channel per point (same names, rate and time origin): valid
/// where the position is finite; orientations from the axes when there are axes. No quality
/// values (QualityKind::none); metadata empty (the caller adds what the file should say).
Recording to_recording(const PointTrajectories& trajectories);

} // namespace artimate::ema
