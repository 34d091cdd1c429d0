#include "meshseg/adaboost.h"

#include "meshseg/errors.h"
#include "stopwatch.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <sstream>
#include <utility>

namespace meshseg {
namespace {

using Index = Eigen::Index;
using detail::Clock;

// The sorted index of a feature column stores the example index in the low 31 bits and, in the
// top bit, whether the next position holds a strictly larger value (a run of equal values ends
// here, so a threshold may sit between the two). Keeping the flag in the index avoids reading
// the feature values during the sweep, which would be a second random access per position.
constexpr std::uint32_t kRunEnd = 0x80000000u;
constexpr std::uint32_t kExampleMask = 0x7fffffffu;

// Sums over examples are taken over fixed chunks, each summed in order, and the chunk sums
// added in order: the result is the same whatever the number of threads or the scheduling.
constexpr Index kChunk = Index(1) << 15;

// A best stump error within this of 0.5 is "no better than chance" (the weights sum to 1, so
// rounding noise in the cumulative sums is far smaller); boosting stops there.
constexpr double kChanceTolerance = 1e-12;

/// Sums K quantities over [0, n): `partial(begin, end)` returns the K sums over one chunk.
template <int K, typename Partial>
std::array<double, K> deterministic_sums(Index n, const Partial& partial) {
  const Index chunks = (n + kChunk - 1) / kChunk;
  std::vector<std::array<double, K>> parts(static_cast<std::size_t>(chunks));
  tbb::parallel_for(
      tbb::blocked_range<Index>(0, chunks, 1), [&](const tbb::blocked_range<Index>& r) {
        for (Index c = r.begin(); c != r.end(); ++c)
          parts[static_cast<std::size_t>(c)] = partial(c * kChunk, std::min(n, (c + 1) * kChunk));
      });
  std::array<double, K> total{};
  for (const auto& part : parts)
    for (int k = 0; k < K; ++k) total[k] += part[k];
  return total;
}

void validate_features(const Eigen::Ref<const MatrixXdRow>& X) {
  if (X.rows() == 0) throw InvalidInput("X has no rows (no examples)");
  if (X.cols() == 0) throw InvalidInput("X has no columns (no features)");
  if (X.allFinite()) return;
  for (Index i = 0; i < X.rows(); ++i)
    for (Index j = 0; j < X.cols(); ++j)
      if (!std::isfinite(X(i, j))) {
        std::ostringstream s;
        s << "X(" << i << ", " << j << ") is not finite (" << X(i, j) << ")";
        throw InvalidInput(s.str());
      }
}

/// Initial weights of each example's positive part (p_i) and negative part (1 - p_i),
/// normalised to total 1, each class scaled to total 1/2 when balancing (SPEC 3).
void initial_weights(const Eigen::Ref<const VectorXd>& p, Index num_rows, bool balance_classes,
                     VectorXd& w_pos, VectorXd& w_neg) {
  if (p.size() != num_rows) {
    std::ostringstream s;
    s << "p has " << p.size() << " entries but X has " << num_rows
      << " rows (one weight per example is required)";
    throw InvalidInput(s.str());
  }
  for (Index i = 0; i < p.size(); ++i)
    if (!(p(i) >= 0.0 && p(i) <= 1.0)) {  // also catches NaN
      std::ostringstream s;
      s << "p(" << i << ") = " << p(i) << " is not a probability in [0, 1]";
      throw InvalidInput(s.str());
    }
  const auto mass = deterministic_sums<2>(p.size(), [&](Index b, Index e) {
    std::array<double, 2> m{};
    for (Index i = b; i < e; ++i) {
      m[0] += p(i);
      m[1] += 1.0 - p(i);
    }
    return m;
  });
  if (!(mass[0] > 0.0))
    throw InvalidInput("no positive mass: every p is 0, so there is no boundary to learn");
  if (!(mass[1] > 0.0))
    throw InvalidInput("no negative mass: every p is 1, so there is no non-boundary to learn");
  const double n = static_cast<double>(num_rows);
  const double scale_pos = balance_classes ? 0.5 / mass[0] : 1.0 / n;
  const double scale_neg = balance_classes ? 0.5 / mass[1] : 1.0 / n;
  w_pos = p * scale_pos;
  w_neg = (1.0 - p.array()).matrix() * scale_neg;
}

/// Mass of example i that the combination F misclassifies (boundary iff F > 0). One function
/// for training and for weighted_training_error, so both give the same bits.
inline double misclassified_mass(double w_pos, double w_neg, double F) {
  return F > 0.0 ? w_neg : w_pos;
}

void validate_model(const BoostedStumps& model) {
  if (model.stumps.empty()) throw InvalidInput("the boosted-stump model has no stumps");
  if (model.num_features < 1) {
    std::ostringstream s;
    s << "the boosted-stump model has num_features = " << model.num_features;
    throw InvalidInput(s.str());
  }
  for (std::size_t t = 0; t < model.stumps.size(); ++t) {
    const Stump& st = model.stumps[t];
    std::ostringstream s;
    s << "stump " << t << " of the model ";
    if (st.feature < 0 || st.feature >= model.num_features)
      s << "uses feature " << st.feature << ", outside [0, " << model.num_features << ")";
    else if (st.polarity != 1 && st.polarity != -1)
      s << "has polarity " << st.polarity << " (must be +1 or -1)";
    else if (!std::isfinite(st.threshold))
      s << "has a non-finite threshold (" << st.threshold << ")";
    else if (!(std::isfinite(st.alpha) && st.alpha > 0.0))
      s << "has alpha " << st.alpha << " (must be finite and > 0)";
    else
      continue;
    throw InvalidInput(s.str());
  }
}

/// F(x) = sum_t alpha_t h_t(x) per row, stumps added in model order.
VectorXd combined_votes(const BoostedStumps& model, const Eigen::Ref<const MatrixXdRow>& X) {
  validate_model(model);
  if (X.cols() != model.num_features) {
    std::ostringstream s;
    s << "X has " << X.cols() << " feature columns but the model expects " << model.num_features;
    throw InvalidInput(s.str());
  }
  if (X.rows() > 0) validate_features(X);
  VectorXd F(X.rows());
  tbb::parallel_for(
      tbb::blocked_range<Index>(0, X.rows(), 4096), [&](const tbb::blocked_range<Index>& r) {
        for (Index i = r.begin(); i != r.end(); ++i) {
          double f = 0.0;
          for (const Stump& st : model.stumps)
            f += X(i, st.feature) > st.threshold ? st.polarity * st.alpha : -st.polarity * st.alpha;
          F(i) = f;
        }
      });
  return F;
}

/// A threshold t with a <= t < b for a < b: halfway when the halfway point is representable
/// strictly below b, else a itself (x > a splits the same way). Halving first cannot overflow.
double threshold_between(double a, double b) {
  const double t = a / 2.0 + b / 2.0;
  return (t >= a && t < b) ? t : a;
}

/// The feature columns argsorted once for all rounds: column j occupies
/// order[j * N .. (j + 1) * N), ascending by (value, example index).
struct SortedColumns {
  std::unique_ptr<std::uint32_t[]> order;
  std::vector<char> splittable;  ///< column has at least two distinct values
};

/// Order-preserving map of a finite double onto uint64: flip every bit of a negative number,
/// only the sign bit of a positive one. -0.0 is mapped as +0.0 so that equal values get equal
/// keys (then "keys differ" is exactly "values differ").
std::uint64_t sort_key(double x) {
  if (x == 0.0) x = 0.0;
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return (bits >> 63) ? ~bits : bits | (std::uint64_t(1) << 63);
}

/// Argsort of column j by (value, example index), written with run-end flags into `out`.
/// LSD radix sort on the 64-bit keys, 16 bits per pass: stable, so equal values stay in index
/// order. Measured at N = 2M: ~0.1 s per column against ~0.3 s for std::sort of (value, index)
/// pairs; 8- and 11-bit digits were slower here (their histogram pass was). Passes in
/// which every key has the same digit (common: a feature's values share sign and most of the
/// exponent) are skipped.
/// Per-thread buffers of the radix sort, allocated once per thread rather than per column and
/// left uninitialised: zero-filling and first-touching 48 MB for each of 33 columns took longer
/// than the sort itself (measured at N = 2M).
struct SortScratch {
  static constexpr int kBits = 16, kBuckets = 1 << kBits, kPasses = 64 / kBits;
  Index size = 0;
  std::unique_ptr<std::uint64_t[]> keys, keys_tmp;
  std::unique_ptr<std::uint32_t[]> index, index_tmp;
  // Counts fit in 32 bits (N < 2^31 is checked at entry) and keep the 4 tables in 1 MB.
  std::vector<std::uint32_t> count = std::vector<std::uint32_t>(kPasses * kBuckets);

