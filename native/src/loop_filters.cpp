// The loop filters of the pipeline (not in the thesis): open contours that completion would
// mostly invent, loops along convex surface, patches, and loops alongside stronger ones.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "meshseg/edge_features.h"
#include "meshseg/errors.h"
#include "segmentation_internal.h"

namespace meshseg {
namespace {

using detail::MeshTables;

/// An open contour shorter than this fraction of its completed loop is dropped: completion
/// would invent most of that boundary (the thesis' regions "never" were blobs).
constexpr double kMinContourFraction = 0.25;
/// Loops whose length-weighted mean signed dihedral angle (radians) is above this run along
/// convex surface and are dropped: 1 - RI 10.87% keeping all, 10.49% at -0.03, 10.51% at 0,
/// 11.83% at -0.1 (repeated 6-fold CV); humans cut 2.9% of such loops' edges, 16.1% of others'.
constexpr double kMaxLoopDihedralAngle = 0.0;
/// A loop whose smaller side has less area than this many discs of the loop's length is a
/// patch and dropped: 1 - RI 10.18% at 1.0, 10.16% at 1.1, 10.30% at 1.25 (6-fold CV).
constexpr double kMinPartCompactness = 1.1;
/// Two loops run alongside each other when 80% (kAlongsideFraction) of each one's vertices lie
/// within this many of its own radii of the other: 1 - RI 10.27% keeping all, 10.13% at 0.5,
/// 10.21% at 0.6 (repeated 6-fold CV), and the waisted tube of the tests gets one ring.
constexpr double kParallelLoopDistance = 0.5;
constexpr double kAlongsideFraction = 0.8;
/// Passes of drop_band_loops: each relabels once; a limb cut in k bands loses about
/// half its band loops per pass.
constexpr int kMaxBandPasses = 3;
/// Far above the rounding of a sum of face areas.
constexpr double kAreaMargin = 1e-9;

/// Area of the smaller side of a loop, over the area of the disc of the loop's length: about 1
/// for a patch on a flat or gently curved surface, 2 for a hemispherical cap, 1 + 2h/r for a
/// cylinder of length h and radius r. Infinity when the loop alone separates nothing (a ring
/// around a handle).
double part_compactness(const Mesh& mesh, const MeshTables& tables, const VertexPath& loop,
                        detail::CompletionScratch& scratch) {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  // cut, side and piece are the scratch's (0, -1, -1 outside this call), reset on return.
  auto& cut = scratch.cut;
  std::vector<int> cut_edges;
  for (size_t i = 0; i < loop.size(); ++i) {
    const int e = tables.loop_edge(mesh, loop, i);
    if (e >= 0 && !cut[e]) {
      cut[e] = 1;
      cut_edges.push_back(e);
    }
  }
  // The loop's two sides are the pieces on either side of its first edge. They grow one face
  // at a time each, so that the work is about twice the smaller side's, not the whole mesh:
  // a complete side that has less area than the other has grown already is the smaller one.
  const auto [f0, f1] = tables.edge_faces[tables.edge_between(mesh, loop[0], loop[1])];
  if (f1 < 0) {
    for (const int e : cut_edges) cut[e] = 0;
    return kInfinity;
  }
  auto& side = scratch.side;
  std::array<std::vector<int>, 2> stack{std::vector<int>{f0}, std::vector<int>{f1}}, faces;
  std::array<double, 2> grown{0.0, 0.0};
  side[f0] = 0;
  side[f1] = 1;
  auto grow_one_face = [&](int s) {  // false when the sides meet: the loop separates nothing
    const int g = stack[s].back();
    stack[s].pop_back();
    faces[s].push_back(g);
    grown[s] += mesh.face_areas()(g);
    for (int k = 0; k < 3; ++k) {
      const int h = tables.face_neighbours[g][k];
      if (cut[tables.face_edges[g][k]] || h < 0) continue;
      if (side[h] == 1 - s) return false;
      if (side[h] < 0) {
        side[h] = s;
        stack[s].push_back(h);
      }
    }
    return true;
  };
  // The area face_pieces gives a side: summed from its lowest face (the growth above sums in
  // another order, and is only compared with a margin far above its rounding). Called on a
  // complete side, so the piece grown is faces[s].
  auto exact_area = [&](int s) {
    auto& piece = scratch.piece;
    const double area = detail::grow_piece(
        mesh, tables, cut, *std::min_element(faces[s].begin(), faces[s].end()), 0, piece);
    for (const int f : faces[s]) piece[f] = -1;
    return area;
  };
  constexpr double kMargin = kAreaMargin;
  double smaller = kInfinity;
  bool separates = true;
  while (smaller == kInfinity) {
    for (int s = 0; s < 2 && separates; ++s)
      if (!stack[s].empty() && !grow_one_face(s)) separates = false;
    if (!separates) break;
    if (stack[0].empty() && stack[1].empty())
      smaller = std::min(exact_area(0), exact_area(1));
    else
      for (int s = 0; s < 2; ++s)
        if (stack[s].empty() && grown[s] < (1.0 - kMargin) * grown[1 - s]) smaller = exact_area(s);
  }
  // Every face given a side was grown (faces) or is still waiting (stack).
  for (int s = 0; s < 2; ++s) {
    for (const int f : faces[s]) side[f] = -1;
    for (const int f : stack[s]) side[f] = -1;
  }
  for (const int e : cut_edges) cut[e] = 0;
  if (!separates) return kInfinity;
  const double length = detail::path_length(mesh, loop, true);
  return smaller / (length * length / (4.0 * M_PI));
}

/// Mean signed dihedral angle along a closed loop, weighted by edge length (negative: concave).
double mean_loop_dihedral_angle(const Mesh& mesh, const MeshTables& tables, const VertexPath& loop) {
  return detail::loop_mean(mesh, tables, loop, [&](int e) { return signed_dihedral_angle(mesh, e); });
}

/// Whether kAlongsideFraction of a's vertices lie within kParallelLoopDistance * radius(a) of b
/// (radius: of the circle of a's length).
bool runs_alongside(const Mesh& mesh, const VertexPath& a, const VertexPath& b) {
  const auto& P = mesh.normalized_positions();
  double length = 0.0;
  for (size_t i = 0; i < a.size(); ++i)
    length += (P.row(a[i]) - P.row(a[(i + 1) % a.size()])).norm();
  const double reach = kParallelLoopDistance * (length / (2.0 * M_PI));
  int close = 0;
  for (const int v : a) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const int w : b) nearest = std::min(nearest, (P.row(v) - P.row(w)).squaredNorm());
    close += nearest <= reach * reach;
  }
  return close >= kAlongsideFraction * static_cast<double>(a.size());
}

