// Motion cuts (skeleton.h split_nonrigid_segments): segments that one rigid motion does not
// explain are cut along a level set of the geodesic distance from one of their borders, where
// one rigid motion per part explains them best; a limb's end (or middle) that no such cut
// separates, along the level sets at the joints of a two-bone (or longer) chain that explains it
// (chain_fit.h).
// Measurements: bench/RESULTS.md.
#include "meshseg/skeleton.h"

#include "chain_fit.h"
#include "edge_path_distance.h"
#include "kabsch.h"
#include "meshseg/errors.h"
#include "relative_rotation.h"
#include "segment_labels.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <set>
#include <utility>
#include <vector>

namespace meshseg {
namespace {

/// A segment is tested for a cut when its RMS rigid-fit residual over the frames is above this
/// fraction of the diagonal (0.008-0.01 also cut the cow's hind leg and cut cat and lion more).
constexpr double kSplitTolerance = 0.015;
/// ... or when its worst frame's RMS residual is above this fraction of the diagonal (finds the
/// cow's knee, bent in 2 poses of 10; 0.02 cuts cat and lion once more, 0.04 misses the knee).
constexpr double kSplitFrameTolerance = 0.03;
/// ... or, for the bend test, when its worst frame's RMS residual is above this fraction of the
/// diagonal: a short part turning by 20 degrees at the end of a longer one (a tail tip, a hoof)
/// leaves a small residual, and a rigid part leaves none.
constexpr double kBendFrameTolerance = 0.002;
/// Neither part of a bend's cut may be shorter than this along the distance from the source
/// (fraction of the diagonal): the cow's shoulder and cheburashka's hip bones are bands of
/// about 0.02 at the top of their legs (0.04 left both legs whole).
constexpr double kMinBendPartLength = 0.015;
/// A bend's part shorter than this (fraction of the diagonal) is checked again with the
/// vertices its faces give it: a band of a ring or two beside a segment border that is a ring
/// off the motion's looks rigid by its vertices but, with the vertices of its faces, turns
/// half-way and is no part.
constexpr double kThinBendPartLength = 0.04;
/// A cut is made only when it brings the RMS residual to at most this fraction of the segment's
/// (0.5 leaves cheburashka's head on its torso; 0.67 cuts cat's smoothly bending torso and tail,
/// but also cuts a smooth two-joint chain three times).
constexpr double kSplitMaxRatio = 0.6;
/// A segment no cut separates is cut at the joint of a two-bone chain (chain_fit.h) when the
/// chain's bones turn against each other by kBendAngle in some frame (issue 17's bend) and, over
/// those frames, the chain leaves at most this fraction of one bone's RMS residual (both blended
/// with the parent): the gain is the bend's, not the extra bone's freedom. A limb that is one
/// bone (cylinder's) leaves 0.94; the chains kept on cheburashka 0.46-0.74 (bench/RESULTS.md).
constexpr double kChainMaxBendRatio = 0.88;
/// ... and leaves an RMS residual of at most this fraction of the diagonal: two bones explain
/// the part (the chains kept: 0.0016-0.0033; a fold of horse-collapse's cloth that turns 100
/// degrees: 0.0048). A chain of b bones may leave sqrt(b - 1) times this (lion's front leg, which
/// bends at its shoulder, elbow and wrist: 4 bones 0.0052).
constexpr double kChainMaxResidual = 0.0042;
/// Neither bone of a chain may be shorter than this along the distance from the source
/// (fraction of the diagonal).
constexpr double kMinChainPartLength = 0.03;
/// A chain is looked for in a segment whose border with one neighbour holds at least this
/// fraction of its border vertices (a limb's end), measured from that border, or, when the
/// segment is above the residual test, between two neighbours whose borders do not touch (a
/// limb's middle, SegmentSplitOptions::nonrigid_chains).
constexpr double kChainMainBorder = 0.75;
/// The largest SegmentSplitOptions::max_chain_bones accepted (each bone is one more chain fit).
constexpr int kMaxChainBonesLimit = 8;
/// Joint levels tried per source for a chain: quantiles of the distance.
constexpr int kChainCandidates = 24;
/// Frames a chain is fitted on (spread over a longer sequence): members x frames up to this,
/// within the two bounds below.
constexpr double kChainFitWork = 24000.0;
constexpr int kChainMinFitFrames = 8;
constexpr int kChainMaxFitFrames = 24;
/// The neighbour's starting weight in a chain fit falls from 0.5 at the border to 0 over this
/// fraction of the diagonal (fit_rig's default blend_width).
constexpr double kChainBorderBlend = 0.03;
/// Neither part of a cut may have less than this fraction of the mesh's area.
constexpr double kMinCutPartAreaFraction = 0.01;
/// At most this many cuts in all (each adds one segment and one joint).
constexpr int kMaxCuts = 16;
/// Cut positions tried per segment and source: quantiles of the geodesic distance.
constexpr int kCutCandidates = 48;
/// Segments of fewer vertices are never cut.
constexpr int kMinCutVertices = 8;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Edge-path (Dijkstra) distance from `sources`, moving only between vertices with inside[v].
std::vector<double> distance_within(const Mesh& mesh, const std::vector<char>& inside,
                                    const std::vector<int>& sources) {
  std::vector<double> dist(mesh.num_vertices(), kInfinity);
  for (const int v : sources) dist[v] = 0.0;
  edge_path_distances(mesh, dist, [&](int, int w) { return inside[w] != 0; });
  return dist;
}

/// The edges in `cut` (edge indices) as vertex trails that use every edge once: open paths
/// between the vertices of odd degree first (a cut that ends on the segment's border with
/// another segment, or on a hole), then closed loops.
std::vector<VertexPath> cut_trails(const Mesh& mesh, const std::vector<int>& cut) {
  std::map<int, std::vector<std::pair<int, int>>> at;  // vertex -> (edge slot, other vertex)
  for (std::size_t i = 0; i < cut.size(); ++i) {
    const int a = mesh.edges()(cut[i], 0), b = mesh.edges()(cut[i], 1);
    at[a].emplace_back(static_cast<int>(i), b);
    at[b].emplace_back(static_cast<int>(i), a);
  }
  std::vector<char> used(cut.size(), 0);
  std::map<int, std::size_t> next_slot;
  const auto step = [&](int v) {
    auto& list = at[v];
    for (std::size_t& i = next_slot[v]; i < list.size(); ++i)
      if (!used[list[i].first]) {
        used[list[i].first] = 1;
        return list[i].second;
      }
    return -1;
  };
  const auto walk = [&](int start) {
    VertexPath trail{start};
    for (int cur = step(start); cur >= 0; cur = step(cur)) {
      if (cur == start) break;  // closed: the start is not repeated
      trail.push_back(cur);
    }
    return trail;
  };
  const auto unused_left = [&](const std::vector<std::pair<int, int>>& list) {
    return std::any_of(list.begin(), list.end(), [&](const auto& p) { return !used[p.first]; });
  };
  std::vector<VertexPath> out;
  for (const auto& [v, list] : at)
    if (list.size() % 2)
      while (next_slot[v] < list.size() && unused_left(list)) out.push_back(walk(v));
  for (const auto& [v, list] : at)
    while (unused_left(list)) out.push_back(walk(v));
  return out;
}

/// The mesh and motion every cut attempt reads, and the labels it changes.
struct Splitter {
  const Mesh& mesh;
  const Eigen::Ref<const FrameMatrix>& frames;
  int K;
  double diag, total_area;
  double tolerance;  ///< RMS residual (input units) above which a segment is tested
  std::vector<int> label;  ///< per face, changed by each cut
  int next_label;
  std::set<int> cut_parts;  ///< labels of the parts made by cuts
  std::vector<int> todo;  ///< segments still to test, last first
  bool chain_cuts = true;  ///< SegmentSplitOptions::chain_cuts
  bool nonrigid_chains = true;  ///< SegmentSplitOptions::nonrigid_chains
  bool round_neighbours = true;  ///< SegmentSplitOptions::bend_cuts_round_neighbours
  int max_chain_bones = 2;  ///< SegmentSplitOptions::max_chain_bones
  int cuts = 0;             ///< made so far
  std::vector<int> chain_edges{};  ///< the chain cuts' edges (SegmentSplit::chain_cut_edges)

