#pragma once
/// \file adaboost.h
/// \brief The boundary-edge function H (thesis 4.3.1, SPEC 3): discrete AdaBoost (Freund &
/// Schapire 1997, "A decision-theoretic generalization of on-line learning and an application
/// to boosting") over decision stumps on the 33 edge features.
///
/// Training examples carry a soft label: example i is a positive with weight p_i and a negative
/// with weight 1 - p_i (p = edge_boundary_probability(), ground_truth.h). AdaBoost keeps one
/// weight for each of the two parts, so all human segmentations are used without duplicating
/// rows (SPEC 3). With p in {0, 1} this is exactly textbook discrete AdaBoost.
///
/// A stump votes h(x) = +polarity when x[feature] > threshold, else -polarity; +1 means
/// "boundary". H(x) = sum_t alpha_t h_t(x) / sum_t alpha_t lies in [-1, 1], positive for a
/// boundary edge (thesis 4.3.2: boundary where H > 0; H = 0 counts as non-boundary).
///
/// Each round finds the stump of least weighted error exactly, over every feature and every
/// threshold halfway between two consecutive distinct values of that feature: every feature
/// column is argsorted once, and each round sweeps it with a cumulative weighted sum. Ties go
/// to the lowest feature index, then the lowest threshold, then polarity +1, so training is
/// deterministic (bitwise the same on any number of threads).

#include "meshseg/mesh.h"

#include <vector>

namespace meshseg {

struct AdaBoostOptions {
  /// Boosting rounds T (thesis 4.3.1: "a finite number of iterations t = 1..T"; the thesis
  /// gives no value). Chosen by 6-fold cross-validation on the 114 shared Princeton models
  /// (bench/run_learning_cv.py: train on 5 models per category, test on the sixth): mean
  /// 1 - Rand Index of the segmentations 15.95% at T = 10, 15.74% at 25, 15.28% at 50, 16.5% at
  /// 100, 17.0% at 200. The edge-level error keeps falling slowly past 50 (0.208 at 50, 0.203 at
  /// 200) but the segmentations get worse: more rounds sharpen H into patchier regions. With the
  /// automatic level of segmentation.h (level_thresholds, 6 levels) T = 50 stays best:
  /// 12.36% at 25, 11.40% at 50, 11.99% at 100; with the loops added from other levels too:
  /// 11.05% at 25, 10.16% at 50, 10.81% at 100.
  int rounds = 50;
  /// Scale the initial weights so that the positive mass equals the negative mass (SPEC 3:
  /// "balance the classes' initial weights"). Boundary edges are a few percent of all edges;
  /// without balancing, "nothing is a boundary" would already be a near-perfect classifier.
  bool balance_classes = true;
  /// A stump's weighted error is clamped into [min_error, 1 - min_error] before
  /// alpha = 0.5 ln((1 - err) / err) (Freund & Schapire 1997), so that a perfect stump gets a
  /// large but finite vote. A stump with error <= min_error also ends training: it classifies
  /// every example correctly, reweighting leaves the distribution unchanged, and every further
  /// round would pick it again.
  double min_error = 1e-10;
};

/// One decision stump: h(x) = +polarity if x[feature] > threshold, else -polarity.
struct Stump {
  int feature = 0;         ///< column of the feature matrix
  double threshold = 0.0;  ///< halfway between two consecutive distinct training values
  int polarity = 1;        ///< +1: boundary above the threshold; -1: boundary at or below it
  double alpha = 0.0;      ///< vote weight, 0.5 ln((1 - err) / err) > 0
};

/// The learned boundary-edge function: stumps in the order they were chosen.
struct BoostedStumps {
  std::vector<Stump> stumps;
  int num_features = 0;  ///< columns the model expects (kNumEdgeFeatures for edge features)
};

/// What happened in one boosting round.
struct AdaBoostRound {
  /// Weighted error of this round's stump under the round's example weights (epsilon_t).
  double stump_error = 0.0;
  /// Weighted 0/1 training error of the combined classifier of rounds 1..t, under the initial
  /// (normalised, possibly balanced) weights: what weighted_training_error() returns.
  double training_error = 0.0;
  /// Weighted exponential loss sum_i w_i exp(-y_i F_t(x_i)) of the unnormalised combination
  /// F_t under the initial weights = prod_s Z_s. It never increases and bounds training_error
  /// from above (Freund & Schapire 1997, theorem 6).
  double exponential_loss = 1.0;
};

struct AdaBoostTraining {
  BoostedStumps model;
  /// One entry per stump of model. Fewer than options.rounds when training stopped early
  /// (a perfect stump, or no stump better than chance).
  std::vector<AdaBoostRound> rounds;
  double sort_seconds = 0.0;   ///< wall-clock time of the per-feature argsort
  double boost_seconds = 0.0;  ///< wall-clock time of the boosting rounds
};

/// \brief Train the boundary-edge function with discrete AdaBoost over decision stumps.
/// Multi-threaded (TBB) over feature columns; the result does not depend on the thread count.
/// \param X #N by D training features, one row per example (edge). Taken by Ref so that a
///   numpy array or a large training matrix is not copied.
/// \param p #N weight of each example's positive part, in [0, 1]; 1 - p is its negative part.
/// \throw InvalidInput if X is empty, p.size() != X.rows(), some p is NaN or outside [0, 1],
///   some X entry is NaN or infinite, the positive or the negative mass is 0, every feature
///   column is constant (no stump can split), options.rounds < 1, options.min_error is not in
///   (0, 0.5), or N >= 2^31.
/// \throw ComputationError if no stump does better than chance in the first round (e.g.
///   every p is 0.5), so there is nothing to learn.
AdaBoostTraining train_adaboost(const Eigen::Ref<const MatrixXdRow>& X,
                                const Eigen::Ref<const VectorXd>& p,
                                const AdaBoostOptions& options = {});

/// \brief H(x) for every row of X: sum_t alpha_t h_t(x) / sum_t alpha_t, in [-1, 1], positive
/// for a boundary. Multi-threaded over rows; each row sums its stumps in model order, so the
/// result is deterministic.
/// \param X #M by model.num_features.
/// \return #M values of H.
/// \throw InvalidInput if X.cols() != model.num_features, X has a NaN or infinite entry, or the
///   model is malformed (no stumps, a feature index out of range, a polarity other than +-1, a
///   non-finite threshold, or an alpha that is not finite and > 0).
VectorXd evaluate(const BoostedStumps& model, const Eigen::Ref<const MatrixXdRow>& X);

/// \brief Weighted 0/1 error of the combined classifier (boundary iff H > 0) on examples
/// (X, p), under the same initial weights train_adaboost uses: positive part p_i, negative part
/// 1 - p_i, normalised to total 1, balanced per class when balance_classes is set. On the
/// training set it equals the last AdaBoostRound::training_error.
/// \return the error, in [0, 1].
/// \throw InvalidInput as evaluate(), and for a bad p as train_adaboost().
double weighted_training_error(const BoostedStumps& model, const Eigen::Ref<const MatrixXdRow>& X,
                               const Eigen::Ref<const VectorXd>& p, bool balance_classes = true);

/// \brief The model of the first `rounds` stumps (what training with fewer rounds would have
/// given, since AdaBoost is greedy), for choosing T by cross-validation without retraining.
/// \throw InvalidInput if rounds < 1 or rounds > model.stumps.size().
BoostedStumps truncated(const BoostedStumps& model, int rounds);

}  // namespace meshseg