/// The loops of one labelling that bound a band (see SegmentationOptions), true per loop.
/// `loops` separate the segments of `labels`.
std::vector<char> band_loops(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                             const Labels& labels, const std::vector<VertexPath>& loops,
                             double max_band_height) {
  const int n = labels.num_segments;
  const auto& L = labels.face_labels;
  std::vector<double> area(static_cast<size_t>(n), 0.0);
  for (int f = 0; f < mesh.num_faces(); ++f) area[L(f)] += mesh.face_areas()(f);
  // The segments each loop separates (on either side of any of its edges).
  std::vector<std::vector<int>> loops_of(static_cast<size_t>(n));
  std::vector<double> length(loops.size()), mean_h(loops.size());
  std::vector<double> perimeter(static_cast<size_t>(n), 0.0);
  std::vector<char> counted(static_cast<size_t>(mesh.num_edges()), 0);
  const auto& P = mesh.normalized_positions();
  for (size_t i = 0; i < loops.size(); ++i) {
    length[i] = detail::path_length(mesh, loops[i], true);
    mean_h[i] = mean_loop_h(mesh, tables, H, loops[i]);
    for (size_t k = 0; k < loops[i].size(); ++k) {
      const int e = tables.loop_edge(mesh, loops[i], k);
      const auto [f0, f1] = tables.edge_faces[e];
      if (f1 < 0 || L(f0) == L(f1)) continue;
      if (!counted[e]) {
        counted[e] = 1;
        const double edge_length =
            (P.row(loops[i][k]) - P.row(loops[i][(k + 1) % loops[i].size()])).norm();
        perimeter[L(f0)] += edge_length;
        perimeter[L(f1)] += edge_length;
      }
      for (const int s : {L(f0), L(f1)}) {
        auto& of = loops_of[s];
        if (std::find(of.begin(), of.end(), static_cast<int>(i)) == of.end())
          of.push_back(static_cast<int>(i));
      }
    }
  }
  std::vector<char> drop(loops.size(), 0);
  if (max_band_height > 0.0) {
    // Band height over radius, 8 pi area / perimeter^2: a tube of radius r and height h has
    // area 2 pi r h between two rings of length 2 pi r, so h / r; a segment cut out by loops that
    // cross is measured on its whole boundary. Thinnest first; the weakest loop round it goes
    // unless one of them already has.
    std::vector<std::pair<double, int>> bands;
    for (int s = 0; s < n; ++s)
      if (loops_of[s].size() >= 2 && perimeter[s] > 0.0) {
        const double height = 8.0 * M_PI * area[s] / (perimeter[s] * perimeter[s]);
        if (height < max_band_height) bands.emplace_back(height, s);
      }
    std::sort(bands.begin(), bands.end());
    for (const auto& [height, s] : bands) {
      const auto& of = loops_of[s];
      if (std::any_of(of.begin(), of.end(), [&](int i) { return drop[i] != 0; })) continue;
      drop[*std::min_element(of.begin(), of.end(),
                             [&](int a, int b) { return mean_h[a] < mean_h[b]; })] = 1;
    }
  }
  return drop;
}

}  // namespace

