// Bone names in Blender's convention (bone_names.h): mirror pairs and places in the tree.
#include "meshseg/bone_names.h"

#include "meshseg/errors.h"

#include <Eigen/Eigenvalues>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <map>

namespace meshseg {
namespace {

/// The rest mesh counts as mirror-symmetric when its reflected vertices lie within this mean
/// distance of the mesh's vertices (fraction of the diagonal).
constexpr double kMirrorTolerance = 0.015;
/// Vertices reflected to score a plane (evenly spread over the vertex order).
constexpr int kMirrorSamples = 400;
/// Two bones pair when their reflected heads and tails are within this distance (fraction of
/// the diagonal): bones are placed from the segmentation, which is only roughly symmetric.
constexpr double kPairTolerance = 0.05;
/// A mirror plane whose normal is this close to the up axis (|cosine|) pairs nothing.
constexpr double kMaxUpComponent = 0.9;
/// A bone lies on the plane (no side) when its midpoint is within this distance of it.
constexpr double kOnPlane = 0.01;
/// Two chains whose first heads mirror within kPairTolerance pair when their end tails mirror
/// within this many times it (others within kPairTolerance): a leaf's tail is the centroid of
/// its part's far end, which moves with where the motion cut the limb (cheburashka's ears, cut
/// at 19 % and 3 % of their length: tails 5.8 % of the diagonal apart when mirrored, heads 0.5 %).
constexpr double kChainEndSlack = 2.0;
/// A mirrored chain that hangs down is a leg when it ends within this fraction of the rest
/// mesh's height above its lowest point (a foot on the ground), else an arm: the shared legs
/// end at 0.01-0.09 of the height, the arms (hanging or bent down) at 0.25-0.55.
constexpr double kFootHeight = 0.15;

Eigen::Vector3d reflect(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double d) {
  return p - 2.0 * (n.dot(p) - d) * n;
}

/// The unit normal with its largest component positive.
Eigen::Vector3d canonical(Eigen::Vector3d n) {
  n.normalize();
  Eigen::Index i = 0;
  n.cwiseAbs().maxCoeff(&i);
  return n(i) < 0 ? Eigen::Vector3d(-n) : n;
}

double mean_mirror_distance(const MatrixX3d& V, const Eigen::Vector3d& n, double d) {
  const Eigen::Index nv = V.rows();
  const Eigen::Index step = std::max<Eigen::Index>(1, nv / kMirrorSamples);
  const Eigen::Index count = nv > 0 ? (nv - 1) / step + 1 : 0;
  // Each sample's nearest vertex on its own (a pass over every vertex: in parallel), summed in
  // sample order.
  std::vector<double> nearest(static_cast<std::size_t>(count));
  tbb::parallel_for(Eigen::Index{0}, count, [&](Eigen::Index j) {
    const Eigen::Vector3d r = reflect(V.row(j * step).transpose(), n, d);
    nearest[static_cast<std::size_t>(j)] =
        std::sqrt((V.rowwise() - r.transpose()).rowwise().squaredNorm().minCoeff());
  });
  double sum = 0.0;
  for (const double e : nearest) sum += e;
  return count ? sum / static_cast<double>(count) : 0.0;
}

}  // namespace

namespace {

struct Plane {
  Eigen::Vector3d n;
  double d;
  double score;  ///< mean distance of the reflected sample to the mesh (input units)
};

/// The candidate planes within kMirrorTolerance, best first.
std::vector<Plane> mirror_planes(const Mesh& reference) {
  std::vector<Plane> out;
  const MatrixX3d& V = reference.positions();
  if (V.rows() < 3) return out;
  const VectorXd& w = reference.vertex_areas();
  const double wsum = w.sum();
  if (!(wsum > 0.0)) return out;
  const Eigen::Vector3d c = (V.transpose() * w) / wsum;
  const MatrixX3d X = V.rowwise() - c.transpose();
  const Eigen::Matrix3d cov = X.transpose() * w.asDiagonal() * X / wsum;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  std::vector<Eigen::Vector3d> candidates = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                             Eigen::Vector3d::UnitZ()};
  for (int i = 0; i < 3; ++i) candidates.push_back(eig.eigenvectors().col(i));
  const double diag = reference.bbox_diagonal();
  for (const auto& raw : candidates) {
    const Eigen::Vector3d n = canonical(raw);
    bool seen = false;  // a principal axis along a coordinate axis
    for (const auto& p : out) seen = seen || std::abs(p.n.dot(n)) > 1.0 - 1e-9;
    if (seen) continue;
    const double score = mean_mirror_distance(V, n, n.dot(c));
    if (score < kMirrorTolerance * diag) out.push_back({n, n.dot(c), score});
  }
  std::sort(out.begin(), out.end(), [](const Plane& a, const Plane& b) { return a.score < b.score; });
  return out;
}

/// Mirror pairs across one plane: partner[s] and side[s] (+1 .L, -1 .R, 0 none).
int pair_bones(const Rig& rig, const Plane& plane, double diag, std::vector<int>& partner,
               std::vector<int>& side) {
  const int S = rig.num_bones;
  partner.assign(S, -1);
  side.assign(S, 0);
  const auto head = [&](int s) -> Eigen::Vector3d { return rig.bone_heads.row(s).transpose(); };
  const auto tail = [&](int s) -> Eigen::Vector3d { return rig.bone_tails.row(s).transpose(); };
  std::vector<int> nearest(S, -1);
  std::vector<double> distance(S, kPairTolerance * diag);
  for (int s = 0; s < S; ++s) {
    if (rig.bone_parents(s) < 0) continue;  // a root is the body's middle: it has no mirror
    const Eigen::Vector3d h = reflect(head(s), plane.n, plane.d);
    const Eigen::Vector3d t = reflect(tail(s), plane.n, plane.d);
    for (int o = 0; o < S; ++o) {
      if (o == s || rig.bone_parents(o) < 0) continue;
      const double e = std::max((h - head(o)).norm(), (t - tail(o)).norm());
      if (e < distance[s]) distance[s] = e, nearest[s] = o;
    }
  }
  int pairs = 0;
  for (int s = 0; s < S; ++s) {
    const int o = nearest[s];
    if (o < 0 || nearest[o] != s) continue;
    const double a = plane.n.dot(0.5 * (head(s) + tail(s))) - plane.d;
    const double b = plane.n.dot(0.5 * (head(o) + tail(o))) - plane.d;
    if (a * b < 0.0 && std::abs(a) > kOnPlane * diag && std::abs(b) > kOnPlane * diag) {
      partner[s] = o;
      side[s] = a > 0 ? 1 : -1;
      pairs += a > 0;
    }
  }
  return pairs;
}

/// The chain from bone s down while each bone has one child (a limb without branches).
std::vector<int> chain_from(const std::vector<std::vector<int>>& children, int s) {
  std::vector<int> chain{s};
  while (children[chain.back()].size() == 1) chain.push_back(children[chain.back()][0]);
  return chain;
}

/// How far chain b's end tail is from chain a's mirrored, divided by kChainEndSlack when their
/// first heads mirror within kPairTolerance: two chains pair when this is below kPairTolerance.
double chain_end_mismatch(const Rig& rig, const Plane& plane, double diag,
                          const std::vector<int>& a, const std::vector<int>& b) {
  const auto reflected = [&](const MatrixX3d& M, int s) {
    return reflect(M.row(s).transpose(), plane.n, plane.d);
  };
  const double tails =
      (reflected(rig.bone_tails, a.back()) - rig.bone_tails.row(b.back()).transpose()).norm();
  const double heads =
      (reflected(rig.bone_heads, a[0]) - rig.bone_heads.row(b[0]).transpose()).norm();
  return heads < kPairTolerance * diag ? tails / kChainEndSlack : tails;
}

/// Pairs the bones of two chains that leave the same bone, have as many bones and end in
/// mirrored tails on opposite sides, where pair_bones left some of them unpaired: a limb cut
/// into two bones by motion is cut at its own place on each side, so its inner joint need not
/// mirror its partner's within kPairTolerance although the limb does (cheburashka's legs).
void pair_chains(const Rig& rig, const Plane& plane, double diag,
                 const std::vector<std::vector<int>>& children, std::vector<int>& partner,
                 std::vector<int>& side) {
  const int S = rig.num_bones;
  const auto tail = [&](int s) -> Eigen::Vector3d { return rig.bone_tails.row(s).transpose(); };
  const auto offset = [&](int s) { return plane.n.dot(tail(s)) - plane.d; };
  for (int p = 0; p < S; ++p) {
    std::vector<std::vector<int>> chains;
    for (const int c : children[p]) chains.push_back(chain_from(children, c));
    const int n = static_cast<int>(chains.size());
    // Whether chain a may pair with chain b: bone by bone unpaired or already partners.
    const auto compatible = [&](int a, int b) {
      if (chains[a].size() != chains[b].size()) return false;
      bool missing = false;
      for (std::size_t i = 0; i < chains[a].size(); ++i) {
        const int x = chains[a][i], y = chains[b][i];
        if (partner[x] == y && partner[y] == x) continue;
        if (partner[x] >= 0 || partner[y] >= 0) return false;
        missing = true;
      }
      return missing;
    };
    std::vector<int> nearest(n, -1);
    std::vector<double> distance(n, kPairTolerance * diag);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        if (a == b || !compatible(a, b)) continue;
        const int ea = chains[a].back(), eb = chains[b].back();
        const double e = chain_end_mismatch(rig, plane, diag, chains[a], chains[b]);
        if (e < distance[a] && offset(ea) * offset(eb) < 0.0 &&
            std::abs(offset(ea)) > kOnPlane * diag && std::abs(offset(eb)) > kOnPlane * diag)
          distance[a] = e, nearest[a] = b;
      }
    for (int a = 0; a < n; ++a) {
      const int b = nearest[a];
      if (b < a || nearest[b] != a) continue;
      const int chain_side = offset(chains[a].back()) > 0 ? 1 : -1;
      for (std::size_t i = 0; i < chains[a].size(); ++i) {
        const int x = chains[a][i], y = chains[b][i];
        partner[x] = y, partner[y] = x;
        side[x] = chain_side, side[y] = -chain_side;
      }
    }
  }
}

