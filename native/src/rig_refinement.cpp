#include "meshseg/rig_refinement.h"

#include "kabsch.h"
#include "meshseg/errors.h"
#include "meshseg/winding_number.h"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace meshseg {
namespace {

/// Most influences RigRefinementOptions::max_influences allows (the arrays' size).
constexpr int kMaxInfluences = 4;
/// Candidate bones per vertex: its segment's bone and the closest single-bone fits among all
/// the others. Fewer held crane's error above Dem Bones' (RMS % of the diagonal: 6 from the
/// skeleton neighbours 0.656, 8 of all bones 0.584, 10 0.569, 12 0.524 with the joints
/// placed once; 12 0.477, 16 0.459 with 8 rounds; bench/RESULTS.md).
constexpr int kMaxCandidates = 16;
/// The count-constrained weights try the subsets of at most this many bones of the
/// unconstrained optimum's support (its largest weights): on cloth that support can hold a
/// dozen candidates, and their subsets are too many (horse-collapse's rig stage 9 times longer).
constexpr int kMaxExhaustive = 7;
/// Candidates are ranked on at most this many frames, evenly spread (the ranking only picks
/// the bones the weight update may use).
constexpr int kRankFrames = 30;
/// The rounds' weight and transform updates see at most this many frames, evenly spread (their
/// cost is linear in the frames, and the weights and joints they find are shared by all frames;
/// 60, 80 and 120 gave pdance and crane RMS within 1% of each other, bench/RESULTS.md).
constexpr int kUpdateFrames = 60;
/// With fewer frames than kUpdateFrames, the joint-held rounds are multiplied by
/// kUpdateFrames / frames, at most this much.
constexpr int kMaxRoundFactor = 5;
/// Then every frame's transforms are updated this many times from fit_rig's (pdance's RMS 0.8%
/// above the all-frame rounds' with 4, 1.6% with 2), followed by one weight update and one
/// transform update on all frames, kept when they lower the error.
constexpr int kFinalTransformUpdates = 4;
/// Weights are pulled towards the mean of the neighbouring vertices' weights with the weight
/// of a motion of 0.3% of the diagonal (this squared) in every frame: where the bones barely
/// move apart the data cannot decide, and neighbours should not jump.
constexpr double kSmoothSquared = 1e-5;
/// Rotations are pulled towards the previous ones with the weight of one vertex at 0.01% of
/// the diagonal: only decides for a bone whose vertices lie (nearly) on a line.
constexpr double kRotationPriorSquared = 1e-8;
/// Joints are held near their previous place with the weight of a turn of 0.1 radian between
/// the two bones (this squared) in every frame: a joint that barely bends stays put.
constexpr double kJointPrior = 1e-2;
/// A joint moves at most this fraction of the diagonal from the boundary centroid.
constexpr double kMaxJointShift = 0.1;
/// A joint outside the rest mesh is bisected back this many times towards its previous place.
constexpr int kJointBisections = 12;
/// A child's head counts, in its bone's transform update, as this fraction of the bone's
/// vertices (their squared weights), pulled to where the parent's transform takes it, and in
/// the parent's update as the same weight pulled to where the child's takes it: a spring at
/// the joint (one energy for both bones), stiff enough to keep the chain, soft enough to let a
/// part that is not rigid about its joint follow its vertices (bench/RESULTS.md).
constexpr double kJointWeight = 0.1;
/// ... and the child's spring is made 4 times stiffer, up to kJointAttempts times (then the
/// translation projected), until in every frame the head is within this fraction of the
/// diagonal of where the parent takes it (the mean gap stays below 0.5%).
constexpr double kMaxJointGap = 0.005;
constexpr int kJointAttempts = 6;
/// With RigRefinementOptions::chain_error exceeded, each child's joint pulls on its parent with
/// this fraction of the squared weights of the child's whole subtree (not of the child alone):
/// a bone fitted to its own vertices first leaves the chain below it to hang wherever its
/// rigid motion takes the joint, which for a part that is not rigid (cat-poses' torso, 2.5 to
/// 3.3% RMS of the diagonal from its best rigid motion) drags every limb along. cat-poses'
/// RMS / max % of the diagonal: 0.25 0.594 / 4.30, 0.35 0.573 / 4.43, 0.5 0.579 / 4.63,
/// 1 0.600 / 5.21, 2 0.616 / 5.35 (bench/RESULTS.md, issue 17 items 2 and 3).
constexpr double kChainPull = 0.35;
/// The second run of the held rounds (RigRefinementOptions::second_joint_weight) ends, once
/// its joints stopped moving, after this many rounds in a row without a state of less error
/// than its best: with them fixed the rounds reach a local optimum and wander about it
/// (lion-poses: the best state in round 15 of 40, the rest up to 15% above it).
constexpr int kSecondRunStall = 8;
/// ... and after at most this many rounds: lion-poses' best state comes in round 15 (RMS
/// 0.387% at 16 rounds or more, 0.390 at 12); on cat-poses no second-run state is better, and
/// the uncapped run cost 2.5 s there (its rig's time against Dem Bones' went from 34% to 51%).
constexpr int kSecondRunRounds = 16;
/// RigRefinementOptions::chain_error is checked after this many joint-held rounds.
constexpr int kChainCheckRounds = 2;
/// Shortest bone, fraction of the diagonal (as fit_rig's).
constexpr double kMinBoneLength = 0.01;
/// The transform fits (6 unknowns per bone and frame) see at most about this many vertices,
/// evenly spread over the vertex order, ...
constexpr int kTransformVertices = 12000;
/// ... and every vertex of a bone that would keep fewer than this many.
constexpr int kMinFitVertices = 200;
/// Monomials of a homogeneous point's quadratic form: x0^2, x1^2, x2^2, x0 x1, x0 x2, x1 x2,
/// x0, x1, x2, 1.
constexpr int kMonomials = 10;
/// The weight update takes the vertices in blocks of this many (its matrix products' rows).
constexpr int kWeightBlock = 256;
/// Weights below this are dropped and the others rescaled to sum 1.
constexpr double kMinWeight = 1e-3;
/// The rounds' best-state errors come from the weight update's Gram matrices (w^T G w) unless
/// they are below this fraction of sum |y|^2 over the frames: their rounding is about 1e-16 of
/// that sum (crane-x4: 3e-12 of the error at 4e-5 of it), so a nearly exact fit (a synthetic
/// bend: 1e-9 of it) takes the direct sums over the frames.
constexpr double kGramErrorFloor = 1e-6;

struct VertexWeights {
  int n = 0;
  std::array<int, kMaxInfluences> bone{};
  std::array<double, kMaxInfluences> w{};
};

struct Candidates {
  int n = 0;
  std::array<int, kMaxCandidates> bone{};
};

using Matrix34 = Eigen::Matrix<double, 3, 4>;
// Per-vertex systems on the stack (at most kMaxCandidates bones): the weight update solves
// dozens of them per vertex, and heap allocations would dominate.
using CandidateMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxCandidates,
                                      kMaxCandidates>;
using CandidateVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxCandidates, 1>;
using CandidateMatrix4 = Eigen::Matrix<double, 4, Eigen::Dynamic, 0, 4, kMaxCandidates>;

Matrix34 get_transform(const FrameMatrix& T, int k, int b) {
  const double* m = T.row(k).data() + 12 * b;
  Matrix34 A;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) A(r, c) = m[3 * r + c];
    A(r, 3) = m[9 + r];
  }
  return A;
}

void set_transform(FrameMatrix& T, int k, int b, const Eigen::Matrix3d& R,
                   const Eigen::Vector3d& t) {
  double* m = T.row(k).data() + 12 * b;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m[3 * r + c] = R(r, c);
    m[9 + r] = t(r);
  }
}

inline Eigen::Vector3d apply(const Matrix34& A, const Eigen::Vector3d& x) {
  return A.leftCols<3>() * x + A.col(3);
}

