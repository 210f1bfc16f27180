// mnav bench: policies x families x agent counts x seeds, with tables shaped
// like the paper's Tables II and III.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <tuple>

#include "cli.hpp"
#include "distributed.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/hash.hpp"
#include "mnav/core/io.hpp"
#include "mnav/core/limits.hpp"
#include "mnav/core/parallel.hpp"
#include "mnav/core/provenance.hpp"
#include "mnav/core/simulation.hpp"
#include "replay.hpp"

namespace mnav::app {

namespace {

struct Job {
  std::string policy, family;  // the variant's label, the table (family or scenario file)
  std::size_t variant = 0;
  int agents = 0;
  std::uint64_t seed = 0;
  Metrics m;
  double wall = 0.0;  // s
  double step_ms = 0.0;
  std::vector<PolicyProvenance> prov;  // the run's policy groups
  dist::Files files;                   // at a rank other than 0: its run's outputs, for rank 0
};

void put_prov(dist::Pack& p, const std::vector<PolicyProvenance>& prov) {
  auto pairs = [&](const std::vector<std::pair<std::string, std::string>>& v) {
    p.u64(v.size());
    for (const auto& [k, x] : v) p.str(k), p.str(x);
  };
  p.u64(prov.size());
  for (const auto& g : prov) {
    p.str(g.type);
    pairs({g.given.begin(), g.given.end()});
    pairs(g.resolved);
    p.str(g.plugin);
    p.str(g.plugin_id);
    pairs(g.extra);
    p.u64(g.agents);
  }
}

std::vector<PolicyProvenance> get_prov(dist::Unpack& u) {
  auto pairs = [&] {
    std::vector<std::pair<std::string, std::string>> v(u.u64());
    for (auto& [k, x] : v) k = u.str(), x = u.str();
    return v;
  };
  std::vector<PolicyProvenance> prov(u.u64());
  for (auto& g : prov) {
    g.type = u.str();
    for (auto& [k, x] : pairs()) g.given[k] = x;
    g.resolved = pairs();
    g.plugin = u.str();
    g.plugin_id = u.str();
    g.extra = pairs();
    g.agents = u.u64();
  }
  return prov;
}

// A finished job's results, exactly (doubles by their bits).
void put_job(dist::Pack& p, std::size_t k, const Job& j) {
  p.u64(k);
  dist::put(p, j.m);
  p.f64(j.wall);
  p.f64(j.step_ms);
  put_prov(p, j.prov);
  dist::put(p, j.files);
}

std::size_t get_job(dist::Unpack& u, std::vector<Job>& jobs) {
  const std::uint64_t k = u.u64();
  if (k >= jobs.size()) throw Error("", "mpi", "a rank sent results of an unknown episode");
  Job& j = jobs[k];
  j.m = dist::get_metrics(u);
  j.wall = u.f64();
  j.step_ms = u.f64();
  j.prov = get_prov(u);
  j.files = dist::get_files(u);
  return k;
}

std::string fmt(double v, int prec = 3) {
  if (!std::isfinite(v)) return "-";
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

// Mean over the values that exist (extra time and speed are undefined when
// no agent of a seed arrived).
double mean(const std::vector<double>& v) {
  double s = 0.0;
  std::size_t n = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x, ++n;
  return n ? s / static_cast<double>(n) : NAN;
}

struct Cell {
  double success, collision, stuck, extra, speed, makespan, step_ms;
};

// Published numbers to print beside ours (e.g. results/paper/paper.csv):
// method,family,agents,success_rate,stuck_rate,collision_rate,extra_time,
// average_speed; '#' lines are comments, '-' is "not reported".
using Reference = std::map<std::tuple<std::string, int, std::string>, Cell>;

Reference load_reference(const std::string& path, std::vector<std::string>& methods) {
  static const std::string kHeader =
      "method,family,agents,success_rate,stuck_rate,collision_rate,extra_time,average_speed";
  std::error_code dec;
  if (std::filesystem::is_directory(path, dec)) throw Error(path, "--reference", "is a directory, not a CSV file");
  std::ifstream in(path);
  if (!in) throw Error(path, "--reference", "cannot open");
  Reference ref;
  std::string line;
  int lineno = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // CRLF line ends
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    const std::string where = "line " + std::to_string(lineno);
    if (!header) {
      if (line != kHeader) throw Error(path, where, "expected the header " + kHeader);
      header = true;
      continue;
    }
    if (f.size() != 8) throw Error(path, where, "expected 8 comma-separated fields");
    if (line.find('"') != std::string::npos)
      throw Error(path, where, "a quote: fields are plain text, without quotes or commas");
    if (f[0].empty()) throw Error(path, where + ".method", "empty");
    try {
      paper_agent_counts(f[1]);
    } catch (const Error& e) {
      throw Error(path, where + ".family", e.message());
    }
    auto num = [&](const std::string& t, const char* field) {
      if (t == "-") return static_cast<double>(NAN);
      double v = 0;
      if (!parse_number(t, v)) throw Error(path, where + "." + field, "not a number: '" + t + "'");
      return v;
    };
    const double n = num(f[2], "agents");
    if (!(n >= 1 && n <= 100000 && n == std::floor(n))) throw Error(path, where + ".agents", "bad agent count");
    // Rates in [0, 1], times and speeds >= 0 (or "-").
    auto rate = [&](const std::string& t, const char* field) {
      const double v = num(t, field);
      if (!std::isnan(v) && !(v >= 0.0 && v <= 1.0))
        throw Error(path, where + "." + field, "a rate in [0, 1], got " + t);
      return v;
    };
    auto positive = [&](const std::string& t, const char* field) {
      const double v = num(t, field);
      if (!std::isnan(v) && !(v >= 0.0 && std::isfinite(v)))
        throw Error(path, where + "." + field, "finite and >= 0, got " + t);
      return v;
    };
    const Cell c{rate(f[3], "success_rate"), rate(f[5], "collision_rate"), rate(f[4], "stuck_rate"),
                 positive(f[6], "extra_time"), positive(f[7], "average_speed"), NAN, NAN};
    if (!ref.emplace(std::make_tuple(f[1], static_cast<int>(n), f[0]), c).second)
      throw Error(path, where, "duplicate row for " + f[0] + " " + f[1] + "-" + f[2]);
    if (std::find(methods.begin(), methods.end(), f[0]) == methods.end()) methods.push_back(f[0]);
  }
  if (!header) throw Error(path, "--reference", "empty (no header)");
  return ref;
}

}  // namespace

int cmd_bench(const std::vector<std::string>& argv) {
  Args a(argv, {"--no-progress"}, {"--seeds", "--first-seed", "--threads", "--out", "--reference", "--step-timeout"},
         {"--policies", "--families", "--agents", "--param", "--scenarios"});
  if (!a.positional().empty()) throw Error("", a.positional()[0], "unexpected argument");
  const auto common = a.params();
  std::vector<PolicyVariant> variants = policy_variants(a.list("--policies"), "--policies");
  if (variants.empty()) variants = {{"straight", "straight", {}}};
  std::map<std::string, bool> declared;
  for (auto& v : variants) resolve_variant(v, common, "--policies", &declared);
  check_common_params(common, declared, variants);
  std::vector<std::string> policies;
  for (const auto& v : variants) policies.push_back(v.label);
  // The user's scenario files: one table each, named by the file's stem (or
  // its path when two stems agree).
  const std::vector<std::string> files_in = a.list("--scenarios");
  std::vector<std::pair<std::string, Scenario>> user;
  std::map<std::string, std::string> user_file;  // label -> path
  for (const auto& path : files_in) {
    Scenario sc = load_scenario(path);
    std::string label = std::filesystem::path(path).stem().string();
    for (const auto& [l, s] : user)
      if (l == label) label = path;
    for (const auto& [l, s] : user)
      if (l == label) throw Error(path, "--scenarios", "given twice");
    // Policies an agent of the file names for itself: their modules are
    // opened here, on the main thread, not by the first episode to need them.
    for (const auto& ag : sc.agents)
      if (ag.policy && registries().policies.contains(ag.policy->type)) registries().policies.load(ag.policy->type);
    user_file[label] = path;
    user.emplace_back(label, std::move(sc));
  }
  std::vector<std::string> families = a.list("--families");
  if (families.empty() && user.empty()) families = scenario_families();
  std::vector<int> counts;
  for (const auto& c : a.list("--agents")) {
    long long v = 0;
    if (!parse_integer(c, v) || v < 1 || v > 100000) throw Error("", "--agents", "bad agent count '" + c + "'");
    counts.push_back(static_cast<int>(v));
  }
  const int seeds = static_cast<int>(a.get_int("--seeds", 5, 1, 100000));
  const auto first = static_cast<std::uint64_t>(a.get_int("--first-seed", 0, 0, static_cast<long long>(limits::kMaxSeed)));
  const auto threads = static_cast<std::size_t>(
      a.get_int("--threads", std::max(1u, std::thread::hardware_concurrency()), 1, 256));
  const auto out = a.get("--out");
  const double step_timeout = step_timeout_option(a);
  // episodes.csv, summary.csv, tables.md, time_per_step.png, index.html and
  // every run's runs/POLICY/TABLE-N/seed-S/{replay.html,metrics.json}: all, or none.
  OutputFiles files;
  if (out) files.make_dir(*out, "--out");  // refused now, not after the run
  if (out) renderer();                     // time_per_step.png: likewise
  std::vector<std::string> ref_methods;
  Reference ref;
  if (const auto r = a.get("--reference")) ref = load_reference(*r, ref_methods);

  // Tables: the families, then the files; each with its agent counts.
  std::vector<std::pair<std::string, std::vector<int>>> tables;
  for (const auto& f : families) {
    if (std::any_of(user.begin(), user.end(), [&](const auto& u) { return u.first == f; }))
      throw Error("", "--scenarios", "a file named like the family '" + f + "': rename it");
    tables.emplace_back(f, counts.empty() ? paper_agent_counts(f) : counts);
  }
  for (const auto& [label, sc] : user) tables.emplace_back(label, std::vector<int>{static_cast<int>(sc.agents.size())});
  std::vector<Job> jobs;
  for (const auto& [f, ns] : tables)
    for (int n : ns)
      for (std::size_t v = 0; v < variants.size(); ++v)
        for (int k = 0; k < seeds; ++k)
          jobs.push_back({variants[v].label, f, v, n, first + static_cast<std::uint64_t>(k), {}, 0.0, 0.0, {}, {}});
  // Generate every scenario up front so bad arguments fail before any run.
  std::map<std::tuple<std::string, int, std::uint64_t>, Scenario> scenes;
  std::map<std::tuple<std::string, int, std::uint64_t>, ScenarioSource> sources;  // provenance
  for (const auto& j : jobs) {
    auto key = std::make_tuple(j.family, j.agents, j.seed);
    if (scenes.count(key)) continue;
    const auto u = std::find_if(user.begin(), user.end(), [&](const auto& x) { return x.first == j.family; });
    scenes.emplace(key, u != user.end() ? u->second : generate_scenario(j.family, j.agents, j.seed));
    sources.emplace(key, u != user.end() ? scenario_file_source(user_file.at(j.family))
                                         : family_source(j.family, j.agents, scenes.at(key)));
  }

  // Under MPI, rank r runs the episodes k with k % ranks == r and rank 0
  // gathers the results: the tables and files are those of one process.
  // Every rank got this far without error, or none goes on.
  dist::sync();
  const auto& world = dist::world();
  std::vector<std::size_t> mine;
  for (std::size_t k = static_cast<std::size_t>(world.rank); k < jobs.size(); k += static_cast<std::size_t>(world.size))
    mine.push_back(k);

  // Episodes in parallel, one thread each: results land in their own slot,
  // so the tables do not depend on the thread count.
  const bool progress = !a.has("--no-progress") && isatty(STDERR_FILENO) && dist::root();
  std::atomic<std::size_t> done{0};
  std::mutex print, staging;
  // A run's directory under DIR (index.html links it).
  auto run_dir = [&](const Job& j) {
    return "runs/" + dir_name(j.policy) + "/" + dir_name(j.family) + "-" + std::to_string(j.agents) + "/seed-" +
           std::to_string(j.seed);
  };
  const auto t0 = std::chrono::steady_clock::now();
  ThreadPool pool(threads);
  std::vector<std::size_t> order(jobs.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  // Interleave so that every worker gets a mix of small and large jobs.
  pool.parallel_for(threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t w = b; w < e; ++w) {
      for (std::size_t i = w; i < mine.size(); i += threads) {
        Job& j = jobs[mine[i]];
        RunOptions opt;
        opt.policy = variants[j.variant].name;
        opt.params = variants[j.variant].params;
        opt.seed = j.seed;
        opt.record = out.has_value();  // for the run's replay.html
        opt.step_timeout = step_timeout;
        const auto s0 = std::chrono::steady_clock::now();
        const Scenario& sc = scenes.at({j.family, j.agents, j.seed});
        Simulation sim(sc, registries(), opt);
        sim.run();
        if (!sim.warnings().empty()) {
          std::lock_guard<std::mutex> lk(print);
          for (const auto& msg : sim.warnings())
            std::fprintf(stderr, "%smnav: warning: %s-%d seed %llu: %s\n", progress ? "\n" : "", j.family.c_str(),
                         j.agents, static_cast<unsigned long long>(j.seed), one_line(msg).c_str());
        }
        j.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
        j.m = compute_metrics(sim.scene());
        j.step_ms = j.m.steps ? 1e3 * j.wall / static_cast<double>(j.m.steps) : 0.0;
        if (out) j.prov = sim.provenance();  // for the files only
        if (out) {
          const std::string page = replay_html(sim.scene(), sim.trajectory(), j.m, sc.name, sim.policy_label(), j.seed);
          const std::string dir = *out + "/" + run_dir(j);
          std::string metrics = run_json(j.m, sim.scene(), sc.name, sim.policy_label(), j.seed,
                                         sources.at({j.family, j.agents, j.seed}), j.prov, true);
          if (dist::root()) {
            std::lock_guard<std::mutex> lk(staging);
            files.make_dir(dir, "--out");
            files.add(dir + "/replay.html", page);
            files.add(dir + "/metrics.json", metrics);
          } else {
            j.files = {{dir + "/replay.html", page}, {dir + "/metrics.json", std::move(metrics)}};
          }
        }
        const std::size_t d = ++done;
        if (progress) {
          // Rank 0's own share under MPI (the other ranks run theirs alongside).
          std::lock_guard<std::mutex> lk(print);
          const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          std::fprintf(stderr, "\r[%zu/%zu%s] %s %s-%d seed %llu  %.0fs elapsed, ~%.0fs left   ", d, mine.size(),
                       world.size > 1 ? (" of rank 0, " + std::to_string(world.size) + " ranks").c_str() : "",
                       j.policy.c_str(), j.family.c_str(), j.agents, static_cast<unsigned long long>(j.seed), el,
                       el / static_cast<double>(d) * static_cast<double>(mine.size() - d));
        }
      }
    }
  });
  if (progress) std::fprintf(stderr, "\n");
  if (world.size > 1) {
    dist::sync();  // every rank ran its share
    dist::Pack pack;
    if (!dist::root())
      for (std::size_t k : mine) put_job(pack, k, jobs[k]);
    const std::vector<std::string> parts = dist::gather(pack.bytes());
    dist::end_collectives();  // rank 0 writes alone from here
    if (!dist::root()) return 0;  // rank 0 writes everything
    for (std::size_t r = 1; r < parts.size(); ++r) {
      dist::Unpack u(parts[r]);
      while (!u.done()) {
        Job& j = jobs[get_job(u, jobs)];
        for (const auto& [path, content] : j.files) {
          files.make_dir(std::filesystem::path(path).parent_path().string(), "--out");
          files.add(path, content);
        }
        j.files.clear();
      }
    }
  }

