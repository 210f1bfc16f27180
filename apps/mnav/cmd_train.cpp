// mnav train CONFIG.yaml --out DIR [--resume] [--threads N] [--quiet]
#include "cli.hpp"
#include "distributed.hpp"
#include "mnav/core/error.hpp"
#if MNAV_HAVE_POLICIES
#include "mnav/policies/policies.hpp"
#endif

namespace mnav::app {

#if MNAV_HAVE_POLICIES
namespace {

// The trainer's collective steps over this job's MPI ranks.
class Ranks final : public policies::Collective {
 public:
  int rank() const override { return dist::world().rank; }
  int size() const override { return dist::world().size; }
  void sum(double* data, std::size_t n) override { dist::sum(data, n); }
  void sum(float* data, std::size_t n) override { dist::sum(data, n); }
  std::vector<std::string> all_gather(const std::string& mine) override { return dist::all_gather(mine); }
};

}  // namespace
#endif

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
  Ranks ranks;
  if (dist::world().size > 1) {
    // Data-parallel: the ranks share every update, so a rank that fails
    // ends the job at once; rank 0 writes the directory.
    dist::abort_on_failure();
    o.collective = &ranks;
  }
  policies::train(o);
  return 0;
#endif
}

}  // namespace mnav::app
