#include "compare/contact.h"

#include "core/error.h"
#include "mesh/edges.h"
#include "mesh/surface_mesh.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace artimate::compare {

namespace {

Eigen::VectorXd barycentric_areas(const Eigen::MatrixX3d& v, const Eigen::MatrixX3i& f) {
  Eigen::VectorXd a = Eigen::VectorXd::Zero(v.rows());
  for (Eigen::Index i = 0; i < f.rows(); ++i) {
    const Eigen::Vector3d p0 = v.row(f(i, 0)).transpose();
    const Eigen::Vector3d p1 = v.row(f(i, 1)).transpose();
    const Eigen::Vector3d p2 = v.row(f(i, 2)).transpose();
    const double third = 0.5 * (p1 - p0).cross(p2 - p0).norm() / 3.0;
    for (int k = 0; k < 3; ++k) {
      a[f(i, k)] += third;
    }
  }
  return a;
}

} // namespace

struct ContactMeter::Impl {
  Eigen::MatrixX3i tongue_faces;
  std::vector<RigidPart> parts;
  std::vector<mesh::SignedDistance> distance;  // per part, at rest
  std::vector<RestIntersection> rest;
  std::vector<Eigen::VectorXd> rest_depth;     // per part, per tongue vertex
  ContactOptions options;

  double raw_depth(std::size_t i, const Eigen::Vector3d& p_rest_frame) const {
    const double d = distance[i](p_rest_frame);
    if (d >= 0.0) {
      return 0.0;
    }
    if (!rest[i].closed && -d > options.open_shell_thickness_m) {
      return 0.0;
    }
    return -d;
  }
  Eigen::Vector3d to_part_frame(std::size_t i, const Eigen::Vector3d& p, const RigidTransform& jaw) const {
    return parts[i].follows_jaw ? jaw.inverse().apply(p) : p;
  }
};

ContactMeter::ContactMeter(const Eigen::MatrixX3d& tongue_rest, const Eigen::MatrixX3i& tongue_faces,
                           std::vector<RigidPart> parts, const ContactOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (!(options.open_shell_thickness_m > 0.0) || !std::isfinite(options.open_shell_thickness_m)) {
    throw InputError("contact: open_shell_thickness_m must be finite and > 0");
  }
  if (!(options.min_depth_m >= 0.0) || !std::isfinite(options.min_depth_m)) {
    throw InputError("contact: min_depth_m must be finite and >= 0");
  }
  if (!tongue_rest.allFinite()) {
    throw InputError("contact: the rest tongue has a non-finite coordinate");
  }
  if (tongue_faces.size() > 0 && (tongue_faces.minCoeff() < 0 || tongue_faces.maxCoeff() >= tongue_rest.rows())) {
    throw InputError("contact: a tongue face index is out of range");
  }
  Impl& m = *impl_;
  m.tongue_faces = tongue_faces;
  m.options = options;
  m.parts = std::move(parts);
  for (const RigidPart& p : m.parts) {
    if (p.faces.rows() == 0) {
      throw InputError("contact: part " + p.name + " has no faces");
    }
    m.distance.emplace_back(p.vertices, p.faces);
    mesh::SurfaceMesh s;
    s.name = p.name;
    s.vertices = p.vertices;
    s.faces = p.faces;
    const mesh::EdgeTable edges = mesh::build_edge_table(s);
    RestIntersection r;
    r.part = p.name;
    for (Eigen::Index e = 0; e < edges.num_edges(); ++e) {
      if (edges.num_uses(e) != 2) {
        ++r.boundary_edges;
      }
    }
    r.closed = r.boundary_edges == 0;
    m.rest.push_back(r);
  }
  for (std::size_t i = 0; i < m.parts.size(); ++i) {
    Eigen::VectorXd d(tongue_rest.rows());
    RestIntersection& r = m.rest[i];
    for (Eigen::Index v = 0; v < tongue_rest.rows(); ++v) {
      d[v] = m.raw_depth(i, tongue_rest.row(v).transpose());
      if (d[v] > options.min_depth_m) {
        ++r.vertices_inside;
        r.max_depth_m = std::max(r.max_depth_m, d[v]);
      }
    }
    m.rest_depth.push_back(std::move(d));
  }
}

ContactMeter::~ContactMeter() = default;
ContactMeter::ContactMeter(ContactMeter&&) noexcept = default;
ContactMeter& ContactMeter::operator=(ContactMeter&&) noexcept = default;

std::size_t ContactMeter::num_parts() const { return impl_->parts.size(); }
const RigidPart& ContactMeter::part(std::size_t i) const { return impl_->parts.at(i); }
const std::vector<RestIntersection>& ContactMeter::rest() const { return impl_->rest; }
const ContactOptions& ContactMeter::options() const { return impl_->options; }

double ContactMeter::raw_depth(std::size_t i, const Eigen::Vector3d& p, const RigidTransform& jaw) const {
  return impl_->raw_depth(i, impl_->to_part_frame(i, p, jaw));
}

double ContactMeter::signed_distance(std::size_t i, const Eigen::Vector3d& p, const RigidTransform& jaw,
                                     Eigen::Vector3d* closest, Eigen::Vector3d* normal) const {
  const Impl& m = *impl_;
  mesh::SurfacePoint s;
  const double d = m.distance.at(i)(m.to_part_frame(i, p, jaw), &s);
  const bool moved = m.parts[i].follows_jaw;
  if (closest != nullptr) {
    *closest = moved ? jaw.apply(s.point) : s.point;
  }
  if (normal != nullptr) {
    const Eigen::Vector3d n = m.distance[i].pseudo_normal(s);
    *normal = moved ? jaw.apply_vector(n) : n;
  }
  return d;
}

