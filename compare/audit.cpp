#include "compare/audit.h"

#include "compare/volume.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/text.h"
#include "mesh/tet_measures.h"

#include <Eigen/LU>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <limits>
#include <sstream>


namespace artimate::compare {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) {
    return "-";
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  if (n < 2) {
    return kNaN;
  }
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= double(n);
  my /= double(n);
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  // A constant series (no stretch at all, or a rigid motion) has no correlation; the
  // threshold keeps rounding noise from passing for one.
  if (sxx <= 1e-24 * double(n) || syy <= 1e-24 * double(n)) {
    return kNaN;
  }
  return sxy / std::sqrt(sxx * syy);
}

/// Per-thread, per-mode buffers: a Skinner carries per-frame state, so each thread has its
/// own; everything else is sized once and reused, so a frame allocates nothing but its
/// FrameAudit.
struct ModeWorkspace {
  std::unique_ptr<rig::Skinner> skinner;
  rig::Pose pose;              // the frame's pose with the mode's lateral scale
  Eigen::MatrixX3d posed;
  Eigen::MatrixX3d surface;
  Eigen::MatrixX3d offset;     // corrected modes: −L_IS d_S, the interior solve's right side
  Eigen::MatrixX3d d_surface, d_interior; // corrected modes: the correction, on and inside
  Eigen::VectorXd j;
  std::vector<double> sorted;
  std::vector<std::uint16_t> tet_bin;    // the quantile bin of each tet this frame
  std::vector<std::uint32_t> hist_bin;   // the J-histogram slot of each tet this frame
  std::vector<std::uint32_t> bin_counts; // 4 interleaved copies (lane = tet mod 4)
  std::vector<signed char> bin_slot;     // −1, or the slot of a target bin
  std::vector<std::vector<double>> bin_values;
  std::vector<double> region_volumes;    // 4 copies × #regions
  std::vector<std::uint64_t> histogram4; // 4 copies × (below, bins..., above), all frames
};

/// Per-frame reductions of the tet pass, kept per lane (lane = tet index mod 4): four
/// independent sums and minima instead of one serial chain, combined in a fixed order.
struct TetLanes {
  double total[4] = {0, 0, 0, 0};
  double jmin[4], jmax[4];
  double worst[4] = {0, 0, 0, 0}; // tet index (exact in a double)
  double inverted[4] = {0, 0, 0, 0};
  TetLanes() {
    for (int l = 0; l < 4; ++l) {
      jmin[l] = std::numeric_limits<double>::infinity();
      jmax[l] = -std::numeric_limits<double>::infinity();
    }
  }
};

struct TetPassInput {
  const double* v;         // posed vertices, column-major #V×3
  Eigen::Index stride;     // #V
  const int* corner[4];    // the tets' columns (MatrixX4i is column-major)
  const double* inv_rest;  // 1 / V_t0
  const double* rest;      // V_t0
  Eigen::Index nt;
};

// One tet's J, the operations of the original loop in its order (so J is bit-identical to
// the previous audit and to mesh::volume_ratios up to the final multiply).
inline double tet_j(const TetPassInput& in, Eigen::Index t) {
  const double* v = in.v;
  const Eigen::Index s = in.stride;
  const int a = in.corner[0][t], b = in.corner[1][t], c = in.corner[2][t], d = in.corner[3][t];
  const double ax = v[a], ay = v[a + s], az = v[a + 2 * s];
  const double bx = v[b] - ax, by = v[b + s] - ay, bz = v[b + 2 * s] - az;
  const double cx = v[c] - ax, cy = v[c + s] - ay, cz = v[c + 2 * s] - az;
  const double dx = v[d] - ax, dy = v[d + s] - ay, dz = v[d + 2 * s] - az;
  const double vol = (bx * (cy * dz - cz * dy) + by * (cz * dx - cx * dz) + bz * (cx * dy - cy * dx)) / 6.0;
  return vol * in.inv_rest[t];
}

inline void lane_update(TetLanes& r, int l, double j, double rest, Eigen::Index t) {
  r.total[l] += j * rest;
  if (j < r.jmin[l]) {
    r.jmin[l] = j;
    r.worst[l] = double(t);
  }
  r.jmax[l] = r.jmax[l] < j ? j : r.jmax[l];
  r.inverted[l] += j <= 0.0 ? 1.0 : 0.0;
}

// J of every tet and the per-lane reductions, four tets per step with the four lanes in
// registers (a lane index taken at run time kept them in memory, each update a
// store-to-load round trip). The tets are read as they come: an AVX2 version with gathers
// (vgatherdpd) was 30 % slower than this on the benchmark machine, so there is none.
void tet_pass(const TetPassInput& in, double* __restrict j, TetLanes& r) {
  const double* __restrict rest = in.rest;
  double total[4], jmin[4], jmax[4], worst[4], inverted[4];
  for (int l = 0; l < 4; ++l) {
    total[l] = r.total[l];
    jmin[l] = r.jmin[l];
    jmax[l] = r.jmax[l];
    worst[l] = r.worst[l];
    inverted[l] = r.inverted[l];
  }
  const Eigen::Index nt = in.nt;
  Eigen::Index t = 0;
  for (; t + 4 <= nt; t += 4) {
#pragma GCC unroll 4
    for (int l = 0; l < 4; ++l) {
      const Eigen::Index u = t + l;
      const double jt = tet_j(in, u);
      j[u] = jt;
      total[l] += jt * rest[u];
      if (jt < jmin[l]) {
        jmin[l] = jt;
        worst[l] = double(u);
      }
      jmax[l] = jmax[l] < jt ? jt : jmax[l];
      inverted[l] += jt <= 0.0 ? 1.0 : 0.0;
    }
  }
  for (int l = 0; l < 4; ++l) {
    r.total[l] = total[l];
    r.jmin[l] = jmin[l];
    r.jmax[l] = jmax[l];
    r.worst[l] = worst[l];
    r.inverted[l] = inverted[l];
  }
  for (; t < nt; ++t) {
    const double jt = tet_j(in, t);
    j[t] = jt;
    lane_update(r, static_cast<int>(t & 3), jt, rest[t], t);
  }
}

} // namespace

