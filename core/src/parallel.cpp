#include "mnav/core/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

namespace mnav {

// Workers wait for a generation counter. A call without a grain hands every
// worker one fixed contiguous chunk, so the partition depends only on
// (n, size()); a call with a grain hands out ranges fixed by (n, grain) to
// whichever thread asks, and returns as soon as they are done, without
// waiting for a worker the machine has not yet woken (Impl::join).
//
// A simulation step calls parallel_for a few times, each for tens of
// microseconds of work, and waking a thread blocked on a condition variable
// costs about as much (a futex system call on each side, more under a
// hypervisor). So a worker that finished spins for a while on the counter
// before it blocks, and the caller spins on the pending count before it
// blocks; only then do they use the condition variables. The spin is
// bounded in time (kSpin), so an idle pool sleeps, and it yields the core
// now and then, so an oversubscribed machine keeps making progress. The
// results do not depend on any of this: only the partition decides them.
namespace {

constexpr auto kSpin = std::chrono::microseconds(200);

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

// Spins until done() or kSpin has passed; true when done() held.
template <class Done>
bool spin_until(Done&& done) {
  const auto t0 = std::chrono::steady_clock::now();
  for (unsigned k = 1;; ++k) {
    if (done()) return true;
    cpu_relax();
    if ((k & 63) == 0) {
      if (std::chrono::steady_clock::now() - t0 > kSpin) return false;
      if ((k & 1023) == 0) std::this_thread::yield();
    }
  }
}

}  // namespace

struct ThreadPool::Impl {
  // The state of the current call, published in one word so that a worker
  // decides from one load whether it may touch the call's parameters:
  // bits 63..32 the call's generation (its low 32 bits), bit 31 "the caller
  // closed it", bit 30 "every worker must run its fixed chunk" (no grain),
  // bits 29..0 how many workers are inside a call with a grain.
  static constexpr std::uint64_t kClosed = 1ull << 31, kFixed = 1ull << 30, kInside = kFixed - 1;
  static std::uint64_t gen_bits(std::uint64_t gen) { return (gen & 0xffffffffull) << 32; }

  std::vector<std::thread> workers;
  std::mutex m;
  std::condition_variable cv_start, cv_done;
  std::atomic<std::uint64_t> generation{0};
  std::atomic<std::uint64_t> entry{0};
  std::atomic<std::size_t> pending{0};   // fixed chunks: the workers not yet done
  std::atomic<bool> stop{false};
  // Written by the caller before it publishes `entry` (release), read by the
  // workers only after they were let in by it (acquire).
  const std::function<void(std::size_t, std::size_t)>* fn = nullptr;
  std::size_t n = 0;
  std::size_t grain = 0;                    // 0: one fixed chunk per thread
  std::size_t ranges = 0;                   // with a grain: how many
  std::atomic<std::size_t> next_range{0};   // the next range to hand out
  std::atomic<std::size_t> done_ranges{0};  // ranges finished (or skipped after an error)
  std::atomic<bool> failed{false};
  std::exception_ptr error;  // guarded by m

  void keep_error() {
    failed.store(true, std::memory_order_relaxed);
    std::lock_guard<std::mutex> lk(m);
    if (!error) error = std::current_exception();
  }

  // Takes ranges until none is left; after an exception the rest are
  // counted without being run, so the caller still sees them all done.
  void run_ranges() {
    for (;;) {
      const std::size_t k = next_range.fetch_add(1, std::memory_order_relaxed);
      if (k >= ranges) return;
      if (!failed.load(std::memory_order_relaxed)) {
        try {
          (*fn)(k * grain, std::min(n, (k + 1) * grain));
        } catch (...) {
          keep_error();
        }
      }
      done_ranges.fetch_add(1, std::memory_order_acq_rel);
    }
  }

  void run_fixed(std::size_t worker) {
    const std::size_t t = workers.size() + 1;
    const std::size_t begin = n * worker / t, end = n * (worker + 1) / t;
    if (begin >= end) return;
    try {
      (*fn)(begin, end);
    } catch (...) {
      keep_error();
    }
  }

  void signal_done() {
    // Under the lock, so a caller between its check and its wait cannot
    // miss it.
    std::lock_guard<std::mutex> lk(m);
    cv_done.notify_one();
  }

  // A worker that saw generation `seen`. A call with a grain does not wait
  // for workers that have not come in: once its ranges are done the caller
  // closes it, and a worker that arrives later finds it closed and leaves
  // its parameters (by then perhaps the next call's) alone.
  void join(std::uint64_t seen, std::size_t k) {
    std::uint64_t e = entry.load(std::memory_order_acquire);
    for (;;) {
      if ((e & ~(kClosed | kFixed | kInside)) != gen_bits(seen)) return;  // a later call: the loop sees it
      if (e & kFixed) {
        run_fixed(k);
        if (pending.fetch_sub(1, std::memory_order_acq_rel) == 1) signal_done();
        return;
      }
      if (e & kClosed) return;
      if (entry.compare_exchange_weak(e, e + 1, std::memory_order_acq_rel, std::memory_order_acquire)) break;
    }
    run_ranges();
    if ((entry.fetch_sub(1, std::memory_order_acq_rel) & kInside) == 1) signal_done();
  }