Eigen::Vector3d frame_point(const Eigen::Ref<const FrameMatrix>& frames, int k, int v) {
  return Eigen::Vector3d(frames(k, 3 * v), frames(k, 3 * v + 1), frames(k, 3 * v + 2));
}

/// Bones parents first (breadth first from the roots); throws for a parent out of range or a
/// cycle.
std::vector<int> parents_first(const VectorXi& parents) {
  const int S = static_cast<int>(parents.size());
  std::vector<std::vector<int>> children(S);
  std::vector<int> order;
  for (int b = 0; b < S; ++b) {
    if (parents(b) < -1 || parents(b) >= S)
      throw InvalidInput("rig bone " + std::to_string(b) + " has a parent out of range");
    if (parents(b) < 0) order.push_back(b);
    else children[parents(b)].push_back(b);
  }
  for (std::size_t i = 0; i < order.size(); ++i)
    for (const int c : children[order[i]]) order.push_back(c);
  if (static_cast<int>(order.size()) != S)
    throw InvalidInput("rig bone parents form a cycle");
  return order;
}

void check_refinement_input(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
                            const Labels& labels, const Rig& rig,
                            const RigRefinementOptions& options) {
  validate_frames(frames, reference.num_vertices());
  const int nv = reference.num_vertices(), S = rig.num_bones, K = static_cast<int>(frames.rows());
  if (labels.vertex_labels.size() != nv || labels.num_segments != S ||
      (nv && (labels.vertex_labels.minCoeff() < 0 || labels.vertex_labels.maxCoeff() >= S)))
    throw InvalidInput("labels do not match the mesh and the rig's " + std::to_string(S) +
                       " bones");
  if (rig.weights.rows() != nv || rig.weights.cols() != S || rig.transforms.rows() != K ||
      rig.transforms.cols() != 12 * S || rig.bone_heads.rows() != S ||
      rig.bone_parents.size() != S)
    throw InvalidInput("the rig does not match the mesh, the frames or its bone count");
  if (options.iterations < 0 || options.free_iterations < 0)
    throw InvalidInput("rig refinement iterations must be >= 0");
  if (!(options.release_gap >= 0.0))
    throw InvalidInput("rig refinement release_gap must be >= 0");
  if (!(options.chain_error >= 0.0))
    throw InvalidInput("rig refinement chain_error must be >= 0");
  if (!(options.second_joint_weight >= 0.0) || !std::isfinite(options.second_joint_weight))
    throw InvalidInput("rig refinement second_joint_weight must be finite and >= 0");
  if (options.max_influences < 1 || options.max_influences > kMaxInfluences)
    throw InvalidInput("rig refinement max_influences must be 1 to " +
                       std::to_string(kMaxInfluences));
}

/// Per vertex, the candidate bones: its segment's bone first, then the kMaxCandidates - 1
/// other bones whose rigid motion alone (transforms T) follows the vertex best over the frames
/// (at most kRankFrames of them). Not only the skeleton's neighbours: a part that is not rigid
/// (a torso under clothes) is reproduced by blending bones that are not adjacent to it.
std::vector<Candidates> candidate_bones(const MatrixX3d& X,
                                        const Eigen::Ref<const FrameMatrix>& frames,
                                        const VectorXi& vl, const FrameMatrix& T) {
  const int nv = static_cast<int>(X.rows()), S = static_cast<int>(T.cols() / 12);
  const int K = static_cast<int>(frames.rows());
  const int step = std::max(1, K / kRankFrames);
  std::vector<Candidates> out(nv);
  tbb::parallel_for(0, nv, [&](int v) {
    const Eigen::Vector3d x = X.row(v).transpose();
    std::vector<std::pair<double, int>> ranked;
    ranked.reserve(S);
    for (int b = 0; b < S; ++b) {
      if (b == vl(v)) continue;
      double e = 0.0;
      for (int k = 0; k < K; k += step)
        e += (apply(get_transform(T, k, b), x) - frame_point(frames, k, v)).squaredNorm();
      ranked.emplace_back(e, b);
    }
    const int keep = std::min<int>(static_cast<int>(ranked.size()), kMaxCandidates - 1);
    // (error, bone) pairs are distinct, so both sorts give the same order; a heap sort of all
    // of them (partial_sort keeping every one) is the slower.
    if (keep == static_cast<int>(ranked.size()))
      std::sort(ranked.begin(), ranked.end());
    else
      std::partial_sort(ranked.begin(), ranked.begin() + keep, ranked.end());
    Candidates& c = out[v];
    c.bone[c.n++] = vl(v);
    for (int i = 0; i < keep; ++i) c.bone[c.n++] = ranked[i].second;
  });
  return out;
}

std::vector<VertexWeights> sparse_weights(const MatrixXdRow& W) {
  std::vector<VertexWeights> out(W.rows());
  for (int v = 0; v < W.rows(); ++v) {
    std::vector<std::pair<double, int>> nz;
    for (int b = 0; b < W.cols(); ++b)
      if (W(v, b) > 0.0) nz.emplace_back(-W(v, b), b);
    std::sort(nz.begin(), nz.end());
    double sum = 0.0;
    for (int i = 0; i < std::min<int>(kMaxInfluences, nz.size()); ++i) {
      out[v].bone[i] = nz[i].second;
      out[v].w[i] = -nz[i].first;
      sum += out[v].w[i];
      ++out[v].n;
    }
    for (int i = 0; i < out[v].n; ++i) out[v].w[i] /= sum;
  }
  return out;
}

