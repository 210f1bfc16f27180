#include "mnav/core/io.hpp"

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include <unistd.h>

#include "mnav/core/error.hpp"

namespace mnav {

namespace {

std::string temp_path_for(const std::string& path) {
  // Same directory, so rename() is atomic; pid + counter keep it unique
  // (bench writes from several threads).
  static std::atomic<std::uint64_t> counter{0};
  return path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(++counter);
}

// Writes content to a new file `tmp`; on any failure removes it and throws
// naming `path`.
void write_temp(const std::string& tmp, const std::string& path, const std::string& content) {
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(path, "", "cannot write output file");
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  out.close();  // the last buffer reaches the disk here: a full disk fails now
  if (out.fail()) {
    std::remove(tmp.c_str());
    throw Error(path, "", "write failed (disk full or file-size limit?)");
  }
}

}  // namespace

OutputFiles::~OutputFiles() { discard(); }

void OutputFiles::discard() noexcept {
  for (const auto& [target, tmp] : staged_) std::remove(tmp.c_str());
  staged_.clear();
  std::error_code ec;
  for (auto it = made_dirs_.rbegin(); it != made_dirs_.rend(); ++it)
    if (std::filesystem::is_empty(*it, ec)) std::filesystem::remove(*it, ec);
  made_dirs_.clear();
}

void OutputFiles::make_dir(const std::string& dir, const std::string& field) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw Error(dir, field, "exists and is not a directory");
  // Remember each level made here, outermost first.
  std::vector<std::string> missing;
  for (fs::path p = fs::path(dir).lexically_normal(); !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
    missing.push_back(p.string());
    if (p == p.parent_path()) break;
  }
  fs::create_directories(dir, ec);
  if (ec) throw Error(dir, field, "cannot create directory: " + ec.message());
  made_dirs_.insert(made_dirs_.end(), missing.rbegin(), missing.rend());
}

void OutputFiles::add(const std::string& path, const std::string& content) {
  const std::string tmp = temp_path_for(path);
  try {
    write_temp(tmp, path, content);
  } catch (...) {
    discard();
    throw;
  }
  staged_.emplace_back(path, tmp);
}

void OutputFiles::commit() {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const auto& [target, tmp] : staged_)
    if (fs::exists(target, ec) && fs::is_directory(target, ec)) {
      const std::string t = target;
      discard();
      throw Error(t, "", "a directory of this name is in the way of the output file");
    }
  for (std::size_t k = 0; k < staged_.size(); ++k) {
    fs::rename(staged_[k].second, staged_[k].first, ec);
    if (ec) {
      const std::string t = staged_[k].first, why = ec.message();
      staged_.erase(staged_.begin(), staged_.begin() + static_cast<std::ptrdiff_t>(k));
      discard();
      throw Error(t, "", "cannot rename temporary file into place: " + why);
    }
  }
  staged_.clear();
  made_dirs_.clear();
}

void write_file_atomic(const std::string& path, const std::string& content) {
  OutputFiles f;
  f.add(path, content);
  f.commit();
}

std::string trajectory_csv(const Trajectory& tr) {
  std::string s = "t,agent,x,y,theta,v,w,status\n";
  s.reserve(s.size() + tr.x.size() * 56);
  char line[192];
  const std::size_t n = tr.agents;
  for (std::size_t k = 0; k < tr.samples(); ++k) {
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = k * n + i;
      const int len = std::snprintf(line, sizeof line, "%.4f,%zu,%.6g,%.6g,%.6g,%.6g,%.6g,%s\n", tr.t[k], i,
                                    tr.x[j], tr.y[j], tr.theta[j], tr.v[j], tr.w[j], to_string(tr.status[j]));
      s.append(line, static_cast<std::size_t>(len));
    }
  }
  return s;
}

}  // namespace mnav
