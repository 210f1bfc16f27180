// Scale: the time per step, the load time and the peak memory of large
// circles, for the learned policies and for holonomic ORCA, at 1 and 2
// threads, and RVO2 beside them when its driver has been built
// (../shared/reference/build.sh). BENCHMARKS.md, "Scale".
//
//   build/bin/bench_scale                                   # every row, 100 steps, 3 repeats
//   build/bin/bench_scale --rows orca:10000,orca:100000 --rvo2 /tmp/rvo2-ref
//   build/bin/bench_scale --rows local-drl:90 --threads 1,2 --steps 50 --repeats 5
//   build/bin/bench_scale --rows orca:100000 --param perturbation=0 --rvo2 /tmp/rvo2-ref
//   build/bin/bench_scale --rows orca:1000,local-drl:1000 --interleave --steps 300 --repeats 5
//
// Each row runs in a child process of its own (fork), so that its peak
// memory (getrusage's maximum resident set) is its own. The scene: N robots on
// a circle at 0.84 m spacing, each going to the antipodal point (RVO2's
// circle_n driver uses the same), differential drive for the learned
// policies, holonomic for ORCA. Timed: the construction of the Simulation
// (the load: the scene, the policy, its weights) and then the steps; the
// row's time per step is the median over the repeats of (steps' time /
// steps). The repeats go round the thread counts, each a run of its own,
// and with --rvo2 RVO2 runs after each of ORCA's: the rows give the median
// ratios of those side-by-side runs, to RVO2 and to the first thread count. Not a Google Benchmark program: a row is a whole run, as a user
// runs it.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "mnav/baselines/baselines.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/simulation.hpp"
#if __has_include("mnav/policies/policies.hpp")
#include "mnav/policies/policies.hpp"
#define MNAV_BENCH_HAVE_POLICIES 1
#endif

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Row {
  std::string policy;
  int agents = 0;
};

// --param KEY=VALUE: given to every row's policy (e.g. ORCA's perturbation=0,
// the computation of RVO2's circle_n driver, which perturbs nothing).
std::vector<std::pair<std::string, std::string>> g_params;

struct Result {
  double load_s = 0, ms_per_step = 0, peak_mb = 0;
  bool ok = false;
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string x; std::getline(ss, x, sep);)
    if (!x.empty()) out.push_back(x);
  return out;
}

mnav::Scenario circle(int n, bool holonomic) {
  mnav::Scenario sc;
  sc.name = "circle-" + std::to_string(n);
  sc.config.dt = 0.1;
  sc.config.time_limit = 1e6;
  if (holonomic) sc.robot.kinematics = mnav::Kinematics::Holonomic;
  const double r = 0.84 * n / (2 * kPi);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    mnav::AgentSpec ag;
    ag.start = {r * std::cos(a), r * std::sin(a)};
    ag.goal = {-r * std::cos(a), -r * std::sin(a)};
    ag.theta = a + kPi;  // facing the goal
    ag.params = sc.robot;
    sc.agents.push_back(ag);
  }
  return sc;
}

