#include "compare/contact.h"

#include "core/error.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

namespace artimate::compare {
namespace {

constexpr double mm = 1e-3;

/// A closed, outward-oriented axis-aligned box [lo, hi] (metres).
RigidPart box(const std::string& name, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  RigidPart p;
  p.name = name;
  p.vertices.resize(8, 3);
  for (int i = 0; i < 8; ++i) {
    p.vertices.row(i) << ((i & 1) ? hi.x() : lo.x()), ((i & 2) ? hi.y() : lo.y()), ((i & 4) ? hi.z() : lo.z());
  }
  p.faces.resize(12, 3);
  p.faces << 0, 2, 1, 1, 2, 3,  // z = lo (normal −z)
      4, 5, 6, 5, 7, 6,          // z = hi
      0, 1, 4, 1, 5, 4,          // y = lo
      2, 6, 3, 3, 6, 7,          // y = hi
      0, 4, 2, 2, 4, 6,          // x = lo
      1, 3, 5, 3, 7, 5;          // x = hi
  return p;
}

/// A right triangle "tongue" in the plane z = z0 with its first corner at (x0, 5, z0) mm:
/// a flat surface is enough to measure depths and areas of its vertices.
struct Flat {
  Eigen::MatrixX3d v;
  Eigen::MatrixX3i f;
};
Flat triangle(double x0_mm, double z0_mm) {
  Flat t;
  t.v.resize(3, 3);
  t.v << x0_mm * mm, 5 * mm, z0_mm * mm, (x0_mm + 3) * mm, 5 * mm, z0_mm * mm, x0_mm * mm, 8 * mm, z0_mm * mm;
  t.f.resize(1, 3);
  t.f << 0, 1, 2;
  return t;
}

TEST(ContactMeter, DepthAreaAndDeepestVertexInAClosedBox) {
  const Flat t = triangle(-5, 5);  // outside the box [0, 10]^3 mm at rest
  const ContactMeter meter(t.v, t.f, {box("palate", Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(10 * mm))});
  ASSERT_EQ(meter.rest().size(), 1u);
  EXPECT_TRUE(meter.rest()[0].closed);
  EXPECT_EQ(meter.rest()[0].vertices_inside, 0);

  // Moved +6 mm along x the corners are at (1, 5, 5), (4, 5, 5) and (1, 8, 5) mm: a depth
  // is the distance to the nearest face, 1, 4 and 1 mm.
  Eigen::MatrixX3d posed = t.v;
  posed.col(0).array() += 6 * mm;  // x: 1, 4, 1 mm
  const std::vector<PartContact> c = meter.measure(posed, RigidTransform::identity());
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].vertices, 3);
  EXPECT_NEAR(c[0].depth_m, 4 * mm, 1e-12);
  EXPECT_EQ(c[0].deepest_vertex, 1);
  // Area: every corner has a third of the 4.5 mm² triangle.
  EXPECT_NEAR(c[0].area_m2, 4.5 * mm * mm, 1e-15);
}

TEST(ContactMeter, RestIntersectionsCountOnlyBeyondTheirRestDepth) {
  const Flat t = triangle(-5, 9.5);  // corners at z = 9.5 mm, x < 0: outside
  Eigen::MatrixX3d rest = t.v;
  rest(0, 0) = 1 * mm;  // corner 0 at (1, 5, 9.5) mm: 0.5 mm inside (z = 10 face)
  const ContactMeter meter(rest, t.f, {box("jaw", Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(10 * mm))});
  EXPECT_EQ(meter.rest()[0].vertices_inside, 1);
  EXPECT_NEAR(meter.rest()[0].max_depth_m, 0.5 * mm, 1e-12);
  // At rest nothing penetrates beyond rest.
  EXPECT_EQ(meter.measure(rest, RigidTransform::identity())[0].vertices, 0);
  // Pushed 0.3 mm deeper: 0.8 mm inside, 0.3 mm beyond rest.
  Eigen::MatrixX3d posed = rest;
  posed(0, 2) -= 0.3 * mm;
  const auto c = meter.measure(posed, RigidTransform::identity());
  EXPECT_EQ(c[0].vertices, 1);
  EXPECT_NEAR(c[0].depth_m, 0.3 * mm, 1e-12);
}

