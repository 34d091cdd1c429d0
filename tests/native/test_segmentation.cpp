// The on-line pipeline of thesis 4.3.2 on procedural meshes with a synthetic edge function whose
// true boundaries are known.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <set>

#include "meshseg/edge_features.h"
#include "meshseg/errors.h"
#include "meshseg/segmentation.h"
#include "procedural_meshes.h"
#include "segmentation_fixtures.h"

namespace {

using namespace meshseg;

/// H(e) = +1 on edges whose midpoint satisfies `boundary`, -1 elsewhere.
VectorXd edge_function(const Mesh& mesh,
                       const std::function<bool(const Eigen::Vector3d&)>& boundary) {
  VectorXd H(mesh.num_edges());
  for (int e = 0; e < mesh.num_edges(); ++e) {
    const Eigen::Vector3d mid =
        0.5 * (mesh.positions().row(mesh.edges()(e, 0)) + mesh.positions().row(mesh.edges()(e, 1)))
                  .transpose();
    H(e) = boundary(mid) ? 1.0 : -1.0;
  }
  return H;
}

Mesh tube() { return test::segmentation_tube(); }
using test::keep_convex_loops;

/// keep_convex_loops without the learned merge: for tests of the loop stages whose synthetic H
/// (a boundary completed through H = -1) the merge's score rightly calls weak.
SegmentationOptions loops_as_found() {
  SegmentationOptions options = keep_convex_loops();
  options.merge_weak_boundaries = false;
  return options;
}

/// Every loop is a simple closed edge path on the mesh.
void expect_valid_loops(const Mesh& mesh, const Segmentation& s) {
  for (const auto& loop : s.boundary_loops) {
    ASSERT_GE(loop.size(), 3u);
    std::set<int> distinct(loop.begin(), loop.end());
    EXPECT_EQ(distinct.size(), loop.size()) << "loop repeats a vertex";
    for (size_t i = 0; i < loop.size(); ++i) {
      const auto h = mesh.om().find_halfedge(mesh.om().vertex_handle(loop[i]),
                                             mesh.om().vertex_handle(loop[(i + 1) % loop.size()]));
      EXPECT_TRUE(h.is_valid()) << "loop step " << i << " is not a mesh edge";
    }
  }
  ASSERT_EQ(s.labels.face_labels.size(), mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    EXPECT_GE(s.labels.face_labels(f), 0);
    EXPECT_LT(s.labels.face_labels(f), s.labels.num_segments);
  }
}

/// Fraction of faces whose label agrees with the side (z > cut) they lie on, best over the
/// two ways of naming the sides.
double side_agreement(const Mesh& mesh, const Labels& labels, double cut) {
  int agree = 0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    double z = 0;
    for (int k = 0; k < 3; ++k) z += mesh.positions()(mesh.faces()(f, k), 2) / 3.0;
    agree += (z > cut) == (labels.face_labels(f) == labels.face_labels(0));
  }
  const double a = static_cast<double>(agree) / mesh.num_faces();
  return std::max(a, 1.0 - a);
}

TEST(Segmentation, RingBandGivesOneLoopAndTwoSegments) {
  const Mesh mesh = tube();
  const VectorXd H =
      edge_function(mesh, [](const Eigen::Vector3d& p) { return std::abs(p.z()) < 0.1; });
  const auto s = segment(mesh, H, keep_convex_loops());
  expect_valid_loops(mesh, s);
  EXPECT_EQ(s.num_regions, 1);
  ASSERT_EQ(s.boundary_loops.size(), 1u);
  EXPECT_EQ(s.labels.num_segments, 2);
  for (const int v : s.boundary_loops[0]) EXPECT_LT(std::abs(mesh.positions()(v, 2)), 0.1);
  EXPECT_GT(side_agreement(mesh, s.labels, 0.0), 0.97);
  EXPECT_TRUE(s.warnings.empty());
}

