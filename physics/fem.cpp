#include "physics/fem.h"

#include "core/error.h"
#include "core/parallel.h"
#include "mesh/tet_measures.h"
#include "physics/contact.h"
#include "physics/hyperelastic.h"

#include <Eigen/LU>
#ifdef ARTIMATE_PHYSICS_CHOLMOD
#include <Eigen/CholmodSupport>
#else
#include <Eigen/SparseCholesky>
#endif

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace artimate::physics {

namespace {

using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;
using Mat9x12 = Eigen::Matrix<double, 9, 12>;
constexpr double kInf = std::numeric_limits<double>::infinity();

// ∂vec(F)/∂x for a linear tet: F = Σ_a x_a ⊗ ∇N_a, so F_ij depends on x_{a,i} with ∇N_a(j).
Mat9x12 dfdx(const Eigen::Matrix3d& dm_inv) {
  Eigen::Matrix<double, 3, 4> grad_n;
  grad_n.rightCols<3>() = dm_inv.transpose();
  grad_n.col(0) = -grad_n.rightCols<3>().rowwise().sum();
  Mat9x12 d = Mat9x12::Zero();
  for (int a = 0; a < 4; ++a) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        d(i + 3 * j, 3 * a + i) = grad_n(j, a);
      }
    }
  }
  return d;
}

Eigen::Matrix3d deformation_gradient(const Eigen::MatrixX3d& x, const Eigen::RowVector4i& t,
                                     const Eigen::Matrix3d& dm_inv) {
  Eigen::Matrix3d ds;
  for (int c = 0; c < 3; ++c) {
    ds.col(c) = (x.row(t(c + 1)) - x.row(t(0))).transpose();
  }
  return ds * dm_inv;
}

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

} // namespace

std::string to_string(Formulation f) {
  return f == Formulation::linear_tet ? "linear_tet" : "nodal_incompressibility";
}

Formulation parse_formulation(const std::string& text) {
  if (text == "nodal_incompressibility") return Formulation::nodal_incompressibility;
  if (text == "linear_tet") return Formulation::linear_tet;
  throw InputError("formulation '" + text + "': expected nodal_incompressibility or linear_tet");
}

struct TongueFem::Cache {
#ifdef ARTIMATE_PHYSICS_CHOLMOD
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> factor;
#else
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> factor;
#endif
  bool analysed = false;
  Cache() {
#ifdef ARTIMATE_PHYSICS_CHOLMOD
    factor.cholmod().print = 0; // library code never prints: failures are handled (shifted)
#endif
  }
};

/// The assembly of energies, gradients and Hessians (lower triangle in pattern_'s order).
struct TongueFem::Assembly {
  const TongueFem& fem;
  int threads = 0;

  Eigen::Index rank_in_column(Eigen::Index i, Eigen::Index j) const {
    const auto begin = fem.col_nodes_.begin() + fem.col_offsets_[j];
    const auto end = fem.col_nodes_.begin() + fem.col_offsets_[j + 1];
    return std::lower_bound(begin, end, i) - begin;
  }

  // Adds the 3×3 block M at node rows i, node columns j (any order) to the lower triangle.
  void add_block(double* values, Eigen::Index i, Eigen::Index j, const Eigen::Matrix3d& m) const {
    const int* outer = fem.pattern_.outerIndexPtr();
    if (i == j) {
      for (int c = 0; c < 3; ++c) {
        const Eigen::Index base = outer[3 * j + c];
        for (int r = c; r < 3; ++r) {
          values[base + r - c] += m(r, c);
        }
      }
      return;
    }
    Eigen::Matrix3d block = m;
    if (i < j) {
      std::swap(i, j);
      block.transposeInPlace();
    }
    const Eigen::Index k = rank_in_column(i, j);
    for (int c = 0; c < 3; ++c) {
      const Eigen::Index base = outer[3 * j + c] + (3 - c) + 3 * (k - 1);
      for (int r = 0; r < 3; ++r) {
        values[base + r] += block(r, c);
      }
    }
  }