/// One transform update: per frame (in parallel), bone by bone parents first, the best
/// rotation about the joint given the other bones (the rig.h layout of T); with `free`, the
/// best rigid motion of every bone (the joints ignored). chain_pull > 0: a child's joint pulls
/// on its parent with at least that fraction of its subtree's squared weights (kChainPull).
/// joint_weight: the joint spring's (kJointWeight or RigRefinementOptions::second_joint_weight).
void update_transforms(const MatrixX3d& X, const Eigen::Ref<const FrameMatrix>& frames,
                       const std::vector<VertexWeights>& weights, const std::vector<int>& order,
                       const VectorXi& parents, const MatrixX3d& heads, double diag,
                       bool free, double max_gap, const std::vector<char>& released,
                       double chain_pull, double joint_weight, FrameMatrix& T) {
  const int nv = static_cast<int>(X.rows()), S = static_cast<int>(parents.size());
  const int K = static_cast<int>(frames.rows());
  // The fits see every step-th vertex (all of them up to kTransformVertices), and every vertex
  // of a bone that would keep fewer than kMinFitVertices that way.
  const int step = std::max(1, (nv + kTransformVertices - 1) / kTransformVertices);
  std::vector<int> influenced(S, 0);
  for (int v = 0; v < nv; ++v)
    for (int i = 0; i < weights[v].n; ++i) ++influenced[weights[v].bone[i]];
  std::vector<char> used(nv, 0);
  for (int v = 0; v < nv; ++v) {
    used[v] = v % step == 0;
    for (int i = 0; i < weights[v].n && !used[v]; ++i)
      used[v] = influenced[weights[v].bone[i]] < kMinFitVertices * step;
  }
  std::vector<int> fitted;  // the vertices the fits see
  for (int v = 0; v < nv; ++v)
    if (used[v]) fitted.push_back(v);
  // A bone's fitted vertices with their weight and their slot in the skinning buffer (which
  // holds the fitted vertices only).
  struct Member {
    int v, slot;
    double w;
  };
  std::vector<std::vector<Member>> members(S);
  for (int f = 0; f < static_cast<int>(fitted.size()); ++f) {
    const int v = fitted[f];
    for (int i = 0; i < weights[v].n; ++i)
      members[weights[v].bone[i]].push_back({v, f, weights[v].w[i]});
  }
  const double prior = kRotationPriorSquared * diag * diag;
  std::vector<double> weight_sum(S, 0.0);  // sum of the squared weights of a bone's vertices
  std::vector<std::vector<int>> children(S);
  for (int b = 0; b < S; ++b) {
    for (const Member& m : members[b]) weight_sum[b] += m.w * m.w;
    if (parents(b) >= 0) children[parents(b)].push_back(b);
  }
  std::vector<double> subtree_sum = weight_sum;  // a bone's and its descendants' (children last)
  for (auto it = order.rbegin(); it != order.rend(); ++it)
    if (parents(*it) >= 0) subtree_sum[parents(*it)] += subtree_sum[*it];
  // The current skinning of a frame, one buffer per thread (not one per frame).
  tbb::enumerable_thread_specific<std::vector<Eigen::Vector3d>> skinning;
  tbb::parallel_for(0, K, [&](int k) {
    std::vector<Matrix34> A(S);
    for (int b = 0; b < S; ++b) A[b] = get_transform(T, k, b);
    std::vector<Eigen::Vector3d>& P = skinning.local();
    P.assign(fitted.size(), Eigen::Vector3d::Zero());
    for (int f = 0; f < static_cast<int>(fitted.size()); ++f) {
      const int v = fitted[f];
      for (int i = 0; i < weights[v].n; ++i)
        P[f] += weights[v].w[i] * apply(A[weights[v].bone[i]], X.row(v).transpose());
    }
    for (const int b : order) {
      const Matrix34 old = A[b];
      // Weighted Kabsch of x to q / w with weights w^2 (sums written without dividing); a
      // child's head is one more point, taken where its parent's transform takes it, with the
      // weight of kJointWeight times all its vertices: a stiff spring at the joint.
      detail::RigidStats st;
      for (const auto& [v, slot, w] : members[b]) {
        const Eigen::Vector3d x = X.row(v).transpose();
        const Eigen::Vector3d q = frame_point(frames, k, v) - P[slot] + w * apply(old, x);
        st.w += w * w;
        st.sx += w * w * x;
        st.sy += w * q;
        st.sxx += w * w * x.squaredNorm();
        st.syy += q.squaredNorm();
        st.sxy += w * x * q.transpose();
      }
      if (!(st.w > 0.0)) continue;
      if (!free)  // the children's springs pull on the parent too (towards their motion)
        for (const int c : children[b]) {
          if (released[c]) continue;
          const Eigen::Vector3d j = heads.row(c).transpose();
          st.add(std::max(joint_weight * weight_sum[c], chain_pull * subtree_sum[c]) + prior, j,
                 apply(A[c], j));
        }
      detail::RigidFit fit = detail::fit_rigid(st);
      if (parents(b) >= 0 && !free && !released[b]) {
        // The head is one more point, taken where the parent's transform takes it, with the
        // weight of kJointWeight times the bone's vertices, raised until the head is within
        // max_gap of it (a stiffer spring at the joint where the bones pull apart).
        const Eigen::Vector3d j = heads.row(b).transpose(), a = apply(A[parents(b)], j);
        double beta = joint_weight * weight_sum[b] + prior;
        for (int attempt = 0; attempt < kJointAttempts; ++attempt, beta *= 4.0) {
          detail::RigidStats with_joint = st;
          with_joint.add(beta, j, a);
          fit = detail::fit_rigid(with_joint);
          if ((fit.R * j + fit.t - a).norm() <= max_gap) break;
        }
        // Still too far: for this R the objective is isotropic in t, so the best t with the
        // head within max_gap is the projection of the fitted one.
        const Eigen::Vector3d gap = fit.R * j + fit.t - a;
        if (gap.norm() > max_gap) fit.t -= (gap.norm() - max_gap) * gap.normalized();
      }
      const Eigen::Matrix3d R = fit.R;
      const Eigen::Vector3d t = fit.t;
      A[b].leftCols<3>() = R;
      A[b].col(3) = t;
      for (const auto& [v, slot, w] : members[b]) {
        const Eigen::Vector3d x = X.row(v).transpose();
        P[slot] += w * (apply(A[b], x) - apply(old, x));
      }
    }
    for (int b = 0; b < S; ++b) set_transform(T, k, b, A[b].leftCols<3>(), A[b].col(3));
  });
}

/// The equality-constrained optimum of w^T A w - 2 b^T w with sum w = 1 on m candidates idx,
/// from a hand-written Cholesky on the stack: the weight update solves dozens of these tiny
/// systems per vertex, and a general pivoted factorisation was most of its time. Row r of the
/// factor depends only on the rows before it, so when a candidate enters or leaves the active
/// set's support at position p only the rows from p on are formed again (the same operations
/// in the same order: the same values).
struct SupportFactor {
  int m = 0;      // candidates in the support
  int valid = 0;  // rows [0, valid) of L, y1, y2 are those of idx[0..valid)
  std::array<int, kMaxCandidates> idx{};  // increasing candidate order
  std::array<double, kMaxCandidates * kMaxCandidates> L;  // row-major, stride kMaxCandidates
  std::array<double, kMaxCandidates> y1, y2;  // L^-1 b and L^-1 1 on the support

  void insert(int candidate) {
    int p = m;
    while (p > 0 && idx[p - 1] > candidate) idx[p] = idx[p - 1], --p;
    idx[p] = candidate, ++m;
    valid = std::min(valid, p);
  }
  void erase(int candidate) {
    int p = 0;
    while (idx[p] != candidate) ++p;
    for (int r = p; r + 1 < m; ++r) idx[r] = idx[r + 1];
    --m;
    valid = std::min(valid, p);
  }
  /// Rows [valid, m) of L (L L^T = A on idx) and of the forward substitutions, A column-major
  /// with leading dimension lda; false when the system is not positive definite.
  bool factor(const double* A, int lda, const double* b) {
    constexpr int st = kMaxCandidates;
    for (int r = valid; r < m; ++r) {
      const int i = idx[r];
      for (int c = 0; c <= r; ++c) {
        double sum = A[i + static_cast<std::ptrdiff_t>(lda) * idx[c]];
        for (int j = 0; j < c; ++j) sum -= L[r * st + j] * L[c * st + j];
        if (r == c) {
          if (!(sum > 0.0)) {
            valid = r;
            return false;
          }
          L[r * st + r] = std::sqrt(sum);
        } else {
          L[r * st + c] = sum / L[c * st + c];
        }
      }
      double s1 = b[i], s2 = 1.0;
      for (int j = 0; j < r; ++j) s1 -= L[r * st + j] * y1[j], s2 -= L[r * st + j] * y2[j];
      y1[r] = s1 / L[r * st + r], y2[r] = s2 / L[r * st + r];
    }
    valid = m;
    return true;
  }
  /// The optimum ws (m values, in idx order) from a complete factor: the backward
  /// substitutions, then the shift that makes the weights sum to 1; false when not finite.
  bool solve(double* ws) const {
    constexpr int st = kMaxCandidates;
    std::array<double, kMaxCandidates> z1 = y1, z2 = y2;
    for (int r = m - 1; r >= 0; --r) {
      double t1 = z1[r], t2 = z2[r];
      for (int j = r + 1; j < m; ++j) t1 -= L[j * st + r] * z1[j], t2 -= L[j * st + r] * z2[j];
      z1[r] = t1 / L[r * st + r], z2[r] = t2 / L[r * st + r];
    }
    double sum1 = 0.0, den = 0.0;
    for (int r = 0; r < m; ++r) sum1 += z1[r], den += z2[r];
    if (!(std::abs(den) > 0.0)) return false;
    const double shift = (sum1 - 1.0) / den;
    for (int r = 0; r < m; ++r) {
      ws[r] = z1[r] - shift * z2[r];
      if (!std::isfinite(ws[r])) return false;
    }
    return true;
  }
  /// The support's optimum into w (n values, 0 off the support), the rows from `valid` on
  /// formed again; false as factor() and solve().
  bool optimum(const CandidateMatrix& A, const CandidateVector& b, CandidateVector& w) {
    std::array<double, kMaxCandidates> ws;
    if (!factor(A.data(), static_cast<int>(A.rows()), b.data()) || !solve(ws.data())) return false;
    w = CandidateVector::Zero(b.size());
    for (int r = 0; r < m; ++r) w(idx[r]) = ws[r];
    return true;
  }
};

