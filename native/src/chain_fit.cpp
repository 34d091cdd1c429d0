// Two-bone chain fits inside one segment (chain_fit.h).
#include "chain_fit.h"

#include "kabsch.h"
#include "relative_rotation.h"

#include <Eigen/Cholesky>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <vector>

namespace meshseg::detail {
namespace {

/// Alternations of the bones' fits per frame in each round.
constexpr int kTransformRounds = 4;
/// Rounds of transforms then weights (SSDR's alternation).
constexpr int kWeightRounds = 3;
/// Jacobi smoothing steps of the weights over the mesh after each weight update.
constexpr int kSmoothSteps = 2;
/// A bone's weight below this leaves the vertex out of that bone's fit (its target, the
/// residual divided by the weight, is noise).
constexpr double kMinFitWeight = 1e-3;
/// The weights are pulled towards their last values with the weight of a motion of 0.1% of the
/// diagonal (this squared) in every frame (as rig.cpp's refined weights): where the bones
/// barely move apart the data cannot decide.
constexpr double kPriorSquared = 1e-6;
/// The pull of the joint towards its starting cross-section, per frame, against the squared
/// difference of the bones' rotations (a turn of about 6 degrees).
constexpr double kJointPrior = 1e-2;
/// The starting blend of a chain's two bones, as a fraction of the part's extent (of the extent
/// over the number of joints for a longer chain).
constexpr double kStartWidth = 0.5;

/// A member's share of one bone's Kabsch sums: its rest position x weighted by aw * wb, its
/// residual r (wb times the bone's target) by aw; syy is not needed by the fits.
void add_member(RigidStats& s, double aw, double wb, const Eigen::Vector3d& x,
                const Eigen::Vector3d& r) {
  s.w += aw * wb;
  s.sx += aw * wb * x;
  s.sxx += aw * wb * x.squaredNorm();
  s.sy += aw * r;
  s.sxy += aw * x * r.transpose();
}

struct Bone {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector3d operator()(const Eigen::Vector3d& x) const { return R * x + t; }
};

double smoothstep01(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

/// The members' data, shared by every fit of one segment.
struct Context {
  explicit Context(const Eigen::Ref<const FrameMatrix>& f) : frames(f) {}
  const Eigen::Ref<const FrameMatrix>& frames;
  int K = 0, n = 0;
  std::vector<int> members;
  std::vector<Eigen::Vector3d> x;
  std::vector<double> a, d;
  std::vector<int> nb_off, nb;  ///< neighbours among the members (local indices)
  std::vector<Bone> parent;     ///< per frame, empty without a parent
  // Per frame k and member i at k * n + i, made once for every fit of the segment: the
  // member's position, and where the parent's (fixed) motion takes it.
  std::vector<Eigen::Vector3d> positions, parent_positions;
  double total = 0.0, length = 0.0, border_blend = 0.0, prior = 0.0;

  const Eigen::Vector3d& y(int k, int i) const { return positions[static_cast<std::size_t>(k) * n + i]; }
  const Eigen::Vector3d& by_parent(int k, int i) const {
    return parent_positions[static_cast<std::size_t>(k) * n + i];
  }
};

Context make_context(const Mesh& mesh, const Eigen::Ref<const FrameMatrix>& frames,
                     const ChainInput& in) {
  Context c(frames);
  c.K = static_cast<int>(frames.rows());
  c.members = in.members;
  c.n = static_cast<int>(in.members.size());
  std::vector<int> local(mesh.num_vertices(), -1);
  for (int i = 0; i < c.n; ++i) local[in.members[i]] = i;
  const auto& off = mesh.adjacency_offsets();
  const auto& tgt = mesh.adjacency_targets();
  c.nb_off.push_back(0);
  for (int i = 0; i < c.n; ++i) {
    const int v = in.members[i];
    c.x.push_back(mesh.positions().row(v).transpose());
    c.a.push_back(mesh.vertex_areas()(v) + 1e-300);
    c.d.push_back(in.dist[v]);
    c.total += c.a.back();
    c.length = std::max(c.length, c.d.back());
    for (int j = off[v]; j < off[v + 1]; ++j)
      if (local[tgt[j]] >= 0) c.nb.push_back(local[tgt[j]]);
    c.nb_off.push_back(static_cast<int>(c.nb.size()));
  }
  for (const auto& m : in.parent) {
    Bone b;
    for (int r = 0; r < 3; ++r)
      for (int q = 0; q < 3; ++q) b.R(r, q) = m(3 * r + q);
    b.t = m.tail<3>();
    c.parent.push_back(b);
  }
  c.positions.resize(static_cast<std::size_t>(c.K) * c.n);
  c.parent_positions.resize(c.parent.empty() ? 0 : c.positions.size());
  tbb::parallel_for(0, c.K, [&](int k) {
    for (int i = 0; i < c.n; ++i) {
      const int v = c.members[i];
      const std::size_t at = static_cast<std::size_t>(k) * c.n + i;
      c.positions[at] = Eigen::Vector3d(frames(k, 3 * v), frames(k, 3 * v + 1), frames(k, 3 * v + 2));
      if (!c.parent.empty()) c.parent_positions[at] = c.parent[k](c.x[i]);
    }
  });
  const double diag = mesh.bbox_diagonal();
  c.border_blend = in.border_blend;
  c.prior = c.K * kPriorSquared * diag * diag;
  return c;
}

/// Weights per vertex: [parent, bone 1, bone 2].
using Weights = std::vector<std::array<double, 3>>;

/// One SSDR fit: bones 1 (and 2 when `chain`, holding `joint`) with the parent fixed.
ChainFit fit_blend(const Context& c, bool chain, double t, const Eigen::Vector3d& start_joint) {
  Eigen::Vector3d joint = start_joint;
  const int K = c.K, n = c.n;
  const bool has_parent = !c.parent.empty();
  const unsigned allowed = (has_parent ? 1u : 0u) | 2u | (chain ? 4u : 0u);  // parent, bone 1, 2
  Weights w(n);
  for (int i = 0; i < n; ++i) {
    const double w0 = has_parent && c.border_blend > 0.0
                          ? 0.5 * (1.0 - smoothstep01(c.d[i] / c.border_blend))
                          : 0.0;
    const double w2 =
        chain ? (1.0 - w0) * smoothstep01((c.d[i] - t) / (kStartWidth * c.length) + 0.5) : 0.0;
    w[i] = {w0, 1.0 - w0 - w2, w2};
  }
  std::vector<Bone> b1(K), b2(K);
  // A chain bone's Kabsch statistics given the other bone's motion (R_o, t_o): with the
  // target (y - w0 p - wo (R_o x + t_o)) / wb at weight a wb^2, its sums are the sums over the
  // members of a wb (y - w0 p) (per frame), minus the other bone's motion applied to sums of
  // a wb wo (1, x, x x^T) that do not depend on the frame: each of a frame's
  // kTransformRounds alternations costs no pass over the members (the same statistics up to
  // rounding).
  struct Cross {
    double w = 0.0;
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    Eigen::Matrix3d xx = Eigen::Matrix3d::Zero();
  };
  std::array<Cross, 3> cross;  // per bone (1, 2), with the other bone's weights
  const auto chain_stats = [&](int b, const RigidStats& own, const Bone& other, const Bone* hold) {
    RigidStats s = own;
    const Cross& o = cross[b];
    s.sy -= other.R * o.x + o.w * other.t;
    s.sxy -= o.xx * other.R.transpose() + o.x * other.t.transpose();
    if (hold) s.add(c.total, joint, (*hold)(joint));
    const RigidFit f = fit_rigid(s);
    return Bone{f.R, f.t};
  };
  const auto fit_transforms = [&](bool first) {
    if (chain) {
      for (int b = 1; b <= 2; ++b) {
        Cross o;
        for (int i = 0; i < n; ++i) {
          const double wb = w[i][b];
          if (wb < kMinFitWeight) continue;
          const double q = c.a[i] * wb * w[i][3 - b];
          o.w += q;
          o.x += q * c.x[i];
          o.xx += q * c.x[i] * c.x[i].transpose();
        }
        cross[b] = o;
      }
    }
    tbb::parallel_for(0, K, [&](int k) {
      const auto others = [&](int i, int skip) {  // what the other influences predict
        Eigen::Vector3d p = Eigen::Vector3d::Zero();
        if (has_parent) p += w[i][0] * c.by_parent(k, i);
        if (skip != 1) p += w[i][1] * b1[k](c.x[i]);
        if (chain && skip != 2) p += w[i][2] * b2[k](c.x[i]);
        return p;
      };
      const auto fit_bone = [&](int b, const Bone* hold) {
        RigidStats s;
        for (int i = 0; i < n; ++i) {
          const double wb = w[i][b];
          if (wb >= kMinFitWeight) s.add(c.a[i] * wb * wb, c.x[i], (c.y(k, i) - others(i, b)) / wb);
        }
        if (hold) s.add(c.total, joint, (*hold)(joint));
        const RigidFit f = fit_rigid(s);
        return Bone{f.R, f.t};
      };
      if (first) {  // each bone's own vertices, rigidly
        RigidStats s1, s2;
        for (int i = 0; i < n; ++i) (w[i][2] > w[i][1] ? s2 : s1).add(c.a[i], c.x[i], c.y(k, i));
        const RigidFit f1 = fit_rigid(s1.w > 0.0 ? s1 : s2), f2 = fit_rigid(s2.w > 0.0 ? s2 : s1);
        b1[k] = Bone{f1.R, f1.t};
        b2[k] = Bone{f2.R, f2.t};
      }
      if (!chain) {
        // One bone: what the others predict does not depend on it, so every alternation
        // would give the same fit.
        b1[k] = fit_bone(1, nullptr);
        return;
      }
      // Each bone's own part of its statistics in this frame: a wb^2 (1, x, |x|^2) and
      // a wb (y - w0 p) with x.
      std::array<RigidStats, 3> own;
      for (int i = 0; i < n; ++i)
        for (int b = 1; b <= 2; ++b) {
          const double wb = w[i][b];
          if (wb < kMinFitWeight) continue;
          const double aw = c.a[i] * wb;
          Eigen::Vector3d r = c.y(k, i);
          if (has_parent) r -= w[i][0] * c.by_parent(k, i);
          add_member(own[b], aw, wb, c.x[i], r);
        }
      for (int round = 0; round < kTransformRounds; ++round) {
        b2[k] = chain_stats(2, own[2], b1[k], &b1[k]);
        b1[k] = chain_stats(1, own[1], b2[k], &b2[k]);
      }
    });
  };
  const auto fit_weights = [&] {
    Weights next(n);
    tbb::parallel_for(0, n, [&](int i) {
      Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
      Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
      for (int k = 0; k < K; ++k) {
        Eigen::Matrix3d P = Eigen::Matrix3d::Zero();  // columns: each influence's prediction
        if (has_parent) P.col(0) = c.by_parent(k, i);
        P.col(1) = b1[k](c.x[i]);
        if (chain) P.col(2) = b2[k](c.x[i]);
        G += P.transpose() * P;
        rhs += P.transpose() * c.y(k, i);
      }
      const InfluenceVector best = simplex_least_squares(
          G, rhs, Eigen::Map<const Eigen::Vector3d>(w[i].data()), allowed, c.prior);
      next[i] = {best(0), best(1), best(2)};
    });
    for (int step = 0; step < kSmoothSteps; ++step) {
      Weights smooth(n);
      for (int i = 0; i < n; ++i) {
        std::array<double, 3> mean{0.0, 0.0, 0.0};
        const int deg = c.nb_off[i + 1] - c.nb_off[i];
        for (int j = c.nb_off[i]; j < c.nb_off[i + 1]; ++j)
          for (int b = 0; b < 3; ++b) mean[b] += next[c.nb[j]][b];
        for (int b = 0; b < 3; ++b)
          smooth[i][b] = deg ? 0.5 * next[i][b] + 0.5 * mean[b] / deg : next[i][b];
      }
      next = std::move(smooth);
    }
    w = std::move(next);
  };
  // The joint moves to the point the two bones' motions share best over the frames, pulled
  // towards the cross-section it started at (a hinge leaves its axis undetermined).
  const auto move_joint = [&] {
    Eigen::Matrix3d A = kJointPrior * K * Eigen::Matrix3d::Identity();
    Eigen::Vector3d rhs = kJointPrior * K * start_joint;
    for (int k = 0; k < K; ++k) {
      const Eigen::Matrix3d D = b1[k].R - b2[k].R;
      A += D.transpose() * D;
      rhs += D.transpose() * (b2[k].t - b1[k].t);
    }
    const Eigen::Vector3d j = A.ldlt().solve(rhs);
    if (j.allFinite()) joint = j;
  };
  for (int round = 0; round < kWeightRounds; ++round) {
    fit_transforms(round == 0);
    if (chain) {
      move_joint();
      fit_transforms(false);
    }
    fit_weights();
  }
  fit_transforms(false);
  ChainFit out;
  out.t = t;
  out.joint = joint;
  out.frame_cost.assign(K, 0.0);
  out.frame_angle.assign(K, 0.0);
  tbb::parallel_for(0, K, [&](int k) {
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d p = w[i][1] * b1[k](c.x[i]);
      if (has_parent) p += w[i][0] * c.by_parent(k, i);
      if (chain) p += w[i][2] * b2[k](c.x[i]);
      sum += c.a[i] * (p - c.y(k, i)).squaredNorm();
    }
    out.frame_cost[k] = sum;
    out.frame_angle[k] = chain ? relative_angle(b1[k].R, b2[k].R) : 0.0;
  });
  out.cost = std::accumulate(out.frame_cost.begin(), out.frame_cost.end(), 0.0);
  return out;
}


/// One SSDR fit of a chain of levels.size() + 1 bones (joint j between bones j and j + 1 at
/// levels[j], starting at start_joints[j]) with the parent fixed, as fit_blend's chain.
ChainFit fit_multi_blend(const Context& c, const std::vector<double>& levels,
                         const std::vector<Eigen::Vector3d>& start_joints) {
  const int J = static_cast<int>(levels.size()), N = J + 1, B = N + 1;  // B: parent + bones
  if (B > kMaxInfluences) return {};
  std::vector<Eigen::Vector3d> joint = start_joints;
  const int K = c.K, n = c.n;
  const bool has_parent = !c.parent.empty();
  const unsigned allowed = ((1u << B) - 1u) & ~(has_parent ? 0u : 1u);  // every bone, the parent
  const double width = kStartWidth * c.length / J;
  std::vector<InfluenceVector> w(n, InfluenceVector::Zero(B));
  for (int i = 0; i < n; ++i) {
    const double w0 = has_parent && c.border_blend > 0.0
                          ? 0.5 * (1.0 - smoothstep01(c.d[i] / c.border_blend))
                          : 0.0;
    w[i](0) = w0;
    double above = 1.0;  // the share of the bones beyond joint j - 1
    for (int j = 0; j < N; ++j) {
      const double next = j < J ? smoothstep01((c.d[i] - levels[j]) / width + 0.5) : 0.0;
      w[i](1 + j) = (1.0 - w0) * (above - next);
      above = next;
    }
  }
  std::vector<std::vector<Bone>> bone(N, std::vector<Bone>(K));  // bone[j][k]
  // As fit_blend's chain: bone j's Kabsch sums are its own per-frame sums of a wj (y - w0 p)
  // minus every other bone o's motion applied to the frame-independent sums of a wj wo
  // (1, x, x x^T) (cross[j * N + o]), so an alternation makes no pass over the members.
  struct Cross {
    double w = 0.0;
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    Eigen::Matrix3d xx = Eigen::Matrix3d::Zero();
  };
  std::vector<Cross> cross(static_cast<std::size_t>(N) * N);
  const auto fit_transforms = [&](bool first) {
    tbb::parallel_for(0, N, [&](int j) {
      for (int o = 0; o < N; ++o) {
        if (o == j) continue;
        Cross q;
        for (int i = 0; i < n; ++i) {
          const double wb = w[i](1 + j);
          if (wb < kMinFitWeight) continue;
          const double a = c.a[i] * wb * w[i](1 + o);
          q.w += a;
          q.x += a * c.x[i];
          q.xx += a * c.x[i] * c.x[i].transpose();
        }
        cross[static_cast<std::size_t>(j) * N + o] = q;
      }
    });
    tbb::parallel_for(0, K, [&](int k) {
      std::vector<RigidStats> own(N);  // a wj^2 (1, x, |x|^2) and a wj (y - w0 p) with x
      for (int i = 0; i < n; ++i) {
        Eigen::Vector3d r = c.y(k, i);
        if (has_parent) r -= w[i](0) * c.by_parent(k, i);
        for (int j = 0; j < N; ++j) {
          const double wb = w[i](1 + j);
          if (wb < kMinFitWeight) continue;
          const double aw = c.a[i] * wb;
          add_member(own[j], aw, wb, c.x[i], r);
        }
      }
      const auto fit_bone = [&](int j) {
        RigidStats s = own[j];
        for (int o = 0; o < N; ++o) {
          if (o == j) continue;
          const Cross& q = cross[static_cast<std::size_t>(j) * N + o];
          const Bone& other = bone[o][k];
          s.sy -= other.R * q.x + q.w * other.t;
          s.sxy -= q.xx * other.R.transpose() + q.x * other.t.transpose();
        }
        if (j > 0) s.add(c.total, joint[j - 1], bone[j - 1][k](joint[j - 1]));
        if (j + 1 < N) s.add(c.total, joint[j], bone[j + 1][k](joint[j]));
        const RigidFit f = fit_rigid(s);
        return Bone{f.R, f.t};
      };
      if (first) {  // each bone's own vertices, rigidly
        std::vector<RigidStats> st(N);
        RigidStats all;
        for (int i = 0; i < n; ++i) {
          int b = 0;
          for (int j = 1; j < N; ++j)
            if (w[i](1 + j) > w[i](1 + b)) b = j;
          st[b].add(c.a[i], c.x[i], c.y(k, i));
          all.add(c.a[i], c.x[i], c.y(k, i));
        }
        for (int j = 0; j < N; ++j) {
          const RigidFit f = fit_rigid(st[j].w > 0.0 ? st[j] : all);
          bone[j][k] = Bone{f.R, f.t};
        }
      }
      for (int round = 0; round < kTransformRounds; ++round)
        for (int j = N - 1; j >= 0; --j) bone[j][k] = fit_bone(j);
    });
  };
  const auto fit_weights = [&] {
    std::vector<InfluenceVector> next(n);
    tbb::parallel_for(0, n, [&](int i) {
      InfluenceMatrix G = InfluenceMatrix::Zero(B, B);
      InfluenceVector rhs = InfluenceVector::Zero(B);
      Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxInfluences> P =
          Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxInfluences>::Zero(3, B);
      for (int k = 0; k < K; ++k) {
        if (has_parent) P.col(0) = c.by_parent(k, i);
        for (int j = 0; j < N; ++j) P.col(1 + j) = bone[j][k](c.x[i]);
        G += P.transpose() * P;
        rhs += P.transpose() * c.y(k, i);
      }
      next[i] = simplex_least_squares(G, rhs, w[i], allowed, c.prior);
    });
    for (int step = 0; step < kSmoothSteps; ++step) {
      std::vector<InfluenceVector> smooth(n);
      for (int i = 0; i < n; ++i) {
        InfluenceVector mean = InfluenceVector::Zero(B);
        const int deg = c.nb_off[i + 1] - c.nb_off[i];
        for (int j = c.nb_off[i]; j < c.nb_off[i + 1]; ++j) mean += next[c.nb[j]];
        smooth[i] = deg ? InfluenceVector(0.5 * next[i] + 0.5 * mean / deg) : next[i];
      }
      next = std::move(smooth);
    }
    w = std::move(next);
  };
  const auto move_joints = [&] {
    for (int j = 0; j < J; ++j) {
      Eigen::Matrix3d A = kJointPrior * K * Eigen::Matrix3d::Identity();
      Eigen::Vector3d rhs = kJointPrior * K * start_joints[j];
      for (int k = 0; k < K; ++k) {
        const Eigen::Matrix3d D = bone[j][k].R - bone[j + 1][k].R;
        A += D.transpose() * D;
        rhs += D.transpose() * (bone[j + 1][k].t - bone[j][k].t);
      }
      const Eigen::Vector3d p = A.ldlt().solve(rhs);
      if (p.allFinite()) joint[j] = p;
    }
  };
  for (int round = 0; round < kWeightRounds; ++round) {
    fit_transforms(round == 0);
    move_joints();
    fit_transforms(false);
    fit_weights();
  }
  fit_transforms(false);
  ChainFit out;
  out.t = levels.back();
  out.joint = joint.back();
  out.frame_cost.assign(K, 0.0);
  out.frame_angle.assign(K, 0.0);
  out.joint_frame_angle.assign(J, std::vector<double>(K, 0.0));
  tbb::parallel_for(0, K, [&](int k) {
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      if (has_parent) p += w[i](0) * c.by_parent(k, i);
      for (int j = 0; j < N; ++j) p += w[i](1 + j) * bone[j][k](c.x[i]);
      sum += c.a[i] * (p - c.y(k, i)).squaredNorm();
    }
    out.frame_cost[k] = sum;
    for (int j = 0; j < J; ++j) {
      out.joint_frame_angle[j][k] = relative_angle(bone[j][k].R, bone[j + 1][k].R);
      out.frame_angle[k] = std::max(out.frame_angle[k], out.joint_frame_angle[j][k]);
    }
  });
  out.cost = std::accumulate(out.frame_cost.begin(), out.frame_cost.end(), 0.0);
  out.levels = levels;
  return out;
}

/// The fits in order, each taken when it costs less than `best` so far (a loop's choice: the
/// first of equal costs).
void take_cheapest(std::vector<std::optional<ChainFit>>& fits, ChainFit& best) {
  for (auto& fit : fits)
    if (fit && fit->cost < best.cost) best = std::move(*fit);
}

/// The centroid of the cross-section of the members between distances lo and hi (false: none).
bool cross_section(const Context& c, double lo, double hi, Eigen::Vector3d& at) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double jw = 0.0;
  for (int i = 0; i < c.n; ++i)
    if (c.d[i] >= lo && c.d[i] <= hi) sum += c.a[i] * c.x[i], jw += c.a[i];
  if (!(jw > 0.0)) return false;
  at = sum / jw;
  return true;
}

}  // namespace