std::string AuditMode::name() const {
  std::string n = rig::to_string(method).data();
  n += bone_scale == BoneScale::volume_preserving ? "-vp" : "-novp";
  if (corrected) {
    n += "-corrected";
  }
  return n;
}

std::vector<AuditMode> standard_modes() {
  return {{rig::SkinningMethod::lbs, BoneScale::volume_preserving, false},
          {rig::SkinningMethod::lbs, BoneScale::none, false},
          {rig::SkinningMethod::dqs, BoneScale::volume_preserving, false},
          {rig::SkinningMethod::dqs, BoneScale::none, false}};
}

std::vector<AuditMode> parse_modes(std::string_view list) {
  std::vector<AuditMode> all;
  for (auto method : {rig::SkinningMethod::lbs, rig::SkinningMethod::dqs}) {
    for (auto scale : {BoneScale::volume_preserving, BoneScale::none}) {
      for (bool corrected : {false, true}) {
        all.push_back({method, scale, corrected});
      }
    }
  }
  std::vector<AuditMode> out;
  auto add = [&](const AuditMode& m) {
    for (const auto& o : out) {
      if (o.name() == m.name()) {
        return;
      }
    }
    out.push_back(m);
  };
  const AuditMode corrected{rig::SkinningMethod::lbs, BoneScale::volume_preserving, true};
  for (std::string_view raw : split(list, ',')) {
    const std::string item(trim(raw));
    if (item == "all") {
      for (const auto& m : standard_modes()) {
        add(m);
      }
      add(corrected);
      continue;
    }
    if (item == "lbs" || item == "dqs") {
      const auto method = item == "lbs" ? rig::SkinningMethod::lbs : rig::SkinningMethod::dqs;
      add({method, BoneScale::volume_preserving, false});
      add({method, BoneScale::none, false});
      continue;
    }
    if (item == "corrected") {
      add(corrected);
      continue;
    }
    bool found = false;
    for (const auto& m : all) {
      if (m.name() == item) {
        add(m);
        found = true;
      }
    }
    if (!found) {
      throw InputError("unknown audit mode '" + item +
                       "' (expected a comma-separated list of lbs-vp, lbs-novp, dqs-vp, "
                       "dqs-novp, <mode>-corrected, lbs, dqs, corrected, all)");
    }
  }
  if (out.empty()) {
    throw InputError("no audit mode given (expected e.g. 'lbs-vp,dqs-vp' or 'all')");
  }
  return out;
}

struct VolumeAuditor::Impl {
  mesh::TetMesh rest;
  rig::Armature armature;
  rig::SkinWeights weights;
  AuditOptions options;
  Eigen::VectorXd rest_volumes;
  Eigen::VectorXd inv_rest_volumes; // the hot loop multiplies
  double rest_volume = 0.0;
  double rest_surface_volume = 0.0;
  std::unique_ptr<mesh::VolumeMeter> meter;
  std::vector<Region> regions;
  Eigen::VectorXi tet_region;
  std::vector<double> region_rest;
  // Corrected modes: the corrector works on the surface; the interior follows the
  // correction's displacement harmonically (the same extension as the interior weights).
  std::unique_ptr<rig::VolumeCorrector> corrector;
  // The interior Laplacian's LDLᵀ factor (Eigen's SimplicialLDLT, AMD ordering), unpacked
  // for interior_offset(): L (unit lower, column-major), 1/D, and the permutation P.
  Eigen::SparseMatrix<double> l_is;
  Eigen::SparseMatrix<double> factor_l;
  std::vector<double> inv_diag;
  std::vector<int> perm;

  /// `pose` with the mode's lateral bone scale, into `out` (reused: no allocation per frame).
  void adjust_into(const rig::Pose& pose, const AuditMode& mode, rig::Pose& out) const {
    out = pose;
    for (auto& b : out.bones) {
      b.lateral_scale = mode.bone_scale == BoneScale::volume_preserving
                            ? (b.stretch > 0.0 ? 1.0 / std::sqrt(b.stretch) : b.lateral_scale)
                            : 1.0;
    }
  }

  std::unique_ptr<rig::Skinner> make_skinner(const AuditMode& mode) const {
    rig::SkinningOptions so;
    so.method = mode.method;
    return std::make_unique<rig::Skinner>(armature, weights, rest.vertices, so);
  }