/// The equality-constrained optimum ws (m values) of w^T A w - 2 b^T w with sum w = 1 on the
/// m candidates idx (A column-major with leading dimension lda); false when the system is not
/// positive definite.
bool equality_optimum(const double* A, int lda, const double* b, const int* idx, int m,
                      double* ws) {
  SupportFactor f;
  f.m = m;
  std::copy(idx, idx + m, f.idx.begin());
  return f.factor(A, lda, b) && f.solve(ws);
}

/// min w^T A w - 2 b^T w with w >= 0 and sum w = 1 (A positive definite), any number of
/// non-zeros: a primal active-set method (Nocedal and Wright, 16.5) from the best single
/// candidate. Returns the support; w the weights. Each step's support optimum comes from a
/// SupportFactor, which keeps the Cholesky rows before the candidate that entered or left.
unsigned active_set_weights(const CandidateMatrix& A, const CandidateVector& b,
                            const CandidateVector& start, CandidateVector& w) {
  const int n = static_cast<int>(b.size());
  unsigned support = 0;
  w = CandidateVector::Zero(n);
  if (start.size() == n && start.minCoeff() >= 0.0 && std::abs(start.sum() - 1.0) < 1e-9) {
    // A feasible start (the previous weights): the optimum is unique (A positive definite),
    // so only the number of steps depends on it.
    w = start;
    for (int i = 0; i < n; ++i)
      if (w(i) > 0.0) support |= 1u << i;
  }
  if (!support) {
    int first = 0;
    for (int i = 1; i < n; ++i)
      if (A(i, i) - 2.0 * b(i) < A(first, first) - 2.0 * b(first)) first = i;
    w.setZero();
    w(first) = 1.0;
    support = 1u << first;
  }
  SupportFactor factor;
  for (int i = 0; i < n; ++i)
    if (support & (1u << i)) factor.idx[factor.m++] = i;
  for (int step = 0; step < 4 * kMaxCandidates; ++step) {  // a few steps in practice
    CandidateVector target;
    if (!factor.optimum(A, b, target)) break;
    // Towards the support's optimum until a weight reaches 0; that one leaves the support.
    double alpha = 1.0;
    int blocking = -1;
    for (int i = 0; i < n; ++i)
      if ((support & (1u << i)) && target(i) < 0.0) {
        const double a = w(i) / (w(i) - target(i));
        if (a < alpha) alpha = a, blocking = i;
      }
    w += alpha * (target - w);
    if (blocking >= 0) {
      w(blocking) = 0.0;
      support &= ~(1u << blocking);
      factor.erase(blocking);
      continue;
    }
    // Optimal on the support, where the gradient A w - b equals the sum's multiplier: the
    // candidate outside whose gradient is lowest below it enters, if any.
    // A w over the support's columns only (w is 0 elsewhere), in column order as A * w sums.
    std::array<double, kMaxCandidates> g;
    for (int i = 0; i < n; ++i) g[i] = 0.0;
    for (int j = 0; j < n; ++j)
      if (support & (1u << j))
        for (int i = 0; i < n; ++i) g[i] += A(i, j) * w(j);
    for (int i = 0; i < n; ++i) g[i] -= b(i);
    double nu = 0.0;
    int count = 0;
    for (int i = 0; i < n; ++i)
      if (support & (1u << i)) nu += g[i], ++count;
    nu /= count;
    int enter = -1;
    double lowest = -1e-12 * std::abs(nu);
    for (int i = 0; i < n; ++i)
      if (!(support & (1u << i)) && g[i] - nu < lowest) lowest = g[i] - nu, enter = i;
    if (enter < 0) break;
    support |= 1u << enter;
    factor.insert(enter);
  }
  return support;
}

/// equality_optimum() of subsets of m candidates (A column-major m by m), by subset bit mask:
/// done[mask] once solved, ok[mask] false where the system is not positive definite, w[mask]
/// the weights in increasing candidate order.
struct SubsetOptima {
  std::array<char, 1u << kMaxExhaustive> done{}, ok{};
  std::array<std::array<double, kMaxExhaustive>, 1u << kMaxExhaustive> w;
};

/// The prefix state of the depth-first subset walk: Cholesky rows L (row-major, stride
/// kMaxExhaustive) and forward substitutions y1 = L^-1 b, y2 = L^-1 1 of the subset idx[0..q).
struct SubsetPrefix {
  std::array<double, kMaxExhaustive * kMaxExhaustive> L;
  std::array<double, kMaxExhaustive> y1, y2;
  std::array<int, kMaxExhaustive> idx;
};

/// The subsets that extend prefix `mask` (its q candidates in p.idx) by candidates above its
/// last: their rows are added to p; those of `most` candidates are solved into `out`.
void extend_subsets(const double* A, const double* b, int m, int most, unsigned mask, int q,
                    SubsetPrefix& p, SubsetOptima& out) {
  constexpr int st = kMaxExhaustive;
  double* L = p.L.data();
  for (int i = q == 0 ? 0 : p.idx[q - 1] + 1; i < m; ++i) {
    // Row q of L for candidate i, as equality_optimum's loop over c <= r computes it.
    p.idx[q] = i;
    bool definite = true;
    for (int c = 0; c <= q; ++c) {
      double sum = A[i + static_cast<std::ptrdiff_t>(m) * p.idx[c]];
      for (int j = 0; j < c; ++j) sum -= L[q * st + j] * L[c * st + j];
      if (c == q) {
        if (!(sum > 0.0)) definite = false;
        else L[q * st + q] = std::sqrt(sum);
      } else {
        L[q * st + c] = sum / L[c * st + c];
      }
    }
    // A failed row fails every subset with this prefix (equality_optimum stops at the same row).
    if (!definite) continue;
    double s1 = b[i], s2 = 1.0;
    for (int j = 0; j < q; ++j) s1 -= L[q * st + j] * p.y1[j], s2 -= L[q * st + j] * p.y2[j];
    p.y1[q] = s1 / L[q * st + q], p.y2[q] = s2 / L[q * st + q];
    // Backward substitution of the subset idx[0..q] (only the largest subsets are finished).
    if (q + 1 < most) {
      extend_subsets(A, b, m, most, mask | (1u << i), q + 1, p, out);
      continue;
    }
    const int size = q + 1;
    std::array<double, kMaxExhaustive> z1 = p.y1, z2 = p.y2;
    for (int r = size - 1; r >= 0; --r) {
      double t1 = z1[r], t2 = z2[r];
      for (int j = r + 1; j < size; ++j) t1 -= L[j * st + r] * z1[j], t2 -= L[j * st + r] * z2[j];
      z1[r] = t1 / L[r * st + r], z2[r] = t2 / L[r * st + r];
    }
    const unsigned sub = mask | (1u << i);
    double sum1 = 0.0, den = 0.0;
    for (int r = 0; r < size; ++r) sum1 += z1[r], den += z2[r];
    bool finite = std::abs(den) > 0.0;
    if (finite) {
      const double shift = (sum1 - 1.0) / den;
      for (int r = 0; r < size && finite; ++r) {
        out.w[sub][r] = z1[r] - shift * z2[r];
        finite = std::isfinite(out.w[sub][r]);
      }
    }
    out.ok[sub] = finite;
    out.done[sub] = 1;
  }
}

/// The optima of every subset of exactly `most` candidates (those with a prefix that is not
/// positive definite are left to solve_subset).
void subset_optima(const double* A, const double* b, int m, int most, SubsetOptima& out) {
  SubsetPrefix prefix;
  extend_subsets(A, b, m, most, 0u, 0, prefix, out);
}

