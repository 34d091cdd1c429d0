// Ground truth (SPEC 3): per-edge boundary probability from face and vertex labelings, and the
// label-file readers.

#include "expect_invalid.h"
#include "meshseg/errors.h"
#include "meshseg/ground_truth.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <unistd.h>

namespace {

using meshseg::InvalidInput;
using meshseg::MatrixX3d;
using meshseg::MatrixX3i;
using meshseg::Mesh;
using meshseg::VectorXd;
using meshseg::VectorXi;

// Local on purpose: tests/native/procedural_meshes.h is being written elsewhere.

/// Axis-aligned box [0, n]^3 whose six sides are n x n grids of quads split into two
/// triangles, outward oriented. `side` gives each face's side: 2*axis + (0 for the side at
/// coordinate 0, 1 for the side at coordinate n). `coords` gives each vertex's lattice point.
struct GridBox {
  MatrixX3d V;
  MatrixX3i F;
  std::vector<int> side;
  std::vector<std::array<int, 3>> coords;
};

GridBox make_grid_box(int n) {
  GridBox box;
  std::map<std::array<int, 3>, int> index;  // shared lattice points become one vertex
  auto vertex = [&](std::array<int, 3> p) {
    const auto [it, inserted] = index.emplace(p, static_cast<int>(box.coords.size()));
    if (inserted) box.coords.push_back(p);
    return it->second;
  };
  std::vector<std::array<int, 3>> tris;
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;  // e_b x e_c = e_a
    for (int high = 0; high < 2; ++high) {
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          auto at = [&](int u, int v) {
            std::array<int, 3> p{};
            p[a] = high ? n : 0;
            p[b] = u;
            p[c] = v;
            return vertex(p);
          };
          const int q0 = at(i, j), q1 = at(i + 1, j), q2 = at(i + 1, j + 1), q3 = at(i, j + 1);
          // (q0, q1, q2, q3) turns counter-clockwise around +e_a: keep it on the high side,
          // reverse it on the low side so every face points out of the box.
          if (high) {
            tris.push_back({q0, q1, q2});
            tris.push_back({q0, q2, q3});
          } else {
            tris.push_back({q0, q2, q1});
            tris.push_back({q0, q3, q2});
          }
          box.side.push_back(2 * a + high);
          box.side.push_back(2 * a + high);
        }
    }
  }
  box.V.resize(static_cast<Eigen::Index>(box.coords.size()), 3);
  for (std::size_t v = 0; v < box.coords.size(); ++v)
    for (int k = 0; k < 3; ++k) box.V(static_cast<Eigen::Index>(v), k) = box.coords[v][k];
  box.F.resize(static_cast<Eigen::Index>(tris.size()), 3);
  for (std::size_t f = 0; f < tris.size(); ++f)
    for (int k = 0; k < 3; ++k) box.F(static_cast<Eigen::Index>(f), k) = tris[f][k];
  return box;
}

/// Open n x n grid in the z = 0 plane, vertex (i, j) at index i * (n + 1) + j, x = i, y = j.
Mesh make_open_grid(int n) {
  MatrixX3d V((n + 1) * (n + 1), 3);
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) V.row(i * (n + 1) + j) << i, j, 0.0;
  MatrixX3i F(2 * n * n, 3);
  int f = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int q0 = i * (n + 1) + j, q1 = (i + 1) * (n + 1) + j, q2 = q1 + 1, q3 = q0 + 1;
      F.row(f++) << q0, q1, q2;
      F.row(f++) << q0, q2, q3;
    }
  return Mesh::from_arrays(V, F);
}

VectorXi side_labels(const GridBox& box) {
  VectorXi labels(static_cast<Eigen::Index>(box.side.size()));
  for (std::size_t f = 0; f < box.side.size(); ++f)
    labels(static_cast<Eigen::Index>(f)) = box.side[f];
  return labels;
}