  // Aggregate per (family, agents, policy).
  std::map<std::tuple<std::string, int, std::string>, std::vector<const Job*>> groups;
  for (const auto& j : jobs) groups[{j.family, j.agents, j.policy}].push_back(&j);
  auto cell = [&](const std::string& f, int n, const std::string& p) {
    std::vector<double> s, c, st, ex, sp, mk, ms;
    for (const Job* j : groups.at({f, n, p})) {
      s.push_back(j->m.success_rate);
      c.push_back(j->m.collision_rate);
      st.push_back(j->m.stuck_rate);
      ex.push_back(j->m.extra_time);
      sp.push_back(j->m.average_speed);
      mk.push_back(j->m.makespan);
      ms.push_back(j->step_ms);
    }
    return Cell{mean(s), mean(c), mean(st), mean(ex), mean(sp), mean(mk), mean(ms)};
  };

  std::ostringstream md;
  md << "Means over " << seeds << " seed(s) (" << first << ".." << first + seeds - 1 << ").\n";
  for (const auto& [f, ns] : tables) {
    md << "\n### " << f << "\n\n| Metrics | Methods |";
    for (int n : ns) md << " " << n << " |";
    md << "\n|---|---|";
    for (std::size_t k = 0; k < ns.size(); ++k) md << "---|";
    md << "\n";
    struct Row {
      const char* name;
      std::string (*show)(const Cell&);
    };
    const Row rows[] = {
        {"Success Rate", [](const Cell& c) { return fmt(c.success); }},
        {"Stuck/Collision Rate", [](const Cell& c) { return fmt(c.stuck) + "/" + fmt(c.collision); }},
        {"Extra Time (s)", [](const Cell& c) { return fmt(c.extra, 2); }},
        {"Average Speed (m/s)", [](const Cell& c) { return fmt(c.speed); }},
    };
    for (const auto& row : rows) {
      bool first_row = true;
      for (const auto& p : policies) {
        md << "| " << (first_row ? row.name : "") << " | " << p << " |";
        for (int n : ns) md << " " << row.show(cell(f, n, p)) << " |";
        md << "\n";
        first_row = false;
      }
      // Published numbers are for the families, not for a user's file.
      const bool family = std::find(families.begin(), families.end(), f) != families.end();
      for (const auto& p : family ? ref_methods : std::vector<std::string>{}) {
        bool any = false;
        for (int n : ns) any = any || ref.count({f, n, p});
        if (!any) continue;
        md << "| | *" << p << "* |";
        for (int n : ns) {
          const auto it = ref.find({f, n, p});
          md << " " << (it == ref.end() ? std::string("n/a") : row.show(it->second)) << " |";
        }
        md << "\n";
      }
    }
  }
  std::fputs(md.str().c_str(), stdout);