/// The optimum of one subset (equality_optimum), unless solved already.
void solve_subset(const double* A, const double* b, int m, unsigned mask, SubsetOptima& out) {
  if (out.done[mask]) return;
  std::array<int, kMaxExhaustive> idx{};
  int q = 0;
  for (int i = 0; i < m; ++i)
    if (mask & (1u << i)) idx[q++] = i;
  out.ok[mask] = equality_optimum(A, m, b, idx.data(), q, out.w[mask].data());
  out.done[mask] = 1;
}

/// The smallest mask above `mask` (non-zero) with as many bits set.
unsigned next_subset_of_size(unsigned mask) {
  const unsigned ripple = mask + (mask & (~mask + 1u));
  return ripple | (((mask ^ ripple) >> 2) >> __builtin_ctz(mask));
}

/// The weights minimising w^T A w - 2 b^T w with w >= 0, sum w = 1 and at most `most`
/// non-zeros. The optimum without the count (active_set_weights); when it uses more than
/// `most` candidates, every subset of at most `most` of those (of its kMaxExhaustive largest)
/// is tried (the optimum of a support is its equality-constrained optimum, all positive
/// there). On crane as good as trying every subset of all candidates, at a tenth of the time.
void best_weights(const CandidateMatrix& A, const CandidateVector& b, int most,
                  const CandidateVector& start, VertexWeights& out, const Candidates& c) {
  const int n = static_cast<int>(b.size());
  CandidateVector w;
  unsigned best_support = active_set_weights(A, b, start, w);
  if (__builtin_popcount(best_support) > most) {
    unsigned within = best_support;
    while (__builtin_popcount(within) > kMaxExhaustive) {
      int smallest = -1;
      for (int i = 0; i < n; ++i)
        if ((within & (1u << i)) && (smallest < 0 || w(i) < w(smallest))) smallest = i;
      within &= ~(1u << smallest);
    }
    double best = std::numeric_limits<double>::infinity();
    best_support = 0;
    // Largest subsets first: one whose optimum is non-negative is the optimum over its face of
    // the simplex, so none of its own subsets (its faces) can do better and they are skipped.
    // The systems come from `within`'s rows and columns, copied once.
    std::array<int, kMaxExhaustive> bit{};
    int m = 0;
    for (int i = 0; i < n; ++i)
      if (within & (1u << i)) bit[m++] = i;
    std::array<double, kMaxExhaustive * kMaxExhaustive> Aw;
    std::array<double, kMaxExhaustive> bw;
    for (int r = 0; r < m; ++r) {
      bw[r] = b(bit[r]);
      for (int q = 0; q < m; ++q) Aw[r + m * q] = A(bit[r], bit[q]);
    }
    // The largest subsets' equality-constrained optima depth first over the subsets in
    // increasing index order: a subset's Cholesky rows and forward substitution are its
    // prefix's plus one row (the same operations in the same order as equality_optimum's, so
    // the same values), and only the back substitution is redone per subset; the smaller
    // subsets are solved only when no feasible larger one contains them.
    SubsetOptima optima;
    subset_optima(Aw.data(), bw.data(), m, std::min(most, m), optima);
    std::array<char, 1u << kMaxExhaustive> dominated{};
    std::array<double, kMaxExhaustive> best_ws{};
    unsigned best_local = 0;
    // Each size's subsets in increasing mask order (the next mask with as many bits: Gosper's
    // step), not a scan of every mask for each size.
    for (int size = std::min(most, m); size >= 1; --size)
      for (unsigned local = (1u << size) - 1; local < (1u << m);
           local = next_subset_of_size(local)) {
        if (dominated[local]) continue;
        solve_subset(Aw.data(), bw.data(), m, local, optima);
        if (!optima.ok[local]) continue;
        const double* ws = optima.w[local].data();
        if (*std::min_element(ws, ws + size) < 0.0) continue;
        for (unsigned face = (local - 1) & local; face; face = (face - 1) & local)
          dominated[face] = 1;
        std::array<int, kMaxExhaustive> idx{};
        int q = 0;
        for (int i = 0; i < m; ++i)
          if (local & (1u << i)) idx[q++] = i;
        double f = 0.0;
        for (int r = 0; r < q; ++r) {
          double row = 0.0;
          for (int t = 0; t < q; ++t) row += Aw[idx[r] + m * idx[t]] * ws[t];
          f += ws[r] * (row - 2.0 * bw[idx[r]]);
        }
        if (f < best) best = f, best_ws = optima.w[local], best_local = local;
      }
    w = CandidateVector::Zero(n);
    int q = 0;
    for (int i = 0; i < m; ++i)
      if (best_local & (1u << i)) w(bit[i]) = best_ws[q++], best_support |= 1u << bit[i];
  }
  out.n = 0;
  double sum = 0.0;
  for (int i = 0; i < n; ++i)
    if ((best_support & (1u << i)) && w(i) >= kMinWeight) {
      out.bone[out.n] = c.bone[i];
      out.w[out.n] = w(i);
      sum += w(i);
      ++out.n;
    }
  if (out.n == 0) {  // cannot happen for a positive definite A; keep the own bone
    out.n = 1, out.bone[0] = c.bone[0], out.w[0] = 1.0;
    return;
  }
  for (int i = 0; i < out.n; ++i) out.w[i] /= sum;
}

/// sum_k |y_kv|^2 per vertex v over the frames (a weight update's constant; the frames do not
/// change between updates).
VectorXd frame_squared_norms(const Eigen::Ref<const FrameMatrix>& frames) {
  const int nv = static_cast<int>(frames.cols() / 3), K = static_cast<int>(frames.rows());
  VectorXd yy(nv);
  tbb::parallel_for(0, nv, [&](int v) {
    double sum = 0.0;
    for (int k = 0; k < K; ++k) sum += frame_point(frames, k, v).squaredNorm();
    yy(v) = sum;
  });
  return yy;
}

/// squared_error() of the weights before and after a weight update, with its transforms.
struct WeightUpdateErrors {
  double before = 0.0, after = 0.0;
};

/// sum_k |sum_i w_i T_ki x - y_kv|^2 of one vertex from the frames directly (for weights on a
/// bone that is not among its candidates).
double vertex_squared_error(const Eigen::Vector3d& x, const Eigen::Ref<const FrameMatrix>& frames,
                            int v, const VertexWeights& wv, const FrameMatrix& T) {
  double e = 0.0;
  for (int k = 0; k < static_cast<int>(frames.rows()); ++k) {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int i = 0; i < wv.n; ++i) p += wv.w[i] * apply(get_transform(T, k, wv.bone[i]), x);
    e += (p - frame_point(frames, k, v)).squaredNorm();
  }
  return e;
}