  /// The interior's share of the surface correction: d_I = −L_II⁻¹ L_IS d_S, the harmonic
  /// extension (the same operator as the interior weights), with the factorisation done once.
  /// The three coordinates are solved together (one sweep of the factor for all three rather
  /// than one per column: the solve is memory-bound, the factor being ~10× larger than the
  /// mesh), with the operations of Eigen's SimplicialLDLT solve in its order per column.
  void interior_offset(const Eigen::MatrixX3d& d_surface, Eigen::MatrixX3d& d_interior,
                       ModeWorkspace& ws) const {
    const Eigen::Index ni = rest.num_interior_vertices();
    // rhs = −(L_IS d_S), in the factor's permuted order, rows of 3 (x, y, z together).
    Eigen::MatrixX3d& rhs = ws.offset;
    rhs.setZero(ni, 3);
    for (Eigen::Index c = 0; c < l_is.outerSize(); ++c) {
      const double sx = d_surface(c, 0), sy = d_surface(c, 1), sz = d_surface(c, 2);
      for (Eigen::SparseMatrix<double>::InnerIterator it(l_is, c); it; ++it) {
        rhs(it.row(), 0) += it.value() * sx;
        rhs(it.row(), 1) += it.value() * sy;
        rhs(it.row(), 2) += it.value() * sz;
      }
    }
    std::vector<double>& x = ws.sorted; // 3 per row, permuted
    x.resize(static_cast<std::size_t>(3 * ni));
    for (Eigen::Index i = 0; i < ni; ++i) {
      const auto p = static_cast<std::size_t>(3 * perm[static_cast<std::size_t>(i)]);
      x[p] = -rhs(i, 0);
      x[p + 1] = -rhs(i, 1);
      x[p + 2] = -rhs(i, 2);
    }
    // L (unit lower, column-major: forward substitution by columns), D⁻¹, Lᵀ (backward).
    // (A row-wise forward sweep, keeping each row's sums in registers, was slower: its sums
    // are chains of dependent subtractions, where the column sweep's updates are independent.)
    const int* outer = factor_l.outerIndexPtr();
    const int* inner = factor_l.innerIndexPtr();
    const double* val = factor_l.valuePtr();
    for (Eigen::Index c = 0; c < ni; ++c) {
      const double* xc = &x[static_cast<std::size_t>(3 * c)];
      const double x0 = xc[0], x1 = xc[1], x2 = xc[2];
      for (int k = outer[c]; k < outer[c + 1]; ++k) {
        const int r = inner[k];
        if (r == c) {
          continue;
        }
        double* xr = &x[static_cast<std::size_t>(3 * r)];
        xr[0] -= val[k] * x0;
        xr[1] -= val[k] * x1;
        xr[2] -= val[k] * x2;
      }
    }
    for (Eigen::Index i = 0; i < ni; ++i) {
      const double inv = inv_diag[static_cast<std::size_t>(i)];
      double* xi = &x[static_cast<std::size_t>(3 * i)];
      xi[0] *= inv;
      xi[1] *= inv;
      xi[2] *= inv;
    }
    for (Eigen::Index c = ni - 1; c >= 0; --c) {
      double s0 = x[static_cast<std::size_t>(3 * c)], s1 = x[static_cast<std::size_t>(3 * c + 1)],
             s2 = x[static_cast<std::size_t>(3 * c + 2)];
      for (int k = outer[c]; k < outer[c + 1]; ++k) {
        const int r = inner[k];
        if (r == c) {
          continue;
        }
        const double* xr = &x[static_cast<std::size_t>(3 * r)];
        s0 -= val[k] * xr[0];
        s1 -= val[k] * xr[1];
        s2 -= val[k] * xr[2];
      }
      x[static_cast<std::size_t>(3 * c)] = s0;
      x[static_cast<std::size_t>(3 * c + 1)] = s1;
      x[static_cast<std::size_t>(3 * c + 2)] = s2;
    }
    d_interior.resize(ni, 3);
    for (Eigen::Index i = 0; i < ni; ++i) {
      const auto p = static_cast<std::size_t>(3 * perm[static_cast<std::size_t>(i)]);
      d_interior(i, 0) = x[p];
      d_interior(i, 1) = x[p + 1];
      d_interior(i, 2) = x[p + 2];
    }
  }

  /// Skins (and corrects) into ws.posed, fills ws.j and the per-lane reductions. Returns the
  /// correction frame.
  rig::VolumeCorrectionFrame pose_into(const rig::Pose& pose, const AuditMode& mode, ModeWorkspace& ws,
                                       TetLanes& lanes) const {
    adjust_into(pose, mode, ws.pose);
    ws.skinner->skin(ws.pose, ws.posed);
    rig::VolumeCorrectionFrame cf;
    if (mode.corrected) {
      const Eigen::Index ns = rest.num_surface_vertices;
      ws.surface = ws.posed.topRows(ns);
      cf = corrector->correct(ws.surface);
      const Eigen::Index ni = rest.num_interior_vertices();
      if (ni > 0 && cf.converged) {
        ws.d_surface = ws.surface - ws.posed.topRows(ns);
        interior_offset(ws.d_surface, ws.d_interior, ws);
        ws.posed.bottomRows(ni) += ws.d_interior;
      }
      ws.posed.topRows(ns) = ws.surface;
    }
    const Eigen::Index nt = rest.num_tets();
    ws.j.resize(nt);
    TetPassInput in;
    in.v = ws.posed.data();
    in.stride = ws.posed.rows(); // column-major
    for (int k = 0; k < 4; ++k) {
      in.corner[k] = rest.tets.col(k).data();
    }
    in.inv_rest = inv_rest_volumes.data();
    in.rest = rest_volumes.data();
    in.nt = nt;
    tet_pass(in, ws.j.data(), lanes);
    return cf;
  }

  static constexpr int kBins = 4096; // quantile bins (binned selection above 4·kBins tets)

  /// The second pass over J: per-region volumes, the J histogram (all frames) and, when
  /// `Binned`, each tet's quantile bin over [jmin, jmax] and the bins' counts. Four
  /// interleaved copies of every accumulator (lane = tet mod 4) break the store-to-load
  /// chains of consecutive tets hitting the same bin or region; the copies are summed in a
  /// fixed order, so the result does not depend on threads.
  template <bool Binned>
  void scatter_pass(ModeWorkspace& ws, double jmin, double qscale) const {
    const Eigen::Index nt = rest.num_tets();
    const std::size_t nr = regions.size();
    const std::size_t nb = static_cast<std::size_t>(options.histogram_bins);
    const std::size_t hstride = nb + 2;
    const double hmin = options.histogram_min, hmax = options.histogram_max;
    const double hscale = double(nb) / (hmax - hmin);
    const double* jv = ws.j.data();
    const double* rv = rest_volumes.data();
    const int* region = tet_region.data();
    double* racc = ws.region_volumes.data();
    std::uint64_t* hist = ws.histogram4.data();
    std::uint16_t* __restrict bins = Binned ? ws.tet_bin.data() : nullptr;
    std::uint32_t* __restrict hbins = ws.hist_bin.data();
    std::uint32_t* counts = Binned ? ws.bin_counts.data() : nullptr;
    // Bin indices first, in a loop the compiler vectorises (the float-to-int conversions
    // were a third of this pass); the clamps before the conversions give the same bins as
    // clamping the converted index.
    const double hlast = double(nb - 1), qlast = double(kBins - 1);
    const auto above = static_cast<std::uint32_t>(nb + 1);
    for (Eigen::Index t = 0; t < nt; ++t) {
      const double j = jv[t];
      double x = (j - hmin) * hscale;
      x = x < 0.0 ? 0.0 : x;
      x = x > hlast ? hlast : x;
      std::uint32_t hb = 1u + static_cast<std::uint32_t>(static_cast<int>(x));
      hb = j < hmin ? 0u : hb;
      hb = j >= hmax ? above : hb;
      hbins[t] = hb;
      if constexpr (Binned) {
        double q = (j - jmin) * qscale;
        q = q > qlast ? qlast : q;
        bins[t] = static_cast<std::uint16_t>(static_cast<int>(q));
      }
    }
    for (Eigen::Index t = 0; t < nt; ++t) {
      const std::size_t l = static_cast<std::size_t>(t & 3);
      racc[l * nr + static_cast<std::size_t>(region[t])] += jv[t] * rv[t];
      ++hist[l * hstride + hbins[t]];
      if constexpr (Binned) {
        ++counts[l * kBins + bins[t]];
      }
    }
  }