TEST(Segmentation, ThinningKeepsARingClosedAndABandOpen) {
  const Mesh mesh = tube();
  const VectorXd ring =
      edge_function(mesh, [](const Eigen::Vector3d& p) { return std::abs(p.z()) < 0.15; });
  const auto regions = interest_regions(mesh, ring);
  ASSERT_EQ(regions.size(), 1u);
  const auto thinned = thin_region(mesh, ring, regions[0]);
  // Peeling opens every filled triangle: what is left is a graph of mesh edges, no triangle.
  EXPECT_LT(thinned.size(), regions[0].size() / 2);
  const auto contours = prune_branches(mesh, ring, thinned);
  ASSERT_EQ(contours.size(), 1u);
  EXPECT_TRUE(contours[0].closed);
  EXPECT_GE(contours[0].vertices.size(), 32u);

  // A band along the length (|y| small, x > 0, |z| < 1.5): an open path along z.
  const VectorXd band = edge_function(mesh, [](const Eigen::Vector3d& p) {
    return p.x() > 0.3 && std::abs(p.y()) < 0.2 && std::abs(p.z()) < 1.5;
  });
  const auto band_regions = interest_regions(mesh, band);
  ASSERT_EQ(band_regions.size(), 1u);
  const auto paths = prune_branches(mesh, band, thin_region(mesh, band, band_regions[0]));
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_FALSE(paths[0].closed);
  const double length = std::abs(mesh.positions()(paths[0].vertices.front(), 2) -
                                 mesh.positions()(paths[0].vertices.back(), 2));
  EXPECT_GT(length, 2.5);
}

TEST(Segmentation, HalfRingIsCompletedAroundTheBack) {
  const Mesh mesh = tube();
  const VectorXd H = edge_function(
      mesh, [](const Eigen::Vector3d& p) { return std::abs(p.z()) < 0.1 && p.x() > 0.05; });
  const auto s = segment(mesh, H, loops_as_found());
  expect_valid_loops(mesh, s);
  ASSERT_EQ(s.boundary_loops.size(), 1u);
  EXPECT_EQ(s.labels.num_segments, 2);
  // The loop goes all the way round: it has vertices with x < -0.4.
  bool reaches_back = false;
  for (const int v : s.boundary_loops[0]) reaches_back |= mesh.positions()(v, 0) < -0.4;
  EXPECT_TRUE(reaches_back);
  EXPECT_GT(side_agreement(mesh, s.labels, 0.0), 0.9);
}

TEST(Segmentation, TwoBandsGiveThreeSegmentsAndThresholdControlsThem) {
  const Mesh mesh = tube();
  VectorXd H =
      edge_function(mesh, [](const Eigen::Vector3d& p) { return std::abs(p.z() - 0.8) < 0.1; });
  const VectorXd other =
      edge_function(mesh, [](const Eigen::Vector3d& p) { return std::abs(p.z() + 0.8) < 0.1; });
  H = H.cwiseMax(0.5 * other);  // the second band is weaker: 0.5 instead of 1
  const auto both = segment(mesh, H, keep_convex_loops());
  expect_valid_loops(mesh, both);
  EXPECT_EQ(both.labels.num_segments, 3);
  SegmentationOptions strict = keep_convex_loops();
  strict.threshold = 0.7;
  EXPECT_EQ(segment(mesh, H, strict).labels.num_segments, 2);
  strict.threshold = 2.0;
  const auto none = segment(mesh, H, strict);
  EXPECT_EQ(none.labels.num_segments, 1);
  EXPECT_TRUE(none.boundary_loops.empty());
}