  // Elastic energy; gradient (3#V) and Hessian values (pattern_ order) when asked.
  // Returns +inf when a tet is inverted.
  double elastic(const Eigen::MatrixX3d& x, Eigen::VectorXd* grad, Eigen::VectorXd* values,
                 bool project) const {
    const mesh::TetMesh& m = fem.rest_;
    const Eigen::Index nt = m.num_tets(), nv = m.num_vertices();
    const Material& mat = fem.material_;
    const double kappa = mat.bulk_modulus_pa;
    const bool nodal = fem.options_.formulation == Formulation::nodal_incompressibility;

    Eigen::VectorXd tet_j(nt);
    for (Eigen::Index t = 0; t < nt; ++t) {
      tet_j(t) = deformation_gradient(x, m.tets.row(t), fem.dm_inv_[t]).determinant();
      if (!(tet_j(t) > 0.0)) {
        return kInf;
      }
    }
    Eigen::VectorXd node_j = Eigen::VectorXd::Zero(nv);
    double volumetric = 0.0;
    if (nodal) {
      for (Eigen::Index t = 0; t < nt; ++t) {
        for (int a = 0; a < 4; ++a) {
          node_j(m.tets(t, a)) += 0.25 * tet_j(t) * fem.tet_volume0_(t);
        }
      }
      for (Eigen::Index n = 0; n < nv; ++n) {
        node_j(n) /= fem.node_volume0_(n);
        volumetric += 0.5 * kappa * fem.node_volume0_(n) * (node_j(n) - 1.0) * (node_j(n) - 1.0);
      }
    }
    const bool want_grad = grad != nullptr, want_hess = values != nullptr;
    Eigen::VectorXd tet_energy(nt);
    std::vector<Vec12> tet_grad(want_grad || want_hess ? nt : 0);
    std::vector<Vec12> tet_dv(want_hess && nodal ? nt : 0); // ∂V_t/∂x
    std::vector<Mat12> tet_hess(want_hess ? nt : 0);
    std::vector<char> bad(std::size_t(nt), 0);
    ParallelOptions po;
    po.threads = threads;
    po.chunk = 256;
    parallel_for(std::size_t(nt), po, [&](std::size_t, std::size_t begin, std::size_t end) {
      for (std::size_t ts = begin; ts < end; ++ts) {
        const Eigen::Index t = Eigen::Index(ts);
        const Eigen::Matrix3d F = deformation_gradient(x, m.tets.row(t), fem.dm_inv_[t]);
        const double v0 = fem.tet_volume0_(t);
        double w = 0.0;
        Eigen::Matrix3d P;
        Matrix9d H;
        if (!deviatoric_density(mat, F, &w, (want_grad || want_hess) ? &P : nullptr,
                                want_hess ? &H : nullptr)) {
          bad[ts] = 1;
          continue;
        }
        const double J = tet_j(t);
        double pressure; // ∂U/∂V_t · (1 / V_t⁰)… as a stress: the element sees p cof(F)
        if (nodal) {
          pressure = 0.0;
          for (int a = 0; a < 4; ++a) {
            pressure += 0.25 * kappa * (node_j(m.tets(t, a)) - 1.0);
          }
          tet_energy(t) = v0 * w;
        } else {
          pressure = kappa * (J - 1.0);
          tet_energy(t) = v0 * (w + 0.5 * kappa * (J - 1.0) * (J - 1.0));
        }
        if (!want_grad && !want_hess) {
          continue;
        }
        const Mat9x12 d = dfdx(fem.dm_inv_[t]);
        const Eigen::Matrix3d cof = cofactor(F);
        const Eigen::Matrix3d Ptot = P + pressure * cof;
        tet_grad[ts] = v0 * d.transpose() * Eigen::Map<const Eigen::Matrix<double, 9, 1>>(Ptot.data());
        if (want_hess) {
          Matrix9d Htot = H + pressure * determinant_hessian(F);
          if (!nodal) {
            const Eigen::Map<const Eigen::Matrix<double, 9, 1>> c(cof.data());
            Htot.noalias() += kappa * c * c.transpose();
          }
          if (project) {
            project_psd(Htot);
          }
          tet_hess[ts] = v0 * d.transpose() * Htot * d;
          if (nodal) {
            tet_dv[ts] = v0 * d.transpose() * Eigen::Map<const Eigen::Matrix<double, 9, 1>>(cof.data());
          }
        }
      }
    });
    if (std::find(bad.begin(), bad.end(), 1) != bad.end()) {
      return kInf;
    }
    double energy = volumetric;
    for (Eigen::Index t = 0; t < nt; ++t) {
      energy += tet_energy(t);
    }
    if (want_grad) {
      grad->setZero(3 * nv);
      for (Eigen::Index t = 0; t < nt; ++t) {
        for (int a = 0; a < 4; ++a) {
          grad->segment<3>(3 * m.tets(t, a)) += tet_grad[std::size_t(t)].segment<3>(3 * a);
        }
      }
    }
    if (want_hess) {
      values->setZero(fem.pattern_.nonZeros());
      double* v = values->data();
      for (Eigen::Index t = 0; t < nt; ++t) {
        const Mat12& k = tet_hess[std::size_t(t)];
        for (int a = 0; a < 4; ++a) {
          for (int b = 0; b <= a; ++b) {
            add_block(v, m.tets(t, a), m.tets(t, b), k.block<3, 3>(3 * a, 3 * b));
          }
        }
      }
      if (nodal) {
        // Gauss–Newton part of the nodal volumetric energy, (κ / V_n⁰) w_n w_nᵀ with
        // w_n = Σ_{t∋n} ∂V_t/∂x / 4 over the star of n (positive semidefinite).
        std::vector<Eigen::Vector3d> w;
        for (Eigen::Index n = 0; n < nv; ++n) {
          const Eigen::Index s0 = fem.star_offsets_[n], s1 = fem.star_offsets_[n + 1];
          const auto sb = fem.star_nodes_.begin() + s0, se = fem.star_nodes_.begin() + s1;
          w.assign(std::size_t(s1 - s0), Eigen::Vector3d::Zero());
          for (Eigen::Index q = fem.node_tet_offsets_[n]; q < fem.node_tet_offsets_[n + 1]; ++q) {
            const Eigen::Index t = fem.node_tets_[q];
            for (int a = 0; a < 4; ++a) {
              const auto pos = std::lower_bound(sb, se, Eigen::Index(m.tets(t, a))) - sb;
              w[std::size_t(pos)] += 0.25 * tet_dv[std::size_t(t)].segment<3>(3 * a);
            }
          }
          const double coef = kappa / fem.node_volume0_(n);
          for (std::size_t a = 0; a < w.size(); ++a) {
            for (std::size_t b = 0; b <= a; ++b) {
              add_block(v, sb[Eigen::Index(a)], sb[Eigen::Index(b)], coef * w[a] * w[b].transpose());
            }
          }
        }
      }
    }
    return energy;
  }
};