  /// Exact order statistics of ws.j at ranks round(p·(n − 1)). The values were counted into
  /// kBins bins over [jmin, jmax] by scatter_pass; the bin of each rank follows from the
  /// counts, and only that bin's values are then selected. Bins are a monotone function of J
  /// (correctly rounded subtraction and multiplication by a positive constant are monotone),
  /// so ranks carry over exactly.
  static void select_quantiles(ModeWorkspace& ws, bool binned, const double* ps, double* qs) {
    const Eigen::Index nt = ws.j.size();
    const double last = double(nt - 1);
    std::size_t ranks[5];
    for (int i = 0; i < 5; ++i) {
      ranks[i] = static_cast<std::size_t>(std::llround(ps[i] * last));
    }
    if (!binned) {
      ws.sorted.assign(ws.j.data(), ws.j.data() + nt);
      std::size_t from = 0;
      for (int i = 0; i < 5; ++i) {
        const std::size_t k = std::max(ranks[i], from);
        std::nth_element(ws.sorted.begin() + static_cast<std::ptrdiff_t>(from),
                         ws.sorted.begin() + static_cast<std::ptrdiff_t>(k), ws.sorted.end());
        qs[i] = ws.sorted[k];
        from = k;
      }
      return;
    }
    const std::uint32_t* c = ws.bin_counts.data();
    auto count = [&](int b) {
      const auto u = static_cast<std::size_t>(b);
      return std::size_t(c[u]) + c[kBins + u] + c[2 * kBins + u] + c[3 * kBins + u];
    };
    int target_bin[5];
    std::size_t offset[5];
    std::size_t cum = 0;
    int b = 0;
    std::size_t cb = count(0);
    for (int i = 0; i < 5; ++i) {
      while (cum + cb <= ranks[i]) {
        cum += cb;
        ++b;
        cb = count(b);
      }
      target_bin[i] = b;
      offset[i] = ranks[i] - cum;
    }
    // Slots for the distinct target bins (ascending, so at most 5); bin_slot is all −1
    // between frames.
    int nslots = 0;
    for (int i = 0; i < 5; ++i) {
      if (ws.bin_slot[static_cast<std::size_t>(target_bin[i])] < 0) {
        ws.bin_slot[static_cast<std::size_t>(target_bin[i])] = static_cast<signed char>(nslots++);
      }
    }
    ws.bin_values.resize(static_cast<std::size_t>(nslots));
    for (auto& v : ws.bin_values) {
      v.clear();
    }
    const double* jv = ws.j.data();
    const std::uint16_t* bins = ws.tet_bin.data();
    const signed char* slot = ws.bin_slot.data();
    for (Eigen::Index t = 0; t < nt; ++t) {
      const int s = slot[bins[t]];
      if (s >= 0) {
        ws.bin_values[static_cast<std::size_t>(s)].push_back(jv[t]);
      }
    }
    for (int i = 0; i < 5; ++i) {
      auto& v = ws.bin_values[static_cast<std::size_t>(ws.bin_slot[static_cast<std::size_t>(target_bin[i])])];
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(offset[i]), v.end());
      qs[i] = v[offset[i]];
    }
    for (int i = 0; i < 5; ++i) {
      ws.bin_slot[static_cast<std::size_t>(target_bin[i])] = -1;
    }
  }

  /// Sizes a workspace's buffers once (per thread and mode).
  void init_workspace(const AuditMode& mode, ModeWorkspace& ws) const {
    ws.skinner = make_skinner(mode);
    ws.posed.resize(rest.num_vertices(), 3);
    ws.j.resize(rest.num_tets());
    ws.region_volumes.assign(4 * regions.size(), 0.0);
    ws.histogram4.assign(4 * (static_cast<std::size_t>(options.histogram_bins) + 2), 0);
    ws.hist_bin.resize(static_cast<std::size_t>(rest.num_tets()));
    if (rest.num_tets() >= 4 * kBins) {
      ws.tet_bin.resize(static_cast<std::size_t>(rest.num_tets()));
      ws.bin_counts.assign(4 * kBins, 0);
      ws.bin_slot.assign(kBins, -1);
    }
  }

  /// Adds a workspace's histogram copies (all its frames) into `h`.
  void fold_histogram(const ModeWorkspace& ws, JHistogram& h) const {
    const std::size_t nb = h.counts.size();
    for (std::size_t l = 0; l < 4; ++l) {
      const std::uint64_t* c = &ws.histogram4[l * (nb + 2)];
      h.below += c[0];
      for (std::size_t b = 0; b < nb; ++b) {
        h.counts[b] += c[1 + b];
      }
      h.above += c[nb + 1];
    }
  }

  FrameAudit evaluate(std::size_t frame, double time_s, const rig::Pose& pose, const AuditMode& mode,
                      ModeWorkspace& ws) const {
    FrameAudit fa;
    fa.frame = frame;
    fa.time_s = time_s;
    TetLanes lanes;
    const rig::VolumeCorrectionFrame cf = pose_into(pose, mode, ws, lanes);
    fa.correction_alpha_m = cf.converged ? cf.alpha_m : kNaN;
    const Eigen::Index nt = rest.num_tets();
    // Lanes combined in a fixed order: the first tet of smallest J (as a serial scan would
    // find it), the largest J, the count of J ≤ 0 and Σ V_t.
    const double total = (lanes.total[0] + lanes.total[1]) + (lanes.total[2] + lanes.total[3]);
    double jmin = lanes.jmin[0], jmax = lanes.jmax[0], worst = lanes.worst[0], inverted = 0.0;
    for (int l = 0; l < 4; ++l) {
      if (lanes.jmin[l] < jmin || (lanes.jmin[l] == jmin && lanes.worst[l] < worst)) {
        jmin = lanes.jmin[l];
        worst = lanes.worst[l];
      }
      jmax = jmax < lanes.jmax[l] ? lanes.jmax[l] : jmax;
      inverted += lanes.inverted[l];
    }
    const std::size_t nr = regions.size();
    std::fill(ws.region_volumes.begin(), ws.region_volumes.end(), 0.0);
    const double qscale = double(kBins) / (jmax - jmin);
    const bool binned = nt >= 4 * kBins && jmax > jmin && std::isfinite(qscale);
    if (binned) {
      std::fill(ws.bin_counts.begin(), ws.bin_counts.end(), 0u);
      scatter_pass<true>(ws, jmin, qscale);
    } else {
      scatter_pass<false>(ws, jmin, qscale);
    }
    fa.ratio = total / rest_volume;
    fa.surface_ratio = (*meter)(ws.posed) / rest_surface_volume;
    fa.num_inverted = static_cast<Eigen::Index>(inverted);
    fa.worst_tet = static_cast<Eigen::Index>(worst);
    fa.region_ratios.resize(nr);
    const double* racc = ws.region_volumes.data();
    for (std::size_t r = 0; r < nr; ++r) {
      fa.region_ratios[r] = ((racc[r] + racc[nr + r]) + (racc[2 * nr + r] + racc[3 * nr + r])) / region_rest[r];
    }
    const double ps[5] = {0.01, 0.05, 0.5, 0.95, 0.99};
    double qs[5];
    select_quantiles(ws, binned, ps, qs);
    fa.j = {jmin, qs[0], qs[1], qs[2], qs[3], qs[4], jmax};
    for (std::size_t b = 0; b < pose.bones.size(); ++b) {
      const double s = pose.bones[b].stretch;
      if (fa.max_stretch_bone < 0 || s > fa.max_stretch) {
        fa.max_stretch = s;
        fa.max_stretch_bone = static_cast<int>(b);
      }
      if (fa.min_stretch_bone < 0 || s < fa.min_stretch) {
        fa.min_stretch = s;
        fa.min_stretch_bone = static_cast<int>(b);
      }
    }
    return fa;
  }
};

