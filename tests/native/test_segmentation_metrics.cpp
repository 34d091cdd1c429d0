// Segmentation similarity metrics (thesis 3.3, SPEC 5): hand-computed values on tiny meshes,
// brute-force cross-checks of the contingency-table formulas, the degenerate cases of thesis
// 3.3.2 / 3.4.1, Cut Discrepancy on a tube with known geodesics, random region growing, bad
// input, and human segmentations of Princeton model 1 when the shared data is present.
#include "meshseg/errors.h"
#include "meshseg/mesh.h"
#include "meshseg/segmentation_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using meshseg::InvalidInput;
using meshseg::MatrixX3d;
using meshseg::MatrixX3i;
using meshseg::Mesh;
using meshseg::VectorXi;

constexpr double kTol = 1e-12;

VectorXi labels(std::initializer_list<int> values) {
  VectorXi out(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (const int v : values) out[i++] = v;
  return out;
}

// --- procedural meshes (local to this file) ------------------------------------------------

/// Strip of 4 triangles between y = 0 (b0, b1, b2 at x = 0, 2, 8) and y = 1 (t0, t1, t2 at
/// x = 0, 4, 12). Face areas are base/2 with unit height: 1, 2, 3, 4 (total 10).
Mesh strip4() {
  MatrixX3d V(6, 3);
  V << 0, 0, 0,  // b0
      2, 0, 0,   // b1
      8, 0, 0,   // b2
      0, 1, 0,   // t0
      4, 1, 0,   // t1
      12, 1, 0;  // t2
  MatrixX3i F(4, 3);
  F << 0, 1, 3,  // area (2-0)/2 = 1
      1, 4, 3,   // area (4-0)/2 = 2
      1, 2, 4,   // area (8-2)/2 = 3
      2, 5, 4;   // area (12-4)/2 = 4
  return Mesh::from_arrays(V, F);
}

/// Flat grid of nx by ny unit squares, two triangles each; face 2*(j*nx+i) and the next one
/// lie in square (i, j). Shifted by x0 in x so that several grids can share one mesh.
void append_grid(int nx, int ny, double x0, std::vector<Eigen::Vector3d>& V,
                 std::vector<Eigen::Vector3i>& F) {
  const int base = static_cast<int>(V.size());
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) V.emplace_back(x0 + i, j, 0.0);
  auto id = [&](int i, int j) { return base + j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      F.emplace_back(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      F.emplace_back(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
}

Mesh to_mesh(const std::vector<Eigen::Vector3d>& V, const std::vector<Eigen::Vector3i>& F) {
  MatrixX3d Vm(static_cast<Eigen::Index>(V.size()), 3);
  MatrixX3i Fm(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) Vm.row(static_cast<Eigen::Index>(i)) = V[i];
  for (std::size_t i = 0; i < F.size(); ++i) Fm.row(static_cast<Eigen::Index>(i)) = F[i];
  return Mesh::from_arrays(Vm, Fm);
}

Mesh grid(int nx, int ny) {
  std::vector<Eigen::Vector3d> V;
  std::vector<Eigen::Vector3i> F;
  append_grid(nx, ny, 0.0, V, F);
  return to_mesh(V, F);
}

/// Column (x index) of every face of grid(nx, ny).
std::vector<int> grid_columns(int nx, int ny) {
  std::vector<int> col;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) col.insert(col.end(), {i, i});
  return col;
}

/// Open tube (no caps) of radius r and height h: `rings`+1 rings of `around` vertices at
/// z = k h / rings, each quad split in two. Faces 2*(k*around + i), +1 lie in band k.
/// Vertical edges join vertex i of ring k and ring k+1, so the edge-geodesic distance
/// between two rings is exactly their height difference.
Mesh tube(double r, double h, int around, int rings, double scale = 1.0,
          const Eigen::Vector3d& shift = Eigen::Vector3d::Zero()) {
  std::vector<Eigen::Vector3d> V;
  std::vector<Eigen::Vector3i> F;
  for (int k = 0; k <= rings; ++k)
    for (int i = 0; i < around; ++i) {
      const double a = 2.0 * M_PI * i / around;
      V.push_back(scale * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), h * k / rings) +
                  shift);
    }
  auto id = [&](int i, int k) { return k * around + (i % around); };
  for (int k = 0; k < rings; ++k)
    for (int i = 0; i < around; ++i) {
      F.emplace_back(id(i, k), id(i + 1, k), id(i + 1, k + 1));
      F.emplace_back(id(i, k), id(i + 1, k + 1), id(i, k + 1));
    }
  return to_mesh(V, F);
}

/// Labels of tube faces: the band index k compared with the cut heights (in bands): the
/// label counts how many cuts lie below the face.
VectorXi tube_labels(int around, int rings, const std::vector<int>& cuts) {
  VectorXi out(2 * around * rings);
  for (int k = 0; k < rings; ++k)
    for (int i = 0; i < 2 * around; ++i) {
      int label = 0;
      for (const int c : cuts) label += k >= c ? 1 : 0;
      out[2 * around * k + i] = label;
    }
  return out;
}

// --- brute-force definitions, O(#F^2), for cross-checks ------------------------------------

double brute_rand_error(const Mesh& mesh, const VectorXi& a, const VectorXi& b, bool area) {
  const auto& w = mesh.face_areas();
  double dis = 0.0, total = 0.0;
  for (int i = 0; i < mesh.num_faces(); ++i)
    for (int j = i + 1; j < mesh.num_faces(); ++j) {
      const double pw = area ? w[i] * w[j] : 1.0;
      total += pw;
      if ((a[i] == a[j]) != (b[i] == b[j])) dis += pw;
    }
  return dis / total;
}

