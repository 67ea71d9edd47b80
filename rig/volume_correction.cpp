#include "rig/volume_correction.h"

#include "core/error.h"
#include "mesh/check.h"
#include "mesh/measures.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace artimate::rig {
namespace {

std::string num(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// C¹ ramp from 0 at t ≤ 0 to 1 at t ≥ 1: the mask's value and slope are continuous, so the
// offset surface has no crease at the mask's edges.
double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Coefficients of V(α) = Σ_f (a + αA)·((b + αB) × (c + αC)) / 6, positions taken relative to
// the first face's first corner (a point on the surface) so the triple products stay small.
// Raw column-major access: this runs once or twice per frame over every face.
std::array<double, 4> cubic_of(const Eigen::MatrixX3i& faces, const Eigen::MatrixX3d& p,
                               const Eigen::MatrixX3d* d) {
  double c0 = 0, c1 = 0, c2 = 0, c3 = 0;
  const Eigen::Index nf = faces.rows();
  if (nf == 0) {
    return {0, 0, 0, 0};
  }
  const Eigen::Index n = p.rows();
  const double* px = p.data();
  const double* py = px + n;
  const double* pz = py + n;
  const int* fi = faces.data();
  const int* fj = fi + nf;
  const int* fk = fj + nf;
  const Eigen::Index o = fi[0];
  const double ox = px[o], oy = py[o], oz = pz[o];
  const double* dx = d != nullptr ? d->data() : nullptr;
  const double* dy = d != nullptr ? dx + n : nullptr;
  const double* dz = d != nullptr ? dy + n : nullptr;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const int i = fi[f], j = fj[f], k = fk[f];
    const double ax = px[i] - ox, ay = py[i] - oy, az = pz[i] - oz;
    const double bx = px[j] - ox, by = py[j] - oy, bz = pz[j] - oz;
    const double cx = px[k] - ox, cy = py[k] - oy, cz = pz[k] - oz;
    const double bcx = by * cz - bz * cy, bcy = bz * cx - bx * cz, bcz = bx * cy - by * cx;
    c0 += ax * bcx + ay * bcy + az * bcz;
    if (dx != nullptr) {
      const double Ax = dx[i], Ay = dy[i], Az = dz[i];
      const double Bx = dx[j], By = dy[j], Bz = dz[j];
      const double Cx = dx[k], Cy = dy[k], Cz = dz[k];
      // mixed = B × c + b × C
      const double mx = (By * cz - Bz * cy) + (by * Cz - bz * Cy);
      const double my = (Bz * cx - Bx * cz) + (bz * Cx - bx * Cz);
      const double mz = (Bx * cy - By * cx) + (bx * Cy - by * Cx);
      const double BCx = By * Cz - Bz * Cy, BCy = Bz * Cx - Bx * Cz, BCz = Bx * Cy - By * Cx;
      c1 += Ax * bcx + Ay * bcy + Az * bcz + ax * mx + ay * my + az * mz;
      c2 += Ax * mx + Ay * my + Az * mz + ax * BCx + ay * BCy + az * BCz;
      c3 += Ax * BCx + Ay * BCy + Az * BCz;
    }
  }
  return {c0 / 6.0, c1 / 6.0, c2 / 6.0, c3 / 6.0};
}

double eval(const std::array<double, 4>& c, double x) {
  return c[0] + x * (c[1] + x * (c[2] + x * c[3]));
}

double slope(const std::array<double, 4>& c, double x) {
  return c[1] + x * (2.0 * c[2] + x * 3.0 * c[3]);
}

struct Root {
  double alpha = 0.0;
  int iterations = 0;
  bool converged = false;
};

// Root of V(α) = V0 nearest 0: bracket it by stepping out from 0 in the direction that
// restores the volume (V'(0) > 0: the mask pushes along the outward normals), then Newton
// steps kept inside the bracket, bisection whenever a step would leave it or stall.
Root solve_cubic(const std::array<double, 4>& c, double v0, double max_offset, double tol,
                 int max_iterations) {
  Root r;
  auto g = [&](double x) { return eval(c, x) / v0 - 1.0; };
  const double g0 = g(0.0);
  if (std::abs(g0) <= tol) {
    r.converged = true;
    return r;
  }
  if (!(c[1] > 0.0) || !std::isfinite(c[1])) {
    return r;
  }
  const double dir = g0 < 0 ? 1.0 : -1.0;
  double step = std::min(std::abs(g0) * v0 / c[1], max_offset);
  double lo = 0.0, hi = 0.0; // g(lo) has g0's sign, g(hi) the opposite one (along dir)
  bool bracketed = false;
  // The first trial is the linearised root; stepping out by 1.5× finds the first sign change
  // before any farther root of the cubic.
  for (double t = step; r.iterations < max_iterations; t = std::min(1.5 * t, max_offset)) {
    ++r.iterations;
    const double gt = g(dir * t);
    if (std::abs(gt) <= tol) {
      r.alpha = dir * t;
      r.converged = true;
      return r;
    }
    if ((gt < 0) != (g0 < 0)) {
      hi = t;
      bracketed = true;
      break;
    }
    lo = t;
    if (t >= max_offset) {
      break;
    }
  }
  if (!bracketed) {
    return r;
  }
  // Work in t = dir·α ∈ [lo, hi]; h(t) = g(dir·t) changes sign from g0's to the opposite.
  double t = 0.5 * (lo + hi);
  {
    const double t_lin = std::abs(g0) * v0 / c[1];
    if (t_lin > lo && t_lin < hi) {
      t = t_lin;
    }
  }
  while (r.iterations < max_iterations) {
    ++r.iterations;
    const double ht = g(dir * t);
    if (std::abs(ht) <= tol) {
      r.alpha = dir * t;
      r.converged = true;
      return r;
    }
    if ((ht < 0) == (g0 < 0)) {
      lo = t;
    } else {
      hi = t;
    }
    const double dh = dir * slope(c, dir * t) / v0;
    double next = (dh != 0.0) ? t - ht / dh : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) {
      next = 0.5 * (lo + hi);
    }
    if (next == t || hi - lo <= 4.0 * std::numeric_limits<double>::epsilon() * hi) {
      // The bracket cannot shrink further in double precision: accept if close.
      r.alpha = dir * next;
      r.converged = std::abs(g(r.alpha)) <= std::max(tol, 1e-13);
      return r;
    }
    t = next;
  }
  return r;
}

} // namespace

