#pragma once
/// \file
/// \brief Simulated EMA sessions: coil trajectories of tongue, jaw, lips and reference coils
/// driven by a phone sequence, with measurement noise, head motion and dropouts.
///
/// EVERY OUTPUT OF THIS FILE IS SIMULATED. `simulate()` labels its Recording with the
/// metadata "simulated" = "true", "simulator" = kSimulatorName, "seed" and "phones"; code
/// that writes files from it must keep those labels, and reports must say so. Simulated
/// data exists for tests, benchmarks and demonstrations; it is not a speech recording.
///
/// Frame ("model frame", shared with the embedded parametric model): metres, x forward
/// (anterior), y left, z up, midsagittal plane y = 0, origin at the tip of the upper central
/// incisors.
///
/// Model, in three layers:
/// 1. **Targets.** Each phone (espeak-ng's English phoneme names, en / en-us, plus common
///    silence labels) has an articulatory posture: jaw opening (rotation about a transverse
///    axis through `CoilLayout::jaw_pivot`), tongue-body advance and height, tongue-root
///    advance, tongue-tip advance and height, lateral-margin height (grooving for /s/,
///    lateral lowering for /l/), lip closure and lip protrusion. A fixed linear map turns
///    the posture into a displacement (5–20 mm) of each tongue coil in the jaw's frame; the
///    right-hand coils get ~85 % of the left-hand lateral motion (real tongues are not
///    symmetric). Diphthongs have an onset and an offglide posture (each half the segment).
///    Each phone also has a dominance in (0, 1] per articulator group (jaw, tongue body,
///    tongue tip/blade, lips) and a stiffness scale (stops 1.25, fricatives 1.15, vowels 1,
///    pauses 0.6).
/// 2. **Coarticulation** (after Cohen & Massaro 1993, reduced to piecewise-constant
///    targets): the target that drives interval i for group g is the dominance-weighted
///    mean u_i = (D_i a_i + c Σ_{j=i±1} D_j a_j) / (D_i + c Σ_{j=i±1} D_j) with
///    c = SimulateOptions::coarticulation (default 0.25), so an articulator a phone does not
///    need (the tongue body during /p/) drifts toward its neighbours' targets. Every
///    interval boundary is moved `anticipation_s` (default 30 ms) earlier: articulators
///    start moving before the acoustic boundary, as they do in speech.
/// 3. **Dynamics**: each posture coordinate x follows a critically damped second-order
///    system x'' = ω² (u − x) − 2 ω x' driven by the piecewise-constant u, integrated
///    exactly (closed form per interval, no step error). Position and velocity are
///    continuous; acceleration jumps at interval boundaries by at most ω² |Δu|.
///    ω = base × stiffness scale, base ω: jaw kJawOmega, tongue body kBodyOmega, tongue tip
///    kTipOmega, lips kLipOmega (rad/s); a step response reaches 90 % after 3.89 / ω
///    (about 70 ms for the tip) and peaks in speed at t = 1/ω with speed |Δu| ω / e.
///
/// Coil positions: p = pivot + R_y(θ)(rest + d − pivot) for jaw-carried coils (tongue, jaw,
/// lower lip), p = rest + d otherwise (upper lip, reference coils), where θ is the jaw
/// opening (positive opens: the incisor moves down and slightly back).
/// Head motion (optional): every coil, reference coils included, moves by one rigid
/// transform p ↦ R_h(t)(p − c) + c + t_h(t), sums of slow sinusoids (0.03–0.25 Hz)
/// bounded by max_rotation_deg and max_translation_m. Noise: independent Gaussian per
/// axis, σ = noise_sigma_m, added after head motion. All randomness comes from the seed
/// through a fixed generator (xoshiro256**), so the output is identical on every platform.

#include "ema/recording.h"
#include "ema/segmentation.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace artimate::synth {

/// Name and version written to metadata "simulator".
inline constexpr const char* kSimulatorName = "artimate-ema-simulate/1";

/// Base stiffness ω of each articulator group, rad/s (see the file comment).
inline constexpr double kJawOmega = 30.0;
inline constexpr double kBodyOmega = 40.0;
inline constexpr double kTipOmega = 50.0;
inline constexpr double kLipOmega = 50.0;
/// Largest per-phone stiffness scale in the table; max ω = kTipOmega × this.
inline constexpr double kMaxStiffnessScale = 1.25;
/// RMS value written for samples lost in a dropout (valid samples are near rms_base).
inline constexpr float kDropoutRms = 200.0f;

/// \brief What a coil is attached to; decides how it moves.
enum class CoilRole {
  tongue_root,
  tongue_back,
  tongue_mid,
  tongue_tip,
  tongue_mid_left,
  tongue_mid_right,
  tongue_blade_left,
  tongue_blade_right,
  jaw,        ///< lower incisor: rides the jaw rotation only
  upper_lip,  ///< moves with lip closure/protrusion, not with the jaw
  lower_lip,  ///< rides the jaw and moves with lip closure/protrusion
  reference,  ///< fixed to the skull (nasion, mastoids): moves only with the head
};

