#pragma once
/// \file
/// \brief Tetrahedral volume audit of a skinned part (the tongue) over an animation: how far
/// kinematic skinning is from incompressible, frame by frame, per tet and per bone region,
/// for several deformation modes side by side.
///
/// The tets (mesh::tetrahedralize()) are carried by the same skinning as the surface, with
/// interior weights from rig::tet_weights(). Per frame and mode: V/V0 from the tets and, by
/// the divergence theorem, from the skinned boundary (they agree to rounding because the tet
/// volumes telescope to the boundary integral); the per-tet ratio J = V_t/V_t0 (min, p1, p5,
/// median, p95, p99, max; inverted tets J ≤ 0 counted and located); the volume of each bone
/// region (the tets whose dominant influence is that bone, or the jaw); the largest bone
/// stretch and compression, and over the recording their Pearson correlation with V/V0.
/// Frames are processed in parallel (std::thread) and streamed: one posed copy of the tet
/// mesh per thread and mode, never one per frame.

#include "core/progress.h"
#include "mesh/tet_mesh.h"
#include "rig/animation.h"
#include "rig/armature.h"
#include "rig/skinning.h"
#include "rig/volume_correction.h"
#include "rig/weights.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace artimate::compare {

/// \brief How the bones' lateral scale is set before skinning.
enum class BoneScale {
  volume_preserving, ///< lateral_scale = 1/sqrt(stretch) (Blender's Stretch To, volume XZ)
  none,              ///< lateral_scale = 1: bones stretch along their axis only
};

/// \brief One deformation mode of the comparison table.
struct AuditMode {
  rig::SkinningMethod method = rig::SkinningMethod::lbs;
  BoneScale bone_scale = BoneScale::volume_preserving;
  /// Apply rig::VolumeCorrector to the skinned surface (AuditOptions::correction); the
  /// interior vertices follow by the harmonic extension of the surface correction.
  bool corrected = false;
  /// "lbs-vp", "lbs-novp", "dqs-vp", "dqs-novp", with "-corrected" appended when corrected.
  std::string name() const;
};

/// \brief The four uncorrected modes: lbs-vp, lbs-novp, dqs-vp, dqs-novp.
std::vector<AuditMode> standard_modes();

/// \brief Parses a comma-separated list of mode names (AuditMode::name()) and shorthands:
/// "lbs" (lbs-vp, lbs-novp), "dqs" (dqs-vp, dqs-novp), "corrected" (lbs-vp-corrected),
/// "all" (the four standard modes and lbs-vp-corrected). Repeats are dropped; order kept.
/// \throws InputError naming the unknown item and the accepted names
std::vector<AuditMode> parse_modes(std::string_view list);

/// \brief J at the order statistics of one frame's tets (nearest rank: the value of rank
/// round(p·(#T − 1)) in ascending order).
struct Quantiles {
  double min = 0.0, p1 = 0.0, p5 = 0.0, median = 0.0, p95 = 0.0, p99 = 0.0, max = 0.0;
};

/// \brief The audit of one frame in one mode.
struct FrameAudit {
  std::size_t frame = 0;        ///< frame index in the animation
  double time_s = 0.0;          ///< start_time_s + frame / frame_rate_hz (recording clock), s
  double ratio = 1.0;           ///< V/V0, tet sum
  double surface_ratio = 1.0;   ///< V/V0, skinned boundary by the divergence theorem
  Quantiles j;                  ///< per-tet V_t/V_t0
  Eigen::Index num_inverted = 0; ///< tets with J ≤ 0
  Eigen::Index worst_tet = 0;   ///< tet of smallest J
  std::vector<double> region_ratios; ///< per region (VolumeAudit::regions), V_r/V_r0
  double max_stretch = 1.0;     ///< largest bone stretch (posed / rest length)
  double min_stretch = 1.0;     ///< smallest bone stretch (compression < 1)
  int max_stretch_bone = -1;    ///< bone index of max_stretch (−1 without bones)
  int min_stretch_bone = -1;
  double correction_alpha_m = 0.0; ///< corrected modes: normal offset applied, metres
};