/// A temporary file deleted at the end of the test.
struct TempFile {
  std::string path;
  explicit TempFile(const std::string& name, const std::string& contents)
      : path((std::filesystem::temp_directory_path() /
              ("meshseg_test_" + std::to_string(::getpid()) + "_" + name))
                 .string()) {
    std::ofstream out(path, std::ios::binary);
    out << contents;
  }
  ~TempFile() { std::remove(path.c_str()); }
};

using meshseg::test::invalid_input_message;

TEST(EdgeBoundaryProbability, BoxSidesTwoLabelingsDisagreeOnOneCubeEdge) {
  const int n = 3;
  const GridBox box = make_grid_box(n);
  const Mesh mesh = Mesh::from_arrays(box.V, box.F);
  ASSERT_EQ(mesh.num_faces(), 6 * 2 * n * n);

  // Labeling A: one segment per side. Labeling B: the sides x = n and y = n merged, so the cube
  // edge x = y = n is a boundary in A only.
  const VectorXi a = side_labels(box);
  VectorXi b = a;
  for (Eigen::Index f = 0; f < b.size(); ++f)
    if (b(f) == 2 * 1 + 1) b(f) = 2 * 0 + 1;

  const VectorXd p = meshseg::edge_boundary_probability(mesh, {a, b});
  ASSERT_EQ(p.size(), mesh.num_edges());

  int ones = 0, halves = 0;
  for (int e = 0; e < mesh.num_edges(); ++e) {
    const auto& u = box.coords[mesh.edges()(e, 0)];
    const auto& v = box.coords[mesh.edges()(e, 1)];
    // An edge lies on a cube edge when both its end points have the same two coordinates in
    // {0, n}.
    int shared_extreme_axes = 0;
    for (int k = 0; k < 3; ++k)
      if (u[k] == v[k] && (u[k] == 0 || u[k] == n)) ++shared_extreme_axes;
    const bool on_cube_edge = shared_extreme_axes >= 2;
    const bool on_merged_edge = u[0] == n && v[0] == n && u[1] == n && v[1] == n;
    if (on_merged_edge) {
      EXPECT_DOUBLE_EQ(p(e), 0.5) << "edge " << e;
      ++halves;
    } else if (on_cube_edge) {
      EXPECT_DOUBLE_EQ(p(e), 1.0) << "edge " << e;
      ++ones;
    } else {
      EXPECT_DOUBLE_EQ(p(e), 0.0) << "edge " << e;
    }
  }
  EXPECT_EQ(halves, n);
  EXPECT_EQ(ones, 11 * n);
}

TEST(EdgeBoundaryProbability, LabelValuesNeedNotMatchAcrossLabelings) {
  // Only equality within a labeling matters: renumbering the segments changes nothing.
  const GridBox box = make_grid_box(2);
  const Mesh mesh = Mesh::from_arrays(box.V, box.F);
  const VectorXi a = side_labels(box);
  const VectorXi renumbered = (a.array() * 7 + 100).matrix();
  const VectorXd pa = meshseg::edge_boundary_probability(mesh, {a});
  const VectorXd pb = meshseg::edge_boundary_probability(mesh, {renumbered});
  EXPECT_EQ(pa, pb);
  EXPECT_EQ(pa.sum(), 12 * 2);  // 12 cube edges of 2 mesh edges each
}

TEST(EdgeBoundaryProbability, OpenMeshBoundaryEdgesAreNeverBoundaries) {
  const Mesh grid = make_open_grid(2);
  // Every face its own label: every interior edge is a boundary, no mesh-boundary edge is.
  VectorXi labels(grid.num_faces());
  for (int f = 0; f < grid.num_faces(); ++f) labels(f) = f;
  const VectorXd p = meshseg::edge_boundary_probability(grid, {labels});
  int interior = 0;
  for (int e = 0; e < grid.num_edges(); ++e) {
    if (grid.is_boundary_edge(e)) {
      EXPECT_EQ(p(e), 0.0) << "edge " << e;
    } else {
      EXPECT_EQ(p(e), 1.0) << "edge " << e;
      ++interior;
    }
  }
  EXPECT_EQ(interior, 16 - 8);  // 2x2 grid: 16 edges, 8 on the border
}