InfluenceVector simplex_least_squares(const InfluenceMatrix& G, const InfluenceVector& c,
                                      const InfluenceVector& w0, unsigned allowed, double prior) {
  using Subset = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxVertexInfluences,
                               kMaxVertexInfluences>;
  using SubsetVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxVertexInfluences, 1>;
  const int B = static_cast<int>(c.size());
  InfluenceVector best = w0;
  double best_f = std::numeric_limits<double>::infinity();
  std::array<int, kMaxVertexInfluences> idx{};
  for (unsigned mask = 1; mask < (1u << B); ++mask) {
    const int m = __builtin_popcount(mask);
    if ((mask & ~allowed) != 0 || m > kMaxVertexInfluences) continue;
    for (int b = 0, i = 0; b < B; ++b)
      if ((mask >> b) & 1u) idx[i++] = b;
    InfluenceVector w = InfluenceVector::Zero(B);
    if (m == 1) {
      w(idx[0]) = 1.0;
    } else {
      // The optimum on the subset: w = H^-1 (r - nu 1) with H = G + prior I and r = c + prior
      // w0 on it, nu making the weights sum to 1 (H positive definite: prior > 0), from H's
      // Cholesky factor (the bordered system's solution without its LU).
      Subset H(m, m);
      SubsetVector r(m);
      for (int i = 0; i < m; ++i) {
        for (int j = 0; j < m; ++j) H(i, j) = G(idx[i], idx[j]);
        H(i, i) += prior;
        r(i) = c(idx[i]) + prior * w0(idx[i]);
      }
      const Eigen::LLT<Subset> llt(H);
      const SubsetVector z1 = llt.solve(r), z2 = llt.solve(SubsetVector::Ones(m));
      const double nu = (z1.sum() - 1.0) / z2.sum();
      for (int i = 0; i < m; ++i) w(idx[i]) = z1(i) - nu * z2(i);
    }
    if (!w.allFinite() || w.minCoeff() < -1e-12) continue;
    const double f = w.dot(G * w) - 2.0 * c.dot(w) + prior * (w - w0).squaredNorm();
    if (f < best_f) best_f = f, best = w.cwiseMax(0.0);
  }
  const double s = best.sum();
  if (s > 0.0) best /= s;
  return best;
}