mnav::Registries& registries() {
  static mnav::Registries r;
  static const bool once = [] {
    mnav::baselines::register_baselines(r);
#if MNAV_BENCH_HAVE_POLICIES
    mnav::policies::register_policies(r);
#endif
    return true;
  }();
  (void)once;
  return r;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The run options of a row at a thread count.
mnav::RunOptions options(const Row& row, std::size_t threads) {
  mnav::RunOptions o;
  o.policy = row.policy;
  o.threads = threads;
  if (row.policy == "local-drl" || row.policy == "deepmnavigate")
    o.params["torch_threads"] = "1";  // the learned policies' own thread option is not --threads
  for (const auto& [k, v] : g_params) o.params[k] = v;
  return o;
}

// One row at one thread count, in this (child) process.
Result run_row(const Row& row, std::size_t threads, int steps, int repeats) {
  const bool holonomic = row.policy == "orca";
  const mnav::Scenario sc = circle(row.agents, holonomic);
  const mnav::RunOptions o = options(row, threads);
  Result res;
  std::vector<double> per_step;
  for (int k = 0; k < repeats; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    auto sim = std::make_unique<mnav::Simulation>(sc, registries(), o);
    const double load = seconds_since(t0);
    if (k == 0) res.load_s = load;
    const auto t1 = std::chrono::steady_clock::now();
    int done = 0;
    for (; done < steps && !sim->scene().done(); ++done) sim->step();
    per_step.push_back(1e3 * seconds_since(t1) / std::max(1, done));
  }
  std::sort(per_step.begin(), per_step.end());
  res.ms_per_step = per_step[per_step.size() / 2];
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  res.peak_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;  // KB on Linux
  res.ok = true;
  return res;
}

// --interleave: one simulation per thread count, all of the same scene and
// seed, taking turns of kTurn steps each (ten steps of the first, ten of
// the second, then the next ten of the first...), every step timed. A slow
// spell of the host then falls on all of them alike instead of on whichever
// run it happened during, so the speed-up is read off steps taken a few
// tens of milliseconds apart: the median over the turns of the ratio of
// their times, and the ratio of the sums. The first step of a turn is not
// counted: it refills the caches the other simulation emptied, which a
// single run does not pay for. At the end the simulations must hold the
// same state bit for bit (the thread count decides nothing).
constexpr int kTurn = 10;

double median(std::vector<double> v);

// The host's own speed-up, measured in the same turns: a fixed piece of
// arithmetic (an xorshift chain, no memory traffic, no synchronisation but
// the start and the join of its threads) done once on t threads after each
// round of turns. On a shared machine that lends the second core to
// someone else for seconds at a time, it falls when the rows do; a row's
// speed-up is read against this ceiling of the same moments.
double yardstick_ms(std::size_t threads) {
  constexpr std::uint64_t kWork = std::uint64_t{1} << 22;  // about 4 ms on one thread
  auto chain = [](std::uint64_t n, std::uint64_t x, std::uint64_t* out) {
    for (std::uint64_t i = 0; i < n; ++i) {
      x ^= x << 13;
      x ^= x >> 7;
      x ^= x << 17;
    }
    *out = x;
  };
  std::vector<std::uint64_t> out(threads);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> others;
  for (std::size_t k = 1; k < threads; ++k) others.emplace_back(chain, kWork / threads, 0x9e3779b97f4a7c15ull + k, &out[k]);
  chain(kWork / threads, 0x9e3779b97f4a7c15ull, &out[0]);
  for (auto& t : others) t.join();
  const double ms = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Used, so that the chains are not optimised away.
  static volatile std::uint64_t sink;
  for (const auto v : out) sink = sink ^ v;
  return ms;
}

struct Interleaved {
  double speedup_sum[4] = {NAN, NAN, NAN, NAN}, speedup_turns[4] = {NAN, NAN, NAN, NAN};
  double host_speedup[4] = {NAN, NAN, NAN, NAN};  // the yardstick's, median of rounds
  double ms_per_step[4] = {NAN, NAN, NAN, NAN};
  int steps = 0;
  bool identical = false, ok = false;
};

Interleaved run_interleaved(const Row& row, const std::vector<std::size_t>& threads, int steps) {
  const bool holonomic = row.policy == "orca";
  const mnav::Scenario sc = circle(row.agents, holonomic);
  std::vector<std::unique_ptr<mnav::Simulation>> sims;
  for (const std::size_t t : threads) sims.push_back(std::make_unique<mnav::Simulation>(sc, registries(), options(row, t)));
  const std::size_t nt = sims.size();
  std::vector<std::vector<double>> turns(nt);  // each turn's counted milliseconds
  std::vector<std::vector<double>> host(nt);   // the yardstick after each round
  Interleaved res;
  double counted_steps = 0;  // the timed steps of one simulation
  while (res.steps < steps && !sims[0]->scene().done()) {
    // The first simulation's turn ends early if its episode does; the
    // others (the same states) take exactly as many steps.
    int len = std::min(kTurn, steps - res.steps);
    for (std::size_t q = 0; q < nt; ++q) {
      double counted = 0;
      int ran = 0;
      for (; ran < len && !sims[q]->scene().done(); ++ran) {
        const auto t0 = std::chrono::steady_clock::now();
        sims[q]->step();
        if (ran > 0) counted += 1e3 * seconds_since(t0);
      }
      if (q == 0) len = ran;
      if (len > 1) turns[q].push_back(counted);
    }
    if (len > 1) {
      counted_steps += len - 1;
      for (std::size_t q = 0; q < nt; ++q) host[q].push_back(yardstick_ms(threads[q]));
    }
    res.steps += len;
  }
  if (turns[0].empty()) return res;
  // The whole state (poses, velocities, statuses) bit for bit.
  res.identical = true;
  for (std::size_t q = 1; q < nt; ++q)
    if (sims[q]->scene().state_hash() != sims[0]->scene().state_hash() ||
        sims[q]->scene().steps() != sims[0]->scene().steps())
      res.identical = false;
  double sum0 = 0;
  for (std::size_t k = 0; k < turns[0].size(); ++k) sum0 += turns[0][k];
  for (std::size_t q = 0; q < nt && q < 4; ++q) {
    double sum = 0;
    std::vector<double> ratio, host_ratio;
    for (std::size_t k = 0; k < turns[q].size(); ++k) {
      sum += turns[q][k];
      ratio.push_back(turns[0][k] / turns[q][k]);
      host_ratio.push_back(host[0][k] / host[q][k]);
    }
    res.host_speedup[q] = median(host_ratio);
    res.ms_per_step[q] = sum / counted_steps;
    res.speedup_sum[q] = sum0 / sum;
    res.speedup_turns[q] = median(ratio);
  }
  res.ok = true;
  return res;
}

// A result of type R from fn() in a child process, through a pipe.
template <class R, class Fn>
R child_result(const Row& row, Fn&& fn) {
  static_assert(std::is_trivially_copyable_v<R>, "the result crosses a pipe as bytes");
  int fd[2];
  if (pipe(fd) != 0) return {};
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    R r;
    try {
      r = fn();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_scale: %s:%d: %s\n", row.policy.c_str(), row.agents, e.what());
    }
    const ssize_t w = write(fd[1], &r, sizeof r);
    _exit(w == static_cast<ssize_t>(sizeof r) ? 0 : 1);
  }
  close(fd[1]);
  R r;
  const ssize_t got = read(fd[0], &r, sizeof r);
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (got != static_cast<ssize_t>(sizeof r)) return {};
  return r;
}