TEST(EdgeBoundaryProbability, FromVertexLabelsMarksEdgesWhoseEndsDiffer) {
  const int n = 2;
  const Mesh grid = make_open_grid(n);
  // Labeling A: column x = 0 is segment 0, the rest segment 1. Crossing edges: the 3 rows'
  // horizontal edges from x = 0 to x = 1 (two of them on the mesh border, which count too)
  // and the 2 diagonals of the quads in column 0. Labeling B: one segment.
  VectorXi a(grid.num_vertices()), b = VectorXi::Zero(grid.num_vertices());
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) a(i * (n + 1) + j) = i == 0 ? 0 : 1;
  const VectorXd p = meshseg::edge_boundary_probability_from_vertex_labels(grid, {a, b});
  ASSERT_EQ(p.size(), grid.num_edges());
  int crossing = 0, crossing_on_border = 0;
  for (int e = 0; e < grid.num_edges(); ++e) {
    const int u = grid.edges()(e, 0), v = grid.edges()(e, 1);
    const bool crosses = (u / (n + 1) == 0) != (v / (n + 1) == 0);
    EXPECT_DOUBLE_EQ(p(e), crosses ? 0.5 : 0.0) << "edge " << e;
    crossing += crosses;
    crossing_on_border += crosses && grid.is_boundary_edge(e);
  }
  EXPECT_EQ(crossing, 5);
  EXPECT_EQ(crossing_on_border, 2);
}

