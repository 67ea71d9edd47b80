// Tests of mesh/tetrahedralize.h and mesh/tet_measures.h: closed-form volumes with a derived
// discretisation bound, boundary preservation, J under scale and rigid motion, TetGen's own
// command-line tool on the same input, and every precondition.
#include "mesh/tetrahedralize.h"

#include "core/error.h"
#include "mesh/io.h"
#include "mesh/measures.h"
#include "mesh/tet_measures.h"

#include "helpers.h"
#include "mesh_helpers.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

namespace artimate {
namespace {

constexpr double kPi = 3.14159265358979323846;

using Tri = std::array<int, 3>;

std::set<Tri> face_set(const Eigen::MatrixX3i& f) {
  std::set<Tri> s;
  for (Eigen::Index i = 0; i < f.rows(); ++i) {
    Tri t{f(i, 0), f(i, 1), f(i, 2)};
    // Rotate so the smallest index comes first (keeps orientation).
    while (t[0] > t[1] || t[0] > t[2]) {
      t = {t[1], t[2], t[0]};
    }
    s.insert(t);
  }
  return s;
}

double max_edge(const mesh::SurfaceMesh& m) { return mesh::edge_length_stats(m).max; }

/// The inscribed polyhedron of a sphere of radius r with edges ≤ h contains the ball of
/// radius sqrt(r² − h²/3): every face lies in a plane at distance sqrt(r² − R_f²) from the
/// centre, R_f ≤ h/√3 being the face's circumradius (that of an equilateral triangle of
/// side h bounds it for the icosphere's near-equilateral faces; we use the general bound
/// R_f ≤ h/√3 · 1.05 to cover their slight irregularity).
double inscribed_lower_bound_fraction(double r, double h) {
  const double rf = 1.05 * h / std::sqrt(3.0);
  const double rho = std::sqrt(r * r - rf * rf);
  return std::pow(rho / r, 3);
}

void expect_valid_tets(const mesh::SurfaceMesh& s, const mesh::TetMesh& t) {
  ASSERT_GE(t.num_vertices(), s.num_vertices());
  EXPECT_EQ(t.num_surface_vertices, s.num_vertices());
  // First rows bit for bit.
  for (Eigen::Index v = 0; v < s.num_vertices(); ++v) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(t.vertices(v, k), s.vertices(v, k));
    }
  }
  EXPECT_NO_THROW(mesh::require_valid_tet_mesh(t));
  // The tets' boundary is the input surface, with the same orientation.
  EXPECT_EQ(face_set(mesh::tet_boundary_faces(t.tets)), face_set(s.faces));
  EXPECT_EQ(t.boundary_faces, s.faces);
}

TEST(TetrahedralizeTest, cube_volume_is_exact_and_boundary_preserved) {
  const mesh::SurfaceMesh cube = test::transformed(test::unit_cube(), 0.02, {0.1, -0.3, 0.05});
  const mesh::TetMesh t = mesh::tetrahedralize(cube);
  expect_valid_tets(cube, t);
  // A polyhedral domain is tiled exactly: only rounding separates the sum from 8e-6 m³.
  EXPECT_NEAR(mesh::total_volume(t), 8e-6, 1e-18);
  EXPECT_EQ(t.name, "cube");
}

TEST(TetrahedralizeTest, sphere_volume_within_derived_bound) {
  const double r = 0.025;
  const mesh::SurfaceMesh sphere = test::icosphere(3, r); // 642 vertices
  mesh::TetrahedralizeOptions o;
  o.max_volume = 4e-8; // ~ (3.4 mm)³
  const mesh::TetMesh t = mesh::tetrahedralize(sphere, o);
  expect_valid_tets(sphere, t);
  EXPECT_GT(t.num_interior_vertices(), 0);
  const double exact = 4.0 / 3.0 * kPi * r * r * r;
  const double v = mesh::total_volume(t);
  const double lower = inscribed_lower_bound_fraction(r, max_edge(sphere)) * exact;
  EXPECT_LT(v, exact);
  EXPECT_GT(v, lower);
  // Much tighter in fact: the icosphere level 3 loses about 1 % of the ball.
  EXPECT_NEAR(v / exact, 1.0, 0.02);
  // The tets tile the polyhedron: sum = divergence volume to rounding.
  EXPECT_NEAR(v / mesh::signed_volume(sphere), 1.0, 1e-12);
}

