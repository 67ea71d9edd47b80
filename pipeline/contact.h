#pragma once
/// \file
/// \brief The bundle's tongue against its rigid parts (compare/contact.h): which parts, how
/// they move, and the skinned animation's penetration per frame, as a player shows it
/// (rig::Poser with the morph targets, the bundle's analysis method).

#include "compare/contact.h"
#include "core/progress.h"
#include "pipeline/bundle.h"
#include "viz/plot.h"

#include <cstdint>
#include <vector>

namespace artimate::pipeline {

/// \brief A ContactMeter over every part of the bundle except the tongue: parts bound to
/// the jaw follow it, the others are fixed in the head frame.
/// \throws InputError (require_skinned_tongue; a part without faces)
compare::ContactMeter bundle_contact_meter(const Bundle& bundle, const compare::ContactOptions& options = {});

/// \brief Penetration of the skinned tongue into each rigid part at `frames` (in order).
/// \param threads workers (0: one per core)
/// \throws InputError for a frame out of range
compare::ContactSeries skinned_contact(const Bundle& bundle, const compare::ContactMeter& meter,
                                       const std::vector<std::int64_t>& frames, int threads = 0,
                                       const ProgressCallback& progress = {});

/// \brief The first segmentation tier's non-empty intervals, for plots over time.
std::vector<viz::PlotSegment> plot_segments(const Bundle& bundle);

/// \brief penetration.png-style curves: one per part, depth in mm (NaN where not measured).
void plot_penetration(const compare::ContactSeries& series, const Bundle& bundle,
                      const std::filesystem::path& png, const std::string& title);

} // namespace artimate::pipeline