// Level selection keeps the threshold whose boundaries carry the most H: a weak half ring whose
// completion runs through H = -1 is a loss, a weak full ring is a gain.
TEST(Segmentation, LevelSelectionKeepsTheBoundariesWithMostEvidence) {
  const Mesh mesh = tube();
  const VectorXd strong =
      edge_function(mesh, [](const Eigen::Vector3d& p) { return std::abs(p.z() - 0.8) < 0.1; });
  const VectorXd weak_half = edge_function(
      mesh, [](const Eigen::Vector3d& p) { return std::abs(p.z() + 0.8) < 0.1 && p.x() > 0.05; });
  const VectorXd weak_full =
      edge_function(mesh, [](const Eigen::Vector3d& p) { return std::abs(p.z() + 0.8) < 0.1; });
  const auto with_weak = [&](const VectorXd& weak) {
    VectorXd H = VectorXd::Constant(mesh.num_edges(), -1.0);
    for (int e = 0; e < mesh.num_edges(); ++e) {
      if (weak(e) > 0) H(e) = 0.03;
      if (strong(e) > 0) H(e) = 0.5;
    }
    return H;
  };
  SegmentationOptions single = loops_as_found();
  single.levels = 1;

  const VectorXd half = with_weak(weak_half);
  const auto at_zero = segment(mesh, half, single);
  EXPECT_EQ(at_zero.labels.num_segments, 3);  // the half ring is completed round the back
  EXPECT_DOUBLE_EQ(at_zero.threshold, 0.0);
  SegmentationOptions from_zero = loops_as_found();  // levels 0, 0.05, ...
  from_zero.threshold = 0.1;
  ASSERT_DOUBLE_EQ(level_thresholds(from_zero).front(), 0.0);
  const auto chosen = segment(mesh, half, from_zero);
  expect_valid_loops(mesh, chosen);
  EXPECT_EQ(chosen.labels.num_segments, 2);
  EXPECT_DOUBLE_EQ(chosen.threshold, 0.05);
  EXPECT_GT(chosen.boundary_evidence, at_zero.boundary_evidence);
  EXPECT_NEAR(chosen.boundary_evidence, boundary_evidence(mesh, half, chosen.boundary_loops), 1e-12);
  EXPECT_GT(side_agreement(mesh, chosen.labels, 0.8), 0.97);

  const auto full = segment(mesh, with_weak(weak_full), from_zero);
  EXPECT_EQ(full.labels.num_segments, 3);
  EXPECT_DOUBLE_EQ(full.threshold, 0.0);
  // By default two levels lie below the threshold; they see the same regions as 0 here, and
  // the lowest level wins a tie.
  const auto below = segment(mesh, with_weak(weak_full), loops_as_found());
  EXPECT_EQ(below.labels.num_segments, 3);
  EXPECT_NEAR(below.threshold, -0.1, 1e-12);

  SegmentationOptions bad;
  bad.levels = 0;
  EXPECT_THROW(segment(mesh, half, bad), InvalidInput);
  bad.levels = 3;
  bad.threshold = std::nan("");
  EXPECT_THROW(segment(mesh, half, bad), InvalidInput);
}

/// The tube's ring of vertices at height z, in angular order: a closed edge path.
VertexPath ring_loop(const Mesh& mesh, double z) {
  std::vector<std::pair<double, int>> ring;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const Eigen::Vector3d p = mesh.positions().row(v).transpose();
    if (std::abs(p.z() - z) < 1e-6 && std::hypot(p.x(), p.y()) > 0.49)
      ring.emplace_back(std::atan2(p.y(), p.x()), v);
  }
  std::sort(ring.begin(), ring.end());
  VertexPath loop;
  for (const auto& [angle, v] : ring) loop.push_back(v);
  return loop;
}

TEST(Segmentation, StrongLoopsOfOtherLevelsJoinTheKeptOnes) {
  const Mesh mesh = tube();
  const double ring = 1.0 / 16.0;  // the tube's ring spacing
  // H on the edges of five rings, -1 elsewhere.
  const std::vector<std::pair<double, double>> ring_h = {
      {-1.0, 0.5}, {-1.0 + ring, 0.9}, {0.0, 0.3}, {ring, 0.6}, {1.0, 0.05}};
  VectorXd H = VectorXd::Constant(mesh.num_edges(), -1.0);
  for (int e = 0; e < mesh.num_edges(); ++e) {
    const double za = mesh.positions()(mesh.edges()(e, 0), 2);
    const double zb = mesh.positions()(mesh.edges()(e, 1), 2);
    for (const auto& [z, h] : ring_h)
      if (std::abs(za - z) < 1e-6 && std::abs(zb - z) < 1e-6) H(e) = h;
  }
  const VertexPath kept = ring_loop(mesh, -1.0);
  ASSERT_EQ(kept.size(), 32u);
  // Loops other levels found: one alongside the kept loop (stronger, yet the kept level comes
  // first), two alongside each other (the stronger wins), one too weak to be added.
  const std::vector<VertexPath> others = {ring_loop(mesh, -1.0 + ring), ring_loop(mesh, 0.0),
                                          ring_loop(mesh, ring), ring_loop(mesh, 1.0)};
  const auto added = add_strong_loops(mesh, H, {kept}, others);
  ASSERT_EQ(added.size(), 2u);
  EXPECT_EQ(added[0], kept);
  EXPECT_EQ(added[1], others[2]);
  // Above the bar of 0.1, the weak ring gets in after the strong one.
  VectorXd stronger = H;
  for (int e = 0; e < mesh.num_edges(); ++e)
    if (H(e) == 0.05) stronger(e) = 0.12;
  const auto lower = add_strong_loops(mesh, stronger, {kept}, others);
  ASSERT_EQ(lower.size(), 3u);
  EXPECT_EQ(lower[2], others[3]);

  VertexPath broken = others[1];
  std::swap(broken[3], broken[10]);
  EXPECT_THROW(add_strong_loops(mesh, H, {kept}, {broken}), InvalidInput);
  EXPECT_THROW(add_strong_loops(mesh, H, {{0, 1, mesh.num_vertices()}}, {}), InvalidInput);
  EXPECT_THROW(boundary_evidence(mesh, H, {broken}), InvalidInput);
  EXPECT_THROW(drop_parallel_loops(mesh, {broken}), InvalidInput);
}