/// Area of {g : l1[g] == l1[f] and l2[g] != l2[f]} and of {g : l1[g] == l1[f]}.
std::pair<double, double> brute_region_diff(const Mesh& mesh, const VectorXi& l1,
                                            const VectorXi& l2, int f) {
  double diff = 0.0, region = 0.0;
  for (int g = 0; g < mesh.num_faces(); ++g)
    if (l1[g] == l1[f]) {
      region += mesh.face_areas()[g];
      if (l2[g] != l2[f]) diff += mesh.face_areas()[g];
    }
  return {diff, region};
}

meshseg::ConsistencyError brute_consistency(const Mesh& mesh, const VectorXi& a,
                                            const VectorXi& b) {
  double s12 = 0.0, s21 = 0.0, smin = 0.0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const auto [d12, r12] = brute_region_diff(mesh, a, b, f);
    const auto [d21, r21] = brute_region_diff(mesh, b, a, f);
    const double w = mesh.face_areas()[f];
    s12 += w * d12 / r12;
    s21 += w * d21 / r21;
    smin += w * std::min(d12 / r12, d21 / r21);
  }
  return {std::min(s12, s21) / mesh.total_area(), smin / mesh.total_area()};
}

/// D_H(x => y): for each segment of y, its area outside the segment of x it overlaps most.
double brute_directional_hamming(const Mesh& mesh, const VectorXi& x, const VectorXi& y) {
  std::map<int, std::map<int, double>> overlap;  // y label -> x label -> area
  std::map<int, double> y_area;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    overlap[y[f]][x[f]] += mesh.face_areas()[f];
    y_area[y[f]] += mesh.face_areas()[f];
  }
  double sum = 0.0;
  for (const auto& [ly, row] : overlap) {
    double best = 0.0;
    for (const auto& [lx, area] : row) best = std::max(best, area);
    sum += y_area[ly] - best;
  }
  return sum;
}

VectorXi random_labels(int n, int k, std::uint64_t seed) {
  std::uint64_t s = seed * 6364136223846793005ULL + 1442695040888963407ULL;
  VectorXi out(n);
  for (int i = 0; i < n; ++i) {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    out[i] = static_cast<int>((s >> 33) % static_cast<std::uint64_t>(k));
  }
  return out;
}

/// Number of distinct labels, and whether every segment is edge-connected (own BFS over the
/// face triangles, independent of the library).
std::pair<int, bool> segments_and_connected(const Mesh& mesh, const VectorXi& l) {
  const MatrixX3i& F = mesh.faces();
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      edge_faces[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  std::vector<std::vector<int>> nb(static_cast<std::size_t>(mesh.num_faces()));
  for (const auto& [e, fs] : edge_faces)
    if (fs.size() == 2) {
      nb[fs[0]].push_back(fs[1]);
      nb[fs[1]].push_back(fs[0]);
    }
  std::set<int> distinct(l.data(), l.data() + l.size());
  std::vector<char> seen(static_cast<std::size_t>(mesh.num_faces()), 0);
  int pieces = 0;
  for (int s = 0; s < mesh.num_faces(); ++s) {
    if (seen[s]) continue;
    ++pieces;
    std::vector<int> stack{s};
    seen[s] = 1;
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (const int g : nb[f])
        if (!seen[g] && l[g] == l[f]) {
          seen[g] = 1;
          stack.push_back(g);
        }
    }
  }
  return {static_cast<int>(distinct.size()), pieces == static_cast<int>(distinct.size())};
}

// --- hand-computed values on the 4-triangle strip ------------------------------------------
//
// Areas w = (1, 2, 3, 4), total 10. A = (0, 0, 1, 1), B = (0, 1, 1, 1), C = (0, 0, 1, 2).
// Contingency of (A, B): (A0,B0) = {f0} area 1, (A0,B1) = {f1} area 2, (A1,B1) = {f2,f3}
// area 7. Segment areas: A0 = 3, A1 = 7, B0 = 1, B1 = 9.

TEST(RandIndex, HandComputedStrip) {
  const Mesh m = strip4();
  const VectorXi A = labels({0, 0, 1, 1}), B = labels({0, 1, 1, 1});
  // Pairs: (0,1) A same B diff: disagree; (0,2) diff/diff; (0,3) diff/diff; (1,2) diff/same:
  // disagree; (1,3) diff/same: disagree; (2,3) same/same. 3 of 6 disagree.
  EXPECT_NEAR(meshseg::rand_index_error(m, A, B), 0.5, kTol);
  EXPECT_NEAR(meshseg::rand_index(m, A, B), 0.5, kTol);
  // Area-weighted: pair weights w_i w_j = 2, 3, 4, 6, 8, 12 (total 35); the disagreeing
  // pairs (0,1), (1,2), (1,3) weigh 2 + 6 + 8 = 16.
  meshseg::RandIndexOptions weighted;
  weighted.area_weighted = true;
  EXPECT_NEAR(meshseg::rand_index_error(m, A, B, weighted), 16.0 / 35.0, kTol);
  // A vs C: only (2,3) disagrees (A same, C diff): 1/6.
  EXPECT_NEAR(meshseg::rand_index_error(m, A, labels({0, 0, 1, 2})), 1.0 / 6.0, kTol);
}