/// Number of tongue roles (the first eight CoilRole values, in that order).
inline constexpr int kTongueRoleCount = 8;

/// \brief Lower-case name of a role ("tongue_tip", "reference", ...).
std::string_view to_string(CoilRole role);

/// \brief True for the eight tongue roles.
bool is_tongue_role(CoilRole role);

/// \brief Role of a standard coil name: TRoot, TBackC, TMidC, TTipC, TMidL, TMidR, TBladeL,
/// TBladeR, Jaw, ULip, LLip, RefNasion, RefLeftMastoid, RefRightMastoid (exact spelling).
/// \throws InputError for any other name, listing the known ones
CoilRole coil_role_from_name(std::string_view name);

/// \brief The coils to simulate: names, rest positions and roles, given by the caller.
struct CoilLayout {
  std::vector<std::string> names;     ///< channel names of the Recording, unique, non-empty
  std::vector<Eigen::Vector3d> rest;  ///< rest positions, metres, model frame (jaw closed)
  std::vector<CoilRole> roles;        ///< one per coil
  /// Point on the jaw's transverse rotation axis (axis parallel to y), metres, model frame;
  /// near the condyles.
  Eigen::Vector3d jaw_pivot = Eigen::Vector3d(-0.09, 0.0, 0.0);
};

/// \brief Builds a layout whose roles come from the standard names (coil_role_from_name).
/// \param rest one position per name, metres, model frame
/// \throws InputError on a size mismatch or an unknown name
CoilLayout make_coil_layout(std::vector<std::string> names, std::vector<Eigen::Vector3d> rest);

struct StandardLayoutOptions {
  bool with_lips = false;       ///< add ULip and LLip
  bool with_references = true;  ///< add RefNasion, RefLeftMastoid, RefRightMastoid
};

/// \brief The standard coil set at plausible rest positions of an adult tongue
/// (tip (−8, 0, −12) mm, root (−75, 0, −40) mm, laterals at y = ±12 / ±18 mm, jaw coil
/// (−1, 0, −12) mm, nasion (10, 0, 80) mm, mastoids (−90, ±70, 0) mm), in the order
/// TRoot, TBackC, TMidC, TTipC, TMidL, TMidR, TBladeL, TBladeR, Jaw, [ULip, LLip],
/// [RefNasion, RefLeftMastoid, RefRightMastoid].
CoilLayout standard_coil_layout(const StandardLayoutOptions& options = {});

/// \brief A phone: ema::Segment with the espeak-ng name ("t", "aI", "_:") or a silence
/// label as its label, seconds from the start of the recording.
using PhoneSegment = ema::Segment;

/// \brief Per-articulator dominance of a phone, each in (0, 1].
struct Dominance {
  double jaw = 0.5;
  double body = 0.5;  ///< tongue body and root
  double tip = 0.5;   ///< tongue tip, blade and lateral margins
  double lips = 0.5;
};

/// \brief An articulatory posture expressed as coil displacements.
struct ArticulatoryPosture {
  double jaw_opening_rad = 0.0;  ///< rotation about the jaw axis; positive opens
  /// Displacement of each tongue role (index = CoilRole value), metres, in the jaw's frame
  /// (before the jaw rotation is applied).
  std::array<Eigen::Vector3d, kTongueRoleCount> tongue_m;
  Eigen::Vector3d upper_lip_m = Eigen::Vector3d::Zero();  ///< metres, model frame
  Eigen::Vector3d lower_lip_m = Eigen::Vector3d::Zero();  ///< metres, jaw's frame
};

/// \brief A row of the target table.
struct PhoneTarget {
  std::string phone;        ///< the table entry the name resolved to ("t", "aI", "_")
  std::string description;  ///< phonetic class, e.g. "voiceless alveolar stop"
  bool is_pause = false;
  ArticulatoryPosture target;                  ///< target (onset for diphthongs)
  std::optional<ArticulatoryPosture> offglide; ///< second half of a diphthong
  Dominance dominance;
  double stiffness_scale = 1.0;  ///< multiplies the group's base ω
};

/// \brief True if `phone` resolves to a table entry (see phone_target).
bool is_known_phone(std::string_view phone);

/// \brief Looks a phone up in the target table.
///
/// Accepts espeak-ng's English phoneme names (en, en-us; e.g. "i:", "I2", "aI@", "t#",
/// "tS", "_:"), with leading stress marks (' , % =) removed and trailing espeak modifiers
/// (# : ; / . ^ [ ] " 2 3 4 ~ -) stripped as a fallback; "", "_", "sil", "sp", "pau", "#"
/// and "SIL" are silence.
/// \throws InputError naming the phone if it does not resolve
PhoneTarget phone_target(std::string_view phone);