  void work(std::size_t k) {
    std::uint64_t seen = 0;
    const auto news = [&] {
      return stop.load(std::memory_order_acquire) || generation.load(std::memory_order_acquire) != seen;
    };
    for (;;) {
      if (!spin_until(news)) {
        std::unique_lock<std::mutex> lk(m);
        cv_start.wait(lk, news);
      }
      if (stop.load(std::memory_order_acquire)) return;
      seen = generation.load(std::memory_order_acquire);
      join(seen, k);
    }
  }

  // Publishes a call and wakes the workers.
  void start(std::uint64_t flags) {
    const std::uint64_t gen = generation.load(std::memory_order_relaxed) + 1;
    entry.store(gen_bits(gen) | flags, std::memory_order_release);
    {
      // Under the lock, so a worker between its check and its wait cannot
      // miss it.
      std::lock_guard<std::mutex> lk(m);
      generation.store(gen, std::memory_order_release);
    }
    cv_start.notify_all();
  }

  template <class Done>
  void wait_for(Done&& done) {
    if (!spin_until(done)) {
      std::unique_lock<std::mutex> lk(m);
      cv_done.wait(lk, done);
    }
  }
};

ThreadPool::ThreadPool(std::size_t threads) : impl_(std::make_unique<Impl>()) {
  if (threads < 1) threads = 1;
  for (std::size_t k = 1; k < threads; ++k) impl_->workers.emplace_back([this, k] { impl_->work(k); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lk(impl_->m);
    impl_->stop.store(true, std::memory_order_release);
  }
  impl_->cv_start.notify_all();
  for (auto& w : impl_->workers) w.join();
}

std::size_t ThreadPool::size() const { return impl_->workers.size() + 1; }

void ThreadPool::parallel_for(std::size_t n, const std::function<void(std::size_t, std::size_t)>& fn) {
  parallel_for(n, 0, fn);
}

void ThreadPool::parallel_for(std::size_t n, std::size_t grain,
                              const std::function<void(std::size_t, std::size_t)>& fn) {
  if (n == 0) return;
  Impl& p = *impl_;
  if (p.workers.empty() || n == 1 || (grain > 0 && grain >= n)) {
    if (grain == 0 || grain >= n) {
      fn(0, n);
    } else {
      for (std::size_t b = 0; b < n; b += grain) fn(b, std::min(n, b + grain));
    }
    return;
  }
  // No worker is inside a call now: the last one was closed (or all its
  // fixed chunks were done) before it returned.
  p.fn = &fn;
  p.n = n;
  p.grain = grain;
  p.error = nullptr;
  p.failed.store(false, std::memory_order_relaxed);
  if (grain == 0) {
    p.pending.store(p.workers.size(), std::memory_order_relaxed);
    p.start(Impl::kFixed);
    p.run_fixed(0);
    p.wait_for([&] { return p.pending.load(std::memory_order_acquire) == 0; });
  } else {
    p.ranges = (n + grain - 1) / grain;
    p.next_range.store(0, std::memory_order_relaxed);
    p.done_ranges.store(0, std::memory_order_relaxed);
    p.start(0);
    p.run_ranges();
    // Every range done and no worker inside: close the call, so that a
    // worker still on its way cannot come in.
    for (;;) {
      p.wait_for([&] {
        return p.done_ranges.load(std::memory_order_acquire) == p.ranges &&
               (p.entry.load(std::memory_order_acquire) & Impl::kInside) == 0;
      });
      std::uint64_t e = p.entry.load(std::memory_order_acquire);
      if ((e & Impl::kInside) == 0 &&
          p.entry.compare_exchange_strong(e, e | Impl::kClosed, std::memory_order_acq_rel))
        break;
    }
  }
  if (p.error) std::rethrow_exception(std::exchange(p.error, nullptr));
}

bool run_with_deadline(std::function<void()> f, double seconds, std::exception_ptr& error) {
  struct State {
    std::mutex m;
    std::condition_variable cv;
    bool done = false;
    std::exception_ptr error;
  };
  auto st = std::make_shared<State>();
  std::thread([st, f = std::move(f)] {
    std::exception_ptr e;
    try {
      f();
    } catch (...) {
      e = std::current_exception();
    }
    // Handed over, not shared: the caller ends the exception's life, so it is
    // never freed on this thread while the caller reads it (ThreadSanitizer
    // cannot see exception_ptr's reference count, which lives in libstdc++).
    std::lock_guard<std::mutex> lk(st->m);
    st->error = std::move(e);
    st->done = true;
    st->cv.notify_all();
  }).detach();
  std::unique_lock<std::mutex> lk(st->m);
  if (!st->cv.wait_for(lk, std::chrono::duration<double>(seconds), [&] { return st->done; })) return false;
  error = std::move(st->error);
  return true;
}

double deadline_scale() {
#ifdef MNAV_SANITIZED
  return MNAV_SANITIZED;  // 10 under ThreadSanitizer, 3 under AddressSanitizer
#else
  return 1.0;
#endif
}

}  // namespace mnav