TEST(HammingDistance, HandComputedStrip) {
  const Mesh m = strip4();
  const VectorXi A = labels({0, 0, 1, 1}), B = labels({0, 1, 1, 1});
  // D_H(A => B): B0 (area 1) best A0 (1): 0 left; B1 (9) best A1 (7): 2 left. Rm = 2/10.
  // D_H(B => A): A0 (3) best B1 (2): 1 left; A1 (7) inside B1: 0. Rf = 1/10. HD = 0.15.
  const auto h = meshseg::hamming_distance(m, A, B);
  EXPECT_NEAR(h.missing_rate, 0.2, kTol);
  EXPECT_NEAR(h.false_alarm_rate, 0.1, kTol);
  EXPECT_NEAR(h.distance, 0.15, kTol);
  // Swapping the roles swaps the two rates.
  const auto g = meshseg::hamming_distance(m, B, A);
  EXPECT_NEAR(g.missing_rate, 0.1, kTol);
  EXPECT_NEAR(g.false_alarm_rate, 0.2, kTol);
}

TEST(ConsistencyError, HandComputedStrip) {
  const Mesh m = strip4();
  const VectorXi A = labels({0, 0, 1, 1}), B = labels({0, 1, 1, 1});
  // E(A,B,f) = 1 - cell/|A(f)|: f0 1-1/3 = 2/3, f1 1-2/3 = 1/3, f2 = f3 = 0.
  // E(B,A,f) = 1 - cell/|B(f)|: f0 0, f1 1-2/9 = 7/9, f2 = f3 = 1-7/9 = 2/9.
  // Area-weighted sums: A->B 1*2/3 + 2*1/3 = 4/3; B->A 2*7/9 + 7*2/9 = 28/9.
  // GCE = min(4/3, 28/9) / 10 = 2/15. LCE = (1*0 + 2*1/3 + 3*0 + 4*0) / 10 = 1/15.
  const auto ce = meshseg::consistency_error(m, A, B);
  EXPECT_NEAR(ce.gce, 2.0 / 15.0, kTol);
  EXPECT_NEAR(ce.lce, 1.0 / 15.0, kTol);
  const auto swapped = meshseg::consistency_error(m, B, A);
  EXPECT_NEAR(swapped.gce, ce.gce, kTol);
  EXPECT_NEAR(swapped.lce, ce.lce, kTol);
}

TEST(OverlapIndex, HandComputedStrip) {
  const Mesh m = strip4();
  const VectorXi A = labels({0, 0, 1, 1}), B = labels({0, 1, 1, 1});
  // A0 (3): max(1, 2)/3 = 2/3; A1 (7): 7/7 = 1. Mean over A's regions: 5/6.
  EXPECT_NEAR(meshseg::overlap_index(m, A, B), 5.0 / 6.0, kTol);
  // B0 (1): 1/1; B1 (9): max(2, 7)/9 = 7/9. Mean: 8/9 (not symmetric).
  EXPECT_NEAR(meshseg::overlap_index(m, B, A), 8.0 / 9.0, kTol);
}

TEST(ProbabilisticRandIndex, HandComputedTwoGroundTruths) {
  const Mesh m = strip4();
  const VectorXi A = labels({0, 0, 1, 1}), B = labels({0, 1, 1, 1}), C = labels({0, 0, 1, 2});
  // p_ij over {B, C} and c_ij of A, pair by pair:
  // (0,1): p = 1/2, c = 1 -> 1/2   (0,2): p = 0, c = 0 -> 1   (0,3): p = 0, c = 0 -> 1
  // (1,2): p = 1/2, c = 0 -> 1/2   (1,3): p = 1/2, c = 0 -> 1/2   (2,3): p = 1/2, c = 1 -> 1/2
  // Sum 4 over 6 pairs: PRI = 2/3 (= mean of RI(A,B) = 1/2 and RI(A,C) = 5/6).
  EXPECT_NEAR(meshseg::probabilistic_rand_index(m, A, {B, C}), 2.0 / 3.0, kTol);
  // NPRI with E = 2/5: (2/3 - 2/5) / (1 - 2/5) = 4/9.
  EXPECT_NEAR(meshseg::normalized_probabilistic_rand_index(m, A, {B, C}, 0.4), 4.0 / 9.0,
              kTol);
  EXPECT_NEAR(meshseg::normalized_probabilistic_rand_index(m, A, {B, C}, 0.0), 2.0 / 3.0,
              kTol);
  // One ground truth: PRI = RI.
  EXPECT_NEAR(meshseg::probabilistic_rand_index(m, A, {B}), meshseg::rand_index(m, A, B),
              kTol);
  // A ground truth identical to the evaluated segmentation: NPRI = 1.
  EXPECT_NEAR(meshseg::normalized_probabilistic_rand_index(m, A, {A, A}, 0.3), 1.0, kTol);
}

TEST(ExpectedProbabilisticRandIndex, HandComputedCorpus) {
  const Mesh m = strip4();
  const VectorXi A = labels({0, 0, 1, 1}), B = labels({0, 1, 1, 1}), C = labels({0, 0, 1, 2});
  const VectorXi one = VectorXi::Zero(4);
  // Model 0: random {A}: PRI 2/3. Model 1: random {A, one}: PRI(one) = (RI(one,B) +
  // RI(one,C)) / 2 = (3/6 + 1/6) / 2 = 1/3, model mean (2/3 + 1/3)/2 = 1/2.
  // E = (2/3 + 1/2) / 2 = 7/12 (eq. 3.4: every model weighs the same).
  std::vector<meshseg::BaselineModel> corpus(2);
  corpus[0] = {&m, {B, C}, {A}};
  corpus[1] = {&m, {B, C}, {A, one}};
  EXPECT_NEAR(meshseg::expected_probabilistic_rand_index(corpus), 7.0 / 12.0, kTol);
}

// --- invariances ---------------------------------------------------------------------------

/// The score called `name` in evaluate_segmentation()'s output (NaN if there is none).
double score(const std::vector<meshseg::NamedScore>& scores, const std::string& name) {
  for (const auto& s : scores)
    if (s.name == name) return s.value;
  ADD_FAILURE() << "no score named " << name;
  return std::nan("");
}

