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
  std::sort(all.begin(), all.end());
  for (std::size_t k = 0; k + 2 < all.size(); ++k) fs::remove_all(all[k], ec);
}

std::vector<std::string> log_rows_before(const std::string& log_path, int start) {
  // Checked, not trusted (issue 16: a garbage log line).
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
