#include "distributed.hpp"

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "mnav/core/error.hpp"

#if MNAV_HAVE_MPI
// The C API only (Open MPI's mpi.h would pull in its deprecated C++ bindings).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace mnav::app::dist {

namespace {

World g_world;
bool g_started = false;
int g_failed_rank = -1;
bool g_collectives_ended = false;
bool g_abort_on_failure = false;

long env_count(const char* v) {
  if (const char* s = std::getenv(v)) {
    char* end = nullptr;
    const long n = std::strtol(s, &end, 10);
    if (end != s && *end == '\0' && n > 0) return n;
  }
  return 0;
}

// The number of processes the launcher started, from its environment (0:
// not under a launcher): mpirun's, or Slurm's srun with PMIx (which names
// the rank, PMIX_RANK, and leaves the count to the step's task count).
long launched_size() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE"})
    if (const long n = env_count(v)) return n;
  if (std::getenv("PMIX_RANK"))
    for (const char* v : {"SLURM_STEP_NUM_TASKS", "SLURM_NTASKS"})
      if (const long n = env_count(v)) return n;
  return 0;
}

}  // namespace

void init(int& argc, char**& argv) {
  const long n = launched_size();
  if (n <= 1) return;
#if MNAV_HAVE_MPI
  int provided = 0;
  // Only the main thread calls MPI (the episode threads never do).
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  g_started = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_world.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_world.size);
  // An MPI error returns (and is reported as one line) instead of aborting
  // the job with the library's own message.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
#else
  (void)argc;
  (void)argv;
  throw Error("", "mpirun", "started as one of " + std::to_string(n) +
                                " processes, but this mnav was built without MPI (install libopenmpi-dev and "
                                "rebuild: ./dev setup)");
#endif
}

void finalize() noexcept {
#if MNAV_HAVE_MPI
  if (g_started) {
    MPI_Finalize();
    g_started = false;
  }
#endif
}

const World& world() { return g_world; }

#if MNAV_HAVE_MPI
namespace {
void check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char msg[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(rc, msg, &len);
  throw Error("", "mpi", std::string(what) + " failed: " + std::string(msg, static_cast<std::size_t>(len)));
}
}  // namespace
#endif

bool any_failed(bool failed) {
  g_failed_rank = failed ? g_world.rank : -1;
  if (g_world.size == 1) return failed;
#if MNAV_HAVE_MPI
  int mine = failed ? g_world.rank : INT_MAX, lowest = INT_MAX;
  check(MPI_Allreduce(&mine, &lowest, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD), "MPI_Allreduce");
  g_failed_rank = lowest == INT_MAX ? -1 : lowest;
  return lowest != INT_MAX;
#else
  return failed;
#endif
}

int failed_rank() { return g_failed_rank; }

void end_collectives() noexcept { g_collectives_ended = true; }
void abort_on_failure() noexcept { g_abort_on_failure = true; }

void fail() noexcept {
  if (g_world.size == 1 || g_collectives_ended) return;
#if MNAV_HAVE_MPI
  if (g_abort_on_failure) MPI_Abort(MPI_COMM_WORLD, 2);
#endif
  try {
    any_failed(true);
  } catch (...) {
  }
}

