#pragma once
/// \file
/// \brief The JSON of Artimate's typed results — the only place it is built: a bundle's
/// manifest.json and validation/report.json, and the preprocessing report that `compile`
/// and `ema convert` share (one set of keys). Lengths in mm, times in s, with the unit in
/// the key; statistics that are NaN are null.

#include "ema/preprocess.h"
#include "pipeline/bundle.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace artimate::pipeline {

/// \brief {"frames_in", "rate_hz_in", "bad_samples", "rms_checked", "repair": {...},
/// "head_correction": {...}, "smoothing": {...}, "resampling": {...}}; steps that did not
/// run are left out.
nlohmann::json to_json(const ema::PreprocessReport& report);

/// \brief validation/report.json: fidelity, IK, weights, volume, preprocessing, the
/// volume correction, warnings. \param with_vtk whether vtk/ is written
/// \throws InputError when the bundle has no production record
nlohmann::json report_json(const Bundle& bundle, bool with_vtk);

/// \brief manifest.json with the file list. Sources and options appear when the bundle has
/// a production record.
nlohmann::json manifest_json(const Bundle& bundle, const std::vector<std::string>& files, bool with_vtk);

/// \brief Which skinning and correction each output carries ("exports", "model.dae",
/// "model.glb", "virtual_coils", "tongue_volume", "vtk").
nlohmann::json skinning_json(const Bundle& bundle, bool with_vtk);

} // namespace artimate::pipeline
