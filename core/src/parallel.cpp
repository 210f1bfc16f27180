#include "mnav/core/parallel.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace mnav {

namespace {

// How long a thread spins for the next piece of work (or for the workers to
// finish) before it sleeps on a condition variable. A simulation step hands
// out work every 0.1-1 ms with a serial phase in between (collisions,
// integration); waking a sleeping thread costs tens of microseconds on a
// loaded machine, about what one ORCA step of 250 agents costs in total.
// Spinning yields the core between checks, so an oversubscribed machine
// still runs the thread that has work.
constexpr auto kSpin = std::chrono::microseconds(500);

// Spins until done() or kSpin has passed; true when done().
template <class Done>
bool spin_until(Done&& done) {
  const auto t0 = std::chrono::steady_clock::now();
  for (unsigned k = 0;; ++k) {
    if (done()) return true;
    if ((k & 63) == 63) {
      if (std::chrono::steady_clock::now() - t0 > kSpin) return false;
      std::this_thread::yield();
    }
  }
}

}  // namespace

// Workers wait for a generation counter; each generation hands every worker
// one fixed contiguous chunk, so the partition depends only on (n, size()).
// The counters are atomics so that a spinning thread sees them change
// without the mutex; they change under the mutex, so that a thread that
// checked them under it and went to sleep is always woken.
struct ThreadPool::Impl {
  std::vector<std::thread> workers;
  std::mutex m;
  std::condition_variable cv_start, cv_done;
  std::atomic<std::uint64_t> generation{0};
  std::atomic<std::size_t> pending{0};
  std::atomic<bool> stop{false};
  const std::function<void(std::size_t, std::size_t)>* fn = nullptr;
  std::size_t n = 0;
  std::exception_ptr error;

  void run_chunk(std::size_t worker) {
    const std::size_t t = workers.size() + 1;
    const std::size_t begin = n * worker / t, end = n * (worker + 1) / t;
    if (begin >= end) return;
    try {
      (*fn)(begin, end);
    } catch (...) {
      std::lock_guard<std::mutex> lk(m);
      if (!error) error = std::current_exception();
    }
  }
};

ThreadPool::ThreadPool(std::size_t threads) : impl_(std::make_unique<Impl>()) {
  if (threads < 1) threads = 1;
  for (std::size_t k = 1; k < threads; ++k) {
    impl_->workers.emplace_back([this, k] {
      Impl& im = *impl_;
      std::uint64_t seen = 0;
      for (;;) {
        auto ready = [&] { return im.stop.load(std::memory_order_acquire) ||
                                  im.generation.load(std::memory_order_acquire) != seen; };
        if (!spin_until(ready)) {
          std::unique_lock<std::mutex> lk(im.m);
          im.cv_start.wait(lk, ready);
        }
        if (im.stop.load(std::memory_order_acquire)) return;
        seen = im.generation.load(std::memory_order_acquire);
        im.run_chunk(k);
        if (im.pending.fetch_sub(1, std::memory_order_acq_rel) == 1) {
          std::lock_guard<std::mutex> lk(im.m);
          im.cv_done.notify_one();
        }
      }
    });
  }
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
  if (n == 0) return;
  if (impl_->workers.empty() || n == 1) {
    fn(0, n);
    return;
  }
  Impl& im = *impl_;
  {
    std::lock_guard<std::mutex> lk(im.m);
    im.fn = &fn;
    im.n = n;
    im.error = nullptr;
    im.pending.store(im.workers.size(), std::memory_order_relaxed);
    im.generation.fetch_add(1, std::memory_order_release);
  }
  im.cv_start.notify_all();
  im.run_chunk(0);
  auto done = [&] { return im.pending.load(std::memory_order_acquire) == 0; };
  if (!spin_until(done)) {
    std::unique_lock<std::mutex> lk(im.m);
    im.cv_done.wait(lk, done);
  }
  std::lock_guard<std::mutex> lk(im.m);
  if (im.error) std::rethrow_exception(im.error);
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
