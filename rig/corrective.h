#pragma once
/// \file
/// \brief Corrective shapes on top of skinning: per-frame corrections of a skinned part
/// (e.g. the FEM reference surface minus the LBS surface, in the rest frame) compressed into
/// K shapes with per-frame weights, a pose-space model that predicts the weights from the
/// rig's pose, and the morph targets that carry them in glTF/COLLADA.
///
/// **Compression.** The corrections of F frames, each #V×3, are the rows of an F × 3V matrix
/// C. Its truncated SVD C ≈ W S (W: F×K weights, S: K×3V orthonormal shapes scaled so that
/// the weights have unit RMS) is the best rank-K approximation in the Frobenius norm
/// (Eckart–Young), i.e. principal component analysis without centring: a frame without a
/// correction has zero weights, so a player that ignores the shapes shows plain skinning.
/// K is the smallest number of shapes whose reconstruction error (RMS over frames, vertices
/// and the three coordinates' norm: sqrt(Σ|c − ĉ|² / (F·V))) is within the tolerance.
///
/// **Pose-space model** (Lewis, Cordner & Fong 2000, "Pose space deformation"; Sloan, Rose &
/// Cohen 2001). The weights are interpolated over the rig's pose: a feature vector per frame
/// (every moving bone's rotation relative to rest as a rotation vector in radians, its
/// stretch − 1, the jaw's rotation vector and translation in decimetres), Gaussian radial
/// basis functions centred at the fitted frames plus an affine term, solved with ridge
/// regularisation. Fitted on a subset of frames (e.g. every 10th), it predicts every frame,
/// so only the subset needs the (expensive) reference.

#include "rig/animation.h"
#include "rig/armature.h"
#include "rig/export.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace artimate::rig {

struct CorrectiveOptions {
  double tolerance_m = 0.2e-3; ///< RMS reconstruction tolerance, metres (default 0.2 mm), > 0
  int max_shapes = 16;         ///< K at most, ≥ 1
};

/// \brief K corrective shapes and their weights on the frames they were fitted to.
struct CorrectiveShapes {
  std::vector<Eigen::MatrixX3d> shapes; ///< K × (#V×3), metres per unit weight, rest frame
  Eigen::MatrixXd weights;              ///< F × K, the fitted frames' weights (unit RMS per shape)
  /// Reconstruction RMS with k = 1..(max computed) shapes, metres; rms_by_k[K − 1] is the error
  /// of the K kept.
  std::vector<double> rms_by_k;
  double rms_error_m = 0.0;             ///< with the K kept
  double rms_correction_m = 0.0;        ///< RMS of the corrections themselves (K = 0)
  bool met_tolerance = false;           ///< rms_error_m ≤ tolerance_m with K ≤ max_shapes
  int num_shapes() const { return static_cast<int>(shapes.size()); }
  /// Σ_k w_k S_k for one weight vector (#V×3).
  Eigen::MatrixX3d reconstruct(const Eigen::VectorXd& w) const;
};

/// \brief Compresses `corrections` (one #V×3 matrix per frame, all the same size, finite).
/// When the tolerance is not met with max_shapes shapes, the result keeps max_shapes and
/// says so (met_tolerance false): the caller decides whether to use it.
/// \throws InputError for no frames, frames of different sizes, a non-finite value or an
/// option out of range
CorrectiveShapes fit_corrective_shapes(const std::vector<Eigen::MatrixX3d>& corrections,
                                       const CorrectiveOptions& options = {});

/// \brief The pose features of the pose-space model (see the file comment), one per pose.
Eigen::VectorXd pose_features(const Armature& armature, const Pose& pose);

struct PoseSpaceOptions {
  /// Gaussian width as a multiple of the median distance between fitted frames' features
  /// to their nearest neighbour; > 0.
  double width_factor = 2.0;
  double ridge = 1e-6; ///< Tikhonov regularisation relative to the kernel's diagonal, ≥ 0
};

/// \brief Weights as a function of the pose: w(p) = Σ_i a_i φ(|p − p_i|) + B [p; 1].
class PoseSpaceModel {
public:
  /// \param features one row per fitted frame (pose_features)
  /// \param weights one row per fitted frame (CorrectiveShapes::weights)
  /// \throws InputError for mismatched rows, fewer than 2 frames, non-finite values, bad options
  PoseSpaceModel(const Eigen::MatrixXd& features, const Eigen::MatrixXd& weights,
                 const PoseSpaceOptions& options = {});
  /// \brief The predicted weights for one feature vector.
  Eigen::VectorXd predict(const Eigen::VectorXd& features) const;
  double width() const { return width_; }

private:
  Eigen::MatrixXd centres_; // fitted features
  Eigen::MatrixXd rbf_;     // N × K
  Eigen::MatrixXd affine_;  // (D + 1) × K
  double width_ = 1.0;
};

/// \brief Splits per-frame weights of K shapes into 2K morph targets whose weights stay in
/// [0, 1] (Blender and engines clamp shape-key weights): for shape k with s_k = max |w_k|,
/// "<prefix>k+" = s_k S_k weighted max(w_k, 0)/s_k and "<prefix>k-" = −s_k S_k weighted
/// max(−w_k, 0)/s_k; their sum is w_k S_k.
/// \param weights F × K, one row per animation frame
std::vector<SkinnedModel::MorphTarget> corrective_morph_targets(const CorrectiveShapes& shapes,
                                                                const Eigen::MatrixXd& weights, int part,
                                                                const std::string& prefix = "corrective_");

} // namespace artimate::rig
