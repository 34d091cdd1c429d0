// WindingNumberTree: the same winding numbers as the sum over the faces (up to rounding), on
// closed, open and merged meshes, at points inside, outside, near the surface and far away.
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "meshseg/winding_number.h"
#include "procedural_meshes.h"

namespace {

using namespace meshseg;

/// The winding number as the plain sum over the faces (winding_numbers() of fewer than 8
/// points), one point at a time.
double face_sum(const Mesh& mesh, const Eigen::Vector3d& p) {
  MatrixX3d one(1, 3);
  one.row(0) = p.transpose();
  return winding_numbers(mesh, one)(0);
}

void expect_tree_equals_face_sum(const test::TriangleMesh& m, int num_points, unsigned seed) {
  const Mesh mesh = Mesh::from_arrays(m.V, m.F);
  const WindingNumberTree tree(mesh);
  const Eigen::Vector3d lo = m.V.colwise().minCoeff(), hi = m.V.colwise().maxCoeff();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.2, 1.2);
  std::uniform_int_distribution<int> vertex(0, static_cast<int>(m.V.rows()) - 1);
  std::normal_distribution<double> jitter(0.0, 1e-3 * (hi - lo).norm());
  MatrixX3d points(num_points, 3);
  for (int i = 0; i < num_points; ++i) {
    Eigen::Vector3d p;
    if (i % 3 == 0) {  // near the surface
      p = m.V.row(vertex(rng)).transpose() + Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng));
    } else {  // in and around the bounding box
      for (int c = 0; c < 3; ++c) p(c) = lo(c) + u(rng) * (hi(c) - lo(c));
    }
    points.row(i) = p.transpose();
  }
  points.row(0) = (3.0 * hi - 2.0 * lo).transpose();  // far outside
  const VectorXd batch = winding_numbers(mesh, points);  // through a tree (>= 8 points)
  const auto outside = outside_mesh(mesh, points);
  ASSERT_EQ(outside.size(), num_points);
  EXPECT_TRUE(outside(0));
  for (int i = 0; i < num_points; ++i) {
    const Eigen::Vector3d p = points.row(i).transpose();
    const double exact = face_sum(mesh, p);
    EXPECT_NEAR(tree(p), exact, 1e-10) << "point " << i;
    EXPECT_NEAR(batch(i), exact, 1e-10) << "point " << i;
    EXPECT_EQ(tree.inside(p), inside_mesh(mesh, p)) << "point " << i;
    EXPECT_EQ(outside(i), !inside_mesh(mesh, p)) << "point " << i;
  }
}

TEST(WindingNumberTree, EqualsTheSumOverTheFacesOnAClosedMesh) {
  expect_tree_equals_face_sum(test::icosphere(1.0, 4), 300, 1);  // 5,120 faces
  expect_tree_equals_face_sum(test::torus(2.0, 0.5, 48, 24), 300, 2);
}

TEST(WindingNumberTree, EqualsTheSumOverTheFacesOnOpenAndFlippedMeshes) {
  // An open tube (values between 0 and 1 near its ends) and two overlapping closed parts, one
  // turned inwards (values -1, 0 and 1).
  expect_tree_equals_face_sum(test::cylinder(0.5, 4.0, 64, 32, false), 300, 3);
  expect_tree_equals_face_sum(
      test::merged(test::icosphere(1.0, 3), test::flipped(test::translated(
                                                 test::icosphere(0.8, 3), {0.9, 0.0, 0.0}))),
      300, 4);
}

TEST(WindingNumberTree, EmptyAndSmallMeshes) {
  const auto tet_like = test::icosphere(1.0, 0);  // 20 faces: two leaves
  const Mesh mesh = Mesh::from_arrays(tet_like.V, tet_like.F);
  const WindingNumberTree tree(mesh);
  EXPECT_NEAR(tree(Eigen::Vector3d::Zero()), 1.0, 1e-12);
  EXPECT_NEAR(tree(Eigen::Vector3d(5.0, 0.0, 0.0)), 0.0, 1e-12);
  EXPECT_TRUE(tree.inside(Eigen::Vector3d(0.1, 0.2, 0.0)));
}

TEST(WindingNumberTree, SharedWhileHeldForTheSamePositionsAndFaces) {
  const auto sphere = test::icosphere(1.0, 3);
  const Mesh mesh = Mesh::from_arrays(sphere.V, sphere.F);
  const Mesh copy = Mesh::from_arrays(sphere.V, sphere.F);  // another Mesh, the same arrays
  const auto moved_arrays = test::translated(sphere, {0.5, 0.0, 0.0});
  const Mesh moved = Mesh::from_arrays(moved_arrays.V, moved_arrays.F);
  std::weak_ptr<const WindingNumberTree> released;
  {
    const auto held = shared_winding_number_tree(mesh);
    EXPECT_TRUE(held->built_from(mesh));
    EXPECT_EQ(shared_winding_number_tree(copy), held);  // compared by value
    const auto other = shared_winding_number_tree(moved);  // other positions: its own tree
    EXPECT_NE(other, held);
    EXPECT_TRUE(other->built_from(moved));
    EXPECT_FALSE(other->built_from(mesh));
    EXPECT_NEAR((*other)(Eigen::Vector3d(1.3, 0.0, 0.0)), 1.0, 1e-10);
    EXPECT_NEAR((*held)(Eigen::Vector3d(1.3, 0.0, 0.0)), 0.0, 1e-10);
    released = held;
  }
  EXPECT_TRUE(released.expired());  // nobody holds it: not kept
  const auto fresh = shared_winding_number_tree(mesh);
  EXPECT_TRUE(fresh->built_from(mesh));
  EXPECT_NEAR((*fresh)(Eigen::Vector3d::Zero()), 1.0, 1e-10);
}

}  // namespace