VolumeCorrector::VolumeCorrector(const mesh::SurfaceMesh& rest, const Eigen::MatrixX3d& anchors,
                                 const VolumeCorrectionOptions& options)
    : options_(options) {
  const std::string what = "volume correction";
  if (!(options.inner_radius_m >= 0.0) || !std::isfinite(options.inner_radius_m)) {
    throw InputError(what + ": inner_radius_m = " + num(options.inner_radius_m) +
                     ", expected a finite value ≥ 0");
  }
  if (!(options.outer_radius_m > options.inner_radius_m) || !std::isfinite(options.outer_radius_m)) {
    throw InputError(what + ": outer_radius_m = " + num(options.outer_radius_m) +
                     ", expected a finite value > inner_radius_m (" + num(options.inner_radius_m) +
                     ")");
  }
  if (!(options.tolerance > 0.0 && options.tolerance <= 1e-3)) {
    throw InputError(what + ": tolerance = " + num(options.tolerance) + ", expected (0, 1e-3]");
  }
  if (options.max_iterations < 1) {
    throw InputError(what + ": max_iterations = " + std::to_string(options.max_iterations) +
                     ", expected ≥ 1");
  }
  if (!(options.max_offset_fraction > 0.0 && options.max_offset_fraction <= 1.0)) {
    throw InputError(what + ": max_offset_fraction = " + num(options.max_offset_fraction) +
                     ", expected (0, 1]");
  }
  mesh::require_well_formed(rest);
  if (rest.num_faces() == 0) {
    throw InputError(what + ": rest surface '" + rest.name + "' has no face");
  }
  for (Eigen::Index a = 0; a < anchors.rows(); ++a) {
    if (!anchors.row(a).allFinite()) {
      throw InputError(what + ": anchor " + std::to_string(a) + " is not finite");
    }
  }
  faces_ = rest.faces;
  rest_volume_m3_ = cubic_of(faces_, rest.vertices, nullptr)[0];
  if (!(rest_volume_m3_ > 0.0)) {
    throw InputError(what + ": rest surface '" + rest.name + "' encloses volume " +
                     num(rest_volume_m3_) +
                     " m³, expected > 0 (a closed surface, counter-clockwise from outside)");
  }
  max_offset_m_ = options.max_offset_fraction * mesh::bounding_box(rest).diagonal();

  std::vector<Eigen::Vector3d> points;
  if (anchors.rows() > 0) {
    const mesh::TriangleTree tree(rest.vertices, rest.faces);
    for (Eigen::Index a = 0; a < anchors.rows(); ++a) {
      const mesh::SurfacePoint s = tree.closest(anchors.row(a).transpose());
      anchors_.push_back(s);
      const Eigen::Index f = s.face;
      points.push_back(s.bary[0] * rest.vertices.row(rest.faces(f, 0)).transpose() +
                       s.bary[1] * rest.vertices.row(rest.faces(f, 1)).transpose() +
                       s.bary[2] * rest.vertices.row(rest.faces(f, 2)).transpose());
    }
  }
  mask_.resize(rest.num_vertices());
  const double width = options.outer_radius_m - options.inner_radius_m;
  for (Eigen::Index i = 0; i < rest.num_vertices(); ++i) {
    double d = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& q : points) {
      d = std::min(d, (rest.vertices.row(i).transpose() - q).norm());
    }
    mask_[i] = std::isinf(d) ? 1.0 : smoothstep((d - options.inner_radius_m) / width);
  }
  // The corners of each anchor's triangle never move, whatever the mesh resolution: on a
  // coarse mesh they may lie beyond the inner radius, and the virtual coil, carried by their
  // barycentric blend, must stay put.
  for (const mesh::SurfacePoint& a : anchors_) {
    for (int corner = 0; corner < 3; ++corner) {
      mask_[rest.faces(a.face, corner)] = 0.0;
    }
  }
  rest_morph_ = directions(rest.vertices);
}