TEST(TetrahedralizeTest, ellipsoid_volume_within_derived_bound) {
  const Eigen::Vector3d axes(0.03, 0.02, 0.012);
  mesh::SurfaceMesh e = test::icosphere(3, 1.0);
  e.vertices = e.vertices * axes.asDiagonal();
  e.name = "ellipsoid";
  const mesh::TetMesh t = mesh::tetrahedralize(e);
  expect_valid_tets(e, t);
  // The ellipsoid's polyhedron is the unit icosphere's mapped by diag(axes): its volume is
  // abc times the unit polyhedron's, so the sphere's bound carries over.
  const double exact = 4.0 / 3.0 * kPi * axes.prod();
  const double v = mesh::total_volume(t);
  const double lower = inscribed_lower_bound_fraction(1.0, max_edge(test::icosphere(3, 1.0))) * exact;
  EXPECT_LT(v, exact);
  EXPECT_GT(v, lower);
  EXPECT_NEAR(v / mesh::signed_volume(e), 1.0, 1e-12);
}

TEST(TetrahedralizeTest, several_components) {
  const mesh::SurfaceMesh two = test::two_disjoint_cubes();
  const mesh::TetMesh t = mesh::tetrahedralize(two);
  expect_valid_tets(two, t);
  EXPECT_NEAR(mesh::total_volume(t), 2.0, 1e-12);
}

TEST(TetrahedralizeTest, cavities_stay_empty) {
  // A 4 cm cube with a 1 cm cubic cavity (inner shell inverted): 64 − 1 cm³.
  const mesh::SurfaceMesh outer = test::transformed(test::unit_cube(), 0.04, {0, 0, 0});
  const mesh::SurfaceMesh inner = test::inverted(test::transformed(test::unit_cube(), 0.01, {0.015, 0.015, 0.015}));
  const mesh::SurfaceMesh hollow = test::concatenated(outer, inner);
  const mesh::TetMesh t = mesh::tetrahedralize(hollow);
  expect_valid_tets(hollow, t);
  EXPECT_NEAR(mesh::total_volume(t), 63e-6, 1e-17);
}

TEST(TetrahedralizeTest, volume_bound_refines) {
  const mesh::SurfaceMesh s = test::icosphere(2, 0.02);
  mesh::TetrahedralizeOptions coarse, fine;
  coarse.max_volume = 1e-7;
  fine.max_volume = 1e-8;
  const mesh::TetMesh a = mesh::tetrahedralize(s, coarse);
  const mesh::TetMesh b = mesh::tetrahedralize(s, fine);
  EXPECT_GT(b.num_tets(), a.num_tets());
  EXPECT_NEAR(mesh::total_volume(a), mesh::total_volume(b), 1e-18);
  // Y forbids Steiner points on the boundary, so only tets away from it obey the bound:
  // most do.
  Eigen::VectorXd vb = mesh::tet_volumes(b);
  std::sort(vb.data(), vb.data() + vb.size());
  EXPECT_LE(vb[vb.size() / 2], 1e-8 * (1 + 1e-9));
  mesh::TetrahedralizeOptions none;
  none.quality = false;
  const mesh::TetMesh c = mesh::tetrahedralize(s, none);
  EXPECT_LE(c.num_tets(), a.num_tets());
  EXPECT_NEAR(mesh::total_volume(c), mesh::total_volume(a), 1e-18);
}

TEST(TetrahedralizeTest, switches_follow_options) {
  mesh::TetrahedralizeOptions o;
  EXPECT_EQ(mesh::tetgen_switches(o), "pYQJq2");
  o.max_volume = 1e-9;
  o.min_dihedral_angle = 10;
  o.max_radius_edge_ratio = 1.5;
  o.max_steiner_points = 100;
  EXPECT_EQ(mesh::tetgen_switches(o, 10.0), "pYQJq1.5/10a0.000001S100");
  o.quality = false;
  EXPECT_EQ(mesh::tetgen_switches(o, 10.0), "pYQJa0.000001S100");
}

