#include "rig/corrective.h"

#include "core/error.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>

namespace artimate::rig {

namespace {

Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

} // namespace

Eigen::MatrixX3d CorrectiveShapes::reconstruct(const Eigen::VectorXd& w) const {
  if (shapes.empty()) {
    return {};
  }
  Eigen::MatrixX3d out = Eigen::MatrixX3d::Zero(shapes.front().rows(), 3);
  for (int k = 0; k < num_shapes() && k < w.size(); ++k) {
    out += w[k] * shapes[static_cast<std::size_t>(k)];
  }
  return out;
}

CorrectiveShapes fit_corrective_shapes(const std::vector<Eigen::MatrixX3d>& corrections,
                                       const CorrectiveOptions& options) {
  if (corrections.empty()) {
    throw InputError("corrective shapes: no frames to fit");
  }
  if (!(options.tolerance_m > 0.0) || !std::isfinite(options.tolerance_m) || options.max_shapes < 1) {
    throw InputError("corrective shapes: tolerance " + std::to_string(options.tolerance_m) +
                     " m and at most " + std::to_string(options.max_shapes) +
                     " shapes (expected a tolerance > 0 and at least 1 shape)");
  }
  const Eigen::Index nv = corrections.front().rows();
  const auto nf = static_cast<Eigen::Index>(corrections.size());
  // Rows: frames; columns: x0 y0 z0 x1 ... (each frame's #V×3 flattened row-major).
  Eigen::MatrixXd c(nf, 3 * nv);
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::MatrixX3d& m = corrections[static_cast<std::size_t>(f)];
    if (m.rows() != nv) {
      throw InputError("corrective shapes: frame " + std::to_string(f) + " has " + std::to_string(m.rows()) +
                       " vertices, frame 0 has " + std::to_string(nv));
    }
    if (!m.allFinite()) {
      throw InputError("corrective shapes: frame " + std::to_string(f) + " has a non-finite correction");
    }
    for (Eigen::Index v = 0; v < nv; ++v) {
      c.block<1, 3>(f, 3 * v) = m.row(v);
    }
  }
  CorrectiveShapes out;
  const double count = double(nf) * double(std::max<Eigen::Index>(nv, 1));
  const double total = c.squaredNorm();
  out.rms_correction_m = std::sqrt(total / count);
  // C = U Σ Vᵀ through the F×F Gram matrix C Cᵀ = U Σ² Uᵀ (F ≪ 3V).
  const Eigen::MatrixXd gram = c * c.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
  if (eig.info() != Eigen::Success) {
    throw SolverError("corrective shapes: the eigen-decomposition of the " + std::to_string(nf) + "×" +
                      std::to_string(nf) + " Gram matrix failed");
  }
  // Descending order.
  const Eigen::VectorXd lambda = eig.eigenvalues().reverse().cwiseMax(0.0);
  const Eigen::MatrixXd u = eig.eigenvectors().rowwise().reverse();
  const int kmax = static_cast<int>(std::min<Eigen::Index>(options.max_shapes, nf));
  int keep = 0;
  double captured = 0.0;
  out.met_tolerance = out.rms_correction_m <= options.tolerance_m;
  for (int k = 1; k <= kmax && !out.met_tolerance; ++k) {
    captured += lambda[k - 1];
    const double rms = std::sqrt(std::max(0.0, total - captured) / count);
    out.rms_by_k.push_back(rms);
    keep = k;
    out.met_tolerance = rms <= options.tolerance_m;
  }
  out.rms_error_m = keep == 0 ? out.rms_correction_m : out.rms_by_k.back();
  out.weights = Eigen::MatrixXd::Zero(nf, keep);
  const double sqrt_f = std::sqrt(double(nf));
  for (int k = 0; k < keep; ++k) {
    const double sigma = std::sqrt(lambda[k]);
    if (!(sigma > 0.0)) {
      break; // the corrections have rank k: no more directions
    }
    // Shape k: Cᵀ u_k / σ_k (unit) times σ_k / √F, so that its weights u_k √F have unit RMS.
    const Eigen::VectorXd s = c.transpose() * u.col(k) / sqrt_f;
    Eigen::MatrixX3d shape(nv, 3);
    for (Eigen::Index v = 0; v < nv; ++v) {
      shape.row(v) = s.segment<3>(3 * v).transpose();
    }
    out.shapes.push_back(std::move(shape));
    out.weights.col(k) = u.col(k) * sqrt_f;
  }
  out.weights.conservativeResize(nf, static_cast<Eigen::Index>(out.shapes.size()));
  return out;
}

