#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <chrono>
#include <vector>

#include "bindings.h"
#include "meshseg/animation.h"
#include "meshseg/errors.h"
#include "meshseg/rig.h"
#include "meshseg/skeleton.h"
#include "option_fields.h"
#include "stump_arrays.h"

namespace py = pybind11;

namespace meshseg::python {
namespace {

using Clock = std::chrono::steady_clock;

/// Everything the skeleton stages take, as one flat option family.
struct SkeletonRigOptions {
  SegmentMergeOptions merge;
  SegmentSplitOptions split;
  RigOptions rig;
};

const std::vector<OptionField<SkeletonRigOptions>>& skeleton_option_fields() {
  using O = SkeletonRigOptions;
  static const std::vector<OptionField<O>> fields = {
      nested_field("min_segment_area_fraction",
                   "smaller segments are merged into a neighbour (fraction of the area)",
                   &O::merge, &SegmentMergeOptions::min_area_fraction),
      nested_field("rigid_tolerance",
                   "neighbours whose union moves rigidly within this (fraction of the diagonal) "
                   "are merged; 0 = off",
                   &O::merge, &SegmentMergeOptions::rigid_tolerance),
      nested_field("split_tolerance",
                   "segments whose RMS rigid residual exceeds this (fraction of the diagonal) "
                   "are cut where two rigid motions explain them best; 0 = off",
                   &O::split, &SegmentSplitOptions::split_tolerance),
      nested_field("split_frame_tolerance",
                   "segments whose worst frame's RMS rigid residual exceeds this (fraction of the "
                   "diagonal) are cut the same way; 0 = off",
                   &O::split, &SegmentSplitOptions::split_frame_tolerance),
      nested_field("split_max_ratio",
                   "a cut is made only if it brings the residual below this fraction of the "
                   "segment's",
                   &O::split, &SegmentSplitOptions::split_max_ratio),
      nested_field("split_min_area_fraction",
                   "smallest part a cut may leave (fraction of the area)", &O::split,
                   &SegmentSplitOptions::min_area_fraction),
      nested_field("max_splits", "most cuts made by motion", &O::split,
                   &SegmentSplitOptions::max_splits),
      nested_field("split_candidates", "cut positions tried per segment and border", &O::split,
                   &SegmentSplitOptions::cut_candidates),
      nested_field("blend_width", "geodesic width of the weight blend (fraction of the diagonal)",
                   &O::rig, &RigOptions::blend_width),
      nested_field("refine_weights", "refine weights by least squares against the frames",
                   &O::rig, &RigOptions::refine_weights),
      nested_field("refine_width", "distance from a boundary within which weights are refined",
                   &O::rig, &RigOptions::refine_width),
      nested_field("articulated_max_error_percent",
                   "rig error (% of the diagonal) up to which the motion counts as articulated",
                   &O::rig, &RigOptions::articulated_max_error_percent),
      nested_field("articulated_min_volume_ratio",
                   "the enclosed volume must stay within this ratio of the reference frame's "
                   "(and its inverse) for the motion to count as articulated; 0 = off",
                   &O::rig, &RigOptions::articulated_min_volume_ratio),
      nested_field("min_bone_length", "shortest bone (fraction of the diagonal)", &O::rig,
                   &RigOptions::min_bone_length),
  };
  return fields;
}

const std::vector<OptionField<FrameBoundaryOptions>>& frame_option_fields() {
  using O = FrameBoundaryOptions;
  static const std::vector<OptionField<O>> fields = {
      direct_field("reuse_pose_invariant_criteria",
                   "take SDF and global curvature of every frame from the reference frame",
                   &O::reuse_pose_invariant_criteria),
      direct_field("interest_fraction",
                   "without an explicit threshold: fraction of edges that are interest edges "
                   "of the merged H (0: threshold 0, the literal union)",
                   &O::interest_fraction),
  };
  return fields;
}

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

void bind_animation(py::module_& m) {
  m.def(
      "skeleton_option_defaults", [] { return option_defaults(skeleton_option_fields()); },
      "Default skeleton and rig options, read from the C++ SegmentMergeOptions and RigOptions.");
  m.def(
      "skeleton_option_help", [] { return option_help(skeleton_option_fields()); },
      "One line of help per skeleton and rig option.");
  m.def(
      "frame_option_defaults", [] { return option_defaults(frame_option_fields()); },
      "Default per-frame boundary-function options (C++ FrameBoundaryOptions).");

  m.def(
      "frame_boundary_functions",
      [](const MatrixX3d& V, const MatrixX3i& F, const MatrixXdRow& reference_criteria,
         const Eigen::Ref<const MatrixXdRow>& frames, const VectorXi& feature,
         const VectorXd& threshold, const VectorXi& polarity, const VectorXd& alpha,
         int num_features, const py::dict& options_dict) {
        const auto options = options_from_dict(frame_option_fields(), options_dict, "frame");
        const BoostedStumps model = stumps_from_arrays(feature, threshold, polarity, alpha, num_features);
        FrameBoundaryFunctions result;
        {
          py::gil_scoped_release release;
          const Mesh mesh = Mesh::from_arrays(V, F);
          result = frame_boundary_functions(mesh, reference_criteria, frames, model, options);
        }
        py::dict seconds;
        for (const auto& [stage, s] : result.seconds) seconds[py::str(stage)] = s;
        return py::make_tuple(std::move(result.H), std::move(result.H_max), seconds);
      },
      py::arg("V"), py::arg("F"), py::arg("reference_criteria"), py::arg("frames"),
      py::arg("feature"), py::arg("threshold"), py::arg("polarity"), py::arg("alpha"),
      py::arg("num_features"), py::arg("options") = py::dict(),
      "H of every frame (frames: n by 3#V) in parallel; returns (H n by #E, H_max #E, seconds).");

  m.def(
      "merged_interest_threshold",
      [](const VectorXd& H_max, const py::dict& options_dict) {
        const auto options = options_from_dict(frame_option_fields(), options_dict, "frame");
        return merged_interest_threshold(H_max, options);
      },
      py::arg("H_max"), py::arg("options") = py::dict(),
      "Threshold of the merged edge function (FrameBoundaryOptions::interest_fraction).");

  m.def(
      "skeleton_and_rig",
      [](const MatrixX3d& V, const MatrixX3i& F, const Eigen::Ref<const MatrixXdRow>& frames,
         const VectorXi& face_labels, const std::vector<VertexPath>& boundary_loops,
         const py::dict& options_dict) {
        const auto options = options_from_dict(skeleton_option_fields(), options_dict, "skeleton");
        if (options.split.split_tolerance > 0.0 &&
            options.split.split_tolerance < options.merge.rigid_tolerance)
          throw InvalidInput("split_tolerance must be 0 (off) or at least rigid_tolerance (a cut "
                             "would be merged back)");
        Labels labels;
        KinematicSkeleton skeleton;
        Rig rig;
        int num_splits = 0;
        std::vector<VertexPath> split_loops;
        std::vector<std::pair<std::string, double>> times;
        {
          py::gil_scoped_release release;
          const Mesh mesh = Mesh::from_arrays(V, F);
          auto start = Clock::now();
          labels = merge_segments(mesh, frames, face_labels, options.merge);
          times.emplace_back("merge", seconds_since(start));
          start = Clock::now();
          std::vector<VertexPath> loops = boundary_loops;
          SegmentSplit split = split_nonrigid_segments(mesh, frames, labels.face_labels,
                                                       options.split);
          if (split.num_splits > 0) {
            // The new parts may move with a neighbour across an old boundary, or be slivers.
            labels = merge_segments(mesh, frames, split.labels.face_labels, options.merge);
            loops.insert(loops.end(), split.loops.begin(), split.loops.end());
          }
          num_splits = split.num_splits;
          split_loops = split.loops;
          times.emplace_back("split", seconds_since(start));
          start = Clock::now();
          skeleton = kinematic_skeleton(mesh, frames, labels.face_labels, loops);
          times.emplace_back("skeleton", seconds_since(start));
          start = Clock::now();
          rig = fit_rig(mesh, frames, skeleton, labels, options.rig);
          times.emplace_back("rig", seconds_since(start));
        }
        py::dict seconds;
        for (const auto& [stage, s] : times) seconds[py::str(stage)] = s;
        py::dict out;
        out["face_labels"] = labels.face_labels;
        out["vertex_labels"] = labels.vertex_labels;
        out["num_segments"] = labels.num_segments;
        out["num_joints"] = skeleton.num_joints;
        out["C"] = skeleton.C;
        out["C_frames"] = skeleton.C_frames;
        out["BE"] = skeleton.BE;
        out["P"] = skeleton.P;
        out["joint_segments"] = skeleton.joint_segments;
        out["joint_vertices"] = skeleton.joint_vertices;
        out["segment_parent"] = skeleton.segment_parent;
        out["segment_joint"] = skeleton.segment_joint;
        out["segment_area"] = skeleton.segment_area;
        out["roots"] = skeleton.roots;
        out["warnings"] = skeleton.warnings;
        out["weights"] = rig.weights;
        out["transforms"] = rig.transforms;
        out["bone_heads"] = rig.bone_heads;
        out["bone_tails"] = rig.bone_tails;
        out["bone_z_axes"] = rig.bone_z_axes;
        out["bone_parents"] = rig.bone_parents;
        out["bone_connected"] = rig.bone_connected;
        out["frame_error_percent"] = rig.frame_error_percent;
        out["error_percent"] = rig.error_percent;
        out["max_error_percent"] = rig.max_error_percent;
        out["rigid_error_percent"] = rig.rigid_error_percent;
        out["core_error_percent"] = rig.core_error_percent;
        out["articulated"] = rig.articulated;
        out["num_splits"] = num_splits;
        out["min_volume_ratio"] = rig.min_volume_ratio;
        out["max_volume_ratio"] = rig.max_volume_ratio;
        out["split_loops"] = split_loops;
        out["seconds"] = seconds;
        return out;
      },
      py::arg("V"), py::arg("F"), py::arg("frames"), py::arg("face_labels"),
      py::arg("boundary_loops"), py::arg("options") = py::dict(),
      "Merge segments, build the kinematic skeleton and fit the rig (skeleton.h, rig.h).");
}

}  // namespace meshseg::python