TEST(Segmentation, ParallelLoopsAreDroppedButASmallLoopBesideALargeOneStays) {
  const Mesh mesh = tube();
  const double ring = 1.0 / 16.0;
  const VertexPath low = ring_loop(mesh, 0.0), high = ring_loop(mesh, ring);
  ASSERT_EQ(low.size(), 32u);
  ASSERT_EQ(high.size(), 32u);
  // A quarter-turn strip between the two rings: along `low` for 8 edges, up, back along `high`.
  VertexPath strip(low.begin(), low.begin() + 9);
  strip.insert(strip.end(), high.rend() - 9, high.rend());
  VectorXd H = VectorXd::Constant(mesh.num_edges(), -1.0);
  const auto set_ring = [&](const VertexPath& loop, double h) {
    for (size_t i = 0; i < loop.size(); ++i) {
      const auto he = mesh.om().find_halfedge(mesh.om().vertex_handle(loop[i]),
                                              mesh.om().vertex_handle(loop[(i + 1) % loop.size()]));
      ASSERT_TRUE(he.is_valid());
      H(mesh.om().edge_handle(he).idx()) = h;
    }
  };
  set_ring(low, 0.9);
  set_ring(high, 0.5);
  // Order by mean H: low (0.9), the strip (about 0.6), high (0.5). The rings run along each
  // other, so high goes. Every vertex of the strip lies near low, but only a quarter of low
  // lies near the strip: the strip is no sliver of low and stays.
  const auto sorted = sort_by_mean_h(mesh, H, {high, strip, low});
  ASSERT_EQ(sorted, (std::vector<VertexPath>{low, strip, high}));
  const auto kept = drop_parallel_loops(mesh, sorted);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0], low);
  EXPECT_EQ(kept[1], strip);
  // In the order given: high first, and low goes.
  EXPECT_EQ(drop_parallel_loops(mesh, {high, low}), (std::vector<VertexPath>{high}));
}

