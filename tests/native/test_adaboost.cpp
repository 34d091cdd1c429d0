// AdaBoost over decision stumps (thesis 4.3.1, SPEC 3): exact stump search, soft labels,
// determinism, evaluation, input validation.

#include "expect_invalid.h"
#include "meshseg/adaboost.h"
#include "meshseg/errors.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

namespace {

using meshseg::AdaBoostOptions;
using meshseg::AdaBoostTraining;
using meshseg::BoostedStumps;
using meshseg::ComputationError;
using meshseg::InvalidInput;
using meshseg::MatrixXdRow;
using meshseg::Stump;
using meshseg::VectorXd;

/// splitmix64: a tiny generator whose output is fixed by its definition, so the synthetic data
/// (unlike std:: distributions) is the same with every standard library.
struct SplitMix {
  std::uint64_t state;
  explicit SplitMix(std::uint64_t seed) : state(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  int integer(int n) { return static_cast<int>(next() % static_cast<std::uint64_t>(n)); }
};

MatrixXdRow uniform_matrix(Eigen::Index rows, Eigen::Index cols, SplitMix& rng) {
  MatrixXdRow X(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < cols; ++j) X(i, j) = rng.uniform();
  return X;
}

bool stump_votes_boundary(const Stump& s, const double* x) {
  return (x[s.feature] > s.threshold) == (s.polarity > 0);
}

/// Brute force over every feature, every threshold between distinct values and both
/// polarities: least weighted error under weights (w_pos, w_neg).
double brute_force_best_error(const MatrixXdRow& X, const VectorXd& w_pos, const VectorXd& w_neg) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < X.cols(); ++j) {
    std::vector<double> values;
    for (Eigen::Index i = 0; i < X.rows(); ++i) values.push_back(X(i, j));
    std::sort(values.begin(), values.end());
    values.erase(std::unique(values.begin(), values.end()), values.end());
    for (std::size_t k = 0; k + 1 < values.size(); ++k) {
      const double thr = 0.5 * (values[k] + values[k + 1]);
      double err_up = 0.0;  // polarity +1
      for (Eigen::Index i = 0; i < X.rows(); ++i) err_up += X(i, j) > thr ? w_neg(i) : w_pos(i);
      const double total = w_pos.sum() + w_neg.sum();
      best = std::min({best, err_up, total - err_up});
    }
  }
  return best;
}

/// Weighted error of one stump under (w_pos, w_neg).
double stump_error(const Stump& s, const MatrixXdRow& X, const VectorXd& w_pos,
                   const VectorXd& w_neg) {
  double err = 0.0;
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    err += stump_votes_boundary(s, X.row(i).data()) ? w_neg(i) : w_pos(i);
  return err;
}

TEST(AdaBoost, FirstStumpFindsTheSeparatingFeature) {
  SplitMix rng(1);
  const int n = 300;
  MatrixXdRow X = uniform_matrix(n, 5, rng);
  VectorXd p(n);
  double max_negative = -1.0, min_positive = 2.0;
  for (int i = 0; i < n; ++i) {
    const bool positive = i % 3 == 0;  // a third are boundaries: balancing matters
    // Feature 2 separates perfectly: negatives in [0, 0.4), positives in [0.6, 1).
    X(i, 2) = positive ? 0.6 + 0.4 * rng.uniform() : 0.4 * rng.uniform();
    p(i) = positive ? 1.0 : 0.0;
    if (positive)
      min_positive = std::min(min_positive, X(i, 2));
    else
      max_negative = std::max(max_negative, X(i, 2));
  }
  AdaBoostOptions options;
  options.rounds = 20;
  const AdaBoostTraining trained = meshseg::train_adaboost(X, p, options);
  ASSERT_FALSE(trained.model.stumps.empty());
  const Stump& first = trained.model.stumps[0];
  EXPECT_EQ(first.feature, 2);
  EXPECT_EQ(first.polarity, 1);
  EXPECT_GT(first.threshold, max_negative);
  EXPECT_LT(first.threshold, min_positive);
  EXPECT_DOUBLE_EQ(first.threshold, 0.5 * (max_negative + min_positive));
  EXPECT_EQ(trained.rounds[0].stump_error, 0.0);
  // A perfect stump ends training: every later round would pick it again.
  EXPECT_EQ(trained.model.stumps.size(), 1u);
  EXPECT_EQ(trained.model.num_features, 5);
  EXPECT_NEAR(first.alpha, 0.5 * std::log((1 - options.min_error) / options.min_error), 1e-12);

  const VectorXd H = meshseg::evaluate(trained.model, X);
  for (int i = 0; i < n; ++i) EXPECT_EQ(H(i) > 0.0, p(i) == 1.0) << "example " << i;
  EXPECT_EQ(meshseg::weighted_training_error(trained.model, X, p), 0.0);
}