TEST(EvaluateSegmentation, AveragesEachMetricOverTheHumans) {
  const Mesh m = strip4();
  const VectorXi A = labels({0, 0, 1, 1}), B = labels({0, 1, 1, 1});
  // S = A against the humans {A, B}: the mean of 0 (against A) and the hand-computed values
  // against B above.
  const auto scores = meshseg::evaluate_segmentation(m, A, {A, B}, 0.5);
  EXPECT_NEAR(score(scores, "rand_index_error"), 0.25, kTol);
  EXPECT_NEAR(score(scores, "cut_discrepancy"), meshseg::cut_discrepancy(m, A, B) / 2, kTol);
  EXPECT_EQ(score(scores, "cut_discrepancy_infinite_pairs"), 0.0);
  EXPECT_NEAR(score(scores, "hamming_distance"), 0.075, kTol);
  EXPECT_NEAR(score(scores, "hamming_missing_rate"), 0.1, kTol);
  EXPECT_NEAR(score(scores, "hamming_false_alarm_rate"), 0.05, kTol);
  EXPECT_NEAR(score(scores, "gce"), 1.0 / 15.0, kTol);
  EXPECT_NEAR(score(scores, "lce"), 1.0 / 30.0, kTol);
  EXPECT_NEAR(score(scores, "overlap_index"), 11.0 / 12.0, kTol);
  EXPECT_NEAR(score(scores, "pri"), 0.75, kTol);
  EXPECT_NEAR(score(scores, "npri"), 0.5, kTol);  // (0.75 - 0.5) / (1 - 0.5)
  // Without a corpus baseline there is no NPRI.
  EXPECT_TRUE(std::isnan(score(meshseg::evaluate_segmentation(m, A, {A, B}), "npri")));
}

TEST(EvaluateSegmentation, ReportsEveryTableMetricInOrder) {
  const Mesh m = strip4();
  const VectorXi A = labels({0, 0, 1, 1}), B = labels({0, 1, 1, 1}), C = labels({0, 0, 1, 2});
  const auto scores = meshseg::evaluate_segmentation(m, C, {A, B});
  std::size_t i = 0;
  for (const auto& metric : meshseg::segmentation_metrics()) {
    ASSERT_LT(i, scores.size());
    EXPECT_EQ(scores[i].name, metric.name);
    ASSERT_NE(metric.per_human == nullptr, metric.all_humans == nullptr) << metric.name;
    if (metric.per_human) {
      const double mean = (metric.per_human(m, C, A) + metric.per_human(m, C, B)) / 2;
      EXPECT_NEAR(scores[i].value, mean, kTol) << metric.name;
    }
    ++i;
    if (metric.mean_of_finite) {
      ASSERT_LT(i, scores.size());
      EXPECT_EQ(scores[i++].name, std::string(metric.name) + "_infinite_pairs");
    }
  }
  EXPECT_EQ(i, scores.size());
}

TEST(EvaluateSegmentation, InfiniteCutDiscrepanciesAreCountedNotAveraged) {
  const Mesh m = strip4();
  const VectorXi A = labels({0, 0, 1, 1}), one = labels({0, 0, 0, 0});
  // A has cuts and `one` none: CD(A, one) is infinite and left out; CD(A, A) = 0 remains.
  const auto some = meshseg::evaluate_segmentation(m, A, {A, one});
  EXPECT_EQ(score(some, "cut_discrepancy"), 0.0);
  EXPECT_EQ(score(some, "cut_discrepancy_infinite_pairs"), 1.0);
  // Against humans that all have cuts, one segment is infinitely far from every one of them.
  const auto all = meshseg::evaluate_segmentation(m, one, {A, A});
  EXPECT_TRUE(std::isinf(score(all, "cut_discrepancy")));
  EXPECT_EQ(score(all, "cut_discrepancy_infinite_pairs"), 2.0);
}

TEST(EvaluateSegmentation, RejectsMissingHumansAndWrongLengths) {
  const Mesh m = strip4();
  const VectorXi A = labels({0, 0, 1, 1});
  EXPECT_THROW(meshseg::evaluate_segmentation(m, A, {}), InvalidInput);
  EXPECT_THROW(meshseg::evaluate_segmentation(m, labels({0, 1}), {A}), InvalidInput);
  EXPECT_THROW(meshseg::evaluate_segmentation(m, A, {labels({0, 1, 2})}), InvalidInput);
  EXPECT_THROW(meshseg::evaluate_segmentation(m, A, {A}, 1.5), InvalidInput);
}

TEST(SegmentationMetrics, IdenticalSegmentationsScorePerfect) {
  const Mesh m = grid(8, 5);
  const VectorXi s = random_labels(m.num_faces(), 5, 3);
  EXPECT_EQ(meshseg::rand_index_error(m, s, s), 0.0);
  const auto h = meshseg::hamming_distance(m, s, s);
  EXPECT_NEAR(h.distance, 0.0, kTol);
  EXPECT_NEAR(h.missing_rate, 0.0, kTol);
  EXPECT_NEAR(h.false_alarm_rate, 0.0, kTol);
  const auto ce = meshseg::consistency_error(m, s, s);
  EXPECT_NEAR(ce.gce, 0.0, kTol);
  EXPECT_NEAR(ce.lce, 0.0, kTol);
  EXPECT_EQ(meshseg::cut_discrepancy(m, s, s), 0.0);
  EXPECT_NEAR(meshseg::overlap_index(m, s, s), 1.0, kTol);
  EXPECT_NEAR(meshseg::probabilistic_rand_index(m, s, {s, s}), 1.0, kTol);
}