TEST(Segmentation, AddedLoopsCutWhatTheKeptLevelMissed) {
  const Mesh mesh = tube();
  // Ring A (H 0.5, z = -1) is seen at every level, ring B (H 0.15, z = +1) only below 0.15, and
  // ring D (H 0.6, z = 1.6) only from 0.2 up: below, the H 0.2 around it, up to the end of the
  // tube, buries it in one region with no hole. The levels 0.2 and 0.25 (rings A and D) have the
  // most evidence, so ring B must come from a lower level.
  VectorXd H = VectorXd::Constant(mesh.num_edges(), -1.0);
  for (int e = 0; e < mesh.num_edges(); ++e) {
    const double z = 0.5 * (mesh.positions()(mesh.edges()(e, 0), 2) +
                            mesh.positions()(mesh.edges()(e, 1), 2));
    if (std::abs(z + 1.0) < 0.1) H(e) = 0.5;
    if (std::abs(z - 1.0) < 0.1) H(e) = 0.15;
    if (z > 1.4) H(e) = std::abs(z - 1.6) < 0.07 ? 0.6 : 0.2;
  }
  auto loops_near = [&](const Segmentation& s, double z) {
    return std::count_if(s.boundary_loops.begin(), s.boundary_loops.end(), [&](const VertexPath& l) {
      return std::all_of(l.begin(), l.end(),
                         [&](int v) { return std::abs(mesh.positions()(v, 2) - z) < 0.15; });
    });
  };
  // Without added loops: the level of most evidence, each level segmented alone.
  Segmentation without;
  without.boundary_evidence = -1e300;
  for (const double t : level_thresholds(keep_convex_loops())) {
    SegmentationOptions one = keep_convex_loops();
    one.levels = 1;
    one.threshold = t;
    auto s = segment(mesh, H, one);
    if (s.boundary_evidence > without.boundary_evidence) without = std::move(s);
  }
  expect_valid_loops(mesh, without);
  EXPECT_GE(without.threshold, 0.2);
  EXPECT_EQ(without.added_loops, 0);
  EXPECT_EQ(loops_near(without, -1.0), 1);
  EXPECT_EQ(loops_near(without, 1.6), 1);
  EXPECT_EQ(loops_near(without, 1.0), 0);
  const auto with = segment(mesh, H, keep_convex_loops());
  expect_valid_loops(mesh, with);
  EXPECT_DOUBLE_EQ(with.threshold, without.threshold);
  EXPECT_EQ(with.added_loops, 1);
  EXPECT_EQ(loops_near(with, -1.0), 1);
  EXPECT_EQ(loops_near(with, 1.6), 1);
  EXPECT_EQ(loops_near(with, 1.0), 1);
  EXPECT_EQ(with.labels.num_segments, 4);
  EXPECT_GT(with.boundary_evidence, without.boundary_evidence);
}

/// Length-weighted mean signed dihedral angle along a closed loop.
double mean_dihedral_angle(const Mesh& mesh, const VertexPath& loop) {
  double angle = 0.0, length = 0.0;
  for (size_t i = 0; i < loop.size(); ++i) {
    const auto h = mesh.om().find_halfedge(mesh.om().vertex_handle(loop[i]),
                                           mesh.om().vertex_handle(loop[(i + 1) % loop.size()]));
    const double l =
        (mesh.positions().row(loop[i]) - mesh.positions().row(loop[(i + 1) % loop.size()])).norm();
    angle += l * signed_dihedral_angle(mesh, mesh.om().edge_handle(h).idx());
    length += l;
  }
  return angle / length;
}

/// The tube with its radius scaled by 1 + bulge (1 - |z| / 0.5) near z = 0: a sharp ridge round
/// it for bulge > 0 (convex, like the rim of a cup), a sharp waist for bulge < 0 (concave).
Mesh creased_tube(double bulge) {
  auto m = test::cylinder(0.5, 4.0, 32, 64, true, 4);
  for (int v = 0; v < m.V.rows(); ++v)
    m.V.row(v).head<2>() *= 1.0 + bulge * std::max(0.0, 1.0 - std::abs(m.V(v, 2)) / 0.5);
  return Mesh::from_arrays(m.V, m.F);
}

bool near_crease(const Eigen::Vector3d& p) { return std::abs(p.z()) < 0.1; }

TEST(Segmentation, ConvexLoopsAreDroppedAndConcaveOnesKept) {
  const Mesh ridge = creased_tube(0.3);
  const VectorXd on_ridge = edge_function(ridge, near_crease);
  const auto kept = segment(ridge, on_ridge, keep_convex_loops());
  expect_valid_loops(ridge, kept);
  ASSERT_EQ(kept.boundary_loops.size(), 1u);
  EXPECT_EQ(kept.labels.num_segments, 2);
  EXPECT_GT(mean_dihedral_angle(ridge, kept.boundary_loops[0]), 0.2);
  const auto dropped = segment(ridge, on_ridge);
  EXPECT_TRUE(dropped.boundary_loops.empty());
  EXPECT_EQ(dropped.labels.num_segments, 1);

  const Mesh waist = creased_tube(-0.3);
  const VectorXd on_waist = edge_function(waist, near_crease);
  const auto s = segment(waist, on_waist);
  expect_valid_loops(waist, s);
  ASSERT_EQ(s.boundary_loops.size(), 1u);
  EXPECT_EQ(s.labels.num_segments, 2);
  EXPECT_LT(mean_dihedral_angle(waist, s.boundary_loops[0]), -0.2);
  EXPECT_GT(side_agreement(waist, s.labels, 0.0), 0.97);

}

