#pragma once
/// \file
/// \brief Per-frame IK targets and jaw motion from EMA coil trajectories: "relative movements,
/// without registration" (Steiner et al. 2012) — each seed moves by its coil's displacement
/// from a reference frame, carried into the model frame by a rotation R_ref:
///     target_f(node) = seed(node) + R_ref · (coil_f − coil_ref).
/// R_ref is the identity, or (option `fit_layout`) the rotation of the rigid fit of the
/// reference coil layout onto the seeds, whose residuals are reported.
///
/// **Jaw.** The jaw coil (the coil whose node is `TargetOptions::jaw_node`) gives the jaw's
/// rigid motion per frame. Default (`JawModel::translation`): a pure translation by the jaw
/// coil's displacement R_ref·(jaw_f − jaw_ref) — honest for a single position-only coil,
/// which cannot observe rotation. With `JawModel::hinge` and coil orientations, the rotation
/// about the hinge axis (default the model's y, left–right) is the angle that takes the
/// reference coil axis to the frame's coil axis, both projected onto the plane normal to the
/// hinge; the translation then makes the jaw coil's seed follow the coil exactly (so the
/// hinge's position does not matter, only its direction). A frame without a valid jaw sample
/// repeats the previous frame's jaw motion (identity before the first) and is counted.
///
/// The module reads no files: coil positions come as PointTrajectories (core/trajectories.h)
/// whose point names are the armature nodes (seed names) the coils track, in metres, in the
/// head-corrected frame (e.g. from ema::preprocess), with unit axes where the coils have an
/// orientation.

#include "core/rigid.h"
#include "core/trajectories.h"
#include "ik/solver.h"
#include "mesh/surface_mesh.h"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace artimate::ik {

enum class JawModel {
  translation, ///< the jaw translates with its coil (no rotation)
  hinge,       ///< rotation about the hinge axis from the jaw coil's orientation + translation
};

struct TargetOptions {
  int reference_frame = 0;   ///< first frame considered for each coil's reference position
  /// Each coil's reference is the mean of its first `reference_frames` valid samples at or
  /// after `reference_frame` (1: its first valid sample, normally the reference frame itself).
  int reference_frames = 1;
  /// R_ref from a rigid fit of the reference coil layout (every coil with a reference
  /// sample, the jaw coil included) onto the seeds; false: R_ref = identity.
  bool fit_layout = false;
  /// The node whose coil drives the jaw (that coil gives no IK target); nullopt: no jaw coil.
  std::optional<std::string> jaw_node;
  JawModel jaw_model = JawModel::translation;
  Eigen::Vector3d hinge_axis = Eigen::Vector3d::UnitY(); ///< model frame, JawModel::hinge only
  double weight = 1.0;       ///< weight given to every target (> 0)
  /// Zero-phase Butterworth low-pass of the targets and of the jaw's translation, Hz; 0 =
  /// off. A missing target splits a signal into runs, as a missing sample does in
  /// ema::smooth (which it uses). Must be below half the frame rate.
  double smooth_hz = 0.0;
};

/// \brief The rigid fit of the reference coil layout onto the seeds (option fit_layout).
struct LayoutFit {
  RigidTransform transform;        ///< reference coil positions → seeds
  std::vector<double> residuals;   ///< per coil (input point order), metres; NaN: not in the fit
  double rms = 0.0;                ///< metres, over the coils in the fit
  double max = 0.0;                ///< metres
};

/// \brief The target smoothing that was applied (TargetOptions::smooth_hz).
struct TargetSmoothing {
  double cutoff_hz = 0.0;
  int order = 0;                ///< Butterworth order of one pass (forward-backward)
  std::int64_t runs = 0;        ///< runs of present targets filtered
  std::int64_t short_runs = 0;  ///< runs too short for the filter's padding
};

/// \brief Targets for every frame, and what was missing.
struct CoilTargets {
  /// One point per non-jaw coil, named by its node, in input order: seed + R_ref · (coil −
  /// reference), metres, model frame; NaN where the coil (or its reference) is missing.
  PointTrajectories targets;
  double weight = 1.0;                     ///< TargetOptions::weight, for every target
  std::vector<RigidTransform> jaw;         ///< per frame jaw motion relative to rest, model frame
  bool has_jaw = false;                    ///< a coil was mapped to the jaw node
  Eigen::Matrix3d reference_rotation = Eigen::Matrix3d::Identity(); ///< R_ref
  std::vector<Eigen::Vector3d> reference;  ///< per coil reference position, metres (NaN: none)
  std::optional<LayoutFit> layout_fit;     ///< set when options.fit_layout
  std::vector<std::int64_t> missing_per_coil; ///< per coil, frames without a valid sample
  std::int64_t missing_samples = 0;        ///< sum of missing_per_coil
  std::int64_t jaw_missing_frames = 0;     ///< frames whose jaw motion was held from before
  std::optional<TargetSmoothing> smoothing; ///< when TargetOptions::smooth_hz > 0
};

/// \brief Builds per-frame targets (and the jaw motion) from coil trajectories and seeds.
/// \param coils per coil a point named after the node it tracks: positions (metres,
///        head-corrected frame, NaN = missing) and, for JawModel::hinge, unit axes
/// \param seeds rest positions of the nodes, metres, model frame (e.g. the default seeds)
/// \throws InputError when there are no coils or frames, a coil's node has no seed (or two),
///         jaw_node names no coil, a used seed is not
///         finite, an option is out of range, fit_layout has fewer than three coils with a
///         reference (or they are collinear), JawModel::hinge lacks usable orientations, or
///         smooth_hz is not below half the frame rate;
///         the inputs are never modified.
CoilTargets targets_from_coils(const PointTrajectories& coils,
                               const std::vector<mesh::Landmark>& seeds,
                               const TargetOptions& options = {});

} // namespace artimate::ik