/// One weight update: per vertex (in parallel), the best weights over its candidates against
/// every frame (yy: frame_squared_norms(frames)), pulled towards the neighbours' mean of the
/// previous weights (`previous`, not the same vector as `weights`, which gets the new ones). With `errors`, the squared skinning error (squared_error()) of the previous
/// and of the new weights with T, from each vertex's Gram matrix of residuals (w^T G w, the same
/// sum up to rounding) instead of two more passes over the frames.
void update_weights(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& frames,
                    const VectorXd& yy, const FrameMatrix& T,
                    const std::vector<Candidates>& candidates, int most,
                    const std::vector<VertexWeights>& previous, std::vector<VertexWeights>& weights,
                    WeightUpdateErrors* errors = nullptr) {
  const int nv = reference.num_vertices(), K = static_cast<int>(frames.rows());
  const MatrixX3d& X = reference.positions();
  const auto& off = reference.adjacency_offsets();
  const auto& tgt = reference.adjacency_targets();
  const double diag = reference.bbox_diagonal();
  const double lambda = K * kSmoothSquared * diag * diag;
  weights.resize(previous.size());
  const int S = static_cast<int>(T.cols() / 12);
  // sum_k T_ki^T T_kj (4 by 4; T_k the 3 by 4 transforms) for every pair of bones: the part of
  // every vertex's Gram matrix that does not depend on the vertex.
  std::vector<Matrix34> Tk(static_cast<std::size_t>(K) * S);
  for (int k = 0; k < K; ++k)
    for (int b = 0; b < S; ++b) Tk[static_cast<std::size_t>(k) * S + b] = get_transform(T, k, b);
  // x^T M_ij x (x homogeneous) is a sum over the 10 monomials of x (kMonomials) with the
  // coefficients of M_ij's symmetric part: 10 products per pair of candidates instead of a 4 by
  // 4 matrix-vector product and a dot product (the same value up to rounding).
  std::vector<std::array<double, kMonomials>> M(static_cast<std::size_t>(S) * S);
  tbb::parallel_for(0, S, [&](int i) {
    for (int j = 0; j < S; ++j) {
      Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
      for (int k = 0; k < K; ++k)
        m.noalias() += Tk[static_cast<std::size_t>(k) * S + i].transpose() *
                       Tk[static_cast<std::size_t>(k) * S + j];
      M[static_cast<std::size_t>(i) * S + j] = {
          m(0, 0),           m(1, 1),           m(2, 2),           m(0, 1) + m(1, 0),
          m(0, 2) + m(2, 0), m(1, 2) + m(2, 1), m(0, 3) + m(3, 0), m(1, 3) + m(3, 1),
          m(2, 3) + m(3, 2), m(3, 3)};
    }
  });
  // Row r of every transform, frame by frame: Tr[r](k, 4b + c) = T_kb(r, c), so that for a
  // block of vertices C(v, 4b + c) = sum_k sum_r y_kv,r T_kb(r, c) is three matrix products
  // (K long) for all bones at once instead of K small ones per vertex and candidate.
  std::array<Eigen::MatrixXd, 3> Tr;
  for (int r = 0; r < 3; ++r) {
    Tr[r].resize(K, 4 * S);
    for (int k = 0; k < K; ++k)
      for (int b = 0; b < S; ++b)
        Tr[r].block<1, 4>(k, 4 * b) = Tk[static_cast<std::size_t>(k) * S + b].row(r);
  }
  const Eigen::Index stride = frames.outerStride();
  const int num_blocks = (nv + kWeightBlock - 1) / kWeightBlock;
  // Per block (summed in block order afterwards: the same total whatever the threads).
  std::vector<double> block_before(errors ? num_blocks : 0), block_after(errors ? num_blocks : 0);
  tbb::parallel_for(0, num_blocks, [&](int block) {
    const int v0 = block * kWeightBlock, nb = std::min(kWeightBlock, nv - v0);
    double sum_before = 0.0, sum_after = 0.0;
    Eigen::MatrixXd Cb = Eigen::MatrixXd::Zero(nb, 4 * S);
    std::vector<int> slot_of_bone(S, -1);
    for (int r = 0; r < 3; ++r) {
      // y_kv,r for the block's vertices (rows) and the frames (columns), read in place.
      using Strided = Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>;
      const Eigen::Map<const Eigen::MatrixXd, 0, Strided> Y(frames.data() + 3 * v0 + r, nb, K,
                                                           Strided(stride, 3));
      Cb.noalias() += Y * Tr[r];
    }
    for (int v = v0; v < v0 + nb; ++v) {
      const Candidates& c = candidates[v];
      const int n = c.n;
      const Eigen::Vector4d x(X(v, 0), X(v, 1), X(v, 2), 1.0);
      // With sum w = 1, sum_b w_b T_b x - y = sum_b w_b (T_b x - y): the weights' quadratic form
      // is the Gram matrix of the residuals, sum_k (T_ki x - y_k) . (T_kj x - y_k)
      // = x^T M_ij x - x^T (C_i + C_j) + sum_k |y_k|^2 with C_i = sum_k T_ki^T y_k (x, C
      // homogeneous): K products per candidate instead of K per pair of candidates.
      CandidateVector cx(n);
      for (int i = 0; i < n; ++i) cx(i) = x.dot(Cb.block<1, 4>(v - v0, 4 * c.bone[i]).transpose());
      const std::array<double, kMonomials> mono = {
          x(0) * x(0), x(1) * x(1), x(2) * x(2), x(0) * x(1), x(0) * x(2),
          x(1) * x(2), x(0),        x(1),        x(2),        1.0};
      CandidateMatrix G(n, n);
      for (int i = 0; i < n; ++i)
        for (int j = i; j < n; ++j) {
          const std::array<double, kMonomials>& q =
              M[static_cast<std::size_t>(c.bone[i]) * S + c.bone[j]];
          double xmx = 0.0;
          for (int t = 0; t < kMonomials; ++t) xmx += q[t] * mono[t];
          G(i, j) = G(j, i) = xmx - cx(i) - cx(j) + yy(v);
        }
      // Each bone's candidate slot (-1: not a candidate of v), for the sums below.
      for (int i = 0; i < n; ++i) slot_of_bone[c.bone[i]] = i;
      CandidateVector mean = CandidateVector::Zero(n);
      const int degree = off[v + 1] - off[v];
      for (int e = off[v]; e < off[v + 1]; ++e) {
        const VertexWeights& u = previous[tgt[e]];
        for (int a = 0; a < u.n; ++a) {
          const int i = slot_of_bone[u.bone[a]];
          if (i >= 0) mean(i) += u.w[a] / degree;
        }
      }
      // The previous weights on the candidates, when they all are (a warm start).
      CandidateVector start = CandidateVector::Zero(n);
      double found = 0.0;
      for (int a = 0; a < previous[v].n; ++a) {
        const int i = slot_of_bone[previous[v].bone[a]];
        if (i >= 0) start(i) += previous[v].w[a], found += previous[v].w[a];
      }
      for (int i = 0; i < n; ++i) slot_of_bone[c.bone[i]] = -1;
      const bool on_candidates = std::abs(found - 1.0) <= 1e-9;
      if (errors)
        sum_before += on_candidates ? start.dot(G * start)
                                    : vertex_squared_error(x.head<3>(), frames, v, previous[v], T);
      if (!on_candidates) start.resize(0);
      G.diagonal().array() += lambda;
      best_weights(G, lambda * mean, most, start, weights[v], c);
      if (errors) {
        // w^T (G - lambda I) w over the new weights' candidates.
        const VertexWeights& wv = weights[v];
        std::array<int, kMaxInfluences> slot{};
        for (int a = 0; a < wv.n; ++a)
          for (int i = 0; i < n; ++i)
            if (c.bone[i] == wv.bone[a]) slot[a] = i;
        double e = 0.0;
        for (int a = 0; a < wv.n; ++a) {
          double row = -lambda * wv.w[a];
          for (int q = 0; q < wv.n; ++q) row += G(slot[a], slot[q]) * wv.w[q];
          e += wv.w[a] * row;
        }
        sum_after += e;
      }
    }
    if (errors) block_before[block] = sum_before, block_after[block] = sum_after;
  });
  if (errors) {
    *errors = WeightUpdateErrors{};
    for (int block = 0; block < num_blocks; ++block)
      errors->before += block_before[block], errors->after += block_after[block];
  }
}

