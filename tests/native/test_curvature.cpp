// Principal curvatures (curvature.h) on shapes with known curvature, plus the procedural
// meshes the tests are built from.

#include "meshseg/curvature.h"

#include "meshseg/errors.h"
#include "../../native/src/ldlt3.h"  // private: the face fit's 3 by 3 solve
#include "procedural_meshes.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <cmath>
#include <cstring>
#include <functional>
#include <random>

namespace meshseg {
namespace {

namespace pm = meshseg::test;

Mesh to_mesh(const pm::TriangleMesh& m) { return Mesh::from_arrays(m.V, m.F); }

/// Curvatures in the input's units (the function returns those of the normalised mesh).
struct InputUnitCurvatures {
  VectorXd k1, k2;
};
InputUnitCurvatures input_units(const Mesh& mesh, const PrincipalCurvatures& c) {
  return {c.k1 / mesh.scale(), c.k2 / mesh.scale()};
}

void expect_all_finite(const PrincipalCurvatures& c) {
  EXPECT_TRUE(c.k1.allFinite());
  EXPECT_TRUE(c.k2.allFinite());
  EXPECT_TRUE(c.dir1.allFinite());
  EXPECT_TRUE(c.dir2.allFinite());
}

// --- procedural meshes ---------------------------------------------------------------------

TEST(ProceduralMeshes, ClosedMeshesAreOutwardOrientedManifolds) {
  const double pi = std::acos(-1.0);
  struct Case {
    const char* name;
    pm::TriangleMesh mesh;
    double volume;
    double volume_tolerance;
  };
  const Case cases[] = {
      {"icosphere", pm::icosphere(2.0, 4), 4.0 / 3.0 * pi * 8.0, 0.01},
      {"uv_sphere", pm::uv_sphere(2.0, 64, 32), 4.0 / 3.0 * pi * 8.0, 0.01},
      {"cylinder", pm::cylinder(1.0, 3.0, 64, 8, true), pi * 3.0, 0.01},
      {"cylinder_cap_rings", pm::cylinder(1.0, 3.0, 64, 8, true, 4), pi * 3.0, 0.01},
      {"torus", pm::torus(3.0, 1.0, 96, 48), 2.0 * pi * pi * 3.0, 0.01},
      {"box", pm::box(1.0, 2.0, 3.0, 4), 6.0, 1e-12},
      {"l_shape", pm::l_shape(1.0, 3, 2), 6.0, 1e-12},
      {"two_boxes_joined", pm::two_boxes_joined(1.0, 2), 10.0, 1e-12},
      {"bumpy_sphere", pm::bumpy_sphere(1.0, 3, 0.1, 3.0), 4.0 / 3.0 * pi, 0.05},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const Mesh mesh = to_mesh(c.mesh);
    for (int e = 0; e < mesh.num_edges(); ++e) ASSERT_FALSE(mesh.is_boundary_edge(e));
    // Euler characteristic of a sphere (2) or a torus (0).
    const int euler = mesh.num_vertices() - mesh.num_edges() + mesh.num_faces();
    EXPECT_EQ(euler, std::string(c.name) == "torus" ? 0 : 2);
    EXPECT_NEAR(pm::signed_volume(c.mesh), c.volume, c.volume_tolerance * c.volume);
  }
  const Mesh tube = to_mesh(pm::cylinder(1.0, 3.0, 32, 4, false));
  int boundary_edges = 0;
  for (int e = 0; e < tube.num_edges(); ++e) boundary_edges += tube.is_boundary_edge(e);
  EXPECT_EQ(boundary_edges, 2 * 32);
}

// --- analytic shapes -----------------------------------------------------------------------

TEST(PrincipalCurvatures, SphereIsUmbilicWithCurvatureOneOverRadius) {
  const double radius = 2.5;
  const Mesh mesh = to_mesh(pm::icosphere(radius, 5));  // 10242 vertices
  const PrincipalCurvatures c = principal_curvatures(mesh);
  const InputUnitCurvatures k = input_units(mesh, c);
  double worst = 0.0;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    EXPECT_GE(c.k1(v), c.k2(v));
    worst = std::max({worst, std::abs(k.k1(v) * radius - 1.0), std::abs(k.k2(v) * radius - 1.0)});
  }
  // Max's vertex normals are exact on a sphere and the fit is then exact too (measured 1e-13).
  EXPECT_LT(worst, 1e-9) << "worst relative error of k1, k2 vs 1/r";
}

TEST(PrincipalCurvatures, UvSphereWithinFivePercent) {
  const double radius = 1.0;
  const Mesh mesh = to_mesh(pm::uv_sphere(radius, 128, 64));
  const InputUnitCurvatures k = input_units(mesh, principal_curvatures(mesh));
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    ASSERT_NEAR(k.k1(v) * radius, 1.0, 0.05) << "vertex " << v;
    ASSERT_NEAR(k.k2(v) * radius, 1.0, 0.05) << "vertex " << v;
  }
}