TEST(AdaBoost, IntervalNeedsSeveralStumpsAndIsLearned) {
  // Positive iff 0.3 < x < 0.7: no single threshold does it, and two stumps of different
  // weights still leave one side wrong; boosting gets there in a few more rounds.
  const int n = 1000;
  MatrixXdRow X(n, 2);
  VectorXd p(n);
  SplitMix rng(2);
  for (int i = 0; i < n; ++i) {
    const double x = (i + 0.5) / n;
    X(i, 0) = rng.uniform();  // noise first, so the signal is not simply feature 0
    X(i, 1) = x;
    p(i) = (x > 0.3 && x < 0.7) ? 1.0 : 0.0;
  }
  AdaBoostOptions options;
  options.rounds = 60;
  const AdaBoostTraining trained = meshseg::train_adaboost(X, p, options);
  ASSERT_GE(trained.rounds.size(), 3u);
  // Balanced: the best single stump (x > 0.3 or x < 0.7) misses half of the negatives.
  EXPECT_NEAR(trained.rounds[0].stump_error, 0.25, 1e-12);
  EXPECT_NEAR(trained.rounds[0].training_error, 0.25, 1e-12);
  EXPECT_GT(trained.rounds[1].training_error, 0.0);
  EXPECT_EQ(trained.rounds.back().training_error, 0.0);
  for (std::size_t t = 1; t < trained.rounds.size(); ++t) {
    // The exponential loss never increases and bounds the 0/1 error.
    EXPECT_LE(trained.rounds[t].exponential_loss, trained.rounds[t - 1].exponential_loss);
    EXPECT_LE(trained.rounds[t].training_error, trained.rounds[t].exponential_loss);
    // Each round's stump is better than chance under that round's weights.
    EXPECT_LT(trained.rounds[t].stump_error, 0.5);
  }
  const VectorXd H = meshseg::evaluate(trained.model, X);
  for (int i = 0; i < n; ++i) ASSERT_EQ(H(i) > 0.0, p(i) == 1.0) << "example " << i;
  EXPECT_DOUBLE_EQ(meshseg::weighted_training_error(trained.model, X, p),
                   trained.rounds.back().training_error);
}

TEST(AdaBoost, EveryRoundPicksTheExactlyBestStump) {
  // Integer-valued features (many equal values) and soft labels; the weights of round t are
  // rebuilt from the model of the first t - 1 stumps (w ~ w0 exp(-y F)) and the brute-force
  // minimum compared with the stump chosen.
  SplitMix rng(3);
  const int n = 120, d = 5;  // odd: columns are swept in pairs plus a lone one
  MatrixXdRow X(n, d);
  VectorXd p(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < d; ++j) X(i, j) = rng.integer(8);
    p(i) = (X(i, 0) + X(i, 1) > 7 ? 0.8 : 0.1) + 0.1 * rng.integer(2);
  }
  AdaBoostOptions options;
  options.rounds = 15;
  const AdaBoostTraining trained = meshseg::train_adaboost(X, p, options);
  ASSERT_EQ(trained.rounds.size(), 15u);

  const double P = p.sum(), Q = n - P;
  const VectorXd w0_pos = p * (0.5 / P), w0_neg = (1.0 - p.array()).matrix() * (0.5 / Q);
  VectorXd F = VectorXd::Zero(n);
  for (std::size_t t = 0; t < trained.rounds.size(); ++t) {
    VectorXd w_pos = (w0_pos.array() * (-F.array()).exp()).matrix();
    VectorXd w_neg = (w0_neg.array() * F.array().exp()).matrix();
    const double Z = w_pos.sum() + w_neg.sum();
    w_pos /= Z;
    w_neg /= Z;
    const Stump& s = trained.model.stumps[t];
    const double best = brute_force_best_error(X, w_pos, w_neg);
    EXPECT_NEAR(trained.rounds[t].stump_error, best, 1e-12) << "round " << t;
    EXPECT_NEAR(stump_error(s, X, w_pos, w_neg), best, 1e-12) << "round " << t;
    EXPECT_NEAR(s.alpha, 0.5 * std::log((1 - best) / best), 1e-9) << "round " << t;
    for (int i = 0; i < n; ++i)
      F(i) += stump_votes_boundary(s, X.row(i).data()) ? s.alpha : -s.alpha;
  }
}

