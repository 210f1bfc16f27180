// mnav: run, compare and benchmark multi-robot navigation policies.
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "cli.hpp"
#include "mnav/core/error.hpp"

namespace {

const char* kUsage =
    "usage: mnav [--plugin FILE]... COMMAND [ARGS]\n"
    "\n"
    "commands:\n"
    "  run SCENARIO.yaml [--policy NAME] [--param K=V]... [--seed N] [--threads N] [--out DIR]\n"
    "      run one episode, print the metrics; with --out write metrics.json,\n"
    "      trajectories.csv and trajectories.png\n"
    "  compare [SCENARIO.yaml] [--policies A,B,...] [--seed N] [--out DIR]\n"
    "      run several policies on one scenario (default: the embedded one)\n"
    "  bench [--policies A,B] [--families F,G] [--agents N,M] [--seeds K] [--threads N] [--out DIR]\n"
    "      policies x families x agent counts x seeds; tables like the paper's II and III\n"
    "  scenario FAMILY --agents N [--seed S] [--policy NAME]\n"
    "      write a benchmark scenario (circle, corridor, room, random, evacuation) to stdout\n"
    "  observe SCENARIO.yaml --agent I [--map global-map|local-map] [--cells N] [--extent M]\n"
    "          [--steps K] [--policy P] --out DIR\n"
    "      after K steps write what agent I sees: scan.csv, map.csv and observe.png\n"
    "  train CONFIG.yaml --out DIR [--resume] [--threads N] [--quiet]\n"
    "      PPO training of local-drl / deepmnavigate; checkpoints in DIR/checkpoints\n"
    "  plugins\n"
    "      list registered policies, map encoders and sensors with their parameters\n"
    "\n"
    "Plugins are also loaded from the directories in MNAV_PLUGIN_PATH.\n"
    "Exit status: 0 success, 2 bad input (one line on stderr names the file and field).\n";

}  // namespace

int main(int argc, char** argv) {
  // A file-size limit (ulimit -f) makes a write fail with EFBIG, reported as
  // one error line, instead of killing the process.
  std::signal(SIGXFSZ, SIG_IGN);
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    // Global options before the command.
    std::vector<std::string> plugins;
    std::size_t i = 0;
    while (i < args.size() && args[i].rfind("--", 0) == 0) {
      if (args[i] == "--help" || args[i] == "-h") {
        std::fputs(kUsage, stdout);
        return 0;
      }
      if (args[i] == "--plugin" && i + 1 < args.size()) {
        plugins.push_back(args[i + 1]);
        i += 2;
      } else if (args[i].rfind("--plugin=", 0) == 0) {
        plugins.push_back(args[i].substr(9));
        ++i;
      } else {
        throw mnav::Error("", args[i], "unknown option before the command (see mnav --help)");
      }
    }
    if (i >= args.size()) throw mnav::Error("", "", "no command given (see mnav --help)");
    const std::string cmd = args[i];
    std::vector<std::string> rest(args.begin() + static_cast<std::ptrdiff_t>(i) + 1, args.end());
    // --plugin may also follow the command.
    for (std::size_t k = 0; k < rest.size();) {
      if (rest[k] == "--plugin" && k + 1 < rest.size()) {
        plugins.push_back(rest[k + 1]);
        rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(k), rest.begin() + static_cast<std::ptrdiff_t>(k) + 2);
      } else if (rest[k].rfind("--plugin=", 0) == 0) {
        plugins.push_back(rest[k].substr(9));
        rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(k));
      } else {
        ++k;
      }
    }
    mnav::app::load_plugins(plugins);
    if (cmd == "run") return mnav::app::cmd_run(rest);
    if (cmd == "compare") return mnav::app::cmd_compare(rest);
    if (cmd == "bench") return mnav::app::cmd_bench(rest);
    if (cmd == "scenario") return mnav::app::cmd_scenario(rest);
    if (cmd == "plugins") return mnav::app::cmd_plugins(rest);
    if (cmd == "observe") return mnav::app::cmd_observe(rest);
    if (cmd == "train") return mnav::app::cmd_train(rest);
    if (cmd == "help") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    throw mnav::Error("", cmd, "unknown command (run, compare, bench, scenario, observe, train, plugins)");
  } catch (const mnav::Error& e) {
    std::fprintf(stderr, "mnav: error: %s\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "mnav: error: out of memory (input too large?)\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mnav: error: %s\n", mnav::one_line(e.what()).c_str());
    return 2;
  } catch (...) {
    std::fprintf(stderr, "mnav: error: unexpected exception of a non-standard type\n");
    return 2;
  }
}
