#pragma once
/// \file segmentation_types.h
/// \brief What the segmentation stages (segmentation.h) pass to each other, and the options a
/// user sets. The heuristics the stages use are named constants in the stage that uses them.

#include "meshseg/mesh.h"

#include <string>
#include <utility>
#include <vector>

namespace meshseg {

/// A set of mesh edges (indices into Mesh::edges()).
using EdgeSet = std::vector<int>;
/// A path or loop of mesh vertices, consecutive ones joined by mesh edges. A closed loop does
/// not repeat its first vertex at the end.
using VertexPath = std::vector<int>;

/// One thinned region, as contours.
struct Contour {
  VertexPath vertices;
  bool closed = false;
};

struct Labels {
  VectorXi face_labels;    ///< #F segment of each face, 0 .. num_segments-1, largest first
  VectorXi vertex_labels;  ///< #V segment of the largest area of each vertex's faces
  int num_segments = 0;
};

/// Weights of the snake's internal energy E_int = alpha |v_i - v_{i-1}| + beta |v_{i+1} - 2 v_i
/// + v_{i-1}| (thesis 4.3.2 after Jung & Kim 2004), lengths in units of 4 mean edge lengths.
struct SnakeOptions {
  double alpha = 0.2;  ///< weight of the length term; default 0.2 (thesis), per length unit
  double beta = 0.8;   ///< weight of the bending term; default 0.8 (thesis), per length unit
};

struct SegmentationOptions {
  /// Interest edges have H above this; default 0 (thesis 4.4.5), in units of H ([-1, 1]);
  /// lower gives more segments.
  double threshold = 0.0;
  /// Thresholds tried, 0.05 apart from two steps under `threshold` up; the one whose
  /// boundaries carry the most H is kept; default 10 (1: `threshold` alone, SPEC 4.1).
  int levels = 10;
  SnakeOptions snake;  ///< snake weights (alpha 0.2, beta 0.8)
  /// Run the snake (thesis 4.3.2); default true (false: the contours as completed).
  bool use_snake = true;
  /// Keep loops along convex surface, which by default are no part boundaries (minima rule);
  /// default false (true for motion boundaries, which follow no shape rule).
  bool keep_convex_loops = false;
  /// Drop the added loops (of other levels) that a learned score says make the segmentation
  /// worse, and label again; default true (false: every strong loop added).
  bool score_added_loops = true;
  /// A segment bounded by two or more loops and thinner than this, 8 pi area / perimeter^2 (a
  /// band's height over its radius), loses the weakest of them (mean H); default 0.5, in loop
  /// radii (0: off).
  double max_band_height = 0.5;
  /// Merge adjacent segments whose boundary a learned score says humans would not cut
  /// (segment_merging.h), weakest first; default true (false: the loops' segments as they are).
  bool merge_weak_boundaries = true;
  /// Run SPEC 4.1 as the thesis does: one level at `threshold`, no loop filters, no added
  /// loops, no merge of small segments; default false.
  bool thesis_pipeline = false;
};

struct Segmentation {
  Labels labels;
  std::vector<VertexPath> boundary_loops;  ///< closed loops (vertex indices)
  std::vector<std::string> warnings;       ///< contours that could not be closed, etc.
  /// Wall-clock seconds per stage: regions, thinning, completion, snake, labels.
  std::vector<std::pair<std::string, double>> seconds;
  int num_regions = 0;
  /// The interest threshold of the level kept, and the sum of H(e) |e| over its boundary edges
  /// that chose it.
  double threshold = 0.0;
  double boundary_evidence = 0.0;
  /// How many of boundary_loops were added from other levels.
  int added_loops = 0;
};

}  // namespace meshseg
