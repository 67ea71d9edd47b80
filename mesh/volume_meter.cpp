#include "mesh/volume_meter.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace artimate::mesh {

namespace {

std::string number(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

/// Largest index + 1, after checking that none is negative.
Eigen::Index checked_required_vertices(const Eigen::MatrixX3i& faces, const char* where) {
  Eigen::Index required = 0;
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int i = faces(f, k);
      if (i < 0) {
        throw InputError(std::string(where) + ": face " + std::to_string(f) + " corner " +
                         std::to_string(k) + " has vertex index " + std::to_string(i) +
                         "; expected an index >= 0");
      }
      required = std::max<Eigen::Index>(required, Eigen::Index{i} + 1);
    }
  }
  return required;
}

} // namespace

VolumeMeter::VolumeMeter(const Eigen::MatrixX3i& faces)
    : faces_(faces), required_vertices_(checked_required_vertices(faces, "VolumeMeter")) {}

VolumeMeter::VolumeMeter(const mesh::SurfaceMesh& rest)
    : faces_(rest.faces), required_vertices_(checked_required_vertices(rest.faces, "VolumeMeter")) {
  if (required_vertices_ > rest.num_vertices()) {
    throw InputError("VolumeMeter: mesh " + (rest.name.empty() ? std::string("(unnamed)")
                                                               : "\"" + rest.name + "\"") +
                     " has " + std::to_string(rest.num_vertices()) +
                     " vertices but its faces use index " +
                     std::to_string(required_vertices_ - 1) + "; expected indices < " +
                     std::to_string(rest.num_vertices()));
  }
}

double VolumeMeter::operator()(const Eigen::MatrixX3d& vertices) const {
  if (vertices.rows() < required_vertices_) {
    throw InputError("VolumeMeter: " + std::to_string(vertices.rows()) +
                     " posed vertices; the faces need at least " +
                     std::to_string(required_vertices_));
  }
  if (faces_.rows() == 0) {
    return 0.0;
  }
  // Column-major #V×3: reading three scalars per corner avoids building row temporaries.
  const double* x = vertices.data();
  const double* y = x + vertices.rows();
  const double* z = y + vertices.rows();
  const int* fa = faces_.data();
  const int* fb = fa + faces_.rows();
  const int* fc = fb + faces_.rows();
  const Eigen::Index o = fa[0];
  const double ox = x[o], oy = y[o], oz = z[o];
  double six_volume = 0.0;
  for (Eigen::Index f = 0; f < faces_.rows(); ++f) {
    const int a = fa[f], b = fb[f], c = fc[f];
    const double ax = x[a] - ox, ay = y[a] - oy, az = z[a] - oz;
    const double bx = x[b] - ox, by = y[b] - oy, bz = z[b] - oz;
    const double cx = x[c] - ox, cy = y[c] - oy, cz = z[c] - oz;
    six_volume += ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx);
  }
  if (!std::isfinite(six_volume)) {
    // Only now look for the culprit, so the normal path pays nothing for the check.
    for (Eigen::Index f = 0; f < faces_.rows(); ++f) {
      for (int k = 0; k < 3; ++k) {
        const Eigen::Index i = faces_(f, k);
        if (!vertices.row(i).allFinite()) {
          throw InputError("VolumeMeter: posed vertex " + std::to_string(i) + " is (" +
                           number(vertices(i, 0)) + ", " + number(vertices(i, 1)) + ", " +
                           number(vertices(i, 2)) + "); expected finite coordinates in metres");
        }
      }
    }
    throw InputError("VolumeMeter: the volume overflows (" + number(six_volume / 6.0) +
                     " m³); expected coordinates in metres");
  }
  return six_volume / 6.0;
}

double signed_volume(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces) {
  return VolumeMeter(faces)(vertices);
}

} // namespace artimate::mesh