TEST(PrincipalCurvatures, CylinderHasOneOverRadiusAroundAndZeroAlong) {
  const double radius = 1.0, height = 4.0;
  for (const bool capped : {true, false}) {
    SCOPED_TRACE(capped ? "capped cylinder" : "open tube");
    const Mesh mesh = to_mesh(pm::cylinder(radius, height, 128, 64, capped));
    const PrincipalCurvatures c = principal_curvatures(mesh);
    const InputUnitCurvatures k = input_units(mesh, c);
    int checked = 0;
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      const Eigen::Vector3d p = mesh.positions().row(v);
      // Away from the rims (two rings of one-ring smoothing plus the rim ring itself).
      if (std::abs(p.z()) > 0.5 * height - 0.5) continue;
      if (std::hypot(p.x(), p.y()) < 0.99 * radius) continue;  // cap vertices
      ++checked;
      ASSERT_NEAR(k.k1(v) * radius, 1.0, 0.02) << "vertex " << v;
      ASSERT_NEAR(k.k2(v) * radius, 0.0, 0.02) << "vertex " << v;
      // k2 runs along the axis, k1 around it.
      ASSERT_GT(std::abs(c.dir2(v, 2)), 0.999) << "vertex " << v;
      ASSERT_LT(std::abs(c.dir1(v, 2)), 0.05) << "vertex " << v;
    }
    EXPECT_GT(checked, 128 * 40);
  }
}

TEST(PrincipalCurvatures, TorusMatchesAnalyticCurvaturesAndSignPattern) {
  const double major = 3.0, minor = 1.0;
  const int nu = 192, nv = 96;
  const Mesh mesh = to_mesh(pm::torus(major, minor, nu, nv));
  const PrincipalCurvatures c = principal_curvatures(mesh);
  const InputUnitCurvatures k = input_units(mesh, c);
  int outer = 0, inner = 0;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const int v = i * nv + j;
      const double angle = 2.0 * std::acos(-1.0) * j / nv;  // around the tube, 0 = outer equator
      // Around the tube 1/r; along it cos(v) / (R + r cos(v)), which is never above 1/r here.
      const double around = 1.0 / minor;
      const double along = std::cos(angle) / (major + minor * std::cos(angle));
      ASSERT_NEAR(k.k1(v), around, 0.02 * around) << "vertex " << v;
      ASSERT_NEAR(k.k2(v), along, 0.02 * around) << "vertex " << v;
      const double gaussian = k.k1(v) * k.k2(v);
      if (std::cos(angle) > 0.2) {
        EXPECT_GT(gaussian, 0.0);
        ++outer;
      } else if (std::cos(angle) < -0.2) {
        EXPECT_LT(gaussian, 0.0);
        ++inner;
      }
      // Directions: unit, orthogonal, tangent.
      const Eigen::Vector3d d1 = c.dir1.row(v), d2 = c.dir2.row(v), n = mesh.vertex_normals().row(v);
      ASSERT_NEAR(d1.norm(), 1.0, 1e-9);
      ASSERT_NEAR(d2.norm(), 1.0, 1e-9);
      ASSERT_NEAR(d1.dot(d2), 0.0, 1e-9);
      ASSERT_NEAR(d1.dot(n), 0.0, 1e-9);
    }
  EXPECT_GT(outer, 0);
  EXPECT_GT(inner, 0);
}

// --- creases -------------------------------------------------------------------------------