TEST(Segmentation, UserRegionActsLikeAPaintbrush) {
  const Mesh mesh = tube();
  const VectorXd H = VectorXd::Constant(mesh.num_edges(), -1.0);
  EdgeSet painted;
  const VectorXd ring =
      edge_function(mesh, [](const Eigen::Vector3d& p) { return std::abs(p.z() - 1.0) < 0.05; });
  for (int e = 0; e < mesh.num_edges(); ++e)
    if (ring(e) > 0) painted.push_back(e);
  const auto s = segment(mesh, H, {}, {painted});
  expect_valid_loops(mesh, s);
  EXPECT_EQ(s.labels.num_segments, 2);
  EXPECT_GT(side_agreement(mesh, s.labels, 1.0), 0.97);

  // A painted boundary stays even where the surface is convex, where a loop of the learned
  // function would be dropped (ConvexLoopsAreDroppedAndConcaveOnesKept).
  const Mesh ridge = creased_tube(0.3);
  EdgeSet painted_ridge;
  const VectorXd on_ridge = edge_function(ridge, near_crease);
  for (int e = 0; e < ridge.num_edges(); ++e)
    if (on_ridge(e) > 0) painted_ridge.push_back(e);
  const auto at_ridge =
      segment(ridge, VectorXd::Constant(ridge.num_edges(), -1.0), {}, {painted_ridge});
  expect_valid_loops(ridge, at_ridge);
  EXPECT_EQ(at_ridge.boundary_loops.size(), 1u);
  EXPECT_EQ(at_ridge.labels.num_segments, 2);
}

TEST(Segmentation, SnakeMovesTowardsHighH) {
  const Mesh mesh = tube();
  // H peaks on the ring z = 0 and falls off linearly; start the snake on a ring at z = 0.25.
  VectorXd H(mesh.num_edges());
  for (int e = 0; e < mesh.num_edges(); ++e) {
    const double z =
        0.5 * (mesh.positions()(mesh.edges()(e, 0), 2) + mesh.positions()(mesh.edges()(e, 1), 2));
    H(e) = 1.0 - 2.0 * std::abs(z);
  }
  VertexPath start;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (std::abs(mesh.positions()(v, 2) - 0.25) < 1e-9 &&
        std::hypot(mesh.positions()(v, 0), mesh.positions()(v, 1)) > 0.49)
      start.push_back(v);
  ASSERT_EQ(start.size(), 32u);
  std::sort(start.begin(), start.end(), [&](int a, int b) {
    return std::atan2(mesh.positions()(a, 1), mesh.positions()(a, 0)) <
           std::atan2(mesh.positions()(b, 1), mesh.positions()(b, 0));
  });
  // Weights as if the lengths were on the unit-scale mesh (the thesis' balance, not the default
  // unit of 4 mean edge lengths): E_ext leads.
  double mean_edge = 0;
  for (int e = 0; e < mesh.num_edges(); ++e)
    mean_edge += (mesh.normalized_positions().row(mesh.edges()(e, 0)) -
                  mesh.normalized_positions().row(mesh.edges()(e, 1)))
                     .norm() /
                 mesh.num_edges();
  SnakeOptions follow_h;
  follow_h.alpha *= 4.0 * mean_edge;
  follow_h.beta *= 4.0 * mean_edge;
  const auto moved = snake(mesh, H, start, follow_h);
  double mean_z = 0;
  for (const int v : moved) mean_z += std::abs(mesh.positions()(v, 2)) / moved.size();
  EXPECT_LT(mean_z, 0.1);
  // With the default unit the internal energy holds a smooth loop in place where H barely
  // changes from ring to ring.
  const auto held = snake(mesh, H, start);
  double held_z = 0;
  for (const int v : held) held_z += std::abs(mesh.positions()(v, 2)) / held.size();
  EXPECT_GT(held_z, 0.2);
}