VolumeAuditor::VolumeAuditor(const mesh::TetMesh& rest, const rig::Armature& armature,
                             const rig::SkinWeights& weights, const AuditOptions& options)
    : impl_(std::make_unique<Impl>()) {
  mesh::require_valid_tet_mesh(rest);
  const std::string what = rest.name.empty() ? std::string("tet mesh") : rest.name;
  if (rest.num_tets() == 0) {
    throw InputError(what + ": the tet mesh has no tets");
  }
  if (armature.bones.empty()) {
    throw InputError(what + ": the armature has no bones");
  }
  rig::require_valid_weights(weights, rest.num_vertices(), static_cast<int>(armature.bones.size()),
                             what + " (tet-mesh weights)");
  if (options.modes.empty()) {
    throw InputError("volume audit: no deformation mode given");
  }
  if (options.num_threads < 0) {
    throw InputError("volume audit: num_threads " + std::to_string(options.num_threads) +
                     " is negative (0 = one per core)");
  }
  if (options.max_reported_inverted < 0) {
    throw InputError("volume audit: max_reported_inverted is negative");
  }
  if (options.histogram_bins < 1 || !(options.histogram_max > options.histogram_min) ||
      !std::isfinite(options.histogram_min) || !std::isfinite(options.histogram_max)) {
    throw InputError("volume audit: the J histogram needs >= 1 bin and a finite range min < max (got " +
                     std::to_string(options.histogram_bins) + " bins over [" +
                     number(options.histogram_min) + ", " + number(options.histogram_max) + "))");
  }
  Impl& m = *impl_;
  m.rest = rest;
  m.armature = armature;
  m.weights = weights;
  m.options = options;
  m.rest_volumes = mesh::tet_volumes(rest);
  m.inv_rest_volumes = m.rest_volumes.cwiseInverse();
  m.rest_volume = m.rest_volumes.sum();
  m.meter = std::make_unique<mesh::VolumeMeter>(rest.boundary_faces);
  m.rest_surface_volume = (*m.meter)(rest.vertices);
  if (!(m.rest_surface_volume > 0.0)) {
    throw InputError(what + ": the boundary faces enclose volume " + number(m.rest_surface_volume) +
                     " m^3 (expected > 0: closed, outward-oriented)");
  }

  // Regions: dominant influence of each tet (summed weights of its corners; ties to the
  // lower index), numbered in influence order over the influences that own a tet.
  const int ni = weights.num_influences();
  Eigen::VectorXi dominant(rest.num_tets());
  std::vector<double> sum(static_cast<std::size_t>(ni));
  std::vector<Eigen::Index> count(static_cast<std::size_t>(ni), 0);
  for (Eigen::Index t = 0; t < rest.num_tets(); ++t) {
    std::fill(sum.begin(), sum.end(), 0.0);
    for (int k = 0; k < 4; ++k) {
      const auto& vi = weights.vertices[static_cast<std::size_t>(rest.tets(t, k))];
      for (int s = 0; s < rig::kMaxInfluences; ++s) {
        sum[static_cast<std::size_t>(vi.index[static_cast<std::size_t>(s)])] += vi.weight[static_cast<std::size_t>(s)];
      }
    }
    const int best = static_cast<int>(std::max_element(sum.begin(), sum.end()) - sum.begin());
    dominant[t] = best;
    ++count[static_cast<std::size_t>(best)];
  }
  std::vector<int> region_of(static_cast<std::size_t>(ni), -1);
  for (int i = 0; i < ni; ++i) {
    if (count[static_cast<std::size_t>(i)] > 0) {
      region_of[static_cast<std::size_t>(i)] = static_cast<int>(m.regions.size());
      Region r;
      r.influence = i;
      r.name = i < static_cast<int>(armature.bones.size()) ? armature.bones[static_cast<std::size_t>(i)].name
                                                           : std::string("jaw");
      r.num_tets = count[static_cast<std::size_t>(i)];
      m.regions.push_back(r);
    }
  }
  m.tet_region.resize(rest.num_tets());
  m.region_rest.assign(m.regions.size(), 0.0);
  for (Eigen::Index t = 0; t < rest.num_tets(); ++t) {
    const int r = region_of[static_cast<std::size_t>(dominant[t])];
    m.tet_region[t] = r;
    m.region_rest[static_cast<std::size_t>(r)] += m.rest_volumes[t];
  }
  for (std::size_t r = 0; r < m.regions.size(); ++r) {
    m.regions[r].rest_volume_m3 = m.region_rest[r];
  }

  const bool any_corrected =
      std::any_of(options.modes.begin(), options.modes.end(), [](const AuditMode& a) { return a.corrected; });
  if (any_corrected) {
    mesh::SurfaceMesh surface;
    surface.name = rest.name;
    surface.vertices = rest.vertices.topRows(rest.num_surface_vertices);
    surface.faces = rest.boundary_faces;
    m.corrector = std::make_unique<rig::VolumeCorrector>(surface, options.correction_anchors,
                                                         options.correction);
    const Eigen::Index ns = rest.num_surface_vertices;
    const Eigen::Index nint = rest.num_interior_vertices();
    if (nint > 0) {
      // P1 stiffness of the tets (as rig::tet_laplacian), only its interior rows.
      std::vector<Eigen::Triplet<double>> entries;
      for (Eigen::Index t = 0; t < rest.num_tets(); ++t) {
        const Eigen::Vector3d p0 = rest.vertices.row(rest.tets(t, 0)).transpose();
        Eigen::Matrix3d d;
        for (int k = 0; k < 3; ++k) {
          d.col(k) = rest.vertices.row(rest.tets(t, k + 1)).transpose() - p0;
        }
        const Eigen::Matrix3d inv = d.inverse();
        Eigen::Matrix<double, 4, 3> g;
        g.row(1) = inv.row(0);
        g.row(2) = inv.row(1);
        g.row(3) = inv.row(2);
        g.row(0) = -(g.row(1) + g.row(2) + g.row(3));
        const Eigen::Matrix4d k = (d.determinant() / 6.0) * g * g.transpose();
        for (int i = 0; i < 4; ++i) {
          for (int j = 0; j < 4; ++j) {
            entries.emplace_back(rest.tets(t, i), rest.tets(t, j), k(i, j));
          }
        }
      }
      Eigen::SparseMatrix<double> l(rest.num_vertices(), rest.num_vertices());
      l.setFromTriplets(entries.begin(), entries.end());
      m.l_is = l.bottomLeftCorner(nint, ns);
      const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(l.bottomRightCorner(nint, nint));
      if (solver.info() != Eigen::Success) {
        throw SolverError(what + ": the interior Laplacian could not be factorised");
      }
      m.factor_l = solver.matrixL().nestedExpression();
      m.factor_l.makeCompressed();
      const Eigen::VectorXd dvec = solver.vectorD();
      m.inv_diag.resize(static_cast<std::size_t>(nint));
      for (Eigen::Index i = 0; i < nint; ++i) {
        m.inv_diag[static_cast<std::size_t>(i)] = 1.0 / dvec[i];
      }
      const auto& pi = solver.permutationP().indices();
      m.perm.assign(pi.data(), pi.data() + pi.size());
    }
  }
}