TEST(EdgeBoundaryProbability, RejectsLabelingsOfTheWrongSize) {
  const GridBox box = make_grid_box(1);
  const Mesh mesh = Mesh::from_arrays(box.V, box.F);
  const VectorXi good = side_labels(box);
  const VectorXi short_labels = good.head(good.size() - 1);

  EXPECT_THROW(meshseg::edge_boundary_probability(mesh, {}), InvalidInput);
  const std::string msg = invalid_input_message([&] {
    meshseg::edge_boundary_probability(mesh, {good, short_labels});
  });
  EXPECT_NE(msg.find("labeling 1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("11 labels"), std::string::npos) << msg;
  EXPECT_NE(msg.find("12 face"), std::string::npos) << msg;

  EXPECT_THROW(meshseg::edge_boundary_probability_from_vertex_labels(mesh, {}), InvalidInput);
  const std::string vmsg = invalid_input_message(
      [&] { meshseg::edge_boundary_probability_from_vertex_labels(mesh, {good}); });
  EXPECT_NE(vmsg.find("labeling 0"), std::string::npos) << vmsg;
  EXPECT_NE(vmsg.find("8 vertex"), std::string::npos) << vmsg;
}

TEST(ReadLabelFile, ReadsOneIntegerPerLine) {
  const TempFile file("ok.seg", "3\n 0\n-2\t\r\n2147483647\n\n\n");
  const VectorXi labels = meshseg::read_label_file(file.path);
  ASSERT_EQ(labels.size(), 4);
  EXPECT_EQ(labels(0), 3);
  EXPECT_EQ(labels(1), 0);
  EXPECT_EQ(labels(2), -2);
  EXPECT_EQ(labels(3), 2147483647);
  EXPECT_EQ(meshseg::read_face_labels(file.path, 4), labels);
  // No final newline is fine too.
  const TempFile no_newline("nonl.seg", "1\n2");
  EXPECT_EQ(meshseg::read_label_file(no_newline.path).size(), 2);
  const TempFile empty("empty.seg", "");
  EXPECT_EQ(meshseg::read_label_file(empty.path).size(), 0);
}

TEST(ReadLabelFile, MissingFile) {
  const std::string path = "/nonexistent/dir/none.seg";
  const std::string msg = invalid_input_message([&] { meshseg::read_label_file(path); });
  EXPECT_NE(msg.find("cannot open"), std::string::npos) << msg;
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_THROW(meshseg::read_face_labels(path, 3), InvalidInput);
}

TEST(ReadLabelFile, NonIntegerLineGivesLineNumberAndText) {
  for (const char* bad : {"1.5", "abc", "3x", "2 3", "99999999999"}) {
    const TempFile file("bad.seg", std::string("0\n1\n") + bad + "\n4\n");
    const std::string msg = invalid_input_message([&] { meshseg::read_label_file(file.path); });
    EXPECT_NE(msg.find("line 3"), std::string::npos) << msg;
    EXPECT_NE(msg.find(std::string("'") + bad + "'"), std::string::npos) << msg;
  }
}

TEST(ReadLabelFile, EmptyLineBeforeALabelIsAnError) {
  const TempFile file("gap.seg", "0\n\n1\n");
  const std::string msg = invalid_input_message([&] { meshseg::read_label_file(file.path); });
  EXPECT_NE(msg.find("line 2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("line 3"), std::string::npos) << msg;
}

TEST(ReadFaceLabels, WrongCountGivesExpectedAndFound) {
  const TempFile file("count.seg", "0\n1\n2\n");
  const std::string msg = invalid_input_message([&] { meshseg::read_face_labels(file.path, 5); });
  EXPECT_NE(msg.find("has 3 labels"), std::string::npos) << msg;
  EXPECT_NE(msg.find("expected 5"), std::string::npos) << msg;
  EXPECT_THROW(meshseg::read_face_labels(file.path, -1), InvalidInput);
}

/// Minimal OFF reader for the Princeton meshes (triangles only), local to this test.
bool read_princeton_off(const std::string& path, MatrixX3d& V, MatrixX3i& F) {
  std::ifstream in(path);
  std::string magic;
  long nv = 0, nf = 0, ne = 0;
  if (!(in >> magic >> nv >> nf >> ne) || magic != "OFF") return false;
  V.resize(nv, 3);
  F.resize(nf, 3);
  for (long v = 0; v < nv; ++v) in >> V(v, 0) >> V(v, 1) >> V(v, 2);
  for (long f = 0; f < nf; ++f) {
    int k = 0;
    in >> k >> F(f, 0) >> F(f, 1) >> F(f, 2);
    if (k != 3) return false;
  }
  return static_cast<bool>(in);
}

TEST(EdgeBoundaryProbability, PrincetonHumanModel1) {
  const std::string root = std::string(MESHSEG_SHARED_DATA) + "/princeton-seg";
  MatrixX3d V;
  MatrixX3i F;
  if (!read_princeton_off(root + "/off/1.off", V, F)) GTEST_SKIP() << "no Princeton data";
  const Mesh mesh = Mesh::from_arrays(V, F);
  std::vector<VectorXi> labelings;
  for (int k = 0;; ++k) {
    const std::string seg = root + "/seg/Benchmark/1/1_" + std::to_string(k) + ".seg";
    if (!std::filesystem::exists(seg)) break;
    labelings.push_back(meshseg::read_face_labels(seg, mesh.num_faces()));
  }
  ASSERT_EQ(labelings.size(), 16u);  // categories.tsv: model 1 has 16 human segmentations

  const VectorXd p = meshseg::edge_boundary_probability(mesh, labelings);
  // p is linear in the labelings: K * p is the sum of the single-labeling indicators.
  VectorXd sum = VectorXd::Zero(mesh.num_edges());
  for (const VectorXi& l : labelings) sum += meshseg::edge_boundary_probability(mesh, {l});
  EXPECT_LT((p * 16.0 - sum).cwiseAbs().maxCoeff(), 1e-12);
  for (int e = 0; e < mesh.num_edges(); ++e) {
    ASSERT_GE(p(e), 0.0);
    ASSERT_LE(p(e), 1.0);
  }
  // Boundaries are thin curves: a small fraction of the 14112 edges, but not none.
  const double marked = (p.array() > 0.0).cast<double>().mean();
  EXPECT_GT(marked, 0.005);
  EXPECT_LT(marked, 0.2);
}

}  // namespace
