// A small fixed-size worker pool with static (or, on request, dynamic)
// partitioning. Work items write
// only their own output slots, so results are identical at any thread count.
#pragma once

#include <cstddef>
#include <exception>
#include <functional>
#include <memory>

#include "mnav/core/export.hpp"

namespace mnav {

class MNAV_CORE_API ThreadPool {
 public:
  /// `threads` >= 1 workers including the calling thread.
  explicit ThreadPool(std::size_t threads = 1);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  std::size_t size() const;

  /// Calls fn(begin, end) on disjoint contiguous ranges covering [0, n) and
  /// returns when all are done. The first exception thrown is rethrown here.
  void parallel_for(std::size_t n, const std::function<void(std::size_t, std::size_t)>& fn);
  /// The same, with the ranges [k * grain, (k + 1) * grain) (the last one
  /// shorter) handed out one at a time to whichever thread is free, so a
  /// thread the machine slows down takes fewer of them. The ranges depend
  /// on (n, grain) alone, never on the thread count; which thread runs a
  /// range does not, so `fn` must give the same results on any thread.
  /// grain 0 is the call above.
  void parallel_for(std::size_t n, std::size_t grain, const std::function<void(std::size_t, std::size_t)>& fn);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Runs `f` on a thread of its own and waits at most `seconds` for it.
/// True when it finished (its exceptions are caught and passed back in
/// `error`); false when it did not, and then the thread is left running
/// detached, so `f` must own everything it touches (e.g. through a
/// shared_ptr). For third-party code that may never return (yaml-cpp 0.7
/// loops on some malformed inputs): the caller reports the input as bad.
MNAV_CORE_API bool run_with_deadline(std::function<void()> f, double seconds, std::exception_ptr& error);
/// What deadlines against runaway input are multiplied by: 1, or in a
/// sanitized build (MNAV_SANITIZE) its slowdown: 10 (thread), 3 (address).
MNAV_CORE_API double deadline_scale();

}  // namespace mnav