  Eigen::Vector3d y(int k, int v) const {
    return Eigen::Vector3d(frames(k, 3 * v), frames(k, 3 * v + 1), frames(k, 3 * v + 2));
  }
  double w(int v) const { return mesh.vertex_areas()(v); }
  Eigen::Vector3d x(int v) const { return mesh.positions().row(v).transpose(); }
};

/// The vertices of one segment.
struct Members {
  std::vector<int> vertices;
  std::vector<char> inside;  ///< per mesh vertex
  double weight = 0.0;       ///< sum of the vertex areas
};

Members members_of(const Splitter& sp, int s, const VectorXi& vlabel) {
  Members m;
  const int nv = sp.mesh.num_vertices();
  m.inside.assign(nv, 0);
  for (int v = 0; v < nv; ++v)
    if (vlabel(v) == s) m.vertices.push_back(v), m.inside[v] = 1;
  for (const int v : m.vertices) m.weight += sp.w(v);
  return m;
}

/// The segment's rigid residuals: per frame (sums), RMS over the frames, and which tests apply.
struct Residuals {
  std::vector<double> frame;  ///< sum over the vertices of w |R x + t - y|^2, per frame
  double rms = 0.0;           ///< over all frames (input units)
  bool residual_test = false;  ///< above the RMS or the worst-frame tolerance
  bool bend_test = false;      ///< not the residual test, worst frame above kBendFrameTolerance
};

Residuals residuals_of(const Splitter& sp, const Members& m) {
  Residuals r;
  r.frame.assign(sp.K, 0.0);
  tbb::parallel_for(0, sp.K, [&](int k) {
    detail::RigidStats st;
    for (const int v : m.vertices) st.add(sp.w(v), sp.x(v), sp.y(k, v));
    r.frame[k] = detail::fit_rigid(st).residual;
  });
  const double sum = std::accumulate(r.frame.begin(), r.frame.end(), 0.0);
  r.rms = std::sqrt(sum / (m.weight * sp.K));
  double worst = 0.0;
  for (const double x : r.frame) worst = std::max(worst, x);
  worst = std::sqrt(worst / m.weight);
  r.residual_test = r.rms > sp.tolerance || worst > kSplitFrameTolerance * sp.diag;
  // Bends are looked for where the residual tests do not apply: a segment above them is cut
  // by them only, since their greedy first cut may fall between two joints, and a bend cut on
  // either side would then add a third.
  r.bend_test = !r.residual_test && worst > kBendFrameTolerance * sp.diag;
  return r;
}

/// Where cuts are measured from: the segment's border with each neighbour and each connected
/// piece of its border that runs along two or more neighbours (a leg whose top borders the
/// torso and the neck: a level set from one of them ends on the other and is no bend's cut),
/// else (no neighbour) one end of its geodesic diameter.
std::vector<std::vector<int>> cut_sources(const Splitter& sp, int s, const VectorXi& vlabel,
                                          const Members& m, std::vector<int>& neighbours) {
  const auto& off = sp.mesh.adjacency_offsets();
  const auto& tgt = sp.mesh.adjacency_targets();
  std::map<int, std::vector<int>> border;
  for (const int v : m.vertices)
    for (int i = off[v]; i < off[v + 1]; ++i)
      if (vlabel(tgt[i]) != s) {
        auto& b = border[vlabel(tgt[i])];
        if (b.empty() || b.back() != v) b.push_back(v);
      }
  std::vector<std::vector<int>> sources;
  // Connected pieces of the whole border (by mesh edges) that touch two or more neighbours.
  std::map<int, int> piece;  // border vertex -> piece
  for (const auto& [n, b] : border)
    for (const int v : b) piece.emplace(v, -1);
  int pieces = 0;
  for (auto& [v0, p0] : piece) {
    if (p0 >= 0) continue;
    std::vector<int> stack{v0};
    p0 = pieces;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (int i = off[v]; i < off[v + 1]; ++i) {
        const auto it = piece.find(tgt[i]);
        if (it != piece.end() && it->second < 0) it->second = pieces, stack.push_back(tgt[i]);
      }
    }
    ++pieces;
  }
  std::vector<std::set<int>> piece_neighbours(pieces);
  std::vector<std::vector<int>> piece_vertices(pieces);
  for (const auto& [n, b] : border)
    for (const int v : b) piece_neighbours[piece[v]].insert(n);
  for (const auto& [v, p] : piece) piece_vertices[p].push_back(v);
  neighbours.clear();
  for (auto& [n, b] : border) sources.push_back(std::move(b)), neighbours.push_back(n);
  for (int p = 0; p < pieces; ++p)
    if (piece_neighbours[p].size() > 1)
      sources.push_back(std::move(piece_vertices[p])), neighbours.push_back(-1);
  if (sources.empty()) {
    const std::vector<double> d0 = distance_within(sp.mesh, m.inside, {m.vertices[0]});
    int far = m.vertices[0];
    for (const int v : m.vertices)
      if (std::isfinite(d0[v]) && d0[v] > d0[far]) far = v;
    sources.push_back({far});
    neighbours.push_back(-1);
  }
  return sources;
}

/// The best cut found so far: near = dist < t; cost = sum over frames of both parts' residuals.
struct Cut {
  double cost = kInfinity;
  double t = 0.0;
  std::vector<double> dist;
  std::vector<double> frame_cost;   ///< both parts' residuals per frame
  std::vector<double> frame_angle;  ///< the parts' relative rotation per frame (radians)
  double shorter = 0.0;  ///< the shorter part's extent along the distance (t or max - t)
};

/// Tries the kCutCandidates distance quantiles from one source; keeps the cheapest in `best`.
void try_cuts_from(const Splitter& sp, const Members& m, const std::vector<int>& source,
                   Cut& best) {
  const std::vector<int>& members = m.vertices;
  std::vector<double> dist = distance_within(sp.mesh, m.inside, source);
  std::vector<double> sorted;
  for (const int v : members)
    if (std::isfinite(dist[v])) sorted.push_back(dist[v]);
  std::sort(sorted.begin(), sorted.end());
  std::vector<double> cuts;  // candidate thresholds t: near = dist < t
  for (int i = 1; i < kCutCandidates; ++i) {
    const double t = sorted[static_cast<std::size_t>(i) * (sorted.size() - 1) / kCutCandidates];
    if (t > 0.0 && (cuts.empty() || t > cuts.back())) cuts.push_back(t);
  }
  if (cuts.empty()) return;
  const int nb = static_cast<int>(cuts.size()) + 1;  // bins: [0, t0), [t0, t1), ..., [t_last, inf]
  std::vector<int> bin(members.size());
  std::vector<double> bin_area(nb, 0.0);
  for (std::size_t i = 0; i < members.size(); ++i) {
    const double d = dist[members[i]];
    bin[i] = static_cast<int>(std::upper_bound(cuts.begin(), cuts.end(), d) - cuts.begin());
    bin_area[bin[i]] += sp.w(members[i]);
  }
  // cost[k][c]: residual of frame k with the cut at cuts[c].
  std::vector<std::vector<double>> cost(sp.K, std::vector<double>(cuts.size(), 0.0));
  std::vector<std::vector<double>> angle(sp.K, std::vector<double>(cuts.size(), 0.0));
  tbb::parallel_for(0, sp.K, [&](int k) {
    std::vector<detail::RigidStats> bins(nb);
    for (std::size_t i = 0; i < members.size(); ++i)
      bins[bin[i]].add(sp.w(members[i]), sp.x(members[i]), sp.y(k, members[i]));
    std::vector<detail::RigidStats> suffix(nb + 1);
    for (int b = nb - 1; b >= 0; --b) {
      suffix[b] = suffix[b + 1];
      suffix[b] += bins[b];
    }
    std::vector<detail::RigidStats> prefix(nb + 1);  // prefix[b]: bins 0..b-1
    for (int b = 0; b < nb; ++b) {
      prefix[b + 1] = prefix[b];
      prefix[b + 1] += bins[b];
    }
    for (std::size_t c = 0; c < cuts.size(); ++c) {
      const int ci = static_cast<int>(c);
      const detail::RigidFit a = detail::fit_rigid(prefix[ci + 1]);
      const detail::RigidFit b = detail::fit_rigid(suffix[ci + 1]);
      cost[k][c] = a.residual + b.residual;
      angle[k][c] = detail::relative_angle(a.R, b.R);
    }
  });
  const double min_area = kMinCutPartAreaFraction * sp.total_area;
  double near_area = 0.0;
  for (std::size_t c = 0; c < cuts.size(); ++c) {
    near_area += bin_area[c];
    if (near_area < min_area || m.weight - near_area < min_area) continue;
    double sum = 0.0;
    for (int k = 0; k < sp.K; ++k) sum += cost[k][c];
    if (sum < best.cost) {
      best.cost = sum, best.t = cuts[c], best.dist = dist;
      best.shorter = std::min(cuts[c], sorted.back() - cuts[c]);
      best.frame_cost.resize(sp.K), best.frame_angle.resize(sp.K);
      for (int k = 0; k < sp.K; ++k) best.frame_cost[k] = cost[k][c], best.frame_angle[k] = angle[k][c];
    }
  }
}

/// Side of each face of segment s: 0 near (the mean distance of its vertices in s below the
/// cut), 1 far, -1 not in s.
std::vector<int> cut_sides(const Splitter& sp, int s, const Cut& cut) {
  const MatrixX3i& F = sp.mesh.faces();
  const int nf = sp.mesh.num_faces();
  std::vector<int> side(nf, -1);
  for (int f = 0; f < nf; ++f) {
    if (sp.label[f] != s) continue;
    double sum = 0.0;
    int n = 0;
    for (int c = 0; c < 3; ++c)
      if (std::isfinite(cut.dist[F(f, c)])) sum += cut.dist[F(f, c)], ++n;
    side[f] = n && sum / n < cut.t ? 0 : 1;
  }
  return side;
}

/// The edges between a near and a far face.
std::vector<int> cut_edges(const Mesh& mesh, const std::vector<int>& side) {
  std::vector<int> cut;
  for (int e = 0; e < mesh.num_edges(); ++e) {
    const auto [f0, f1] = mesh.edge_faces(e);
    if (f1 >= 0 && side[f0] >= 0 && side[f1] >= 0 && side[f0] != side[f1]) cut.push_back(e);
  }
  return cut;
}

/// Each connected part of either side becomes a segment (the first near part keeps s), to be
/// tested again.
void relabel_parts(Splitter& sp, int s, const std::vector<int>& side) {
  const int nf = sp.mesh.num_faces();
  std::vector<int> component(nf, -1);
  bool kept = false;
  for (int f0 = 0; f0 < nf; ++f0) {
    if (side[f0] < 0 || component[f0] >= 0) continue;
    const int l = side[f0] == 0 && !kept ? s : sp.next_label++;
    if (l == s) kept = true;
    sp.cut_parts.insert(l);
    std::vector<int> stack{f0};
    component[f0] = l;
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      sp.label[f] = l;
      for (const auto gh : sp.mesh.om().ff_range(sp.mesh.om().face_handle(f))) {
        const int g = gh.idx();
        if (component[g] < 0 && side[g] == side[f]) {
          component[g] = l;
          stack.push_back(g);
        }
      }
    }
    sp.todo.push_back(l);
  }
}