TEST(AdaBoost, TiesGoToLowestFeatureThenLowestThreshold) {
  // x = 0, 1, 2, 3 with labels -, +, -, +: thresholds 0.5 and 2.5 both err on one example.
  MatrixXdRow X(4, 3);
  X << 0, 5, 0,  //
      1, 5, 1,   //
      2, 5, 2,   //
      3, 5, 3;   // column 2 duplicates column 0; column 1 is constant
  VectorXd p(4);
  p << 0, 1, 0, 1;
  AdaBoostOptions options;
  options.rounds = 1;
  options.balance_classes = false;
  const AdaBoostTraining trained = meshseg::train_adaboost(X, p, options);
  ASSERT_EQ(trained.model.stumps.size(), 1u);
  EXPECT_EQ(trained.model.stumps[0].feature, 0);
  EXPECT_EQ(trained.model.stumps[0].threshold, 0.5);
  EXPECT_EQ(trained.model.stumps[0].polarity, 1);
  EXPECT_EQ(trained.rounds[0].stump_error, 0.25);
}

TEST(AdaBoost, HalfLabelledExampleCountsHalfAsEachClass) {
  // Unbalanced, 4 examples of weight 1/4. x = 3 has p = 0.5: whichever side of a threshold it
  // falls on, half of its weight is wrong. Best: threshold 1.5, boundary above, error 1/8.
  MatrixXdRow X(4, 1);
  X << 0, 1, 2, 3;
  VectorXd p(4);
  p << 0, 0, 1, 0.5;
  AdaBoostOptions options;
  options.rounds = 1;
  options.balance_classes = false;
  const AdaBoostTraining trained = meshseg::train_adaboost(X, p, options);
  EXPECT_EQ(trained.model.stumps[0].threshold, 1.5);
  EXPECT_EQ(trained.model.stumps[0].polarity, 1);
  EXPECT_DOUBLE_EQ(trained.rounds[0].stump_error, 0.125);
}

TEST(AdaBoost, SoftLabelsEqualDuplicatedHardRows) {
  // SPEC 3: weight p as a positive and 1 - p as a negative is "all ground truths without
  // duplicating rows". Duplicate every row, once labelled 1 and once 0 where p = 0.5 (and
  // twice with its label otherwise): the same stumps must come out.
  SplitMix rng(4);
  const int n = 400;
  const MatrixXdRow X = uniform_matrix(n, 3, rng);
  VectorXd p(n);
  for (int i = 0; i < n; ++i) {
    const bool inside = X(i, 0) + 0.5 * X(i, 1) > 0.8;
    p(i) = rng.integer(4) == 0 ? 0.5 : (inside ? 1.0 : 0.0);
  }
  MatrixXdRow X2(2 * n, 3);
  VectorXd p2(2 * n);
  for (int i = 0; i < n; ++i) {
    X2.row(2 * i) = X.row(i);
    X2.row(2 * i + 1) = X.row(i);
    p2(2 * i) = p(i) == 0.5 ? 1.0 : p(i);
    p2(2 * i + 1) = p(i) == 0.5 ? 0.0 : p(i);
  }
  for (const bool balance : {true, false}) {
    AdaBoostOptions options;
    options.rounds = 25;
    options.balance_classes = balance;
    const AdaBoostTraining soft = meshseg::train_adaboost(X, p, options);
    const AdaBoostTraining hard = meshseg::train_adaboost(X2, p2, options);
    ASSERT_EQ(soft.model.stumps.size(), hard.model.stumps.size());
    for (std::size_t t = 0; t < soft.model.stumps.size(); ++t) {
      const Stump &a = soft.model.stumps[t], &b = hard.model.stumps[t];
      EXPECT_EQ(a.feature, b.feature) << "round " << t << " balance " << balance;
      EXPECT_EQ(a.threshold, b.threshold) << "round " << t;
      EXPECT_EQ(a.polarity, b.polarity) << "round " << t;
      EXPECT_NEAR(a.alpha, b.alpha, 1e-9) << "round " << t;
      EXPECT_NEAR(soft.rounds[t].training_error, hard.rounds[t].training_error, 1e-12);
    }
  }
}

