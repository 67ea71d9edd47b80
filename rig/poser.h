#pragma once
/// \file
/// \brief Posing a skinned model's parts frame by frame the way players do: a part's morph
/// targets are added to its rest vertices with the frame's weights, then the result is
/// skinned (glTF 2.0's order). Every consumer of a bundle's animation — VTK output, renders,
/// the viewer, the audit, the Python API — poses through this one class.
///
/// With LBS this is exactly skin(rest + Σ_k w_k D_k). LBS is affine in the rest position, so
/// it equals skin(rest) + Σ_k w_k (skin(rest + D_k) − skin(rest)); with DQS (analysis only,
/// no player defines it) the second form is used, so a morph target keeps its meaning as an
/// offset of the skinned surface.

#include "rig/export.h"
#include "rig/skinning.h"

#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <vector>

namespace artimate::rig {

class Poser {
public:
  /// \param model parts, weights, armature, animation and morph targets; must outlive the
  ///        Poser (it is read, not copied)
  /// \throws InputError as rig::Skinner, or for a morph target whose part is out of range,
  ///         whose displacements do not fit the part or whose weights do not have one value
  ///         per animation frame
  explicit Poser(const SkinnedModel& model, const SkinningOptions& options = {});

  /// \brief Part `part` posed at animation frame `frame` (#V×3, metres, model frame; a part
  /// without weights stays at rest), written into `out`.
  /// \throws InputError for a part or frame out of range
  void pose(std::size_t part, std::size_t frame, Eigen::MatrixX3d& out);
  /// \brief The same for a pose and morph weights of the caller's (one weight per morph
  /// target of the model, in SkinnedModel::morph_targets order; targets of other parts are
  /// ignored).
  void pose(std::size_t part, const Pose& pose, const std::vector<double>& morph_weights,
            Eigen::MatrixX3d& out);
  /// \brief Every part posed at `frame`.
  std::vector<Eigen::MatrixX3d> pose_all(std::size_t frame);

  const SkinnedModel& model() const { return model_; }
  SkinningMethod method() const { return options_.method; }
  bool has_morph_targets(std::size_t part) const;

private:
  struct PartState {
    std::optional<Skinner> skinner;     // rest vertices (null: static part)
    std::optional<Skinner> morphed;     // LBS: rest + Σ w D, re-packed per frame
    std::vector<Skinner> targets;       // DQS: rest + D_k, one per morph target of the part
    std::vector<std::size_t> morphs;    // indices into model.morph_targets
    Eigen::MatrixX3d rest_plus, scratch;
  };
  const SkinnedModel& model_;
  SkinningOptions options_;
  std::vector<PartState> parts_;
  std::vector<double> weights_; // per morph target, the current frame's
};

} // namespace artimate::rig