TEST(SegmentationMetrics, LabelValuesDoNotMatter) {
  const Mesh m = grid(9, 4);
  const VectorXi a = random_labels(m.num_faces(), 4, 11);
  const VectorXi b = random_labels(m.num_faces(), 6, 12);
  // Permuted, negative, and far-apart labels (the sparse relabelling path).
  const int map_a[4] = {std::numeric_limits<int>::min(), 7, -3, std::numeric_limits<int>::max()};
  const int map_b[6] = {5, 4, 3, 2, 1, 0};
  VectorXi a2(a.size()), b2(b.size());
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    a2[i] = map_a[a[i]];
    b2[i] = map_b[b[i]];
  }
  EXPECT_NEAR(meshseg::rand_index_error(m, a, b), meshseg::rand_index_error(m, a2, b2), kTol);
  const auto h = meshseg::hamming_distance(m, a, b), h2 = meshseg::hamming_distance(m, a2, b2);
  EXPECT_NEAR(h.missing_rate, h2.missing_rate, kTol);
  EXPECT_NEAR(h.false_alarm_rate, h2.false_alarm_rate, kTol);
  const auto c = meshseg::consistency_error(m, a, b), c2 = meshseg::consistency_error(m, a2, b2);
  EXPECT_NEAR(c.gce, c2.gce, kTol);
  EXPECT_NEAR(c.lce, c2.lce, kTol);
  EXPECT_NEAR(meshseg::overlap_index(m, a, b), meshseg::overlap_index(m, a2, b2), kTol);
  EXPECT_NEAR(meshseg::cut_discrepancy(m, a, b), meshseg::cut_discrepancy(m, a2, b2), kTol);
  EXPECT_NEAR(meshseg::probabilistic_rand_index(m, a, {b, a}),
              meshseg::probabilistic_rand_index(m, a2, {b2, a}), kTol);
}

TEST(SegmentationMetrics, ContingencyFormulasMatchBruteForce) {
  // Unequal face areas, so that area weighting is really exercised.
  std::vector<Eigen::Vector3d> V;
  std::vector<Eigen::Vector3i> F;
  append_grid(10, 6, 0.0, V, F);
  for (auto& p : V) p.x() = p.x() * p.x() / 3.0 + p.y() * 0.1;
  const Mesh m = to_mesh(V, F);
  meshseg::RandIndexOptions weighted;
  weighted.area_weighted = true;
  for (std::uint64_t seed = 0; seed < 6; ++seed) {
    const VectorXi a = random_labels(m.num_faces(), 2 + static_cast<int>(seed), seed);
    const VectorXi b = random_labels(m.num_faces(), 7 - static_cast<int>(seed), seed + 100);
    EXPECT_NEAR(meshseg::rand_index_error(m, a, b), brute_rand_error(m, a, b, false), kTol);
    EXPECT_NEAR(meshseg::rand_index_error(m, a, b, weighted), brute_rand_error(m, a, b, true),
                kTol);
    const auto ce = meshseg::consistency_error(m, a, b);
    const auto ref = brute_consistency(m, a, b);
    EXPECT_NEAR(ce.gce, ref.gce, kTol);
    EXPECT_NEAR(ce.lce, ref.lce, kTol);
    const auto h = meshseg::hamming_distance(m, a, b);
    EXPECT_NEAR(h.missing_rate, brute_directional_hamming(m, a, b) / m.total_area(), kTol);
    EXPECT_NEAR(h.false_alarm_rate, brute_directional_hamming(m, b, a) / m.total_area(), kTol);
    const VectorXi c = random_labels(m.num_faces(), 3, seed + 200);
    EXPECT_NEAR(meshseg::probabilistic_rand_index(m, a, {b, c}, weighted),
                1.0 - 0.5 * (brute_rand_error(m, a, b, true) + brute_rand_error(m, a, c, true)),
                kTol);
  }
}

// --- degenerate segmentations (thesis 3.3.2, 3.4.1) ----------------------------------------

TEST(SegmentationMetrics, DegenerateSegmentationsAgainstEqualBands) {
  // Ground truth: k = 4 vertical bands of 3 columns each on a 12 x 5 grid, N = 120 faces,
  // 30 per band, all of equal area.
  const int nx = 12, ny = 5, k = 4;
  const Mesh m = grid(nx, ny);
  const int n = m.num_faces();
  const std::vector<int> col = grid_columns(nx, ny);
  VectorXi gt(n), one = VectorXi::Zero(n), each(n);
  for (int f = 0; f < n; ++f) {
    gt[f] = col[f] / (nx / k);
    each[f] = f;
  }
  const double pairs = n * (n - 1) / 2.0;
  const double same_gt = k * (n / k) * (n / k - 1) / 2.0;

  // Rand Index: one segment disagrees on every pair the bands separate (error about
  // 1 - 1/k), one face per segment on every pair they join (about 1/k).
  EXPECT_NEAR(meshseg::rand_index_error(m, one, gt), 1.0 - same_gt / pairs, kTol);
  EXPECT_NEAR(meshseg::rand_index_error(m, each, gt), same_gt / pairs, kTol);
  EXPECT_GT(meshseg::rand_index_error(m, one, gt), 0.7);

  // GCE and LCE are 0 for both: each is a refinement relation (the degeneracy the thesis
  // criticises).
  for (const VectorXi* s : {&one, &each}) {
    const auto ce = meshseg::consistency_error(m, *s, gt);
    EXPECT_NEAR(ce.gce, 0.0, kTol);
    EXPECT_NEAR(ce.lce, 0.0, kTol);
  }

  // Hamming: one segment misses nothing by these formulas but has Rf = 1 - 1/k; one face
  // per segment has Rf = 0 and Rm = 1 - k/N (each band keeps one face of its best match).
  const auto h_one = meshseg::hamming_distance(m, one, gt);
  EXPECT_NEAR(h_one.missing_rate, 0.0, kTol);
  EXPECT_NEAR(h_one.false_alarm_rate, 1.0 - 1.0 / k, kTol);
  const auto h_each = meshseg::hamming_distance(m, each, gt);
  EXPECT_NEAR(h_each.false_alarm_rate, 0.0, kTol);
  EXPECT_NEAR(h_each.missing_rate, 1.0 - static_cast<double>(k) / n, kTol);

  // Overlap index: one face per segment scores a perfect 1 against anything (thesis 3.3.2);
  // one segment overlaps its best band by 1/k.
  EXPECT_NEAR(meshseg::overlap_index(m, each, gt), 1.0, kTol);
  EXPECT_NEAR(meshseg::overlap_index(m, one, gt), 1.0 / k, kTol);

  // Cut Discrepancy: no cut against cuts is +infinity; no cut against no cut is 0.
  EXPECT_TRUE(std::isinf(meshseg::cut_discrepancy(m, one, gt)));
  EXPECT_EQ(meshseg::cut_discrepancy(m, one, VectorXi::Constant(n, 5)), 0.0);
  // One face per segment puts a cut on every interior edge: every vertex is a cut point.
  EXPECT_GT(meshseg::cut_discrepancy(m, each, gt), 0.0);
}