TongueFem::TongueFem(const mesh::TetMesh& rest, const Material& material, const FemOptions& options)
    : rest_(rest), material_(material), options_(options) {
  validate(material_);
  mesh::require_valid_tet_mesh(rest_);
  const Eigen::Index nv = rest_.num_vertices(), nt = rest_.num_tets();
  if (nt == 0) {
    throw InputError(rest_.name + ": tet mesh has no tets");
  }
  if (options_.formulation != Formulation::nodal_incompressibility &&
      options_.formulation != Formulation::linear_tet) {
    throw InputError("FEM options: unknown formulation");
  }
  dm_inv_.resize(std::size_t(nt));
  tet_volume0_.resize(nt);
  node_volume0_.setZero(nv);
  double edge_sum = 0.0;
  std::vector<std::vector<Eigen::Index>> around(static_cast<std::size_t>(nv));
  for (Eigen::Index t = 0; t < nt; ++t) {
    Eigen::Matrix3d dm;
    for (int c = 0; c < 3; ++c) {
      dm.col(c) = (rest_.vertices.row(rest_.tets(t, c + 1)) - rest_.vertices.row(rest_.tets(t, 0))).transpose();
    }
    dm_inv_[std::size_t(t)] = dm.inverse();
    tet_volume0_(t) = dm.determinant() / 6.0;
    for (int a = 0; a < 4; ++a) {
      node_volume0_(rest_.tets(t, a)) += 0.25 * tet_volume0_(t);
      around[std::size_t(rest_.tets(t, a))].push_back(t);
      for (int b = a + 1; b < 4; ++b) {
        edge_sum += (rest_.vertices.row(rest_.tets(t, a)) - rest_.vertices.row(rest_.tets(t, b))).norm();
      }
    }
  }
  mean_edge_ = edge_sum / double(6 * nt);
  node_tet_offsets_.assign(1, 0);
  star_offsets_.assign(1, 0);
  std::vector<std::vector<Eigen::Index>> coupled(static_cast<std::size_t>(nv));
  const bool nodal = options_.formulation == Formulation::nodal_incompressibility;
  for (Eigen::Index n = 0; n < nv; ++n) {
    if (around[std::size_t(n)].empty()) {
      throw InputError(rest_.name + ": vertex " + std::to_string(n) +
                       " belongs to no tet (an unreferenced vertex would make the system singular)");
    }
    std::vector<Eigen::Index> star;
    for (Eigen::Index t : around[std::size_t(n)]) {
      node_tets_.push_back(t);
      for (int a = 0; a < 4; ++a) {
        star.push_back(rest_.tets(t, a));
      }
    }
    std::sort(star.begin(), star.end());
    star.erase(std::unique(star.begin(), star.end()), star.end());
    node_tet_offsets_.push_back(Eigen::Index(node_tets_.size()));
    star_nodes_.insert(star_nodes_.end(), star.begin(), star.end());
    star_offsets_.push_back(Eigen::Index(star_nodes_.size()));
    if (nodal) {
      for (std::size_t a = 0; a < star.size(); ++a) {
        for (std::size_t b = 0; b <= a; ++b) {
          coupled[std::size_t(star[b])].push_back(star[a]); // star sorted: star[a] ≥ star[b]
        }
      }
    } else {
      for (Eigen::Index s : star) {
        if (s >= n) coupled[std::size_t(n)].push_back(s);
      }
    }
  }
  col_offsets_.assign(1, 0);
  std::vector<Eigen::Triplet<double>> trip;
  for (Eigen::Index j = 0; j < nv; ++j) {
    auto& c = coupled[std::size_t(j)];
    c.push_back(j);
    std::sort(c.begin(), c.end());
    c.erase(std::unique(c.begin(), c.end()), c.end());
    col_nodes_.insert(col_nodes_.end(), c.begin(), c.end());
    col_offsets_.push_back(Eigen::Index(col_nodes_.size()));
    for (Eigen::Index i : c) {
      for (int cc = 0; cc < 3; ++cc) {
        for (int r = (i == j ? cc : 0); r < 3; ++r) {
          trip.emplace_back(3 * i + r, 3 * j + cc, 0.0);
        }
      }
    }
    std::vector<Eigen::Index>().swap(c);
  }
  pattern_.resize(3 * nv, 3 * nv);
  pattern_.setFromTriplets(trip.begin(), trip.end());
  pattern_.makeCompressed();
}