void VolumeCorrector::require_vertices(const Eigen::MatrixX3d& vertices) const {
  if (vertices.rows() != mask_.size()) {
    throw InputError("volume correction: " + std::to_string(vertices.rows()) +
                     " posed vertices, expected " + std::to_string(mask_.size()) +
                     " (the rest surface's)");
  }
  if (vertices.allFinite()) {
    return;
  }
  for (Eigen::Index i = 0; i < vertices.rows(); ++i) {
    if (!vertices.row(i).allFinite()) {
      throw InputError("volume correction: posed vertex " + std::to_string(i) + " is not finite");
    }
  }
}

Eigen::MatrixX3d VolumeCorrector::directions(const Eigen::MatrixX3d& p) const {
  // The posed surface's own normals (not skinned rest normals): the volume's gradient with
  // respect to a vertex is its area-weighted normal, so this direction changes the volume
  // most per unit of offset.
  const Eigen::Index n = p.rows(), nf = faces_.rows();
  Eigen::MatrixX3d d = Eigen::MatrixX3d::Zero(n, 3);
  const double* px = p.data();
  const double* py = px + n;
  const double* pz = py + n;
  double* dx = d.data();
  double* dy = dx + n;
  double* dz = dy + n;
  const int* fi = faces_.data();
  const int* fj = fi + nf;
  const int* fk = fj + nf;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const int i = fi[f], j = fj[f], k = fk[f];
    const double ux = px[j] - px[i], uy = py[j] - py[i], uz = pz[j] - pz[i];
    const double vx = px[k] - px[i], vy = py[k] - py[i], vz = pz[k] - pz[i];
    const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    dx[i] += nx, dy[i] += ny, dz[i] += nz;
    dx[j] += nx, dy[j] += ny, dz[j] += nz;
    dx[k] += nx, dy[k] += ny, dz[k] += nz;
  }
  const double* m = mask_.data();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double len = std::sqrt(dx[i] * dx[i] + dy[i] * dy[i] + dz[i] * dz[i]);
    const double s = (len > 0.0 && m[i] > 0.0) ? m[i] / len : 0.0;
    dx[i] *= s, dy[i] *= s, dz[i] *= s;
  }
  return d;
}