VolumeAuditor::~VolumeAuditor() = default;

const mesh::TetMesh& VolumeAuditor::rest() const { return impl_->rest; }
const Eigen::VectorXd& VolumeAuditor::rest_tet_volumes() const { return impl_->rest_volumes; }
const std::vector<Region>& VolumeAuditor::regions() const { return impl_->regions; }
const Eigen::VectorXi& VolumeAuditor::tet_region() const { return impl_->tet_region; }

PosedTets VolumeAuditor::pose(const rig::Pose& pose, const AuditMode& mode) const {
  const Impl& m = *impl_;
  if (mode.corrected && !m.corrector) {
    throw InputError("volume audit: mode " + mode.name() +
                     " needs the auditor to be built with a corrected mode in its options");
  }
  ModeWorkspace ws;
  ws.skinner = m.make_skinner(mode);
  ws.posed.resize(m.rest.num_vertices(), 3);
  TetLanes lanes;
  m.pose_into(pose, mode, ws, lanes);
  PosedTets out;
  out.vertices = std::move(ws.posed);
  out.j = std::move(ws.j);
  out.ratio = out.j.dot(m.rest_volumes) / m.rest_volume;
  return out;
}

VolumeAudit VolumeAuditor::audit(const rig::Animation& animation, const ProgressCallback& progress) const {
  const Impl& m = *impl_;
  const AuditOptions& o = m.options;
  const std::size_t nframes = animation.frames.size();
  if (nframes == 0) {
    throw InputError("volume audit: the animation has no frames");
  }
  std::vector<std::size_t> frames = o.frames;
  if (frames.empty()) {
    frames.resize(nframes);
    for (std::size_t f = 0; f < nframes; ++f) {
      frames[f] = f;
    }
  }
  for (std::size_t f : frames) {
    if (f >= nframes) {
      throw InputError("volume audit: frame " + std::to_string(f) + " is out of range (the animation has " +
                       std::to_string(nframes) + " frames, 0.." + std::to_string(nframes - 1) + ")");
    }
  }
  VolumeAudit out;
  out.rest_volume_m3 = m.rest_volume;
  out.rest_surface_volume_m3 = m.rest_surface_volume;
  out.num_tets = m.rest.num_tets();
  out.num_vertices = m.rest.num_vertices();
  out.num_surface_vertices = m.rest.num_surface_vertices;
  out.frame_rate_hz = animation.frame_rate_hz;
  out.regions = m.regions;
  out.tet_region = m.tet_region;
  out.frames = frames;
  const std::size_t nmodes = o.modes.size();
  out.modes.resize(nmodes);
  for (std::size_t k = 0; k < nmodes; ++k) {
    out.modes[k].mode = o.modes[k];
    out.modes[k].name = o.modes[k].name();
    out.modes[k].frames.resize(frames.size());
  }

  JHistogram zero;
  zero.min = o.histogram_min;
  zero.max = o.histogram_max;
  zero.counts.assign(static_cast<std::size_t>(o.histogram_bins), 0);
  std::vector<JHistogram> histograms(nmodes, zero);

  // One workspace per worker and mode (a Skinner carries per-frame state); each frame's
  // result goes to its own slot, the histograms are folded after the loop in worker order.
  ParallelOptions po;
  po.threads = o.num_threads;
  po.chunk = 8;
  std::vector<std::vector<ModeWorkspace>> workspaces(parallel_workers(frames.size(), po));
  report(progress, "audit", 0.0);
  parallel_for(
      frames.size(), po,
      [&](std::size_t w, std::size_t begin, std::size_t end) {
        std::vector<ModeWorkspace>& ws = workspaces[w];
        if (ws.empty()) {
          ws.resize(nmodes);
          for (std::size_t k = 0; k < nmodes; ++k) {
            m.init_workspace(o.modes[k], ws[k]);
          }
        }
        for (std::size_t i = begin; i < end; ++i) {
          const std::size_t f = frames[i];
          for (std::size_t k = 0; k < nmodes; ++k) {
            try {
              out.modes[k].frames[i] =
                  m.evaluate(f, animation.start_time_s + animation.time_s(f), animation.frames[f], o.modes[k], ws[k]);
            } catch (const InputError& e) {
              throw InputError("frame " + std::to_string(f) + ": " + e.what());
            }
          }
        }
      },
      [&](std::size_t done) { report(progress, "audit", double(done) / double(frames.size())); });
  for (std::vector<ModeWorkspace>& ws : workspaces) {
    for (std::size_t k = 0; k < ws.size(); ++k) {
      m.fold_histogram(ws[k], histograms[k]);
    }
  }

  for (std::size_t k = 0; k < nmodes; ++k) {
    ModeAudit& ma = out.modes[k];
    ma.j_histogram = histograms[k];
    const std::size_t nr = m.regions.size();
    ma.region_min_ratio.assign(nr, std::numeric_limits<double>::infinity());
    ma.region_max_ratio.assign(nr, -std::numeric_limits<double>::infinity());
    ma.min_ratio = std::numeric_limits<double>::infinity();
    ma.max_ratio = -ma.min_ratio;
    ma.min_j = std::numeric_limits<double>::infinity();
    ma.max_j = -ma.min_j;
    std::vector<double> ratios, max_s, min_s;
    double abs_sum = 0.0;
    for (const FrameAudit& fa : ma.frames) {
      if (fa.ratio < ma.min_ratio) {
        ma.min_ratio = fa.ratio;
        ma.min_ratio_frame = fa.frame;
      }
      if (fa.ratio > ma.max_ratio) {
        ma.max_ratio = fa.ratio;
        ma.max_ratio_frame = fa.frame;
      }
      const double change = std::abs(fa.ratio - 1.0);
      ma.max_abs_change = std::max(ma.max_abs_change, change);
      abs_sum += change;
      ma.frames_within_1_percent += change <= 0.01 ? 1 : 0;
      ma.max_surface_discrepancy =
          std::max(ma.max_surface_discrepancy, std::abs(fa.ratio - fa.surface_ratio) / std::abs(fa.ratio));
      if (fa.j.min < ma.min_j) {
        ma.min_j = fa.j.min;
        ma.min_j_frame = fa.frame;
      }
      ma.max_j = std::max(ma.max_j, fa.j.max);
      ma.inverted_tet_frames += static_cast<std::uint64_t>(fa.num_inverted);
      ma.frames_with_inversion += fa.num_inverted > 0 ? 1 : 0;
      for (std::size_t r = 0; r < nr; ++r) {
        ma.region_min_ratio[r] = std::min(ma.region_min_ratio[r], fa.region_ratios[r]);
        ma.region_max_ratio[r] = std::max(ma.region_max_ratio[r], fa.region_ratios[r]);
      }
      if (ma.mode.corrected) {
        if (std::isfinite(fa.correction_alpha_m)) {
          ma.max_correction_alpha_m = std::max(ma.max_correction_alpha_m, std::abs(fa.correction_alpha_m));
        } else {
          ++ma.correction_failures;
        }
      }
      ratios.push_back(fa.ratio);
      max_s.push_back(fa.max_stretch);
      min_s.push_back(fa.min_stretch);
    }
    ma.mean_abs_change = abs_sum / double(ma.frames.size());
    ma.corr_max_stretch = pearson(max_s, ratios);
    ma.corr_min_stretch = pearson(min_s, ratios);
    if (ma.min_j <= 0.0 && o.max_reported_inverted > 0) {
      const PosedTets worst = pose(animation.frames[ma.min_j_frame], ma.mode);
      std::vector<Eigen::Index> inv;
      for (Eigen::Index t = 0; t < worst.j.size(); ++t) {
        if (worst.j[t] <= 0.0) {
          inv.push_back(t);
        }
      }
      std::sort(inv.begin(), inv.end(), [&](Eigen::Index a, Eigen::Index b) { return worst.j[a] < worst.j[b]; });
      inv.resize(std::min(inv.size(), static_cast<std::size_t>(o.max_reported_inverted)));
      for (Eigen::Index t : inv) {
        InvertedTet it;
        it.tet = t;
        it.j = worst.j[t];
        it.region = m.tet_region[t];
        for (int c = 0; c < 4; ++c) {
          it.rest_centroid += 0.25 * m.rest.vertices.row(m.rest.tets(t, c)).transpose();
          it.posed_centroid += 0.25 * worst.vertices.row(m.rest.tets(t, c)).transpose();
        }
        ma.worst_inverted.push_back(it);
      }
    }
  }
  report(progress, "audit", 1.0);
  return out;
}