/// Whether the two sides of a cut of segment s, with the vertices their faces give them, leave
/// at most `bound` (sum of w |R x + t - y|^2) in frame k.
bool removes_frame_residual(const Splitter& sp, int s, const std::vector<int>& side, int k,
                            double bound) {
  const int nf = sp.mesh.num_faces();
  std::vector<int> label = sp.label;
  const int other = sp.next_label;
  for (int f = 0; f < nf; ++f)
    if (side[f] == 1) label[f] = other;
  const VectorXi vl = detail::vertex_labels_or_zero(sp.mesh, Eigen::Map<const VectorXi>(label.data(), nf));
  detail::RigidStats near, far;
  for (int v = 0; v < sp.mesh.num_vertices(); ++v)
    if (vl(v) == s) near.add(sp.w(v), sp.x(v), sp.y(k, v));
    else if (vl(v) == other) far.add(sp.w(v), sp.x(v), sp.y(k, v));
  return detail::fit_rigid(near).residual + detail::fit_rigid(far).residual <= bound;
}

/// Whether a trail is a closed loop (its ends joined by an edge).
bool closed_trail(const Mesh& mesh, const VertexPath& t) {
  return t.size() >= 3 && mesh.om()
                              .find_halfedge(mesh.om().vertex_handle(t.back()),
                                             mesh.om().vertex_handle(t.front()))
                              .is_valid();
}