Eigen::VectorXd ContactMeter::depths(std::size_t i, const Eigen::MatrixX3d& tongue, const RigidTransform& jaw) const {
  const Impl& m = *impl_;
  if (tongue.rows() != m.rest_depth.at(i).size()) {
    throw InputError("contact: the tongue has " + std::to_string(tongue.rows()) + " vertices, its rest pose " +
                     std::to_string(m.rest_depth[i].size()));
  }
  const RigidTransform inv = jaw.inverse();
  const bool moved = m.parts[i].follows_jaw;
  Eigen::VectorXd d(tongue.rows());
  for (Eigen::Index v = 0; v < tongue.rows(); ++v) {
    const Eigen::Vector3d p = tongue.row(v).transpose();
    d[v] = std::max(0.0, m.raw_depth(i, moved ? inv.apply(p) : p) - m.rest_depth[i][v]);
  }
  return d;
}

std::vector<PartContact> ContactMeter::measure(const Eigen::MatrixX3d& tongue, const RigidTransform& jaw) const {
  const Impl& m = *impl_;
  std::vector<PartContact> out(m.parts.size());
  Eigen::VectorXd area;
  for (std::size_t i = 0; i < m.parts.size(); ++i) {
    const Eigen::VectorXd d = depths(i, tongue, jaw);
    PartContact& c = out[i];
    for (Eigen::Index v = 0; v < d.size(); ++v) {
      if (d[v] <= m.options.min_depth_m) {
        continue;
      }
      if (area.size() == 0) {
        area = barycentric_areas(tongue, m.tongue_faces);
      }
      ++c.vertices;
      c.area_m2 += area[v];
      if (d[v] > c.depth_m) {
        c.depth_m = d[v];
        c.deepest_vertex = v;
      }
    }
  }
  return out;
}

void summarise(ContactSeries& s) {
  s.summary.assign(s.parts.size(), {});
  s.max_depth_m = 0.0;
  s.frames_with_contact = 0;
  for (std::size_t k = 0; k < s.contact.size(); ++k) {
    bool any = false;
    for (std::size_t i = 0; i < s.parts.size() && i < s.contact[k].size(); ++i) {
      const PartContact& c = s.contact[k][i];
      ContactSeries::PartSummary& p = s.summary[i];
      if (c.vertices > 0) {
        any = true;
        ++p.frames_with_contact;
      }
      if (c.depth_m > p.max_depth_m) {
        p.max_depth_m = c.depth_m;
        p.max_depth_frame = s.frames[k];
      }
      p.max_area_m2 = std::max(p.max_area_m2, c.area_m2);
      s.max_depth_m = std::max(s.max_depth_m, c.depth_m);
    }
    s.frames_with_contact += any ? 1 : 0;
  }
}

nlohmann::json to_json(const ContactMeter& meter, const ContactSeries& s) {
  using nlohmann::json;
  json parts = json::array();
  for (std::size_t i = 0; i < meter.num_parts(); ++i) {
    const RestIntersection& r = meter.rest()[i];
    json p = {{"part", r.part},
              {"follows_jaw", meter.part(i).follows_jaw},
              {"closed", r.closed},
              {"boundary_edges", r.boundary_edges},
              {"rest_vertices_inside", r.vertices_inside},
              {"rest_max_depth_mm", r.max_depth_m * 1e3}};
    if (i < s.summary.size()) {
      const ContactSeries::PartSummary& q = s.summary[i];
      p["max_depth_mm"] = q.max_depth_m * 1e3;
      p["max_depth_frame"] = q.max_depth_frame;
      p["max_area_mm2"] = q.max_area_m2 * 1e6;
      p["frames_with_contact"] = q.frames_with_contact;
    }
    parts.push_back(p);
  }
  return {{"definition",
           "penetration of a tongue vertex = its depth inside a rigid part beyond its depth at rest; open shells "
           "count as plates of open_shell_thickness_mm behind their faces"},
          {"open_shell_thickness_mm", meter.options().open_shell_thickness_m * 1e3},
          {"min_depth_mm", meter.options().min_depth_m * 1e3},
          {"measured_frames", s.frames.size()},
          {"frames_with_contact", s.frames_with_contact},
          {"max_depth_mm", s.max_depth_m * 1e3},
          {"parts", parts}};
}

std::string contact_csv(const ContactSeries& s) {
  std::ostringstream o;
  o << "frame,time_s,part,depth_mm,area_mm2,vertices\n";
  char buf[160];
  for (std::size_t k = 0; k < s.contact.size(); ++k) {
    for (std::size_t i = 0; i < s.parts.size(); ++i) {
      const PartContact& c = s.contact[k][i];
      std::snprintf(buf, sizeof buf, "%lld,%.6f,%s,%.6f,%.6f,%lld\n", static_cast<long long>(s.frames[k]),
                    s.times_s[k], s.parts[i].c_str(), c.depth_m * 1e3, c.area_m2 * 1e6,
                    static_cast<long long>(c.vertices));
      o << buf;
    }
  }
  return o.str();
}

} // namespace artimate::compare
