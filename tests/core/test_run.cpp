// Episode runner, metrics against hand computations, registry and
// parameters, and determinism across thread counts (golden hash test).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

#include <unistd.h>

#include <cmath>
#include <cstdlib>

#include "mnav/baselines/baselines.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/io.hpp"
#include "mnav/core/metrics.hpp"
#include "mnav/core/parallel.hpp"
#include "mnav/core/plugin_loader.hpp"
#include "mnav/core/policy.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/render/render.hpp"

using namespace mnav;

namespace {
Registries& reg() {
  static Registries r;
  static const bool r_once = [](Registries& x) {
    baselines::register_baselines(x);
    return true;
  }(r);
  (void)r_once;
  return r;
}
}  // namespace

TEST(Metrics, HandComputedEpisode) {
  // Agent 0 drives 1 m at 1 m/s (arrives when within 0.1 m: at t = 0.9 + ...),
  // agent 1 stands still until the time limit.
  Scenario s;
  s.config.time_limit = 5.0;
  AgentSpec a;
  a.start = {0, 0};
  a.goal = {1, 0};
  s.agents.push_back(a);
  AgentSpec b;
  b.start = {0, 3};
  b.goal = {1, 3};
  b.policy = PolicySpec{"straight", {{"speed", "0"}}};
  s.agents.push_back(b);
  Simulation sim(s, reg());
  sim.run();
  const Metrics m = compute_metrics(sim.scene());
  EXPECT_EQ(m.agents, 2u);
  EXPECT_DOUBLE_EQ(m.success_rate, 0.5);
  EXPECT_DOUBLE_EQ(m.stuck_rate, 0.5);
  EXPECT_DOUBLE_EQ(m.collision_rate, 0.0);
  // Straight at 1 m/s: 0.1 m per step, within 0.1 after 10 steps
  // (distance 0 at exactly t = 1.0; 0.1 at t = 0.9 is not < 0.1).
  EXPECT_NEAR(m.makespan, 1.0, 1e-9);
  EXPECT_NEAR(m.extra_time, 1.0 - 1.0, 1e-9);
  EXPECT_NEAR(m.average_speed, 1.0, 1e-9);
  EXPECT_EQ(m.steps, 50u);
}

TEST(Metrics, NoArrivalGivesNullNotZero) {
  Scenario s;
  s.config.time_limit = 0.5;
  AgentSpec a;
  a.goal = {5, 0};
  s.agents.push_back(a);
  Simulation sim(s, reg(), RunOptions{.params = {{"speed", "0"}}});
  sim.run();
  const Metrics m = compute_metrics(sim.scene());
  EXPECT_TRUE(std::isnan(m.makespan));
  EXPECT_NE(to_json(m, "x", "straight", 0).find("\"makespan\": null"), std::string::npos);
}

TEST(Metrics, WallSecondsMeasureTheStepsOnly) {
  Simulation sim(generate_scenario("circle", 6, 0), reg(), RunOptions{.policy = std::string("orca")});
  EXPECT_EQ(sim.wall_seconds(), 0.0);  // construction is not counted
  sim.step();
  const double one = sim.wall_seconds();
  EXPECT_GT(one, 0.0);
  sim.run();
  EXPECT_GT(sim.wall_seconds(), one);
  const Metrics m = compute_metrics(sim.scene());
  const std::string j = to_json(m, "c", "orca", 0, 2.5);
  EXPECT_NE(j.find("\"wall_seconds\": 2.5"), std::string::npos) << j;
  const auto at = j.find("\"ms_per_step\": ");
  ASSERT_NE(at, std::string::npos) << j;
  EXPECT_DOUBLE_EQ(std::strtod(j.c_str() + at + 15, nullptr), 2500.0 / static_cast<double>(m.steps));
  // Without a measurement the document is the deterministic one.
  EXPECT_EQ(to_json(m, "c", "orca", 0).find("wall"), std::string::npos);
}

