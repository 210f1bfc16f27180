#include "train_dir.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include "mnav/core/error.hpp"
#include "mnav/core/io.hpp"
#include "mnav/render/render.hpp"
#include "train_config.hpp"

namespace mnav::policies::detail {

namespace fs = std::filesystem;

DirLock::DirLock(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir, "--out", "cannot create directory: " + ec.message());
  const std::string path = (fs::path(dir) / ".lock").string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(path, "", std::string("cannot open lock file: ") + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    throw Error(dir, "--out", "another mnav train is using this directory (lock held on .lock)");
  }
}

DirLock::~DirLock() { ::close(fd_); }

std::string checkpoint_to_resume(const fs::path& root) {
  const fs::path latest = root / "latest";
  std::string name;
  {
    std::ifstream in(latest);
    if (in && !(in >> name)) throw Error(latest.string(), "", "empty (expected a checkpoint's name)");
  }
  if (name.empty()) {
    // The newest complete checkpoint, if any (a .tmp one is incomplete):
    // nothing is lost that a run from the start would not recompute exactly.
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(root, ec)) {
      const std::string f = e.path().filename().string();
      if (e.is_directory() && f.rfind("ckpt-", 0) == 0 && e.path().extension() != ".tmp" && f > name) name = f;
    }
    return name;
  }
  if (name.find('/') != std::string::npos || name.rfind("ckpt-", 0) != 0)
    throw Error(latest.string(), "", "'" + name + "' is not a checkpoint name");
  return name;
}

void commit_checkpoint(const fs::path& root, const std::string& name) {
  write_file_atomic((root / "latest").string(), name + "\n");
  std::error_code ec;
  std::vector<fs::path> all;
  for (const auto& e : fs::directory_iterator(root, ec))
    if (e.is_directory() && e.path().filename().string().rfind("ckpt-", 0) == 0 && e.path().extension() != ".tmp")
      all.push_back(e.path());
  // Only checkpoints older than this one go, and the newest of those stays:
  // one with a later name (another run's, in a directory reused by hand) is
  // never taken for an old one of this run's.
  std::vector<fs::path> older;
  for (const auto& p : all)
    if (p.filename().string() < name) older.push_back(p);
  std::sort(older.begin(), older.end());
  for (std::size_t k = 0; k + 1 < older.size(); ++k) fs::remove_all(older[k], ec);
}

void check_fresh_directory(const std::string& out) {
  const fs::path root = fs::path(out) / "checkpoints";
  std::error_code ec;
  std::string found;
  for (const auto& e : fs::directory_iterator(root, ec)) {
    const std::string f = e.path().filename().string();
    if (f == "latest" || f.rfind("ckpt-", 0) == 0) {
      found = "checkpoints/" + f;
      break;
    }
  }
  if (found.empty() && fs::exists(fs::path(out) / "log.csv", ec)) found = "log.csv";
  if (!found.empty())
    throw Error(out, "--out",
                "holds another training run (" + found +
                    "); continue it with --resume, or train into a new or empty directory");
}

namespace {
// Where `a` and `b` first differ, as a field path ("ppo.lr",
// "stages[1].scenes[0].agents"); "" when they are equal.
std::string first_difference(const nlohmann::json& a, const nlohmann::json& b, const std::string& path,
                             std::string& was, std::string& now) {
  if (a.is_object() && b.is_object()) {
    std::vector<std::string> keys;
    for (auto it = a.begin(); it != a.end(); ++it) keys.push_back(it.key());
    for (auto it = b.begin(); it != b.end(); ++it)
      if (!a.contains(it.key())) keys.push_back(it.key());
    for (const auto& k : keys) {
      const std::string sub = path.empty() ? k : path + "." + k;
      if (!a.contains(k) || !b.contains(k)) {
        was = a.contains(k) ? a[k].dump() : "absent";
        now = b.contains(k) ? b[k].dump() : "absent";
        return sub;
      }
      if (auto d = first_difference(a[k], b[k], sub, was, now); !d.empty()) return d;
    }
    return "";
  }
  if (a.is_array() && b.is_array()) {
    for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k)
      if (auto d = first_difference(a[k], b[k], path + "[" + std::to_string(k) + "]", was, now); !d.empty())
        return d;
    if (a.size() == b.size()) return "";
    was = std::to_string(a.size()) + " entries";
    now = std::to_string(b.size()) + " entries";
    return path;
  }
  if (a == b) return "";
  was = a.dump();
  now = b.dump();
  return path.empty() ? "configuration" : path;
}
}  // namespace

