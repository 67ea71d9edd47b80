#include "pipeline/physics.h"

#include "core/error.h"
#include "core/file_io.h"
#include "mesh/tet_measures.h"
#include "mesh/triangle_tree.h"
#include "pipeline/audit.h"
#include "pipeline/contact.h"
#include "pipeline/output_folder.h"
#include "rig/tet_poser.h"
#include "viz/audit_plots.h"
#include "viz/vtk_series.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

namespace artimate::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

std::string to_string(PhysicsReference r) { return r == PhysicsReference::passive ? "passive" : "projection"; }

std::vector<PhysicsReference> parse_references(std::string_view text) {
  if (text == "passive") {
    return {PhysicsReference::passive};
  }
  if (text == "projection") {
    return {PhysicsReference::projection};
  }
  if (text == "both") {
    return {PhysicsReference::passive, PhysicsReference::projection};
  }
  throw InputError("physics: unknown reference '" + std::string(text) + "' (expected passive, projection or both)");
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string fmt(double v, int decimals) {
  if (!std::isfinite(v)) {
    return "-";
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) {
    return kNaN;
  }
  std::sort(v.begin(), v.end());
  const double pos = q * double(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - double(lo)) * (v[hi] - v[lo]);
}

double mean_tet_edge(const mesh::TetMesh& t) {
  static const int e[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  double sum = 0.0;
  for (Eigen::Index i = 0; i < t.tets.rows(); ++i) {
    for (const auto& k : e) {
      sum += (t.vertices.row(t.tets(i, k[0])) - t.vertices.row(t.tets(i, k[1]))).norm();
    }
  }
  return t.tets.rows() > 0 ? sum / double(6 * t.tets.rows()) : 0.0;
}

/// The tongue coils of the bundle as points of Bundle::targets and rows of its virtual coil
/// binding: tongue coils come first in both, in the order of coils_info.
std::vector<CoilPatch> coil_patches(const Bundle& b, const mesh::TetMesh& tets, double radius) {
  if (b.targets.num_frames() != b.num_frames() || b.targets.num_points() == 0) {
    throw InputError(b.where() + ": no IK targets (validation/targets.pos) to glue the coils to");
  }
  std::vector<CoilPatch> out;
  int row = 0;
  for (const CoilInfo& c : b.coils_info) {
    if (c.role != CoilRole::tongue && c.role != CoilRole::fixed) {
      continue;
    }
    const int k = row++;
    if (c.role != CoilRole::tongue) {
      continue;
    }
    if (k >= b.targets.num_points() || b.targets.names()[static_cast<std::size_t>(k)] != c.node ||
        k >= b.virtual_coil_binding.rest.rows()) {
      throw InputError(b.where() + ": the targets and virtual coils do not list tongue coil " + c.node +
                       " in the manifest's order");
    }
    CoilPatch p;
    p.name = c.node;
    p.target = k;
    p.anchor = b.virtual_coil_binding.anchors[static_cast<std::size_t>(k)].point;
    p.rest = b.virtual_coil_binding.rest.row(k).transpose();
    p.nodes = physics::surface_patch(tets, p.anchor, radius);
    if (p.nodes.empty()) {
      throw InputError(b.where() + ": coil " + c.node + ": no tongue surface node within " + fmt(radius * 1e3, 2) +
                       " mm of its anchor (" + fmt(p.anchor.x() * 1e3, 1) + ", " + fmt(p.anchor.y() * 1e3, 1) +
                       ", " + fmt(p.anchor.z() * 1e3, 1) + ") mm; raise the coil patch radius");
    }
    out.push_back(std::move(p));
  }
  if (out.empty()) {
    throw InputError(b.where() + ": no tongue coil to drive the FEM reference");
  }
  return out;
}

struct Attachment {
  std::vector<Eigen::Index> nodes;
  bool follows_jaw = true;
  std::string rule;
};

Attachment attachment_nodes(const Bundle& b, const mesh::TetMesh& tets, const PhysicsSetupOptions& o) {
  Attachment a;
  std::vector<std::size_t> parts;
  for (std::size_t i = 0; i < b.model.parts.size(); ++i) {
    if (static_cast<int>(i) == b.tongue_part) {
      continue;
    }
    const bool named = !o.attachment_part.empty() && b.model.parts[i].name == o.attachment_part;
    const bool jaw = o.attachment_part.empty() && i < b.bindings.size() && b.bindings[i] == PartBinding::jaw;
    if (named || jaw) {
      parts.push_back(i);
    }
  }
  if (!o.attachment_part.empty() && parts.empty()) {
    std::string names;
    for (std::size_t i = 0; i < b.model.parts.size(); ++i) {
      if (static_cast<int>(i) != b.tongue_part) {
        names += (names.empty() ? "" : ", ") + b.model.parts[i].name;
      }
    }
    throw InputError(b.where() + ": attachment part '" + o.attachment_part + "' is not a rigid part of the model (" +
                     names + ")");
  }
  const double d = o.attachment_distance_m;
  std::set<Eigen::Index> nodes;
  if (!parts.empty()) {
    std::string names;
    for (const std::size_t i : parts) {
      const mesh::SurfaceMesh& m = b.model.parts[i];
      names += (names.empty() ? "" : ", ") + m.name;
      a.follows_jaw = i < b.bindings.size() && b.bindings[i] == PartBinding::jaw;
      const mesh::SignedDistance sd(m.vertices, m.faces);
      for (Eigen::Index v = 0; v < tets.num_vertices(); ++v) {
        if (sd(tets.vertices.row(v).transpose()) <= d) {
          nodes.insert(v);
        }
      }
    }
    a.rule = "tet nodes within " + fmt(d * 1e3, 2) + " mm of (or inside) " + names +
             (a.follows_jaw ? ", moved rigidly with the jaw" : ", fixed in the head frame");
  } else {
    const Eigen::Vector3d root = b.model.armature.root_position;
    a.follows_jaw = b.model.armature.is_root_jaw_attached;
    for (Eigen::Index v = 0; v < tets.num_vertices(); ++v) {
      if ((tets.vertices.row(v).transpose() - root).norm() <= d) {
        nodes.insert(v);
      }
    }
    a.rule = "tet nodes within " + fmt(d * 1e3, 2) + " mm of the armature's root node " + b.model.armature.root_node +
             (a.follows_jaw ? ", moved rigidly with the jaw" : ", fixed in the head frame") +
             " (the model has no part bound to the jaw)";
  }
  if (nodes.empty()) {
    throw InputError(b.where() + ": no tongue node for the attachment (" + a.rule +
                     "); raise the attachment distance or name the attachment part");
  }
  a.nodes.assign(nodes.begin(), nodes.end());
  return a;
}

/// The posed rigid parts as signed distances: fixed parts once, jaw parts per frame.
class PosedObstacles {
public:
  explicit PosedObstacles(const Bundle& b) : b_(b) {
    for (std::size_t i = 0; i < b.model.parts.size(); ++i) {
      if (static_cast<int>(i) == b.tongue_part) {
        continue;
      }
      Part p;
      p.index = i;
      p.follows_jaw = i < b.bindings.size() && b.bindings[i] == PartBinding::jaw;
      if (!p.follows_jaw) {
        p.distance.emplace(b.model.parts[i].vertices, b.model.parts[i].faces);
      }
      parts_.push_back(std::move(p));
    }
  }
  std::vector<physics::Obstacle> at(const RigidTransform& jaw) {
    std::vector<physics::Obstacle> out;
    for (Part& p : parts_) {
      const mesh::SurfaceMesh& m = b_.model.parts[p.index];
      if (p.follows_jaw) {
        Eigen::MatrixX3d v(m.vertices.rows(), 3);
        for (Eigen::Index r = 0; r < v.rows(); ++r) {
          v.row(r) = jaw.apply(m.vertices.row(r).transpose()).transpose();
        }
        p.distance.emplace(v, m.faces);
      }
      out.push_back({m.name, &*p.distance});
    }
    return out;
  }

private:
  struct Part {
    std::size_t index = 0;
    bool follows_jaw = false;
    std::optional<mesh::SignedDistance> distance;
  };
  const Bundle& b_;
  std::vector<Part> parts_;
};

TongueMeasures measure(const physics::TongueFem& fem, const compare::ContactMeter& meter, double rest_volume,
                       const Eigen::MatrixX3d& x, const Eigen::VectorXd& tet_j, double energy, const RigidTransform& jaw) {
  const mesh::TetMesh& rest = fem.rest();
  TongueMeasures m;
  m.volume_ratio = mesh::tet_volumes(x, rest.tets).sum() / rest_volume;
  m.min_j = tet_j.size() > 0 ? tet_j.minCoeff() : 1.0;
  m.max_j = tet_j.size() > 0 ? tet_j.maxCoeff() : 1.0;
  m.inverted_tets = (tet_j.array() <= 0.0).count();
  m.elastic_energy_j = energy;
  m.contact = meter.measure(x.topRows(rest.num_surface_vertices), jaw);
  for (const auto& c : m.contact) {
    m.max_penetration_m = std::max(m.max_penetration_m, c.depth_m);
  }
  return m;
}

json measures_json(const TongueMeasures& m, const std::vector<std::string>& parts) {
  json contact = json::object();
  for (std::size_t i = 0; i < parts.size() && i < m.contact.size(); ++i) {
    contact[parts[i]] = {{"depth_mm", m.contact[i].depth_m * 1e3},
                         {"area_mm2", m.contact[i].area_m2 * 1e6},
                         {"vertices", m.contact[i].vertices}};
  }
  return {{"volume_ratio", m.volume_ratio},
          {"min_j", m.min_j},
          {"max_j", m.max_j},
          {"inverted_tets", m.inverted_tets},
          {"elastic_energy_mj", m.elastic_energy_j * 1e3},
          {"max_penetration_mm", m.max_penetration_m * 1e3},
          {"contact", contact}};
}

/// Summary statistics of one series of values.
json range_json(const std::vector<double>& v, double scale = 1.0) {
  if (v.empty()) {
    return json::object();
  }
  double lo = v.front(), hi = v.front(), sum = 0.0;
  for (const double x : v) {
    lo = std::min(lo, x);
    hi = std::max(hi, x);
    sum += x;
  }
  return {{"min", lo * scale}, {"mean", sum / double(v.size()) * scale}, {"max", hi * scale}};
}

struct FrameArrays {
  std::vector<double> v_ratio, min_j, penetration, energy;
};

FrameArrays arrays(const std::vector<const TongueMeasures*>& ms) {
  FrameArrays a;
  for (const TongueMeasures* m : ms) {
    a.v_ratio.push_back(m->volume_ratio);
    a.min_j.push_back(m->min_j);
    a.penetration.push_back(m->max_penetration_m);
    a.energy.push_back(m->elastic_energy_j);
  }
  return a;
}

json series_summary(const std::vector<const TongueMeasures*>& ms) {
  const FrameArrays a = arrays(ms);
  std::int64_t contact = 0, inverted = 0;
  for (const TongueMeasures* m : ms) {
    contact += m->max_penetration_m > 0.0 ? 1 : 0;
    inverted += m->inverted_tets > 0 ? 1 : 0;
  }
  return {{"volume_ratio", range_json(a.v_ratio)},
          {"min_j", range_json(a.min_j)},
          {"max_penetration_mm", range_json(a.penetration, 1e3)},
          {"elastic_energy_mj", range_json(a.energy, 1e3)},
          {"frames_with_penetration", contact},
          {"frames_with_inverted_tets", inverted}};
}

std::string frames_csv(const PhysicsJobResult& r, const std::vector<std::string>& parts) {
  std::ostringstream o;
  o << "frame,time_s,surface,converged,newton_iterations,load_steps,residual,solve_s,volume_ratio,min_j,max_j,"
       "inverted_tets,elastic_energy_mj,max_penetration_mm,distance_rms_mm,distance_p95_mm,distance_max_mm,"
       "coil_residual_max_mm,targets_moved_out";
  for (const std::string& p : parts) {
    o << ",depth_mm:" << p << ",area_mm2:" << p;
  }
  o << "\n";
  char buf[512];
  auto row = [&](const PhysicsFrame& f, const std::string& surface, const TongueMeasures& m, const ReferenceFrame* rf) {
    std::snprintf(buf, sizeof buf, "%lld,%.6f,%s,%s,%d,%d,%.3e,%.4f,%.6f,%.6f,%.6f,%lld,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d",
                  static_cast<long long>(f.frame), f.time_s, surface.c_str(), rf ? (rf->converged ? "1" : "0") : "",
                  rf ? rf->newton_iterations : 0, rf ? rf->load_steps : 0, rf ? rf->residual : 0.0, rf ? rf->solve_s : 0.0,
                  m.volume_ratio, m.min_j, m.max_j, static_cast<long long>(m.inverted_tets), m.elastic_energy_j * 1e3,
                  m.max_penetration_m * 1e3, rf ? rf->distance_rms_m * 1e3 : 0.0, rf ? rf->distance_p95_m * 1e3 : 0.0,
                  rf ? rf->distance_max_m * 1e3 : 0.0, rf ? rf->coil_residual_max_m * 1e3 : 0.0, f.targets_moved_out);
    o << buf;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      std::snprintf(buf, sizeof buf, ",%.6f,%.6f", m.contact[i].depth_m * 1e3, m.contact[i].area_m2 * 1e6);
      o << buf;
    }
    o << "\n";
  };
  for (const PhysicsFrame& f : r.frames) {
    row(f, "skinned", f.skinned, nullptr);
    for (const ReferenceFrame& rf : f.references) {
      row(f, to_string(rf.reference), rf.measures, &rf);
    }
  }
  return o.str();
}

} // namespace