Eigen::VectorXd pose_features(const Armature& armature, const Pose& pose) {
  std::vector<double> f;
  for (std::size_t b = 0; b < armature.bones.size(); ++b) {
    const Bone& bone = armature.bones[b];
    if (bone.is_fixed) {
      continue;
    }
    const BoneState& s = pose.bones.at(b);
    const Eigen::Matrix3d rel = s.rotation.normalized().toRotationMatrix() * bone.rest_rotation.transpose();
    const Eigen::Vector3d r = rotation_vector(rel);
    f.insert(f.end(), {r.x(), r.y(), r.z(), s.stretch - 1.0});
  }
  const Eigen::Vector3d jr = rotation_vector(pose.jaw.rotation);
  // Metres × 10 (decimetres): a few millimetres weigh about as much as a few degrees.
  const Eigen::Vector3d jt = 10.0 * pose.jaw.translation;
  f.insert(f.end(), {jr.x(), jr.y(), jr.z(), jt.x(), jt.y(), jt.z()});
  return Eigen::Map<const Eigen::VectorXd>(f.data(), static_cast<Eigen::Index>(f.size()));
}

PoseSpaceModel::PoseSpaceModel(const Eigen::MatrixXd& features, const Eigen::MatrixXd& weights,
                               const PoseSpaceOptions& options) {
  const Eigen::Index n = features.rows(), d = features.cols();
  if (n < 2 || weights.rows() != n) {
    throw InputError("pose-space model: " + std::to_string(n) + " feature rows and " +
                     std::to_string(weights.rows()) + " weight rows (expected the same, at least 2)");
  }
  if (!features.allFinite() || !weights.allFinite()) {
    throw InputError("pose-space model: non-finite features or weights");
  }
  if (!(options.width_factor > 0.0) || !(options.ridge >= 0.0)) {
    throw InputError("pose-space model: width factor must be > 0 and the ridge ≥ 0");
  }
  centres_ = features;
  // Width: a multiple of the median nearest-neighbour distance of the centres.
  std::vector<double> nearest(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      if (i != j) {
        nearest[static_cast<std::size_t>(i)] =
            std::min(nearest[static_cast<std::size_t>(i)], (features.row(i) - features.row(j)).norm());
      }
    }
  }
  std::nth_element(nearest.begin(), nearest.begin() + n / 2, nearest.end());
  const double median = nearest[static_cast<std::size_t>(n / 2)];
  width_ = options.width_factor * (median > 0.0 && std::isfinite(median) ? median : 1.0);
  // [Φ + ρI  P; Pᵀ 0] [a; b] = [W; 0], solved in the least-squares sense (minimum norm) so
  // that fewer frames than features still give an answer.
  const Eigen::Index m = n + d + 1;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(m, m);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      const double r = (features.row(i) - features.row(j)).norm() / width_;
      a(i, j) = std::exp(-r * r);
    }
    a(i, i) += options.ridge;
    a.block(i, n, 1, d) = features.row(i);
    a(i, n + d) = 1.0;
  }
  a.block(n, 0, d + 1, n) = a.block(0, n, n, d + 1).transpose();
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(m, weights.cols());
  rhs.topRows(n) = weights;
  const Eigen::MatrixXd x = a.completeOrthogonalDecomposition().solve(rhs);
  rbf_ = x.topRows(n);
  affine_ = x.bottomRows(d + 1);
}

Eigen::VectorXd PoseSpaceModel::predict(const Eigen::VectorXd& p) const {
  if (p.size() != centres_.cols()) {
    throw InputError("pose-space model: " + std::to_string(p.size()) + " features, the model has " +
                     std::to_string(centres_.cols()));
  }
  Eigen::VectorXd phi(centres_.rows());
  for (Eigen::Index i = 0; i < centres_.rows(); ++i) {
    const double r = (centres_.row(i).transpose() - p).norm() / width_;
    phi[i] = std::exp(-r * r);
  }
  Eigen::VectorXd q(p.size() + 1);
  q << p, 1.0;
  return rbf_.transpose() * phi + affine_.transpose() * q;
}

std::vector<SkinnedModel::MorphTarget> corrective_morph_targets(const CorrectiveShapes& shapes,
                                                                const Eigen::MatrixXd& weights, int part,
                                                                const std::string& prefix) {
  if (weights.cols() != shapes.num_shapes()) {
    throw InputError("corrective morph targets: " + std::to_string(weights.cols()) + " weight columns for " +
                     std::to_string(shapes.num_shapes()) + " shapes");
  }
  std::vector<SkinnedModel::MorphTarget> out;
  for (int k = 0; k < shapes.num_shapes(); ++k) {
    double s = weights.col(k).cwiseAbs().maxCoeff();
    s = s > 0.0 ? s : 1.0;
    for (const double sign : {1.0, -1.0}) {
      SkinnedModel::MorphTarget mt;
      mt.name = prefix + std::to_string(k) + (sign > 0 ? "+" : "-");
      mt.part = part;
      mt.displacements = (sign * s) * shapes.shapes[static_cast<std::size_t>(k)];
      mt.weights.resize(static_cast<std::size_t>(weights.rows()));
      for (Eigen::Index f = 0; f < weights.rows(); ++f) {
        mt.weights[static_cast<std::size_t>(f)] = std::max(0.0, sign * weights(f, k)) / s;
      }
      out.push_back(std::move(mt));
    }
  }
  return out;
}

} // namespace artimate::rig
