#include "mnav/core/parallel.hpp"

#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace mnav {

// Workers wait for a generation counter; each generation hands every worker
// one fixed contiguous chunk, so the partition depends only on (n, size()).
struct ThreadPool::Impl {
  std::vector<std::thread> workers;
  std::mutex m;
  std::condition_variable cv_start, cv_done;
  std::uint64_t generation = 0;
  std::size_t pending = 0;
  bool stop = false;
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
      std::uint64_t seen = 0;
      for (;;) {
        {
          std::unique_lock<std::mutex> lk(impl_->m);
          impl_->cv_start.wait(lk, [&] { return impl_->stop || impl_->generation != seen; });
          if (impl_->stop) return;
          seen = impl_->generation;
        }
        impl_->run_chunk(k);
        std::lock_guard<std::mutex> lk(impl_->m);
        if (--impl_->pending == 0) impl_->cv_done.notify_one();
      }
    });
  }
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lk(impl_->m);
    impl_->stop = true;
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
  {
    std::lock_guard<std::mutex> lk(impl_->m);
    impl_->fn = &fn;
    impl_->n = n;
    impl_->error = nullptr;
    impl_->pending = impl_->workers.size();
    ++impl_->generation;
  }
  impl_->cv_start.notify_all();
  impl_->run_chunk(0);
  std::unique_lock<std::mutex> lk(impl_->m);
  impl_->cv_done.wait(lk, [&] { return impl_->pending == 0; });
  if (impl_->error) std::rethrow_exception(impl_->error);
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
