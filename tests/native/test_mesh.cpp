// Mesh validation (SPEC 1) and file input: every bad input gives an InvalidInput naming what
// is wrong, and valid but awkward input (holes, several components) is accepted.
#include "meshseg/errors.h"
#include "meshseg/mesh.h"
#include "meshseg/mesh_io.h"

#include "expect_invalid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

namespace {

using meshseg::InvalidInput;
using meshseg::Mesh;
using meshseg::MatrixX3d;
using meshseg::MatrixX3i;

MatrixX3d tetrahedron_vertices() {
  MatrixX3d V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  return V;
}

MatrixX3i tetrahedron_faces() {
  MatrixX3i F(4, 3);
  F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  return F;
}

/// Expects Mesh::from_arrays to throw InvalidInput whose message contains `needle`.
void expect_invalid(const MatrixX3d& V, const MatrixX3i& F, const std::string& needle) {
  try {
    Mesh::from_arrays(V, F);
    FAIL() << "no error, expected one mentioning '" << needle << "'";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Mesh, TetrahedronIsValidAndOutward) {
  const Mesh mesh = Mesh::from_arrays(tetrahedron_vertices(), tetrahedron_faces());
  EXPECT_EQ(mesh.num_vertices(), 4);
  EXPECT_EQ(mesh.num_faces(), 4);
  EXPECT_EQ(mesh.num_edges(), 6);
  EXPECT_NEAR(mesh.bbox_diagonal(), std::sqrt(3.0), 1e-12);
  // Outward normals: each face normal points away from the centroid.
  const Eigen::RowVector3d centroid = mesh.normalized_positions().colwise().mean();
  for (int f = 0; f < 4; ++f) {
    const Eigen::RowVector3d p = mesh.normalized_positions().row(mesh.faces()(f, 0));
    EXPECT_GT(mesh.face_normals().row(f).dot(p - centroid), 0.0) << "face " << f;
  }
  for (int e = 0; e < mesh.num_edges(); ++e) {
    EXPECT_LT(mesh.edges()(e, 0), mesh.edges()(e, 1));
    EXPECT_FALSE(mesh.is_boundary_edge(e));
  }
  // Normalised: centred on the area centroid, and the scale does not change under rotation.
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.9, Eigen::Vector3d(1.0, -2.0, 0.5).normalized()).toRotationMatrix();
  const MatrixX3d turned = (tetrahedron_vertices() * R.transpose()).eval();
  const Mesh rotated = Mesh::from_arrays(turned, tetrahedron_faces());
  EXPECT_NEAR(rotated.scale(), mesh.scale(), 1e-12 * mesh.scale());
  EXPECT_GT(std::abs(rotated.bbox_diagonal() - mesh.bbox_diagonal()), 1e-3);
  EXPECT_LT((rotated.normalized_positions() - mesh.normalized_positions() * R.transpose())
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
}

TEST(Mesh, RejectsEmpty) {
  expect_invalid(MatrixX3d(0, 3), MatrixX3i(0, 3), "empty mesh");
  expect_invalid(tetrahedron_vertices(), MatrixX3i(0, 3), "no faces");
}

TEST(Mesh, RejectsIndexOutOfRange) {
  MatrixX3i F = tetrahedron_faces();
  F(2, 1) = 4;
  expect_invalid(tetrahedron_vertices(), F, "face 2 (0, 4, 2) has vertex index 4 out of range");
  F(2, 1) = -1;
  expect_invalid(tetrahedron_vertices(), F, "out of range");
}

TEST(Mesh, RejectsRepeatedIndex) {
  MatrixX3i F = tetrahedron_faces();
  F(1, 2) = 0;
  expect_invalid(tetrahedron_vertices(), F, "face 1 (0, 1, 0) repeats a vertex index");
}

TEST(Mesh, RejectsNonFiniteCoordinates) {
  MatrixX3d V = tetrahedron_vertices();
  V(3, 1) = std::numeric_limits<double>::quiet_NaN();
  expect_invalid(V, tetrahedron_faces(), "vertex 3 has a non-finite coordinate");
  V(3, 1) = std::numeric_limits<double>::infinity();
  expect_invalid(V, tetrahedron_faces(), "vertex 3 has a non-finite coordinate");
}

TEST(Mesh, RejectsNonManifoldEdge) {
  // Three triangles on one edge (0, 1).
  MatrixX3d V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1;
  MatrixX3i F(3, 3);
  F << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  expect_invalid(V, F, "face 2 (0, 1, 4) cannot be added");
}

TEST(Mesh, RejectsDuplicateFace) {
  MatrixX3i F(5, 3);
  F << tetrahedron_faces(), 0, 2, 1;
  expect_invalid(tetrahedron_vertices(), F, "face 4 (0, 2, 1) cannot be added");
}

TEST(Mesh, RejectsAllVerticesCoinciding) {
  MatrixX3d V = MatrixX3d::Ones(4, 3);
  expect_invalid(V, tetrahedron_faces(), "all vertices coincide");
}

TEST(Mesh, AcceptsHolesAndComponents) {
  // Two disjoint open triangles: boundary everywhere, two components.
  MatrixX3d V(6, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 0, 0, 6, 0, 0, 5, 1, 0;
  MatrixX3i F(2, 3);
  F << 0, 1, 2, 3, 4, 5;
  const Mesh mesh = Mesh::from_arrays(V, F);
  EXPECT_EQ(mesh.num_edges(), 6);
  for (int e = 0; e < 6; ++e) {
    EXPECT_TRUE(mesh.is_boundary_edge(e));
    EXPECT_EQ(mesh.edge_faces(e).second, -1);
  }
}

// ---- files -----------------------------------------------------------------------------

class MeshFiles : public ::testing::Test {
 protected:
  std::filesystem::path dir_;
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("meshseg_io_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const auto path = dir_ / name;
    std::ofstream(path, std::ios::binary) << text;
    return path.string();
  }
  void expect_load_error(const std::string& path, const std::string& needle) {
    try {
      meshseg::load_mesh_file(path);
      FAIL() << "no error for " << path << ", expected '" << needle << "'";
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  }
};

// A unit cube as 6 quads: each triangulates into 2 triangles.
const char* kCubeOff =
    "OFF\n# a comment\n8 6 0\n"
    "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n";

TEST_F(MeshFiles, OffQuadsAreTriangulatedWithFaceSource) {
  const auto loaded = meshseg::load_mesh_file(write("cube.off", kCubeOff));
  ASSERT_EQ(loaded.V.rows(), 8);
  ASSERT_EQ(loaded.F.rows(), 12);
  for (int t = 0; t < 12; ++t) EXPECT_EQ(loaded.face_source(t), t / 2);
  const Mesh mesh = Mesh::from_arrays(loaded.V, loaded.F);
  EXPECT_EQ(mesh.num_edges(), 18);
  for (int e = 0; e < mesh.num_edges(); ++e) EXPECT_FALSE(mesh.is_boundary_edge(e));
}

TEST_F(MeshFiles, ObjWithTexturesNormalsAndNegativeIndices) {
  const auto loaded = meshseg::load_mesh_file(write(
      "quad.OBJ",
      "# quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvn 0 0 1\nv 0 1 0\n"
      "f 1/1/1 2/1/1 3/1/1 -1//1\n"));
  ASSERT_EQ(loaded.V.rows(), 4);
  ASSERT_EQ(loaded.F.rows(), 2);
  EXPECT_EQ(loaded.F(1, 2), 3);
  EXPECT_DOUBLE_EQ(loaded.V(3, 1), 1.0);
}

TEST_F(MeshFiles, PlyAsciiAndBinaryAgree) {
  const std::string header_tail =
      "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nelement face 2\nproperty list uchar int vertex_indices\n"
      "end_header\n";
  const auto ascii = meshseg::load_mesh_file(write(
      "a.ply", "ply\nformat ascii 1.0\ncomment x\n" + header_tail +
                   "0 0 0 1\n1 0 0 2\n1 1 0 3\n0 1 0 4\n3 0 1 2\n3 0 2 3\n"));
  std::string binary = "ply\nformat binary_little_endian 1.0\n" + header_tail;
  auto put = [&](const void* p, size_t n) { binary.append(static_cast<const char*>(p), n); };
  const float xyz[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  for (int i = 0; i < 4; ++i) {
    put(xyz[i], 12);
    const unsigned char red = 7;
    put(&red, 1);
  }
  const int faces[2][3] = {{0, 1, 2}, {0, 2, 3}};
  for (const auto& face : faces) {
    const unsigned char n = 3;
    put(&n, 1);
    put(face, 12);
  }
  const auto bin = meshseg::load_mesh_file(write("b.ply", binary));
  EXPECT_EQ(ascii.V, bin.V);
  EXPECT_EQ(ascii.F, bin.F);
  EXPECT_EQ(bin.F(1, 2), 3);
}

TEST_F(MeshFiles, ClearErrors) {
  expect_load_error((dir_ / "missing.off").string(), "cannot open");
  expect_load_error(write("x.stl", "solid"), "unknown mesh format '.stl'");
  expect_load_error(write("bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n"), "end of file");
  expect_load_error(write("bad2.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n"),
                    "has 2 vertices (at least 3 needed)");
  expect_load_error(write("bad3.off", "OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n"),
                    "vertex 1 needs three numbers");
  expect_load_error(write("bad4.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"),
                    "vertex index 7 out of range");
  expect_load_error(write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n"),
                    "'x' is not a face corner");
  expect_load_error(write("bad.ply", "ply\nformat ascii 1.0\nelement vertex 1\n"),
                    "no end_header");
  expect_load_error(write("notoff.off", "PLY\n"), "not an OFF file");
}

// ---- headers that claim more than the file holds (refused before allocating) ----------

/// A binary PLY of one triangle whose header claims `num_vertices` vertices.
std::string binary_ply_claiming(long long num_vertices, bool big_endian) {
  std::string out = std::string("ply\nformat binary_") + (big_endian ? "big" : "little") +
                    "_endian 1.0\nelement vertex " + std::to_string(num_vertices) +
                    "\nproperty float x\nproperty float y\nproperty float z\n"
                    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  out.append(3 * 12 + 1 + 12, '\0');
  return out;
}

TEST_F(MeshFiles, OffClaimingAbsurdCountsIsRefusedNamingCountAndSize) {
  const std::string text = "OFF\n999999999999 1 0\n0 0 0\n";
  const std::string size = std::to_string(text.size()) + " bytes";
  const auto message = meshseg::test::invalid_input_message(
      [&] { meshseg::load_mesh_file(write("huge.off", text)); });
  EXPECT_NE(message.find("999999999999 vertices"), std::string::npos) << message;
  EXPECT_NE(message.find(size), std::string::npos) << message;
  // Under the int32 limit but more than the file can hold.
  const std::string many = "OFF\n1000 1 0\n0 0 0\n";
  expect_load_error(write("many.off", many), "1000 vertices, more than a file of " +
                                                 std::to_string(many.size()) + " bytes can hold");
  const std::string faces = "OFF\n3 50 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  expect_load_error(write("faces.off", faces),
                    "50 faces, more than a file of " + std::to_string(faces.size()) +
                        " bytes can hold");
  expect_load_error(write("polygon.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n1000000000 0 1 2\n"),
                    "face 0 claims 1000000000 vertices, more than its line of");
}

TEST_F(MeshFiles, BinaryPlyClaimingFourBillionVerticesIsRefusedInBothEndians) {
  for (const bool big_endian : {false, true}) {
    const std::string text = binary_ply_claiming(4000000000LL, big_endian);
    const auto message = meshseg::test::invalid_input_message(
        [&] { meshseg::load_mesh_file(write("huge.ply", text)); });
    EXPECT_NE(message.find("4000000000 vertex elements"), std::string::npos) << message;
    EXPECT_NE(message.find("limit of 2147483647"), std::string::npos) << message;
    EXPECT_NE(message.find(std::to_string(text.size()) + " bytes"), std::string::npos) << message;
    // Under the limit, but 12 bytes each do not fit in the file.
    const std::string under = binary_ply_claiming(100000000LL, big_endian);
    expect_load_error(write("many.ply", under),
                      "100000000 vertex elements, more than a file of " +
                          std::to_string(under.size()) +
                          " bytes can hold (at least 12 bytes each)");
  }
  // The honest header still loads.
  const std::string honest = binary_ply_claiming(3, false);
  std::string body = honest.substr(0, honest.size() - 49);
  const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  body.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
  const unsigned char n = 3;
  const int face[3] = {0, 1, 2};
  body.append(reinterpret_cast<const char*>(&n), 1);
  body.append(reinterpret_cast<const char*>(face), sizeof face);
  EXPECT_EQ(meshseg::load_mesh_file(write("ok.ply", body)).F.rows(), 1);
}

TEST_F(MeshFiles, AsciiPlyCountsAndNonIntegerListCountsAreRefused) {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\n";
  expect_load_error(write("faces.ply", head + "element face 5000000\n"
                                              "property list uchar int vertex_indices\n"
                                              "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
                    "5000000 face elements, more than a file of");
  // A float count type holding NaN or 1e30 must not reach an integer conversion.
  std::string nan_count =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list float int vertex_indices\nend_header\n";
  nan_count.append(36, '\0');
  const float nan = std::numeric_limits<float>::quiet_NaN();
  nan_count.append(reinterpret_cast<const char*>(&nan), sizeof nan);
  nan_count.append(12, '\0');
  expect_load_error(write("nan.ply", nan_count), "is not a count");
  for (const std::string count : {"1e30", "2.5", "-1"})
    expect_load_error(write("count.ply", head + "element face 1\n"
                                                "property list float int vertex_indices\n"
                                                "end_header\n0 0 0\n1 0 0\n0 1 0\n" +
                                                count + " 0 1 2\n"),
                      "is not a count");
  expect_load_error(write("index.ply", head + "element face 1\n"
                                              "property list uchar float vertex_indices\n"
                                              "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 1e300\n"),
                    "is not an integer");
}

TEST(SharedData, PrincetonMeshesLoad) {
  const std::filesystem::path off = std::filesystem::path(MESHSEG_SHARED_DATA) /
                                    "princeton-seg" / "off" / "1.off";
  if (!std::filesystem::exists(off)) GTEST_SKIP() << "no shared data at " << off;
  const auto loaded = meshseg::load_mesh_file(off.string());
  EXPECT_EQ(loaded.V.rows(), 4706);
  EXPECT_EQ(loaded.F.rows(), 9408);
  const Mesh mesh = Mesh::from_arrays(loaded.V, loaded.F);
  EXPECT_EQ(mesh.num_edges(), 14112);
}

}  // namespace

namespace {

// Another pose of the same connectivity: with_positions equals a fresh from_arrays.
TEST(Mesh, WithPositionsEqualsFromArrays) {
  MatrixX3d V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1;
  MatrixX3i F(6, 3);
  F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 4, 1, 4, 3, 2, 3, 4;
  const Mesh reference = Mesh::from_arrays(V, F);
  MatrixX3d W = V * 2.5;
  W.col(0).array() += 3.0;
  W(4, 2) = 1.7;
  const Mesh posed = reference.with_positions(W);
  const Mesh fresh = Mesh::from_arrays(W, F);
  EXPECT_EQ(posed.positions(), fresh.positions());
  EXPECT_EQ(posed.normalized_positions(), fresh.normalized_positions());
  EXPECT_EQ(posed.face_normals(), fresh.face_normals());
  EXPECT_EQ(posed.vertex_normals(), fresh.vertex_normals());
  EXPECT_EQ(posed.vertex_areas(), fresh.vertex_areas());
  EXPECT_EQ(posed.edges(), fresh.edges());
  EXPECT_DOUBLE_EQ(posed.scale(), fresh.scale());
  EXPECT_EQ(posed.vertex_faces(), fresh.vertex_faces());
  for (int v = 0; v < 5; ++v)
    EXPECT_EQ(posed.om().point(posed.om().vertex_handle(v))[2], fresh.normalized_positions()(v, 2));
  EXPECT_THROW(reference.with_positions(V.topRows(4)), InvalidInput);
  MatrixX3d bad = V;
  bad(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(reference.with_positions(bad), InvalidInput);
  EXPECT_THROW(reference.with_positions(MatrixX3d::Zero(5, 3)), InvalidInput);
}

// The frame evaluator's update: every array as a fresh build of the pose, OpenMesh's points
// left as they were, the same checks as update_positions.
TEST(Mesh, UpdateArrayPositionsEqualsFromArraysWithoutOpenMeshGeometry) {
  MatrixX3d V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1;
  MatrixX3i F(6, 3);
  F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 4, 1, 4, 3, 2, 3, 4;
  Mesh posed = Mesh::from_arrays(V, F);
  const Mesh reference = posed;
  MatrixX3d W = V * 2.5;
  W.col(0).array() += 3.0;
  W(4, 2) = 1.7;
  posed.update_array_positions(W);
  const Mesh fresh = Mesh::from_arrays(W, F);
  EXPECT_EQ(posed.positions(), fresh.positions());
  EXPECT_EQ(posed.normalized_positions(), fresh.normalized_positions());
  EXPECT_EQ(posed.face_normals(), fresh.face_normals());
  EXPECT_EQ(posed.face_areas(), fresh.face_areas());
  EXPECT_EQ(posed.vertex_normals(), fresh.vertex_normals());
  EXPECT_EQ(posed.vertex_areas(), fresh.vertex_areas());
  EXPECT_EQ(posed.total_area(), fresh.total_area());
  EXPECT_EQ(posed.scale(), fresh.scale());
  EXPECT_EQ(posed.bbox_diagonal(), fresh.bbox_diagonal());
  for (int v = 0; v < 5; ++v)
    EXPECT_EQ(posed.om().point(posed.om().vertex_handle(v))[2],
              reference.normalized_positions()(v, 2));
  EXPECT_THROW(posed.update_array_positions(V.topRows(4)), InvalidInput);
  MatrixX3d bad = V;
  bad(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(posed.update_array_positions(bad), InvalidInput);
  EXPECT_THROW(posed.update_array_positions(MatrixX3d::Zero(5, 3)), InvalidInput);
}

TEST(Mesh, SpatialOrderIsAPermutationAlongTheZCurve) {
  MatrixX3d P(8, 3);
  // The corners of a cube in a scrambled order: the Morton curve visits x fastest, then y, z.
  P << 1, 1, 1, 0, 0, 0, 1, 0, 1, 0, 1, 0, 1, 1, 0, 0, 0, 1, 1, 0, 0, 0, 1, 1;
  const std::vector<int> order = meshseg::spatial_order(P);
  ASSERT_EQ(order.size(), 8u);
  for (int i = 0; i < 8; ++i) {
    const int corner = static_cast<int>(P(order[i], 0) + 2 * P(order[i], 1) + 4 * P(order[i], 2));
    EXPECT_EQ(corner, i);
  }
  EXPECT_TRUE(meshseg::spatial_order(MatrixX3d(0, 3)).empty());
  EXPECT_EQ(meshseg::spatial_order(MatrixX3d::Ones(3, 3)), (std::vector<int>{0, 1, 2}));
}

}  // namespace
