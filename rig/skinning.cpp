#include "rig/skinning.h"

#include "core/error.h"

#include <cmath>
#include <cstring>
#include <sstream>
#include <string>

namespace artimate::rig {

std::string to_string(SkinningMethod method) {
  switch (method) {
  case SkinningMethod::lbs:
    return "lbs";
  case SkinningMethod::dqs:
    return "dqs";
  }
  return "unknown";
}

SkinningMethod parse_skinning_method(std::string_view name) {
  if (name == "lbs") {
    return SkinningMethod::lbs;
  }
  if (name == "dqs") {
    return SkinningMethod::dqs;
  }
  throw InputError("skinning method '" + std::string(name) +
                   "' is not one of lbs (linear blend), dqs (dual quaternion)");
}

namespace {

std::string num(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

void require_finite_rows(const Eigen::MatrixX3d& m, const char* what) {
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    if (!m.row(i).allFinite()) {
      std::ostringstream s;
      s.precision(17);
      s << "skinning: " << what << " " << i << " is not finite (" << m(i, 0) << ", " << m(i, 1)
        << ", " << m(i, 2) << ")";
      throw InputError(s.str());
    }
  }
}

void pack_rows(const Eigen::MatrixX3d& m, std::vector<double>& out) {
  out.resize(static_cast<std::size_t>(3 * m.rows()));
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (int c = 0; c < 3; ++c) {
      out[static_cast<std::size_t>(3 * i + c)] = m(i, c);
    }
  }
}

// Row-major 3×4 [linear | translation].
void store_affine(const Eigen::Matrix3d& linear, const Eigen::Vector3d& translation, double* m) {
  for (int r = 0; r < 3; ++r) {
    m[4 * r + 0] = linear(r, 0);
    m[4 * r + 1] = linear(r, 1);
    m[4 * r + 2] = linear(r, 2);
    m[4 * r + 3] = translation(r);
  }
}

// Unit dual quaternion of x ↦ q x + t: real part q, dual part ½ (0, t) q.
void store_dual_quat(const Eigen::Quaterniond& q, const Eigen::Vector3d& t, double* d) {
  const Eigen::Quaterniond tq = Eigen::Quaterniond(0.0, t.x(), t.y(), t.z()) * q;
  d[0] = q.w();
  d[1] = q.x();
  d[2] = q.y();
  d[3] = q.z();
  d[4] = 0.5 * tq.w();
  d[5] = 0.5 * tq.x();
  d[6] = 0.5 * tq.y();
  d[7] = 0.5 * tq.z();
}

// Cofactor matrix of the 3×3 part of a row-major 3×4 matrix applied to n: det(M)·M⁻ᵀ n,
// the inverse transpose up to a positive factor for det > 0 (normalised by the caller).
inline void cofactor_apply(const double* m, double nx, double ny, double nz, double& ox, double& oy,
                           double& oz) {
  const double a = m[0], b = m[1], c = m[2];
  const double d = m[4], e = m[5], f = m[6];
  const double g = m[8], h = m[9], i = m[10];
  const double c00 = e * i - f * h, c01 = f * g - d * i, c02 = d * h - e * g;
  const double c10 = c * h - b * i, c11 = a * i - c * g, c12 = b * g - a * h;
  const double c20 = b * f - c * e, c21 = c * d - a * f, c22 = a * e - b * d;
  ox = c00 * nx + c01 * ny + c02 * nz;
  oy = c10 * nx + c11 * ny + c12 * nz;
  oz = c20 * nx + c21 * ny + c22 * nz;
}

inline void normalise_into(double x, double y, double z, double* nx, Eigen::Index i,
                           Eigen::Index n) {
  const double len2 = x * x + y * y + z * z;
  const double inv = len2 > 0.0 ? 1.0 / std::sqrt(len2) : 0.0;
  nx[i] = x * inv;
  nx[n + i] = y * inv;
  nx[2 * n + i] = z * inv;
}

inline void blend12(const double* m0, const double* m1, const double* m2, const double* m3,
                    double w0, double w1, double w2, double w3, double* m) {
  for (int k = 0; k < 12; ++k) {
    m[k] = w0 * m0[k] + w1 * m1[k] + w2 * m2[k] + w3 * m3[k];
  }
}

// Vertex i of n by linear blend skinning: its blended 3×4 matrix into `m` (12 values), its
// position into vx (x block, then y, then z). The scalar reference the vector kernel matches.
inline void lbs_vertex(const double* mats, const VertexInfluences& vi, const double* rest,
                       Eigen::Index i, Eigen::Index n, double* vx, double* m) {
  blend12(mats + 12 * vi.index[0], mats + 12 * vi.index[1], mats + 12 * vi.index[2],
          mats + 12 * vi.index[3], vi.weight[0], vi.weight[1], vi.weight[2], vi.weight[3], m);
  const double px = rest[3 * i], py = rest[3 * i + 1], pz = rest[3 * i + 2];
  vx[i] = m[0] * px + m[1] * py + m[2] * pz + m[3];
  vx[n + i] = m[4] * px + m[5] * py + m[6] * pz + m[7];
  vx[2 * n + i] = m[8] * px + m[9] * py + m[10] * pz + m[11];
}

// The LBS position kernel, the hot loop of compile (one call per output frame). The blend
// of the influences' 3×4 matrices is written with GCC vector extensions, one 4-lane vector
// per matrix row, and the function is compiled for AVX2 beside the baseline (SSE2) and
// picked at load time (GCC function multi-versioning): 2× faster than the scalar loop on
// the 20k-vertex benchmark tongue (bench/rig_bench.cpp). AVX2 does not enable FMA, and every
// lane does the scalar code's operations in the scalar code's order, so the results are
// bit-identical to run_lbs() on every CPU. (An AVX-512 clone was slower and contracted
// multiply-adds into FMAs, which changes the last bits.)
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define ARTIMATE_LBS_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define ARTIMATE_LBS_CLONES
#endif
#if defined(__GNUC__)
typedef double Row4 __attribute__((vector_size(32)));

ARTIMATE_LBS_CLONES
void lbs_positions(const double* mats, const VertexInfluences* influences, const double* rest,
                   Eigen::Index n, double* vx) {
  for (Eigen::Index i = 0; i < n; ++i) {
    const VertexInfluences& vi = influences[i];
    const double* m0 = mats + 12 * vi.index[0];
    const double* m1 = mats + 12 * vi.index[1];
    const double* m2 = mats + 12 * vi.index[2];
    const double* m3 = mats + 12 * vi.index[3];
    const double w0 = vi.weight[0], w1 = vi.weight[1], w2 = vi.weight[2], w3 = vi.weight[3];
    const double px = rest[3 * i], py = rest[3 * i + 1], pz = rest[3 * i + 2];
    double* out[3] = {vx + i, vx + n + i, vx + 2 * n + i};
    for (int r = 0; r < 3; ++r) {
      Row4 a, b, c, d; // unaligned loads of row r of each influence's matrix
      std::memcpy(&a, m0 + 4 * r, sizeof a);
      std::memcpy(&b, m1 + 4 * r, sizeof b);
      std::memcpy(&c, m2 + 4 * r, sizeof c);
      std::memcpy(&d, m3 + 4 * r, sizeof d);
      const Row4 m = w0 * a + w1 * b + w2 * c + w3 * d;
      *out[r] = m[0] * px + m[1] * py + m[2] * pz + m[3];
    }
  }
}
#else
void lbs_positions(const double* mats, const VertexInfluences* influences, const double* rest,
                   Eigen::Index n, double* vx) {
  for (Eigen::Index i = 0; i < n; ++i) {
    const VertexInfluences& vi = influences[i];
    double m[12];
    lbs_vertex(mats, vi, rest, i, n, vx, m);
  }
}
#endif

} // namespace