namespace detail {

void drop_band_loops(const Mesh& mesh, const MeshTables& tables, const VectorXd& H,
                     double max_band_height, Labels& labels, std::vector<VertexPath>& loops) {
  if (!(max_band_height > 0.0)) return;
  for (int pass = 0; pass < kMaxBandPasses; ++pass) {
    const auto drop = band_loops(mesh, tables, H, labels, loops, max_band_height);
    if (std::find(drop.begin(), drop.end(), 1) == drop.end()) return;
    std::vector<VertexPath> kept;
    for (size_t i = 0; i < loops.size(); ++i)
      if (!drop[i]) kept.push_back(std::move(loops[i]));
    labels = merge_small_segments(mesh, label_faces(mesh, tables, kept));
    loops = separating_loops(mesh, tables, labels, std::move(kept));
  }
}

bool is_convex_loop(const Mesh& mesh, const MeshTables& tables, const VertexPath& loop) {
  return mean_loop_dihedral_angle(mesh, tables, loop) > kMaxLoopDihedralAngle;
}

bool is_patch_loop(const Mesh& mesh, const MeshTables& tables, const VertexPath& loop,
                   CompletionScratch& scratch) {
  return kMinPartCompactness > 0 &&
         part_compactness(mesh, tables, loop, scratch) < kMinPartCompactness;
}

std::vector<VertexPath> sort_by_mean_h(const Mesh& mesh, const MeshTables& tables,
                                       const VectorXd& H, std::vector<VertexPath> loops) {
  std::vector<std::pair<double, size_t>> key(loops.size());
  for (size_t i = 0; i < loops.size(); ++i) key[i] = {mean_loop_h(mesh, tables, H, loops[i]), i};
  std::stable_sort(key.begin(), key.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<VertexPath> sorted(loops.size());
  for (size_t i = 0; i < key.size(); ++i) sorted[i] = std::move(loops[key[i].second]);
  return sorted;
}

std::vector<VertexPath> drop_parallel_loops_unchecked(const Mesh& mesh,
                                                     std::vector<VertexPath> loops) {
  if (!(kParallelLoopDistance > 0.0) || loops.size() < 2) return loops;
  std::vector<VertexPath> kept;
  for (auto& loop : loops) {
    bool parallel = false;
    for (const auto& other : kept)
      parallel |= runs_alongside(mesh, loop, other) && runs_alongside(mesh, other, loop);
    if (!parallel) kept.push_back(std::move(loop));
  }
  return kept;
}

}  // namespace detail

namespace detail {

double max_kept_completion_length(double contour_length) {
  return contour_length * (1.0 / kMinContourFraction - 1.0);
}

}  // namespace detail

bool completion_invents_most(const Mesh& mesh, const VertexPath& open_contour,
                             const VertexPath& completed_loop) {
  for (const auto* path : {&open_contour, &completed_loop})
    for (const int v : *path)
      if (v < 0 || v >= mesh.num_vertices())
        throw InvalidInput("contour vertex " + std::to_string(v) + " out of range");
  return detail::path_length(mesh, open_contour, false) <
         kMinContourFraction * detail::path_length(mesh, completed_loop, true);
}

void drop_band_loops(const Mesh& mesh, const VectorXd& H, const SegmentationOptions& options,
                     Labels& labels, std::vector<VertexPath>& loops) {
  detail::check_edge_function(mesh, H);
  detail::check_labels(mesh, labels);
  const MeshTables tables(mesh);
  detail::check_loops(mesh, tables, loops);
  detail::drop_band_loops(mesh, tables, H, options.max_band_height, labels, loops);
}

bool is_convex_loop(const Mesh& mesh, const VertexPath& loop) {
  if (loop.size() < 3) throw InvalidInput("a loop has at least 3 vertices");
  const MeshTables tables(mesh);
  detail::check_loops(mesh, tables, {loop});
  return detail::is_convex_loop(mesh, tables, loop);
}

bool is_patch_loop(const Mesh& mesh, const VertexPath& loop) {
  if (loop.size() < 3) throw InvalidInput("a loop has at least 3 vertices");
  const MeshTables tables(mesh);
  detail::check_loops(mesh, tables, {loop});
  detail::CompletionScratch scratch(mesh);
  return detail::is_patch_loop(mesh, tables, loop, scratch);
}

std::vector<VertexPath> sort_by_mean_h(const Mesh& mesh, const VectorXd& H,
                                       std::vector<VertexPath> loops) {
  detail::check_edge_function(mesh, H);
  const MeshTables tables(mesh);
  detail::check_loops(mesh, tables, loops);
  return detail::sort_by_mean_h(mesh, tables, H, std::move(loops));
}

std::vector<VertexPath> drop_parallel_loops(const Mesh& mesh, std::vector<VertexPath> loops) {
  detail::check_loops(mesh, MeshTables(mesh), loops);
  return detail::drop_parallel_loops_unchecked(mesh, std::move(loops));
}

}  // namespace meshseg
