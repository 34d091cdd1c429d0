// Global curvature (global_curvature.h): exactness on a sphere, accuracy of the centre
// interpolation against the exact per-vertex definition, no leakage between components.

#include "meshseg/global_curvature.h"

#include "meshseg/curvature.h"
#include "meshseg/errors.h"
#include "meshseg/mesh_io.h"
#include "procedural_meshes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <queue>
#include <string>
#include <utility>
#include <vector>

namespace meshseg {
namespace {

namespace pm = meshseg::test;

Mesh to_mesh(const pm::TriangleMesh& m) { return Mesh::from_arrays(m.V, m.F); }

VectorXd mean_curvature(const Mesh& mesh) {
  const PrincipalCurvatures c = principal_curvatures(mesh);
  return 0.5 * (c.k1 + c.k2);
}

/// The definition, literally: for every `stride`-th vertex a Dijkstra along edges truncated at
/// `radius`, and the area-weighted mean of `H` over the vertices it reaches. Other entries NaN.
VectorXd exact_global_curvature(const Mesh& mesh, const VectorXd& H, double radius, int stride) {
  const int nv = mesh.num_vertices();
  const MatrixX3d& P = mesh.normalized_positions();
  const std::vector<int>& offsets = mesh.adjacency_offsets();
  const std::vector<int>& targets = mesh.adjacency_targets();
  const VectorXd& area = mesh.vertex_areas();
  VectorXd out = VectorXd::Constant(nv, std::numeric_limits<double>::quiet_NaN());
  std::vector<double> distance(nv, std::numeric_limits<double>::infinity());
  std::vector<int> reached;
  using Entry = std::pair<double, int>;
  for (int source = 0; source < nv; source += stride) {
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
    distance[source] = 0.0;
    reached.assign(1, source);
    queue.emplace(0.0, source);
    double weighted = 0.0, total_area = 0.0;
    while (!queue.empty()) {
      const auto [d, v] = queue.top();
      queue.pop();
      if (d > distance[v]) continue;
      weighted += area(v) * H(v);
      total_area += area(v);
      for (int a = offsets[v]; a < offsets[v + 1]; ++a) {
        const int w = targets[a];
        const double dw = d + (P.row(w) - P.row(v)).norm();
        if (dw <= radius && dw < distance[w]) {
          if (std::isinf(distance[w])) reached.push_back(w);
          distance[w] = dw;
          queue.emplace(dw, w);
        }
      }
    }
    out(source) = weighted / total_area;
    for (const int v : reached) distance[v] = std::numeric_limits<double>::infinity();
  }
  return out;
}

/// Error of `approx` against `exact` where exact is defined, in fractions of `scale`
/// (default: the range of exact).
struct RelativeError {
  double median = 0.0, p99 = 0.0, max = 0.0, range = 0.0;
};
RelativeError relative_error(const VectorXd& approx, const VectorXd& exact, double scale = 0.0) {
  std::vector<double> errors;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (Eigen::Index v = 0; v < exact.size(); ++v) {
    if (std::isnan(exact(v))) continue;
    errors.push_back(std::abs(approx(v) - exact(v)));
    lo = std::min(lo, exact(v));
    hi = std::max(hi, exact(v));
  }
  std::sort(errors.begin(), errors.end());
  RelativeError e;
  e.range = scale > 0.0 ? scale : hi - lo;
  e.median = errors[errors.size() / 2] / e.range;
  e.p99 = errors[errors.size() * 99 / 100] / e.range;
  e.max = errors.back() / e.range;
  return e;
}

std::ostream& operator<<(std::ostream& out, const RelativeError& e) {
  return out << "error in % of " << e.range << ": median " << 100 * e.median
             << ", p99 " << 100 * e.p99 << ", max " << 100 * e.max;
}

TEST(GlobalCurvature, SphereEqualsItsConstantMeanCurvature) {
  const double radius = 1.5;
  const Mesh mesh = to_mesh(pm::icosphere(radius, 5));
  const VectorXd H = mean_curvature(mesh);
  const VectorXd G = global_curvature(mesh, H);
  const double expected = mesh.scale() / radius;  // 1/r in normalised units
  for (int v = 0; v < mesh.num_vertices(); ++v) ASSERT_NEAR(G(v), expected, 1e-9 * expected);
}

TEST(GlobalCurvature, MatchesExactDefinitionOnProceduralShapes) {
  struct Case {
    const char* name;
    pm::TriangleMesh mesh;
    double max_median, max_p99, max_max;  // bounds, fractions of the range; measured below
  };
  // Measured: bumpy sphere median 0.37%, p99 1.8%, max 2.4%; boxes median 0.11%, p99 1.3%,
  // max 2.3%.
  const Case cases[] = {
      {"bumpy_sphere", pm::bumpy_sphere(1.0, 5, 0.15, 4.0), 0.01, 0.04, 0.07},
      {"two_boxes_joined", pm::two_boxes_joined(1.0, 16), 0.01, 0.03, 0.05},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const Mesh mesh = to_mesh(c.mesh);
    const VectorXd H = mean_curvature(mesh);
    const VectorXd G = global_curvature(mesh, H);
    const VectorXd exact = exact_global_curvature(mesh, H, 0.1, 1);
    const RelativeError e = relative_error(G, exact);
    std::cout << "[ info     ] " << c.name << " (" << mesh.num_vertices() << " vertices): " << e
              << "\n";
    EXPECT_LT(e.median, c.max_median);
    EXPECT_LT(e.p99, c.max_p99);
    EXPECT_LT(e.max, c.max_max);
  }
}

TEST(GlobalCurvature, DiscsDoNotLeakAcrossAGapBetweenComponents) {
  // A small and a big sphere 0.05 apart: far closer than the disc radius (10% of the ~3.9
  // diagonal), so a Euclidean disc would mix them; geodesic discs keep each to its own.
  const double small_r = 0.3, big_r = 1.0, gap = 0.05;
  const pm::TriangleMesh small = pm::icosphere(small_r, 4);
  const pm::TriangleMesh big = pm::translated(pm::icosphere(big_r, 4), {small_r + gap + big_r, 0, 0});
  const Mesh mesh = to_mesh(pm::merged(small, big));
  const VectorXd H = mean_curvature(mesh);
  const VectorXd G = global_curvature(mesh, H);
  const double diagonal = mesh.scale();
  const int n_small = static_cast<int>(small.V.rows());
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const double expected = diagonal / (v < n_small ? small_r : big_r);
    ASSERT_NEAR(G(v), expected, 1e-9 * expected) << "vertex " << v;
  }
}

TEST(GlobalCurvature, OpenMeshIsolatedVertexAndDeterminism) {
  // An open tube plus an unreferenced vertex.
  pm::TriangleMesh tube = pm::cylinder(1.0, 3.0, 48, 24, false);
  tube.V.conservativeResize(tube.V.rows() + 1, 3);
  tube.V.row(tube.V.rows() - 1) << 5.0, 5.0, 5.0;
  const Mesh mesh = to_mesh(tube);
  const VectorXd H = mean_curvature(mesh);
  const VectorXd G = global_curvature(mesh, H);
  EXPECT_TRUE(G.allFinite());
  EXPECT_EQ(G(mesh.num_vertices() - 1), H(mesh.num_vertices() - 1));  // its disc is itself
  // Independent of the thread schedule.
  const VectorXd again = global_curvature(mesh, H);
  EXPECT_EQ((G - again).cwiseAbs().maxCoeff(), 0.0);
  // And accurate on the open mesh too. The exact values are constant here (the tube is
  // uniform, rims included), so the error is measured against the mean curvature itself.
  const RelativeError e =
      relative_error(G, exact_global_curvature(mesh, H, 0.1, 1), H.cwiseAbs().maxCoeff());
  EXPECT_LT(e.max, 1e-9) << e;
}

TEST(GlobalCurvature, RadiusOption) {
  const Mesh mesh = to_mesh(pm::bumpy_sphere(1.0, 4, 0.15, 4.0));
  const VectorXd H = mean_curvature(mesh);
  GlobalCurvatureOptions zero;
  zero.radius_fraction = 0.0;
  EXPECT_EQ((global_curvature(mesh, H, zero) - H).cwiseAbs().maxCoeff(), 0.0);
  // A larger disc averages more: the values are pulled towards the overall mean.
  GlobalCurvatureOptions wide;
  wide.radius_fraction = 0.3;
  const VectorXd G_default = global_curvature(mesh, H), G_wide = global_curvature(mesh, H, wide);
  auto spread = [](const VectorXd& x) { return x.maxCoeff() - x.minCoeff(); };
  EXPECT_LT(spread(G_wide), spread(G_default));
  EXPECT_LT(spread(G_default), spread(H));
  // So much averaging leaves a range of global curvature 50x smaller than that of the mean
  // curvature; the interpolation error is measured against the latter (SPEC: error small
  // relative to the range of mean curvature). Measured: max 0.65%.
  const RelativeError e = relative_error(G_wide, exact_global_curvature(mesh, H, 0.3, 3),
                                         H.maxCoeff() - H.minCoeff());
  EXPECT_LT(e.max, 0.02) << e;
}

TEST(GlobalCurvature, RejectsInvalidInput) {
  const Mesh mesh = to_mesh(pm::icosphere(1.0, 2));
  const VectorXd H = mean_curvature(mesh);
  EXPECT_THROW(global_curvature(mesh, VectorXd::Zero(3)), InvalidInput);
  VectorXd with_nan = H;
  with_nan(5) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(global_curvature(mesh, with_nan), InvalidInput);
  GlobalCurvatureOptions negative;
  negative.radius_fraction = -0.1;
  EXPECT_THROW(global_curvature(mesh, H, negative), InvalidInput);
  GlobalCurvatureOptions infinite;
  infinite.radius_fraction = std::numeric_limits<double>::infinity();
  EXPECT_THROW(global_curvature(mesh, H, infinite), InvalidInput);
}

TEST(SharedData, Princeton284GlobalCurvatureMatchesTheExactDefinition) {
  const std::string path = std::string(MESHSEG_SHARED_DATA) + "/princeton-seg/off/284.off";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared data at " << path;
  const LoadedMesh loaded = load_mesh_file(path);
  const Mesh mesh = Mesh::from_arrays(loaded.V, loaded.F);

  // Their times: bench/bench_features.cpp.
  const PrincipalCurvatures c = principal_curvatures(mesh);
  const VectorXd H = 0.5 * (c.k1 + c.k2);
  const VectorXd G = global_curvature(mesh, H);
  EXPECT_TRUE(c.k1.allFinite());
  EXPECT_TRUE(c.k2.allFinite());
  EXPECT_TRUE(G.allFinite());

  // Against the exact definition at every 5th vertex. Measured: median 0.3%, p99 2.2%, max
  // 4.0% of the range (6.2% over all vertices), where the exact values of adjacent vertices
  // differ by up to 11%.
  const RelativeError e = relative_error(G, exact_global_curvature(mesh, H, 0.1, 5));
  std::cout << "[ info     ] 284.off global curvature vs exact: " << e << "\n";
  EXPECT_LT(e.median, 0.01);
  EXPECT_LT(e.p99, 0.04);
  EXPECT_LT(e.max, 0.10);
}

}  // namespace
}  // namespace meshseg