namespace {

void check_pose(const std::vector<Bone>& bones, const Pose& pose) {
  if (pose.bones.size() != bones.size()) {
    throw InputError("pose: " + std::to_string(pose.bones.size()) +
                     " bone states for an armature of " + std::to_string(bones.size()) + " bones");
  }
  for (std::size_t b = 0; b < pose.bones.size(); ++b) {
    const BoneState& s = pose.bones[b];
    const std::string who = "pose: bone '" + bones[b].name + "'";
    if (!s.head.allFinite()) {
      throw InputError(who + ": head is not finite");
    }
    if (!s.rotation.coeffs().allFinite() || !(std::abs(s.rotation.norm() - 1.0) <= 1e-6)) {
      throw InputError(who + ": rotation quaternion has norm " + num(s.rotation.norm()) +
                       " (expected a unit quaternion)");
    }
    if (!(s.stretch > 0.0 && std::isfinite(s.stretch))) {
      throw InputError(who + ": stretch " + num(s.stretch) + " (expected a finite value > 0)");
    }
    if (!(s.lateral_scale > 0.0 && std::isfinite(s.lateral_scale))) {
      throw InputError(who + ": lateral_scale " + num(s.lateral_scale) +
                       " (expected a finite value > 0)");
    }
  }
  const RigidTransform& j = pose.jaw;
  if (!j.rotation.allFinite() || !j.translation.allFinite() || !std::isfinite(j.scale)) {
    throw InputError("pose: jaw transform is not finite");
  }
  if (!(j.scale > 0.0)) {
    throw InputError("pose: jaw scale " + num(j.scale) + " (expected > 0)");
  }
  const double orth = (j.rotation.transpose() * j.rotation - Eigen::Matrix3d::Identity()).norm();
  if (!(orth <= 1e-6) || !(j.rotation.determinant() > 0.0)) {
    throw InputError("pose: jaw rotation is not a proper rotation (|RᵀR − I| = " + num(orth) +
                     ", det = " + num(j.rotation.determinant()) + ")");
  }
}

} // namespace

