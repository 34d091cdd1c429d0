// The 33 edge features (thesis 4.3.1, SPEC 2): names and order, the signed dihedral angle on
// convex and concave right-angle edges, the side / ring sums and differences, boundary edges.
#include "meshseg/edge_features.h"
#include "meshseg/errors.h"
#include "procedural_meshes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace {

using namespace meshseg;

Mesh to_mesh(const test::TriangleMesh& m) { return Mesh::from_arrays(m.V, m.F); }

Eigen::Vector3d midpoint(const Mesh& mesh, int e) {
  return 0.5 * (mesh.positions().row(mesh.edges()(e, 0)) + mesh.positions().row(mesh.edges()(e, 1)))
                   .transpose();
}

TEST(EdgeFeatures, NamesAndOrder) {
  const auto& names = edge_feature_names();
  ASSERT_EQ(static_cast<int>(names.size()), kNumEdgeFeatures);
  EXPECT_EQ(names[0], "k1_side_sum");
  EXPECT_EQ(names[3], "k2_side_absdiff");
  EXPECT_EQ(names[15], "shape_diameter_side_absdiff");
  EXPECT_EQ(names[16], "k1_ring_sum");
  EXPECT_EQ(names[32], "dihedral_angle");
  EXPECT_EQ(criterion_names().size(), 8u);
}

TEST(EdgeFeatures, DihedralAngleConvexAndConcave) {
  // L-shaped prism of unit cells: the reflex edge runs along y at x = z = 1.
  const Mesh mesh = to_mesh(test::l_shape(1.0, 2));
  int concave = 0, convex = 0;
  for (int e = 0; e < mesh.num_edges(); ++e) {
    const double angle = signed_dihedral_angle(mesh, e) * 180.0 / M_PI;
    const Eigen::Vector3d m = midpoint(mesh, e);
    const bool on_reflex_edge = std::abs(m.x() - 1.0) < 1e-9 && std::abs(m.z() - 1.0) < 1e-9;
    if (on_reflex_edge) {
      EXPECT_NEAR(angle, -90.0, 1e-9) << "edge " << e;
      ++concave;
    } else if (std::abs(angle) > 1e-6) {
      EXPECT_NEAR(angle, 90.0, 1e-9) << "edge " << e;
      ++convex;
    }
  }
  EXPECT_EQ(concave, 2);  // one cell deep, two subdivisions
  EXPECT_GT(convex, 20);
}

TEST(EdgeFeatures, SideAndRingColumnsFollowTheCriteria) {
  const Mesh mesh = to_mesh(test::bumpy_sphere(1.0, 3, 0.2, 3.0));
  const EdgeFeatures f = edge_features(mesh);
  ASSERT_EQ(f.features.rows(), mesh.num_edges());
  ASSERT_EQ(f.features.cols(), kNumEdgeFeatures);
  ASSERT_EQ(f.vertex_criteria.rows(), mesh.num_vertices());
  const auto& F = mesh.faces();
  for (int e = 0; e < mesh.num_edges(); e += 37) {
    const auto [f0, f1] = mesh.edge_faces(e);
    const int a = mesh.edges()(e, 0), b = mesh.edges()(e, 1);
    auto third = [&](int face) {
      for (int k = 0; k < 3; ++k)
        if (F(face, k) != a && F(face, k) != b) return F(face, k);
      return -1;
    };
    const int c = third(f0), d = third(f1);
    for (int k = 0; k < kNumCriteria; ++k) {
      const double cc = f.vertex_criteria(c, k), cd = f.vertex_criteria(d, k);
      EXPECT_NEAR(f.features(e, 2 * k), cc + cd, 1e-12);
      EXPECT_NEAR(f.features(e, 2 * k + 1), std::abs(cc - cd), 1e-12);
      EXPECT_GE(f.features(e, 2 * kNumCriteria + 2 * k + 1), 0.0);
    }
    // Gaussian and mean criteria are products and means of k1, k2.
    EXPECT_NEAR(f.vertex_criteria(c, 2), f.vertex_criteria(c, 0) * f.vertex_criteria(c, 1), 1e-12);
    EXPECT_NEAR(f.vertex_criteria(c, 3), 0.5 * (f.vertex_criteria(c, 0) + f.vertex_criteria(c, 1)), 1e-12);
    EXPECT_LE(std::abs(f.vertex_criteria(c, 4)), 1.0);
  }
  for (const auto& [stage, seconds] : f.seconds) EXPECT_GE(seconds, 0.0) << stage;
}

