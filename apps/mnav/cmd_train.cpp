// mnav train CONFIG.yaml --out DIR [--resume] [--threads N] [--quiet]
#include "cli.hpp"
#include "mnav/core/error.hpp"
#if MNAV_HAVE_POLICIES
#include "mnav/policies/policies.hpp"
#endif

namespace mnav::app {

int cmd_train(const std::vector<std::string>& argv) {
  Args a(argv, {"--resume", "--quiet"}, {"--out", "--threads"}, {});
  if (a.positional().size() != 1) throw Error("", "CONFIG", "mnav train needs one configuration file");
#if !MNAV_HAVE_POLICIES
  throw Error("", "train", "this mnav was built without the policies module (MNAV_SKIP_MODULES)");
#else
  policies::TrainOptions o;
  o.config = a.positional()[0];
  if (!a.get("--out")) throw Error("", "--out", "missing (the training output directory)");
  o.out_dir = *a.get("--out");
  o.resume = a.has("--resume");
  o.quiet = a.has("--quiet");
  o.threads = static_cast<int>(a.get_int("--threads", 0, 1, 64));
  o.registries = &registries();
  policies::train(o);
  return 0;
#endif
}

}  // namespace mnav::app
