#pragma once
/// \file
/// \brief `compile`: the production path (the 2012 paper's "model compiler"). An EMA
/// recording and a static model go in; a self-contained bundle (pipeline/bundle.h) comes out.
///
/// produce() is a short orchestration of typed stages, each in the room that owns it:
///   read and check every input (pipeline) → EMA preprocessing (ema::preprocess) → IK
///   targets and jaw motion (ik::targets_from_coils) → bone-heat weights
///   (rig::bone_heat_weights) → IK over the animation (ik::solve_animation) → optional
///   volume correction as morph targets (rig::correct_animation_volume) → posing, virtual
///   coils and tongue volume (rig::Poser, rig::bind_surface_points) → fidelity statistics
///   (compare/). It runs in memory and writes nothing; compile() = produce() + write_bundle().

#include "core/progress.h"
#include "pipeline/bundle.h"
#include "pipeline/config.h"

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace artimate::pipeline {

/// \brief Runs the production path on `config` in memory: reads and checks every input,
/// preprocesses the recording, builds the rig, solves IK per frame and measures fidelity and
/// volume. Writes nothing.
/// \throws InputError, FormatError, IoError, TopologyError with messages naming the file and
///         the place (unknown coil names, a seed missing for a node, a .dot that is not a
///         tree, a tongue that is not closed, an empty recording, VTK frames beyond the
///         recording ...).
Bundle produce(const Config& config, const ProgressCallback& progress = {});

/// \brief The output frames vtk/ gets for `config` and `num_frames` frames:
/// output.vtk_frames (sorted, once each), or every output.vtk_every-th frame from 0.
/// \throws InputError for a listed frame out of range, or vtk_every < 1
VtkOutput vtk_output(const Config& config, std::int64_t num_frames);

struct CompileOptions {
  bool replace = false; ///< replace an existing bundle folder
  /// compile_default() only: edits the embedded default's configuration before it is
  /// compiled; unset = as generated.
  std::function<void(Config&)> adjust_default;
};

struct CompileResult {
  std::filesystem::path bundle_dir;   ///< the bundle folder
  Bundle bundle;                      ///< what was written
  std::vector<std::string> files;     ///< paths written, relative to the bundle
};

/// \brief Runs the production path on `config`: produce(), then the bundle is written to
/// `<config.output.dir>/<config.name>/` (with `vtk/` when config.output.vtk).
/// \throws as produce(); IoError when the bundle folder exists and !options.replace (checked
///         before any work) or cannot be written.
CompileResult compile(const Config& config, const CompileOptions& options = {},
                      const ProgressCallback& progress = {});

/// \brief `artimate compile` with no arguments: generates the embedded default (the
/// project's model and a simulated session, see pipeline/example.h) in a temporary folder and
/// compiles it into `out_dir`/default/.
CompileResult compile_default(const std::filesystem::path& out_dir,
                              const CompileOptions& options = {},
                              const ProgressCallback& progress = {});

/// \brief One screen for the command line: frames, rate, bones, tongue vertices, the
/// fidelity table, IK, fixed coils, the volume correction, which skinning each output
/// carries and the files written (from the typed results, never from the JSON).
std::string compile_summary(const CompileResult& result);

} // namespace artimate::pipeline