// The row in a child process; its result comes back through a pipe.
Result in_child(const Row& row, std::size_t threads, int steps, int repeats) {
  return child_result<Result>(row, [&] { return run_row(row, threads, steps, repeats); });
}

// RVO2's circle_n driver: "N agents S steps T s X ms/step".
double rvo2_ms(const std::string& exe, int n, int steps, int omp_threads) {
  if (!std::filesystem::exists(exe)) return NAN;
  const std::string cmd = "OMP_NUM_THREADS=" + std::to_string(omp_threads) + " '" + exe + "' " + std::to_string(n) +
                          " " + std::to_string(steps);
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return NAN;
  char line[256] = {0};
  const bool read_ok = std::fgets(line, sizeof line, p) != nullptr;
  pclose(p);
  if (!read_ok) return NAN;
  const char* at = std::strstr(line, " s ");
  double ms = NAN;
  if (at && std::sscanf(at + 3, "%lf ms/step", &ms) == 1) return ms;
  return NAN;
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

std::string fmt(double v, int prec) {
  if (!std::isfinite(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

// "median×, range min–max" of ratios; "-" without any.
std::string spread(const std::vector<double>& v) {
  if (v.empty()) return "-";
  return fmt(median(v), 2) + "×, range " + fmt(*std::min_element(v.begin(), v.end()), 2) + "–" +
         fmt(*std::max_element(v.begin(), v.end()), 2);
}

}  // namespace

int main(int argc, char** argv) {
  std::string rows_arg = "local-drl:90,deepmnavigate:90,local-drl:1000,deepmnavigate:1000,orca:10000,orca:100000";
  std::string threads_arg = "1,2", rvo2_dir;
  int steps = 100, repeats = 3;
  bool interleave = false;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto value = [&]() -> std::string {
      if (k + 1 >= argc) {
        std::fprintf(stderr, "bench_scale: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++k];
    };
    if (a == "--rows") rows_arg = value();
    else if (a == "--threads") threads_arg = value();
    else if (a == "--steps") steps = std::atoi(value().c_str());
    else if (a == "--repeats") repeats = std::atoi(value().c_str());
    else if (a == "--rvo2") rvo2_dir = value();
    else if (a == "--interleave") interleave = true;
    else if (a == "--param") {
      const std::string kv = value();
      const auto eq = kv.find('=');
      if (eq == 0 || eq == std::string::npos) {
        std::fprintf(stderr, "bench_scale: --param: '%s': expected KEY=VALUE\n", kv.c_str());
        return 2;
      }
      g_params.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    } else {
      std::fprintf(stderr,
                   "usage: bench_scale [--rows POLICY:N,...] [--threads 1,2] [--steps S] [--repeats R] [--rvo2 DIR] "
                   "[--interleave] [--param KEY=VALUE ...]\n");
      return 2;
    }
  }
  if (steps < 1 || steps > 100000 || repeats < 1 || repeats > 100) {
    std::fprintf(stderr, "bench_scale: --steps 1..100000, --repeats 1..100\n");
    return 2;
  }
  std::vector<Row> rows;
  for (const auto& r : split(rows_arg, ',')) {
    const auto parts = split(r, ':');
    const int n = parts.size() == 2 ? std::atoi(parts[1].c_str()) : 0;
    if (n < 2 || n > 100000) {
      std::fprintf(stderr, "bench_scale: --rows: '%s': expected POLICY:N with N in 2..100000\n", r.c_str());
      return 2;
    }
    rows.push_back({parts[0], n});
  }
  std::vector<std::size_t> threads;
  for (const auto& t : split(threads_arg, ',')) threads.push_back(static_cast<std::size_t>(std::max(1, std::atoi(t.c_str()))));

  if (interleave && (threads.size() < 2 || threads.size() > 4)) {
    std::fprintf(stderr, "bench_scale: --interleave needs 2 to 4 thread counts\n");
    return 2;
  }
  if (interleave && steps < 2) {
    std::fprintf(stderr, "bench_scale: --interleave needs --steps 2 or more (a turn's first step is not timed)\n");
    return 2;
  }

  std::string label_params;
  for (const auto& [k, v] : g_params) label_params += (label_params.empty() ? " (" : ", ") + k + "=" + v;
  if (!label_params.empty()) label_params += ")";
  if (interleave) {
    // The speed-up of steps taken side by side (run_interleaved); each
    // repeat a child process of its own, the medians over the repeats.
    std::printf("| scene | policy | threads | ms/step | speed-up (summed steps) | speed-up (median of turns) | "
                "host's speed-up (same turns) | same state |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    for (const auto& row : rows) {
      const std::size_t nt = threads.size();
      std::vector<std::vector<double>> ms(nt), sum(nt), turns_of(nt), host_of(nt);
      bool identical = true, any = false;
      int steps_run = 0;
      for (int k = 0; k < repeats; ++k) {
        const Interleaved r = child_result<Interleaved>(row, [&] { return run_interleaved(row, threads, steps); });
        if (!r.ok) continue;
        any = true;
        identical = identical && r.identical;
        steps_run = r.steps;
        for (std::size_t q = 0; q < nt; ++q) {
          ms[q].push_back(r.ms_per_step[q]);
          sum[q].push_back(r.speedup_sum[q]);
          if (std::isfinite(r.speedup_turns[q])) turns_of[q].push_back(r.speedup_turns[q]);
          if (std::isfinite(r.host_speedup[q])) host_of[q].push_back(r.host_speedup[q]);
        }
      }
      for (std::size_t q = 0; q < nt; ++q) {
        std::printf("| circle %d%s, %d steps | %s%s | %zu | %s | %s | %s | %s | %s |\n", row.agents,
                    row.policy == "orca" ? ", holonomic" : "", steps_run, row.policy.c_str(), label_params.c_str(),
                    threads[q], any ? fmt(median(ms[q]), 2).c_str() : "failed", q ? spread(sum[q]).c_str() : "-",
                    q ? spread(turns_of[q]).c_str() : "-", q ? spread(host_of[q]).c_str() : "-",
                    q && any ? (identical ? "yes" : "NO") : "-");
        std::fflush(stdout);
      }
    }
    return 0;
  }
  std::printf("| scene | policy | threads | load (s) | ms/step | µs per robot-step | speed-up | peak RSS (MB) | KB per agent | RVO2 ms/step |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& row : rows) {
    // The repeats go round the thread counts (and RVO2 after each of ours),
    // so that every repeat sees all of them in about the same machine state;
    // a row gives the median of its times, and the medians of the repeats'
    // ratios: to RVO2, and to the first thread count (the speed-up). On a
    // shared, noisy machine the ratios of a repeat are far steadier than the
    // times.
    const bool with_rvo2 = row.policy == "orca" && !rvo2_dir.empty();
    const std::size_t nt = threads.size();
    std::vector<Result> first(nt);
    std::vector<std::vector<double>> ours(nt), theirs(nt), ratio(nt), speedup(nt);
    for (int k = 0; k < repeats; ++k) {
      std::vector<double> ms_of(nt, NAN);
      for (std::size_t q = 0; q < nt; ++q) {
        const std::size_t t = threads[q];
        const Result one = in_child(row, t, steps, 1);
        if (!one.ok) continue;
        if (!first[q].ok) first[q] = one;
        ours[q].push_back(one.ms_per_step);
        ms_of[q] = one.ms_per_step;
        if (std::isfinite(ms_of[0]) && q > 0) speedup[q].push_back(ms_of[0] / one.ms_per_step);
        if (!with_rvo2) continue;
        const std::string exe = rvo2_dir + (t == 1 ? "/circle_n-serial" : "/circle_n-omp");
        const double ms = rvo2_ms(exe, row.agents, steps, static_cast<int>(t));
        if (!std::isfinite(ms)) continue;
        theirs[q].push_back(ms);
        ratio[q].push_back(one.ms_per_step / ms);
      }
    }
    for (std::size_t q = 0; q < nt; ++q) {
      const std::size_t t = threads[q];
      Result r = first[q];
      if (r.ok) r.ms_per_step = median(ours[q]);
      std::string ref = "-";
      if (!theirs[q].empty())
        ref = fmt(median(theirs[q]), 2) + (t == 1 ? " serial" : " OpenMP") + " (mnav " + spread(ratio[q]) + ")";
      const std::string up = spread(speedup[q]);
      // What the agents cost: the peak over that of the same run with two
      // agents (the libraries' code and the process's fixed state).
      const Result base = in_child({row.policy, 2}, t, 2, 1);
      const double per_agent =
          r.ok && base.ok ? 1024.0 * (r.peak_mb - base.peak_mb) / static_cast<double>(row.agents - 2) : NAN;
      std::printf("| circle %d%s | %s%s | %zu | %s | %s | %s | %s | %s | %s | %s |\n", row.agents,
                  row.policy == "orca" ? ", holonomic" : "", row.policy.c_str(), label_params.c_str(), t,
                  r.ok ? fmt(r.load_s, 2).c_str() : "failed", fmt(r.ms_per_step, 2).c_str(),
                  fmt(1e3 * r.ms_per_step / row.agents, 2).c_str(), up.c_str(), fmt(r.peak_mb, 0).c_str(),
                  fmt(per_agent, 2).c_str(), ref.c_str());
      std::fflush(stdout);
    }
  }
  return 0;
}
