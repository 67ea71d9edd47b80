#include "rig/poser.h"

#include "core/error.h"

namespace artimate::rig {

Poser::Poser(const SkinnedModel& model, const SkinningOptions& options)
    : model_(model), options_(options) {
  if (model.weights.size() != model.parts.size()) {
    throw InputError("poser: " + std::to_string(model.weights.size()) + " weights for " +
                     std::to_string(model.parts.size()) + " parts");
  }
  parts_.resize(model.parts.size());
  for (std::size_t i = 0; i < model.parts.size(); ++i) {
    if (model.weights[i]) {
      parts_[i].skinner.emplace(model.armature, *model.weights[i], model.parts[i].vertices, options);
    }
  }
  const std::size_t nf = model.animation.frames.size();
  for (std::size_t k = 0; k < model.morph_targets.size(); ++k) {
    const SkinnedModel::MorphTarget& m = model.morph_targets[k];
    const std::string who = "poser: morph target '" + m.name + "'";
    if (m.part < 0 || m.part >= static_cast<int>(model.parts.size())) {
      throw InputError(who + ": part " + std::to_string(m.part) + " is out of range");
    }
    const auto p = static_cast<std::size_t>(m.part);
    if (m.displacements.rows() != model.parts[p].num_vertices() || !m.displacements.allFinite()) {
      throw InputError(who + ": " + std::to_string(m.displacements.rows()) +
                       " displacements (finite) expected " +
                       std::to_string(model.parts[p].num_vertices()));
    }
    if (m.weights.size() != nf) {
      throw InputError(who + ": " + std::to_string(m.weights.size()) + " weights for " +
                       std::to_string(nf) + " frames");
    }
    PartState& s = parts_[p];
    s.morphs.push_back(k);
    if (!s.skinner) {
      continue; // a static part: morphs move its rest vertices only
    }
    if (options.method == SkinningMethod::lbs) {
      if (!s.morphed) {
        s.morphed.emplace(model.armature, *model.weights[p], model.parts[p].vertices, options);
      }
    } else {
      s.targets.emplace_back(model.armature, *model.weights[p],
                             Eigen::MatrixX3d(model.parts[p].vertices + m.displacements), options);
    }
  }
  weights_.assign(model.morph_targets.size(), 0.0);
}

bool Poser::has_morph_targets(std::size_t part) const {
  return part < parts_.size() && !parts_[part].morphs.empty();
}

void Poser::pose(std::size_t part, std::size_t frame, Eigen::MatrixX3d& out) {
  if (frame >= model_.animation.frames.size()) {
    throw InputError("poser: frame " + std::to_string(frame) + " is out of range (the animation has " +
                     std::to_string(model_.animation.frames.size()) + " frames)");
  }
  for (std::size_t k = 0; k < model_.morph_targets.size(); ++k) {
    weights_[k] = model_.morph_targets[k].weights[frame];
  }
  pose(part, model_.animation.frames[frame], weights_, out);
}

void Poser::pose(std::size_t part, const Pose& pose, const std::vector<double>& morph_weights,
                 Eigen::MatrixX3d& out) {
  if (part >= parts_.size()) {
    throw InputError("poser: part " + std::to_string(part) + " is out of range (" +
                     std::to_string(parts_.size()) + " parts)");
  }
  if (morph_weights.size() != model_.morph_targets.size()) {
    throw InputError("poser: " + std::to_string(morph_weights.size()) + " morph weights for " +
                     std::to_string(model_.morph_targets.size()) + " morph targets");
  }
  PartState& s = parts_[part];
  const Eigen::MatrixX3d& rest = model_.parts[part].vertices;
  bool active = false;
  for (const std::size_t k : s.morphs) {
    active = active || morph_weights[k] != 0.0;
  }
  if (!active) {
    if (s.skinner) {
      s.skinner->skin(pose, out);
    } else {
      out = rest;
    }
    return;
  }
  if (!s.skinner || options_.method == SkinningMethod::lbs) {
    s.rest_plus = rest;
    for (const std::size_t k : s.morphs) {
      if (morph_weights[k] != 0.0) {
        s.rest_plus += morph_weights[k] * model_.morph_targets[k].displacements;
      }
    }
    if (!s.skinner) {
      out = s.rest_plus;
      return;
    }
    s.morphed->set_rest_vertices(s.rest_plus);
    s.morphed->skin(pose, out);
    return;
  }
  // DQS: skin(rest) + Σ w_k (skin(rest + D_k) − skin(rest)).
  s.skinner->skin(pose, out);
  const Eigen::MatrixX3d base = out;
  for (std::size_t j = 0; j < s.morphs.size(); ++j) {
    const double w = morph_weights[s.morphs[j]];
    if (w != 0.0) {
      s.targets[j].skin(pose, s.scratch);
      out += w * (s.scratch - base);
    }
  }
}

std::vector<Eigen::MatrixX3d> Poser::pose_all(std::size_t frame) {
  std::vector<Eigen::MatrixX3d> out(parts_.size());
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    pose(i, frame, out[i]);
  }
  return out;
}

} // namespace artimate::rig