void require_valid_pose(const Armature& armature, const Pose& pose) {
  check_pose(armature.bones, pose);
}

std::vector<Eigen::Affine3d> influence_transforms(const Armature& armature, const Pose& pose) {
  require_valid_pose(armature, pose);
  std::vector<Eigen::Affine3d> out;
  out.reserve(armature.bones.size() + 1);
  for (std::size_t b = 0; b < armature.bones.size(); ++b) {
    out.push_back(deformation(armature.bones[b], pose.bones[b]));
  }
  Eigen::Affine3d jaw = Eigen::Affine3d::Identity();
  jaw.linear() = pose.jaw.scale * pose.jaw.rotation;
  jaw.translation() = pose.jaw.translation;
  out.push_back(jaw);
  return out;
}

Skinner::Skinner(const Armature& armature, const SkinWeights& weights,
                 const Eigen::MatrixX3d& rest_vertices, const SkinningOptions& options)
    : options_(options) {
  if (armature.bones.empty()) {
    throw InputError("skinning: the armature has no bones");
  }
  require_valid_weights(weights, rest_vertices.rows(), static_cast<int>(armature.bones.size()),
                        "skinning");
  require_finite_rows(rest_vertices, "vertex");
  bones_ = armature.bones;
  influences_ = weights.vertices;
  pack_rows(rest_vertices, rest_);
  const std::size_t ni = bones_.size() + 1;
  matrices_.assign(12 * ni, 0.0);
  scales_.assign(12 * ni, 0.0);
  dual_quats_.assign(8 * ni, 0.0);
}

Skinner::Skinner(const Armature& armature, const SkinWeights& weights,
                 const Eigen::MatrixX3d& rest_vertices, const Eigen::MatrixX3d& rest_normals,
                 const SkinningOptions& options)
    : Skinner(armature, weights, rest_vertices, options) {
  if (rest_normals.rows() != rest_vertices.rows()) {
    throw InputError("skinning: " + std::to_string(rest_normals.rows()) + " normals for " +
                     std::to_string(rest_vertices.rows()) + " vertices");
  }
  require_finite_rows(rest_normals, "normal");
  pack_rows(rest_normals, rest_normals_);
}

void Skinner::set_rest_vertices(const Eigen::MatrixX3d& rest_vertices) {
  if (rest_vertices.rows() != num_vertices()) {
    throw InputError("skinning: " + std::to_string(rest_vertices.rows()) +
                     " rest vertices for a Skinner of " + std::to_string(num_vertices()));
  }
  require_finite_rows(rest_vertices, "vertex");
  pack_rows(rest_vertices, rest_);
}