TEST(PrincipalCurvatures, ConvexCubeEdgeHasPositiveK1AndFlatFacesZero) {
  const Mesh mesh = to_mesh(pm::box(1.0, 1.0, 1.0, 8));
  const PrincipalCurvatures c = principal_curvatures(mesh);
  int edge_vertices = 0;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const Eigen::Vector3d p = mesh.positions().row(v);
    int on_side = 0;
    for (int a = 0; a < 3; ++a) on_side += std::abs(std::abs(p(a)) - 0.5) < 1e-9;
    if (on_side == 2) {  // interior of a cube edge
      ++edge_vertices;
      EXPECT_GT(c.k1(v), 1.0) << "vertex " << v;
      EXPECT_GT(c.k1(v), std::abs(c.k2(v))) << "vertex " << v;
      // Three rings from the corners (which are curved both ways) the edge is a cylinder-like
      // crease: curved across, straight along.
      double along = 0.0;
      for (int a = 0; a < 3; ++a)
        if (std::abs(std::abs(p(a)) - 0.5) > 1e-9) along = std::abs(p(a));
      if (along < 0.2) {
        EXPECT_GT(c.k1(v), 5.0 * std::abs(c.k2(v))) << "vertex " << v;
      }
    }
    // Two rings away from every edge the faces are flat.
    int near_side = 0;
    for (int a = 0; a < 3; ++a) near_side += std::abs(std::abs(p(a)) - 0.5) < 0.26;
    if (on_side == 1 && near_side == 1) {
      EXPECT_NEAR(c.k1(v), 0.0, 1e-9) << "vertex " << v;
      EXPECT_NEAR(c.k2(v), 0.0, 1e-9) << "vertex " << v;
    }
  }
  EXPECT_EQ(edge_vertices, 12 * 7);
}

TEST(PrincipalCurvatures, ConcaveCreaseOfLShapeHasNegativeK2) {
  // Three cells deep, so the middle cell's stretch of the reflex edge is far from its ends,
  // where it meets convex edges in saddle-like corners.
  const int subdivisions = 8, depth_cells = 3;
  const Mesh mesh = to_mesh(pm::l_shape(1.0, subdivisions, depth_cells));
  const PrincipalCurvatures c = principal_curvatures(mesh);
  int reflex = 0, convex = 0;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const Eigen::Vector3d p = mesh.positions().row(v);
    const bool inside_y = p.y() > 1e-9 && p.y() < depth_cells - 1e-9;
    const bool middle_y = p.y() > 1.0 - 1e-9 && p.y() < 2.0 + 1e-9;
    if (!inside_y) continue;
    if (std::abs(p.x() - 1.0) < 1e-9 && std::abs(p.z() - 1.0) < 1e-9) {  // the reflex edge
      ++reflex;
      EXPECT_LT(c.k2(v), -1.0) << "vertex " << v;
      if (middle_y) {
        EXPECT_GT(-c.k2(v), 5.0 * std::abs(c.k1(v))) << "vertex " << v;
      }
    }
    if (std::abs(p.x() - 2.0) < 1e-9 && std::abs(p.z()) < 1e-9) {  // a convex edge
      ++convex;
      EXPECT_GT(c.k1(v), 1.0) << "vertex " << v;
      if (middle_y) {
        EXPECT_GT(c.k1(v), 5.0 * std::abs(c.k2(v))) << "vertex " << v;
      }
    }
  }
  EXPECT_EQ(reflex, depth_cells * subdivisions - 1);
  EXPECT_EQ(convex, depth_cells * subdivisions - 1);
}

TEST(PrincipalCurvatures, ConcaveJunctionOfTwoBoxesHasNegativeK2) {
  const int subdivisions = 4;
  const Mesh mesh = to_mesh(pm::two_boxes_joined(1.0, subdivisions));
  const PrincipalCurvatures c = principal_curvatures(mesh);
  int junction = 0;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const Eigen::Vector3d p = mesh.positions().row(v);
    if (std::abs(p.z() - 1.0) > 1e-9) continue;
    const bool on_x_edge = std::abs(std::abs(p.x() - 1.5) - 0.5) < 1e-9 && std::abs(p.y() - 1.5) < 0.5 - 1e-9;
    const bool on_y_edge = std::abs(std::abs(p.y() - 1.5) - 0.5) < 1e-9 && std::abs(p.x() - 1.5) < 0.5 - 1e-9;
    if (!on_x_edge && !on_y_edge) continue;
    ++junction;
    EXPECT_LT(c.k2(v), -1.0) << "vertex " << v;
  }
  EXPECT_EQ(junction, 4 * (subdivisions - 1));
}

// --- invariance ----------------------------------------------------------------------------

