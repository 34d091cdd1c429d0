#pragma once
/// \file ground_truth.h
/// \brief Ground truth for learning the boundary-edge function (thesis 4.3.1, SPEC 3): human
/// segmentations read from label files and turned into a per-edge boundary probability p(e),
/// the fraction of the segmentations that put a segment boundary on edge e. Training uses
/// every edge once, as a positive with weight p(e) and a negative with weight 1 - p(e)
/// (see adaboost.h), which is "all ground truths" without duplicating rows.

#include "meshseg/mesh.h"

#include <string>
#include <vector>

namespace meshseg {

/// \brief Per-edge boundary probability from face labelings (Princeton .seg, SPEC 3).
/// In one labeling, an interior edge is a boundary when its two faces carry different labels;
/// a boundary edge of an open mesh (one face) never is, since it separates no two faces.
/// \param face_labelings K >= 1 labelings, each #F labels (any int32 values; only equality
///   matters, so labelings need not share a numbering).
/// \return #E p(e) in [0, 1]: the number of labelings marking e divided by K, in Mesh edge
///   order.
/// \throw InvalidInput if there is no labeling or a labeling does not have one label per face.
VectorXd edge_boundary_probability(const Mesh& mesh, const std::vector<VectorXi>& face_labelings);

/// \brief Per-edge boundary probability from vertex labelings (per-vertex label files, SPEC 3).
/// With labels on vertices, a segment boundary runs across the edges whose two end vertices
/// carry different labels, so in one labeling those edges are the boundary edges. The rule
/// holds for every edge, including boundary edges of an open mesh: a vertex labeling says
/// nothing about faces, and a mesh-boundary edge joining two segments is crossed by the cut
/// just like an interior one.
/// \param vertex_labelings K >= 1 labelings, each #V labels.
/// \return #E p(e) in [0, 1], in Mesh edge order.
/// \throw InvalidInput if there is no labeling or a labeling does not have one label per
///   vertex.
VectorXd edge_boundary_probability_from_vertex_labels(
    const Mesh& mesh, const std::vector<VectorXi>& vertex_labelings);

/// \brief Read a text label file: one integer per line (the Princeton .seg format). Spaces,
/// tabs and a '\r' around the number are ignored; empty lines are accepted only at the end of
/// the file (an empty line between labels would hide a lost label).
/// \return the labels in file order.
/// \throw InvalidInput if the file cannot be opened, a line is not one int32 integer (the
///   message gives the line number and its text), or an empty line is followed by a label.
VectorXi read_label_file(const std::string& path);

/// \brief read_label_file, then check that there is one label per face.
/// \param expected_count #F of the mesh the labels belong to.
/// \throw InvalidInput as read_label_file, or if the file holds a different number of labels
///   (the message gives expected and found counts), or if expected_count < 0.
VectorXi read_face_labels(const std::string& path, int expected_count);

}  // namespace meshseg
