// The skeleton and rig of a given segmentation (skeleton_from_labels.h): the borders between
// labels as joint paths, the figure's true joints from its true labels with no boundary loops
// given, labels kept as they are (no merge, no cut), and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "expect_invalid.h"
#include "meshseg/errors.h"
#include "meshseg/skeleton_from_labels.h"
#include "procedural_animations.h"

namespace {

using namespace meshseg;

/// How many times each undirected edge is walked by `path` (closing edge included when the
/// last and first vertices are neighbours); -1 in the map's value for a step that is no edge.
std::map<std::pair<int, int>, int> walked_edges(const Mesh& mesh, const VertexPath& path) {
  std::map<std::pair<int, int>, int> out;
  const auto& om = mesh.om();
  const int n = static_cast<int>(path.size());
  for (int i = 0; i < n; ++i) {
    const int u = path[i], v = path[(i + 1) % n];
    const bool edge = om.find_halfedge(om.vertex_handle(u), om.vertex_handle(v)).is_valid();
    if (i == n - 1 && !edge) break;  // an open path
    if (!edge) ++out[{-1, -1}];
    else ++out[{std::min(u, v), std::max(u, v)}];
  }
  return out;
}

TEST(LabelBoundaryPaths, FigureHasOneClosedLoopPerTrueBoundary) {
  const auto a = test::articulated_figure(2);
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const auto paths = label_boundary_paths(mesh, a.face_labels);
  ASSERT_EQ(paths.size(), a.loops.size());
  for (const auto& path : paths) {
    const auto walked = walked_edges(mesh, path);
    EXPECT_EQ(walked.count({-1, -1}), 0u);
    EXPECT_EQ(walked.size(), path.size());  // a closed simple loop: each edge once
    for (const auto& [e, times] : walked) EXPECT_EQ(times, 1);
  }
}

TEST(LabelBoundaryPaths, BorderTouchingItselfIsWalkedTwiceAlongEveryEdge) {
  // Two quads of segment 1 on a tube, diagonal neighbours sharing one vertex: the border of
  // (0, 1) is two squares through that vertex, one run that branches there.
  const test::TriangleMesh tube = test::cylinder(1.0, 2.0, 12, 6, false);
  const Mesh mesh = Mesh::from_arrays(tube.V, tube.F);
  VectorXi labels = VectorXi::Zero(mesh.num_faces());
  // Faces by centroid: ring band k (of 6 over z in [-1, 1]) and sector j (of 12 around z).
  for (int f = 0; f < mesh.num_faces(); ++f) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) c += tube.V.row(tube.F(f, i)).transpose() / 3.0;
    const int k = static_cast<int>(std::floor((c.z() + 1.0) * 3.0));
    double phi = std::atan2(c.y(), c.x());
    if (phi < 0) phi += 2 * M_PI;
    const int j = static_cast<int>(std::floor(phi / (2 * M_PI / 12)));
    if ((k == 2 && j == 3) || (k == 3 && j == 4)) labels(f) = 1;
  }
  const auto paths = label_boundary_paths(mesh, labels);
  std::map<std::pair<int, int>, int> border;  // the true border edges
  const MatrixX2i& E = mesh.edges();
  for (int e = 0; e < mesh.num_edges(); ++e) {
    const auto [f0, f1] = mesh.edge_faces(e);
    if (f1 >= 0 && labels(f0) != labels(f1)) border[{E(e, 0), E(e, 1)}] = 0;
  }
  ASSERT_EQ(border.size(), 8u) << "the two quads must share exactly one vertex";
  ASSERT_EQ(paths.size(), 1u);
  const auto walked = walked_edges(mesh, paths[0]);
  EXPECT_EQ(walked.count({-1, -1}), 0u);
  EXPECT_EQ(walked.size(), border.size());
  for (const auto& [e, times] : walked) {
    EXPECT_TRUE(border.count(e));
    EXPECT_EQ(times, 2);
  }
}