TEST(TetrahedralizeTest, rejects_bad_surfaces_naming_the_problem) {
  const mesh::SurfaceMesh open = test::open_box();
  const mesh::SurfaceMesh open_copy = open;
  try {
    mesh::tetrahedralize(open);
    FAIL() << "no throw";
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("not closed"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("open box"), std::string::npos) << e.what();
  }
  EXPECT_EQ(open.vertices, open_copy.vertices);
  EXPECT_EQ(open.faces, open_copy.faces);

  try {
    mesh::tetrahedralize(test::intersecting_cubes());
    FAIL() << "no throw";
  } catch (const TopologyError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("self-intersect"), std::string::npos) << w;
    EXPECT_NE(w.find("intersecting faces:"), std::string::npos) << w;
    EXPECT_NE(w.find(" and "), std::string::npos) << w;
  }
  EXPECT_THROW(mesh::tetrahedralize(test::inverted_cube()), TopologyError);

  mesh::SurfaceMesh bad = test::unit_cube();
  bad.faces(3, 1) = 99;
  EXPECT_THROW(mesh::tetrahedralize(bad), InputError);
  bad = test::unit_cube();
  bad.vertices(2, 2) = std::nan("");
  EXPECT_THROW(mesh::tetrahedralize(bad), InputError);
}

TEST(TetrahedralizeTest, tetgen_failure_is_a_solver_error) {
  // A box 5 cm wide and 5e-11 m thick: closed, outward, no self-intersection, but thinner
  // than TetGen's relative tolerance, so TetGen cannot keep its faces.
  mesh::SurfaceMesh thin = test::unit_cube();
  thin.vertices = thin.vertices * Eigen::Vector3d(0.05, 0.05, 5e-11).asDiagonal();
  thin.name = "thin";
  try {
    mesh::tetrahedralize(thin);
    FAIL() << "no throw";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("thin: TetGen failed"), std::string::npos) << e.what();
  }
}

TEST(TetrahedralizeTest, rejects_options_out_of_range) {
  const mesh::SurfaceMesh cube = test::unit_cube();
  const mesh::SurfaceMesh copy = cube;
  mesh::TetrahedralizeOptions o;
  o.max_radius_edge_ratio = 1.0;
  EXPECT_THROW(mesh::tetrahedralize(cube, o), InputError);
  o = {};
  o.max_volume = -1;
  EXPECT_THROW(mesh::tetrahedralize(cube, o), InputError);
  o = {};
  o.min_dihedral_angle = 80;
  EXPECT_THROW(mesh::tetrahedralize(cube, o), InputError);
  o = {};
  o.max_steiner_points = -2;
  EXPECT_THROW(mesh::tetrahedralize(cube, o), InputError);
  o = {};
  o.max_volume = 1e-20;
  EXPECT_THROW(mesh::tetrahedralize(cube, o), InputError);
  EXPECT_EQ(cube.vertices, copy.vertices);
  EXPECT_EQ(cube.faces, copy.faces);
}