// --- Cut Discrepancy on a tube -------------------------------------------------------------

/// Average distance from the open cylinder's surface to its centre:
/// (1/h) * integral_{-h/2}^{h/2} sqrt(r^2 + z^2) dz.
double tube_average_radius(double r, double h) {
  const double z = h / 2.0;
  return (2.0 / h) * (0.5 * z * std::sqrt(r * r + z * z) + 0.5 * r * r * std::asinh(z / r));
}

TEST(CutDiscrepancy, TubeCutAtTwoHeights) {
  const double r = 1.0, h = 4.0;
  const int around = 128, rings = 40;
  const Mesh m = tube(r, h, around, rings);
  const double dz = h / rings;
  // Cut at ring 12 vs ring 17: every cut vertex is 5 rings from the other cut, along a
  // vertical edge path, so DCD = 5 dz each way; CD = 10 dz / avgRadius (in the normalised
  // mesh's units both distances shrink alike, so the ratio is in input units).
  const VectorXi a = tube_labels(around, rings, {12}), b = tube_labels(around, rings, {17});
  const double expected = 2.0 * 5.0 * dz / tube_average_radius(r, h);
  const double cd = meshseg::cut_discrepancy(m, a, b);
  EXPECT_NEAR(cd, expected, 1e-3 * expected);
  EXPECT_NEAR(meshseg::cut_discrepancy(m, b, a), cd, kTol);
  // A refinement: cuts at 12 and 17 vs a cut at 12. Half of the first's cut vertices are
  // 5 dz away, the other's are all on a cut: CD = (2.5 dz + 0) / avgRadius.
  const VectorXi ab = tube_labels(around, rings, {12, 17});
  EXPECT_NEAR(meshseg::cut_discrepancy(m, ab, a), 0.25 * cd, 1e-12 * cd);
  // Invariant to scale and placement.
  const Mesh moved = tube(r, h, around, rings, 7.3, Eigen::Vector3d(3.0, -1.0, 20.0));
  EXPECT_NEAR(meshseg::cut_discrepancy(moved, a, b), cd, 1e-10 * cd);
}

TEST(CutDiscrepancy, CutOnOtherComponentIsInfinitelyFar) {
  std::vector<Eigen::Vector3d> V;
  std::vector<Eigen::Vector3i> F;
  append_grid(4, 2, 0.0, V, F);
  append_grid(4, 2, 10.0, V, F);
  const Mesh m = to_mesh(V, F);
  const int half = m.num_faces() / 2;
  VectorXi a = VectorXi::Zero(m.num_faces()), b = VectorXi::Zero(m.num_faces());
  a[0] = 1;     // a cut in the first grid only
  b[half] = 1;  // a cut in the second grid only
  EXPECT_TRUE(std::isinf(meshseg::cut_discrepancy(m, a, b)));
  b[0] = 1;  // now both have the first grid's cut too, but a has none on the second
  EXPECT_TRUE(std::isinf(meshseg::cut_discrepancy(m, a, b)));
  a[half] = 1;
  EXPECT_EQ(meshseg::cut_discrepancy(m, a, b), 0.0);
}

// --- random region growing -----------------------------------------------------------------

TEST(RandomRegionGrowing, ExactlyNConnectedSegmentsCoveringAllFaces) {
  const Mesh m = grid(20, 10);
  for (const int n : {1, 2, 7, 50, m.num_faces()}) {
    const VectorXi s = meshseg::random_region_growing_segmentation(m, n, 42);
    ASSERT_EQ(s.size(), m.num_faces());
    EXPECT_GE(s.minCoeff(), 0);
    EXPECT_LT(s.maxCoeff(), n);
    const auto [count, connected] = segments_and_connected(m, s);
    EXPECT_EQ(count, n);
    EXPECT_TRUE(connected) << "n = " << n;
  }
}

TEST(RandomRegionGrowing, DeterministicPerSeed) {
  const Mesh m = grid(15, 8);
  const VectorXi s1 = meshseg::random_region_growing_segmentation(m, 6, 7);
  const VectorXi s2 = meshseg::random_region_growing_segmentation(m, 6, 7);
  EXPECT_EQ(s1, s2);
  int differing_seeds = 0;
  for (std::uint64_t seed = 8; seed < 13; ++seed)
    if (meshseg::random_region_growing_segmentation(m, 6, seed) != s1) ++differing_seeds;
  EXPECT_GE(differing_seeds, 4);
}

