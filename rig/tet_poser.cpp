#include "rig/tet_poser.h"

#include "core/error.h"
#include "rig/tet_weights.h"

#include <optional>
#include <string>
#include <utility>

namespace artimate::rig {

struct TetPoser::Impl {
  SkinnedModel model;                  // one part: the tet vertices; the part's morph targets extended
  std::vector<std::size_t> morphs;     // per morph target of `model`, its index in the source model
  std::vector<Eigen::MatrixX3d> displacements;
  std::optional<Poser> poser;          // reads `model`, so Impl never moves
  std::vector<double> weights;         // scratch
};

namespace {

std::string part_label(const SkinnedModel& model, std::size_t part) {
  const std::string& name = model.parts[part].name;
  return name.empty() ? "part " + std::to_string(part) : "part '" + name + "'";
}

} // namespace

TetPoser::TetPoser(const SkinnedModel& model, std::size_t part, const mesh::TetMesh& tets,
                   const SkinWeights& tet_weights, const SkinningOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (part >= model.parts.size()) {
    throw InputError("tet poser: part " + std::to_string(part) + " out of range (the model has " +
                     std::to_string(model.parts.size()) + " parts)");
  }
  const mesh::SurfaceMesh& surface = model.parts[part];
  if (!model.weights[part]) {
    throw InputError("tet poser: " + part_label(model, part) + " has no skin weights (a static part)");
  }
  if (tets.num_surface_vertices != surface.num_vertices() ||
      tets.vertices.topRows(tets.num_surface_vertices) != surface.vertices) {
    throw InputError("tet poser: the tet mesh of " + part_label(model, part) +
                     " does not start with the part's " + std::to_string(surface.num_vertices()) +
                     " vertices (it has " + std::to_string(tets.num_surface_vertices) +
                     " surface vertices); tetrahedralise the part itself");
  }
  if (tet_weights.num_vertices() != tets.num_vertices()) {
    throw InputError("tet poser: " + std::to_string(tet_weights.num_vertices()) + " weights for the " +
                     std::to_string(tets.num_vertices()) + " tet vertices of " + part_label(model, part));
  }
  Impl& m = *impl_;
  m.model.name = model.name;
  mesh::SurfaceMesh volume;
  volume.name = surface.name;
  volume.vertices = tets.vertices;
  volume.faces = tets.boundary_faces;
  m.model.parts.push_back(std::move(volume));
  m.model.weights.emplace_back(tet_weights);
  m.model.armature = model.armature;
  m.model.animation = model.animation;
  m.model.jaw_joint_head = model.jaw_joint_head;

  // Every morph target of the part, extended at once (3 columns each).
  std::vector<std::size_t> own;
  for (std::size_t k = 0; k < model.morph_targets.size(); ++k) {
    if (model.morph_targets[k].part == static_cast<int>(part)) {
      own.push_back(k);
    }
  }
  if (!own.empty()) {
    Eigen::MatrixXd surface_values(surface.num_vertices(), 3 * static_cast<Eigen::Index>(own.size()));
    for (std::size_t i = 0; i < own.size(); ++i) {
      const SkinnedModel::MorphTarget& t = model.morph_targets[own[i]];
      if (t.displacements.rows() != surface.num_vertices()) {
        throw InputError("tet poser: morph target '" + t.name + "' has " + std::to_string(t.displacements.rows()) +
                         " displacements for the " + std::to_string(surface.num_vertices()) + " vertices of " +
                         part_label(model, part));
      }
      surface_values.middleCols(3 * static_cast<Eigen::Index>(i), 3) = t.displacements;
    }
    const Eigen::MatrixXd extended = harmonic_extension(tets, surface_values);
    for (std::size_t i = 0; i < own.size(); ++i) {
      const SkinnedModel::MorphTarget& t = model.morph_targets[own[i]];
      SkinnedModel::MorphTarget e;
      e.name = t.name;
      e.part = 0;
      e.displacements = extended.middleCols(3 * static_cast<Eigen::Index>(i), 3);
      e.weights = t.weights;
      m.displacements.push_back(e.displacements);
      m.model.morph_targets.push_back(std::move(e));
      m.morphs.push_back(own[i]);
    }
  }
  m.poser.emplace(m.model, options);
  m.weights.assign(m.morphs.size(), 0.0);
}

TetPoser::~TetPoser() = default;
TetPoser::TetPoser(TetPoser&&) noexcept = default;
TetPoser& TetPoser::operator=(TetPoser&&) noexcept = default;

void TetPoser::pose(std::size_t frame, Eigen::MatrixX3d& out) { impl_->poser->pose(0, frame, out); }

void TetPoser::pose(const Pose& pose, const std::vector<double>& morph_weights, Eigen::MatrixX3d& out) {
  Impl& m = *impl_;
  for (std::size_t i = 0; i < m.morphs.size(); ++i) {
    if (m.morphs[i] >= morph_weights.size()) {
      throw InputError("tet poser: " + std::to_string(morph_weights.size()) + " morph weights for a model with " +
                       "morph target " + std::to_string(m.morphs[i]) + " on this part");
    }
    m.weights[i] = morph_weights[m.morphs[i]];
  }
  m.poser->pose(0, pose, m.weights, out);
}

const std::vector<Eigen::MatrixX3d>& TetPoser::morph_displacements() const { return impl_->displacements; }

std::size_t TetPoser::num_frames() const { return impl_->model.animation.frames.size(); }

} // namespace artimate::rig