/// Moves a cut of segment s (side: cut_sides) round each neighbouring segment whose border it
/// crosses: the faces of s at that border (sharing a vertex with one of the neighbour's) all go
/// to the side holding most of their area, so no cut edge ends on that border. Whether any moved.
bool round_neighbours(const Splitter& sp, int s, std::vector<int>& side) {
  const MatrixX3i& F = sp.mesh.faces();
  const int nf = sp.mesh.num_faces();
  std::map<int, std::set<int>> others;  // vertex of s's faces -> other segments at it
  for (int f = 0; f < nf; ++f)
    if (sp.label[f] != s)
      for (int c = 0; c < 3; ++c) others[F(f, c)].insert(sp.label[f]);
  std::map<int, std::vector<int>> at_border;  // neighbour -> faces of s at its border
  for (int f = 0; f < nf; ++f) {
    if (side[f] < 0) continue;
    std::set<int> seen;
    for (int c = 0; c < 3; ++c)
      if (const auto it = others.find(F(f, c)); it != others.end())
        for (const int n : it->second)
          if (seen.insert(n).second) at_border[n].push_back(f);
  }
  bool moved = false;
  for (const auto& [n, faces] : at_border) {
    double area[2] = {0.0, 0.0};
    for (const int f : faces) area[side[f]] += sp.mesh.face_areas()(f);
    if (!(area[0] > 0.0) || !(area[1] > 0.0)) continue;
    const int to = area[0] >= area[1] ? 0 : 1;
    for (const int f : faces) side[f] = to;
    moved = true;
  }
  return moved;
}

