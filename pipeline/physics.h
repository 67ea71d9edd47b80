#pragma once
/// \file
/// \brief `physics`: the FEM reference of a bundle's tongue and how far the skinned animation
/// is from it (`artimate physics BUNDLE_OR_CONFIG --out DIR ...`).
///
/// Per solved frame, the rest tongue's tets (the audit's TetGen mesh, pipeline/tongue_tets.h)
/// are deformed by the nearly incompressible hyperelastic model of physics/fem.h under
///   - coil patches: the rest surface nodes within `coil_patch_radius_m` of each tongue
///     coil's anchor (its closest rest surface point, Bundle::virtual_coil_binding) move by
///     the coil's target displacement (target − rest seed); a target inside a rigid part is
///     first moved out to the part's surface (reported per frame);
///   - attachment: tet nodes within `attachment_distance_m` of the parts bound to the jaw
///     (or of the part named by `attachment_part`) follow the jaw rigidly — the tongue's
///     floor and root on the mandible; without such a part, the nodes within that distance
///     of the armature's root node stay fixed in the head frame;
///   - contact with every rigid part as compare/contact.h defines it (open shells as
///     plates, rest-pose intersections excluded), to `contact_tolerance_m`.
/// Two references: `passive` (minimum elastic energy) and `projection` (plus a weak pull of
/// every surface node towards its skinned position, stiffness `projection_weight` × μ × the
/// mean rest edge length per node, μ = 2 (C10) the small-strain shear modulus). Frames are
/// solved in order, each warm-started from the previous solution of the same reference.
///
/// Output folder (atomic: complete or absent):
///
///     report.json     model, constraints, per-frame and summary figures of skinned and FEM
///     frames.csv      one row per solved frame and reference
///     vtk/<ref>.pvd, vtk/<ref>/frame_<n>.vtu    FEM tongue (mm): cell J, von_mises_kPa;
///                     point displacement_mm, distance_to_skinning_mm, contact_gap_mm
///     vtk/skinned.pvd, vtk/skinned/frame_<n>.vtu  the skinned tets, same arrays
///     distance_to_skinning.png, penetration.png   over time with the segmentation

#include "compare/contact.h"
#include "core/progress.h"
#include "mesh/tetrahedralize.h"
#include "physics/fem.h"
#include "physics/material.h"
#include "pipeline/bundle.h"
#include "pipeline/frames.h"
#include "pipeline/tongue_tets.h"
#include "rig/tet_weights.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace artimate::pipeline {

enum class PhysicsReference { passive, projection };
std::string to_string(PhysicsReference reference);
/// \brief "passive", "projection" or "both".
/// \throws InputError naming the value and the choices
std::vector<PhysicsReference> parse_references(std::string_view text);

struct PhysicsSetupOptions {
  physics::Material material;
  physics::FemOptions fem;
  double coil_patch_radius_m = 2.5e-3;   ///< rest surface within this of a coil's anchor is glued
  double attachment_distance_m = 2e-3;   ///< tet nodes within this of the attachment part(s)
  std::string attachment_part;           ///< empty: every part bound to the jaw
  double projection_weight = 0.1;        ///< pull stiffness / (μ · mean edge length)
  double contact_tolerance_m = 0.05e-3;  ///< no surface node deeper than this in a rigid part
  compare::ContactOptions contact;       ///< open shells, depth threshold
  mesh::TetrahedralizeOptions tetrahedralize;
  rig::TetWeightsOptions weights;
  physics::SolveOptions solve;
};

/// \brief A tongue coil glued to the surface.
struct CoilPatch {
  std::string name;               ///< the coil's node
  int target = -1;                ///< its point in Bundle::targets
  Eigen::Vector3d anchor;         ///< closest rest surface point (metres)
  Eigen::Vector3d rest;           ///< the coil's rest position (its seed, metres)
  std::vector<Eigen::Index> nodes;
};

/// \brief Everything the FEM frames share, checked and built before any frame is solved.
struct PhysicsSetup {
  TongueTets tongue;
  std::vector<CoilPatch> coils;
  std::vector<Eigen::Index> attachment;  ///< tet nodes following the jaw (or fixed)
  bool attachment_follows_jaw = true;
  std::string attachment_rule;           ///< the rule in words, for the report
  double pull_stiffness_n_per_m = 0.0;
  double mean_edge_m = 0.0;
  std::vector<std::string> warnings;
};

/// \throws InputError (no skinned tongue, no tongue coil, a coil patch without surface
///         nodes, a named attachment part that does not exist, no attachment nodes), and
///         as tetrahedralize_tongue()
PhysicsSetup prepare_physics(const Bundle& bundle, const PhysicsSetupOptions& options);

struct PhysicsJobOptions {
  std::filesystem::path out_dir;
  bool replace = false;
  FrameSelection frames;             ///< solved frames, in order (default: every frame)
  std::int64_t every = 0;            ///< > 0: every N-th frame from 0 instead of `frames`
  std::vector<PhysicsReference> references = {PhysicsReference::passive, PhysicsReference::projection};
  PhysicsSetupOptions setup;
  VtkFrameChoice vtk;                ///< solved frames written as .vtu
  bool plots = true;
  int threads = 0;                   ///< for the skinned measures (the solver uses its own)
};

/// \brief One deformed tet mesh measured.
struct TongueMeasures {
  double volume_ratio = 1.0;           ///< V/V0 of the tets
  double min_j = 1.0, max_j = 1.0;
  Eigen::Index inverted_tets = 0;
  double elastic_energy_j = 0.0;       ///< under the FEM's material
  std::vector<compare::PartContact> contact; ///< per rigid part, beyond rest
  double max_penetration_m = 0.0;
};

struct ReferenceFrame {
  PhysicsReference reference = PhysicsReference::passive;
  bool converged = false;
  std::string failure;
  int newton_iterations = 0, load_steps = 0;
  double residual = 0.0;
  double solve_s = 0.0;
  TongueMeasures measures;
  double distance_rms_m = 0.0, distance_p95_m = 0.0, distance_max_m = 0.0; ///< to skinning
  double coil_residual_max_m = 0.0;    ///< |patch displacement − measured target displacement|
};

struct PhysicsFrame {
  std::int64_t frame = 0;
  double time_s = 0.0;
  TongueMeasures skinned;
  int targets_moved_out = 0;           ///< coil targets inside a rigid part, moved to its surface
  std::vector<ReferenceFrame> references;
};

struct PhysicsJobResult {
  std::filesystem::path out_dir;
  nlohmann::json report;
  std::string summary;
  std::vector<std::string> files;
  std::vector<std::string> warnings;
  std::vector<PhysicsFrame> frames;
  std::int64_t frames_not_converged = 0;
};

/// \brief Solves the references at the chosen frames and writes the output folder.
/// Frames that do not converge are reported (report.json, frames.csv, the summary, a warning)
/// and their solutions are not used to warm-start the next frame; they never fail the job.
/// \throws InputError (options, frames), as prepare_physics(); IoError (output exists
///         without replace, write failures); nothing is left half-written
PhysicsJobResult run_physics(const Bundle& bundle, const PhysicsJobOptions& options,
                             const ProgressCallback& progress = {});

/// \brief load_bundle_or_config() (with its validation trajectories) then run_physics().
PhysicsJobResult run_physics(const std::filesystem::path& bundle_or_config, const PhysicsJobOptions& options,
                             const ProgressCallback& progress = {});

} // namespace artimate::pipeline