/// Moves each child bone's head to the point its motion and its parent's agree on best over
/// the frames, min sum_k |(R_kc - R_kp) j + t_kc - t_kp|^2 + mu |j - head|^2 (where the two
/// barely turn apart, the head stays), at most kMaxJointShift from `anchors` (the skeleton's
/// joints, where the refinement started) and inside the rest mesh; the parent's
/// tail follows where it was the head (a connected bone), and the rest matrices with them.
/// Returns, per bone, whether its joint is released (RigRefinementOptions::release_gap).
std::vector<char> place_joints(const Mesh& reference, const WindingNumberTree& solid,
                               const FrameMatrix& T, double release_gap,
                               const MatrixX3d& anchors, Rig& rig) {
  const double diag = reference.bbox_diagonal();
  const int S = rig.num_bones, K = static_cast<int>(T.rows());
  std::vector<char> released(S, 0);
  const MatrixX3d old_heads = rig.bone_heads;
  // The joints in parallel (each reads only the old heads), then applied bone by bone.
  std::vector<Eigen::Vector3d> placed(S);
  std::vector<char> moved(S, 0);
  tbb::parallel_for(0, S, [&](int c) {
    const int p = rig.bone_parents(c);
    if (p < 0) return;
    const Eigen::Vector3d j0 = old_heads.row(c).transpose();
    Eigen::Matrix3d A = kJointPrior * K * Eigen::Matrix3d::Identity();
    Eigen::Vector3d rhs = kJointPrior * K * j0;
    for (int k = 0; k < K; ++k) {
      const Matrix34 Tc = get_transform(T, k, c), Tp = get_transform(T, k, p);
      const Eigen::Matrix3d D = Tc.leftCols<3>() - Tp.leftCols<3>();
      A += D.transpose() * D;
      rhs -= D.transpose() * (Tc.col(3) - Tp.col(3));
    }
    Eigen::Vector3d j = A.ldlt().solve(rhs);
    if (!j.allFinite()) return;
    const Eigen::Vector3d anchor = anchors.row(c).transpose();
    if ((j - anchor).norm() > kMaxJointShift * diag)
      j = anchor + kMaxJointShift * diag * (j - anchor).normalized();
    if (!solid.inside(j)) {
      // Outside the rest mesh: back towards the previous head (inside, as the skeleton's joints
      // are), else the anchor; left where neither is inside (an open cut's centroid). Bones are
      // kept inside afterwards (place_bones_inside): a head moved there would no longer be the
      // point both bones turn about (horse-collapse's gap 2.5% of the diagonal, lion-poses' 0.59).
      const bool j0_inside = solid.inside(j0);
      const Eigen::Vector3d from = j0_inside ? j0 : anchor;
      if (j0_inside || solid.inside(anchor)) {
        double lo = 0.0, hi = 1.0;
        for (int i = 0; i < kJointBisections; ++i) {
          const double mid = 0.5 * (lo + hi);
          (solid.inside(from + mid * (j - from)) ? lo : hi) = mid;
        }
        j = from + lo * (j - from);
      }
    }
    double gap = 0.0;
    for (int k = 0; k < K; ++k)
      gap += (apply(get_transform(T, k, c), j) - apply(get_transform(T, k, p), j)).norm() / K;
    released[c] = release_gap > 0.0 && gap > release_gap * diag;
    placed[c] = j, moved[c] = 1;
  });
  for (int c = 0; c < S; ++c) {
    if (!moved[c]) continue;
    const int p = rig.bone_parents(c);
    rig.bone_heads.row(c) = placed[c].transpose();
    if ((rig.bone_tails.row(p) - old_heads.row(c)).norm() < 1e-9 * diag)
      rig.bone_tails.row(p) = placed[c].transpose();
  }
  for (int s = 0; s < S; ++s) {
    Eigen::Vector3d y = (rig.bone_tails.row(s) - rig.bone_heads.row(s)).transpose();
    const Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> M0(rig.rest_matrices.row(s).data());
    if (y.norm() < kMinBoneLength * diag) {  // too short now: along the old direction
      rig.bone_tails.row(s) = rig.bone_heads.row(s) + kMinBoneLength * diag * M0.block<3, 1>(0, 1).transpose();
      y = (rig.bone_tails.row(s) - rig.bone_heads.row(s)).transpose();
    }
    y.normalize();
    Eigen::Vector3d z = rig.bone_z_axes.row(s).transpose();
    z -= z.dot(y) * y;
    if (z.norm() < 1e-6) z = M0.block<3, 1>(0, 0).cross(y);
    z.normalize();
    set_bone_rest_frame(rig, s, y, z);
  }
  for (int s = 0; s < S; ++s) {
    const int p = rig.bone_parents(s);
    rig.bone_connected(s) = p >= 0 && (rig.bone_heads.row(s) - rig.bone_tails.row(p)).norm() < 1e-9 * diag;
  }
  return released;
}

/// Sum over frames and vertices of the squared linear-blend-skinning error (frames in
/// parallel): how the refinement keeps its best state.
double squared_error(const MatrixX3d& X, const Eigen::Ref<const FrameMatrix>& frames,
                     const std::vector<VertexWeights>& weights, const FrameMatrix& T) {
  const int nv = static_cast<int>(X.rows()), K = static_cast<int>(frames.rows());
  const int S = static_cast<int>(T.cols() / 12);
  std::vector<double> per_frame(K, 0.0);
  // kErrorFrames frames per task, each vertex's weights and position read once for all of them
  // (each frame's sum still runs over the vertices in order).
  constexpr int kErrorFrames = 4;
  tbb::parallel_for(0, (K + kErrorFrames - 1) / kErrorFrames, [&](int chunk) {
    const int k0 = chunk * kErrorFrames, nk = std::min(kErrorFrames, K - k0);
    std::vector<Matrix34> A(static_cast<std::size_t>(nk) * S);
    for (int j = 0; j < nk; ++j)
      for (int b = 0; b < S; ++b) A[static_cast<std::size_t>(j) * S + b] = get_transform(T, k0 + j, b);
    std::array<double, kErrorFrames> e{};
    for (int v = 0; v < nv; ++v) {
      const Eigen::Vector3d x = X.row(v).transpose();
      const VertexWeights& wv = weights[v];
      for (int j = 0; j < nk; ++j) {
        const Matrix34* Aj = &A[static_cast<std::size_t>(j) * S];
        Eigen::Vector3d p = Eigen::Vector3d::Zero();
        for (int i = 0; i < wv.n; ++i) p += wv.w[i] * apply(Aj[wv.bone[i]], x);
        e[j] += (p - frame_point(frames, k0 + j, v)).squaredNorm();
      }
    }
    for (int j = 0; j < nk; ++j) per_frame[k0 + j] = e[j];
  });
  double total = 0.0;
  for (const double e : per_frame) total += e;
  return total;
}

}  // namespace