TEST(Runner, UnknownPolicyAndBadParamsNameTheField) {
  Scenario s = generate_scenario("circle", 30, 0);
  s.source = "c.yaml";
  try {
    Simulation sim(s, reg(), RunOptions{.policy = std::string("warp")});
    FAIL();
  } catch (const Error& e) {
    // The policy came from the options, not from the file: the file is not named.
    EXPECT_EQ(e.file(), "");
    EXPECT_EQ(e.field(), "policy");
    const std::string w = e.what();
    EXPECT_NE(w.find("unknown policy 'warp' (available: "), std::string::npos) << w;
    EXPECT_NE(w.find("straight"), std::string::npos) << w;
  }
  // The file's own policy, unknown: the file is named.
  Scenario f = s;
  f.policy = PolicySpec{"warp", {}};
  try {
    Simulation sim(f, reg(), RunOptions{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.file(), "c.yaml");
    EXPECT_EQ(e.field(), "policy");
  }
  EXPECT_THROW(Simulation(s, reg(), RunOptions{.params = {{"speed", "2"}}}), Error);
  EXPECT_THROW(Simulation(s, reg(), RunOptions{.params = {{"sped", "1"}}}), Error);
  EXPECT_THROW(Simulation(s, reg(), RunOptions{.params = {{"speed", "nan"}}}), Error);
}

TEST(Registry, DuplicateNameWithAnotherFactoryIsAnError) {
  Registries r;
  baselines::register_baselines(r);
  baselines::register_baselines(r);  // same factories: idempotent
  RegistryEntry<Policy> e{"straight", "impostor", {},
                          [](const Params&) -> std::unique_ptr<Policy> { return nullptr; }};
  EXPECT_THROW(r.policies.add(e), Error);
}

// A declared default outside its own range (or choices, or type) is
// refused when the entry is registered.
TEST(Registry, ParameterDefaultsMustFitTheirDeclaration) {
  Registries r;
  auto entry = [](std::vector<ParamSpec> ps) {
    return RegistryEntry<Policy>{"p", "test", std::move(ps),
                                 [](const Params&) -> std::unique_ptr<Policy> { return nullptr; }};
  };
  auto field_of = [&](std::vector<ParamSpec> ps) {
    try {
      r.policies.add(entry(std::move(ps)));
    } catch (const Error& e) {
      return e.field();
    }
    return std::string("<no error>");
  };
  EXPECT_EQ(field_of({ParamSpec::real("speed", 5.0, 0.0, 1.0, "m/s", "")}), "params.speed");
  EXPECT_EQ(field_of({ParamSpec::integer("n", -1, 0, 10, "")}), "params.n");
  EXPECT_EQ(field_of({ParamSpec::text("mode", "c", {"a", "b"}, "")}), "params.mode");
  EXPECT_EQ(field_of({ParamSpec::boolean("b", true, ""), ParamSpec::boolean("b", false, "")}), "params.b");
  ParamSpec wrong = ParamSpec::real("x", 0.5, 0.0, 1.0, "", "");
  wrong.default_value = std::string("half");
  EXPECT_EQ(field_of({wrong}), "params.x");
  EXPECT_EQ(field_of({ParamSpec::real("ok", 0.5, 0.0, 1.0, "", "")}), "<no error>");
}

TEST(Params, TypesAndRanges) {
  const std::vector<ParamSpec> specs{ParamSpec::integer("n", 3, 1, 10, ""),
                                     ParamSpec::boolean("b", false, ""),
                                     ParamSpec::text("m", "a", {"a", "b"}, "")};
  const Params p = Params::resolve(specs, {{"n", "7"}, {"b", "true"}, {"m", "b"}});
  EXPECT_EQ(p.get_int("n"), 7);
  EXPECT_TRUE(p.get_bool("b"));
  EXPECT_EQ(p.get_string("m"), "b");
  EXPECT_THROW(Params::resolve(specs, {{"n", "7.5"}}), Error);
  EXPECT_THROW(Params::resolve(specs, {{"n", "11"}}), Error);
  EXPECT_THROW(Params::resolve(specs, {{"m", "c"}}), Error);
  EXPECT_THROW(Params::resolve(specs, {{"b", "maybe"}}), Error);
}

TEST(ThreadPool, CoversTheRangeOnceAndRethrows) {
  ThreadPool pool(3);
  std::vector<int> hits(1001, 0);
  pool.parallel_for(hits.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k) ++hits[k];
  });
  for (int h : hits) EXPECT_EQ(h, 1);
  EXPECT_THROW(pool.parallel_for(10, [](std::size_t, std::size_t) { throw std::runtime_error("x"); }),
               std::runtime_error);
}