TEST(EdgeFeatures, BoundaryEdgesAreDefined) {
  // An open tube: its rims are boundary edges with one face.
  const Mesh mesh = to_mesh(test::cylinder(0.5, 2.0, 24, 12, false));
  const EdgeFeatures f = edge_features(mesh);
  ASSERT_TRUE(f.features.allFinite());
  int boundary = 0;
  for (int e = 0; e < mesh.num_edges(); ++e) {
    if (!mesh.is_boundary_edge(e)) continue;
    ++boundary;
    EXPECT_EQ(f.features(e, kNumEdgeFeatures - 1), 0.0);
    for (int k = 0; k < kNumCriteria; ++k) EXPECT_EQ(f.features(e, 2 * k + 1), 0.0);
  }
  EXPECT_EQ(boundary, 48);
}

}  // namespace

// The stages visit vertices and faces in Mesh::spatial_vertex_order / spatial_face_order; the
// values must not depend on the input's numbering: renumbering the vertices and faces of a mesh
// renumbers its criteria and nothing else (round-off aside). The global curvature is left out:
// its centre net is chosen in input vertex order by design (global_curvature.cpp), so another
// numbering gives other centres and values within its interpolation error.
TEST(EdgeFeatures, CriteriaDoNotDependOnTheNumbering) {
  const test::TriangleMesh m = test::bumpy_sphere(1.0, 3, 0.15, 3.0);
  const int nv = static_cast<int>(m.V.rows()), nf = static_cast<int>(m.F.rows());
  std::vector<int> vperm(nv), fperm(nf);  // new index -> old index
  for (int i = 0; i < nv; ++i) vperm[i] = static_cast<int>((37LL * i + 11) % nv);
  for (int i = 0; i < nf; ++i) fperm[i] = nf - 1 - i;
  std::vector<int> vrank(nv);
  for (int i = 0; i < nv; ++i) vrank[vperm[i]] = i;
  ASSERT_EQ(std::set<int>(vperm.begin(), vperm.end()).size(), static_cast<size_t>(nv));
  MatrixX3d V2(nv, 3);
  MatrixX3i F2(nf, 3);
  for (int i = 0; i < nv; ++i) V2.row(i) = m.V.row(vperm[i]);
  for (int i = 0; i < nf; ++i)
    for (int k = 0; k < 3; ++k) F2(i, k) = vrank[m.F(fperm[i], k)];
  const EdgeFeatures a = edge_features(Mesh::from_arrays(m.V, m.F));
  const EdgeFeatures b = edge_features(Mesh::from_arrays(V2, F2));
  for (int v = 0; v < nv; ++v)
    for (int c = 0; c < kNumCriteria; ++c)
      if (criterion_names()[c] != "global_curvature") {
        EXPECT_NEAR(b.vertex_criteria(vrank[v], c), a.vertex_criteria(v, c),
                    1e-9 * (1.0 + std::abs(a.vertex_criteria(v, c))))
            << "vertex " << v << " criterion " << criterion_names()[c];
      }
}

namespace {

double mean_dihedral(const meshseg::test::TriangleMesh& m, double edge_radius) {
  FeatureOptions options;
  options.edge_radius = edge_radius;
  const EdgeFeatures f = edge_features(Mesh::from_arrays(m.V, m.F), options);
  return f.features.col(kNumEdgeFeatures - 1).mean();
}

}  // namespace