/// \brief An inverted tet, located.
struct InvertedTet {
  Eigen::Index tet = 0;
  double j = 0.0;
  int region = -1;                                         ///< index into VolumeAudit::regions
  Eigen::Vector3d rest_centroid = Eigen::Vector3d::Zero(); ///< metres, model frame
  Eigen::Vector3d posed_centroid = Eigen::Vector3d::Zero();
};

/// \brief A bone region: the tets whose summed vertex weights are largest for one influence.
struct Region {
  std::string name;           ///< bone name, or "jaw"
  int influence = 0;          ///< influence index (bone, or #bones for the jaw)
  Eigen::Index num_tets = 0;
  double rest_volume_m3 = 0.0;
};

/// \brief Histogram of J over every tet of every audited frame.
struct JHistogram {
  double min = -0.5, max = 2.5;       ///< range of the bins
  std::vector<std::uint64_t> counts;  ///< equal-width bins over [min, max)
  std::uint64_t below = 0, above = 0; ///< outside the range
};

/// \brief One mode's audit over the selected frames, and its summary.
struct ModeAudit {
  AuditMode mode;
  std::string name;              ///< mode.name()
  std::vector<FrameAudit> frames; ///< one per audited frame, in AuditOptions::frames order
  double min_ratio = 1.0, max_ratio = 1.0; ///< V/V0 range
  std::size_t min_ratio_frame = 0, max_ratio_frame = 0;
  double max_abs_change = 0.0;     ///< max |V/V0 − 1|
  double mean_abs_change = 0.0;    ///< mean |V/V0 − 1|
  std::size_t frames_within_1_percent = 0; ///< frames with |V/V0 − 1| ≤ 0.01
  /// max |ratio − surface_ratio| / ratio over the frames (expected ~1e-15, must be ≤ 1e-9)
  double max_surface_discrepancy = 0.0;
  double min_j = 1.0, max_j = 1.0; ///< over every tet and frame
  std::size_t min_j_frame = 0;     ///< the worst-inversion frame (smallest J)
  std::uint64_t inverted_tet_frames = 0; ///< Σ over frames of num_inverted
  std::size_t frames_with_inversion = 0;
  std::vector<InvertedTet> worst_inverted; ///< at min_j_frame, worst first (≤ max_reported_inverted)
  std::vector<double> region_min_ratio, region_max_ratio; ///< per region over the frames
  /// Pearson correlation over the frames of (max stretch, V/V0) and (min stretch, V/V0);
  /// NaN when either series is constant.
  double corr_max_stretch = 0.0, corr_min_stretch = 0.0;
  double max_correction_alpha_m = 0.0; ///< corrected modes: largest |α|, metres
  std::size_t correction_failures = 0; ///< corrected modes: frames the correction did not converge
  JHistogram j_histogram;
};

struct AuditOptions {
  std::vector<AuditMode> modes = standard_modes(); ///< at least one
  std::vector<std::size_t> frames; ///< frames to audit, each < #frames; empty = every frame
  int num_threads = 0;            ///< worker threads; 0 = std::thread::hardware_concurrency()
  int max_reported_inverted = 20; ///< InvertedTet entries kept per mode; ≥ 0
  int histogram_bins = 120;       ///< J histogram bins over [histogram_min, histogram_max); ≥ 1
  double histogram_min = -0.5;
  double histogram_max = 2.5;
  /// Needed by corrected modes: the virtual coils' rest positions (#A×3, metres; the
  /// correction leaves the surface still around them) and the corrector's options.
  Eigen::MatrixX3d correction_anchors;
  rig::VolumeCorrectionOptions correction;
};

