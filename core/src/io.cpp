#include "mnav/core/io.hpp"

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <mutex>
#include <set>
#include <thread>

#include "mnav/core/error.hpp"

namespace mnav {

namespace {

std::string temp_path_for(const std::string& path) {
  // Same directory, so rename() is atomic; pid + counter keep it unique
  // (bench writes from several threads).
  static std::atomic<std::uint64_t> counter{0};
  return path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(++counter);
}

// Writes content to a new file `tmp`; on any failure removes it and throws
// naming `path`.
void write_temp(const std::string& tmp, const std::string& path, const std::string& content) {
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(path, "", "cannot write output file");
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  out.close();  // the last buffer reaches the disk here: a full disk fails now
  if (out.fail()) {
    std::remove(tmp.c_str());
    throw Error(path, "", "write failed (disk full or file-size limit?)");
  }
}

struct Registry {
  std::mutex m;
  std::set<std::string> files;
  std::set<int> children;
  std::vector<std::string> dirs;  // in the order made
};
std::atomic<bool>& signal_taken() {
  static std::atomic<bool> taken{false};
  return taken;
}

Registry& registry() {
  static Registry* r = new Registry;  // never destroyed: used until _exit
  return *r;
}

// Held through an OutputFiles::commit, and taken for good by the signal
// thread before it cleans up: a set of outputs is renamed into place whole
// or not at all, never cut between two renames.
std::mutex& commit_mutex() {
  static std::mutex* m = new std::mutex;  // never destroyed: may be held at _exit
  return *m;
}

// run_now(), and how many temporary files it removed.
std::size_t clean_up() noexcept {
  auto& r = registry();
  std::lock_guard<std::mutex> lock(r.m);
  for (int pid : r.children) {
    ::kill(pid, SIGKILL);
    while (::waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
    }
  }
  r.children.clear();
  std::size_t removed = 0;
  for (const auto& f : r.files) removed += ::unlink(f.c_str()) == 0;
  r.files.clear();
  for (auto it = r.dirs.rbegin(); it != r.dirs.rend(); ++it) ::rmdir(it->c_str());  // only if empty
  r.dirs.clear();
  return removed;
}

}  // namespace

namespace cleanup {

void add_file(const std::string& path) {
  auto& r = registry();
  std::lock_guard<std::mutex> lock(r.m);
  r.files.insert(path);
}

void remove_file(const std::string& path) {
  auto& r = registry();
  std::lock_guard<std::mutex> lock(r.m);
  r.files.erase(path);
}

void add_dir(const std::string& path) {
  auto& r = registry();
  std::lock_guard<std::mutex> lock(r.m);
  r.dirs.push_back(path);
}

void remove_dir(const std::string& path) {
  auto& r = registry();
  std::lock_guard<std::mutex> lock(r.m);
  for (auto it = r.dirs.rbegin(); it != r.dirs.rend(); ++it)
    if (*it == path) {
      r.dirs.erase(std::next(it).base());
      break;
    }
}

void add_child(int pid) {
  auto& r = registry();
  std::lock_guard<std::mutex> lock(r.m);
  r.children.insert(pid);
}

void remove_child(int pid) {
  auto& r = registry();
  std::lock_guard<std::mutex> lock(r.m);
  r.children.erase(pid);
}

void run_now() noexcept { clean_up(); }

void handle_termination_signals(const char* program) {
  static const char* name = program;
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([set] {
    int sig = 0;
    while (sigwait(&set, &sig) != 0) {
    }
    signal_taken().store(true);  // first: an error the signal causes yields to it
    commit_mutex().lock();       // a commit under way finishes first; none starts after
    const std::size_t removed = clean_up();
    // What the run printed so far, unless another thread holds stdout (a
    // write blocked on a full pipe must not keep the process from ending).
    if (ftrylockfile(stdout) == 0) {
      fflush_unlocked(stdout);
      funlockfile(stdout);
    }
    // Files renamed into place before the signal are complete (a commit is
    // whole); what was still being written is gone.
    std::fprintf(stderr, "%s: stopped by %s; %s\n", name,
                 sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "SIGHUP",
                 removed > 0 ? "its temporary files were removed" : "no output was left half-written");
    std::fflush(stderr);
    ::_exit(128 + sig);
  }).detach();
}

void yield_to_signal() noexcept {
  if (!signal_taken().load()) return;
  for (;;) ::pause();
}

void abort_run(const std::string& line, int status) noexcept {
  yield_to_signal();
  // As the signal thread: a commit under way finishes first (a thread that
  // aborts while committing holds no commit: commit() calls nothing that aborts).
  commit_mutex().lock();
  std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
  std::fflush(stdout);
  run_now();
  ::_exit(status);
}

}  // namespace cleanup

OutputFiles::~OutputFiles() { discard(); }

void OutputFiles::discard() noexcept {
  for (const auto& [target, tmp] : staged_) {
    std::remove(tmp.c_str());
    cleanup::remove_file(tmp);
  }
  staged_.clear();
  std::error_code ec;
  for (auto it = made_dirs_.rbegin(); it != made_dirs_.rend(); ++it) {
    if (std::filesystem::is_empty(*it, ec)) std::filesystem::remove(*it, ec);
    cleanup::remove_dir(*it);
  }
  made_dirs_.clear();
}

void OutputFiles::make_dir(const std::string& dir, const std::string& field) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw Error(dir, field, "exists and is not a directory");
  // Remember each level made here, outermost first.
  std::vector<std::string> missing;
  for (fs::path p = fs::path(dir).lexically_normal(); !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
    missing.push_back(p.string());
    if (p == p.parent_path()) break;
  }
  fs::create_directories(dir, ec);
  if (ec) {
    // The outer levels may have been made before an inner one failed.
    std::error_code rm;
    for (const auto& m : missing)
      if (fs::is_directory(m, rm) && fs::is_empty(m, rm)) fs::remove(m, rm);
    throw Error(dir, field, "cannot create directory: " + ec.message());
  }
  made_dirs_.insert(made_dirs_.end(), missing.rbegin(), missing.rend());
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) cleanup::add_dir(*it);
}