TEST(PrincipalCurvatures, InvariantUnderScaleTranslationAndRotation) {
  const pm::TriangleMesh shape = pm::torus(3.0, 1.0, 64, 32);
  const Mesh reference = to_mesh(shape);
  const PrincipalCurvatures c0 = principal_curvatures(reference);
  const double scale_of_k = c0.k1.cwiseAbs().maxCoeff();

  // Uniform scale and translation leave the normalised mesh, hence its curvatures, unchanged.
  const Mesh scaled = to_mesh(pm::transformed(shape, 10.0, Eigen::Matrix3d::Identity(), {5, -7, 2}));
  const PrincipalCurvatures c1 = principal_curvatures(scaled);
  EXPECT_LT((c1.k1 - c0.k1).cwiseAbs().maxCoeff(), 1e-6 * scale_of_k);
  EXPECT_LT((c1.k2 - c0.k2).cwiseAbs().maxCoeff(), 1e-6 * scale_of_k);

  // Mesh::scale() does not change under rotation, so the normalised curvatures are invariant
  // to a general rigid motion plus uniform scale too.
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, -0.5).normalized()).toRotationMatrix();
  const Mesh rotated = to_mesh(pm::transformed(shape, 10.0, rotation, {1, 2, 3}));
  const PrincipalCurvatures c2 = principal_curvatures(rotated);
  EXPECT_LT((c2.k1 - c0.k1).cwiseAbs().maxCoeff(), 1e-6 * scale_of_k);
  EXPECT_LT((c2.k2 - c0.k2).cwiseAbs().maxCoeff(), 1e-6 * scale_of_k);
  // Directions rotate with the mesh (up to sign); the torus has no umbilics.
  for (int v = 0; v < reference.num_vertices(); ++v) {
    const Eigen::Vector3d d0 = rotation * c0.dir1.row(v).transpose();
    const Eigen::Vector3d d2 = c2.dir1.row(v).transpose();
    ASSERT_GT(std::abs(d0.dot(d2)), 1.0 - 1e-6) << "vertex " << v;
  }
}

// --- special inputs ------------------------------------------------------------------------

TEST(PrincipalCurvatures, OpenAndMultiComponentMeshesGiveFiniteLocalValues) {
  // Open tube: finite everywhere, including the rims.
  const Mesh tube = to_mesh(pm::cylinder(1.0, 2.0, 48, 12, false));
  expect_all_finite(principal_curvatures(tube));

  // Two components: each keeps the curvature (in input units) it has on its own, because the
  // estimate only looks at rings of neighbours.
  const pm::TriangleMesh sphere = pm::icosphere(0.5, 3);
  const pm::TriangleMesh ring = pm::translated(pm::torus(3.0, 1.0, 48, 24), {10, 0, 0});
  const Mesh both = to_mesh(pm::merged(sphere, ring));
  const Mesh sphere_alone = to_mesh(sphere), ring_alone = to_mesh(ring);
  const InputUnitCurvatures kb = input_units(both, principal_curvatures(both));
  const InputUnitCurvatures ks = input_units(sphere_alone, principal_curvatures(sphere_alone));
  const InputUnitCurvatures kr = input_units(ring_alone, principal_curvatures(ring_alone));
  const int ns = sphere_alone.num_vertices();
  for (int v = 0; v < ns; ++v) ASSERT_NEAR(kb.k1(v), ks.k1(v), 1e-9 * std::abs(ks.k1(v)));
  for (int v = 0; v < ring_alone.num_vertices(); ++v)
    ASSERT_NEAR(kb.k2(ns + v), kr.k2(v), 1e-9);
}

TEST(PrincipalCurvatures, FlatOpenGridHasZeroCurvature) {
  // A single open 6 by 6 grid in the plane z = 0.
  const int n = 6;
  pm::TriangleMesh grid;
  grid.V.resize((n + 1) * (n + 1), 3);
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) grid.V.row(i * (n + 1) + j) << i, j, 0.0;
  grid.F.resize(2 * n * n, 3);
  int f = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j, b = a + n + 1;
      grid.F.row(f++) << a, b, b + 1;
      grid.F.row(f++) << a, b + 1, a + 1;
    }
  const PrincipalCurvatures c = principal_curvatures(to_mesh(grid));
  expect_all_finite(c);
  EXPECT_LT(c.k1.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(c.k2.cwiseAbs().maxCoeff(), 1e-12);
}