TEST(SkeletonFromLabels, FigureGetsItsTrueJointsFromTheLabelsAlone) {
  const auto a = test::articulated_figure(6);
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const LabelSkeletonResult r = skeleton_from_labels(mesh, a.frames, a.face_labels);
  EXPECT_EQ(r.labels.num_segments, 6);
  ASSERT_EQ(r.skeleton.num_joints, 5);
  for (const auto& joint : a.joints) EXPECT_LT(test::nearest_joint(r.skeleton, joint), 1e-9);
  ASSERT_EQ(r.skeleton.roots.size(), 1u);
  EXPECT_EQ(r.skeleton.roots[0], 0);  // the torso
  EXPECT_EQ(r.num_motion_cuts, 0);
  EXPECT_TRUE(r.motion_loops.empty());
  EXPECT_LT(r.rig.error_percent, 1.0);
  EXPECT_TRUE(r.rig.articulated);
  ASSERT_EQ(r.seconds.size(), 2u);
  EXPECT_EQ(r.seconds[0].first, "skeleton");
  EXPECT_EQ(r.seconds[1].first, "rig");
  // The same rig as the full pipeline's from the same segmentation (nothing to merge or cut).
  const SkeletonPipelineResult full = skeleton_pipeline(mesh, a.frames, a.face_labels, a.loops);
  EXPECT_EQ(full.labels.face_labels, r.labels.face_labels);
  EXPECT_NEAR(full.rig.error_percent, r.rig.error_percent, 1e-9);
}

TEST(SkeletonFromLabels, KeepsSegmentsThePipelineWouldMergeAndRenumbersByArea) {
  // The torso in two halves that move as one: the pipeline merges them, a user's labels stay.
  const auto a = test::articulated_figure(6);
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  VectorXi labels = a.face_labels;
  for (int f = 0; f < labels.size(); ++f) {
    const double z = (a.mesh.V(a.mesh.F(f, 0), 2) + a.mesh.V(a.mesh.F(f, 1), 2) +
                      a.mesh.V(a.mesh.F(f, 2), 2)) / 3;
    if (labels(f) == 0 && z < 3.5) labels(f) = 6;
  }
  VectorXi sparse = labels * 10 + VectorXi::Constant(labels.size(), 3);  // ids 3, 13, .. 63
  const LabelSkeletonResult r = skeleton_from_labels(mesh, a.frames, sparse);
  EXPECT_EQ(r.labels.num_segments, 7);
  EXPECT_EQ(r.labels.face_labels.maxCoeff(), 6);
  EXPECT_EQ(r.skeleton.num_joints, 6);
  for (int s = 1; s < 7; ++s)
    EXPECT_GE(r.skeleton.segment_area(s - 1), r.skeleton.segment_area(s) - 1e-12);
  // Same partition: faces with one id have one label.
  for (int f = 0; f < labels.size(); ++f)
    for (int g : {0, 17, 101})
      EXPECT_EQ(sparse(f) == sparse(g), r.labels.face_labels(f) == r.labels.face_labels(g));
  EXPECT_LT(r.rig.error_percent, 1.0);
}

TEST(SkeletonFromLabels, OneSegmentIsOneBoneWithoutJoints) {
  const auto a = test::articulated_figure(3);
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const LabelSkeletonResult r =
      skeleton_from_labels(mesh, a.frames, VectorXi::Constant(mesh.num_faces(), 4));
  EXPECT_EQ(r.labels.num_segments, 1);
  EXPECT_EQ(r.skeleton.num_joints, 0);
  EXPECT_TRUE(r.boundary_paths.empty());
  EXPECT_EQ(r.rig.num_bones, 1);
  EXPECT_GT(r.rig.error_percent, 1.0);  // the limbs move: one rigid bone cannot follow them
}

TEST(SkeletonFromLabels, BadInputIsRefusedWithAClearMessage) {
  const auto a = test::articulated_figure(3);
  const Mesh mesh = Mesh::from_arrays(a.mesh.V, a.mesh.F);
  const VectorXi short_labels = a.face_labels.head(5);
  EXPECT_NE(test::invalid_input_message([&] { skeleton_from_labels(mesh, a.frames, short_labels); })
                .find("one label per face"),
            std::string::npos);
  VectorXi negative = a.face_labels;
  negative(3) = -2;
  EXPECT_NE(test::invalid_input_message([&] { skeleton_from_labels(mesh, a.frames, negative); })
                .find("negative"),
            std::string::npos);
  const FrameMatrix narrow = a.frames.leftCols(a.frames.cols() - 3);
  EXPECT_EQ(test::invalid_input_message([&] { skeleton_from_labels(mesh, narrow, a.face_labels); })
                .find("<no InvalidInput"),
            std::string::npos);
  FrameMatrix nan = a.frames;
  nan(1, 7) = NAN;
  EXPECT_EQ(test::invalid_input_message([&] { skeleton_from_labels(mesh, nan, a.face_labels); })
                .find("<no InvalidInput"),
            std::string::npos);
  SkeletonPipelineOptions bad;
  bad.rig.blend_width = 0;
  EXPECT_NE(test::invalid_input_message([&] { skeleton_from_labels(mesh, a.frames, a.face_labels, bad); })
                .find("blend_width"),
            std::string::npos);
}

}  // namespace