PhysicsSetup prepare_physics(const Bundle& b, const PhysicsSetupOptions& o) {
  physics::validate(o.material);
  if (!(o.coil_patch_radius_m > 0.0) || !(o.attachment_distance_m >= 0.0) || !(o.projection_weight >= 0.0) ||
      !(o.contact_tolerance_m >= 0.0)) {
    throw InputError("physics: the coil patch radius must be > 0 and the attachment distance, projection weight "
                     "and contact tolerance >= 0");
  }
  require_skinned_tongue(b);
  PhysicsSetup s;
  s.tongue = tetrahedralize_tongue(b, o.tetrahedralize, o.weights);
  const mesh::TetMesh& tets = s.tongue.tets;
  s.coils = coil_patches(b, tets, o.coil_patch_radius_m);
  Attachment a = attachment_nodes(b, tets, o);
  s.attachment_follows_jaw = a.follows_jaw;
  s.attachment_rule = a.rule;
  // A node is glued once: to the jaw before any coil, and to the first coil whose patch
  // holds it.
  std::set<Eigen::Index> taken(a.nodes.begin(), a.nodes.end());
  for (CoilPatch& c : s.coils) {
    const std::size_t before = c.nodes.size();
    std::size_t attached = 0;
    std::vector<Eigen::Index> kept;
    for (const Eigen::Index v : c.nodes) {
      if (taken.insert(v).second) {
        kept.push_back(v);
      } else {
        attached += std::binary_search(a.nodes.begin(), a.nodes.end(), v) ? 1 : 0;
      }
    }
    c.nodes = std::move(kept);
    if (attached > 0) {
      s.warnings.push_back("coil " + c.name + ": " + std::to_string(attached) +
                           " of its patch nodes belong to the attachment and follow it instead");
    }
    if (before - c.nodes.size() > attached) {
      s.warnings.push_back("coil " + c.name + ": " + std::to_string(before - c.nodes.size() - attached) +
                           " of its patch nodes are shared with an earlier coil's patch and follow that coil");
    }
    if (c.nodes.empty()) {
      throw InputError(b.where() + ": coil " + c.name + ": its whole patch lies in the attachment (" + a.rule + ")");
    }
  }
  s.attachment = std::move(a.nodes);
  s.mean_edge_m = mean_tet_edge(tets);
  s.pull_stiffness_n_per_m = o.projection_weight * 2.0 * o.material.c10_pa * s.mean_edge_m;
  return s;
}

