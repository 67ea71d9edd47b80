#include "pipeline/tongue_tets.h"

#include "core/error.h"
#include "mesh/measures.h"
#include "mesh/tet_measures.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace artimate::pipeline {

using nlohmann::json;

void require_skinned_tongue(const Bundle& b) {
  const std::string src = b.where();
  const mesh::SurfaceMesh& tongue = b.tongue(); // throws without one
  const auto tp = static_cast<std::size_t>(b.tongue_part);
  if (tp >= b.model.weights.size() || !b.model.weights[tp]) {
    throw InputError(src + ": the tongue '" + tongue.name + "' has no skin weights");
  }
  const rig::SkinWeights& w = *b.model.weights[tp];
  if (w.num_vertices() != tongue.num_vertices()) {
    throw InputError(src + ": the tongue '" + tongue.name + "' has " + std::to_string(tongue.num_vertices()) +
                     " vertices but " + std::to_string(w.num_vertices()) +
                     " skin weights: the model does not match its weights");
  }
  rig::require_valid_weights(w, tongue.num_vertices(), static_cast<int>(b.model.armature.bones.size()),
                             src + ": the tongue's weights");
}

TongueTets tetrahedralize_tongue(const Bundle& b, const mesh::TetrahedralizeOptions& tets,
                                 const rig::TetWeightsOptions& weights) {
  require_skinned_tongue(b);
  const mesh::SurfaceMesh& tongue = b.tongue();
  mesh::SurfaceMesh named = tongue;
  named.name = b.where() + ": " + (tongue.name.empty() ? std::string("tongue") : tongue.name);
  TongueTets t;
  const auto t0 = std::chrono::steady_clock::now();
  t.tets = mesh::tetrahedralize(named, tets);
  t.tetgen_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t.tets.name = tongue.name;
  t.stats = mesh::tet_mesh_stats(t.tets);
  t.tetgen_switches = mesh::tetgen_switches(tets, 1.0 / mesh::bounding_box(tongue).diagonal());
  t.weights = rig::tet_weights(t.tets, *b.model.weights[static_cast<std::size_t>(b.tongue_part)], weights);
  return t;
}

json to_json(const TongueTets& t) {
  return {{"tetgen_switches", t.tetgen_switches},
          {"vertices", t.stats.num_vertices},
          {"interior_vertices", t.stats.num_interior_vertices},
          {"tets", t.stats.num_tets},
          {"volume_mm3", t.stats.volume_m3 * 1e9},
          {"min_dihedral_deg", t.stats.min_dihedral_deg},
          {"max_dihedral_deg", t.stats.max_dihedral_deg},
          {"max_radius_edge_ratio", t.stats.max_radius_edge_ratio},
          {"mean_radius_edge_ratio", t.stats.mean_radius_edge_ratio},
          {"tetgen_seconds", t.tetgen_s}};
}

namespace {

std::vector<std::int64_t> evenly_spaced(const std::vector<std::int64_t>& frames, std::size_t n) {
  if (frames.size() <= n) {
    return frames;
  }
  std::vector<std::int64_t> out;
  for (std::size_t i = 0; i < n; ++i) {
    out.push_back(frames[i * (frames.size() - 1) / (n - 1)]);
  }
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

} // namespace

std::vector<std::int64_t> resolve_vtk_frames(const VtkFrameChoice& choice, const std::vector<std::int64_t>& measured,
                                             std::int64_t num_frames, const std::string& measured_what) {
  switch (choice.mode) {
  case VtkFrameChoice::Mode::automatic:
    return evenly_spaced(measured, 50);
  case VtkFrameChoice::Mode::none:
    return {};
  case VtkFrameChoice::Mode::all:
    return measured;
  case VtkFrameChoice::Mode::listed:
    break;
  }
  std::vector<std::int64_t> frames = choice.frames.resolve(num_frames);
  for (const std::int64_t f : frames) {
    if (std::find(measured.begin(), measured.end(), f) == measured.end()) {
      throw InputError(choice.frames.what + ": frame " + std::to_string(f) + " is not among the measured frames (" +
                       measured_what + ")");
    }
  }
  return frames;
}

std::string vtu_frame_file(std::int64_t frame) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "frame_%06lld.vtu", static_cast<long long>(frame));
  return buf;
}

} // namespace artimate::pipeline