std::array<double, 4> VolumeCorrector::volume_cubic(const Eigen::MatrixX3d& vertices) const {
  require_vertices(vertices);
  const Eigen::MatrixX3d d = directions(vertices);
  return cubic_of(faces_, vertices, &d);
}

VolumeCorrectionFrame VolumeCorrector::correct(Eigen::MatrixX3d& vertices) const {
  Eigen::MatrixX3d unused;
  return correct(vertices, unused);
}

VolumeCorrectionFrame VolumeCorrector::correct(Eigen::MatrixX3d& vertices,
                                               Eigen::MatrixX3d& anchor_displacements) const {
  require_vertices(vertices);
  return apply(vertices, directions(vertices), anchor_displacements);
}

VolumeCorrectionFrame VolumeCorrector::correct_along(Eigen::MatrixX3d& vertices,
                                                     const Eigen::MatrixX3d& directions,
                                                     Eigen::MatrixX3d& anchor_displacements) const {
  require_vertices(vertices);
  if (directions.rows() != vertices.rows()) {
    throw InputError("volume correction: " + std::to_string(directions.rows()) +
                     " direction rows, expected " + std::to_string(vertices.rows()));
  }
  for (Eigen::Index i = 0; i < directions.rows(); ++i) {
    if (!directions.row(i).allFinite()) {
      throw InputError("volume correction: direction " + std::to_string(i) + " is not finite");
    }
  }
  return apply(vertices, directions, anchor_displacements);
}

VolumeCorrectionFrame VolumeCorrector::apply(Eigen::MatrixX3d& vertices, const Eigen::MatrixX3d& d,
                                             Eigen::MatrixX3d& anchor_displacements) const {
  const std::array<double, 4> c = cubic_of(faces_, vertices, &d);
  VolumeCorrectionFrame out;
  out.ratio_before = c[0] / rest_volume_m3_;
  out.ratio_after = out.ratio_before;
  const Root root = solve_cubic(c, rest_volume_m3_, max_offset_m_, options_.tolerance,
                                options_.max_iterations);
  out.iterations = root.iterations;
  out.converged = root.converged;
  anchor_displacements = Eigen::MatrixX3d::Zero(static_cast<Eigen::Index>(anchors_.size()), 3);
  if (!root.converged || root.alpha == 0.0) {
    return out;
  }
  out.alpha_m = root.alpha;
  vertices += root.alpha * d;
  out.max_vertex_displacement_mm = std::abs(root.alpha) * d.rowwise().norm().maxCoeff() * 1e3;
  double max_coil = 0.0;
  for (std::size_t a = 0; a < anchors_.size(); ++a) {
    const mesh::SurfacePoint& s = anchors_[a];
    Eigen::RowVector3d u = Eigen::RowVector3d::Zero();
    for (int corner = 0; corner < 3; ++corner) {
      u += s.bary[corner] * d.row(faces_(s.face, corner));
    }
    u *= root.alpha;
    anchor_displacements.row(static_cast<Eigen::Index>(a)) = u;
    max_coil = std::max(max_coil, u.norm());
  }
  out.max_coil_displacement_mm = max_coil * 1e3;
  // Measured on the moved vertices, not read off the cubic: the reported ratio includes the
  // rounding of the positions themselves.
  out.ratio_after = cubic_of(faces_, vertices, nullptr)[0] / rest_volume_m3_;
  return out;
}

VolumeCorrectionResult correct_volume(const mesh::SurfaceMesh& rest, const Eigen::MatrixX3d& anchors,
                                      const Eigen::MatrixX3d& posed,
                                      const VolumeCorrectionOptions& options) {
  const VolumeCorrector corrector(rest, anchors, options);
  VolumeCorrectionResult result;
  result.vertices = posed;
  result.frame = corrector.correct(result.vertices);
  return result;
}