namespace {

/// The frames to solve and the frames written as VTK, checked before any work.
struct PhysicsPlan {
  std::vector<std::int64_t> frames;
  std::vector<std::int64_t> vtk_frames;
};

PhysicsPlan plan_physics(const Bundle& b, const PhysicsJobOptions& options) {
  require_output_folder("physics", options.out_dir, options.replace);
  if (options.references.empty()) {
    throw InputError("physics: no reference given (passive, projection or both)");
  }
  if (options.every < 0) {
    throw InputError("physics: --every must be >= 1");
  }
  PhysicsPlan plan;
  if (options.every > 0) {
    for (std::int64_t f = 0; f < b.num_frames(); f += options.every) {
      plan.frames.push_back(f);
    }
  } else {
    plan.frames = options.frames.resolve(b.num_frames());
  }
  plan.vtk_frames =
      resolve_vtk_frames(options.vtk, plan.frames, b.num_frames(), options.every > 0 ? "--every" : options.frames.what);
  return plan;
}

/// What every frame's solve shares.
struct PhysicsModel {
  PhysicsModel(const Bundle& b, const PhysicsJobOptions& options)
      : setup(prepare_physics(b, options.setup)),
        fem(setup.tongue.tets, options.setup.material, options.setup.fem),
        skinner(b.model, static_cast<std::size_t>(b.tongue_part), setup.tongue.tets, setup.tongue.weights,
                rig::SkinningOptions{b.skinning}),
        meter(bundle_contact_meter(b, options.setup.contact)),
        obstacles(b),
        rest_volume(mesh::tet_volumes(setup.tongue.tets).sum()) {
    for (std::size_t i = 0; i < meter.num_parts(); ++i) {
      parts.push_back(meter.part(i).name);
    }
  }
  const mesh::TetMesh& tets() const { return setup.tongue.tets; }
  Eigen::Index num_surface() const { return setup.tongue.tets.num_surface_vertices; }

