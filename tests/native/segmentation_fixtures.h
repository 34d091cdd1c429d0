#pragma once
/// \file segmentation_fixtures.h
/// \brief The straight capped tube the segmentation tests cut, and the options they cut it with.

#include "meshseg/mesh.h"
#include "meshseg/segmentation.h"
#include "procedural_meshes.h"

namespace meshseg {
namespace test {

/// Radius 0.5, height 4 along z, 32 segments, 64 rings (ring spacing 1/16), capped.
inline Mesh segmentation_tube() {
  const auto m = cylinder(0.5, 4.0, 32, 64, true, 4);
  return Mesh::from_arrays(m.V, m.F);
}

/// The tube is straight: a loop round it is flat along a ring and convex where it steps between
/// rings, so the minima rule (is_convex_loop) would drop it. The tests of the other stages
/// keep every loop; ConvexLoopsAreDroppedAndConcaveOnesKept tests the rule.
inline SegmentationOptions keep_convex_loops() {
  SegmentationOptions options;
  options.keep_convex_loops = true;
  return options;
}

}  // namespace test
}  // namespace meshseg