TongueFem::~TongueFem() = default;

namespace {

void require_positions(const Eigen::MatrixX3d& x, Eigen::Index nv, const char* what) {
  if (x.rows() != nv) {
    throw InputError(std::string(what) + ": " + std::to_string(x.rows()) + " rows, expected " +
                     std::to_string(nv) + " (one per tet mesh vertex)");
  }
}

} // namespace

double TongueFem::elastic_energy(const Eigen::MatrixX3d& positions) const {
  require_positions(positions, rest_.num_vertices(), "positions");
  return Assembly{*this}.elastic(positions, nullptr, nullptr, false);
}

Eigen::VectorXd TongueFem::elastic_gradient(const Eigen::MatrixX3d& positions) const {
  require_positions(positions, rest_.num_vertices(), "positions");
  Eigen::VectorXd g = Eigen::VectorXd::Constant(3 * rest_.num_vertices(), std::nan(""));
  Assembly{*this}.elastic(positions, &g, nullptr, false);
  return g;
}

Eigen::SparseMatrix<double> TongueFem::elastic_hessian(const Eigen::MatrixX3d& positions,
                                                       bool projected) const {
  require_positions(positions, rest_.num_vertices(), "positions");
  Eigen::VectorXd values;
  if (!std::isfinite(Assembly{*this}.elastic(positions, nullptr, &values, projected))) {
    throw InputError("elastic_hessian: a tet is inverted");
  }
  Eigen::SparseMatrix<double> lower = pattern_;
  std::copy(values.data(), values.data() + values.size(), lower.valuePtr());
  Eigen::SparseMatrix<double> full = lower.selfadjointView<Eigen::Lower>();
  return full;
}

Eigen::VectorXd TongueFem::tet_jacobians(const Eigen::MatrixX3d& positions) const {
  require_positions(positions, rest_.num_vertices(), "positions");
  Eigen::VectorXd j(rest_.num_tets());
  for (Eigen::Index t = 0; t < rest_.num_tets(); ++t) {
    j(t) = deformation_gradient(positions, rest_.tets.row(t), dm_inv_[std::size_t(t)]).determinant();
  }
  return j;
}

Eigen::VectorXd TongueFem::nodal_jacobians(const Eigen::MatrixX3d& positions) const {
  const Eigen::VectorXd tj = tet_jacobians(positions);
  Eigen::VectorXd nj = Eigen::VectorXd::Zero(rest_.num_vertices());
  for (Eigen::Index t = 0; t < rest_.num_tets(); ++t) {
    for (int a = 0; a < 4; ++a) {
      nj(rest_.tets(t, a)) += 0.25 * tj(t) * tet_volume0_(t);
    }
  }
  return nj.cwiseQuotient(node_volume0_);
}

Eigen::VectorXd TongueFem::von_mises(const Eigen::MatrixX3d& positions) const {
  require_positions(positions, rest_.num_vertices(), "positions");
  Eigen::VectorXd vm(rest_.num_tets());
  for (Eigen::Index t = 0; t < rest_.num_tets(); ++t) {
    const Eigen::Matrix3d F = deformation_gradient(positions, rest_.tets.row(t), dm_inv_[std::size_t(t)]);
    double w;
    Eigen::Matrix3d P;
    vm(t) = deviatoric_density(material_, F, &w, &P) ? physics::von_mises(F, P) : std::nan("");
  }
  return vm;
}

namespace {

struct Frame {
  std::vector<char> dof_fixed;      // 3#V
  std::vector<Eigen::Index> fixed_dofs;
  Eigen::VectorXd target;           // 3#V, meaningful at fixed dofs
  std::vector<char> node_fixed;     // all three coordinates fixed
  std::vector<std::vector<char>> exempt; // per obstacle, per surface node
};

} // namespace