  PhysicsSetup setup;
  physics::TongueFem fem;
  rig::TetPoser skinner;
  compare::ContactMeter meter;
  PosedObstacles obstacles;
  double rest_volume = 0.0;
  std::vector<std::string> parts;
};

/// The frame's Dirichlet conditions (attachment, coil patches), obstacles and contact
/// tolerance; coil targets inside a rigid part are moved out to its surface.
physics::FrameConstraints frame_constraints(PhysicsModel& m, const Bundle& b, std::int64_t f, double tolerance,
                                            PhysicsFrame& pf, double& coil_residual) {
  const mesh::TetMesh& tets = m.tets();
  const RigidTransform& jaw = b.model.animation.frames[static_cast<std::size_t>(f)].jaw;
  physics::FrameConstraints c;
  std::vector<Eigen::Vector3d> rows;
  for (const Eigen::Index v : m.setup.attachment) {
    const Eigen::Vector3d x = tets.vertices.row(v).transpose();
    c.fixed_nodes.push_back(v);
    rows.push_back(m.setup.attachment_follows_jaw ? jaw.apply(x) : x);
  }
  coil_residual = 0.0;
  for (const CoilPatch& p : m.setup.coils) {
    Eigen::Vector3d target = b.targets.position(f, p.target);
    if (!target.allFinite()) {
      continue;  // no target at this frame: the patch is free
    }
    const Eigen::Vector3d measured = target;
    for (std::size_t i = 0; i < m.meter.num_parts(); ++i) {
      if (m.meter.raw_depth(i, target, jaw) > 0.0) {
        Eigen::Vector3d closest;
        m.meter.signed_distance(i, target, jaw, &closest);
        target = closest;
        ++pf.targets_moved_out;
      }
    }
    coil_residual = std::max(coil_residual, (target - measured).norm());
    const Eigen::Vector3d d = target - p.rest;
    for (const Eigen::Index v : p.nodes) {
      c.fixed_nodes.push_back(v);
      rows.push_back(tets.vertices.row(v).transpose() + d);
    }
  }
  c.fixed_positions.resize(static_cast<Eigen::Index>(rows.size()), 3);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    c.fixed_positions.row(static_cast<Eigen::Index>(i)) = rows[i].transpose();
  }
  c.obstacles = m.obstacles.at(jaw);
  c.contact_tolerance_m = tolerance;
  return c;
}

