// mnav: run, compare and benchmark multi-robot navigation policies.
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "cli.hpp"
#include "mnav/core/error.hpp"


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
        std::fputs(mnav::app::usage_text(), stdout);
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
    // COMMAND --help (or -h) anywhere among its arguments: the command's options.
    for (const auto& r : rest)
      if (r == "--help" || r == "-h") {
        const std::string h = mnav::app::command_help(cmd);
        if (h.empty()) break;  // an unknown command: reported below
        std::fputs(h.c_str(), stdout);
        return 0;
      }
    mnav::app::load_plugins(plugins);
    if (cmd == "run") return mnav::app::cmd_run(rest);
    if (cmd == "compare") return mnav::app::cmd_compare(rest);
    if (cmd == "bench") return mnav::app::cmd_bench(rest);
    if (cmd == "scenario") return mnav::app::cmd_scenario(rest);
    if (cmd == "plugins") return mnav::app::cmd_plugins(rest);
    if (cmd == "observe") return mnav::app::cmd_observe(rest);
    if (cmd == "train") return mnav::app::cmd_train(rest);
    if (cmd == "saliency") return mnav::app::cmd_saliency(rest);
    if (cmd == "help") {
      std::fputs(mnav::app::usage_text(), stdout);
      return 0;
    }
    throw mnav::Error("", cmd, "unknown command (run, compare, bench, scenario, observe, saliency, train, plugins)");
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