TEST(TetMeasuresTest, known_tet_volume_and_quality) {
  EXPECT_DOUBLE_EQ(mesh::tet_signed_volume({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}), 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(mesh::tet_signed_volume({0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}), -1.0 / 6.0);
  // Regular tet: dihedral acos(1/3) = 70.5288°, radius-edge ratio sqrt(6)/4.
  mesh::TetMesh t;
  t.vertices.resize(4, 3);
  t.vertices << 1, 1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1;
  t.tets.resize(1, 4);
  t.tets << 0, 1, 2, 3;
  if (mesh::tet_volumes(t)[0] < 0) {
    t.tets << 0, 1, 3, 2;
  }
  const mesh::TetMeshStats s = mesh::tet_mesh_stats(t);
  EXPECT_NEAR(s.min_dihedral_deg, std::acos(1.0 / 3.0) * 180 / kPi, 1e-9);
  EXPECT_NEAR(s.max_dihedral_deg, std::acos(1.0 / 3.0) * 180 / kPi, 1e-9);
  EXPECT_NEAR(s.max_radius_edge_ratio, std::sqrt(6.0) / 4.0, 1e-12);
  EXPECT_NEAR(s.volume_m3, std::pow(2 * std::sqrt(2.0), 3) / (6 * std::sqrt(2.0)), 1e-12);
}

TEST(TetMeasuresTest, uniform_scale_gives_j_s_cubed_and_rigid_motion_one) {
  const mesh::TetMesh t = mesh::tetrahedralize(test::icosphere(2, 0.02));
  const Eigen::VectorXd rest = mesh::tet_volumes(t);
  const double s = 1.3;
  const Eigen::Vector3d c(0.01, -0.02, 0.005);
  const Eigen::MatrixX3d scaled = (t.vertices * s).rowwise() + c.transpose();
  const Eigen::VectorXd j = mesh::volume_ratios(rest, scaled, t.tets);
  for (Eigen::Index i = 0; i < j.size(); ++i) {
    EXPECT_NEAR(j[i], s * s * s, 1e-10);
  }
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, -0.5).normalized()).toRotationMatrix();
  const Eigen::MatrixX3d moved = (t.vertices * r.transpose()).rowwise() + Eigen::RowVector3d(0.1, 0.2, -0.3);
  const Eigen::VectorXd jr = mesh::volume_ratios(rest, moved, t.tets);
  EXPECT_LE((jr.array() - 1.0).abs().maxCoeff(), 1e-12);
}

TEST(TetMeasuresTest, rejects_invalid_tet_meshes) {
  mesh::TetMesh t = mesh::tetrahedralize(test::unit_cube());
  const mesh::TetMesh good = t;
  t.tets(0, 1) = static_cast<int>(t.num_vertices());
  EXPECT_THROW(mesh::require_valid_tet_mesh(t), InputError);
  EXPECT_THROW(mesh::tet_volumes(t), InputError);
  t = good;
  std::swap(t.tets(0, 2), t.tets(0, 3));
  EXPECT_THROW(mesh::require_valid_tet_mesh(t), InputError);
  t = good;
  t.num_surface_vertices = t.num_vertices() + 1;
  EXPECT_THROW(mesh::require_valid_tet_mesh(t), InputError);
  t = good;
  t.vertices(0, 0) = std::nan("");
  EXPECT_THROW(mesh::require_valid_tet_mesh(t), InputError);
  EXPECT_THROW(mesh::volume_ratios(Eigen::VectorXd::Ones(2), good.vertices, good.tets), InputError);
}

// TetGen's own program on the same input (as .off, .smesh and .poly): same total volume.
std::string tetgen_program() {
  if (std::system("command -v tetgen > /dev/null 2>&1") != 0) {
    return {};
  }
  return "tetgen";
}

double read_tetgen_volume(const std::filesystem::path& node, const std::filesystem::path& ele,
                          const mesh::SurfaceMesh& input) {
  std::ifstream n(node), e(ele);
  EXPECT_TRUE(n && e) << node << " / " << ele;
  int np = 0, dim = 0, na = 0, nm = 0;
  n >> np >> dim >> na >> nm;
  std::vector<Eigen::Vector3d> p(static_cast<std::size_t>(np));
  for (int i = 0; i < np; ++i) {
    int id = 0;
    n >> id >> p[static_cast<std::size_t>(i)].x() >> p[static_cast<std::size_t>(i)].y() >> p[static_cast<std::size_t>(i)].z();
    for (int k = 0; k < na + nm; ++k) {
      double skip;
      n >> skip;
    }
  }
  // The program also keeps the input points first (boundary preserved, Y).
  for (Eigen::Index v = 0; v < input.num_vertices(); ++v) {
    EXPECT_NEAR((p[static_cast<std::size_t>(v)] - input.vertices.row(v).transpose()).norm(), 0.0, 1e-12);
  }
  int nt = 0, corners = 0, ea = 0;
  e >> nt >> corners >> ea;
  double total = 0.0;
  for (int i = 0; i < nt; ++i) {
    int id = 0, a = 0, b = 0, c = 0, d = 0;
    e >> id >> a >> b >> c >> d;
    for (int k = 4; k < corners + ea; ++k) {
      double skip;
      e >> skip;
    }
    total += std::abs(mesh::tet_signed_volume(p[static_cast<std::size_t>(a)], p[static_cast<std::size_t>(b)],
                                              p[static_cast<std::size_t>(c)], p[static_cast<std::size_t>(d)]));
  }
  return total;
}