  if (out) {
    std::ostringstream ep;
    // The metrics, then where they come from (provenance.hpp).
    ep << "policy,family,agents,seed,success_rate,collision_rate,stuck_rate,extra_time,average_speed,makespan,"
          "steps,wall_s,ms_per_step,"
       << provenance_csv_header() << "\n";
    for (const auto& j : jobs)
      ep << j.policy << "," << j.family << "," << j.agents << "," << j.seed << "," << fmt(j.m.success_rate, 6)
         << "," << fmt(j.m.collision_rate, 6) << "," << fmt(j.m.stuck_rate, 6) << "," << fmt(j.m.extra_time, 6)
         << "," << fmt(j.m.average_speed, 6) << "," << fmt(j.m.makespan, 6) << "," << j.m.steps << ","
         << fmt(j.wall, 4) << "," << fmt(j.step_ms, 4) << ","
         << provenance_csv_row(sources.at({j.family, j.agents, j.seed}), j.prov) << "\n";
    std::ostringstream su;
    su << "policy,family,agents,seeds,success_rate,collision_rate,stuck_rate,extra_time,average_speed,makespan,"
          "ms_per_step,"
       << provenance_csv_header() << "\n";
    for (const auto& [key, js] : groups) {
      const auto& [f, n, p] = key;
      const Cell c = cell(f, n, p);
      // A cell's scenes, one per seed: the hash of their hashes, in seed order.
      ScenarioSource cell_src = sources.at({f, n, js.front()->seed});
      std::string seeds_hashes;
      for (const Job* j : js) seeds_hashes += sources.at({f, n, j->seed}).sha256 + "\n";
      if (js.size() > 1) cell_src.sha256 = sha256_hex(seeds_hashes);
      su << p << "," << f << "," << n << "," << js.size() << "," << fmt(c.success, 6) << ","
         << fmt(c.collision, 6) << "," << fmt(c.stuck, 6) << "," << fmt(c.extra, 6) << "," << fmt(c.speed, 6)
         << "," << fmt(c.makespan, 6) << "," << fmt(c.step_ms, 4) << "," << provenance_csv_row(cell_src, js.front()->prov)
         << "\n";
    }
    files.add(*out + "/episodes.csv", ep.str());
    files.add(*out + "/summary.csv", su.str());
    files.add(*out + "/tables.md", md.str());
    // Wall time per simulation step against the number of agents, one curve
    // per policy (median over the episodes with that count, all families).
    std::vector<CurveSeries> curves;
    for (const auto& p : policies) {
      std::map<int, std::vector<double>> by_n;
      for (const auto& j : jobs)
        if (j.policy == p && j.m.steps) by_n[j.agents].push_back(j.step_ms);
      CurveSeries c{p, {}, {}};
      for (auto& [n, v] : by_n) {
        std::sort(v.begin(), v.end());
        const std::size_t m = v.size();
        c.x.push_back(n);
        c.y.push_back(m % 2 ? v[m / 2] : 0.5 * (v[m / 2 - 1] + v[m / 2]));
      }
      curves.push_back(std::move(c));
    }
    files.add(*out + "/time_per_step.png",
              renderer().curve_png(
                  "wall time per step (ms), " + std::to_string(threads) + " episode(s) at a time", "agents", curves));
    std::vector<BenchRunLink> links;
    for (const auto& j : jobs) links.push_back({j.policy, j.family, run_dir(j), j.agents, j.seed, j.m});
    files.add(*out + "/index.html", bench_index_html(links));
    files.commit();
  }
  return 0;
}

}  // namespace mnav::app