TEST(AdaBoost, DeterministicAcrossRunsAndThreadCounts) {
  SplitMix rng(5);
  const int n = 100000, d = 6;  // several chunks, so the parallel sums really split
  const MatrixXdRow X = uniform_matrix(n, d, rng);
  VectorXd p(n);
  for (int i = 0; i < n; ++i)
    p(i) = std::clamp(X(i, 1) * X(i, 3) * 2.0 + 0.2 * (rng.uniform() - 0.5), 0.0, 1.0);
  AdaBoostOptions options;
  options.rounds = 30;
  const AdaBoostTraining a = meshseg::train_adaboost(X, p, options);
  const AdaBoostTraining b = meshseg::train_adaboost(X, p, options);
  AdaBoostTraining c;
  tbb::task_arena single(1);
  single.execute([&] { c = meshseg::train_adaboost(X, p, options); });
  ASSERT_EQ(a.model.stumps.size(), 30u);
  for (const AdaBoostTraining* other : {&b, static_cast<const AdaBoostTraining*>(&c)}) {
    ASSERT_EQ(other->model.stumps.size(), a.model.stumps.size());
    for (std::size_t t = 0; t < a.model.stumps.size(); ++t) {
      const Stump &x = a.model.stumps[t], &y = other->model.stumps[t];
      EXPECT_EQ(x.feature, y.feature);
      EXPECT_EQ(x.polarity, y.polarity);
      EXPECT_EQ(std::memcmp(&x.threshold, &y.threshold, sizeof(double)), 0);
      EXPECT_EQ(std::memcmp(&x.alpha, &y.alpha, sizeof(double)), 0);
      EXPECT_EQ(std::memcmp(&a.rounds[t], &other->rounds[t], sizeof(a.rounds[t])), 0);
    }
  }
  const VectorXd Ha = meshseg::evaluate(a.model, X);
  VectorXd Hc;
  single.execute([&] { Hc = meshseg::evaluate(a.model, X); });
  EXPECT_EQ(std::memcmp(Ha.data(), Hc.data(), sizeof(double) * n), 0);
  // The combined classifier learned something about the product signal.
  EXPECT_LT(a.rounds.back().training_error, 0.5 * a.rounds.front().training_error + 0.1);
}

TEST(Evaluate, HandMadeModelAndRange) {
  BoostedStumps model;
  model.num_features = 2;
  model.stumps = {Stump{0, 0.5, 1, 1.0}, Stump{1, 0.0, -1, 3.0}};
  MatrixXdRow X(4, 2);
  X << 1.0, -1.0,  // +1 + 3 -> 1
      1.0, 1.0,    // +1 - 3 -> -0.5
      0.5, 1.0,    // at the threshold counts as below: -1 - 3 -> -1
      0.0, 0.0;    // -1 + 3 -> 0.5
  const VectorXd H = meshseg::evaluate(model, X);
  EXPECT_DOUBLE_EQ(H(0), 1.0);
  EXPECT_DOUBLE_EQ(H(1), -0.5);
  EXPECT_DOUBLE_EQ(H(2), -1.0);
  EXPECT_DOUBLE_EQ(H(3), 0.5);
  EXPECT_EQ(meshseg::evaluate(model, MatrixXdRow(0, 2)).size(), 0);

  SplitMix rng(6);
  const MatrixXdRow Xr = uniform_matrix(20000, 4, rng);
  VectorXd p(20000);
  for (int i = 0; i < 20000; ++i) p(i) = Xr(i, 0) > 0.7 || Xr(i, 2) < 0.1 ? 1.0 : 0.0;
  AdaBoostOptions options;
  options.rounds = 40;
  const AdaBoostTraining trained = meshseg::train_adaboost(Xr, p, options);
  const VectorXd Hr = meshseg::evaluate(
      trained.model, uniform_matrix(50000, 4, rng) * 3.0 - MatrixXdRow::Constant(50000, 4, 1.0));
  EXPECT_LE(Hr.maxCoeff(), 1.0);
  EXPECT_GE(Hr.minCoeff(), -1.0);
  EXPECT_GT(Hr.maxCoeff(), 0.0);
  EXPECT_LT(Hr.minCoeff(), 0.0);
}