TEST(ContactMeter, OpenShellIsAPlateOfTheGivenThickness) {
  RigidPart plate;
  plate.name = "teeth";
  plate.vertices.resize(4, 3);
  plate.vertices << 0, 0, 0, 10 * mm, 0, 0, 10 * mm, 10 * mm, 0, 0, 10 * mm, 0;
  plate.faces.resize(2, 3);
  plate.faces << 0, 1, 2, 0, 2, 3;  // normal +z: behind is z < 0
  Eigen::MatrixX3d v(3, 3);
  v << 5 * mm, 5 * mm, 1 * mm,  // in front: no contact
      5 * mm, 5 * mm, -1 * mm,   // 1 mm behind: inside the 2 mm plate
      5 * mm, 5 * mm, -5 * mm;   // 5 mm behind: beyond the plate
  Eigen::MatrixX3i f(1, 3);
  f << 0, 1, 2;
  Eigen::MatrixX3d rest = v;
  rest.col(2).array() = 20 * mm;  // rest: all in front
  ContactOptions o;
  o.open_shell_thickness_m = 2 * mm;
  const ContactMeter meter(rest, f, {plate}, o);
  EXPECT_FALSE(meter.rest()[0].closed);
  EXPECT_EQ(meter.rest()[0].boundary_edges, 4);
  const Eigen::VectorXd d = meter.depths(0, v, RigidTransform::identity());
  EXPECT_DOUBLE_EQ(d[0], 0.0);
  EXPECT_NEAR(d[1], 1 * mm, 1e-12);
  EXPECT_DOUBLE_EQ(d[2], 0.0);
}

TEST(ContactMeter, PartsBoundToTheJawMoveWithIt) {
  RigidPart jaw = box("mandible", Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(10 * mm));
  jaw.follows_jaw = true;
  const Flat t = triangle(-5, 5);
  const ContactMeter meter(t.v, t.f, {jaw});
  // The jaw moves −6 mm along x: the box spans [−6, 4] × [0, 10] × [0, 10] mm and holds the
  // corners (−5, 5, 5), (−2, 5, 5) and (−5, 8, 5) mm at depths 1, 4 and 1 mm.
  RigidTransform move;
  move.translation = Eigen::Vector3d(-6 * mm, 0, 0);
  const auto c = meter.measure(t.v, move);
  EXPECT_EQ(c[0].vertices, 3);
  EXPECT_EQ(c[0].deepest_vertex, 1);
  EXPECT_NEAR(c[0].depth_m, 4 * mm, 1e-12);
  Eigen::Vector3d closest, normal;
  const double sd = meter.signed_distance(0, t.v.row(0).transpose(), move, &closest, &normal);
  EXPECT_NEAR(sd, -1 * mm, 1e-12);
  EXPECT_NEAR((closest - Eigen::Vector3d(-6 * mm, 5 * mm, 5 * mm)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((normal - Eigen::Vector3d(-1, 0, 0)).norm(), 0.0, 1e-9);
}

TEST(ContactSeries, SummaryCsvAndJson) {
  const Flat t = triangle(-5, 5);
  const ContactMeter meter(t.v, t.f, {box("palate", Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(10 * mm))});
  ContactSeries s;
  s.parts = {"palate"};
  s.frames = {0, 1, 2};
  s.times_s = {0.0, 0.01, 0.02};
  Eigen::MatrixX3d posed = t.v;
  for (int k = 0; k < 3; ++k) {
    s.contact.push_back(meter.measure(posed, RigidTransform::identity()));
    posed.col(0).array() += 2.5 * mm;  // frame 1: x = −2.5..0.5 mm; frame 2: 0..3 mm
  }
  summarise(s);
  EXPECT_EQ(s.frames_with_contact, 2);
  EXPECT_EQ(s.summary[0].frames_with_contact, 2);
  EXPECT_EQ(s.summary[0].max_depth_frame, 2);
  EXPECT_GT(s.max_depth_m, 0.0);
  const std::string csv = contact_csv(s);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "frame,time_s,part,depth_mm,area_mm2,vertices");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
  const nlohmann::json j = to_json(meter, s);
  EXPECT_EQ(j["frames_with_contact"], 2);
  EXPECT_EQ(j["parts"][0]["part"], "palate");
  EXPECT_TRUE(j["parts"][0]["closed"].get<bool>());
}

TEST(ContactMeter, RejectsBadInput) {
  const Flat t = triangle(0, 0);
  RigidPart empty;
  empty.name = "empty";
  EXPECT_THROW(ContactMeter(t.v, t.f, {empty}), InputError);
  ContactOptions o;
  o.open_shell_thickness_m = 0.0;
  EXPECT_THROW(ContactMeter(t.v, t.f, {}, o), InputError);
  const ContactMeter meter(t.v, t.f, {box("b", Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(mm))});
  EXPECT_THROW(meter.measure(Eigen::MatrixX3d::Zero(2, 3), RigidTransform::identity()), InputError);
}

} // namespace
} // namespace artimate::compare