std::vector<std::string> gather(const std::string& mine) {
  if (g_world.size == 1) return {mine};
#if MNAV_HAVE_MPI
  const int n = g_world.size;
  const long long len = static_cast<long long>(mine.size());
  std::vector<long long> lens(static_cast<std::size_t>(n));
  check(MPI_Gather(&len, 1, MPI_LONG_LONG, lens.data(), 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD), "MPI_Gather");
  std::vector<std::string> out;
  // Large results go in pieces below INT_MAX bytes (MPI counts are int).
  constexpr long long kChunk = 1LL << 30;
  if (g_world.rank == 0) {
    out.resize(static_cast<std::size_t>(n));
    out[0] = mine;
    for (int r = 1; r < n; ++r) {
      std::string& s = out[static_cast<std::size_t>(r)];
      s.resize(static_cast<std::size_t>(lens[static_cast<std::size_t>(r)]));
      for (long long at = 0; at < lens[static_cast<std::size_t>(r)]; at += kChunk) {
        const int part = static_cast<int>(std::min(kChunk, lens[static_cast<std::size_t>(r)] - at));
        check(MPI_Recv(s.data() + at, part, MPI_CHAR, r, 7, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
      }
    }
  } else {
    for (long long at = 0; at < len; at += kChunk) {
      const int part = static_cast<int>(std::min(kChunk, len - at));
      check(MPI_Send(mine.data() + at, part, MPI_CHAR, 0, 7, MPI_COMM_WORLD), "MPI_Send");
    }
  }
  return out;
#else
  return {mine};
#endif
}

#if MNAV_HAVE_MPI
namespace {
// Reduced at rank 0 (in rank order), then broadcast: every rank gets rank
// 0's bits. In pieces below INT_MAX elements (MPI counts are int).
template <typename T>
void sum_at_root_then_broadcast(T* data, std::size_t n, MPI_Datatype type) {
  constexpr std::size_t kPiece = std::size_t{1} << 28;
  std::vector<T> out(g_world.rank == 0 ? n : 0);
  for (std::size_t at = 0; at < n; at += kPiece) {
    const int part = static_cast<int>(std::min(kPiece, n - at));
    check(MPI_Reduce(data + at, g_world.rank == 0 ? out.data() + at : nullptr, part, type, MPI_SUM, 0, MPI_COMM_WORLD),
          "MPI_Reduce");
  }
  if (g_world.rank == 0) std::copy(out.begin(), out.end(), data);
  for (std::size_t at = 0; at < n; at += kPiece) {
    const int part = static_cast<int>(std::min(kPiece, n - at));
    check(MPI_Bcast(data + at, part, type, 0, MPI_COMM_WORLD), "MPI_Bcast");
  }
}
}  // namespace
#endif

void sum(double* data, std::size_t n) {
  if (g_world.size == 1 || n == 0) return;
#if MNAV_HAVE_MPI
  sum_at_root_then_broadcast(data, n, MPI_DOUBLE);
#endif
}

void sum(float* data, std::size_t n) {
  if (g_world.size == 1 || n == 0) return;
#if MNAV_HAVE_MPI
  sum_at_root_then_broadcast(data, n, MPI_FLOAT);
#endif
}

std::vector<std::string> all_gather(const std::string& mine) {
  if (g_world.size == 1) return {mine};
#if MNAV_HAVE_MPI
  // Small strings (digests): lengths, then the bytes.
  const int n = g_world.size, len = static_cast<int>(mine.size());
  std::vector<int> lens(static_cast<std::size_t>(n)), at(static_cast<std::size_t>(n), 0);
  check(MPI_Allgather(&len, 1, MPI_INT, lens.data(), 1, MPI_INT, MPI_COMM_WORLD), "MPI_Allgather");
  int total = 0;
  for (int r = 0; r < n; ++r) at[static_cast<std::size_t>(r)] = total, total += lens[static_cast<std::size_t>(r)];
  std::string all(static_cast<std::size_t>(total), '\0');
  check(MPI_Allgatherv(mine.data(), len, MPI_CHAR, all.data(), lens.data(), at.data(), MPI_CHAR, MPI_COMM_WORLD),
        "MPI_Allgatherv");
  std::vector<std::string> out;
  for (int r = 0; r < n; ++r)
    out.push_back(all.substr(static_cast<std::size_t>(at[static_cast<std::size_t>(r)]),
                             static_cast<std::size_t>(lens[static_cast<std::size_t>(r)])));
  return out;
#else
  return {mine};
#endif
}

void Pack::u64(std::uint64_t v) {
  char b[8];
  for (int k = 0; k < 8; ++k) b[k] = static_cast<char>((v >> (8 * k)) & 0xff);
  b_.append(b, 8);
}

void Pack::f64(double v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, 8);
  u64(bits);
}

void Pack::str(const std::string& s) {
  u64(s.size());
  b_ += s;
}

void Unpack::need(std::size_t n) const {
  if (b_.size() - at_ < n) throw Error("", "mpi", "a rank's results are truncated");
}

std::uint64_t Unpack::u64() {
  need(8);
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(b_[at_ + k])) << (8 * k);
  at_ += 8;
  return v;
}

double Unpack::f64() {
  const std::uint64_t bits = u64();
  double v = 0;
  std::memcpy(&v, &bits, 8);
  return v;
}

std::string Unpack::str() {
  const std::uint64_t n = u64();
  need(n);
  std::string s = b_.substr(at_, n);
  at_ += n;
  return s;
}

void put(Pack& p, const Files& f) {
  p.u64(f.size());
  for (const auto& [path, content] : f) {
    p.str(path);
    p.str(content);
  }
}

void put(Pack& p, const Metrics& m) {
  p.u64(m.agents);
  p.u64(m.steps);
  for (double v : {m.success_rate, m.collision_rate, m.stuck_rate, m.extra_time, m.average_speed, m.makespan,
                   m.sim_time})
    p.f64(v);
}

Metrics get_metrics(Unpack& u) {
  Metrics m;
  m.agents = static_cast<std::uint32_t>(u.u64());
  m.steps = u.u64();
  for (double* v : {&m.success_rate, &m.collision_rate, &m.stuck_rate, &m.extra_time, &m.average_speed, &m.makespan,
                    &m.sim_time})
    *v = u.f64();
  return m;
}

Files get_files(Unpack& u) {
  Files f(u.u64());
  for (auto& [path, content] : f) {
    path = u.str();
    content = u.str();
  }
  return f;
}

}  // namespace mnav::app::dist