void Skinner::prepare(const Pose& pose) {
  const std::size_t nb = bones_.size();
  has_scale_ = false;
  for (std::size_t b = 0; b < nb; ++b) {
    const Bone& bone = bones_[b];
    const BoneState& s = pose.bones[b];
    // LBS uses rig/animation.h's deformation itself, so that LBS, IK and the exporters
    // agree to the last bit.
    const Eigen::Affine3d d = deformation(bone, s);
    store_affine(d.linear(), d.translation(), &matrices_[12 * b]);
    if (options_.method != SkinningMethod::dqs) {
      continue;
    }
    // S_j: the bone's own scale about its rest head, in its rest axes. Exactly the identity
    // when the bone is not scaled, so that an unscaled pose skips phase 1 altogether.
    const bool is_scaled = s.stretch != 1.0 || s.lateral_scale != 1.0;
    Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
    if (is_scaled) {
      const Eigen::Vector3d diag(s.lateral_scale, s.stretch, s.lateral_scale);
      k = bone.rest_rotation * diag.asDiagonal() * bone.rest_rotation.transpose();
      has_scale_ = true;
    }
    store_affine(k, bone.head - k * bone.head, &scales_[12 * b]);
    // C_j: x ↦ head + Q (x − rest_head), Q = R R_restᵀ.
    const Eigen::Quaterniond q =
        (s.rotation.normalized() * Eigen::Quaterniond(bone.rest_rotation).conjugate()).normalized();
    store_dual_quat(q, s.head - q * bone.head, &dual_quats_[8 * b]);
  }
  const RigidTransform& jaw = pose.jaw;
  store_affine(jaw.scale * jaw.rotation, jaw.translation, &matrices_[12 * nb]);
  if (options_.method == SkinningMethod::dqs) {
    const Eigen::Matrix3d k = jaw.scale * Eigen::Matrix3d::Identity();
    if (jaw.scale != 1.0) {
      has_scale_ = true;
    }
    store_affine(k, Eigen::Vector3d::Zero(), &scales_[12 * nb]);
    store_dual_quat(Eigen::Quaterniond(jaw.rotation).normalized(), jaw.translation,
                    &dual_quats_[8 * nb]);
  }
}

template <bool WithNormals>
void Skinner::run_lbs(double* vx, double* nx) const {
  const Eigen::Index n = num_vertices();
  const double* mats = matrices_.data();
  const double* rest = rest_.data();
  const double* rn = rest_normals_.data();
  for (Eigen::Index i = 0; i < n; ++i) {
    const VertexInfluences& vi = influences_[static_cast<std::size_t>(i)];
    double m[12];
    lbs_vertex(mats, vi, rest, i, n, vx, m);
    if constexpr (WithNormals) {
      double ox, oy, oz;
      cofactor_apply(m, rn[3 * i], rn[3 * i + 1], rn[3 * i + 2], ox, oy, oz);
      normalise_into(ox, oy, oz, nx, i, n);
    }
  }
}

