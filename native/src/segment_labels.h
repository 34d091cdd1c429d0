#pragma once
/// \file segment_labels.h
/// \brief Label checks and renumbering shared by the skeleton stages (skeleton.cpp,
/// segment_split.cpp). Internal to the library.

#include "meshseg/errors.h"
#include "meshseg/mesh.h"
#include "meshseg/segmentation.h"

#include <string>
#include <vector>

namespace meshseg::detail {

/// One non-negative label per face, else InvalidInput.
inline void check_face_labels(const Mesh& mesh, const VectorXi& face_labels) {
  if (face_labels.size() != mesh.num_faces())
    throw InvalidInput("face_labels must have one label per face (" +
                       std::to_string(mesh.num_faces()) + "), got " +
                       std::to_string(face_labels.size()));
  if (face_labels.size() && face_labels.minCoeff() < 0)
    throw InvalidInput("face_labels has a negative label");
}

/// Vertex labels of face labels (segmentation.h vertex_labels_of_faces); a vertex that no face
/// uses joins segment 0.
inline VectorXi vertex_labels_or_zero(const Mesh& mesh, const VectorXi& face_labels) {
  VectorXi out = vertex_labels_of_faces(mesh, face_labels);
  for (Eigen::Index v = 0; v < out.size(); ++v)
    if (out(v) < 0) out(v) = 0;
  return out;
}

/// Labels renumbered 0.. by decreasing area (labels_by_area), a vertex that no face uses in
/// segment 0.
inline Labels renumbered(const Mesh& mesh, const std::vector<int>& label) {
  Labels out = labels_by_area(mesh, label);
  for (Eigen::Index v = 0; v < out.vertex_labels.size(); ++v)
    if (out.vertex_labels(v) < 0) out.vertex_labels(v) = 0;
  return out;
}

}  // namespace meshseg::detail