/// \brief The audit of one animation.
struct VolumeAudit {
  double rest_volume_m3 = 0.0;          ///< V0 from the tets
  double rest_surface_volume_m3 = 0.0;  ///< V0 from the boundary (divergence theorem)
  Eigen::Index num_tets = 0, num_vertices = 0, num_surface_vertices = 0;
  double frame_rate_hz = 0.0;
  std::vector<Region> regions;          ///< regions with at least one tet, by influence index
  Eigen::VectorXi tet_region;           ///< #T, index into regions
  std::vector<std::size_t> frames;      ///< audited frames
  std::vector<ModeAudit> modes;         ///< in AuditOptions::modes order
};

/// \brief The rest tets posed for one frame in one mode, for VTK output.
struct PosedTets {
  Eigen::MatrixX3d vertices; ///< #V×3, metres, model frame
  Eigen::VectorXd j;         ///< #T, V_t/V_t0
  double ratio = 1.0;        ///< V/V0
};

/// \brief The volume audit's precomputed state: rest tets and volumes, weights, regions and
/// (for corrected modes) the corrector and the interior factorisation. Reused across frames
/// and modes; its const methods are safe to call from several threads.
class VolumeAuditor {
public:
  /// \param rest the tetrahedralised part at rest (metres, model frame)
  /// \param armature the rig's rest-pose bones
  /// \param weights one per tet-mesh vertex (rig::tet_weights())
  /// \param options corrected modes need options.correction_anchors
  /// \throws InputError if the tet mesh is invalid (mesh::require_valid_tet_mesh), the weights
  ///         do not fit it (naming the part), or an option is out of range
  VolumeAuditor(const mesh::TetMesh& rest, const rig::Armature& armature,
                const rig::SkinWeights& weights, const AuditOptions& options = {});
  ~VolumeAuditor();
  VolumeAuditor(const VolumeAuditor&) = delete;
  VolumeAuditor& operator=(const VolumeAuditor&) = delete;

  /// \brief Audits `animation` (the frames and modes of the options given at construction).
  /// \param progress called from the calling thread only, stage "audit"
  /// \throws InputError if the animation has no frames, a selected frame is out of range
  ///         (naming it and the frame count) or a pose does not fit the armature
  VolumeAudit audit(const rig::Animation& animation, const ProgressCallback& progress = {}) const;

  /// \brief The tets posed by `pose` in `mode`, and their J.
  /// \throws InputError as rig::require_valid_pose(); for a corrected mode without anchors
  PosedTets pose(const rig::Pose& pose, const AuditMode& mode) const;

  const mesh::TetMesh& rest() const;
  const Eigen::VectorXd& rest_tet_volumes() const;
  const std::vector<Region>& regions() const;
  const Eigen::VectorXi& tet_region() const; ///< #T, index into regions()

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// \brief One-off: VolumeAuditor(rest, armature, weights, options).audit(animation, progress).
VolumeAudit audit_volume(const mesh::TetMesh& rest, const rig::Armature& armature,
                         const rig::SkinWeights& weights, const rig::Animation& animation,
                         const AuditOptions& options = {}, const ProgressCallback& progress = {});

/// \brief report.json's "volume_audit": rest volumes (mm³), tet counts, regions, and per
/// mode its summary and the "table" row (volumes as ratios, positions in mm).
nlohmann::json to_json(const VolumeAudit& audit);

/// \brief The per-frame CSV (long format, one row per frame and mode): frame, time_s, mode,
/// volume_ratio, surface_volume_ratio, j_min, j_p1, j_p5, j_median, j_p95, j_p99, j_max,
/// inverted_tets, max_stretch, min_stretch, correction_alpha_mm, then one column per region
/// ("region_<name>"). Numbers with 10 significant digits.
std::string frames_csv(const VolumeAudit& audit);

/// \brief The modes side by side, one row each (fits 80 columns): min/max V/V0, max |ΔV|,
/// frames within 1 %, min J, inverted tet-frames, correlation with stretch.
std::string comparison_table(const VolumeAudit& audit);

} // namespace artimate::compare
