// mnav: run, compare and benchmark multi-robot navigation policies.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "cli.hpp"
#include "distributed.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/provenance.hpp"
#include "mnav/core/io.hpp"
#include "mnav/core/plugin_loader.hpp"

namespace {

#if !MNAV_FULL_TOOL
// The commands that need the learned policies' code itself (training,
// saliency, recording their observations) run in mnav-learned, the same tool with every family linked:
// beside this executable (the build tree) or in ../libexec/mnav (an
// install). Everything else starts without libtorch.
[[noreturn]] void exec_learned_tool(char** argv, const std::string& cmd) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  std::vector<fs::path> candidates;
  if (!ec) {
    candidates.push_back(self.parent_path() / "mnav-learned");
    candidates.push_back(self.parent_path().parent_path() / "libexec" / "mnav" / "mnav-learned");
  }
  for (const auto& c : candidates)
    if (fs::is_regular_file(c, ec)) {
      const std::string path = c.string();
      execv(path.c_str(), argv);
      throw mnav::Error(path, "", std::string("cannot start it: ") + std::strerror(errno));
    }
  throw mnav::Error("", cmd, "needs mnav-learned (the tool with the learned policies), found neither beside mnav "
                             "nor in ../libexec/mnav (this mnav was built without the policies module?)");
}
#endif

// `mnav plugins --write-manifest MODULE.so`: MODULE.manifest.json beside it,
// from the module's own registration (a fresh Registries: nothing else is
// loaded). Build steps call it; see docs/plugins.md, "Manifests".
int write_manifest(const std::vector<std::string>& rest) {
  if (rest.size() != 2) throw mnav::Error("", "--write-manifest", "expected: mnav plugins --write-manifest MODULE.so");
  const std::string& module = rest[1];
  const std::string text = mnav::make_manifest(module);
  mnav::OutputFiles files;
  files.add(mnav::manifest_path(module), text);
  files.commit();
  return 0;
}

}  // namespace


int run_main(int argc, char** argv);

int main(int argc, char** argv) {
  const int status = run_main(argc, argv);
  mnav::cleanup::yield_to_signal();
  mnav::app::dist::finalize();
  return status;
}

namespace {

// One error line; under MPI it names the rank, and the other ranks are
// released from the check they wait in (they stop with status 2, silently).
int report(const std::string& line) {
  mnav::cleanup::yield_to_signal();
  const auto& w = mnav::app::dist::world();
  if (w.size > 1)
    std::fprintf(stderr, "mnav: error: rank %d of %d: %s\n", w.rank, w.size, line.c_str());
  else
    std::fprintf(stderr, "mnav: error: %s\n", line.c_str());
  std::fflush(stderr);
  mnav::app::dist::fail();
  return 2;
}

}  // namespace

int run_main(int argc, char** argv) {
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
      if (args[i] == "--version") {
        std::printf("mnav %s (commit %s)\n", mnav::version(), mnav::git_commit());
        return 0;
      }
      if (args[i] == "--plugin" && i + 1 == args.size()) {
        throw mnav::Error("", "--plugin", "needs a FILE (a plugin module)");
      } else if (args[i] == "--plugin" && i + 1 < args.size()) {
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
      if (rest[k] == "--plugin" && k + 1 == rest.size())
        throw mnav::Error("", "--plugin", "needs a FILE (a plugin module)");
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
    if (cmd == "plugins" && !rest.empty() && rest[0] == "--write-manifest") return write_manifest(rest);
#if !MNAV_FULL_TOOL
    if (cmd == "train" || cmd == "saliency") exec_learned_tool(argv, cmd);
    // Recording what the learned policies see needs their observer.
    if (cmd == "run" && std::find(rest.begin(), rest.end(), "--record-observations") != rest.end())
      exec_learned_tool(argv, "--record-observations");
#endif
    // From here on (after any exec of mnav-learned, which installs its own):
    // SIGINT, SIGTERM and SIGHUP remove the temporaries and stop the encoder.
    mnav::cleanup::handle_termination_signals("mnav");
    // After the signal mask is set (MPI's own threads inherit it).
    mnav::app::dist::init(argc, argv);
    if (mnav::app::dist::world().size > 1 && cmd != "bench" && cmd != "compare" && cmd != "train")
      throw mnav::Error("", "mpirun",
                        "mnav " + cmd + " runs as one process: only bench, compare and train split their work over "
                        "MPI ranks (docs/distributed.md)");
    mnav::app::load_plugins(plugins);
    if (cmd == "run") return mnav::app::cmd_run(rest);
    if (cmd == "compare") return mnav::app::cmd_compare(rest);
    if (cmd == "bench") return mnav::app::cmd_bench(rest);
    if (cmd == "scenario") return mnav::app::cmd_scenario(rest);
    if (cmd == "check") return mnav::app::cmd_check(rest);
    if (cmd == "plugins") return mnav::app::cmd_plugins(rest);
    if (cmd == "observe") return mnav::app::cmd_observe(rest);
    if (cmd == "train") return mnav::app::cmd_train(rest);
#if MNAV_FULL_TOOL && MNAV_HAVE_POLICIES
    if (cmd == "saliency") return mnav::app::cmd_saliency(rest);
#elif MNAV_FULL_TOOL
    if (cmd == "saliency")
      throw mnav::Error("", "saliency", "this mnav was built without the policies module (MNAV_SKIP_MODULES)");
#endif
    if (cmd == "help") {
      std::fputs(mnav::app::usage_text(), stdout);
      return 0;
    }
    throw mnav::Error("", cmd, "unknown command (run, compare, bench, scenario, check, observe, saliency, train, plugins)");
  } catch (const mnav::app::dist::Stopped&) {
    mnav::cleanup::yield_to_signal();
    return 2;
  } catch (const mnav::Error& e) {
    return report(e.what());
  } catch (const std::bad_alloc&) {
    return report("out of memory (input too large?)");
  } catch (const std::exception& e) {
    return report(mnav::one_line(e.what()));
  } catch (...) {
    return report("unexpected exception of a non-standard type");
  }
}