  void reserve(Index n) {
    if (size >= n) return;
    keys.reset(new std::uint64_t[n]);
    keys_tmp.reset(new std::uint64_t[n]);
    index.reset(new std::uint32_t[n]);
    index_tmp.reset(new std::uint32_t[n]);
    size = n;
  }
};

/// Argsort of column j by (value, example index), written with run-end flags into `out`.
/// LSD radix sort on the 64-bit keys, 16 bits per pass: stable, so equal values stay in index
/// order. Measured at N = 2M: ~0.1 s per column against ~0.3 s for std::sort of (value, index)
/// pairs; 8- and 11-bit digits were slower here (their histogram pass was). Passes in
/// which every key has the same digit (common: a feature's values share sign and most of the
/// exponent) are skipped.
void argsort_column(const Eigen::Ref<const MatrixXdRow>& X, Index j, SortScratch& scratch,
                    std::uint32_t* out, bool& splittable) {
  constexpr int kBits = SortScratch::kBits, kBuckets = SortScratch::kBuckets;
  constexpr int kPasses = SortScratch::kPasses;
  const Index n = X.rows();
  scratch.reserve(n);
  std::uint64_t* keys = scratch.keys.get();
  std::uint64_t* keys_tmp = scratch.keys_tmp.get();
  std::uint32_t* index = scratch.index.get();
  std::uint32_t* index_tmp = scratch.index_tmp.get();
  std::fill(scratch.count.begin(), scratch.count.end(), 0u);
  std::uint32_t* count = scratch.count.data();
  for (Index i = 0; i < n; ++i) {
    const std::uint64_t key = sort_key(X(i, j));
    keys[i] = key;
    index[i] = static_cast<std::uint32_t>(i);
    for (int pass = 0; pass < kPasses; ++pass)
      ++count[pass * kBuckets + ((key >> (pass * kBits)) & (kBuckets - 1))];
  }
  for (int pass = 0; pass < kPasses; ++pass) {
    const int shift = pass * kBits;
    std::uint32_t* c = count + pass * kBuckets;
    if (c[(keys[0] >> shift) & (kBuckets - 1)] == static_cast<std::uint32_t>(n)) continue;
    std::uint32_t start = 0;
    for (int bucket = 0; bucket < kBuckets; ++bucket) {
      const std::uint32_t size = c[bucket];
      c[bucket] = start;
      start += size;
    }
    for (Index i = 0; i < n; ++i) {
      const std::uint32_t dest = c[(keys[i] >> shift) & (kBuckets - 1)]++;
      keys_tmp[dest] = keys[i];
      index_tmp[dest] = index[i];
    }
    std::swap(keys, keys_tmp);
    std::swap(index, index_tmp);
  }
  splittable = false;
  for (Index k = 0; k < n; ++k) {
    const bool run_end = k + 1 < n && keys[k] != keys[k + 1];
    out[k] = index[k] | (run_end ? kRunEnd : 0u);
    splittable |= run_end;
  }
}

SortedColumns sort_columns(const Eigen::Ref<const MatrixXdRow>& X) {
  const Index n = X.rows();
  const Index d = X.cols();
  SortedColumns sorted;
  // Not value-initialised: every entry is written by argsort_column.
  sorted.order.reset(new std::uint32_t[static_cast<std::size_t>(n * d)]);
  sorted.splittable.assign(static_cast<std::size_t>(d), 0);
  tbb::enumerable_thread_specific<SortScratch> scratch;
  tbb::parallel_for(tbb::blocked_range<Index>(0, d, 1), [&](const tbb::blocked_range<Index>& r) {
    SortScratch& local = scratch.local();
    for (Index j = r.begin(); j != r.end(); ++j) {
      bool splittable = false;
      argsort_column(X, j, local, sorted.order.get() + j * n, splittable);
      sorted.splittable[j] = splittable;
    }
  });
  return sorted;
}

/// Extremes of the cumulative sum c(k) = sum over sorted positions 0..k of d, over the
/// positions k that end a run (where a threshold can sit); the first position wins ties, which
/// is the lowest threshold.
struct ColumnSweep {
  double c_min = std::numeric_limits<double>::infinity();
  double c_max = -std::numeric_limits<double>::infinity();
  Index k_min = -1, k_max = -1;
};

/// How many positions ahead the sweep prefetches the weight it will need. The weights are
/// gathered in a random order from an array of N doubles (16 MB for the real training set),
/// so without prefetching the sweep waits on memory at nearly every position; 64 positions
/// cover the memory latency (measured: about 3x faster at N = 2M).
constexpr Index kPrefetchDistance = 64;

inline void prefetch(const void* address) {
#if defined(__GNUC__) || defined(__clang__)
  __builtin_prefetch(address);
#else
  (void)address;
#endif
}

/// Sweeps K columns in one loop. Each column's cumulative sum is a serial chain of additions;
/// interleaving K independent chains lets the CPU overlap them (measured at N = 2M: 1.0 ns per
/// position and column for K = 2 against 1.7 ns one column at a time). Every column's result
/// is exactly what a sweep of that column alone gives.
template <int K>
void sweep_columns(const std::uint32_t* const* orders, const double* d, Index n, ColumnSweep* out) {
  std::array<ColumnSweep, K> s;
  std::array<double, K> c{};
  auto step = [&](int col, Index k) {
    const std::uint32_t e = orders[col][k];
    c[col] += d[e & kExampleMask];
    if (e & kRunEnd) {
      if (c[col] < s[col].c_min) {
        s[col].c_min = c[col];
        s[col].k_min = k;
      }
      if (c[col] > s[col].c_max) {
        s[col].c_max = c[col];
        s[col].k_max = k;
      }
    }
  };
  // The last position never ends a run, so it is left out.
  const Index last = n - 1;
  const Index prefetched = std::max<Index>(0, last - kPrefetchDistance);
  Index k = 0;
  for (; k < prefetched; ++k)
    for (int col = 0; col < K; ++col) {
      prefetch(d + (orders[col][k + kPrefetchDistance] & kExampleMask));
      step(col, k);
    }
  for (; k < last; ++k)
    for (int col = 0; col < K; ++col) step(col, k);
  for (int col = 0; col < K; ++col) out[col] = s[col];
}

struct Candidate {
  double error = std::numeric_limits<double>::infinity();
  int feature = -1;
  Index position = -1;  ///< last sorted position at or below the threshold
  int polarity = 1;
};

}  // namespace

AdaBoostTraining train_adaboost(const Eigen::Ref<const MatrixXdRow>& X,
                                const Eigen::Ref<const VectorXd>& p,
                                const AdaBoostOptions& options) {
  if (options.rounds < 1) {
    std::ostringstream s;
    s << "AdaBoostOptions::rounds must be >= 1, got " << options.rounds;
    throw InvalidInput(s.str());
  }
  if (!(options.min_error > 0.0 && options.min_error < 0.5)) {
    std::ostringstream s;
    s << "AdaBoostOptions::min_error must be in (0, 0.5), got " << options.min_error;
    throw InvalidInput(s.str());
  }
  validate_features(X);
  const Index n = X.rows();
  const int num_features = static_cast<int>(X.cols());
  if (n > static_cast<Index>(kExampleMask)) {
    std::ostringstream s;
    s << "too many examples (" << n << "): at most " << kExampleMask << " are supported";
    throw InvalidInput(s.str());
  }
  VectorXd w0_pos, w0_neg;
  initial_weights(p, n, options.balance_classes, w0_pos, w0_neg);

  AdaBoostTraining result;
  result.model.num_features = num_features;

  const auto t_sort = Clock::now();
  const SortedColumns sorted = sort_columns(X);
  const auto t_boost = Clock::now();
  result.sort_seconds = std::chrono::duration<double>(t_boost - t_sort).count();
  if (std::none_of(sorted.splittable.begin(), sorted.splittable.end(), [](char c) { return c; }))
    throw InvalidInput("every feature column of X is constant: no stump can split the examples");

  // Current weights of each example's positive and negative part (sum 1), their difference
  // (all a sweep needs), the unnormalised vote F, and which side of this round's stump each
  // example falls on.
  VectorXd w_pos = w0_pos, w_neg = w0_neg;
  VectorXd diff = w_pos - w_neg;
  VectorXd F = VectorXd::Zero(n);
  std::vector<std::uint8_t> above(static_cast<std::size_t>(n));
  std::vector<ColumnSweep> sweeps(static_cast<std::size_t>(num_features));
  // Splittable columns in pairs swept together (see sweep_columns); -1 marks a lone column.
  std::vector<std::pair<int, int>> sweep_groups;
  {
    std::vector<int> columns;
    for (int j = 0; j < num_features; ++j)
      if (sorted.splittable[j]) columns.push_back(j);
    for (std::size_t i = 0; i < columns.size(); i += 2)
      sweep_groups.emplace_back(columns[i], i + 1 < columns.size() ? columns[i + 1] : -1);
  }
  double exponential_loss = 1.0;

  for (int t = 0; t < options.rounds; ++t) {
    const auto mass = deterministic_sums<2>(n, [&](Index b, Index e) {
      return std::array<double, 2>{w_pos.segment(b, e - b).sum(), w_neg.segment(b, e - b).sum()};
    });
    const double W_pos = mass[0], W_neg = mass[1];

    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, sweep_groups.size(), 1),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t g = r.begin(); g != r.end(); ++g) {
                          const int j0 = sweep_groups[g].first, j1 = sweep_groups[g].second;
                          const std::uint32_t* orders[2] = {
                              sorted.order.get() + j0 * n,
                              sorted.order.get() + std::max(j1, 0) * n};
                          if (j1 < 0) {
                            sweep_columns<1>(orders, diff.data(), n, &sweeps[j0]);
                          } else {
                            ColumnSweep pair[2];
                            sweep_columns<2>(orders, diff.data(), n, pair);
                            sweeps[j0] = pair[0];
                            sweeps[j1] = pair[1];
                          }
                        }
                      });

    // With c = sum over x <= threshold of (w_pos - w_neg):
    //   polarity +1 (boundary above) errs on positives below and negatives above:
    //     W_neg + c;  polarity -1 errs on the rest: W_pos - c.
    // Serial reduction in feature order: ties go to the lowest feature index.
    Candidate best;
    for (int j = 0; j < num_features; ++j) {
      if (!sorted.splittable[j]) continue;
      const ColumnSweep& s = sweeps[j];
      Candidate c{W_neg + s.c_min, j, s.k_min, 1};
      const double err_neg = W_pos - s.c_max;
      if (err_neg < c.error || (err_neg == c.error && s.k_max < s.k_min))
        c = Candidate{err_neg, j, s.k_max, -1};
      if (c.error < best.error) best = c;
    }

    const double err = std::max(0.0, best.error);
    if (!(err < 0.5 - kChanceTolerance)) {
      if (t == 0)
        throw ComputationError(
            "no decision stump does better than chance on the training data (weighted error "
            "0.5), so there is nothing to learn: are the labels p all 0.5?");
      break;  // later rounds would not change H
    }
    const double clamped = std::clamp(err, options.min_error, 1.0 - options.min_error);
    const double alpha = 0.5 * std::log((1.0 - clamped) / clamped);

    const std::uint32_t* order = sorted.order.get() + static_cast<Index>(best.feature) * n;
    const double a = X(order[best.position] & kExampleMask, best.feature);
    const double b = X(order[best.position + 1] & kExampleMask, best.feature);
    Stump stump{best.feature, threshold_between(a, b), best.polarity, alpha};

    // Sorted positions after best.position hold exactly the examples with x > threshold.
    tbb::parallel_for(tbb::blocked_range<Index>(0, n, kChunk),
                      [&](const tbb::blocked_range<Index>& r) {
                        for (Index k = r.begin(); k != r.end(); ++k)
                          above[order[k] & kExampleMask] = k > best.position;
                      });

    // Reweight: a part the stump gets right is multiplied by exp(-alpha), a part it gets
    // wrong by exp(alpha); then normalise by Z (Freund & Schapire 1997).
    const double shrink = std::exp(-alpha), grow = std::exp(alpha);
    const auto sums = deterministic_sums<2>(n, [&](Index b0, Index e0) {
      std::array<double, 2> s{};  // Z, misclassified initial mass of the combination
      for (Index i = b0; i < e0; ++i) {
        const bool says_boundary = (above[i] != 0) == (stump.polarity > 0);
        F(i) += says_boundary ? alpha : -alpha;
        w_pos(i) *= says_boundary ? shrink : grow;
        w_neg(i) *= says_boundary ? grow : shrink;
        s[0] += w_pos(i) + w_neg(i);
        s[1] += misclassified_mass(w0_pos(i), w0_neg(i), F(i));
      }
      return s;
    });
    const double Z = sums[0];
    const double inv_Z = 1.0 / Z;
    tbb::parallel_for(tbb::blocked_range<Index>(0, n, kChunk),
                      [&](const tbb::blocked_range<Index>& r) {
                        for (Index i = r.begin(); i != r.end(); ++i) {
                          w_pos(i) *= inv_Z;
                          w_neg(i) *= inv_Z;
                          diff(i) = w_pos(i) - w_neg(i);
                        }
                      });
    exponential_loss *= Z;

    result.model.stumps.push_back(stump);
    result.rounds.push_back(AdaBoostRound{err, sums[1], exponential_loss});
    if (err <= options.min_error) break;  // perfect stump: every later round would repeat it
  }
  result.boost_seconds = detail::seconds_since(t_boost);
  return result;
}