ChainFit fit_one_bone(const Mesh& mesh, const Eigen::Ref<const FrameMatrix>& frames,
                      const ChainInput& in) {
  if (in.members.empty() || frames.rows() == 0) return {};
  return fit_blend(make_context(mesh, frames, in), false, 0.0, Eigen::Vector3d::Zero());
}

void fit_two_bone_chains(const Mesh& mesh, const Eigen::Ref<const FrameMatrix>& frames,
                         const ChainInput& in, const std::vector<double>& levels, ChainFit& best) {
  if (in.members.empty() || frames.rows() == 0) return;
  const Context c = make_context(mesh, frames, in);
  const int L = static_cast<int>(levels.size());
  // The levels' fits are independent: fitted side by side (a fit's own parallel loops are too
  // short to keep two cores busy), then taken in level order as one loop would.
  std::vector<std::optional<ChainFit>> fits(L);
  tbb::parallel_for(0, L, [&](int li) {
    const double t = levels[li];
    // The joint: the centroid of the cross-section between the neighbouring levels.
    const double lo = li > 0 ? levels[li - 1] : t - (L > 1 ? levels[1] - t : 0.0);
    const double hi = li + 1 < L ? levels[li + 1] : t + (L > 1 ? t - levels[L - 2] : 0.0);
    Eigen::Vector3d joint = Eigen::Vector3d::Zero();
    double jw = 0.0;
    for (int i = 0; i < c.n; ++i)
      if (c.d[i] >= lo && c.d[i] <= hi) joint += c.a[i] * c.x[i], jw += c.a[i];
    if (!(jw > 0.0)) return;
    fits[li] = fit_blend(c, true, t, joint / jw);
  });
  take_cheapest(fits, best);
}