/// The projection reference's pull: every free surface node towards its skinned position.
void add_pull(const PhysicsModel& m, const Eigen::MatrixX3d& skin, physics::FrameConstraints& c) {
  const std::set<Eigen::Index> fixed(c.fixed_nodes.begin(), c.fixed_nodes.end());
  for (Eigen::Index v = 0; v < m.num_surface(); ++v) {
    if (fixed.count(v) == 0) {
      c.pull_nodes.push_back(v);
    }
  }
  c.pull_targets.resize(static_cast<Eigen::Index>(c.pull_nodes.size()), 3);
  for (std::size_t i = 0; i < c.pull_nodes.size(); ++i) {
    c.pull_targets.row(static_cast<Eigen::Index>(i)) = skin.row(c.pull_nodes[i]);
  }
  c.pull_stiffness_n_per_m = m.setup.pull_stiffness_n_per_m;
}

ReferenceFrame measure_reference(const PhysicsModel& m, PhysicsReference ref, const physics::SolveResult& s,
                                 const Eigen::MatrixX3d& skin, const RigidTransform& jaw) {
  ReferenceFrame rf;
  rf.reference = ref;
  rf.converged = s.converged;
  rf.failure = s.failure;
  rf.newton_iterations = s.newton_iterations;
  rf.load_steps = s.load_steps;
  rf.residual = s.residual_norm;
  rf.measures = measure(m.fem, m.meter, m.rest_volume, s.positions, s.tet_j, s.elastic_energy_j, jaw);
  const Eigen::Index ns = m.num_surface();
  std::vector<double> dist(static_cast<std::size_t>(ns));
  double sq = 0.0;
  for (Eigen::Index v = 0; v < ns; ++v) {
    const double d = (s.positions.row(v) - skin.row(v)).norm();
    dist[static_cast<std::size_t>(v)] = d;
    sq += d * d;
  }
  rf.distance_rms_m = ns > 0 ? std::sqrt(sq / double(ns)) : 0.0;
  rf.distance_p95_m = percentile(dist, 0.95);
  rf.distance_max_m = dist.empty() ? 0.0 : *std::max_element(dist.begin(), dist.end());
  return rf;
}

/// Positions kept for vtk/: [frame] → {skinned, reference 1, ...}.
using KeptPositions = std::map<std::int64_t, std::vector<Eigen::MatrixX3d>>;

/// Solves every planned frame in order, each reference warm-started from its last converged
/// solution.
void solve_frames(PhysicsModel& m, const Bundle& b, const PhysicsJobOptions& options, const PhysicsPlan& plan,
                  PhysicsJobResult& result, KeptPositions& kept, const ProgressCallback& progress) {
  std::vector<Eigen::MatrixX3d> warm(options.references.size(), m.tets().vertices);
  const std::set<std::int64_t> vtk_set(plan.vtk_frames.begin(), plan.vtk_frames.end());
  Eigen::MatrixX3d skin;
  for (std::size_t k = 0; k < plan.frames.size(); ++k) {
    const std::int64_t f = plan.frames[k];
    report(progress, "frame " + std::to_string(k + 1) + "/" + std::to_string(plan.frames.size()),
           0.05 + 0.85 * double(k) / double(plan.frames.size()));
    const RigidTransform& jaw = b.model.animation.frames[static_cast<std::size_t>(f)].jaw;
    m.skinner.pose(static_cast<std::size_t>(f), skin);
    PhysicsFrame pf;
    pf.frame = f;
    pf.time_s = b.time_s(f);
    pf.skinned = measure(m.fem, m.meter, m.rest_volume, skin, m.fem.tet_jacobians(skin), m.fem.elastic_energy(skin), jaw);
    double coil_residual = 0.0;
    const physics::FrameConstraints c =
        frame_constraints(m, b, f, options.setup.contact_tolerance_m, pf, coil_residual);
    const bool keep = vtk_set.count(f) > 0;
    std::vector<Eigen::MatrixX3d> positions;
    if (keep) {
      positions.push_back(skin);
    }
    for (std::size_t r = 0; r < options.references.size(); ++r) {
      const PhysicsReference ref = options.references[r];
      physics::FrameConstraints cr = c;
      if (ref == PhysicsReference::projection) {
        add_pull(m, skin, cr);
      }
      const auto t0 = std::chrono::steady_clock::now();
      const physics::SolveResult s = m.fem.solve(cr, warm[r], options.setup.solve);
      ReferenceFrame rf = measure_reference(m, ref, s, skin, jaw);
      rf.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      rf.coil_residual_max_m = coil_residual;
      if (s.converged) {
        warm[r] = s.positions;
      } else {
        ++result.frames_not_converged;
        result.warnings.push_back("frame " + std::to_string(f) + ", " + to_string(ref) +
                                  " reference: the solve did not converge (" + s.failure + ")");
      }
      if (keep) {
        positions.push_back(s.positions);
      }
      pf.references.push_back(std::move(rf));
    }
    if (keep) {
      kept[f] = std::move(positions);
    }
    result.frames.push_back(std::move(pf));
  }
}