VolumeAudit audit_volume(const mesh::TetMesh& rest, const rig::Armature& armature,
                         const rig::SkinWeights& weights, const rig::Animation& animation,
                         const AuditOptions& options, const ProgressCallback& progress) {
  return VolumeAuditor(rest, armature, weights, options).audit(animation, progress);
}

nlohmann::json to_json(const VolumeAudit& a) {
  using nlohmann::json;
  auto mm = [](const Eigen::Vector3d& p) { return json::array({p.x() * 1e3, p.y() * 1e3, p.z() * 1e3}); };
  json regions = json::array();
  for (const Region& r : a.regions) {
    regions.push_back({{"name", r.name}, {"influence", r.influence}, {"tets", r.num_tets},
                       {"rest_volume_mm3", r.rest_volume_m3 * 1e9}});
  }
  json modes = json::array();
  for (const ModeAudit& m : a.modes) {
    json worst = json::array();
    for (const InvertedTet& t : m.worst_inverted) {
      worst.push_back({{"tet", t.tet}, {"j", t.j},
                       {"region", t.region >= 0 ? json(a.regions[static_cast<std::size_t>(t.region)].name) : json()},
                       {"rest_centroid_mm", mm(t.rest_centroid)},
                       {"posed_centroid_mm", mm(t.posed_centroid)}});
    }
    json region_rows = json::array();
    for (std::size_t r = 0; r < a.regions.size(); ++r) {
      region_rows.push_back({{"name", a.regions[r].name},
                             {"min_ratio", m.region_min_ratio[r]},
                             {"max_ratio", m.region_max_ratio[r]}});
    }
    json row = {{"name", m.name},
                {"method", std::string(rig::to_string(m.mode.method))},
                {"bone_scale", m.mode.bone_scale == BoneScale::volume_preserving ? "volume_preserving" : "none"},
                {"corrected", m.mode.corrected},
                {"frames", m.frames.size()},
                {"min_ratio", m.min_ratio},
                {"min_ratio_frame", m.min_ratio_frame},
                {"max_ratio", m.max_ratio},
                {"max_ratio_frame", m.max_ratio_frame},
                {"max_abs_change", m.max_abs_change},
                {"mean_abs_change", m.mean_abs_change},
                {"frames_within_1_percent", m.frames_within_1_percent},
                {"max_surface_discrepancy", m.max_surface_discrepancy},
                {"j", {{"min", m.min_j}, {"max", m.max_j}, {"min_frame", m.min_j_frame}}},
                {"inverted",
                 {{"tet_frames", m.inverted_tet_frames},
                  {"frames", m.frames_with_inversion},
                  {"worst_frame", m.min_j <= 0.0 ? json(m.min_j_frame) : json()},
                  {"worst", worst}}},
                {"regions", region_rows},
                {"correlation",
                 {{"max_stretch_vs_ratio", m.corr_max_stretch}, {"min_stretch_vs_ratio", m.corr_min_stretch}}},
                {"j_histogram",
                 {{"min", m.j_histogram.min},
                  {"max", m.j_histogram.max},
                  {"counts", m.j_histogram.counts},
                  {"below", m.j_histogram.below},
                  {"above", m.j_histogram.above}}}};
    if (m.mode.corrected) {
      row["correction"] = {{"max_alpha_mm", m.max_correction_alpha_m * 1e3},
                           {"failed_frames", m.correction_failures}};
    }
    modes.push_back(row);
  }
  return {{"rest_volume_mm3", a.rest_volume_m3 * 1e9},
          {"rest_surface_volume_mm3", a.rest_surface_volume_m3 * 1e9},
          {"tets", a.num_tets},
          {"vertices", a.num_vertices},
          {"surface_vertices", a.num_surface_vertices},
          {"frames", a.frames.size()},
          {"frame_rate_hz", a.frame_rate_hz},
          {"regions", regions},
          {"modes", modes}};
}