/// The faces reachable from segment `from`'s faces without entering segment `blocked`'s (the
/// side of their border that `from` is on), by shared edges.
std::vector<char> side_of(const Splitter& sp, int from, int blocked) {
  const int nf = sp.mesh.num_faces();
  std::vector<char> seen(nf, 0);
  std::vector<int> stack;
  for (int f = 0; f < nf; ++f)
    if (sp.label[f] == from) seen[f] = 1, stack.push_back(f);
  while (!stack.empty()) {
    const int f = stack.back();
    stack.pop_back();
    for (const auto gh : sp.mesh.om().ff_range(sp.mesh.om().face_handle(f))) {
      const int g = gh.idx();
      if (!seen[g] && sp.label[g] != blocked) seen[g] = 1, stack.push_back(g);
    }
  }
  return seen;
}

/// The areas on either side of the border between segment `part` and its neighbour `parent`:
/// first the faces reachable from the parent without entering the part, then those reachable
/// from the part without entering the parent and not from the parent's side (a part bordering
/// other segments too, a head that an arm touches beside its neck, reaches round through them
/// to the whole body: that body is the parent's side, not the part's).
std::pair<double, double> side_areas(const Splitter& sp, int part, int parent) {
  const std::vector<char> theirs = side_of(sp, parent, part), own = side_of(sp, part, parent);
  std::pair<double, double> out{0.0, 0.0};
  for (int f = 0; f < sp.mesh.num_faces(); ++f) {
    if (theirs[f]) out.first += sp.mesh.face_areas()(f);
    else if (own[f]) out.second += sp.mesh.face_areas()(f);
  }
  return out;
}

/// A chain fitted inside one part of a limb's end, hanging from the vertices `parent`: its best
/// two-bone chain, the one-bone baseline, and whether its bones bend (kBendAngle in some frame,
/// where the chain explains the motion clearly better than one bone).
struct ChainTry {
  detail::ChainFit best;    ///< the two-bone chain of least residual (over the fitted frames)
  double one_cost = 0.0;    ///< one bone blended with the parent, same frames
  detail::ChainInput in;      ///< the fit's input (in.dist: the distance from the border)
  std::vector<double> levels;  ///< the joint levels tried
  FrameMatrix spread_frames;   ///< the fitted frames when spread (stride > 1)
  bool bends = false;
};

/// The fitted frames: spread over a longer sequence (a fit costs members x frames; a long
/// sequence repeats its poses), chosen by the segment's size so every part of it uses the same.
int chain_stride(const Splitter& sp, std::size_t members) {
  const int fitted = std::clamp(static_cast<int>(kChainFitWork / static_cast<double>(members)),
                                kChainMinFitFrames, kChainMaxFitFrames);
  return (sp.K + fitted - 1) / fitted;
}

/// The part's rigid motion (its vertices' Kabsch fit) on every stride-th frame, as ChainInput's
/// parent rows.
std::vector<Eigen::Matrix<double, 12, 1>> part_motion(const Splitter& sp,
                                                      const std::vector<int>& vertices, int stride) {
  const int K = (sp.K + stride - 1) / stride;
  std::vector<Eigen::Matrix<double, 12, 1>> out(K);
  tbb::parallel_for(0, K, [&](int i) {
    detail::RigidStats st;
    for (const int v : vertices) st.add(sp.w(v), sp.x(v), sp.y(i * stride, v));
    const detail::RigidFit f = detail::fit_rigid(st);
    for (int r = 0; r < 3; ++r)
      for (int q = 0; q < 3; ++q) out[i](3 * r + q) = f.R(r, q);
    out[i].tail<3>() = f.t;
  });
  return out;
}

/// Fits the two-bone chains of the part `members` (inside[v] per mesh vertex, total area
/// `weight`), measured from `source`, blended with `parent`'s rigid motion.
ChainTry fit_chain(const Splitter& sp, const std::vector<int>& members,
                   const std::vector<char>& inside, double weight, const std::vector<int>& source,
                   const std::vector<int>& parent, int stride) {
  ChainTry out;
  detail::ChainInput& in = out.in;
  in.members = members;
  in.dist = distance_within(sp.mesh, inside, source);
  std::vector<std::pair<double, double>> sorted;  // (distance, area)
  for (const int v : members)
    if (std::isfinite(in.dist[v])) sorted.emplace_back(in.dist[v], sp.w(v));
  if (sorted.empty() || sorted.size() != members.size()) return out;  // every member needed
  std::sort(sorted.begin(), sorted.end());
  const double length = sorted.back().first;
  if (length < 2.0 * kMinChainPartLength * sp.diag) return out;
  const double min_area = kMinCutPartAreaFraction * sp.total_area;
  std::vector<double>& levels = out.levels;
  double near_area = 0.0;
  std::size_t next = 0;
  for (int i = 1; i < kChainCandidates; ++i) {
    const double t = sorted[static_cast<std::size_t>(i) * (sorted.size() - 1) / kChainCandidates].first;
    for (; next < sorted.size() && sorted[next].first < t; ++next) near_area += sorted[next].second;
    if (t < kMinChainPartLength * sp.diag || length - t < kMinChainPartLength * sp.diag ||
        near_area < min_area || weight - near_area < min_area)
      continue;
    if (levels.empty() || t > levels.back()) levels.push_back(t);
  }
  if (levels.empty()) return out;
  const int K = (sp.K + stride - 1) / stride;
  FrameMatrix& spread_frames = out.spread_frames;
  if (stride > 1) {
    spread_frames.resize(K, sp.frames.cols());
    for (int i = 0; i < K; ++i) spread_frames.row(i) = sp.frames.row(i * stride);
  }
  in.parent = part_motion(sp, parent, stride);
  in.border_blend = kChainBorderBlend * sp.diag;
  const Eigen::Ref<const FrameMatrix> frames =
      stride > 1 ? Eigen::Ref<const FrameMatrix>(spread_frames) : sp.frames;
  detail::fit_two_bone_chains(sp.mesh, frames, in, levels, out.best);
  if (out.best.frame_angle.empty()) return out;
  const detail::ChainFit one = detail::fit_one_bone(sp.mesh, frames, in);
  out.one_cost = one.cost;
  if (!(one.cost > 0.0)) return out;
  double bend_one = 0.0, bend_chain = 0.0;  // over the frames where the bones turn by kBendAngle
  for (int k = 0; k < K; ++k)
    if (out.best.frame_angle[k] >= detail::kBendAngle)
      bend_one += one.frame_cost[k], bend_chain += out.best.frame_cost[k];
  out.bends = bend_one > 0.0 && bend_chain <= kChainMaxBendRatio * kChainMaxBendRatio * bend_one;
  return out;
}