void VolumeCorrectionSummary::add(const VolumeCorrectionFrame& f) {
  if (frames == 0) {
    ratio_before_min = ratio_before_max = f.ratio_before;
    ratio_after_min = ratio_after_max = f.ratio_after;
  }
  ++frames;
  frames_not_converged += f.converged ? 0 : 1;
  if (f.converged) {
    max_abs_alpha_mm = std::max(max_abs_alpha_mm, std::abs(f.alpha_m) * 1e3);
  }
  max_vertex_displacement_mm = std::max(max_vertex_displacement_mm, f.max_vertex_displacement_mm);
  max_coil_displacement_mm = std::max(max_coil_displacement_mm, f.max_coil_displacement_mm);
  ratio_before_min = std::min(ratio_before_min, f.ratio_before);
  ratio_before_max = std::max(ratio_before_max, f.ratio_before);
  ratio_after_min = std::min(ratio_after_min, f.ratio_after);
  ratio_after_max = std::max(ratio_after_max, f.ratio_after);
}

std::vector<SkinnedModel::MorphTarget> AnimationVolumeCorrection::morph_targets(int part) const {
  double scale = 0.0;
  for (const double a : alpha_m) {
    scale = std::max(scale, std::abs(a));
  }
  scale = scale > 0.0 ? scale : 1e-3;
  std::vector<SkinnedModel::MorphTarget> out;
  for (const double sign : {1.0, -1.0}) {
    SkinnedModel::MorphTarget mt;
    mt.name = sign > 0 ? "volume_correction_inflate" : "volume_correction_deflate";
    mt.part = part;
    mt.displacements = (sign * scale) * rest_morph;
    for (const double a : alpha_m) {
      mt.weights.push_back(std::max(0.0, sign * a) / scale);
    }
    out.push_back(std::move(mt));
  }
  return out;
}

AnimationVolumeCorrection correct_animation_volume(const SkinnedModel& model, int part,
                                                   const Eigen::MatrixX3d& anchors,
                                                   SkinningMethod method,
                                                   const VolumeCorrectionOptions& options,
                                                   const ProgressCallback& progress) {
  if (part < 0 || part >= static_cast<int>(model.parts.size()) ||
      part >= static_cast<int>(model.weights.size()) || !model.weights[static_cast<std::size_t>(part)]) {
    throw InputError("volume correction: part " + std::to_string(part) +
                     " is not a skinned part of the model");
  }
  const auto p = static_cast<std::size_t>(part);
  const mesh::SurfaceMesh& rest = model.parts[p];
  const SkinWeights& weights = *model.weights[p];
  const VolumeCorrector corrector(rest, anchors, options);
  AnimationVolumeCorrection out;
  out.rest_morph = corrector.rest_morph_target();
  SkinningOptions so;
  so.method = method;
  Skinner skinner(model.armature, weights, rest.vertices, so);
  Skinner morphed(model.armature, weights, Eigen::MatrixX3d(rest.vertices + out.rest_morph), so);
  const std::size_t nf = model.animation.frames.size();
  out.alpha_m.assign(nf, 0.0);
  out.frames.reserve(nf);
  Eigen::MatrixX3d posed, posed_morph, directions, shift;
  for (std::size_t f = 0; f < nf; ++f) {
    const Pose& pose = model.animation.frames[f];
    skinner.skin(pose, posed);
    morphed.skin(pose, posed_morph);
    directions = posed_morph - posed;
    const VolumeCorrectionFrame fr = corrector.correct_along(posed, directions, shift);
    out.summary.add(fr);
    out.alpha_m[f] = fr.converged ? fr.alpha_m : 0.0;
    out.frames.push_back(fr);
    if ((f & 255) == 0) {
      report(progress, "volume correction", double(f) / double(nf));
    }
  }
  report(progress, "volume correction", 1.0);
  return out;
}

} // namespace artimate::rig