std::string frames_csv(const VolumeAudit& a) {
  std::ostringstream s;
  s << "frame,time_s,mode,volume_ratio,surface_volume_ratio,j_min,j_p1,j_p5,j_median,j_p95,j_p99,"
       "j_max,inverted_tets,max_stretch,min_stretch,correction_alpha_mm";
  for (const Region& r : a.regions) {
    s << ",region_" << r.name;
  }
  s << "\n";
  char buf[64];
  auto g = [&](double v) -> const char* {
    if (!std::isfinite(v)) {
      return "";
    }
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
  };
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    for (const ModeAudit& m : a.modes) {
      const FrameAudit& f = m.frames[i];
      s << f.frame << ',' << g(f.time_s) << ',' << m.name;
      for (double v : {f.ratio, f.surface_ratio, f.j.min, f.j.p1, f.j.p5, f.j.median, f.j.p95, f.j.p99, f.j.max}) {
        s << ',' << g(v);
      }
      s << ',' << f.num_inverted;
      s << ',' << g(f.max_stretch);
      s << ',' << g(f.min_stretch);
      s << ',' << (m.mode.corrected ? g(f.correction_alpha_m * 1e3) : "");
      for (double v : f.region_ratios) {
        s << ',' << g(v);
      }
      s << "\n";
    }
  }
  return s.str();
}

std::string comparison_table(const VolumeAudit& a) {
  std::ostringstream s;
  char line[256];
  std::snprintf(line, sizeof line, "  %-18s %8s %8s %7s %6s %7s %8s %6s %6s\n", "mode", "min V/V0",
                "max V/V0", "max|dV|", "in 1%", "min J", "inverted", "r(s+)", "r(s-)");
  s << line;
  for (const ModeAudit& m : a.modes) {
    const std::string within =
        std::to_string(static_cast<int>(std::lround(100.0 * double(m.frames_within_1_percent) /
                                                    double(std::max<std::size_t>(1, m.frames.size()))))) +
        "%";
    std::snprintf(line, sizeof line, "  %-18s %8s %8s %6s%% %6s %7s %8llu %6s %6s\n", m.name.c_str(),
                  fixed(m.min_ratio, 4).c_str(), fixed(m.max_ratio, 4).c_str(),
                  fixed(100.0 * m.max_abs_change, 2).c_str(), within.c_str(), fixed(m.min_j, 3).c_str(),
                  static_cast<unsigned long long>(m.inverted_tet_frames), fixed(m.corr_max_stretch, 2).c_str(),
                  fixed(m.corr_min_stretch, 2).c_str());
    s << line;
  }
  return s.str();
}

} // namespace artimate::compare