/// Mirrored limbs: two chains leaving the same bone whose ends lie on opposite sides of the
/// plane and whose bones pair only with each other's, in order (at least one pair), or, without
/// pairs, whose end tails mirror as pair_chains asks: a limb cut by motion at its own places on
/// each side (crane's legs, five bones a side, only the lower two pair). Every bone of a limb
/// gets its chain's side; number[b] (1-based, 0: in no limb) is bone b's place along the limb,
/// the same for a bone and its partner (or the other side's bone its mirrored midpoint is
/// nearest, in order, between two pairs): the side with more bones between two pairs numbers
/// them, the other skips numbers, so Blender's name mirroring maps a bone onto its counterpart.
struct MirroredLimbs {
  explicit MirroredLimbs(int S) : other(S, -1), number(S, 0), length(S, 0) {}  ///< no limb
  std::vector<int> other;   ///< first bone of a limb's chain -> the other side's first bone, -1
  std::vector<int> number;  ///< bone -> its number along its limb, 0 in none
  std::vector<int> length;  ///< first bone of a limb's chain -> the numbers along the limb
};

MirroredLimbs mirrored_limbs(const Rig& rig, const Plane& plane, double diag,
                             const std::vector<std::vector<int>>& children,
                             const std::vector<int>& partner, std::vector<int>& side) {
  const int S = rig.num_bones;
  MirroredLimbs out(S);
  const auto head = [&](int s) -> Eigen::Vector3d { return rig.bone_heads.row(s).transpose(); };
  const auto tail = [&](int s) -> Eigen::Vector3d { return rig.bone_tails.row(s).transpose(); };
  const auto offset = [&](int s) { return plane.n.dot(tail(s)) - plane.d; };
  const auto mirrored_mid = [&](int a, int b) {  // a's reflected midpoint to b's midpoint
    return (reflect(0.5 * (head(a) + tail(a)), plane.n, plane.d) - 0.5 * (head(b) + tail(b))).norm();
  };
  for (int p = 0; p < S; ++p) {
    std::vector<std::vector<int>> chains;
    for (const int c : children[p]) chains.push_back(chain_from(children, c));
    const int n = static_cast<int>(chains.size());
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        const std::vector<int>& A = chains[a];
        const std::vector<int>& B = chains[b];
        if (a == b || out.other[A[0]] >= 0 || out.other[B[0]] >= 0) continue;
        if (offset(A.back()) <= kOnPlane * diag || offset(B.back()) >= -kOnPlane * diag)
          continue;  // a is the .L chain, b the .R one
        // Anchors: (i, j) with A[i] and B[j] partners, rising in both; any other pair: no limb.
        std::vector<std::pair<int, int>> anchors;
        bool limb = true;
        for (int i = 0; i < static_cast<int>(A.size()) && limb; ++i) {
          if (partner[A[i]] < 0) continue;
          const auto j = std::find(B.begin(), B.end(), partner[A[i]]) - B.begin();
          limb = j < static_cast<int>(B.size()) && side[A[i]] > 0 &&
                 (anchors.empty() || j > anchors.back().second);
          anchors.emplace_back(i, static_cast<int>(j));
        }
        for (const int y : B) limb = limb && (partner[y] < 0 || std::count(A.begin(), A.end(), partner[y]));
        if (!limb) continue;
        if (anchors.empty()) {  // no pair: the ends must mirror (as pair_chains asks)
          if (chain_end_mismatch(rig, plane, diag, A, B) >= kPairTolerance * diag) continue;
          anchors.emplace_back(static_cast<int>(A.size()) - 1, static_cast<int>(B.size()) - 1);
        }
        // Number the gaps before, between and after the anchors: the longer side's bones in
        // order, the shorter side's on the nearest of those (dynamic programming, in order).
        int next = 1;
        std::pair<int, int> from{0, 0};
        anchors.emplace_back(static_cast<int>(A.size()), static_cast<int>(B.size()));  // sentinel
        for (const auto& [ia, jb] : anchors) {
          const bool a_longer = ia - from.first >= jb - from.second;
          const std::vector<int>& Long = a_longer ? A : B;
          const std::vector<int>& Short = a_longer ? B : A;
          const int l0 = a_longer ? from.first : from.second, l1 = a_longer ? ia : jb;
          const int s0 = a_longer ? from.second : from.first, s1 = a_longer ? jb : ia;
          const int nl = l1 - l0, ns = s1 - s0;
          // cost[i][j]: least distance placing the first i short bones among the first j long.
          const double inf = std::numeric_limits<double>::infinity();
          std::vector<std::vector<double>> cost(ns + 1, std::vector<double>(nl + 1, inf));
          for (int j = 0; j <= nl; ++j) cost[0][j] = 0.0;
          for (int i = 1; i <= ns; ++i)
            for (int j = i; j <= nl; ++j)
              cost[i][j] = std::min(cost[i][j - 1], cost[i - 1][j - 1] +
                                                        mirrored_mid(Short[s0 + i - 1], Long[l0 + j - 1]));
          for (int j = 0; j < nl; ++j) out.number[Long[l0 + j]] = next + j;
          for (int i = ns, j = nl; i > 0; --j)  // walk the choices back
            if (cost[i][j] != cost[i][j - 1] || j == i) out.number[Short[s0 + --i]] = next + j - 1;
          next += nl;
          if (ia < static_cast<int>(A.size())) {
            out.number[A[ia]] = out.number[B[jb]] = next++;
            from = {ia + 1, jb + 1};
          }
        }
        out.other[A[0]] = B[0], out.other[B[0]] = A[0];
        out.length[A[0]] = out.length[B[0]] = next - 1;
        for (const int x : A) side[x] = 1;
        for (const int y : B) side[y] = -1;
      }
  }
  return out;
}

}  // namespace