json reference_summary(const PhysicsJobResult& result, std::size_t r) {
  std::vector<const TongueMeasures*> ms;
  std::vector<double> rms, p95, mx, iters, solve_s;
  std::int64_t not_converged = 0;
  for (const PhysicsFrame& f : result.frames) {
    const ReferenceFrame& rf = f.references[r];
    ms.push_back(&rf.measures);
    rms.push_back(rf.distance_rms_m);
    p95.push_back(rf.distance_p95_m);
    mx.push_back(rf.distance_max_m);
    iters.push_back(rf.newton_iterations);
    solve_s.push_back(rf.solve_s);
    not_converged += rf.converged ? 0 : 1;
  }
  json j = series_summary(ms);
  j["frames_not_converged"] = not_converged;
  j["distance_to_skinning_mm"] = {{"rms", range_json(rms, 1e3)}, {"p95", range_json(p95, 1e3)}, {"max", range_json(mx, 1e3)}};
  j["newton_iterations"] = range_json(iters);
  j["solve_s"] = range_json(solve_s);
  return j;
}

json frame_json(const PhysicsFrame& f, const std::vector<std::string>& parts) {
  json jf = {{"frame", f.frame},
             {"time_s", f.time_s},
             {"targets_moved_out", f.targets_moved_out},
             {"skinned", measures_json(f.skinned, parts)}};
  for (const ReferenceFrame& rf : f.references) {
    json x = measures_json(rf.measures, parts);
    x["converged"] = rf.converged;
    if (!rf.converged) {
      x["failure"] = rf.failure;
    }
    x["newton_iterations"] = rf.newton_iterations;
    x["load_steps"] = rf.load_steps;
    x["residual"] = rf.residual;
    x["solve_s"] = rf.solve_s;
    x["distance_to_skinning_mm"] = {
        {"rms", rf.distance_rms_m * 1e3}, {"p95", rf.distance_p95_m * 1e3}, {"max", rf.distance_max_m * 1e3}};
    x["coil_residual_max_mm"] = rf.coil_residual_max_m * 1e3;
    jf[to_string(rf.reference)] = x;
  }
  return jf;
}

json physics_report(const Bundle& b, const PhysicsJobOptions& options, const PhysicsModel& m,
                    const PhysicsJobResult& result) {
  std::vector<const TongueMeasures*> skinned;
  json per_frame = json::array();
  for (const PhysicsFrame& f : result.frames) {
    skinned.push_back(&f.skinned);
    per_frame.push_back(frame_json(f, m.parts));
  }
  json refs = json::object();
  json refs_list = json::array();
  for (std::size_t r = 0; r < options.references.size(); ++r) {
    refs[to_string(options.references[r])] = reference_summary(result, r);
    refs_list.push_back(to_string(options.references[r]));
  }
  json coils = json::array();
  for (const CoilPatch& p : m.setup.coils) {
    coils.push_back({{"coil", p.name},
                     {"anchor_mm", {p.anchor.x() * 1e3, p.anchor.y() * 1e3, p.anchor.z() * 1e3}},
                     {"patch_nodes", p.nodes.size()}});
  }
  const physics::Material& mat = options.setup.material;
  const bool nodal = options.setup.fem.formulation == physics::Formulation::nodal_incompressibility;
  compare::ContactSeries none;
  none.parts = m.parts;
  return {{"format", "artimate-physics"},
          {"format_version", 1},
          {"source", b.where()},
          {"name", b.name},
          {"units", {{"length", "mm"}, {"time", "s"}, {"energy", "mJ"}, {"stress", "kPa"}, {"area", "mm2"}}},
          {"tet_mesh", to_json(m.setup.tongue)},
          {"model",
           {{"material", physics::to_string(mat.model)},
            {"c10_pa", mat.c10_pa},
            {"c20_pa", mat.c20_pa},
            {"bulk_modulus_pa", mat.bulk_modulus_pa},
            {"formulation", nodal ? "nodal_incompressibility" : "linear_tet"},
            {"gravity", false},
            {"activation", "none (passive tissue)"}}},
          {"constraints",
           {{"coil_patch_radius_mm", options.setup.coil_patch_radius_m * 1e3},
            {"coils", coils},
            {"attachment", {{"rule", m.setup.attachment_rule}, {"nodes", m.setup.attachment.size()}}},
            {"contact_tolerance_mm", options.setup.contact_tolerance_m * 1e3},
            {"projection_weight", options.setup.projection_weight},
            {"pull_stiffness_n_per_m", m.setup.pull_stiffness_n_per_m},
            {"mean_edge_mm", m.setup.mean_edge_m * 1e3}}},
          {"contact", compare::to_json(m.meter, none)},
          {"references", refs_list},
          {"frames",
           {{"animation_frames", b.num_frames()}, {"solved", result.frames.size()}, {"frame_rate_hz", b.frame_rate_hz()}}},
          {"frames_not_converged", result.frames_not_converged},
          {"summary", {{"skinned", series_summary(skinned)}, {"references", refs}}},
          {"per_frame", per_frame}};
}