// With a grain: exactly the ranges [k g, (k+1) g) (the last one shorter),
// each once, on 1, 2 and 3 threads alike, whichever thread takes them;
// several calls in a row; an exception in one range reaches the caller and
// the pool stays usable.
TEST(ThreadPool, GrainHandsOutTheSameRangesOnAnyThreadCount) {
  for (std::size_t threads : {1u, 2u, 3u}) {
    ThreadPool pool(threads);
    for (std::size_t n : {1u, 7u, 1000u, 1001u}) {
      for (std::size_t grain : {1u, 64u, 1000u, 5000u}) {
        std::vector<int> hits(n, 0);
        std::vector<std::atomic<int>> starts(n);
        pool.parallel_for(n, grain, [&](std::size_t b, std::size_t e) {
          ++starts[b];
          for (std::size_t k = b; k < e; ++k) ++hits[k];
          EXPECT_EQ(b % grain, 0u);
          EXPECT_EQ(e, std::min(n, b + grain));
        });
        for (int h : hits) EXPECT_EQ(h, 1);
        for (std::size_t b = 0; b < n; ++b) EXPECT_EQ(starts[b].load(), b % grain == 0 ? 1 : 0) << n << " " << grain;
      }
    }
    EXPECT_THROW(pool.parallel_for(100, 10,
                                   [](std::size_t b, std::size_t) {
                                     if (b == 50) throw std::runtime_error("range 5");
                                   }),
                 std::runtime_error);
    std::vector<int> hits(100, 0);
    pool.parallel_for(100, 10, [&](std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k) ++hits[k];
    });
    for (int h : hits) EXPECT_EQ(h, 1);
  }
}