/// Side of each face with mask[f]: 0 near (the mean distance of its finite vertices below t),
/// 1 far; -1 for the other faces.
std::vector<int> sides_by_level(const Splitter& sp, const std::vector<char>& mask,
                                const std::vector<double>& dist, double t) {
  const MatrixX3i& F = sp.mesh.faces();
  std::vector<int> side(sp.mesh.num_faces(), -1);
  for (int f = 0; f < sp.mesh.num_faces(); ++f) {
    if (!mask[f]) continue;
    double sum = 0.0;
    int n = 0;
    for (int c = 0; c < 3; ++c)
      if (std::isfinite(dist[F(f, c)])) sum += dist[F(f, c)], ++n;
    side[f] = n && sum / n < t ? 0 : 1;
  }
  return side;
}

/// Whether the faces with mask[f] form one piece (by shared edges).
bool one_piece(const Splitter& sp, const std::vector<char>& mask) {
  const int nf = sp.mesh.num_faces();
  const int f0 = static_cast<int>(std::find(mask.begin(), mask.end(), 1) - mask.begin());
  if (f0 >= nf) return false;
  std::vector<char> seen(nf, 0);
  std::vector<int> stack{f0};
  seen[f0] = 1;
  int count = 0;
  while (!stack.empty()) {
    const int f = stack.back();
    stack.pop_back();
    ++count;
    for (const auto gh : sp.mesh.om().ff_range(sp.mesh.om().face_handle(f))) {
      const int g = gh.idx();
      if (!seen[g] && mask[g]) seen[g] = 1, stack.push_back(g);
    }
  }
  return count == std::count(mask.begin(), mask.end(), 1);
}