// On a sphere the angle between two faces is about edge length / radius: it falls 4 times from
// 2 to 4 subdivisions. The surface-unit angle (angle crossed per unit length) does not.
TEST(EdgeFeatures, EdgeRadiusMakesTheDihedralAngleResolutionFree) {
  const double coarse = mean_dihedral(test::icosphere(1.0, 2), 0.0);
  const double fine = mean_dihedral(test::icosphere(1.0, 4), 0.0);
  EXPECT_GT(coarse / fine, 3.0);
  const double coarse_r = mean_dihedral(test::icosphere(1.0, 2), 0.05);
  const double fine_r = mean_dihedral(test::icosphere(1.0, 4), 0.05);
  EXPECT_GT(coarse_r, 0.0);
  EXPECT_NEAR(fine_r / coarse_r, 1.0, 0.15);
}

// A cube edge subdivided keeps its angle pi/2 per unit length at any resolution (edges away from
// the corners), and flat faces give 0.
TEST(EdgeFeatures, EdgeRadiusCreaseAngleAndFlatFaces) {
  for (const int subdivisions : {4, 16}) {
    SCOPED_TRACE(subdivisions);
    const Mesh mesh = to_mesh(test::box(1.0, 1.0, 1.0, subdivisions));
    FeatureOptions options;
    options.edge_radius = 0.05;  // about 0.1 in the box's units
    const EdgeFeatures f = edge_features(mesh, options);
    int crease = 0;
    for (int e = 0; e < mesh.num_edges(); ++e) {
      const Eigen::Vector3d m = midpoint(mesh, e);
      const double angle = f.features(e, kNumEdgeFeatures - 1);
      const bool on_crease =
          std::abs(std::abs(m.y()) - 0.5) < 1e-9 && std::abs(std::abs(m.z()) - 0.5) < 1e-9;
      if (on_crease && std::abs(m.x()) < 0.2) {
        EXPECT_NEAR(angle, M_PI / 2, 0.02 * M_PI) << "edge " << e;
        ++crease;
      }
      const Eigen::Vector3d d = 0.5 - m.array().abs();  // distance to the faces' borders
      if (std::abs(m.x()) > 0.499 && d.y() > 0.3 && d.z() > 0.3) {
        EXPECT_NEAR(angle, 0.0, 1e-9);
      }
    }
    EXPECT_GT(crease, 0);
  }
}

// A radius far below the edge length gives the thesis' values; 0 gives the
// thesis features exactly; bad radii and posed frames with a radius are refused.
TEST(EdgeFeatures, EdgeRadiusLimitsAndErrors) {
  const Mesh mesh = to_mesh(test::bumpy_sphere(1.0, 3, 0.2, 3.0));
  const EdgeFeatures thesis = edge_features(mesh);
  FeatureOptions zero;
  zero.edge_radius = 0.0;
  EXPECT_EQ(edge_features(mesh, zero).features, thesis.features);
  FeatureOptions tiny;
  tiny.edge_radius = 1e-7;
  const EdgeFeatures small = edge_features(mesh, tiny);
  for (int k = 0; k < kNumEdgeFeatures; ++k)
    EXPECT_LT((small.features.col(k) - thesis.features.col(k)).cwiseAbs().maxCoeff(),
              1e-9 * (1.0 + thesis.features.col(k).cwiseAbs().maxCoeff()))
        << edge_feature_names()[k];
  for (const double bad : {-0.01, std::nan(""), double(INFINITY)}) {
    FeatureOptions options;
    options.edge_radius = bad;
    EXPECT_THROW(edge_features(mesh, options), InvalidInput);
  }
  FeatureOptions radius;
  radius.edge_radius = 0.02;
  EXPECT_THROW(edge_features_posed(mesh, thesis.vertex_criteria, radius), InvalidInput);
  EXPECT_THROW(vertex_criteria_posed(mesh, thesis.vertex_criteria, radius), InvalidInput);
}