void refine_rig(const Mesh& reference, const Eigen::Ref<const FrameMatrix>& all_frames,
                const Labels& labels, Rig& rig, const RigRefinementOptions& options) {
  check_refinement_input(reference, all_frames, labels, rig, options);
  if (options.iterations == 0 || rig.num_bones == 0) return;
  // The rounds run on a spread subset of the frames (kUpdateFrames), rig.transforms holding
  // only those rows until every frame's transforms are updated at the end.
  const int all_k = static_cast<int>(all_frames.rows());
  const int num_update = std::min(all_k, kUpdateFrames);
  std::vector<int> update_rows(num_update);
  for (int i = 0; i < num_update; ++i)
    update_rows[i] = static_cast<int>(static_cast<long long>(i) * all_k / num_update);
  const bool subset = num_update < all_k;
  FrameMatrix subset_frames;
  FrameMatrix all_transforms;
  if (subset) {
    subset_frames.resize(num_update, all_frames.cols());
    all_transforms = std::move(rig.transforms);
    rig.transforms.resize(num_update, all_transforms.cols());
    for (int i = 0; i < num_update; ++i) {
      subset_frames.row(i) = all_frames.row(update_rows[i]);
      rig.transforms.row(i) = all_transforms.row(update_rows[i]);
    }
  }
  const Eigen::Ref<const FrameMatrix> frames =
      subset ? Eigen::Ref<const FrameMatrix>(subset_frames) : all_frames;
  const MatrixX3d& X = reference.positions();
  const double diag = reference.bbox_diagonal();
  const std::vector<int> order = parents_first(rig.bone_parents);
  std::vector<VertexWeights> weights = sparse_weights(rig.weights);
  // The dense weights are written from `weights` at the end and not read before: released, so
  // the rounds' copies of the rig (the best and the free rounds' states) do not copy them.
  rig.weights.resize(0, rig.num_bones);
  // The weights a weight update starts from (buffers kept across the rounds).
  std::vector<VertexWeights> previous_weights, held_weights;
  std::vector<Candidates> candidates =
      candidate_bones(X, frames, labels.vertex_labels, rig.transforms);
  // Few frames (a set of poses): a round costs little and converges slowly (lion-poses, 10
  // frames: RMS 0.750% of the diagonal after 8 rounds, 0.697 after 20, 0.603 after 40), so
  // more rounds for about the cost of kUpdateFrames frames.
  const int round_factor = std::clamp(kUpdateFrames / std::max(1, num_update), 1, kMaxRoundFactor);
  const int iters = options.iterations * round_factor, free_iters = options.free_iterations;
  const MatrixX3d anchors = rig.bone_heads;
  // place_joints' inside tests.
  const std::shared_ptr<const WindingNumberTree> shared_solid =
      shared_winding_number_tree(reference);
  const WindingNumberTree& solid = *shared_solid;
  const VectorXd frame_yy = frame_squared_norms(frames);
  const double gram_error_floor = kGramErrorFloor * frame_yy.sum();
  std::vector<char> released(rig.num_bones, 0);  // joints held until place_joints says
  for (int it = 0; it < free_iters; ++it) {
    update_transforms(X, frames, weights, order, rig.bone_parents, rig.bone_heads, diag, true, 0.0,
                      released, 0.0, kJointWeight, rig.transforms);
    previous_weights = weights;
    update_weights(reference, frames, frame_yy, rig.transforms, candidates,
                   options.max_influences, previous_weights, weights);
  }
  if (free_iters > 0) {
    released = place_joints(reference, solid, rig.transforms, options.release_gap, anchors, rig);
    // Ranked again on the free motions, which follow the frames better than the segments'.
    candidates = candidate_bones(X, frames, labels.vertex_labels, rig.transforms);
  }
  // Every state from the first joint-constrained transform update on keeps the joints (the
  // weight updates leave the transforms as they are); a transform update can raise the error
  // (each bone follows its parent's new motion), so the best of them is kept, with the joints
  // it was held at.
  double best = std::numeric_limits<double>::infinity();
  std::vector<VertexWeights> best_weights_found;
  Rig best_rig;
  double run_best = std::numeric_limits<double>::infinity();  // the current run's least error
  const auto keep_if_best = [&](double e, const std::vector<VertexWeights>& state_weights) {
    run_best = std::min(run_best, e);
    if (e < best) best = e, best_weights_found = state_weights, best_rig = rig;
  };
  // The chain's pull on its parents, when the first held rounds leave more than
  // options.chain_error: then the rounds start again from the free rounds' state, pulled.
  double chain_pull = 0.0;
  const Rig free_rig = rig;
  const std::vector<VertexWeights> free_weights = weights;
  const double error_values = static_cast<double>(frames.rows()) * reference.num_vertices();
  // Few frames (round_factor > 1): the held rounds run a second time from the free rounds'
  // state with stiffer joint springs (options.second_joint_weight), the state of least error
  // of both runs kept. The rounds end in different local optima of a few poses: lion-poses
  // at 24 bones RMS 0.413% of the diagonal with kJointWeight alone, 0.387 with 0.2.
  std::vector<double> joint_weights{kJointWeight};
  if (round_factor > 1 && options.second_joint_weight > 0.0)
    joint_weights.push_back(options.second_joint_weight);
  for (std::size_t run = 0; run < joint_weights.size(); ++run) {
    const double joint_weight = joint_weights[run];
    if (run > 0) rig = free_rig, weights = free_weights;
    run_best = std::numeric_limits<double>::infinity();
    int stalled = 0;  // rounds since the run's least error last fell
    for (int it = 0; it < iters; ++it) {
      const double run_best_before = run_best;
      update_transforms(X, frames, weights, order, rig.bone_parents, rig.bone_heads, diag, false,
                        kMaxJointGap * diag, released, chain_pull, joint_weight, rig.transforms);
      // The errors of both states (the new transforms with the old weights, then with the new
      // weights) come from the weight update's Gram matrices, not from two passes over the frames.
      held_weights = weights;
      WeightUpdateErrors errors;
      update_weights(reference, frames, frame_yy, rig.transforms, candidates,
                     options.max_influences, held_weights, weights, &errors);
      if (std::min(errors.before, errors.after) < gram_error_floor) {
        errors.before = squared_error(X, frames, held_weights, rig.transforms);
        errors.after = squared_error(X, frames, weights, rig.transforms);
      }
      keep_if_best(errors.before, held_weights);
      keep_if_best(errors.after, weights);
      stalled = run_best < run_best_before ? 0 : stalled + 1;
      if (run > 0 && (it + 1 >= kSecondRunRounds ||
                      (it + 1 >= options.iterations && stalled >= kSecondRunStall)))
        break;
      if (chain_pull == 0.0 && options.chain_error > 0.0 && it + 1 == kChainCheckRounds &&
          it + 1 < iters) {
        const double rms = std::sqrt(best / std::max(1.0, error_values));
        if (rms > options.chain_error * diag) {
          // Parts that are not rigid about their joints: the states so far stay candidates
          // (best), the rounds start again from where the free rounds left the rig.
          chain_pull = kChainPull;
          rig = free_rig, weights = free_weights;
          it = -1;
          continue;
        }
      }
      // The joints move to where the held motions now turn about (the next transform update
      // holds them there; released joints stay released), in the first `iterations` rounds: the
      // extra rounds of few frames keep them (moved on, lion-poses' RMS fell to 0.611% of the
      // diagonal instead of 0.688, but they drifted from the true joints of the gt-rig models:
      // cheburashka's bone ends 3.24 -> 3.47% mean, cow's 11.27 -> 11.93% max). Pulled, they
      // move on in every round: the chain's motions change much, and the points they turn about.
      if (free_iters > 0 && it + 1 < iters && (chain_pull > 0.0 || it + 1 < options.iterations))
        place_joints(reference, solid, rig.transforms, 0.0, anchors, rig);
    }
  }
  weights = std::move(best_weights_found);
  rig = std::move(best_rig);
  if (subset) {
    // Every frame from fit_rig's transforms (the subset's from the rounds), updated with the
    // weights and joints found; then one more round on all frames, kept if it is better.
    for (int i = 0; i < num_update; ++i) all_transforms.row(update_rows[i]) = rig.transforms.row(i);
    rig.transforms = std::move(all_transforms);
    for (int pass = 0; pass < kFinalTransformUpdates; ++pass)
      update_transforms(X, all_frames, weights, order, rig.bone_parents, rig.bone_heads, diag,
                        false, kMaxJointGap * diag, released, chain_pull, kJointWeight,
                        rig.transforms);
    std::vector<VertexWeights> last_weights;
    FrameMatrix last_transforms = rig.transforms;
    update_weights(reference, all_frames, frame_squared_norms(all_frames), last_transforms,
                   candidates, options.max_influences, weights, last_weights);
    update_transforms(X, all_frames, last_weights, order, rig.bone_parents, rig.bone_heads, diag,
                      false, kMaxJointGap * diag, released, chain_pull, kJointWeight,
                      last_transforms);
    if (squared_error(X, all_frames, last_weights, last_transforms) <
        squared_error(X, all_frames, weights, rig.transforms)) {
      weights = std::move(last_weights);
      rig.transforms = std::move(last_transforms);
    }
  }
  rig.weights.setZero(reference.num_vertices(), rig.num_bones);
  for (int v = 0; v < reference.num_vertices(); ++v)
    for (int i = 0; i < weights[v].n; ++i) rig.weights(v, weights[v].bone[i]) = weights[v].w[i];
}

}  // namespace meshseg
