#include "meshseg/animation.h"

#include "meshseg/errors.h"
#include "stopwatch.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <memory>
#include <mutex>
#include <sstream>

namespace meshseg {
namespace {

using detail::Clock;
using detail::seconds_since;

/// Take the global curvature and the SDF of every frame from the reference frame (not in the
/// thesis): 6-8 times faster per frame; the sign of H differs from the full per-frame features
/// on 1-15% of the edges (many are near 0). false = the thesis' full per-frame features.
constexpr bool kReusePoseInvariantCriteria = true;
/// The merged function's interest edges are its top this fraction of edges (never below H = 0):
/// rig error 0.4-1.9% on the shared animations; 0.15 left the hind legs of cat, lion and cow
/// without a boundary (flagged not articulated).
constexpr double kInterestFraction = 0.25;
/// Edges ahead whose rows evaluate_frame() requests from memory before it needs them.
constexpr int kPrefetchAhead = 8;
/// Edges per block of the pose-invariant feature assembly (1 MB of features).
constexpr int kFeatureBlock = 4096;

}  // namespace

MatrixX3d frame_positions(const Eigen::Ref<const FrameMatrix>& frames, int k) {
  const Eigen::Index nv = frames.cols() / 3;
  return Eigen::Map<const MatrixX3d>(frames.row(k).data(), nv, 3);
}

void validate_frames(const Eigen::Ref<const FrameMatrix>& frames, int num_vertices) {
  if (frames.rows() == 0) throw InvalidInput("frames: no frames");
  if (frames.cols() != 3 * static_cast<Eigen::Index>(num_vertices)) {
    std::ostringstream s;
    s << "frames have " << frames.cols() / 3.0 << " vertices per frame (" << frames.cols()
      << " coordinates) but the mesh has " << num_vertices;
    throw InvalidInput(s.str());
  }
  for (Eigen::Index k = 0; k < frames.rows(); ++k)
    for (Eigen::Index c = 0; c < frames.cols(); ++c)
      if (!std::isfinite(frames(k, c))) {
        std::ostringstream s;
        s << "frames: frame " << k << " vertex " << c / 3 << " has a non-finite position";
        throw InvalidInput(s.str());
      }
}

namespace {

/// The vertex of face f that is neither a nor b (as edge_features.cpp).
int third_vertex(const MatrixX3i& F, int f, int a, int b) {
  for (int k = 0; k < 3; ++k)
    if (F(f, k) != a && F(f, k) != b) return F(f, k);
  return F(f, 0);
}

/// The criterion column an edge feature is made of (-1: the dihedral angle).
int feature_criterion(int feature) {
  if (feature == kNumEdgeFeatures - 1) return -1;
  return (feature % (2 * kNumCriteria)) / 2;
}

/// The mesh with vertex i the i-th of reference.spatial_vertex_order(), its faces (and corners)
/// in the reference's order.
Mesh ranked_by_spatial_order(const Mesh& reference) {
  const std::vector<int>& order = reference.spatial_vertex_order();
  const int nv = reference.num_vertices();
  std::vector<int> rank(nv);
  MatrixX3d V(nv, 3);
  for (int i = 0; i < nv; ++i) {
    rank[order[i]] = i;
    V.row(i) = reference.positions().row(order[i]);
  }
  const MatrixX3i& F = reference.faces();
  MatrixX3i ranked_faces(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ranked_faces(f, k) = rank[F(f, k)];
  return Mesh::from_arrays(V, ranked_faces);
}

constexpr int kGlobalCurvatureColumn = 6, kShapeDiameterColumn = 7;
constexpr int kRingBegin = 2 * kNumCriteria;
constexpr int kDihedral = kNumEdgeFeatures - 1;

}  // namespace

struct FrameBoundaryEvaluator::FrameWorkspace {
  explicit FrameWorkspace(const Mesh& reference) : posed(reference) {}
  Mesh posed;  // the reference's topology tables and spatial orders, a frame's geometry
  CurvatureWorkspace curvature;
  MatrixXdRow criteria;
  // Row-major copies of the posed face normals and positions: an edge reads whole rows.
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> normals, P;
  MatrixX3d positions;  // the frame's positions by rank
  // Without keep_frames: a frame's H, and the maximum over the frames this workspace took in
  // the current evaluate() call (valid while the call holds it).
  VectorXd H, H_max;
};

FrameBoundaryEvaluator::~FrameBoundaryEvaluator() = default;

FrameBoundaryEvaluator::FrameBoundaryEvaluator(const Mesh& reference,
                                               const MatrixXdRow& reference_criteria,
                                               const BoostedStumps& model,
                                               const FrameBoundaryOptions& options)
    : reference_(reference),
      reference_criteria_(reference_criteria),
      model_(model),
      options_(options),
      ranked_(ranked_by_spatial_order(reference)) {
  if (kReusePoseInvariantCriteria &&
      (reference_criteria.rows() != reference.num_vertices() ||
       reference_criteria.cols() != kNumCriteria))
    throw InvalidInput("reference_criteria must be #V by 8 (the reference frame's vertex "
                       "criteria)");
  if (model.num_features != kNumEdgeFeatures)
    throw InvalidInput("the model expects " + std::to_string(model.num_features) +
                       " features, edge features have " + std::to_string(kNumEdgeFeatures));
  // Throws for a malformed model (no stumps, a feature out of range, a bad polarity or alpha).
  ::meshseg::evaluate(model_, MatrixXdRow::Zero(1, kNumEdgeFeatures));
  for (const Stump& st : model_.stumps) alpha_sum_ += st.alpha;

  const int ns = static_cast<int>(model_.stumps.size());
  invariant_stump_.assign(ns, 0);
  needs_feature_.assign(kNumEdgeFeatures, 0);
  for (int t = 0; t < ns; ++t) {
    const int criterion = feature_criterion(model_.stumps[t].feature);
    invariant_stump_[t] = kReusePoseInvariantCriteria && (criterion == kGlobalCurvatureColumn ||
                                                          criterion == kShapeDiameterColumn);
    if (!invariant_stump_[t]) needs_feature_[model_.stumps[t].feature] = 1;
  }
  for (int j = 0; j < kNumEdgeFeatures; ++j)
    if (needs_feature_[j]) needed_.push_back(j);
  // Each stump's vote below and above its threshold, as combined_votes() forms them.
  votes_.resize(2 * ns);
  for (int t = 0; t < ns; ++t) {
    const Stump& st = model_.stumps[t];
    votes_[2 * t] = -st.polarity * st.alpha;
    votes_[2 * t + 1] = st.polarity * st.alpha;
  }

  // Edges with their side vertices, ordered along the vertices' spatial order so that a block
  // of edges reads nearby criteria rows.
  const int ne = reference.num_edges(), nv = reference.num_vertices();
  const MatrixX3i& F = reference.faces();
  const MatrixX2i& E = reference.edges();
  std::vector<int> rank(nv);
  const std::vector<int>& vertex_order = reference.spatial_vertex_order();
  for (int i = 0; i < nv; ++i) rank[vertex_order[i]] = i;
  std::vector<std::pair<int, int>> keyed(ne);
  for (int e = 0; e < ne; ++e) keyed[e] = {std::min(rank[E(e, 0)], rank[E(e, 1)]), e};
  std::sort(keyed.begin(), keyed.end());
  edges_.resize(ne);
  std::vector<int> position(ne);
  for (int i = 0; i < ne; ++i) {
    const int e = keyed[i].second, a = E(e, 0), b = E(e, 1);
    const auto [f0, f1] = reference.edge_faces(e);
    const int c = third_vertex(F, f0, a, b), d = f1 >= 0 ? third_vertex(F, f1, a, b) : c;
    edges_[i] = {e, rank[a], rank[b], rank[c], rank[d], f0, f1};
    position[e] = i;
  }
  // OpenMesh numbers edges and their halfedges in the order the faces create them, whatever
  // the vertex numbers: the same edges and edge faces as the reference (checked).
  const MatrixX2i& ranked_edges = ranked_.edges();
  bool same_edges = ranked_.num_edges() == ne;
  for (int e = 0; same_edges && e < ne; ++e) {
    const int a = rank[E(e, 0)], b = rank[E(e, 1)];
    same_edges = ranked_edges(e, 0) == std::min(a, b) && ranked_edges(e, 1) == std::max(a, b) &&
                 ranked_.edge_faces(e) == reference.edge_faces(e);
  }
  if (!same_edges) throw InvalidInput("FrameBoundaryEvaluator: the renumbered reference has other edges");
  ranked_criteria_.resize(nv, reference_criteria.cols());
  if (reference_criteria.rows() == nv)
    for (int i = 0; i < nv; ++i) ranked_criteria_.row(i) = reference_criteria.row(vertex_order[i]);

  // The votes of the stumps on pose-invariant features, once: those features are the same in
  // every frame (assembled from the reference's criteria as edge_features_posed does).
  words_per_edge_ = (ns + 63) / 64;
  invariant_above_.assign(static_cast<std::size_t>(ne) * words_per_edge_, 0);
  if (std::find(invariant_stump_.begin(), invariant_stump_.end(), 1) == invariant_stump_.end())
    return;
  tbb::parallel_for(tbb::blocked_range<int>(0, ne, kFeatureBlock),
                    [&](const tbb::blocked_range<int>& r) {
                      MatrixXdRow block(r.size(), kNumEdgeFeatures);
                      assemble_edge_features(reference_, reference_criteria_, r.begin(), r.end(),
                                             block);
                      for (int e = r.begin(); e != r.end(); ++e) {
                        std::uint64_t* bits =
                            &invariant_above_[static_cast<std::size_t>(position[e]) *
                                              words_per_edge_];
                        for (int t = 0; t < ns; ++t) {
                          const Stump& st = model_.stumps[t];
                          if (!invariant_stump_[t]) continue;
                          const double x = block(e - r.begin(), st.feature);
                          if (!std::isfinite(x))
                            throw InvalidInput("reference_criteria: edge " + std::to_string(e) +
                                               ": feature " + edge_feature_names()[st.feature] +
                                               " is not finite");
                          if (x > st.threshold) bits[t >> 6] |= std::uint64_t{1} << (t & 63);
                        }
                      }
                    });
}

void FrameBoundaryEvaluator::evaluate_frame(FrameWorkspace& work, double* H) const {
  const Mesh& mesh = work.posed;  // ranked_'s numbering
  const MatrixXdRow& C = work.criteria;
  const bool dihedral = needs_feature_[kDihedral];
  if (dihedral) {
    work.normals = mesh.face_normals();
    work.P = mesh.normalized_positions();
  }
  const auto& normals = work.normals;
  const auto& P = work.P;
  const std::vector<int>& offsets = mesh.adjacency_offsets();
  const std::vector<int>& targets = mesh.adjacency_targets();
  const int ns = static_cast<int>(model_.stumps.size());
  const std::vector<int>& needed = needed_;
  const std::vector<double>& votes = votes_;
  const bool ring = std::any_of(needed.begin(), needed.end(),
                                [](int j) { return j >= kRingBegin && j < kDihedral; });
  const auto& names = edge_feature_names();
  // The criteria whose side or ring features a stump reads (the others are not formed: the
  // pose-invariant ones' votes are precomputed).
  int side_k[kNumCriteria], ring_k[kNumCriteria], num_side = 0, num_ring = 0;
  for (int k = 0; k < kNumCriteria; ++k) {
    if (needs_feature_[2 * k] || needs_feature_[2 * k + 1]) side_k[num_side++] = k;
    if (needs_feature_[kRingBegin + 2 * k] || needs_feature_[kRingBegin + 2 * k + 1])
      ring_k[num_ring++] = k;
  }
  // ring_mean() of edge_features.cpp on those criteria: the mean of each over the neighbours
  // of v other than a and b, summed in adjacency order (v's own values without such a
  // neighbour).
  const auto ring_mean = [&](int v, int a, int b, double* out) {
    double sum[kNumCriteria] = {};
    int count = 0;
    for (int i = offsets[v]; i < offsets[v + 1]; ++i) {
      const int w = targets[i];
      if (w == a || w == b) continue;
      const double* row = C.row(w).data();
      for (int q = 0; q < num_ring; ++q) sum[q] += row[ring_k[q]];
      ++count;
    }
    const double* own = C.row(v).data();
    for (int q = 0; q < num_ring; ++q)
      out[ring_k[q]] = count == 0 ? own[ring_k[q]] : sum[q] / static_cast<double>(count);
  };
  tbb::parallel_for(tbb::blocked_range<int>(0, static_cast<int>(edges_.size()), 2048),
                    [&](const tbb::blocked_range<int>& r) {
    double x[kNumEdgeFeatures];
    double ring_c[kNumCriteria] = {}, ring_d[kNumCriteria] = {};
    for (int i = r.begin(); i != r.end(); ++i) {
      const EdgeCorners& g = edges_[i];
      if (i + kPrefetchAhead < r.end()) {
        // The rows a later edge reads (by face and vertex id, not in edge order): requested
        // now, they are in cache when that edge comes.
        const EdgeCorners& h = edges_[i + kPrefetchAhead];
        __builtin_prefetch(C.row(h.c).data());
        __builtin_prefetch(C.row(h.d).data());
        if (dihedral) {
          __builtin_prefetch(normals.row(h.f0).data());
          if (h.f1 >= 0) __builtin_prefetch(normals.row(h.f1).data());
        }
      }
      // The features exactly as assemble_edge_features() and signed_dihedral_angle() form them.
      const double* side_c = C.row(g.c).data();
      const double* side_d = C.row(g.d).data();
      for (int q = 0; q < num_side; ++q) {
        const int k = side_k[q];
        x[2 * k] = side_c[k] + side_d[k];
        x[2 * k + 1] = std::abs(side_c[k] - side_d[k]);
      }
      if (ring) {
        ring_mean(g.c, g.a, g.b, ring_c);
        if (g.f1 >= 0)
          ring_mean(g.d, g.a, g.b, ring_d);
        else
          std::copy(ring_c, ring_c + kNumCriteria, ring_d);
        for (int q = 0; q < num_ring; ++q) {
          const int k = ring_k[q];
          x[kRingBegin + 2 * k] = ring_c[k] + ring_d[k];
          x[kRingBegin + 2 * k + 1] = std::abs(ring_c[k] - ring_d[k]);
        }
      }
      if (dihedral) {
        if (g.f1 < 0) {
          x[kDihedral] = 0.0;
        } else {
          const Eigen::Vector3d n0 = normals.row(g.f0).transpose(),
                                n1 = normals.row(g.f1).transpose();
          const double angle = std::atan2(n0.cross(n1).norm(), n0.dot(n1));
          const Eigen::Vector3d pa = P.row(g.a).transpose(), pd = P.row(g.d).transpose();
          x[kDihedral] = n0.dot(pd - pa) <= 0.0 ? angle : -angle;
        }
      }
      for (const int j : needed)
        if (!std::isfinite(x[j]))
          throw InvalidInput("edge " + std::to_string(g.e) + ": feature " + names[j] +
                             " is not finite");
      // evaluate(): votes added in model order, divided by the sum of the alphas.
      const std::uint64_t* bits =
          &invariant_above_[static_cast<std::size_t>(i) * words_per_edge_];
      double f = 0.0;
      for (int t = 0; t < ns; ++t) {
        const Stump& st = model_.stumps[t];
        const bool above = invariant_stump_[t] ? ((bits[t >> 6] >> (t & 63)) & 1) != 0
                                               : x[st.feature] > st.threshold;
        f += votes[2 * t + above];  // indexed, not branched: the outcomes are unpredictable
      }
      H[g.e] = f / alpha_sum_;
    }
  });
}

FrameBoundaryFunctions FrameBoundaryEvaluator::evaluate(
    const Eigen::Ref<const FrameMatrix>& frames, bool keep_frames) const {
  validate_frames(frames, reference_.num_vertices());
  const int n = static_cast<int>(frames.rows()), ne = reference_.num_edges();
  FrameBoundaryFunctions out;
  out.H.resize(keep_frames ? n : 0, ne);
  // Without keep_frames, the workspaces holding this call's maxima stay out of the shared pool
  // until the call ends (another call running at the same time must not take them).
  std::vector<std::unique_ptr<FrameWorkspace>> held;
  std::mutex held_mutex;
  std::atomic<double> feature_seconds{0.0}, h_seconds{0.0};
  std::exception_ptr failure;
  int failed_frame = n;
  std::mutex failure_mutex;
  const auto add = [](std::atomic<double>& total, double s) {
    double old = total.load();
    while (!total.compare_exchange_weak(old, old + s)) {
    }
  };
  tbb::parallel_for(0, n, [&](int k) {
    std::unique_ptr<FrameWorkspace> work;
    bool holds_max = false;  // work's H_max is this call's (taken from `held`, or set below)
    {
      std::lock_guard<std::mutex> lock(held_mutex);
      if (!held.empty()) {
        work = std::move(held.back());
        held.pop_back();
        holds_max = true;
      }
    }
    if (!work) {
      std::lock_guard<std::mutex> lock(pool_mutex_);
      if (!pool_.empty()) {
        work = std::move(pool_.back());
        pool_.pop_back();
      }
    }
    try {
      auto start = Clock::now();
      if (!work) work = std::make_unique<FrameWorkspace>(ranked_);
      MatrixX3d& positions = work->positions;
      positions.resize(reference_.num_vertices(), 3);
      // ranked_'s vertex i is the reference's vertex_order[i].
      const std::vector<int>& vertex_order = reference_.spatial_vertex_order();
      for (Eigen::Index i = 0; i < positions.rows(); ++i)
        for (int c = 0; c < 3; ++c) positions(i, c) = frames(k, 3 * vertex_order[i] + c);
      work->posed.update_array_positions(positions);  // the frame path reads no OpenMesh geometry
      const Mesh& mesh = work->posed;
      if (kReusePoseInvariantCriteria)
        vertex_criteria_posed(mesh, ranked_criteria_, options_.features, work->curvature,
                              work->criteria);
      else
        work->criteria = edge_features(mesh, options_.features).vertex_criteria;
      add(feature_seconds, seconds_since(start));
      // Features and H edge by edge: the frame's #E by 33 matrix is never formed.
      start = Clock::now();
      if (keep_frames) {
        evaluate_frame(*work, out.H.row(k).data());
      } else {
        work->H.resize(ne);
        evaluate_frame(*work, work->H.data());
        if (holds_max) {
          work->H_max = work->H_max.cwiseMax(work->H);
        } else {
          work->H_max = work->H;
          holds_max = true;
        }
      }
      add(h_seconds, seconds_since(start));
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (k < failed_frame) {
        failed_frame = k;
        failure = std::current_exception();
      }
    }
    if (work && holds_max) {
      std::lock_guard<std::mutex> lock(held_mutex);
      held.push_back(std::move(work));
    } else if (work) {
      std::lock_guard<std::mutex> lock(pool_mutex_);
      pool_.push_back(std::move(work));
    }
  });
  if (!keep_frames && !failure) {
    out.H_max = held.front()->H_max;  // n >= 1 frames, each taken by one of these workspaces
    for (std::size_t i = 1; i < held.size(); ++i) out.H_max = out.H_max.cwiseMax(held[i]->H_max);
  }
  {
    std::lock_guard<std::mutex> lock(pool_mutex_);
    for (auto& work : held) pool_.push_back(std::move(work));
  }
  if (failure) {
    try {
      std::rethrow_exception(failure);
    } catch (const InvalidInput& e) {
      throw InvalidInput("frames: frame " + std::to_string(failed_frame) +
                         " is not a valid mesh: " + e.what());
    }
  }
  if (keep_frames) out.H_max = out.H.colwise().maxCoeff().transpose();
  // Per-frame times summed over frames (CPU-like), as the stage tables report them: the
  // pose's mesh and curvature criteria, then features and stumps together.
  out.seconds.emplace_back("features", feature_seconds.load());
  out.seconds.emplace_back("boundary_function", h_seconds.load());
  return out;
}

FrameBoundaryFunctions frame_boundary_functions(const Mesh& reference,
                                                const MatrixXdRow& reference_criteria,
                                                const Eigen::Ref<const FrameMatrix>& frames,
                                                const BoostedStumps& model,
                                                const FrameBoundaryOptions& options) {
  validate_frames(frames, reference.num_vertices());
  return FrameBoundaryEvaluator(reference, reference_criteria, model, options).evaluate(frames);
}

double merged_interest_threshold(const VectorXd& H_max) {
  if (H_max.size() == 0) throw InvalidInput("H_max is empty");
  if (!H_max.allFinite()) throw InvalidInput("H_max has a non-finite value");
  std::vector<double> h(H_max.data(), H_max.data() + H_max.size());
  const auto n = static_cast<double>(h.size() - 1);
  const auto at = static_cast<std::size_t>(std::floor((1.0 - kInterestFraction) * n));
  std::nth_element(h.begin(), h.begin() + at, h.end());
  return std::max(0.0, h[at]);
}

}  // namespace meshseg