std::vector<std::string> root_bone_names(const Rig& rig) {
  std::vector<std::string> out;
  for (Eigen::Index r = 0; r < rig.root_bone_children.size(); ++r)
    out.push_back(r ? "root" + std::to_string(r + 1) : "root");
  return out;
}

bool mirror_plane(const Mesh& reference, Eigen::Vector3d& normal, double& offset) {
  const std::vector<Plane> planes = mirror_planes(reference);
  if (planes.empty()) return false;
  normal = planes[0].n;
  offset = planes[0].d;
  return true;
}

std::vector<std::string> bone_names(const Mesh& reference, const Rig& rig,
                                    const BoneNameOptions& options) {
  if (options.up_axis < 0 || options.up_axis > 2)
    throw InvalidInput("up_axis must be 0, 1 or 2");
  const int S = rig.num_bones;
  if (S < 0 || rig.bone_parents.size() != S || rig.bone_heads.rows() != S ||
      rig.bone_tails.rows() != S)
    throw InvalidInput("bone_names: the rig's parents, heads and tails must have one row per bone");
  const int up = options.up_axis;
  const double diag = reference.bbox_diagonal();
  std::vector<std::vector<int>> children(S);
  for (int s = 0; s < S; ++s)
    if (rig.bone_parents(s) >= 0 && rig.bone_parents(s) < S) children[rig.bone_parents(s)].push_back(s);
  const auto head = [&](int s) -> Eigen::Vector3d { return rig.bone_heads.row(s).transpose(); };
  const auto tail = [&](int s) -> Eigen::Vector3d { return rig.bone_tails.row(s).transpose(); };

  // Mirror pairs across the symmetry plane that pairs the most bones (a slab is symmetric
  // about its middle too, which pairs none).
  std::vector<int> partner(S, -1), side(S, 0);
  int most = 0;
  Plane mirror{Eigen::Vector3d::UnitX(), 0.0, 0.0};
  if (S > 1)
    for (const Plane& plane : mirror_planes(reference)) {
      if (std::abs(plane.n(up)) > kMaxUpComponent) continue;  // no body mirrors top to bottom
      std::vector<int> p, sd;
      const int pairs = pair_bones(rig, plane, diag, p, sd);
      if (pairs > most) most = pairs, partner = std::move(p), side = std::move(sd), mirror = plane;
    }
  if (most > 0) pair_chains(rig, mirror, diag, children, partner, side);
  const MirroredLimbs limbs =
      most > 0 ? mirrored_limbs(rig, mirror, diag, children, partner, side) : MirroredLimbs(S);
  // A chain that starts a mirror pair or a mirrored limb: named as a pair (leg, arm, head).
  const auto paired = [&](int first) { return partner[first] >= 0 || limbs.other[first] >= 0; };
  std::vector<std::string> base(S);
  std::map<std::string, int> chains_of_place;  // place -> chains named so far
  const auto subtree_has_pair = [&](int s) {
    std::vector<int> stack{s};
    while (!stack.empty()) {
      const int b = stack.back();
      stack.pop_back();
      if (partner[b] >= 0) return true;
      for (const int c : children[b]) stack.push_back(c);
    }
    return false;
  };
  // Bone p is a head when a spine leaves it downwards (more down than across: the body hangs
  // below it, cheburashka's head its largest part); a pair leaving it that ends above where
  // that spine starts (ears, horns) is named after the head, not a leg. -infinity: no such spine.
  const auto head_spine_top = [&](int p) {
    double top = -std::numeric_limits<double>::infinity();
    for (const int first : children[p]) {
      if (paired(first) || !subtree_has_pair(first)) continue;
      const std::vector<int> chain = chain_from(children, first);
      const Eigen::Vector3d drop = tail(chain.back()) - head(p);
      const double down = -drop(up), across = std::sqrt(std::max(0.0, drop.squaredNorm() - drop(up) * drop(up)));
      if (down > across) top = std::max(top, head(first)(up));
    }
    return top;
  };
  const double ground = reference.positions().col(up).minCoeff();
  const double foot_top = ground + kFootHeight * (reference.positions().col(up).maxCoeff() - ground);
  // A pair leaving the last bone p of a spine that rises to its end (a neck up to the head)
  // and rising itself (more up than across, from its first head to its end) above p's end is
  // on a head too (a quadruped's ears): arms leave a chest across, hang down, or leave a spine
  // that goes down from a head (cheburashka's body).
  const auto rises_above = [&](int p, const std::vector<int>& chain) {
    const Eigen::Vector3d rise = tail(chain.back()) - head(chain[0]);
    const double across = std::sqrt(std::max(0.0, rise.squaredNorm() - rise(up) * rise(up)));
    return tail(p)(up) > head(p)(up) && rise(up) > across &&
           tail(chain.back())(up) > tail(p)(up);
  };
  // An unpaired chain that no mirror places (none, or off the plane of a symmetric body): the
  // tree and the rest pose name it (spine, leg, neck, arm) where they can, else "limb".
  const auto by_place_only = [&](int first, const std::vector<int>& chain) {
    return !paired(first) && !subtree_has_pair(first) &&
           !(most > 0 && std::abs(mirror.n.dot(tail(chain.back())) - mirror.d) < kPairTolerance * diag);
  };
  // Of the unbranched chains leaving spine end p that only their place names, the neck: the one
  // whose end is highest, if it rises (more up than across from its first head) above p's end.
  // -1: none.
  const auto neck_of = [&](int p) {
    int neck = -1;
    double highest = tail(p)(up);
    for (const int first : children[p]) {
      const std::vector<int> chain = chain_from(children, first);
      if (!by_place_only(first, chain) || !children[chain.back()].empty()) continue;
      const Eigen::Vector3d rise = tail(chain.back()) - head(first);
      const double across = std::sqrt(std::max(0.0, rise.squaredNorm() - rise(up) * rise(up)));
      if (rise(up) > across && tail(chain.back())(up) > highest)
        highest = tail(chain.back())(up), neck = first;
    }
    return neck;
  };
  // Spine ends that carry a head's pair (a quadruped's ears, rises_above): the chain on the
  // mirror plane leaving such an end is the neck (the head at its end) and those leaving other
  // spine ends are tails, whichever way the rest pose tilts them (cat-poses' raised tail).
  std::vector<char> has_ears(S, 0);
  std::function<void(int, bool)> find_ears = [&](int p, bool spine_end) {  // as name_chains
    for (const int first : children[p]) {
      const std::vector<int> chain = chain_from(children, first);
      if (spine_end && paired(first) && rises_above(p, chain)) has_ears[p] = 1;
      if (!paired(first) && subtree_has_pair(first)) find_ears(chain.back(), true);
    }
  };
  for (int s = 0; s < S; ++s)
    if (rig.bone_parents(s) < 0) find_ears(s, false);
  const bool any_ears = std::find(has_ears.begin(), has_ears.end(), 1) != has_ears.end();
  std::function<void(int, bool)> name_chains;  // names the chains leaving bone p
  name_chains = [&](int p, bool spine_end) {
    const double spine_top = head_spine_top(p);
    const int neck = spine_end ? neck_of(p) : -1;
    for (const int first : children[p]) {
      if (side[first] < 0 && paired(first)) continue;  // named from its .L partner
      const std::vector<int> chain = chain_from(children, first);
      const double end_up = tail(chain.back())(up), from_up = head(p)(up);
      std::string place;
      if (!paired(first) && subtree_has_pair(first))
        place = "spine";
      else if (paired(first) && std::isfinite(spine_top) && end_up > spine_top)
        place = "head";  // on a head, above the body: not a limb (the issue names no ear)
      else if (paired(first) && spine_end && rises_above(p, chain))
        place = "head";
      else if (paired(first))
        place = end_up < from_up && end_up < foot_top ? "leg" : "arm";
      else if (most > 0 && std::abs(mirror.n.dot(tail(chain.back())) - mirror.d) <
                               kPairTolerance * diag)
        place = any_ears ? (spine_end && has_ears[p] ? "neck" : "tail")
                         : (end_up > from_up ? "neck" : "tail");  // on the plane of a symmetric body
      else if (!children[chain.back()].empty())
        place = "spine";  // its end branches: the body goes on
      else if (end_up < from_up && end_up < foot_top)
        place = "leg";  // down to the ground
      else if (first == neck)
        place = "neck";  // the head at its end
      else if (spine_end)
        place = "arm";  // the spine's other chains
      else
        place = "limb";  // nothing tells a tail from an arm or a neck
      const int group = chains_of_place[place]++;
      const std::string stem = group ? place + std::to_string(group + 1) : place;
      const int L = static_cast<int>(chain.size());
      if (limbs.other[first] >= 0) {  // both sides, numbered along the limb
        const int length = limbs.length[first];
        for (const int b : {first, limbs.other[first]})
          for (const int x : chain_from(children, b))
            base[x] = length == 1 ? stem : stem + "_" + std::to_string(limbs.number[x]);
        continue;  // a limb is no spine
      }
      for (int i = 0; i < L; ++i) {
        std::string name = L == 1 ? stem : stem + "_" + std::to_string(i + 1);
        if (place == "neck" && i == L - 1) name = group ? "head" + std::to_string(group + 1) : "head";
        base[chain[i]] = name;
      }
      // The partner chain (same shape, other side) takes the same names.
      std::vector<int> other = chain;
      bool mirrored = true;
      for (int& b : other) {
        b = partner[b];
        if (b < 0) mirrored = false;
      }
      if (partner[first] >= 0)
        for (std::size_t i = 0; i < chain.size(); ++i)
          if (mirrored || i == 0) base[partner[chain[i]] >= 0 ? partner[chain[i]] : chain[i]] = base[chain[i]];
      if (place == "spine") name_chains(chain.back(), true);
    }
  };
  // Under a non-deforming root bone (named "root"), a tree's root bone is the body it carries.
  const std::string root_name = rig.root_bone_children.size() > 0 ? "body" : "root";
  int roots = 0;
  for (int s = 0; s < S; ++s)
    if (rig.bone_parents(s) < 0) {
      base[s] = roots++ ? root_name + std::to_string(roots) : root_name;
      name_chains(s, false);
    }
  // Everything else (after a branch inside a limb, neck or tail): numbered.
  for (int s = 0; s < S; ++s)
    if (base[s].empty()) base[s] = "bone_" + std::to_string(s);
  // A pair shares its name (the .L bone's); .R takes it whatever it got above.
  for (int s = 0; s < S; ++s)
    if (side[s] > 0 && partner[s] >= 0) base[partner[s]] = base[s];
  const auto full = [&](int s) {
    return base[s] + (side[s] > 0 ? ".L" : side[s] < 0 ? ".R" : "");
  };
  std::map<std::string, int> count;
  for (int s = 0; s < S; ++s) ++count[full(s)];
  // Duplicates get the bone's index (a pair: its lower index, so the two still match).
  std::vector<std::string> out(S);
  for (int s = 0; s < S; ++s) {
    const int key = partner[s] >= 0 ? std::min(s, partner[s]) : s;
    const std::string suffix = side[s] > 0 ? ".L" : side[s] < 0 ? ".R" : "";
    out[s] = count[full(s)] > 1 ? base[s] + "-" + std::to_string(key) + suffix : full(s);
  }
  return out;
}

}  // namespace meshseg