// The workers spin for a while after each call and then block: calls in
// quick succession (spinning workers), calls after a pause longer than the
// spin (blocked workers), an exception in between, and destruction in both
// states must all cover every index exactly once and lose no wake-up.
TEST(ThreadPool, SpinsThenBlocksWithoutLosingCalls) {
  for (int destroy_after_pause = 0; destroy_after_pause < 2; ++destroy_after_pause) {
    ThreadPool pool(2);
    std::vector<int> hits(257, 0);
    for (int round = 0; round < 300; ++round) {
      if (round % 50 == 49) std::this_thread::sleep_for(std::chrono::milliseconds(3));  // past the spin
      if (round == 120) {
        EXPECT_THROW(pool.parallel_for(hits.size(),
                                       [](std::size_t b, std::size_t) {
                                         if (b > 0) throw std::runtime_error("worker");
                                       }),
                     std::runtime_error);
      }
      pool.parallel_for(hits.size(), [&](std::size_t b, std::size_t e) {
        for (std::size_t k = b; k < e; ++k) ++hits[k];
      });
    }
    for (int h : hits) EXPECT_EQ(h, 300);
    if (destroy_after_pause) std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
}

// A call with a grain returns once its ranges are done, without waiting
// for a worker that has not come in; that worker must then neither run a
// range of the finished call nor touch the next call's. Thousands of tiny
// calls in a row (where the caller often finishes alone), mixed with fixed
// chunks, exceptions and pauses past the spin, must each cover every index
// exactly once, with the calls' parameters (n, grain, output) all changing.
TEST(ThreadPool, GrainCallsDoNotWaitForLateWorkersAndLoseNothing) {
  for (std::size_t threads : {2u, 3u}) {
    ThreadPool pool(threads);
    std::vector<int> out[2] = {std::vector<int>(300, 0), std::vector<int>(301, 0)};
    std::vector<int> expect[2] = {std::vector<int>(300, 0), std::vector<int>(301, 0)};
    for (int round = 0; round < 6000; ++round) {
      if (round % 1000 == 999) std::this_thread::sleep_for(std::chrono::milliseconds(1));  // past the spin
      std::vector<int>& o = out[round % 2];
      const std::size_t n = o.size() - static_cast<std::size_t>(round % 7);
      auto add = [&o](std::size_t lo, std::size_t hi) {
        for (std::size_t k = lo; k < hi; ++k) ++o[k];
      };
      if (round % 5 == 3) {
        EXPECT_THROW(pool.parallel_for(n, 16,
                                       [](std::size_t lo, std::size_t) {
                                         if (lo == 32) throw std::runtime_error("range 2");
                                       }),
                     std::runtime_error);
        continue;
      }
      if (round % 3 == 0)
        pool.parallel_for(n, add);  // fixed chunks
      else
        pool.parallel_for(n, 1 + static_cast<std::size_t>(round % 4) * 40, add);
      for (std::size_t k = 0; k < n; ++k) ++expect[round % 2][k];
    }
    EXPECT_EQ(out[0], expect[0]) << threads;
    EXPECT_EQ(out[1], expect[1]) << threads;
  }
}

// Golden determinism test (Box2D habit): the same episode with 1 and 2
// worker threads, and twice, gives the same final state hash.
TEST(Determinism, SameHashAtAnyThreadCount) {
  for (const char* family : {"circle", "room", "random"}) {
    const Scenario s = generate_scenario(family, 30, 3);
    std::uint64_t h[3];
    for (int k = 0; k < 3; ++k) {
      RunOptions opt;
      opt.threads = k == 1 ? 2 : 1;
      Simulation sim(s, reg(), opt);
      sim.run();
      h[k] = sim.scene().state_hash();
      EXPECT_GT(sim.scene().steps(), 10u);
    }
    EXPECT_EQ(h[0], h[1]) << family;
    EXPECT_EQ(h[0], h[2]) << family;
  }
}

// The deadline around third-party code that may never return (yaml-cpp):
// a call that finishes passes its exception back, one that does not is
// reported while it runs on, detached.
TEST(Parallel, RunWithDeadline) {
  std::exception_ptr err;
  EXPECT_TRUE(mnav::run_with_deadline([] {}, 10.0, err));
  EXPECT_FALSE(err);
  EXPECT_TRUE(mnav::run_with_deadline([] { throw std::runtime_error("inner"); }, 10.0, err));
  ASSERT_TRUE(err);
  EXPECT_THROW(std::rethrow_exception(err), std::runtime_error);
  auto flag = std::make_shared<std::atomic<bool>>(false);
  err = nullptr;
  EXPECT_FALSE(mnav::run_with_deadline(
      [flag] {
        while (!flag->load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      },
      0.05, err));
  flag->store(true);  // let the detached thread end
}

// The loader asks the registries whether a file registered into them, not a
// record keyed by their address: a new Registries where an old one lived
// gets the plugin's entries.
// The template plugin is built with the command-line tests (tests/apps); a
// build without the tool (MNAV_BUILD_APPS=OFF) has no plugin to load, and
// compiles this test out (MNAV_HAVE_TEMPLATE_PLUGIN, tests/core/CMakeLists.txt).
#ifdef MNAV_HAVE_TEMPLATE_PLUGIN
TEST(PluginLoader, NewRegistriesAtAReusedAddressGetEntries) {
  const std::string plugin = std::string(MNAV_BINARY_DIR) + "/tests/apps/good/mnav_template_seek.so";
  ASSERT_TRUE(std::filesystem::exists(plugin)) << plugin << " not built";
  alignas(mnav::Registries) unsigned char storage[sizeof(mnav::Registries)];
  auto* a = new (storage) mnav::Registries;
  mnav::load_plugin(plugin, *a);
  ASSERT_TRUE(a->policies.contains("template-seek"));
  mnav::load_plugin(plugin, *a);  // twice: still one entry, no error
  EXPECT_EQ(a->policies.entries().size(), 1u);
  a->~Registries();
  auto* b = new (storage) mnav::Registries;
  ASSERT_EQ(static_cast<void*>(a), static_cast<void*>(b));
  mnav::load_plugin(plugin, *b);
  EXPECT_TRUE(b->policies.contains("template-seek"));
  b->~Registries();
}
#endif

// A video frame of a recorded run shows each robot where the trajectory
// puts it, coloured by its status then: one robot driving from
// x = 0 to x = 4 is an orange disc on the left in the first frame and a
// green one on the right in the last.
TEST(Render, FramesOfARecordedRunFollowTheTrajectory) {
  mnav::Registries reg;
  mnav::baselines::register_baselines(reg);
  mnav::Scenario sc;
  mnav::AgentSpec a;
  a.start = {0, 0};
  a.goal = {4, 0};
  a.params.radius = 0.4;
  sc.agents = {a};
  mnav::RunOptions opt;
  opt.record = true;
  mnav::Simulation sim(sc, reg, opt);
  sim.run();
  const auto& tr = sim.trajectory();
  ASSERT_GT(tr.samples(), 10u);
  const int W = 200;
  // Columns holding pixels of a colour, over the whole frame.
  auto columns = [&](const std::vector<std::uint8_t>& img, auto match) {
    std::vector<int> cols;
    for (int c = 0; c < W; ++c)
      for (int r = 0; r < W; ++r) {
        const std::uint8_t* p = &img[(static_cast<std::size_t>(r) * W + c) * 3];
        if (match(p[0], p[1], p[2])) { cols.push_back(c); break; }
      }
    return cols;
  };
  auto orange = [](int r, int g, int b) { return r > 200 && g > 100 && g < 180 && b < 60; };
  auto green = [](int r, int g, int b) { return r < 80 && g > 130 && b < 100; };
  const auto first = mnav::render_frame(sim.scene(), tr, 0, W, W);
  const auto last = mnav::render_frame(sim.scene(), tr, tr.samples() - 1, W, W);
  const auto o0 = columns(first, orange), g0 = columns(first, green);
  const auto o1 = columns(last, orange), g1 = columns(last, green);
  ASSERT_FALSE(o0.empty());
  EXPECT_TRUE(g0.empty());
  EXPECT_LT(o0.back(), W / 2);
  ASSERT_FALSE(g1.empty());
  EXPECT_TRUE(o1.empty());
  EXPECT_GT(g1.front(), W / 2);
  EXPECT_THROW(mnav::render_frame(sim.scene(), tr, tr.samples(), W, W), mnav::Error);
}

// What a signal handler or a timed-out run does (cleanup::run_now): the
// temporaries staged so far and the output directories made for them go;
// files already committed stay. A commit after it fails cleanly.
TEST(Outputs, CleanupRemovesStagedTemporariesAndTheirDirectories) {
  namespace fs = std::filesystem;
  const fs::path d = fs::temp_directory_path() / ("mnav-cleanup-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  write_file_atomic((d / "kept.txt").string(), "committed before");
  OutputFiles f;
  f.make_dir((d / "a" / "b").string(), "--out");
  f.add((d / "a" / "b" / "x.txt").string(), "staged");
  f.add((d / "y.txt").string(), "staged too");
  auto temporaries = [&] {
    int n = 0;
    for (const auto& e : fs::recursive_directory_iterator(d))
      n += e.path().filename().string().find(".tmp-") != std::string::npos;
    return n;
  };
  EXPECT_EQ(temporaries(), 2);
  cleanup::run_now();
  EXPECT_EQ(temporaries(), 0);
  EXPECT_FALSE(fs::exists(d / "a"));
  EXPECT_TRUE(fs::exists(d / "kept.txt"));
  EXPECT_THROW(f.commit(), Error);
  EXPECT_FALSE(fs::exists(d / "y.txt"));
  fs::remove_all(d);
}