VectorXd evaluate(const BoostedStumps& model, const Eigen::Ref<const MatrixXdRow>& X) {
  VectorXd F = combined_votes(model, X);
  double alpha_sum = 0.0;
  for (const Stump& st : model.stumps) alpha_sum += st.alpha;
  return F / alpha_sum;
}

double weighted_training_error(const BoostedStumps& model, const Eigen::Ref<const MatrixXdRow>& X,
                               const Eigen::Ref<const VectorXd>& p, bool balance_classes) {
  const VectorXd F = combined_votes(model, X);
  if (X.rows() == 0) throw InvalidInput("X has no rows (no examples)");
  VectorXd w_pos, w_neg;
  initial_weights(p, X.rows(), balance_classes, w_pos, w_neg);
  return deterministic_sums<1>(X.rows(), [&](Index b, Index e) {
    std::array<double, 1> s{};
    for (Index i = b; i < e; ++i) s[0] += misclassified_mass(w_pos(i), w_neg(i), F(i));
    return s;
  })[0];
}

BoostedStumps truncated(const BoostedStumps& model, int rounds) {
  if (rounds < 1 || static_cast<std::size_t>(rounds) > model.stumps.size()) {
    std::ostringstream s;
    s << "cannot truncate a model of " << model.stumps.size() << " stumps to " << rounds
      << " rounds";
    throw InvalidInput(s.str());
  }
  BoostedStumps out;
  out.num_features = model.num_features;
  out.stumps.assign(model.stumps.begin(), model.stumps.begin() + rounds);
  return out;
}

}  // namespace meshseg