template <bool WithNormals>
void Skinner::run_dqs(double* vx, double* nx) const {
  const Eigen::Index n = num_vertices();
  const double* scales = scales_.data();
  const double* dqs = dual_quats_.data();
  const double* rest = rest_.data();
  const double* rn = rest_normals_.data();
  for (Eigen::Index i = 0; i < n; ++i) {
    const VertexInfluences& vi = influences_[static_cast<std::size_t>(i)];
    double px = rest[3 * i], py = rest[3 * i + 1], pz = rest[3 * i + 2];
    double nnx = 0.0, nny = 0.0, nnz = 0.0;
    if constexpr (WithNormals) {
      nnx = rn[3 * i];
      nny = rn[3 * i + 1];
      nnz = rn[3 * i + 2];
    }
    // Phase 1: the scale parts, blended linearly (no rotation is blended here).
    if (has_scale_) {
      double s[12];
      blend12(scales + 12 * vi.index[0], scales + 12 * vi.index[1], scales + 12 * vi.index[2],
              scales + 12 * vi.index[3], vi.weight[0], vi.weight[1], vi.weight[2], vi.weight[3], s);
      const double sx = s[0] * px + s[1] * py + s[2] * pz + s[3];
      const double sy = s[4] * px + s[5] * py + s[6] * pz + s[7];
      const double sz = s[8] * px + s[9] * py + s[10] * pz + s[11];
      px = sx;
      py = sy;
      pz = sz;
      if constexpr (WithNormals) {
        cofactor_apply(s, nnx, nny, nnz, nnx, nny, nnz);
      }
    }
    // Phase 2: dual-quaternion blend of the rigid parts, signs chosen against the first
    // (largest) influence so that q and −q (the same rotation) do not cancel.
    const double* q0 = dqs + 8 * vi.index[0];
    double b[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    for (int k = 0; k < kMaxInfluences; ++k) {
      const double* q = dqs + 8 * vi.index[k];
      const double dot = q[0] * q0[0] + q[1] * q0[1] + q[2] * q0[2] + q[3] * q0[3];
      const double w = dot < 0.0 ? -vi.weight[k] : vi.weight[k];
      for (int c = 0; c < 8; ++c) {
        b[c] += w * q[c];
      }
    }
    double norm2 = b[0] * b[0] + b[1] * b[1] + b[2] * b[2] + b[3] * b[3];
    if (!(norm2 > 1e-24)) {
      // Only possible when slot 0 has weight 0 (hand-made weights; sparsified ones put the
      // largest first, which bounds the norm below by that weight): use slot 0 alone.
      for (int c = 0; c < 8; ++c) {
        b[c] = q0[c];
      }
      norm2 = 1.0;
    }
    const double inv = 1.0 / std::sqrt(norm2);
    const double a0 = b[0] * inv, dx = b[1] * inv, dy = b[2] * inv, dz = b[3] * inv;
    const double ae = b[4] * inv, ex = b[5] * inv, ey = b[6] * inv, ez = b[7] * inv;
    // Kavan et al.: v' = v + 2 d0 × (d0 × v + a0 v) + 2 (a0 dε − aε d0 + d0 × dε).
    const double tx = 2.0 * (a0 * ex - ae * dx + (dy * ez - dz * ey));
    const double ty = 2.0 * (a0 * ey - ae * dy + (dz * ex - dx * ez));
    const double tz = 2.0 * (a0 * ez - ae * dz + (dx * ey - dy * ex));
    auto rotate = [&](double x, double y, double z, double& ox, double& oy, double& oz) {
      const double cx = dy * z - dz * y + a0 * x;
      const double cy = dz * x - dx * z + a0 * y;
      const double cz = dx * y - dy * x + a0 * z;
      ox = x + 2.0 * (dy * cz - dz * cy);
      oy = y + 2.0 * (dz * cx - dx * cz);
      oz = z + 2.0 * (dx * cy - dy * cx);
    };
    double ox, oy, oz;
    rotate(px, py, pz, ox, oy, oz);
    vx[i] = ox + tx;
    vx[n + i] = oy + ty;
    vx[2 * n + i] = oz + tz;
    if constexpr (WithNormals) {
      rotate(nnx, nny, nnz, ox, oy, oz);
      normalise_into(ox, oy, oz, nx, i, n);
    }
  }
}

void Skinner::skin(const Pose& pose, Eigen::MatrixX3d& vertices) {
  check_pose(bones_, pose); // before anything is written
  prepare(pose);
  if (vertices.rows() != num_vertices()) {
    vertices.resize(num_vertices(), 3);
  }
  if (options_.method == SkinningMethod::lbs) {
    lbs_positions(matrices_.data(), influences_.data(), rest_.data(), num_vertices(),
                  vertices.data());
  } else {
    run_dqs<false>(vertices.data(), nullptr);
  }
}

void Skinner::skin(const Pose& pose, Eigen::MatrixX3d& vertices, Eigen::MatrixX3d& normals) {
  if (!has_normals()) {
    throw InputError("skinning: normals requested from a Skinner built without rest normals");
  }
  check_pose(bones_, pose);
  prepare(pose);
  if (vertices.rows() != num_vertices()) {
    vertices.resize(num_vertices(), 3);
  }
  if (normals.rows() != num_vertices()) {
    normals.resize(num_vertices(), 3);
  }
  if (options_.method == SkinningMethod::lbs) {
    run_lbs<true>(vertices.data(), normals.data());
  } else {
    run_dqs<true>(vertices.data(), normals.data());
  }
}

Eigen::MatrixX3d skin_vertices(const Eigen::MatrixX3d& rest_vertices, const SkinWeights& weights,
                               const Armature& armature, const Pose& pose,
                               const SkinningOptions& options) {
  Skinner skinner(armature, weights, rest_vertices, options);
  Eigen::MatrixX3d out(rest_vertices.rows(), 3);
  skinner.skin(pose, out);
  return out;
}

mesh::SurfaceMesh skin(const mesh::SurfaceMesh& rest, const SkinWeights& weights,
                       const Armature& armature, const Pose& pose, const SkinningOptions& options) {
  mesh::SurfaceMesh out;
  out.vertices = skin_vertices(rest.vertices, weights, armature, pose, options);
  out.name = rest.name;
  out.faces = rest.faces;
  return out;
}

} // namespace artimate::rig