TEST(Segmentation, SnakeSmoothsAJaggedLoop) {
  const Mesh mesh = tube();
  const VectorXd H = VectorXd::Constant(mesh.num_edges(), -1.0);
  // A loop around the tube that zigzags between the rings z = 0 and z = 1/16 every step.
  auto ring_vertex = [&](int j, double z) {
    for (int v = 0; v < mesh.num_vertices(); ++v)
      if (std::abs(mesh.positions()(v, 2) - z) < 1e-9 &&
          std::abs(std::atan2(mesh.positions()(v, 1), mesh.positions()(v, 0)) -
                   std::atan2(std::sin(2 * M_PI * j / 32), std::cos(2 * M_PI * j / 32))) < 1e-6 &&
          std::hypot(mesh.positions()(v, 0), mesh.positions()(v, 1)) > 0.49)
        return v;
    return -1;
  };
  VertexPath zigzag;
  for (int j = 0; j < 32; ++j) {
    const int low = ring_vertex(j, 0.0), high = ring_vertex(j, 0.0625);
    ASSERT_GE(low, 0);
    ASSERT_GE(high, 0);
    if (j % 2 == 0) {
      zigzag.push_back(low);
      zigzag.push_back(high);
    } else {
      zigzag.push_back(high);
      zigzag.push_back(low);
    }
  }
  // Keep only steps that are mesh edges (the quads' diagonals decide which ones are).
  auto length = [&](const VertexPath& loop) {
    double sum = 0;
    for (size_t i = 0; i < loop.size(); ++i)
      sum += (mesh.positions().row(loop[i]) - mesh.positions().row(loop[(i + 1) % loop.size()])).norm();
    return sum;
  };
  Segmentation check;
  check.boundary_loops = {zigzag};
  bool all_edges = true;
  for (size_t i = 0; i < zigzag.size(); ++i)
    all_edges &= mesh.om().find_halfedge(mesh.om().vertex_handle(zigzag[i]),
                                         mesh.om().vertex_handle(zigzag[(i + 1) % zigzag.size()])).is_valid();
  ASSERT_TRUE(all_edges);
  const auto smooth = snake(mesh, H, zigzag);
  check.boundary_loops = {smooth};
  expect_valid_loops(mesh, check.boundary_loops.empty() ? Segmentation{} : [&] {
    Segmentation s;
    s.boundary_loops = {smooth};
    s.labels = label_faces(mesh, s.boundary_loops);
    return s;
  }());
  EXPECT_LT(length(smooth), 0.85 * length(zigzag));
}

TEST(Segmentation, BadInputIsRefused) {
  const Mesh mesh = tube();
  EXPECT_THROW(segment(mesh, VectorXd::Zero(3)), InvalidInput);
  VectorXd H = VectorXd::Zero(mesh.num_edges());
  H(5) = std::nan("");
  EXPECT_THROW(segment(mesh, H), InvalidInput);
  H(5) = 0;
  EXPECT_THROW(segment(mesh, H, {}, {{mesh.num_edges()}}), InvalidInput);
  EXPECT_THROW(label_faces(mesh, {{0, 1, 2000000}}), InvalidInput);
}

// Randomised robustness: damaged and perturbed meshes with noisy H never throw anything but
// InvalidInput (here: nothing at all), never hang, and always give valid loops and labels.
TEST(Segmentation, RandomizedDamagedMeshes) {
  std::mt19937 random(12345);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    auto shape = trial % 3 == 0   ? test::icosphere(1.0, 3)
                 : trial % 3 == 1 ? test::torus(1.0, 0.3, 32, 12)
                                  : test::cylinder(0.3, 2.0, 16, 24, true, 2);
    // Perturb positions and cut random holes (drop faces).
    for (Eigen::Index v = 0; v < shape.V.rows(); ++v)
      for (int k = 0; k < 3; ++k) shape.V(v, k) += 0.02 * (unit(random) - 0.5);
    std::vector<int> kept;
    const double drop = 0.1 * unit(random);
    for (Eigen::Index f = 0; f < shape.F.rows(); ++f)
      if (unit(random) > drop) kept.push_back(static_cast<int>(f));
    MatrixX3i F(kept.size(), 3);
    for (size_t i = 0; i < kept.size(); ++i) F.row(i) = shape.F.row(kept[i]);
    std::unique_ptr<Mesh> mesh;
    try {
      mesh = std::make_unique<Mesh>(Mesh::from_arrays(shape.V, F));
    } catch (const InvalidInput&) {
      continue;  // dropping faces can leave a non-manifold vertex: refused, fine
    }
    VectorXd H(mesh->num_edges());
    const double smooth_phase = 6.0 * unit(random);
    for (int e = 0; e < mesh->num_edges(); ++e) {
      const double z = mesh->positions()(mesh->edges()(e, 0), 2);
      H(e) = std::sin(4.0 * z + smooth_phase) + 0.8 * (unit(random) - 0.5);
    }
    SegmentationOptions options;
    options.threshold = 0.5 * unit(random);
    Segmentation s;
    ASSERT_NO_THROW(s = segment(*mesh, H, options)) << "trial " << trial;
    expect_valid_loops(*mesh, s);
  }
}