/// vtk/<surface>.pvd and vtk/<surface>/frame_N.vtu for the skinned tets and each reference.
json write_physics_vtk(const fs::path& dir, const Bundle& b, const PhysicsJobOptions& options, const PhysicsModel& m,
                       const PhysicsPlan& plan, const KeptPositions& kept, std::vector<std::string>& files) {
  json vtk = {{"frames", plan.vtk_frames}, {"unit", "mm"}, {"surfaces", json::array()},
              {"cell_data", {"J", "von_mises_kPa"}},
              {"point_data", {"displacement_mm", "distance_to_skinning_mm", "contact_gap_mm"}}};
  if (plan.vtk_frames.empty()) {
    return vtk;
  }
  const mesh::TetMesh& tets = m.tets();
  std::vector<std::string> surfaces = {"skinned"};
  for (const auto r : options.references) {
    surfaces.push_back(to_string(r));
  }
  viz::VtkWriteOptions vo;
  vo.scale = 1000.0;
  vo.unit = "mm";
  vo.write_time = true;
  for (std::size_t si = 0; si < surfaces.size(); ++si) {
    fs::create_directories(dir / "vtk" / surfaces[si]);
    std::vector<viz::PvdEntry> entries;
    for (const std::int64_t f : plan.vtk_frames) {
      const std::vector<Eigen::MatrixX3d>& pos = kept.at(f);
      const Eigen::MatrixX3d& x = pos[si];
      const RigidTransform& jaw = b.model.animation.frames[static_cast<std::size_t>(f)].jaw;
      viz::DataArray disp{"displacement_mm", 3, {}, false};
      viz::DataArray dist{"distance_to_skinning_mm", 1, {}, false};
      viz::DataArray gap{"contact_gap_mm", 1, {}, false};
      for (Eigen::Index v = 0; v < x.rows(); ++v) {
        for (int c = 0; c < 3; ++c) {
          disp.values.push_back((x(v, c) - tets.vertices(v, c)) * 1e3);
        }
        dist.values.push_back((x.row(v) - pos[0].row(v)).norm() * 1e3);
        double g = kNaN;  // signed distance to the nearest rigid part (negative inside)
        for (std::size_t i = 0; i < m.meter.num_parts(); ++i) {
          const double d = m.meter.signed_distance(i, x.row(v).transpose(), jaw);
          g = std::isnan(g) ? d : std::min(g, d);
        }
        gap.values.push_back(std::isnan(g) ? 0.0 : g * 1e3);
      }
      const Eigen::VectorXd j = m.fem.tet_jacobians(x);
      const Eigen::VectorXd vm = m.fem.von_mises(x);
      viz::DataArray jd{"J", 1, std::vector<double>(j.data(), j.data() + j.size()), false};
      viz::DataArray vmd{"von_mises_kPa", 1, std::vector<double>(vm.data(), vm.data() + vm.size()), false};
      for (double& s : vmd.values) {
        s *= 1e-3;
      }
      const std::string rel = surfaces[si] + "/" + vtu_frame_file(f);
      viz::VtkWriteOptions fo = vo;
      fo.time_s = b.time_s(f);
      viz::write_vtu(dir / "vtk" / rel, x, tets.tets, {disp, dist, gap}, {jd, vmd}, fo);
      files.push_back("vtk/" + rel);
      entries.push_back({b.time_s(f), 0, b.tongue().name, rel});
    }
    viz::write_pvd(dir / "vtk" / (surfaces[si] + ".pvd"), entries);
    files.push_back("vtk/" + surfaces[si] + ".pvd");
    vtk["surfaces"].push_back(surfaces[si]);
  }
  return vtk;
}

/// distance_to_skinning.png and penetration.png (they need a display; without one the
/// numbers stand and a warning says so).
json write_physics_plots(const fs::path& dir, const Bundle& b, const PhysicsJobOptions& options,
                         PhysicsJobResult& result, std::vector<std::string>& files) {
  json plots = json::array();
  try {
    std::vector<double> times;
    viz::TimeSeries skinned{"skinned", {}};
    for (const PhysicsFrame& f : result.frames) {
      times.push_back(f.time_s);
      skinned.values.push_back(f.skinned.max_penetration_m * 1e3);
    }
    std::vector<viz::TimeSeries> dist, pen = {skinned};
    for (std::size_t r = 0; r < options.references.size(); ++r) {
      const std::string name = to_string(options.references[r]);
      viz::TimeSeries d{name + " RMS", {}}, mx{name + " max", {}}, p{name, {}};
      for (const PhysicsFrame& f : result.frames) {
        d.values.push_back(f.references[r].distance_rms_m * 1e3);
        mx.values.push_back(f.references[r].distance_max_m * 1e3);
        p.values.push_back(f.references[r].measures.max_penetration_m * 1e3);
      }
      dist.push_back(d);
      dist.push_back(mx);
      pen.push_back(p);
    }
    viz::TimeSeriesPlotOptions po;
    po.segments = plot_segments(b);
    po.lines = {{0.0, false}};
    po.y_label = "distance skinned - FEM (mm)";
    po.title = "Distance of the skinned tongue surface to the FEM reference (" + b.name + ")";
    po.what = "distance plot";
    viz::plot_time_series(times, dist, dir / "distance_to_skinning.png", po);
    files.push_back("distance_to_skinning.png");
    plots.push_back("distance_to_skinning.png");
    po.lines = {{0.0, false}, {options.setup.contact_tolerance_m * 1e3, true}};
    po.y_label = "penetration (mm)";
    po.title = "Deepest penetration into the rigid parts beyond rest (" + b.name + ")";
    po.what = "penetration plot";
    viz::plot_time_series(times, pen, dir / "penetration.png", po);
    files.push_back("penetration.png");
    plots.push_back("penetration.png");
  } catch (const IoError& e) {
    result.warnings.push_back(std::string("plots skipped: ") + e.what());
  }
  return plots;
}

