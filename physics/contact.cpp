#include "physics/contact.h"

namespace artimate::physics {

double contact_penalty(const Eigen::MatrixX3d& x, const std::vector<HalfSpace>& spaces, double k,
                       Eigen::VectorXd* g, std::vector<Eigen::Triplet<double>>* h) {
  double e = 0.0;
  for (const HalfSpace& s : spaces) {
    const Eigen::Vector3d xi = x.row(s.node).transpose();
    const double violation = s.margin_m - s.normal.dot(xi - s.point);
    if (violation <= 0.0) {
      continue;
    }
    e += 0.5 * k * violation * violation;
    if (g) {
      g->segment<3>(3 * s.node) -= k * violation * s.normal;
    }
    if (h) {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
          h->emplace_back(3 * s.node + r, 3 * s.node + c, k * s.normal(r) * s.normal(c));
        }
      }
    }
  }
  return e;
}

double pull_energy(const Eigen::MatrixX3d& x, const std::vector<Eigen::Index>& nodes,
                   const Eigen::MatrixX3d& targets, double k, Eigen::VectorXd* g,
                   std::vector<Eigen::Triplet<double>>* h) {
  double e = 0.0;
  if (k == 0.0) {
    return 0.0;
  }
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Eigen::Index n = nodes[i];
    const Eigen::Vector3d d = (x.row(n) - targets.row(Eigen::Index(i))).transpose();
    e += 0.5 * k * d.squaredNorm();
    if (g) {
      g->segment<3>(3 * n) += k * d;
    }
    if (h) {
      for (int r = 0; r < 3; ++r) {
        h->emplace_back(3 * n + r, 3 * n + r, k);
      }
    }
  }
  return e;
}

} // namespace artimate::physics
