#pragma once
/// \file
/// \brief Contact of a deformed tongue surface with the rigid parts (maxilla/palate, teeth,
/// mandible): how deep, over what area, and which vertices, measured the same way for the
/// skinned animation (audit) and for the FEM reference (physics).
///
/// Definitions (metres):
/// - The signed distance of a point to a part is mesh::SignedDistance's: negative inside a
///   closed, outward-oriented part. An open shell (real teeth and palate models often are:
///   the ArtiSynth maxilla has 160 boundary edges) has no inside; a point counts as inside
///   when it lies behind the shell's faces (one-sided, by the nearest feature's
///   pseudo-normal) by at most `open_shell_thickness_m` — the shell is treated as a plate of
///   that thickness. Points further behind are on the other side of the plate, not in it.
/// - The raw depth of a tongue vertex in a part is max(0, −signed distance) under that rule.
/// - Rest-pose intersections are explicit: a vertex already inside a part at rest (models
///   often intersect where they were segmented together; the ArtiSynth tongue sits 1.8 mm
///   inside its mandible) is reported by ContactMeter::rest(), and its penetration at a
///   frame is the depth beyond its rest depth: max(0, depth − rest depth).
/// - A part that follows the jaw is posed by the frame's jaw transform; distances are
///   measured in the part's rest frame (the tongue vertex mapped by the inverse transform),
///   which is exact for a rigid motion and needs no tree per frame.
///
/// Area: the tongue's barycentric vertex areas (a third of each incident face) at the
/// measured pose, summed over the penetrating vertices.

#include "core/rigid.h"
#include "mesh/triangle_tree.h"

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace artimate::compare {

/// \brief A rigid part at rest (metres, model frame).
struct RigidPart {
  std::string name;
  Eigen::MatrixX3d vertices;
  Eigen::MatrixX3i faces;
  bool follows_jaw = false; ///< moved by the frame's jaw transform (mandible, lower teeth)
};

struct ContactOptions {
  /// Thickness of an open shell (metres): behind its faces by up to this counts as inside.
  double open_shell_thickness_m = 2e-3;
  /// Depths at or below this (metres) are not contact: 1 µm, far below any mesh's accuracy.
  double min_depth_m = 1e-6;
};

/// \brief A part's intersection with the tongue at rest.
struct RestIntersection {
  std::string part;
  bool closed = true;            ///< every edge used by exactly two faces
  Eigen::Index boundary_edges = 0;
  Eigen::Index vertices_inside = 0; ///< tongue vertices inside at rest (raw depth > min_depth)
  double max_depth_m = 0.0;         ///< deepest of them
};

/// \brief Penetration of one deformed tongue into one part.
struct PartContact {
  double depth_m = 0.0;            ///< deepest penetration beyond rest (0: no contact)
  double area_m2 = 0.0;            ///< area of the penetrating vertices
  Eigen::Index vertices = 0;       ///< penetrating vertices
  Eigen::Index deepest_vertex = -1;
};

/// \brief Measures contact of the tongue with a fixed set of rigid parts. Queries are
/// const and thread-safe.
class ContactMeter {
public:
  /// \param tongue_rest #V×3 rest tongue (metres); rest depths are measured from it
  /// \param tongue_faces #F×3 the tongue's faces (for vertex areas)
  /// \throws InputError for an empty part list entry (no faces), bad indices, non-finite
  ///         coordinates or options out of range
  ContactMeter(const Eigen::MatrixX3d& tongue_rest, const Eigen::MatrixX3i& tongue_faces,
               std::vector<RigidPart> parts, const ContactOptions& options = {});
  ~ContactMeter();
  ContactMeter(ContactMeter&&) noexcept;
  ContactMeter& operator=(ContactMeter&&) noexcept;

  std::size_t num_parts() const;
  const RigidPart& part(std::size_t i) const;
  const std::vector<RestIntersection>& rest() const;
  const ContactOptions& options() const;

  /// \brief Raw depth (metres, ≥ 0) of point `p` (model frame) in part `i` posed by `jaw`.
  double raw_depth(std::size_t i, const Eigen::Vector3d& p, const RigidTransform& jaw) const;
  /// \brief Signed distance of `p` to part `i` posed by `jaw` (the open-shell rule aside),
  /// with the closest point and the outward normal there, in the model frame.
  double signed_distance(std::size_t i, const Eigen::Vector3d& p, const RigidTransform& jaw,
                         Eigen::Vector3d* closest = nullptr, Eigen::Vector3d* normal = nullptr) const;
  /// \brief Penetration beyond rest of every tongue vertex in part `i` (metres, ≥ 0).
  /// \param tongue #V×3, the tongue's vertices in the order given at construction
  Eigen::VectorXd depths(std::size_t i, const Eigen::MatrixX3d& tongue, const RigidTransform& jaw) const;
  /// \brief Every part's contact with the tongue at this pose.
  /// \throws InputError if `tongue` does not have the rest tongue's vertex count
  std::vector<PartContact> measure(const Eigen::MatrixX3d& tongue, const RigidTransform& jaw) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// \brief Per-frame contact of an animation with every part, and its summary.
struct ContactSeries {
  std::vector<std::string> parts;
  std::vector<std::int64_t> frames;                 ///< measured frames, in order
  std::vector<double> times_s;                      ///< per measured frame
  std::vector<std::vector<PartContact>> contact;    ///< [measured frame][part]
  struct PartSummary {
    double max_depth_m = 0.0;
    std::int64_t max_depth_frame = -1;
    double max_area_m2 = 0.0;
    std::int64_t frames_with_contact = 0;
  };
  std::vector<PartSummary> summary;  ///< per part
  double max_depth_m = 0.0;          ///< over every part and frame
  std::int64_t frames_with_contact = 0; ///< frames where any part is penetrated
};

/// \brief Fills ContactSeries::summary, max_depth_m and frames_with_contact from `contact`.
void summarise(ContactSeries& series);

/// \brief report.json's "contact": definitions, rest intersections, per part summary (mm, mm²).
nlohmann::json to_json(const ContactMeter& meter, const ContactSeries& series);

/// \brief CSV, one row per measured frame and part: frame, time_s, part, depth_mm, area_mm2, vertices.
std::string contact_csv(const ContactSeries& series);

} // namespace artimate::compare
