#pragma once
/// \file
/// \brief `artimate web`: a bundle as a self-contained static site that plays it in a browser.
///
/// The site (written atomically, like the bundle itself):
///
///     index.html         the viewer page (3-D view, timeline, midsagittal panel)
///     viewer.js          three.js + GLTFLoader + OrbitControls + the viewer, one classic
///                        script (bundled from web/src by esbuild at build time, embedded
///                        in the library: no network at view time)
///     data.js            `window.ARTIMATE_SITE = {...}`: the model, audio and per-frame data
///                        as base64, so that the page works from file:// (browsers refuse
///                        fetch() of local files) as well as from any static server
///     model.glb          the bundle's model, byte for byte
///     audio.wav          when the bundle has audio
///     segmentation.lab   when the bundle has a segmentation
///
/// data.js also carries the coils, IK targets and virtual coils (metres, model frame) and,
/// per frame, the tongue's shape measures computed by compare/shape.h through
/// pipeline::BundleScenes (the same numbers as `artimate render --measure`), so the page
/// computes none of the library's measures itself.

#include "core/progress.h"
#include "pipeline/bundle.h"

#include <filesystem>
#include <string>
#include <vector>

namespace artimate::web {

struct SiteOptions {
  bool replace = false;   ///< replace an existing site folder (else it is an OutputExistsError)
  /// Tongue measures colouring the 3-D view (compare::shape_measure_names()); empty: none.
  std::vector<std::string> measures{"displacement_mm", "asymmetry_mm", "groove_depth_mm"};
  std::string title;      ///< page title; empty: "Artimate — <bundle name>"
  /// How far the segmentation may run past the audio's end before it is an error, seconds.
  double segmentation_tolerance_s = 0.01;
};

struct SiteResult {
  std::vector<std::string> files;    ///< written, relative to the site folder
  std::vector<std::string> warnings; ///< sentences for the user (no audio, no coils, ...)
  std::int64_t data_bytes = 0;       ///< size of data.js
};

/// \brief Writes the site for `bundle` into `dir` (created; its parent must exist).
///
/// Everything is checked before anything is written; on failure `dir` is left as it was.
/// \param bundle a loaded bundle (pipeline::load_bundle(), `dir` set: model.glb, audio.wav
///   and segmentation.lab are copied from it) or a produced one (model.glb written from
///   `bundle.model` with rig::gltf_binary())
/// \throws IoError when the bundle's model.glb is missing or a file cannot be read or
///   written; OutputExistsError when `dir` exists and !options.replace; InputError for an
///   unknown measure, an audio file that is not a readable WAV, or a segmentation that ends
///   more than options.segmentation_tolerance_s after the audio (naming both times)
SiteResult write_site(const pipeline::Bundle& bundle, const std::filesystem::path& dir,
                      const SiteOptions& options = {}, const ProgressCallback& progress = {});

/// \brief The viewer's static files (index.html, viewer.js) as embedded at build time.
/// \throws InputError for an unknown name
std::string_view site_asset(std::string_view name);

} // namespace artimate::web