/// H = h on the edges of each given loop, -1 elsewhere.
VectorXd loop_function(const Mesh& mesh, const std::vector<std::pair<VertexPath, double>>& loops) {
  VectorXd H = VectorXd::Constant(mesh.num_edges(), -1.0);
  for (const auto& [loop, h] : loops)
    for (size_t i = 0; i < loop.size(); ++i) {
      const auto he = mesh.om().find_halfedge(mesh.om().vertex_handle(loop[i]),
                                              mesh.om().vertex_handle(loop[(i + 1) % loop.size()]));
      H(mesh.om().edge_handle(he).idx()) = h;
    }
  return H;
}

TEST(Segmentation, ThinBandLosesItsWeakerLoopAndALongPartStays) {
  const Mesh mesh = tube();  // radius 0.5
  // A band 0.25 high (half a radius) between the rings at 0 and 0.25, then a part 1 high (two
  // radii) up to the ring at 1.25; the ring at 0.25 is the weaker of the band's two.
  const VertexPath a = ring_loop(mesh, 0.0), b = ring_loop(mesh, 0.25), c = ring_loop(mesh, 1.25);
  ASSERT_EQ(a.size(), 32u);
  ASSERT_EQ(b.size(), 32u);
  ASSERT_EQ(c.size(), 32u);
  const VectorXd H = loop_function(mesh, {{a, 0.9}, {b, 0.5}, {c, 0.7}});
  SegmentationOptions options = keep_convex_loops();
  options.max_band_height = 0.0;  // off
  Segmentation off;
  off.boundary_loops = {a, c, b};
  label_loops(mesh, H, options, off);
  EXPECT_EQ(off.labels.num_segments, 4);
  options.max_band_height = 1.0;
  Segmentation on;
  on.boundary_loops = {a, c, b};
  label_loops(mesh, H, options, on);
  EXPECT_EQ(on.labels.num_segments, 3);
  EXPECT_EQ(on.boundary_loops, (std::vector<VertexPath>{a, c}));
  // The part between 0 and 1.25 is 2.5 radii high: a band bar of 3 radii takes its weaker loop
  // too, one of 2 keeps it.
  options.max_band_height = 3.0;
  Segmentation lower = off;
  lower.boundary_loops = {a, c, b};
  label_loops(mesh, H, options, lower);
  EXPECT_EQ(lower.boundary_loops, (std::vector<VertexPath>{a}));
  options.max_band_height = 2.0;
  Segmentation kept = off;
  kept.boundary_loops = {a, c, b};
  label_loops(mesh, H, options, kept);
  EXPECT_EQ(kept.boundary_loops, (std::vector<VertexPath>{a, c}));

  Labels labels = off.labels;
  std::vector<VertexPath> loops = off.boundary_loops;
  EXPECT_THROW(drop_band_loops(mesh, VectorXd::Zero(3), options, labels, loops),
               InvalidInput);
  Labels wrong = labels;
  wrong.face_labels(0) = wrong.num_segments;
  EXPECT_THROW(drop_band_loops(mesh, H, options, wrong, loops), InvalidInput);
  std::vector<VertexPath> broken = {{0, 1, mesh.num_vertices()}};
  EXPECT_THROW(drop_band_loops(mesh, H, options, labels, broken), InvalidInput);
  drop_band_loops(mesh, H, options, labels, loops);  // the public stage, bar 2
  EXPECT_EQ(loops, (std::vector<VertexPath>{a, c}));
  EXPECT_EQ(labels.num_segments, 3);
}

}  // namespace