void fit_longer_chains(const Mesh& mesh, const Eigen::Ref<const FrameMatrix>& frames,
                       const ChainInput& in, const std::vector<double>& joints,
                       const std::vector<double>& levels, ChainFit& best) {
  if (in.members.empty() || frames.rows() == 0 || joints.empty() ||
      static_cast<int>(joints.size()) + 3 > kMaxInfluences)
    return;
  const Context c = make_context(mesh, frames, in);
  const int L = static_cast<int>(levels.size());
  std::vector<std::optional<ChainFit>> fits(L);  // side by side, as fit_two_bone_chains'
  tbb::parallel_for(0, L, [&](int li) {
    const double t = levels[li];
    if (std::find(joints.begin(), joints.end(), t) != joints.end()) return;
    std::vector<double> chain = joints;
    chain.push_back(t);
    std::sort(chain.begin(), chain.end());
    // The start joints: the cross-sections between each level's neighbouring candidates.
    std::vector<Eigen::Vector3d> start;
    for (const double u : chain) {
      const auto it = std::lower_bound(levels.begin(), levels.end(), u);
      const int ui = static_cast<int>(it - levels.begin());
      const double lo = ui > 0 ? levels[ui - 1] : u - (L > 1 ? levels[1] - u : 0.0);
      const double hi = ui + 1 < L ? levels[ui + 1] : u + (L > 1 ? u - levels[L - 2] : 0.0);
      Eigen::Vector3d at;
      if (!cross_section(c, lo, hi, at)) break;
      start.push_back(at);
    }
    if (start.size() != chain.size()) return;
    ChainFit fit = fit_multi_blend(c, chain, start);
    fit.added = t;
    fits[li] = std::move(fit);
  });
  take_cheapest(fits, best);
}

}  // namespace meshseg::detail
