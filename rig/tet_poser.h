#pragma once
/// \file
/// \brief A skinned part's tetrahedralisation posed the way a player poses the part's
/// surface: the tet mesh's surface vertices get exactly the surface's positions
/// (rig::Poser: morph targets, then skinning), and the interior follows — its skin
/// weights are the harmonic extension of the surface weights (rig::tet_weights()) and each
/// morph target of the part is carried inside by the harmonic extension of its surface
/// displacements. With no morph targets this is the audit's skinned tet mesh
/// (compare/audit.h); with them it is the exported deformation carried into the volume,
/// which the audit and the physics reference measure.

#include "mesh/tet_mesh.h"
#include "rig/export.h"
#include "rig/poser.h"
#include "rig/skinning.h"
#include "rig/weights.h"

#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <vector>

namespace artimate::rig {

class TetPoser {
public:
  /// \param model the skinned model (read during construction only; not kept)
  /// \param part the part whose tetrahedralisation `tets` is (its first
  ///        num_surface_vertices rows are the part's vertices)
  /// \param tet_weights one per tet vertex (rig::tet_weights() of the part's weights)
  /// \throws InputError if the part is out of range or has no weights, the tet mesh does not
  ///         start with the part's vertices, the weights do not fit the tets; and as Poser
  /// \throws SolverError as rig::harmonic_extension()
  TetPoser(const SkinnedModel& model, std::size_t part, const mesh::TetMesh& tets,
           const SkinWeights& tet_weights, const SkinningOptions& options = {});
  ~TetPoser();
  TetPoser(TetPoser&&) noexcept;
  TetPoser& operator=(TetPoser&&) noexcept;

  /// \brief Every tet vertex at animation frame `frame` (#V×3, metres, model frame).
  /// \throws InputError for a frame out of range
  void pose(std::size_t frame, Eigen::MatrixX3d& out);
  /// \brief The same for a pose and morph weights of the caller's (one weight per morph
  /// target of the model, SkinnedModel::morph_targets order; other parts' are ignored).
  void pose(const Pose& pose, const std::vector<double>& morph_weights, Eigen::MatrixX3d& out);

  /// The part's morph targets carried into the tets (#V×3 each, metres per unit weight),
  /// in SkinnedModel::morph_targets order of the part's targets.
  const std::vector<Eigen::MatrixX3d>& morph_displacements() const;
  std::size_t num_frames() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace artimate::rig
