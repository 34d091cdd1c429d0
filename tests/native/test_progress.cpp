// Progress and cancellation (progress.h): the stages report fractions that only grow, a
// cancelled progress makes edge_features() and segment() throw Cancelled after a bounded amount
// of further work, and a cancelled call leaves nothing behind (the next call gives what a call
// without a progress gives).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include <tbb/info.h>

#include "meshseg/edge_features.h"
#include "meshseg/errors.h"
#include "meshseg/progress.h"
#include "meshseg/segmentation.h"
#include "procedural_meshes.h"
#include "segmentation_fixtures.h"

namespace {

using namespace meshseg;

Mesh sphere(int subdivisions) {
  const auto m = test::icosphere(1.0, subdivisions);
  return Mesh::from_arrays(m.V, m.F);
}

Mesh tube() { return test::segmentation_tube(); }
using test::keep_convex_loops;

/// +1 on the edges near two rings of the tube, -1 elsewhere: two boundaries, three parts.
VectorXd two_rings(const Mesh& mesh) {
  VectorXd H(mesh.num_edges());
  for (int e = 0; e < mesh.num_edges(); ++e) {
    const double z = 0.5 * (mesh.positions()(mesh.edges()(e, 0), 2) +
                            mesh.positions()(mesh.edges()(e, 1), 2));
    H(e) = std::abs(z - 1.3) < 0.08 || std::abs(z - 2.7) < 0.08 ? 1.0 : -1.0;
  }
  return H;
}

TEST(Progress, StagesAndFractions) {
  Progress progress;
  EXPECT_EQ(progress.state().first, "");
  progress.begin_stage("a", 4);
  EXPECT_EQ(progress.state(), std::make_pair(std::string("a"), 0.0));
  progress.advance(1);
  EXPECT_DOUBLE_EQ(progress.state().second, 0.25);
  progress.advance(5);  // more than the total: the fraction stays 1
  EXPECT_DOUBLE_EQ(progress.state().second, 1.0);
  progress.begin_stage("b", 0);  // at least one unit
  EXPECT_EQ(progress.state(), std::make_pair(std::string("b"), 0.0));
  EXPECT_FALSE(progress.cancelled());
  EXPECT_NO_THROW(progress.check());
  progress.cancel();
  EXPECT_TRUE(progress.cancelled());
  EXPECT_THROW(progress.check(), Cancelled);
  EXPECT_THROW(progress.advance(), Cancelled);
  EXPECT_NO_THROW(progress.begin_stage("c", 1));  // the work checks after validating its input
}

TEST(Progress, CancelledBeforeTheCallThrowsAtOnce) {
  const Mesh mesh = tube();
  Progress progress;
  progress.cancel();
  EXPECT_THROW(edge_features(mesh, {}, &progress), Cancelled);
  EXPECT_THROW(segment(mesh, two_rings(mesh), {}, {}, &progress), Cancelled);
  // Bad input is still reported as bad input, before any work.
  EXPECT_THROW(segment(mesh, VectorXd::Zero(3), {}, {}, &progress), InvalidInput);
}

TEST(Progress, EdgeFeaturesStagesGrowAndEqualTheCallWithout) {
  const Mesh mesh = sphere(3);
  Progress progress;
  const EdgeFeatures with = edge_features(mesh, {}, &progress);
  EXPECT_EQ(progress.state(), std::make_pair(std::string("edge_assembly"), 1.0));
  const EdgeFeatures without = edge_features(mesh);
  EXPECT_EQ(with.features, without.features);
}

TEST(Progress, SegmentReachesTheEndAndEqualsTheCallWithout) {
  const Mesh mesh = tube();
  const VectorXd H = two_rings(mesh);
  Progress progress;
  const Segmentation with = segment(mesh, H, keep_convex_loops(), {}, &progress);
  EXPECT_EQ(progress.state(), std::make_pair(std::string("segmentation"), 1.0));
  const Segmentation without = segment(mesh, H, keep_convex_loops());
  EXPECT_EQ(with.labels.face_labels, without.labels.face_labels);
  EXPECT_EQ(with.boundary_loops, without.boundary_loops);
  EXPECT_GE(without.labels.num_segments, 2);
}

/// Cancel from another thread once `stage` has started; the call must throw Cancelled, and
/// after the cancel at most a few chunks per thread of `stage` may still be done.
void cancel_during(const Mesh& mesh, const std::string& stage, double units, double max_units_after) {
  Progress progress;
  std::atomic<bool> done{false};
  double at_cancel = -1.0, fractions_fell = 0.0;
  std::thread watcher([&] {
    double last = 0.0;
    std::string last_stage;
    while (!done.load()) {
      const auto [now_stage, fraction] = progress.state();
      if (now_stage == last_stage && fraction < last) fractions_fell = 1.0;
      last_stage = now_stage, last = fraction;
      if (now_stage == stage && fraction > 0.0) {
        progress.cancel();
        at_cancel = progress.state().second;
        return;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });
  bool cancelled = false;
  try {
    edge_features(mesh, {}, &progress);
  } catch (const Cancelled&) {
    cancelled = true;
  }
  done = true;
  watcher.join();
  ASSERT_TRUE(cancelled) << "edge_features finished before the cancel in " << stage;
  EXPECT_EQ(fractions_fell, 0.0);
  const auto [end_stage, at_end] = progress.state();
  EXPECT_EQ(end_stage, stage);
  EXPECT_LT(at_end, 1.0);
  EXPECT_LE((at_end - at_cancel) * units, max_units_after);
}

TEST(Progress, CancelInsideShapeDiameterStopsWithinAFewChunks) {
  const Mesh mesh = sphere(6);  // 40,962 vertices, 81,920 faces: rays for a second or so
  const double threads = tbb::info::default_concurrency();
  // Each thread finishes the chunk (at most 64 faces: simple_partitioner) it is in, and may
  // start one more before it sees the flag.
  cancel_during(mesh, "shape_diameter", mesh.num_faces(), 64.0 * (2.0 * threads + 2.0));
}

TEST(Progress, CancelledCallLeavesNothingBehind) {
  const Mesh mesh = tube();
  const VectorXd H = two_rings(mesh);
  const Segmentation before = segment(mesh, H, keep_convex_loops());
  for (int i = 0; i < 3; ++i) {
    Progress progress;
    progress.cancel();
    EXPECT_THROW(segment(mesh, H, keep_convex_loops(), {}, &progress), Cancelled);
  }
  const Segmentation after = segment(mesh, H, keep_convex_loops());
  EXPECT_EQ(after.labels.face_labels, before.labels.face_labels);
  EXPECT_EQ(after.boundary_loops, before.boundary_loops);
}

}  // namespace
