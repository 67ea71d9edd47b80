#pragma once
/// \file
/// \brief The bundle's rest tongue as tets, shared by the jobs that measure it in the volume
/// (audit, physics, compile's corrective layer): checks, TetGen, interior weights, the
/// report block, and which measured frames are written as VTK.

#include "mesh/tet_measures.h"
#include "mesh/tet_mesh.h"
#include "mesh/tetrahedralize.h"
#include "pipeline/bundle.h"
#include "pipeline/frames.h"
#include "rig/tet_weights.h"
#include "rig/weights.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <vector>

namespace artimate::pipeline {

/// \brief Throws unless the bundle has a skinned tongue whose weights fit it.
/// \throws InputError naming the bundle and what is wrong
void require_skinned_tongue(const Bundle& bundle);

/// \brief The rest tongue tetrahedralised, with its interior weights.
struct TongueTets {
  mesh::TetMesh tets;         ///< first rows: the tongue's vertices (mesh::tetrahedralize())
  mesh::TetMeshStats stats;
  rig::SkinWeights weights;   ///< one per tet vertex (rig::tet_weights())
  std::string tetgen_switches;
  double tetgen_s = 0.0;      ///< wall time of TetGen
};

/// \throws InputError (require_skinned_tongue), TopologyError (open or self-intersecting
///         tongue, naming the bundle and the faces), SolverError (TetGen)
TongueTets tetrahedralize_tongue(const Bundle& bundle, const mesh::TetrahedralizeOptions& tets = {},
                                 const rig::TetWeightsOptions& weights = {});

/// \brief report.json's "tet_mesh": switches, counts, volume (mm³), quality, TetGen time.
nlohmann::json to_json(const TongueTets& tets);

/// \brief Which measured frames are written as .vtu.
struct VtkFrameChoice {
  enum class Mode {
    automatic, ///< at most 50, evenly spaced over the measured frames
    none,      ///< no VTK output
    all,       ///< every measured frame
    listed,    ///< `frames` (each must be measured)
  };
  Mode mode = Mode::automatic;
  FrameSelection frames; ///< with Mode::listed
};

/// \brief The frames to write among `measured` (ascending or not; kept in their order).
/// \throws InputError naming a listed frame that is not measured, and as FrameSelection::resolve
std::vector<std::int64_t> resolve_vtk_frames(const VtkFrameChoice& choice,
                                             const std::vector<std::int64_t>& measured,
                                             std::int64_t num_frames, const std::string& measured_what);

/// \brief `frame_000123.vtu`.
std::string vtu_frame_file(std::int64_t frame);

} // namespace artimate::pipeline
