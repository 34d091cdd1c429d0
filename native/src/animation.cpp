#include "meshseg/animation.h"

#include "meshseg/errors.h"
#include "stopwatch.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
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
/// Edges per block of the per-frame feature assembly and evaluation (1 MB of features).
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

FrameBoundaryFunctions frame_boundary_functions(const Mesh& reference,
                                                const MatrixXdRow& reference_criteria,
                                                const Eigen::Ref<const FrameMatrix>& frames,
                                                const BoostedStumps& model,
                                                const FrameBoundaryOptions& options) {
  validate_frames(frames, reference.num_vertices());
  if (kReusePoseInvariantCriteria &&
      (reference_criteria.rows() != reference.num_vertices() ||
       reference_criteria.cols() != kNumCriteria))
    throw InvalidInput("reference_criteria must be #V by 8 (the reference frame's vertex "
                       "criteria)");
  if (model.num_features != kNumEdgeFeatures)
    throw InvalidInput("the model expects " + std::to_string(model.num_features) +
                       " features, edge features have " + std::to_string(kNumEdgeFeatures));

  const int n = static_cast<int>(frames.rows()), ne = reference.num_edges();
  FrameBoundaryFunctions out;
  out.H.resize(n, ne);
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
    try {
      auto start = Clock::now();
      // The reference's topology tables and spatial orders, this frame's geometry.
      const Mesh mesh = reference.with_positions(frame_positions(frames, k));
      const MatrixXdRow criteria =
          kReusePoseInvariantCriteria
              ? vertex_criteria_posed(mesh, reference_criteria, options.features)
              : edge_features(mesh, options.features).vertex_criteria;
      // Features and H block by block: a block's features stay in cache between assembly and
      // evaluation, and the #E by 33 matrix of the frame is never held.
      double h_block_seconds = 0.0;
      MatrixXdRow block(kFeatureBlock, kNumEdgeFeatures);
      for (int begin = 0; begin < ne; begin += kFeatureBlock) {
        const int end = std::min(ne, begin + kFeatureBlock);
        assemble_edge_features(mesh, criteria, begin, end, block.topRows(end - begin));
        const auto h_start = Clock::now();
        out.H.row(k).segment(begin, end - begin) =
            evaluate(model, block.topRows(end - begin)).transpose();
        h_block_seconds += seconds_since(h_start);
      }
      const double total = seconds_since(start);
      add(feature_seconds, total - h_block_seconds);
      add(h_seconds, h_block_seconds);
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (k < failed_frame) {
        failed_frame = k;
        failure = std::current_exception();
      }
    }
  });
  if (failure) {
    try {
      std::rethrow_exception(failure);
    } catch (const InvalidInput& e) {
      throw InvalidInput("frames: frame " + std::to_string(failed_frame) +
                         " is not a valid mesh: " + e.what());
    }
  }
  out.H_max = out.H.colwise().maxCoeff().transpose();
  // Per-frame times summed over frames (CPU-like), as the stage tables report them.
  out.seconds.emplace_back("features", feature_seconds.load());
  out.seconds.emplace_back("boundary_function", h_seconds.load());
  return out;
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