void OutputFiles::add(const std::string& path, const std::string& content) {
  const std::string tmp = temp_path_for(path);
  cleanup::add_file(tmp);  // before it exists: a signal while writing removes it too
  try {
    write_temp(tmp, path, content);
  } catch (...) {
    cleanup::remove_file(tmp);
    discard();
    throw;
  }
  staged_.emplace_back(path, tmp);
}

void OutputFiles::adopt(const std::string& path, const std::string& tmp) {
  cleanup::add_file(tmp);
  staged_.emplace_back(path, tmp);
}

void OutputFiles::commit() {
  namespace fs = std::filesystem;
  std::lock_guard<std::mutex> whole(commit_mutex());
  std::error_code ec;
  for (const auto& [target, tmp] : staged_)
    if (fs::exists(target, ec) && fs::is_directory(target, ec)) {
      const std::string t = target;
      discard();
      throw Error(t, "", "a directory of this name is in the way of the output file");
    }
  for (std::size_t k = 0; k < staged_.size(); ++k) {
    fs::rename(staged_[k].second, staged_[k].first, ec);
    if (!ec) cleanup::remove_file(staged_[k].second);
    if (ec) {
      const std::string t = staged_[k].first, why = ec.message();
      staged_.erase(staged_.begin(), staged_.begin() + static_cast<std::ptrdiff_t>(k));
      discard();
      throw Error(t, "", "cannot rename temporary file into place: " + why);
    }
  }
  staged_.clear();
  for (const auto& d : made_dirs_) cleanup::remove_dir(d);
  made_dirs_.clear();
}

void write_file_atomic(const std::string& path, const std::string& content) {
  OutputFiles f;
  f.add(path, content);
  f.commit();
}

const char* const kTrajectoryCsvHeader = "t,agent,x,y,theta,v,w,status\n";

void append_trajectory_rows(std::string& out, double t, std::size_t n, const float* x, const float* y,
                            const float* theta, const float* v, const float* w, const AgentStatus* status) {
  char line[192];
  for (std::size_t i = 0; i < n; ++i) {
    const int len = std::snprintf(line, sizeof line, "%.4f,%zu,%.6g,%.6g,%.6g,%.6g,%.6g,%s\n", t, i, x[i], y[i],
                                  theta[i], v[i], w[i], to_string(status[i]));
    out.append(line, static_cast<std::size_t>(len));
  }
}

std::string trajectory_csv(const Trajectory& tr) {
  std::string s = kTrajectoryCsvHeader;
  s.reserve(s.size() + tr.x.size() * 56);
  const std::size_t n = tr.agents;
  for (std::size_t k = 0; k < tr.samples(); ++k) {
    const std::size_t j = k * n;
    append_trajectory_rows(s, tr.t[k], n, tr.x.data() + j, tr.y.data() + j, tr.theta.data() + j, tr.v.data() + j,
                           tr.w.data() + j, tr.status.data() + j);
  }
  return s;
}

}  // namespace mnav