TEST(PrincipalCurvatures, IsolatedVertexGetsZeroAndDegenerateFaceContributesNothing) {
  // Two triangles of a unit square's half plus a zero-area face along its bottom edge and an
  // unreferenced vertex.
  pm::TriangleMesh m;
  m.V.resize(5, 3);
  m.V << 0, 0, 0,  // a
      1, 0, 0,     // b (on the segment a-c)
      2, 0, 0,     // c
      1, 1, 0,     // d
      7, 7, 7;     // isolated
  m.F.resize(3, 3);
  m.F << 0, 1, 3,  //
      1, 2, 3,     //
      0, 2, 1;     // collinear: zero area
  const Mesh mesh = to_mesh(m);
  const PrincipalCurvatures c = principal_curvatures(mesh);
  expect_all_finite(c);
  EXPECT_EQ(c.k1(4), 0.0);
  EXPECT_EQ(c.k2(4), 0.0);
  EXPECT_EQ(c.dir1.row(4).norm(), 0.0);
  EXPECT_EQ(c.dir2.row(4).norm(), 0.0);
  EXPECT_LT(c.k1.cwiseAbs().maxCoeff(), 1e-12);  // planar
}

TEST(PrincipalCurvatures, SmoothingRingsOption) {
  const double radius = 1.0;
  const Mesh mesh = to_mesh(pm::icosphere(radius, 4));
  for (const int rings : {0, 1, 2, 3}) {
    SCOPED_TRACE(rings);
    CurvatureOptions options;
    options.smoothing_rings = rings;
    const InputUnitCurvatures k = input_units(mesh, principal_curvatures(mesh, options));
    EXPECT_LT((k.k1.array() * radius - 1.0).abs().maxCoeff(), 0.02);
    EXPECT_LT((k.k2.array() * radius - 1.0).abs().maxCoeff(), 0.02);
  }
  CurvatureOptions bad;
  bad.smoothing_rings = -1;
  EXPECT_THROW(principal_curvatures(mesh, bad), InvalidInput);
}

// A cube edge's curvature concentrates in a band one edge wide, so over a fixed number of rings
// its k1 grows with the resolution; averaged over a fixed surface radius it does not.
TEST(PrincipalCurvatures, SmoothingRadiusKeepsACreaseAtAnyResolution) {
  const auto crease_k1 = [](int subdivisions, double radius) {
    const Mesh mesh = to_mesh(pm::box(1.0, 1.0, 1.0, subdivisions));
    CurvatureOptions options;
    options.smoothing_radius = radius;
    const PrincipalCurvatures k = principal_curvatures(mesh, options);
    Eigen::Index v;
    (mesh.positions().rowwise() - Eigen::RowVector3d(0.0, -0.5, -0.5)).rowwise().squaredNorm()
        .minCoeff(&v);
    return k.k1(v);
  };
  const double rings_ratio = crease_k1(32, 0.0) / crease_k1(8, 0.0);
  const double radius_ratio = crease_k1(32, 0.1) / crease_k1(8, 0.1);
  EXPECT_GT(rings_ratio, 3.0);
  EXPECT_GT(radius_ratio, 0.6);
  EXPECT_LT(radius_ratio, 1.6);
  // A radius below the edge length leaves the rings' values unchanged.
  EXPECT_DOUBLE_EQ(crease_k1(8, 1e-6), crease_k1(8, 0.0));
  const Mesh mesh = to_mesh(pm::icosphere(1.0, 3));
  for (const double bad : {-0.1, std::nan("")}) {
    CurvatureOptions options;
    options.smoothing_radius = bad;
    EXPECT_THROW(principal_curvatures(mesh, options), InvalidInput);
  }
}