TEST(RandomRegionGrowing, SeveralComponents) {
  std::vector<Eigen::Vector3d> V;
  std::vector<Eigen::Vector3i> F;
  append_grid(5, 3, 0.0, V, F);
  append_grid(5, 3, 10.0, V, F);
  append_grid(2, 1, 20.0, V, F);
  const Mesh m = to_mesh(V, F);
  EXPECT_THROW(meshseg::random_region_growing_segmentation(m, 2, 0), InvalidInput);
  for (const int n : {3, 4, 20}) {
    const VectorXi s = meshseg::random_region_growing_segmentation(m, n, 5);
    const auto [count, connected] = segments_and_connected(m, s);
    EXPECT_EQ(count, n);
    EXPECT_TRUE(connected);  // so no segment spans two components
  }
}

TEST(RandomRegionGrowing, BaselineSegmentationsFollowGroundTruthCount) {
  const Mesh m = grid(10, 10);
  const std::vector<int> col = grid_columns(10, 10);
  VectorXi g2(m.num_faces()), g3(m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f) {
    g2[f] = col[f] < 5 ? 0 : 1;
    g3[f] = col[f] / 4;  // columns 0-3, 4-7, 8-9
  }
  meshseg::RandomBaselineOptions opt;
  opt.samples_per_model = 3;
  opt.seed = 99;
  const auto segs = meshseg::random_baseline_segmentations(m, {g2, g3}, opt);
  ASSERT_EQ(segs.size(), 3u);
  for (const VectorXi& s : segs) EXPECT_EQ(segments_and_connected(m, s).first, 3);  // round(2.5)
  EXPECT_NE(segs[0], segs[1]);
  EXPECT_EQ(segs, meshseg::random_baseline_segmentations(m, {g2, g3}, opt));
  opt.num_segments = 9;
  for (const VectorXi& s : meshseg::random_baseline_segmentations(m, {g2, g3}, opt))
    EXPECT_EQ(segments_and_connected(m, s).first, 9);
  // The baseline is below what the ground truths score against each other.
  std::vector<meshseg::BaselineModel> corpus{{&m, {g2, g3}, segs}};
  const double expected = meshseg::expected_probabilistic_rand_index(corpus);
  EXPECT_GT(expected, 0.0);
  EXPECT_LT(expected, meshseg::probabilistic_rand_index(m, g2, {g2, g3}));
}

// --- bad input -----------------------------------------------------------------------------