std::string physics_summary(const Bundle& b, const PhysicsJobOptions& options, const PhysicsModel& m,
                            const PhysicsPlan& plan, const PhysicsJobResult& result) {
  const physics::Material& mat = options.setup.material;
  std::ostringstream s;
  s << "physics reference of " << b.name << ": " << result.frames.size() << " of " << b.num_frames()
    << " frames; tongue " << m.setup.tongue.stats.num_tets << " tets, " << m.tets().num_vertices() << " nodes; "
    << physics::to_string(mat.model) << " C10 = " << fmt(mat.c10_pa, 0) << " Pa, C20 = " << fmt(mat.c20_pa, 0)
    << " Pa, kappa = " << fmt(mat.bulk_modulus_pa * 1e-3, 0) << " kPa\n";
  s << "  constraints: " << m.setup.coils.size() << " coil patches ("
    << fmt(options.setup.coil_patch_radius_m * 1e3, 1) << " mm), attachment " << m.setup.attachment.size()
    << " nodes (" << m.setup.attachment_rule << ")\n";
  auto line = [&](const std::string& name, const std::vector<const TongueMeasures*>& ms) {
    const FrameArrays a = arrays(ms);
    s << "  " << name << ": V/V0 " << fmt(*std::min_element(a.v_ratio.begin(), a.v_ratio.end()), 4) << "-"
      << fmt(*std::max_element(a.v_ratio.begin(), a.v_ratio.end()), 4) << ", min J "
      << fmt(*std::min_element(a.min_j.begin(), a.min_j.end()), 3) << ", deepest penetration "
      << fmt(*std::max_element(a.penetration.begin(), a.penetration.end()) * 1e3, 2) << " mm";
  };
  if (!result.frames.empty()) {
    std::vector<const TongueMeasures*> skinned;
    for (const PhysicsFrame& f : result.frames) {
      skinned.push_back(&f.skinned);
    }
    line("skinned", skinned);
    s << "\n";
    for (std::size_t r = 0; r < options.references.size(); ++r) {
      std::vector<const TongueMeasures*> ms;
      double mean_rms = 0.0, max_d = 0.0, mean_s = 0.0;
      std::int64_t nc = 0;
      const double n = double(result.frames.size());
      for (const PhysicsFrame& f : result.frames) {
        const ReferenceFrame& rf = f.references[r];
        ms.push_back(&rf.measures);
        mean_rms += rf.distance_rms_m / n;
        max_d = std::max(max_d, rf.distance_max_m);
        mean_s += rf.solve_s / n;
        nc += rf.converged ? 0 : 1;
      }
      line(to_string(options.references[r]), ms);
      s << "; distance to skinning RMS " << fmt(mean_rms * 1e3, 2) << " mm (mean), max " << fmt(max_d * 1e3, 2)
        << " mm; " << fmt(mean_s, 2) << " s/frame";
      if (nc > 0) {
        s << "; " << nc << " frames NOT converged";
      }
      s << "\n";
    }
  }
  s << "  wrote " << options.out_dir.string() << "/: report.json, frames.csv";
  if (!plan.vtk_frames.empty()) {
    s << ", vtk/ (" << plan.vtk_frames.size() << " frames)";
  }
  for (const auto& f : result.files) {
    if (f.size() > 4 && f.compare(f.size() - 4, 4, ".png") == 0) {
      s << ", " << f;
    }
  }
  s << "\n";
  return s.str();
}

} // namespace

PhysicsJobResult run_physics(const Bundle& b, const PhysicsJobOptions& options, const ProgressCallback& progress) {
  const PhysicsPlan plan = plan_physics(b, options);
  report(progress, "tetrahedralize", 0.0);
  PhysicsModel m(b, options);
  PhysicsJobResult result;
  result.warnings = b.warnings;
  result.warnings.insert(result.warnings.end(), m.setup.warnings.begin(), m.setup.warnings.end());
  KeptPositions kept;
  solve_frames(m, b, options, plan, result, kept, progress);

  report(progress, "writing", 0.92);
  result.report = physics_report(b, options, m, result);
  std::vector<std::string> files;
  write_directory_atomic(
      options.out_dir,
      [&](const fs::path& dir) {
        write_file_atomic(dir / "frames.csv", frames_csv(result, m.parts));
        files.push_back("frames.csv");
        result.report["vtk"] = write_physics_vtk(dir, b, options, m, plan, kept, files);
        result.report["plots"] = options.plots ? write_physics_plots(dir, b, options, result, files) : json::array();
        result.report["warnings"] = result.warnings;
        files.push_back("report.json");
        write_file_atomic(dir / "report.json", result.report.dump(2) + "\n");
      },
      options.replace);
  result.out_dir = options.out_dir;
  result.files = files;
  result.summary = physics_summary(b, options, m, plan, result);
  report(progress, "done", 1.0);
  return result;
}

PhysicsJobResult run_physics(const fs::path& bundle_or_config, const PhysicsJobOptions& options,
                             const ProgressCallback& progress) {
  require_output_folder("physics", options.out_dir, options.replace);
  LoadBundleOptions lo;
  lo.read_validation = true;
  return run_physics(load_bundle_or_config(bundle_or_config, progress, lo), options, progress);
}

} // namespace artimate::pipeline