/// \brief The canonical table entries, sorted.
std::vector<std::string> known_phones();

struct HeadMotionOptions {
  bool enabled = false;
  double max_rotation_deg = 2.0;    ///< bound on the rotation angle, degrees, ≤ 10
  double max_translation_m = 0.004; ///< bound on the translation length, metres, ≤ 0.02
  /// Centre of the head rotations, metres, model frame (near the atlanto-occipital joint).
  Eigen::Vector3d centre = Eigen::Vector3d(-0.08, 0.0, -0.05);
};

struct DropoutOptions {
  double rate_per_s = 0.0;     ///< mean dropouts per second per listed coil; 0 = none
  double min_length_s = 0.02;  ///< shortest gap, seconds (rounded to ≥ 1 frame)
  double max_length_s = 0.15;  ///< longest gap, seconds
  std::vector<std::string> channels;  ///< coils that drop out; empty = all tongue coils
};

struct SimulateOptions {
  double sample_rate_hz = 200.0;  ///< output rate, Hz, [1, 10000] (AG500: 200, AG501: 250)
  double noise_sigma_m = 0.0002;  ///< Gaussian measurement noise per axis, metres, ≤ 0.01
  std::uint64_t seed = 1;         ///< all randomness derives from it
  HeadMotionOptions head_motion;  ///< off by default
  DropoutOptions dropouts;        ///< none by default
  double anticipation_s = 0.03;   ///< targets switch this long before each boundary, [0, 0.1] s
  double coarticulation = 0.25;   ///< neighbour weight c of the blend, [0, 1]
  bool with_orientation = true;   ///< write unit orientation vectors (surface normals)
  double rms_base = 3.0;          ///< typical RMS quality value of a good sample (device units)
};

/// \brief One constant-target interval of the articulatory plan, as coil positions.
struct PlannedTarget {
  std::string phone;  ///< the phone (both halves of a diphthong carry its name)
  double start_s = 0.0;  ///< interval start, seconds (segment start − anticipation)
  double end_s = 0.0;    ///< interval end, seconds
  /// Target position of each layout coil after coarticulation, metres, model frame
  /// (no head motion, no noise).
  std::vector<Eigen::Vector3d> coil_target;
};

/// \brief The piecewise-constant targets that drive simulate() (for inspection and tests).
/// Gaps before and between segments are filled with silence.
/// \throws InputError as simulate()
std::vector<PlannedTarget> plan_targets(const std::vector<PhoneSegment>& phones,
                                        const CoilLayout& layout,
                                        const SimulateOptions& options = {});

/// \brief Simulates an EMA session of the layout's coils articulating the phones.
///
/// The recording has round(phones.back().end_s × rate) frames starting at t = 0, one
/// channel per layout coil (same order and names), positions in metres (model frame moved
/// by the head motion), QualityKind::rms, orientation unit vectors (tongue coils: surface
/// normal estimated from the midline chain, tilted 20° outward for lateral coils; jaw and
/// lips: +x; nasion +x; mastoids ±y) when asked, and the metadata described in the file
/// comment. Samples in dropouts are NaN and invalid, with RMS kDropoutRms.
/// \param phones sorted, non-overlapping segments, start ≥ 0, end > start, known phones;
///        time before the first segment and between segments is treated as silence
/// \throws InputError for an empty or unsorted phone list, an unknown phone, an invalid
///         layout (sizes, duplicate or empty names, non-finite rest) or options out of range
ema::Recording simulate(const std::vector<PhoneSegment>& phones, const CoilLayout& layout,
                   const SimulateOptions& options = {});

struct CorpusOptions {
  double duration_s = 60.0;     ///< exact total length, seconds, (0, 86400]
  double rate = 1.0;            ///< speaking-rate factor (> 1 is faster), [0.5, 2]
  double pause_min_s = 0.25;    ///< pause between sentences, seconds
  double pause_max_s = 0.60;
  double duration_jitter = 0.12; ///< log-normal σ of phone durations, [0, 0.5]
  std::uint64_t seed = 1;
};

/// \brief A long phone sequence: the built-in sentences (Harvard sentences, lists 1–2,
/// transcribed with espeak-ng en-us) cycled, with pauses between them, phone durations
/// from intrinsic durations by class, jittered, with phrase-final lengthening.
///
/// Starts with a pause; segments are contiguous; the last segment is cut so that the
/// sequence ends at exactly duration_s (a 30-minute corpus is 1800 s).
/// \throws InputError for options out of range
std::vector<PhoneSegment> corpus_phones(const CorpusOptions& options = {});

/// \brief The built-in sentences' text, in the order corpus_phones() uses them.
const std::vector<std::string>& builtin_sentences();

} // namespace artimate::synth