TEST(Evaluate, TruncatedIsTheModelOfFewerRounds) {
  SplitMix rng(7);
  const MatrixXdRow X = uniform_matrix(2000, 3, rng);
  VectorXd p(2000);
  for (int i = 0; i < 2000; ++i) p(i) = X(i, 0) > 0.3 && X(i, 0) < 0.6 ? 0.9 : 0.05;
  AdaBoostOptions options;
  options.rounds = 12;
  const AdaBoostTraining full = meshseg::train_adaboost(X, p, options);
  options.rounds = 5;
  const AdaBoostTraining shorter = meshseg::train_adaboost(X, p, options);
  const BoostedStumps cut = meshseg::truncated(full.model, 5);
  ASSERT_EQ(cut.stumps.size(), 5u);
  EXPECT_EQ(meshseg::evaluate(cut, X), meshseg::evaluate(shorter.model, X));
  EXPECT_DOUBLE_EQ(meshseg::weighted_training_error(cut, X, p),
                   shorter.rounds.back().training_error);
  EXPECT_THROW(meshseg::truncated(full.model, 0), InvalidInput);
  EXPECT_THROW(meshseg::truncated(full.model, 13), InvalidInput);
}

using meshseg::test::invalid_input_message;

TEST(AdaBoost, RejectsBadInput) {
  MatrixXdRow X(4, 2);
  X << 0, 1, 1, 0, 2, 1, 3, 0;
  VectorXd p(4);
  p << 0, 0, 1, 1;
  ASSERT_NO_THROW(meshseg::train_adaboost(X, p));

  auto message = [&](const MatrixXdRow& Xb, const VectorXd& pb, AdaBoostOptions o = {}) {
    return invalid_input_message([&] { meshseg::train_adaboost(Xb, pb, o); });
  };
  EXPECT_NE(message(X, p.head(3)).find("3 entries but X has 4 rows"), std::string::npos);
  EXPECT_NE(message(MatrixXdRow(0, 2), VectorXd(0)).find("no rows"), std::string::npos);
  EXPECT_NE(message(MatrixXdRow(4, 0), p).find("no columns"), std::string::npos);
  for (const double bad : {1.5, -0.1, std::numeric_limits<double>::quiet_NaN()}) {
    VectorXd pb = p;
    pb(2) = bad;
    EXPECT_NE(message(X, pb).find("p(2)"), std::string::npos) << bad;
  }
  for (const double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    MatrixXdRow Xb = X;
    Xb(3, 1) = bad;
    EXPECT_NE(message(Xb, p).find("X(3, 1)"), std::string::npos) << bad;
  }
  EXPECT_NE(message(X, VectorXd::Zero(4)).find("no positive mass"), std::string::npos);
  EXPECT_NE(message(X, VectorXd::Ones(4)).find("no negative mass"), std::string::npos);
  AdaBoostOptions zero_rounds;
  zero_rounds.rounds = 0;
  EXPECT_NE(message(X, p, zero_rounds).find("rounds"), std::string::npos);
  AdaBoostOptions bad_min_error;
  bad_min_error.min_error = 0.0;
  EXPECT_NE(message(X, p, bad_min_error).find("min_error"), std::string::npos);
  EXPECT_NE(message(MatrixXdRow::Constant(4, 2, 7.0), p).find("constant"), std::string::npos);
  // Valid, but nothing to learn: every example half boundary.
  EXPECT_THROW(meshseg::train_adaboost(X, VectorXd::Constant(4, 0.5)), ComputationError);
}

