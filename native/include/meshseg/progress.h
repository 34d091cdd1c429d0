#pragma once
/// \file progress.h
/// \brief Progress and cancellation of long native work (edge_features, segment). The caller
/// owns a Progress, hands a pointer to the work (nullptr: neither reported nor cancellable) and
/// may read state() or call cancel() from any other thread while the work runs: no callback
/// into the caller, so a Python caller needs no GIL in the native threads. The work checks the
/// flag between work units (a chunk of faces, a region, a contour), so it stops well within a
/// second, and throws Cancelled, returning nothing.

#include <atomic>
#include <cstdint>
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace meshseg {

/// Thrown by work whose Progress was cancelled. Every result under construction is dropped
/// (RAII); nothing outside the call was modified.
struct Cancelled : std::runtime_error {
  Cancelled() : std::runtime_error("cancelled") {}
};

/// Shared between the thread that runs the work (and its TBB workers) and the threads that
/// watch it. All members are thread-safe.
class Progress {
 public:
  /// Ask the work to stop: its next check() throws Cancelled. Stays set.
  void cancel() noexcept { cancelled_.store(true, std::memory_order_relaxed); }

  bool cancelled() const noexcept { return cancelled_.load(std::memory_order_relaxed); }

  /// Throws Cancelled once cancel() was called (one relaxed atomic load otherwise).
  void check() const {
    if (cancelled()) throw Cancelled();
  }

  /// A new stage of `total` work units (at least 1); its fraction starts at 0. (No check():
  /// the work validates its input first, so bad input is reported as such.)
  void begin_stage(std::string_view stage, std::int64_t total) {
    std::lock_guard<std::mutex> lock(mutex_);
    stage_.assign(stage);
    total_.store(total > 0 ? total : 1, std::memory_order_relaxed);
    done_.store(0, std::memory_order_relaxed);
  }

  /// `units` more units of the current stage are done. Then check().
  void advance(std::int64_t units = 1) {
    done_.fetch_add(units, std::memory_order_relaxed);
    check();
  }

  /// The current stage ("" before the first) and the fraction of its units done, in [0, 1].
  std::pair<std::string, double> state() const {
    std::lock_guard<std::mutex> lock(mutex_);
    const double done = static_cast<double>(done_.load(std::memory_order_relaxed));
    const double total = static_cast<double>(total_.load(std::memory_order_relaxed));
    return {stage_, done >= total ? 1.0 : done / total};
  }

 private:
  std::atomic<bool> cancelled_{false};
  std::atomic<std::int64_t> done_{0}, total_{1};
  mutable std::mutex mutex_;  // guards stage_ (and a consistent stage / fraction pair)
  std::string stage_;
};

/// progress->check() when there is a progress.
inline void check_cancelled(const Progress* progress) {
  if (progress) progress->check();
}

/// progress->begin_stage(...) when there is a progress.
inline void begin_stage(Progress* progress, std::string_view stage, std::int64_t total) {
  if (progress) progress->begin_stage(stage, total);
}

/// progress->advance(units) when there is a progress.
inline void advance_stage(Progress* progress, std::int64_t units = 1) {
  if (progress) progress->advance(units);
}

}  // namespace meshseg