/// A segment that no cut separates but whose motion smoothly blended bones explain (a foot
/// skinned over its length to the bone above and the bone below the ankle): cut where the
/// chain's joints are, so the rig gets the bones; returns the number of cuts made. A two-bone
/// chain is measured against one bone, both blended with the neighbour the distance is
/// measured from. When it bends but leaves too much residual (a leg bending at its elbow and
/// its wrist), a joint is added at the level that lowers the residual most, up to
/// sp.max_chain_bones bones, each added joint judged against the chain without it as the
/// first is against one bone. `nonrigid`: the segment is above the residual test and
/// SegmentSplitOptions::nonrigid_chains is on (a limb's middle is tried too, and the joints that
/// bend are kept when the residual stays above the limit).
int try_chain(Splitter& sp, int s, const VectorXi& vlabel, const Members& m, bool nonrigid,
              const std::vector<std::vector<int>>& sources, const std::vector<int>& neighbours,
              std::vector<VertexPath>& loops) {
  // Only the segmentation's own segments: the parts of a cut are pieces its greedy search chose
  // (it may fall between two joints), and a chain in one would add a third joint.
  if (!sp.chain_cuts || sp.cut_parts.count(s)) return 0;
  // A limb's end: one neighbour holds most of the border. A segment between several has
  // several bends (a torso's arm tops, hips and spine), which no one chain describes.
  std::size_t border_size = 0, main = 0;
  int pieces = 0;  // border pieces along two or more neighbours
  for (std::size_t si = 0; si < sources.size(); ++si)
    if (neighbours[si] >= 0) {
      border_size += sources[si].size();
      if (sources[si].size() > sources[main].size() || neighbours[main] < 0) main = si;
    } else {
      ++pieces;
    }
  if (border_size == 0 || neighbours[main] < 0) return 0;
  if (static_cast<double>(sources[main].size()) < kChainMainBorder * static_cast<double>(border_size)) {
    // A limb's middle (an upper arm between the body and the forearm) well off rigid: two
    // neighbours whose borders do not touch, so the level sets from one are rings across the
    // tube up to the other. Its chain hangs from the neighbour on the larger side (the body's).
    // Not for a nearly rigid middle (the bend test): on crane such a joint left the rig's RMS
    // as it was and its max error larger.
    if (!nonrigid || sources.size() != 2 || pieces != 0) return 0;
    main = side_areas(sp, s, neighbours[0]).first >= side_areas(sp, s, neighbours[1]).first ? 0 : 1;
  }
  const int parent = neighbours[main];
  // A limb's end hangs from the larger side of its border (a foot from the body, an ear from
  // the head, a paw from the rest of the leg and the body). On the larger side (the body, the
  // bend at the border blended into it) a chain fits that blend with a band just under the
  // border: a second joint beside the true one.
  const auto [parent_side, own_side] = side_areas(sp, s, parent);
  if (parent_side <= own_side) return 0;
  const Members parent_members = members_of(sp, parent, vlabel);
  const int stride = chain_stride(sp, m.vertices.size());
  const int K = (sp.K + stride - 1) / stride;
  ChainTry c = fit_chain(sp, m.vertices, m.inside, m.weight, sources[main],
                         parent_members.vertices, stride);
  if (!c.bends) return 0;
  // A chain of b bones may leave sqrt(b - 1) times kChainMaxResidual: each of its b - 1 joints
  // a two-bone chain's worth of residual, in quadrature.
  const auto limit = [&](std::size_t joints) {
    return kChainMaxResidual * std::sqrt(static_cast<double>(joints)) * sp.diag;
  };
  detail::ChainFit chain = std::move(c.best);
  std::vector<double> joints{chain.t};
  const int most = std::min(sp.max_chain_bones, kMaxCuts - sp.cuts + 1);
  const Eigen::Ref<const FrameMatrix> frames =
      stride > 1 ? Eigen::Ref<const FrameMatrix>(c.spread_frames) : sp.frames;
  // The chain with one more joint, when it is allowed (at most `most` bones) and its added
  // joint is judged as the first: over the frames where its bones turn by kBendAngle, it leaves
  // at most kChainMaxBendRatio of the shorter chain's residual. Else nothing.
  const auto longer_chain = [&]() -> std::optional<detail::ChainFit> {
    if (static_cast<int>(joints.size()) + 1 >= most) return std::nullopt;
    detail::ChainFit longer;
    detail::fit_longer_chains(sp.mesh, frames, c.in, joints, c.levels, longer);
    if (longer.joint_frame_angle.empty()) return std::nullopt;
    // Each earlier joint chosen again with the others held (the best two-bone joint of a limb
    // bending in two places need not be either of the three-bone chain's).
    const double added_level = longer.added;
    for (std::size_t i = 0; i < longer.levels.size(); ++i) {
      if (longer.levels[i] == added_level) continue;
      std::vector<double> held = longer.levels;
      held.erase(held.begin() + static_cast<std::ptrdiff_t>(i));
      detail::ChainFit moved;
      detail::fit_longer_chains(sp.mesh, frames, c.in, held, c.levels, moved);
      if (moved.cost < longer.cost) longer = std::move(moved);
    }
    longer.added = added_level;
    if (longer.joint_frame_angle.empty()) return std::nullopt;
    const std::size_t added = static_cast<std::size_t>(
        std::find(longer.levels.begin(), longer.levels.end(), longer.added) - longer.levels.begin());
    if (added >= longer.joint_frame_angle.size()) return std::nullopt;
    double bend_short = 0.0, bend_long = 0.0;
    for (int k = 0; k < K; ++k)
      if (longer.joint_frame_angle[added][k] >= detail::kBendAngle)
        bend_short += chain.frame_cost[k], bend_long += longer.frame_cost[k];
    if (!(bend_short > 0.0) || bend_long > kChainMaxBendRatio * kChainMaxBendRatio * bend_short ||
        !(longer.cost < chain.cost))
      return std::nullopt;
    return longer;
  };
  while (std::sqrt(chain.cost / (m.weight * K)) > limit(joints.size())) {
    std::optional<detail::ChainFit> longer = longer_chain();
    // No longer chain passes. A segment well off rigid keeps the joints its chain bends at (each
    // explains a 20-degree bend clearly better than one bone, and no rigid cut does); one nearly
    // rigid is cut only by a chain that explains it.
    if (!longer) {
      if (nonrigid) break;
      return 0;
    }
    joints = longer->levels;
    chain = std::move(*longer);
  }
  // The cuts, from the border down, each inside the far side of the one before: every one a
  // closed loop round the part.
  std::vector<char> mask(sp.mesh.num_faces(), 0);
  for (int f = 0; f < sp.mesh.num_faces(); ++f) mask[f] = sp.label[f] == s;
  std::vector<std::vector<int>> sides;
  std::vector<VertexPath> all_trails;
  std::vector<int> chain_edges;
  for (const double t : joints) {
    std::vector<int> side = sides_by_level(sp, mask, c.in.dist, t);
    const std::vector<int> edges = cut_edges(sp.mesh, side);
    if (edges.empty()) return 0;
    chain_edges.insert(chain_edges.end(), edges.begin(), edges.end());
    std::vector<VertexPath> trails = cut_trails(sp.mesh, edges);
    for (const auto& tr : trails)
      if (!closed_trail(sp.mesh, tr)) return 0;
    for (int f = 0; f < sp.mesh.num_faces(); ++f) mask[f] = side[f] == 1;
    // A further cut splits one piece: its label is the label of every face it splits.
    if (sides.size() + 1 < joints.size() && !one_piece(sp, mask)) return 0;
    for (auto& tr : trails) all_trails.push_back(std::move(tr));
    sides.push_back(std::move(side));
  }
  // The bones are the model of the segment's motion: its parts are not tested again (a part of
  // a smooth blend is no more rigid than the whole and would be cut once more).
  const std::size_t queued = sp.todo.size();
  int l = s;
  for (const auto& side : sides) {
    relabel_parts(sp, l, side);
    for (int f = 0; f < sp.mesh.num_faces(); ++f)
      if (side[f] == 1) l = sp.label[f];
  }
  sp.todo.resize(queued);
  sp.chain_edges.insert(sp.chain_edges.end(), chain_edges.begin(), chain_edges.end());
  for (auto& tr : all_trails) loops.push_back(std::move(tr));
  return static_cast<int>(sides.size());
}