SolveResult TongueFem::solve(const FrameConstraints& fc, const Eigen::MatrixX3d& initial,
                             const SolveOptions& so) const {
  const Eigen::Index nv = rest_.num_vertices(), ns = rest_.num_surface_vertices;
  // ---- preconditions, before anything is computed
  require_positions(initial, nv, "initial positions");
  if (!initial.allFinite()) {
    throw InputError("initial positions: not finite");
  }
  if (Eigen::Index(fc.fixed_nodes.size()) != fc.fixed_positions.rows()) {
    throw InputError("fixed_positions: " + std::to_string(fc.fixed_positions.rows()) +
                     " rows for " + std::to_string(fc.fixed_nodes.size()) + " fixed nodes");
  }
  if (!fc.fixed_positions.allFinite()) {
    throw InputError("fixed_positions: not finite");
  }
  if (Eigen::Index(fc.pull_nodes.size()) != fc.pull_targets.rows()) {
    throw InputError("pull_targets: " + std::to_string(fc.pull_targets.rows()) + " rows for " +
                     std::to_string(fc.pull_nodes.size()) + " pull nodes");
  }
  if (!fc.pull_targets.allFinite()) {
    throw InputError("pull_targets: not finite");
  }
  if (!(std::isfinite(fc.pull_stiffness_n_per_m) && fc.pull_stiffness_n_per_m >= 0)) {
    throw InputError("pull_stiffness_n_per_m = " + number(fc.pull_stiffness_n_per_m) + " (expected >= 0)");
  }
  if (!(std::isfinite(fc.contact_tolerance_m) && fc.contact_tolerance_m > 0)) {
    throw InputError("contact_tolerance_m = " + number(fc.contact_tolerance_m) + " (expected > 0)");
  }
  if (!(fc.max_resolved_depth_m >= 0) || std::isnan(fc.max_resolved_depth_m)) {
    throw InputError("max_resolved_depth_m = " + number(fc.max_resolved_depth_m) + " (expected >= 0)");
  }
  if (fc.roller_dofs.size() != fc.roller_values_m.size()) {
    throw InputError("roller_values_m: " + std::to_string(fc.roller_values_m.size()) +
                     " values for " + std::to_string(fc.roller_dofs.size()) + " roller dofs");
  }
  for (const Obstacle& o : fc.obstacles) {
    if (!o.surface) {
      throw InputError("obstacle '" + o.name + "': no surface");
    }
  }
  if (so.max_newton_iterations < 1 || so.max_load_steps < 1 || so.max_contact_rounds < 0 ||
      !(so.residual_tolerance > 0) || !(so.contact_stiffness_n_per_m >= 0) ||
      !std::isfinite(so.contact_stiffness_n_per_m)) {
    throw InputError("solve options: max_newton_iterations and max_load_steps must be >= 1, "
                     "max_contact_rounds >= 0, residual_tolerance > 0, contact_stiffness >= 0");
  }
  Frame fr;
  fr.dof_fixed.assign(std::size_t(3 * nv), 0);
  fr.node_fixed.assign(std::size_t(nv), 0);
  fr.target = Eigen::Map<const Eigen::VectorXd>(Eigen::MatrixXd(initial.transpose()).data(), 3 * nv);
  for (std::size_t i = 0; i < fc.fixed_nodes.size(); ++i) {
    const Eigen::Index n = fc.fixed_nodes[i];
    if (n < 0 || n >= nv) {
      throw InputError("fixed_nodes[" + std::to_string(i) + "] = " + std::to_string(n) +
                       ": out of range [0, " + std::to_string(nv) + ")");
    }
    if (fr.node_fixed[std::size_t(n)]) {
      throw InputError("fixed_nodes: node " + std::to_string(n) + " listed twice");
    }
    fr.node_fixed[std::size_t(n)] = 1;
    for (int a = 0; a < 3; ++a) {
      fr.dof_fixed[std::size_t(3 * n + a)] = 1;
      fr.target(3 * n + a) = fc.fixed_positions(Eigen::Index(i), a);
    }
  }
  for (std::size_t i = 0; i < fc.roller_dofs.size(); ++i) {
    const Eigen::Index d = fc.roller_dofs[i];
    if (d < 0 || d >= 3 * nv) {
      throw InputError("roller_dofs[" + std::to_string(i) + "] = " + std::to_string(d) +
                       ": out of range [0, " + std::to_string(3 * nv) + ")");
    }
    if (fr.dof_fixed[std::size_t(d)]) {
      throw InputError("roller_dofs: coordinate " + std::to_string(d) + " is already fixed");
    }
    if (!std::isfinite(fc.roller_values_m[i])) {
      throw InputError("roller_values_m: not finite");
    }
    fr.dof_fixed[std::size_t(d)] = 1;
    fr.target(d) = fc.roller_values_m[i];
  }
  for (std::size_t i = 0; i < fc.pull_nodes.size(); ++i) {
    if (fc.pull_nodes[i] < 0 || fc.pull_nodes[i] >= nv) {
      throw InputError("pull_nodes[" + std::to_string(i) + "] = " + std::to_string(fc.pull_nodes[i]) +
                       ": out of range [0, " + std::to_string(nv) + ")");
    }
  }
  for (Eigen::Index d = 0; d < 3 * nv; ++d) {
    if (fr.dof_fixed[std::size_t(d)]) fr.fixed_dofs.push_back(d);
  }
  Assembly as{*this, so.threads};
  if (!std::isfinite(as.elastic(initial, nullptr, nullptr, false))) {
    throw InputError("initial positions: a tet is inverted (J <= 0)");
  }

  // ---- contact set-up: exempt pairs (already deeper than max_resolved_depth_m)
  const std::size_t no = fc.obstacles.size();
  fr.exempt.assign(no, std::vector<char>(std::size_t(ns), 0));
  SolveResult res;
  for (std::size_t o = 0; o < no; ++o) {
    for (Eigen::Index i = 0; i < ns; ++i) {
      if (fr.node_fixed[std::size_t(i)]) continue;
      const double d = (*fc.obstacles[o].surface)(initial.row(i).transpose());
      if (d < -fc.max_resolved_depth_m) {
        fr.exempt[o][std::size_t(i)] = 1;
        res.contact_exempt_nodes.push_back(i);
      }
    }
  }
  std::sort(res.contact_exempt_nodes.begin(), res.contact_exempt_nodes.end());
  res.contact_exempt_nodes.erase(
      std::unique(res.contact_exempt_nodes.begin(), res.contact_exempt_nodes.end()),
      res.contact_exempt_nodes.end());

  const double activation = std::max(4.0 * fc.contact_tolerance_m, 0.5 * mean_edge_);
  const double margin = 0.5 * fc.contact_tolerance_m;
  // Half-spaces at x; also the deepest penetration (non-exempt, non-fixed) and overall.
  auto contacts = [&](const Eigen::MatrixX3d& x, std::vector<HalfSpace>* spaces, double* deepest,
                      double* deepest_all) {
    std::vector<std::vector<HalfSpace>> per(no);
    std::vector<double> pen(no, 0.0), pen_all(no, 0.0);
    for (std::size_t o = 0; o < no; ++o) {
      const mesh::SignedDistance& sd = *fc.obstacles[o].surface;
      for (Eigen::Index i = 0; i < ns; ++i) {
        mesh::SurfacePoint sp;
        const Eigen::Vector3d xi = x.row(i).transpose();
        const double d = sd(xi, &sp);
        pen_all[o] = std::max(pen_all[o], -d);
        if (fr.node_fixed[std::size_t(i)] || fr.exempt[o][std::size_t(i)]) continue;
        pen[o] = std::max(pen[o], -d);
        if (spaces && d < activation) {
          Eigen::Vector3d n = std::abs(d) > 1e-9 * mean_edge_ ? Eigen::Vector3d((xi - sp.point) / d)
                                                               : sd.pseudo_normal(sp);
          per[o].push_back(HalfSpace{i, sp.point, n.normalized(), margin});
        }
      }
    }
    if (spaces) {
      spaces->clear();
      for (auto& p : per) spaces->insert(spaces->end(), p.begin(), p.end());
    }
    if (deepest) *deepest = no ? std::max(0.0, *std::max_element(pen.begin(), pen.end())) : 0.0;
    if (deepest_all) *deepest_all = no ? std::max(0.0, *std::max_element(pen_all.begin(), pen_all.end())) : 0.0;
  };

  // ---- the factorisation: symbolic analysis cached (it depends on the mesh only)
  std::unique_lock<std::mutex> lock(cache_mutex_, std::try_to_lock);
  std::unique_ptr<Cache> local;
  Cache* cache;
  if (lock.owns_lock()) {
    if (!cache_) cache_ = std::make_unique<Cache>();
    cache = cache_.get();
  } else {
    local = std::make_unique<Cache>();
    cache = local.get();
  }
  Eigen::SparseMatrix<double> K = pattern_;
  if (!cache->analysed) {
    K.coeffs().setOnes();
    for (Eigen::Index c = 0; c < K.outerSize(); ++c) {
      K.valuePtr()[K.outerIndexPtr()[c]] = 1e3; // diagonally dominant for the analysis
    }
    cache->factor.analyzePattern(K);
    cache->analysed = true;
  }

  const double mu = shear_modulus(material_);
  const double force_floor = mu * mean_edge_ * mean_edge_ * 1e-3;
  double kc = so.contact_stiffness_n_per_m > 0 ? so.contact_stiffness_n_per_m
                                                : material_.bulk_modulus_pa * mean_edge_;
  const double kp = fc.pull_stiffness_n_per_m;
  const Eigen::Index ndof = 3 * nv;
  auto as_vec = [](const Eigen::MatrixX3d& x) {
    Eigen::VectorXd v(3 * x.rows());
    for (Eigen::Index i = 0; i < x.rows(); ++i) v.segment<3>(3 * i) = x.row(i).transpose();
    return v;
  };
  auto as_mat = [](const Eigen::VectorXd& v) {
    Eigen::MatrixX3d x(v.size() / 3, 3);
    for (Eigen::Index i = 0; i < x.rows(); ++i) x.row(i) = v.segment<3>(3 * i).transpose();
    return x;
  };
  auto total_energy = [&](const Eigen::MatrixX3d& x, const std::vector<HalfSpace>& hs) {
    const double e = as.elastic(x, nullptr, nullptr, false);
    if (!std::isfinite(e)) return kInf;
    return e + pull_energy(x, fc.pull_nodes, fc.pull_targets, kp) + contact_penalty(x, hs, kc);
  };

  // One load step: Newton from x towards Dirichlet values `target` (fixed dofs); false + why.
  auto newton = [&](Eigen::MatrixX3d& x, const Eigen::VectorXd& target, std::string& why) {
    std::vector<HalfSpace> hs;
    std::vector<Eigen::Triplet<double>> extra;
    Eigen::VectorXd g, values, ge, step(ndof), rhs(ndof);
    // The half-spaces are recomputed only when Newton has converged for the current ones (an
    // outer fixed point): recomputing them every iteration lets nodes near open-shell borders
    // or between two parts switch planes from one iteration to the next and never settle.
    // Each refresh keeps the previous refresh's planes too (those it does not repeat): a node
    // that alternates between two planes (a concave corner, two parts) is then held by both
    // and the fixed point does not cycle.
    bool hs_current = false;
    std::vector<HalfSpace> fresh, previous;
    auto refresh = [&] {
      contacts(x, &fresh, nullptr, nullptr);
      hs = fresh;
      for (const HalfSpace& p : previous) {
        bool repeated = false;
        for (const HalfSpace& q : fresh) {
          if (q.node == p.node && q.normal.dot(p.normal) > 1.0 - 1e-9 &&
              std::abs(q.normal.dot(q.point - p.point)) < 1e-6 * mean_edge_) {
            repeated = true;
            break;
          }
        }
        if (!repeated) hs.push_back(p);
      }
      previous = fresh;
      hs_current = true;
    };
    for (int it = 0;; ) {
      if (it == 0 && !hs_current) {
        refresh();
      }
      Eigen::VectorXd xv = as_vec(x);
      Eigen::VectorXd r = Eigen::VectorXd::Zero(ndof);
      double rmax = 0.0;
      for (Eigen::Index d : fr.fixed_dofs) {
        r(d) = target(d) - xv(d);
        rmax = std::max(rmax, std::abs(r(d)));
      }
      const double e_el = as.elastic(x, &ge, &values, true);
      if (!std::isfinite(e_el)) {
        why = "a tet inverted";
        return false;
      }
      g = ge;
      extra.clear();
      const double energy = e_el + pull_energy(x, fc.pull_nodes, fc.pull_targets, kp, &g, &extra) +
                            contact_penalty(x, hs, kc, &g, &extra);
      double gfree = 0.0;
      {
        Eigen::VectorXd gf = g;
        for (Eigen::Index d : fr.fixed_dofs) gf(d) = 0.0;
        gfree = gf.norm();
      }
      res.residual_norm = gfree / std::max(ge.norm(), force_floor);
      if (rmax == 0.0 && res.residual_norm < so.residual_tolerance) {
        if (!hs_current) {
          refresh();
          continue; // re-check the residual with the half-spaces of this position
        }
        double deepest = 0.0;
        contacts(x, nullptr, &deepest, nullptr);
        if (deepest <= fc.contact_tolerance_m) {
          return true;
        }
        if (res.contact_rounds >= so.max_contact_rounds) {
          why = "penetration " + number(deepest * 1e3) + " mm exceeds the tolerance " +
                number(fc.contact_tolerance_m * 1e3) + " mm after " + std::to_string(res.contact_rounds) +
                " penalty increases";
          return false;
        }
        kc *= 10.0;
        ++res.contact_rounds;
        continue;
      }
      if (it >= so.max_newton_iterations) {
        why = "no convergence in " + std::to_string(so.max_newton_iterations) +
              " Newton iterations (relative residual " + number(res.residual_norm) + ")";
        return false;
      }
      ++it;
      ++res.newton_iterations;
      // K = elastic + pull + contact; fixed rows and columns replaced by identity · scale.
      std::copy(values.data(), values.data() + values.size(), K.valuePtr());
      {
        Eigen::SparseMatrix<double> E(ndof, ndof);
        E.setFromTriplets(extra.begin(), extra.end());
        for (Eigen::Index d = 0; d < ndof; ++d) {
          if (E.outerIndexPtr()[d + 1] > E.outerIndexPtr()[d]) {
            for (Eigen::SparseMatrix<double>::InnerIterator e(E, d); e; ++e) {
              if (e.row() >= e.col()) K.coeffRef(e.row(), e.col()) += e.value();
            }
          }
        }
      }
      rhs = -g;
      if (rmax > 0.0) {
        rhs -= K.selfadjointView<Eigen::Lower>() * r;
      }
      double diag_scale = 0.0;
      for (Eigen::Index c = 0; c < ndof; ++c) {
        diag_scale = std::max(diag_scale, K.valuePtr()[K.outerIndexPtr()[c]]);
      }
      for (Eigen::Index c = 0; c < ndof; ++c) {
        const bool cf = fr.dof_fixed[std::size_t(c)];
        for (Eigen::Index q = K.outerIndexPtr()[c]; q < K.outerIndexPtr()[c + 1]; ++q) {
          const Eigen::Index row = K.innerIndexPtr()[q];
          if (cf || fr.dof_fixed[std::size_t(row)]) {
            K.valuePtr()[q] = (row == c) ? diag_scale : 0.0;
          }
        }
      }
      for (Eigen::Index d : fr.fixed_dofs) rhs(d) = diag_scale * r(d);
      // Factorise; a (near-)singular matrix (free rigid modes) gets a growing diagonal shift.
      bool solved = false;
      for (double shift = 0.0; shift <= diag_scale; shift = shift == 0.0 ? 1e-10 * diag_scale : shift * 100.0) {
        if (shift > 0.0) {
          for (Eigen::Index c = 0; c < ndof; ++c) {
            if (!fr.dof_fixed[std::size_t(c)]) K.valuePtr()[K.outerIndexPtr()[c]] += shift;
          }
        }
        cache->factor.factorize(K);
        if (cache->factor.info() != Eigen::Success) continue;
        step = cache->factor.solve(rhs);
        if (cache->factor.info() != Eigen::Success || !step.allFinite()) continue;
        for (Eigen::Index d : fr.fixed_dofs) step(d) = r(d);
        Eigen::VectorXd gf = g;
        for (Eigen::Index d : fr.fixed_dofs) gf(d) = 0.0;
        if (rmax > 0.0 || gf.dot(step) <= 0.0) { // a Dirichlet move need not descend
          solved = true;
          break;
        }
      }
      if (!solved) {
        why = "the Newton system could not be solved";
        return false;
      }
      // Backtracking on the total energy (the half-spaces frozen for this iteration).
      const double slope = g.dot(step);
      bool accepted = false;
      Eigen::MatrixX3d trial;
      for (double alpha = 1.0; alpha > 1e-10; alpha *= 0.5) {
        trial = as_mat(xv + alpha * step);
        const double e1 = total_energy(trial, hs);
        if (!std::isfinite(e1)) continue;
        if (rmax > 0.0 || e1 <= energy + 1e-4 * alpha * slope ||
            std::abs(e1 - energy) <= 1e-13 * std::abs(energy)) {
          accepted = true; // with alpha < 1 the Dirichlet rest stays in r for the next iteration
          break;
        }
      }
      if (!accepted) {
        why = "the line search found no decrease (relative residual " + number(res.residual_norm) + ")";
        return false;
      }
      x = trial;
      hs_current = false;
    }
  };

  const Eigen::VectorXd start = as_vec(initial);
  bool ok = false;
  std::string why;
  Eigen::MatrixX3d x;
  for (int steps = 1; steps <= so.max_load_steps; steps *= 2) {
    x = initial;
    res.load_steps = steps;
    ok = true;
    for (int s = 1; s <= steps && ok; ++s) {
      Eigen::VectorXd target = start;
      for (Eigen::Index d : fr.fixed_dofs) {
        target(d) = start(d) + (double(s) / steps) * (fr.target(d) - start(d));
      }
      ok = newton(x, target, why);
    }
    if (ok || fr.fixed_dofs.empty()) break;
  }
  res.converged = ok;
  if (!ok) {
    res.failure = why + (res.load_steps > 1 ? " (with " + std::to_string(res.load_steps) + " load steps)" : "");
  }
  res.positions = x;
  res.contact_stiffness_n_per_m = kc;
  res.elastic_energy_j = elastic_energy(x);
  res.tet_j = tet_jacobians(x);
  res.node_j = nodal_jacobians(x);
  res.von_mises_pa = von_mises(x);
  contacts(x, nullptr, &res.max_penetration_m, &res.max_penetration_all_m);
  return res;
}

std::vector<Eigen::Index> surface_patch(const mesh::TetMesh& rest, const Eigen::Vector3d& anchor,
                                        double radius_m) {
  if (!anchor.allFinite()) {
    throw InputError("surface_patch: anchor not finite");
  }
  if (!(std::isfinite(radius_m) && radius_m >= 0)) {
    throw InputError("surface_patch: radius " + number(radius_m) + " m (expected finite, >= 0)");
  }
  std::vector<Eigen::Index> out;
  const Eigen::Index ns = std::min(rest.num_surface_vertices, rest.num_vertices());
  for (Eigen::Index i = 0; i < ns; ++i) {
    if ((rest.vertices.row(i).transpose() - anchor).norm() <= radius_m) out.push_back(i);
  }
  return out;
}

} // namespace artimate::physics