TEST(TetrahedralizeTest, tetgen_program_gives_the_same_total_volume) {
  const std::string tetgen = tetgen_program();
  if (tetgen.empty()) {
    GTEST_SKIP() << "the 'tetgen' program is not installed (Debian package tetgen; "
                    "scripts/setup.sh installs it); skipping";
  }
  test::ScratchDir dir;
  // An ellipsoid in millimetres: the program works in the file's unit.
  mesh::SurfaceMesh s = test::icosphere(2, 1.0);
  s.vertices = s.vertices * Eigen::Vector3d(30, 20, 12).asDiagonal();
  const double ours = mesh::total_volume(mesh::tetrahedralize(s));

  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream f(dir / name);
    f << text;
  };
  std::ostringstream off, smesh, poly;
  off.precision(17);
  smesh.precision(17);
  poly.precision(17);
  off << "OFF\n" << s.num_vertices() << " " << s.num_faces() << " 0\n";
  smesh << s.num_vertices() << " 3 0 0\n";
  poly << s.num_vertices() << " 3 0 0\n";
  for (Eigen::Index v = 0; v < s.num_vertices(); ++v) {
    off << s.vertices(v, 0) << " " << s.vertices(v, 1) << " " << s.vertices(v, 2) << "\n";
    smesh << v << " " << s.vertices(v, 0) << " " << s.vertices(v, 1) << " " << s.vertices(v, 2) << "\n";
    poly << v << " " << s.vertices(v, 0) << " " << s.vertices(v, 1) << " " << s.vertices(v, 2) << "\n";
  }
  smesh << s.num_faces() << " 0\n";
  poly << s.num_faces() << " 0\n";
  for (Eigen::Index f = 0; f < s.num_faces(); ++f) {
    off << "3 " << s.faces(f, 0) << " " << s.faces(f, 1) << " " << s.faces(f, 2) << "\n";
    smesh << "3 " << s.faces(f, 0) << " " << s.faces(f, 1) << " " << s.faces(f, 2) << "\n";
    poly << "1\n3 " << s.faces(f, 0) << " " << s.faces(f, 1) << " " << s.faces(f, 2) << "\n";
  }
  smesh << "0\n0\n";
  poly << "0\n0\n";
  write("e_off.off", off.str());
  write("e_smesh.smesh", smesh.str());
  write("e_poly.poly", poly.str());
  for (const std::string stem : {"e_off", "e_smesh", "e_poly"}) {
    const std::string ext = stem == "e_off" ? ".off" : stem == "e_smesh" ? ".smesh" : ".poly";
    const std::string cmd = tetgen + " -pYQq2 " + (dir / (stem + ext)).string() + " > " +
                            (dir / (stem + ".log")).string() + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const double theirs = read_tetgen_volume(dir / (stem + ".1.node"), dir / (stem + ".1.ele"), s);
    EXPECT_NEAR(theirs / ours, 1.0, 1e-12) << stem;
    EXPECT_NEAR(theirs / mesh::signed_volume(s), 1.0, 1e-12) << stem;
  }
}

TEST(TetrahedralizeTest, artisynth_tongue) {
  ARTIMATE_REQUIRE_SHARED_DATA(data);
  mesh::SurfaceMesh tongue = mesh::read_mesh(data / "models/artisynth/badintongue.obj").mesh;
  tongue.name = "tongue";
  const mesh::TetMesh t = mesh::tetrahedralize(tongue);
  expect_valid_tets(tongue, t);
  EXPECT_NEAR(mesh::total_volume(t) / mesh::signed_volume(tongue), 1.0, 1e-12);
  const mesh::TetMeshStats st = mesh::tet_mesh_stats(t);
  EXPECT_EQ(st.num_tets, t.num_tets());
  EXPECT_GT(st.min_dihedral_deg, 0.0);
}

} // namespace
} // namespace artimate