/// One attempt on segment s; the number of cuts made (their trails appended to `loops`).
int try_split(Splitter& sp, int s, const VectorXi& vlabel, std::vector<VertexPath>& loops) {
  const Members m = members_of(sp, s, vlabel);
  if (m.vertices.size() < static_cast<std::size_t>(kMinCutVertices) || !(m.weight > 0.0))
    return 0;
  const Residuals r = residuals_of(sp, m);
  if (!r.residual_test && !r.bend_test) return 0;
  Cut best;
  std::vector<int> neighbours;  // per source: the neighbour it borders, or -1
  const std::vector<std::vector<int>> sources = cut_sources(sp, s, vlabel, m, neighbours);
  {
    // Each source's search on its own (side by side: one search's loops are short), then the
    // cheapest taken in source order, as one search after the other would.
    std::vector<Cut> per_source(sources.size());
    tbb::parallel_for(std::size_t{0}, sources.size(),
                      [&](std::size_t i) { try_cuts_from(sp, m, sources[i], per_source[i]); });
    for (Cut& cut : per_source)
      if (cut.cost < best.cost) best = std::move(cut);
  }
  if (best.dist.empty()) return 0;
  // Kept when it removes most of the residual over all frames, or when the parts turn against
  // each other by kBendAngle in a frame whose residual the cut mostly removes (a bend: a knee
  // bent in one pose of a long sequence, a short tip turning on a longer part).
  const bool removes_residual =
      r.residual_test && std::sqrt(best.cost / (m.weight * sp.K)) <= kSplitMaxRatio * r.rms;
  // The frame where the parts turn most must be one whose residual the cut mostly removes:
  // within a smoothly skinned bend, a piece of the blend turns against the rest too, but
  // bends itself, so cutting it off removes less.
  const int most = static_cast<int>(
      std::max_element(best.frame_angle.begin(), best.frame_angle.end()) - best.frame_angle.begin());
  // A thin band is no part: next to a joint whose ring of vertices moves with the other side,
  // the band between two rings turns half-way and would be cut off.
  const bool bends = r.bend_test && best.shorter >= kMinBendPartLength * sp.diag &&
                     best.frame_angle[most] >= detail::kBendAngle &&
                     best.frame_cost[most] <= kSplitMaxRatio * kSplitMaxRatio * r.frame[most];
  if (!removes_residual && !bends)
    return try_chain(sp, s, vlabel, m, sp.nonrigid_chains && r.residual_test, sources, neighbours,
                     loops);
  std::vector<int> side = cut_sides(sp, s, best);
  // A bend's level set that crosses a neighbour's border (a torso's across a leg's top) goes
  // round it: the neighbour then hangs from one part, and the cut is a loop.
  const bool moved = !removes_residual && sp.round_neighbours && round_neighbours(sp, s, side);
  const std::vector<int> cut = cut_edges(sp.mesh, side);
  if (cut.empty()) return 0;
  std::vector<VertexPath> trails = cut_trails(sp.mesh, cut);
  // A bend's cut goes round the part: one still ending on another boundary (between two
  // neighbours, or on a hole) runs along the part.
  if (!removes_residual)
    for (const auto& t : trails)
      if (!closed_trail(sp.mesh, t)) return 0;
  // A thin part, or one whose faces were moved, is checked again with its faces' vertices.
  if (!removes_residual && (best.shorter < kThinBendPartLength * sp.diag || moved) &&
      !removes_frame_residual(sp, s, side, most, kSplitMaxRatio * kSplitMaxRatio * r.frame[most]))
    return 0;
  relabel_parts(sp, s, side);
  for (auto& t : trails) loops.push_back(std::move(t));
  return 1;
}

}  // namespace

SegmentSplit split_nonrigid_segments(const Mesh& reference,
                                     const Eigen::Ref<const FrameMatrix>& frames,
                                     const VectorXi& face_labels,
                                     const SegmentMergeOptions& merge,
                                     const SegmentSplitOptions& options) {
  detail::check_face_labels(reference, face_labels);
  validate_frames(frames, reference.num_vertices());
  if (!(merge.rigid_tolerance >= 0.0) || !std::isfinite(merge.rigid_tolerance))
    throw InvalidInput("rigid_tolerance must be >= 0");
  if (options.max_chain_bones < 2 || options.max_chain_bones > kMaxChainBonesLimit)
    throw InvalidInput("max_chain_bones must be in 2..8");
  const int nf = reference.num_faces();
  const int K = static_cast<int>(frames.rows());
  std::vector<int> label(face_labels.data(), face_labels.data() + nf);
  SegmentSplit out;
  if (K < 2 || nf == 0) {
    out.labels = detail::renumbered(reference, label);
    return out;
  }
  const double diag = reference.bbox_diagonal();
  const int next_label = *std::max_element(label.begin(), label.end()) + 1;
  Splitter sp{reference, frames, K, diag, reference.vertex_areas().sum(),
              std::max(kSplitTolerance, merge.rigid_tolerance) * diag, std::move(label),
              next_label, {}, {}};
  sp.chain_cuts = options.chain_cuts;
  sp.nonrigid_chains = options.nonrigid_chains;
  sp.round_neighbours = options.bend_cuts_round_neighbours;
  sp.max_chain_bones = options.max_chain_bones;
  for (int l = next_label - 1; l >= 0; --l) sp.todo.push_back(l);
  const auto vertex_labels = [&] {
    return detail::vertex_labels_or_zero(reference, Eigen::Map<const VectorXi>(sp.label.data(), nf));
  };
  VectorXi vlabel = vertex_labels();
  while (!sp.todo.empty() && out.num_splits < kMaxCuts) {
    const int s = sp.todo.back();
    sp.todo.pop_back();
    if (const int cuts = try_split(sp, s, vlabel, out.loops)) {
      out.num_splits += cuts;
      sp.cuts = out.num_splits;
      vlabel = vertex_labels();
    }
  }
  out.labels = detail::renumbered(reference, sp.label);
  out.chain_cut_edges = std::move(sp.chain_edges);
  return out;
}

}  // namespace meshseg