TEST(PrincipalCurvatures, AWorkspaceReusedAcrossMeshesGivesTheFreshValues) {
  // The buffers of a larger mesh, then a mesh with an isolated vertex and a zero-area face
  // (vertices whose stale values from the larger mesh must not leak in), then the first again.
  pm::TriangleMesh flat;  // vertices 4 to 6 have only a zero-area face: no estimate
  flat.V.resize(7, 3);
  flat.V << 0, 0, 0, 1, 0, 0, 2, 0, 0, 1, 1, 0, 3, 0, 0, 4, 0, 0, 5, 0, 0;
  flat.F.resize(4, 3);
  flat.F << 0, 1, 3, 1, 2, 3, 0, 2, 1, 4, 5, 6;
  const Mesh meshes[] = {to_mesh(pm::bumpy_sphere(1.0, 3, 0.1, 3.0)), to_mesh(flat),
                         to_mesh(pm::torus(3.0, 1.0, 24, 12)),
                         to_mesh(pm::bumpy_sphere(1.0, 3, 0.1, 3.0))};
  for (const int rings : {0, 1, 2}) {
    SCOPED_TRACE(rings);
    CurvatureOptions options;
    options.smoothing_rings = rings;
    CurvatureWorkspace workspace;
    for (const Mesh& mesh : meshes) {
      const PrincipalCurvatures fresh = principal_curvatures(mesh, options);
      const PrincipalCurvatures& reused = principal_curvature_values(mesh, options, workspace);
      ASSERT_EQ(reused.k1.size(), mesh.num_vertices());
      EXPECT_EQ(reused.k1, fresh.k1);  // bit for bit
      EXPECT_EQ(reused.k2, fresh.k2);
      EXPECT_EQ(reused.dir1.size(), 0);
      if (mesh.num_vertices() == 7) {
        EXPECT_EQ(reused.k1.tail(3).cwiseAbs().maxCoeff(), 0.0);
      }
    }
  }
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

/// Ldlt3 against Eigen::LDLT on `w`: info, the factors, the solve, bit for bit.
void expect_ldlt3_is_eigens(const Eigen::Matrix3d& w, const Eigen::Vector3d& b) {
  const Eigen::LDLT<Eigen::Matrix3d> eigen(w);
  const detail::Ldlt3 ours(w);
  ASSERT_EQ(ours.ok(), eigen.info() == Eigen::Success) << w;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(same_bits(ours.d(i), eigen.vectorD()(i))) << w << "\nd " << i;
    for (int j = 0; j < i; ++j)
      ASSERT_TRUE(same_bits(ours.factor(i, j), eigen.matrixLDLT()(i, j))) << w << "\n" << i << j;
  }
  if (!ours.ok()) return;
  const Eigen::Vector3d x = eigen.solve(b), y = ours.solve(b);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(same_bits(x(i), y(i))) << w << "\nb " << b.transpose();
}

TEST(FaceFitSolve, Ldlt3IsEigensLdltBitForBit) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::uniform_int_distribution<int> pick(0, 5);
  const auto entry = [&] {
    // Some exact zeros, ties and magnitudes far apart: every pivot order and branch.
    switch (pick(rng)) {
      case 0: return 0.0;
      case 1: return 1.0;
      case 2: return uniform(rng) * 1e-20;
      case 3: return uniform(rng) * 1e12;
      default: return uniform(rng);
    }
  };
  for (int trial = 0; trial < 200000; ++trial) {
    Eigen::Matrix3d w;
    const Eigen::Vector3d b(uniform(rng), uniform(rng), entry());
    if (trial % 2 == 0) {
      // The face fit's normal matrix [[a, c, 0], [c, a + e, c], [0, c, e]] of three edges.
      double a = 0.0, c = 0.0, e = 0.0;
      const double squash = trial % 3 == 0 ? 1e-9 : 1.0;  // slivers: e << a
      for (int j = 0; j < 3; ++j) {
        const double u = uniform(rng), v = squash * uniform(rng);
        a += u * u;
        c += u * v;
        e += v * v;
      }
      w << a, c, 0.0, c, a + e, c, 0.0, c, e;
    } else {
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j <= i; ++j) w(i, j) = w(j, i) = entry();
    }
    expect_ldlt3_is_eigens(w, b);
    if (HasFatalFailure()) return;
  }
  expect_ldlt3_is_eigens(Eigen::Matrix3d::Zero(), Eigen::Vector3d(1.0, 2.0, 3.0));
  expect_ldlt3_is_eigens(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1.0, 2.0, 3.0));
}

TEST(PrincipalCurvatures, InwardOrientationFlipsTheSign) {
  const Mesh outward = to_mesh(pm::icosphere(1.0, 3));
  const Mesh inward = to_mesh(pm::flipped(pm::icosphere(1.0, 3)));
  const PrincipalCurvatures co = principal_curvatures(outward), ci = principal_curvatures(inward);
  EXPECT_GT(co.k2.minCoeff(), 0.0);
  EXPECT_LT(ci.k1.maxCoeff(), 0.0);
}

}  // namespace
}  // namespace meshseg