TEST(Evaluate, RejectsBadInput) {
  BoostedStumps model;
  model.num_features = 2;
  model.stumps = {Stump{1, 0.5, 1, 1.0}};
  const MatrixXdRow X = MatrixXdRow::Zero(3, 2);
  ASSERT_NO_THROW(meshseg::evaluate(model, X));
  const std::string cols =
      invalid_input_message([&] { meshseg::evaluate(model, MatrixXdRow::Zero(3, 33)); });
  EXPECT_NE(cols.find("33 feature columns but the model expects 2"), std::string::npos) << cols;
  MatrixXdRow Xnan = X;
  Xnan(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(meshseg::evaluate(model, Xnan), InvalidInput);

  auto broken = [&](auto change) {
    BoostedStumps m = model;
    change(m);
    return invalid_input_message([&] { meshseg::evaluate(m, X); });
  };
  EXPECT_NE(broken([](BoostedStumps& m) { m.stumps.clear(); }).find("no stumps"),
            std::string::npos);
  EXPECT_NE(broken([](BoostedStumps& m) { m.stumps[0].feature = 2; }).find("feature 2"),
            std::string::npos);
  EXPECT_NE(broken([](BoostedStumps& m) { m.stumps[0].polarity = 0; }).find("polarity"),
            std::string::npos);
  EXPECT_NE(broken([](BoostedStumps& m) { m.stumps[0].alpha = 0.0; }).find("alpha"),
            std::string::npos);
  EXPECT_NE(broken([](BoostedStumps& m) { m.stumps[0].threshold = NAN; }).find("threshold"),
            std::string::npos);

  VectorXd p(3);
  p << 0, 1, 2;
  EXPECT_NE(
      invalid_input_message([&] { meshseg::weighted_training_error(model, X, p); }).find("p(2)"),
      std::string::npos);
}

/// Not a pass/fail test: run with --gtest_also_run_disabled_tests to print the training time
/// of the real training set's size (114 Princeton meshes x ~15k edges ~ 2M examples x 33).
TEST(AdaBoost, DISABLED_TrainingTime2Mx33x50Rounds) {
  const Eigen::Index n = 2000000, d = 33;
  SplitMix rng(8);
  const auto t0 = std::chrono::steady_clock::now();
  const MatrixXdRow X = uniform_matrix(n, d, rng);
  VectorXd p(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    // About 5% boundaries, a soft function of a few features, like real edge data.
    const double s = X(i, 32) * 0.6 + X(i, 7) * 0.3 + 0.1 * rng.uniform();
    p(i) = s > 0.85 ? 1.0 : (s > 0.8 ? 0.5 : 0.0);
  }
  const auto t1 = std::chrono::steady_clock::now();
  AdaBoostOptions options;
  options.rounds = 50;
  // Process CPU time too: on a shared machine wall time also counts other processes' turns.
  const std::clock_t cpu1 = std::clock();
  const AdaBoostTraining trained = meshseg::train_adaboost(X, p, options);
  const std::clock_t cpu2 = std::clock();
  const auto t2 = std::chrono::steady_clock::now();
  const VectorXd H = meshseg::evaluate(trained.model, X);
  const auto t3 = std::chrono::steady_clock::now();
  auto secs = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
  std::cout << "[timing] " << n << " x " << d << ", " << trained.model.stumps.size() << " rounds, "
            << tbb::this_task_arena::max_concurrency() << " threads\n"
            << "[timing]   data generation     " << secs(t0, t1) << " s\n"
            << "[timing]   train_adaboost      " << secs(t1, t2) << " s (sort "
            << trained.sort_seconds << " s, boosting " << trained.boost_seconds
            << " s = " << trained.boost_seconds / trained.model.stumps.size() << " s/round), CPU "
            << double(cpu2 - cpu1) / CLOCKS_PER_SEC << " s\n"
            << "[timing]   evaluate            " << secs(t2, t3) << " s\n"
            << "[timing]   training error      " << trained.rounds.back().training_error << "\n";
  EXPECT_EQ(H.size(), n);
}

}  // namespace
