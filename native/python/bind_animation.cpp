// Animated meshes: per-frame boundary functions and the skeleton pipeline
// (skeleton_pipeline.h). Arrays in, arrays out; the stages are in native/src.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <vector>

#include "bindings.h"
#include "meshseg/animation.h"
#include "meshseg/skeleton_from_labels.h"
#include "meshseg/skeleton_pipeline.h"
#include "option_fields.h"
#include "shared_mesh.h"
#include "stump_arrays.h"

namespace py = pybind11;

namespace meshseg::python {
namespace {

const std::vector<OptionField<SkeletonPipelineOptions>>& skeleton_option_fields() {
  using O = SkeletonPipelineOptions;
  static const std::vector<OptionField<O>> fields = {
      nested_field("rigid_tolerance",
                   "merge neighbouring segments that move as one within this RMS residual "
                   "(fraction of the bounding-box diagonal; default 0.004; 0 = off)",
                   &O::merge, &SegmentMergeOptions::rigid_tolerance),
      nested_field("chain_cuts",
                   "cut a limb's end that no rigid cut separates at the joint of a two-bone "
                   "chain fitted to its motion, when its bones turn by 20 degrees or more "
                   "(default true; false: rigid cuts only)",
                   &O::split, &SegmentSplitOptions::chain_cuts),
      nested_field("max_chain_bones",
                   "most bones in one chain cut: a chain that bends but leaves too much residual "
                   "has its far part fitted again as a chain (default 4; 2: two-bone chains only; "
                   "2..8)",
                   &O::split, &SegmentSplitOptions::max_chain_bones),
      nested_field("blend_width",
                   "width of the weight blend on each side of a joint (fraction of the "
                   "bounding-box diagonal; default 0.03; > 0)",
                   &O::rig, &RigOptions::blend_width),
      nested_field("refine_weights",
                   "fit the weights near the joints to the frames by least squares (default "
                   "true; false: geometric blend only)",
                   &O::rig, &RigOptions::refine_weights),
      nested_field("root_bone",
                   "add a non-deforming bone 'root' per connected part at its volume centre, the "
                   "parent of the part's root bone and keyed with its motion (default true; "
                   "false: the root segment's bone is the root)",
                   &O::rig, &RigOptions::root_bone),
      direct_field("refine_rig",
                   "refine the rig's weights (up to 4 per vertex) and transforms against the "
                   "frames with the bones rotating about their joints, kept when it lowers the "
                   "error (default true; false: one rigid fit per segment, blended)",
                   &O::refine_rig),
      nested_field("up_axis",
                   "the rest mesh's up axis for naming bones (0 x, 1 y, 2 z; default 2, "
                   "Blender's)",
                   &O::names, &BoneNameOptions::up_axis),
  };
  return fields;
}

/// The pipeline's result as a dict of arrays (what meshseg.animation reads).
py::dict result_dict(SkeletonPipelineResult& r) {
  py::dict seconds;
  for (const auto& [stage, s] : r.seconds) seconds[py::str(stage)] = s;
  const KinematicSkeleton& skeleton = r.skeleton;
  const Rig& rig = r.rig;
  py::dict out;
  out["face_labels"] = r.labels.face_labels;
  out["vertex_labels"] = r.labels.vertex_labels;
  out["num_segments"] = r.labels.num_segments;
  out["num_joints"] = skeleton.num_joints;
  out["C"] = skeleton.C;
  out["C_frames"] = skeleton.C_frames;
  out["BE"] = skeleton.BE;
  out["P"] = skeleton.P;
  out["joint_segments"] = skeleton.joint_segments;
  out["segment_parent"] = skeleton.segment_parent;
  out["roots"] = skeleton.roots;
  out["unjointed_loops"] = skeleton.unjointed_loops;
  out["weights"] = rig.weights;
  out["transforms"] = rig.transforms;
  out["bone_heads"] = rig.bone_heads;
  out["bone_tails"] = rig.bone_tails;
  out["bone_z_axes"] = rig.bone_z_axes;
  out["rest_matrices"] = rig.rest_matrices;
  out["bone_parents"] = rig.bone_parents;
  out["bone_connected"] = rig.bone_connected;
  out["root_bone_children"] = rig.root_bone_children;
  out["root_bone_heads"] = rig.root_bone_heads;
  out["root_bone_tails"] = rig.root_bone_tails;
  out["root_bone_z_axes"] = rig.root_bone_z_axes;
  out["root_rest_matrices"] = rig.root_rest_matrices;
  out["root_bone_names"] = r.root_bone_names;
  out["root_bone_samples_outside"] = r.root_bone_samples_outside;
  out["volume_centres"] = skeleton.volume_centres;
  out["frame_error_percent"] = rig.frame_error_percent;
  out["error_percent"] = rig.error_percent;
  out["max_error_percent"] = rig.max_error_percent;
  out["rigid_error_percent"] = rig.rigid_error_percent;
  out["core_error_percent"] = rig.core_error_percent;
  out["articulated"] = rig.articulated;
  out["min_volume_ratio"] = rig.min_volume_ratio;
  out["max_volume_ratio"] = rig.max_volume_ratio;
  out["rig_refined"] = r.rig_refined;
  out["bone_samples"] = r.bone_placement.samples;
  out["bone_names"] = r.bone_names;
  out["bone_samples_outside_before"] = r.bone_placement.outside_before;
  out["bone_samples_outside"] = r.bone_placement.outside_after;
  out["num_splits"] = r.num_motion_cuts;
  out["split_loops"] = r.motion_loops;
  out["seconds"] = seconds;
  return out;
}

}  // namespace

void bind_animation(py::module_& m) {
  m.def(
      "skeleton_option_defaults", [] { return option_defaults(skeleton_option_fields()); },
      "Default skeleton and rig options (C++ SkeletonPipelineOptions).");
  m.def(
      "skeleton_option_help", [] { return option_help(skeleton_option_fields()); },
      "One line of help per skeleton and rig option, with its default and unit.");

  m.def(
      "frame_boundary_functions",
      [](const MatrixX3d& V, const MatrixX3i& F, const MatrixXdRow& reference_criteria,
         const Eigen::Ref<const MatrixXdRow>& frames, const VectorXi& feature,
         const VectorXd& threshold, const VectorXi& polarity, const VectorXd& alpha,
         int num_features) {
        const BoostedStumps model = stumps_from_arrays(feature, threshold, polarity, alpha, num_features);
        FrameBoundaryFunctions result;
        {
          py::gil_scoped_release release;
          const auto held = shared_mesh(V, F);
          const Mesh& mesh = *held;
          result = frame_boundary_functions(mesh, reference_criteria, frames, model);
        }
        py::dict seconds;
        for (const auto& [stage, s] : result.seconds) seconds[py::str(stage)] = s;
        return py::make_tuple(std::move(result.H), std::move(result.H_max), seconds);
      },
      py::arg("V"), py::arg("F"), py::arg("reference_criteria"), py::arg("frames"),
      py::arg("feature"), py::arg("threshold"), py::arg("polarity"), py::arg("alpha"),
      py::arg("num_features"),
      "H of every frame (frames: n by 3#V) in parallel; returns (H n by #E, H_max #E, seconds).");

  py::class_<FrameBoundaryEvaluator>(
      m, "FrameBoundaryEvaluator",
      "H of the frames of one sequence, the pose-independent parts prepared once "
      "(animation.h).")
      .def(py::init([](const MatrixX3d& V, const MatrixX3i& F,
                       const MatrixXdRow& reference_criteria, const VectorXi& feature,
                       const VectorXd& threshold, const VectorXi& polarity,
                       const VectorXd& alpha, int num_features) {
             const BoostedStumps model =
                 stumps_from_arrays(feature, threshold, polarity, alpha, num_features);
             py::gil_scoped_release release;
             return new FrameBoundaryEvaluator(Mesh::from_arrays(V, F), reference_criteria,
                                               model);
           }),
           py::arg("V"), py::arg("F"), py::arg("reference_criteria"), py::arg("feature"),
           py::arg("threshold"), py::arg("polarity"), py::arg("alpha"), py::arg("num_features"))
      .def(
          "evaluate",
          [](const FrameBoundaryEvaluator& self, const Eigen::Ref<const MatrixXdRow>& frames,
             bool keep_frames) {
            FrameBoundaryFunctions result;
            {
              py::gil_scoped_release release;
              result = self.evaluate(frames, keep_frames);
            }
            py::dict seconds;
            for (const auto& [stage, s] : result.seconds) seconds[py::str(stage)] = s;
            return py::make_tuple(std::move(result.H), std::move(result.H_max), seconds);
          },
          py::arg("frames"), py::arg("keep_frames") = true,
          "H of these frames (n by 3#V) in parallel; returns (H n by #E, H_max #E, seconds); "
          "keep_frames=False: H is 0 by #E (only the maximum is formed).");

  m.def("merged_interest_threshold", &merged_interest_threshold, py::arg("H_max"),
        "Threshold of the merged edge function: its top quarter of edges are interest edges.");

  m.def(
      "skeleton_and_rig",
      [](const MatrixX3d& V, const MatrixX3i& F, const Eigen::Ref<const MatrixXdRow>& frames,
         const VectorXi& face_labels, const std::vector<VertexPath>& boundary_loops,
         const py::dict& options_dict) {
        const auto options = options_from_dict(skeleton_option_fields(), options_dict, "skeleton");
        SkeletonPipelineResult result;
        {
          py::gil_scoped_release release;
          const auto held = shared_mesh(V, F);
          const Mesh& mesh = *held;
          result = skeleton_pipeline(mesh, frames, face_labels, boundary_loops, options);
        }
        return result_dict(result);
      },
      py::arg("V"), py::arg("F"), py::arg("frames"), py::arg("face_labels"),
      py::arg("boundary_loops"), py::arg("options") = py::dict(),
      "Merge segments, cut them by motion, build the kinematic skeleton and fit the rig "
      "(skeleton_pipeline.h).");
  m.def(
      "skeleton_from_labels",
      [](const MatrixX3d& V, const MatrixX3i& F, const Eigen::Ref<const MatrixXdRow>& frames,
         const VectorXi& face_labels, const py::dict& options_dict) {
        const auto options = options_from_dict(skeleton_option_fields(), options_dict, "skeleton");
        LabelSkeletonResult result;
        {
          py::gil_scoped_release release;
          const auto held = shared_mesh(V, F);
          const Mesh& mesh = *held;
          result = skeleton_from_labels(mesh, frames, face_labels, options);
        }
        py::dict out = result_dict(result);
        out["boundary_loops"] = result.boundary_paths;
        return out;
      },
      py::arg("V"), py::arg("F"), py::arg("frames"), py::arg("face_labels"),
      py::arg("options") = py::dict(),
      "Kinematic skeleton and rig of the given face labels as they are: no boundary function, "
      "merge or cut (skeleton_from_labels.h).");
}

}  // namespace meshseg::python