/// Expects `call` to throw InvalidInput whose message contains `needle`.
template <class Call>
void expect_invalid(Call call, const std::string& needle) {
  try {
    call();
    FAIL() << "no error, expected one mentioning '" << needle << "'";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(SegmentationMetrics, RejectsBadInput) {
  const Mesh m = strip4();
  const VectorXi ok = labels({0, 0, 1, 1}), short_ = labels({0, 1, 1});
  expect_invalid([&] { meshseg::rand_index_error(m, short_, ok); },
                 "segmentation has 3 labels but the mesh has 4 faces");
  expect_invalid([&] { meshseg::rand_index(m, ok, short_); }, "ground_truth has 3 labels");
  expect_invalid([&] { meshseg::cut_discrepancy(m, ok, short_); }, "ground_truth");
  expect_invalid([&] { meshseg::hamming_distance(m, short_, ok); }, "segmentation");
  expect_invalid([&] { meshseg::consistency_error(m, ok, short_); }, "ground_truth");
  expect_invalid([&] { meshseg::overlap_index(m, short_, ok); }, "segmentation");
  expect_invalid([&] { meshseg::probabilistic_rand_index(m, ok, {}); },
                 "ground_truths is empty");
  expect_invalid([&] { meshseg::probabilistic_rand_index(m, ok, {ok, short_}); },
                 "ground_truths[1] has 3 labels");
  expect_invalid([&] { meshseg::probabilistic_rand_index(m, short_, {ok}); }, "segmentation");
  for (const double e : {1.0, -0.1, std::numeric_limits<double>::quiet_NaN()})
    expect_invalid([&] { meshseg::normalized_probabilistic_rand_index(m, ok, {ok}, e); },
                   "expected_pri");
  expect_invalid([&] { meshseg::normalized_probabilistic_rand_index(m, ok, {}, 0.2); },
                 "ground_truths is empty");
  for (const int n : {0, -1, 5})
    expect_invalid([&] { meshseg::random_region_growing_segmentation(m, n, 0); },
                   "num_segments is " + std::to_string(n));
  meshseg::RandomBaselineOptions bad;
  bad.samples_per_model = 0;
  expect_invalid([&] { meshseg::random_baseline_segmentations(m, {ok}, bad); },
                 "samples_per_model");
  bad = {};
  bad.num_segments = -2;
  expect_invalid([&] { meshseg::random_baseline_segmentations(m, {ok}, bad); },
                 "num_segments is -2");
  bad.num_segments = 9;
  expect_invalid([&] { meshseg::random_baseline_segmentations(m, {ok}, bad); },
                 "num_segments is 9");
  expect_invalid([&] { meshseg::random_baseline_segmentations(m, {}, {}); },
                 "ground_truths is empty");
  expect_invalid([&] { meshseg::expected_probabilistic_rand_index({}); }, "corpus is empty");
  expect_invalid([&] { meshseg::expected_probabilistic_rand_index({{nullptr, {ok}, {ok}}}); },
                 "corpus[0].mesh is null");
  expect_invalid(
      [&] { meshseg::expected_probabilistic_rand_index({{&m, {ok}, {ok}}, {&m, {ok}, {}}}); },
      "corpus[1].random_segmentations is empty");
  expect_invalid([&] { meshseg::expected_probabilistic_rand_index({{&m, {}, {ok}}}); },
                 "corpus[0].ground_truths is empty");
  expect_invalid([&] { meshseg::expected_probabilistic_rand_index({{&m, {ok}, {short_}}}); },
                 "corpus[0].random_segmentations[0] has 3 labels");
}

TEST(SegmentationMetrics, RejectsZeroAreaForAreaMetrics) {
  // Collinear vertices: a valid mesh (bounding box > 0) with zero total area.
  MatrixX3d V(3, 3);
  V << 0, 0, 0, 1, 0, 0, 2, 0, 0;
  MatrixX3i F(1, 3);
  F << 0, 1, 2;
  const Mesh m = Mesh::from_arrays(V, F);
  const VectorXi s = VectorXi::Zero(1);
  expect_invalid([&] { meshseg::hamming_distance(m, s, s); }, "zero total area");
  expect_invalid([&] { meshseg::consistency_error(m, s, s); }, "zero total area");
  expect_invalid([&] { meshseg::overlap_index(m, s, s); }, "zero total area");
  expect_invalid([&] { meshseg::cut_discrepancy(m, s, s); }, "zero total area");
  // Pair counting needs no area; a single face has no pair, so nothing disagrees.
  EXPECT_EQ(meshseg::rand_index(m, s, s), 1.0);
}

// --- Princeton benchmark, model 1 (shared data) --------------------------------------------

std::filesystem::path princeton_dir() {
  return std::filesystem::path(MESHSEG_SHARED_DATA) / "princeton-seg";
}

/// Minimal OFF reader for the benchmark's files (`OFF`, counts, vertices, `3 i j k` faces).
Mesh read_off(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string magic;
  int nv = 0, nf = 0, ne = 0;
  in >> magic >> nv >> nf >> ne;
  if (magic != "OFF" || !in) throw std::runtime_error("not an OFF file: " + path.string());
  MatrixX3d V(nv, 3);
  MatrixX3i F(nf, 3);
  for (int i = 0; i < nv; ++i) in >> V(i, 0) >> V(i, 1) >> V(i, 2);
  for (int i = 0; i < nf; ++i) {
    int k = 0;
    in >> k >> F(i, 0) >> F(i, 1) >> F(i, 2);
    if (k != 3) throw std::runtime_error("non-triangle face in " + path.string());
  }
  if (!in) throw std::runtime_error("truncated OFF file: " + path.string());
  return Mesh::from_arrays(V, F);
}

VectorXi read_seg(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<int> values;
  for (int v; in >> v;) values.push_back(v);
  return Eigen::Map<const VectorXi>(values.data(), static_cast<Eigen::Index>(values.size()));
}

TEST(SegmentationMetricsPrinceton, HumansOnModel1) {
  const auto dir = princeton_dir();
  if (!std::filesystem::exists(dir / "off" / "1.off"))
    GTEST_SKIP() << "Princeton data not found at " << dir << " (MESHSEG_SHARED_DATA)";
  const Mesh mesh = read_off(dir / "off" / "1.off");
  std::vector<VectorXi> humans;
  for (int k = 0;; ++k) {
    const auto p = dir / "seg" / "Benchmark" / "1" / ("1_" + std::to_string(k) + ".seg");
    if (!std::filesystem::exists(p)) break;
    humans.push_back(read_seg(p));
  }
  ASSERT_GE(humans.size(), 2u);

  double ri = 0.0, cd = 0.0, hd = 0.0, gce = 0.0, lce = 0.0;
  int pairs = 0;
  for (std::size_t i = 0; i < humans.size(); ++i)
    for (std::size_t j = i + 1; j < humans.size(); ++j) {
      ri += meshseg::rand_index_error(mesh, humans[i], humans[j]);
      cd += meshseg::cut_discrepancy(mesh, humans[i], humans[j]);
      hd += meshseg::hamming_distance(mesh, humans[i], humans[j]).distance;
      const auto ce = meshseg::consistency_error(mesh, humans[i], humans[j]);
      gce += ce.gce;
      lce += ce.lce;
      ++pairs;
    }
  ri /= pairs;
  std::printf(
      "Princeton model 1, %zu humans, mean over %d pairs: 1-RI %.4f  CD %.4f  HD %.4f  "
      "GCE %.4f  LCE %.4f\n",
      humans.size(), pairs, ri, cd / pairs, hd / pairs, gce / pairs, lce / pairs);
  // The paper reports about 0.103 for humans over the whole benchmark.
  EXPECT_GT(ri, 0.0);
  EXPECT_LT(ri, 0.3);

  // Humans agree with each other better than random segmentations do: the leave-one-out
  // NPRI of each human against the others, with this model's random baseline, is positive.
  meshseg::RandomBaselineOptions opt;
  opt.samples_per_model = 4;
  std::vector<meshseg::BaselineModel> corpus{
      {&mesh, humans, meshseg::random_baseline_segmentations(mesh, humans, opt)}};
  const double expected = meshseg::expected_probabilistic_rand_index(corpus);
  double npri = 0.0;
  for (std::size_t i = 0; i < humans.size(); ++i) {
    std::vector<VectorXi> others;
    for (std::size_t j = 0; j < humans.size(); ++j)
      if (j != i) others.push_back(humans[j]);
    npri += meshseg::normalized_probabilistic_rand_index(mesh, humans[i], others, expected);
  }
  npri /= static_cast<double>(humans.size());
  std::printf("Princeton model 1: E[3D-PRI] (random, %d segments) %.4f, humans' mean NPRI %.4f\n",
              segments_and_connected(mesh, corpus[0].random_segmentations[0]).first,
              expected, npri);
  EXPECT_GT(npri, 0.0);
}

}  // namespace