nlohmann::json resume_key(const TrainConfig& c, int iteration, const nlohmann::json& obs) {
  using nlohmann::json;
  json k;
  k["network"] = c.network;
  k["init"] = c.init;
  k["seed"] = c.seed;
  k["envs"] = c.envs;
  k["horizon"] = c.horizon;
  k["obs"] = obs;
  k["ppo"] = {{"lr", c.lr},         {"gamma", c.gamma},
              {"lambda", c.lambda}, {"clip", c.clip},
              {"entropy", c.entropy}, {"value_coef", c.value_coef},
              {"max_grad_norm", c.max_grad_norm}, {"init_log_std", c.init_log_std},
              {"epochs", c.epochs}, {"minibatch", c.minibatch}};
  k["reward"] = {{"arrival", c.r_arrival},     {"collision", c.r_collision},
                 {"approaching", c.r_approaching}, {"smooth", c.r_smooth},
                 {"smooth_threshold", c.smooth_threshold}, {"proximity", c.r_proximity},
                 {"proximity_distance", c.proximity_distance},
                 {"approach", c.approach_path ? "path" : "straight"}};
  k["expert"] = {{"policy", c.expert.policy}, {"params", c.expert.params}};
  k["guard"] = c.guard;
  // The stages the finished iterations ran in. The last one's length may
  // change (a recipe is lengthened or cut short), but not below what it ran.
  json st = json::array();
  if (iteration > 0) {
    const std::size_t last = c.stage_of(iteration - 1);
    for (std::size_t s = 0; s <= last && s < c.stages.size(); ++s) {
      const Stage& g = c.stages[s];
      json j;
      if (s < last) j["iterations"] = g.iterations;
      else j["iterations_done"] = iteration - c.stage_start(s);
      j["envs"] = g.envs;
      j["horizon"] = g.horizon;
      j["lr"] = g.lr;
      j["imitation"] = g.imitation ? json{{"beta", g.beta}, {"beta_end", g.beta_end}, {"anneal", g.anneal}} : json();
      j["bc"] = g.bc;
      if (g.emphasis > 0.0) j["emphasis"] = g.emphasis;
      if (g.self_guard > 0.0) j["self_guard"] = g.self_guard;
      j["critic_only"] = g.critic_only;
      // Recorded where it is not the run's default, so that keys written
      // before stages could choose it still match.
      if (g.approach_path != c.approach_path) j["approach"] = g.approach_path ? "path" : "straight";
      if (g.approach_path && !c.obs.guide) j["approach_clearance"] = g.approach_clearance;
      json sc = json::array();
      for (const auto& m : g.scenes) sc.push_back({{"family", m.family}, {"agents", m.agents}, {"weight", m.weight}});
      j["scenes"] = sc;
      st.push_back(j);
    }
  }
  k["stages"] = st;
  return k;
}

void check_resume_key(const nlohmann::json& saved, const TrainConfig& c, int iteration, const nlohmann::json& obs,
                      const std::string& checkpoint) {
  if (iteration > 0) {
    const std::size_t last = c.stage_of(iteration - 1);
    const int done = iteration - c.stage_start(last);
    if (c.stages[last].iterations < done)
      throw Error(c.source, "stages[" + std::to_string(last) + "].iterations",
                  std::to_string(c.stages[last].iterations) + " is fewer than the " + std::to_string(done) +
                      " the run being resumed has done in this stage (" + checkpoint + ")");
  }
  std::string was, now;
  const std::string field = first_difference(saved, resume_key(c, iteration, obs), "", was, now);
  if (!field.empty())
    throw Error(c.source, field,
                "differs from the run being resumed (" + checkpoint + ": " + was + ", now " + now +
                    "), so it would not continue exactly; restore it, or train into a new directory");
}

std::vector<std::string> log_rows_before(const std::string& log_path, int start) {
  // Checked, not trusted (a garbage log line).
  std::vector<std::string> rows;
  std::ifstream log(log_path);
  std::string line;
  std::getline(log, line);  // the header
  for (int row = 2; std::getline(log, line); ++row) {
    if (line.empty()) continue;
    const std::string first = line.substr(0, line.find(','));
    char* end = nullptr;
    errno = 0;
    const long long k = std::strtoll(first.c_str(), &end, 10);
    if (first.empty() || *end != '\0' || errno != 0 || k < 0)
      throw Error(log_path, "line " + std::to_string(row), "not a log row (its first field is not an iteration)");
    if (k < start) rows.push_back(line);
  }
  return rows;
}

void write_log(const std::string& out, const std::vector<std::string>& rows) {
  std::string s =
      "iteration,stage,agent_steps,agent_steps_per_s,mean_return,success_rate,collision_rate,episodes,"
      "policy_loss,value_loss,entropy,approx_kl,seconds,imitation_loss\n";
  for (const auto& r : rows) s += r + "\n";
  write_file_atomic((fs::path(out) / "log.csv").string(), s);
}

void plot_log(const std::string& out, const std::string& title, const std::vector<std::string>& rows) {
  CurveSeries ret{"mean episode return", {}, {}}, succ{"success rate x 10", {}, {}};
  for (const auto& r : rows) {
    std::vector<std::string> f;
    std::stringstream ss(r);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    if (f.size() < 6) continue;
    const double it = std::stod(f[0]);
    ret.x.push_back(it);
    ret.y.push_back(f[4] == "nan" ? NAN : std::stod(f[4]));
    succ.x.push_back(it);
    succ.y.push_back(f[5] == "nan" ? NAN : 10.0 * std::stod(f[5]));
  }
  write_curve_png((fs::path(out) / "reward.png").string(), title, "iteration", {ret, succ});
}

}  // namespace mnav::policies::detail
