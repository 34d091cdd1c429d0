#pragma once
// The border cycles of a face labelling (defined in rig.cpp; used by the rig's solid axes and
// enclosed volumes, and by the skeleton's volume centre).

#include "meshseg/mesh.h"

#include <vector>

namespace meshseg::detail {

/// The cycles of each segment's border: the half-edges a -> b of its faces whose other side is in
/// another segment or is a hole, joined into closed vertex loops (every border vertex has as
/// many border half-edges in as out). Loops run the way the segment's faces do. Labels must be
/// 0..num_segments-1.
std::vector<std::vector<std::vector<int>>> border_cycles(const Mesh& mesh, const VectorXi& face_labels,
                                                         int num_segments);

}  // namespace meshseg::detail
