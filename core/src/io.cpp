#include "mnav/core/io.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include <unistd.h>

#include "mnav/core/error.hpp"

namespace mnav {

std::string temp_path_for(const std::string& path) {
  // Same directory, so rename() is atomic; pid + counter keep it unique.
  static std::uint64_t counter = 0;
  return path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(++counter);
}

void write_file_atomic(const std::string& path, const std::string& content) {
  const std::string tmp = temp_path_for(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path, "", "cannot write output file");
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw Error(path, "", "write failed (disk full?)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw Error(path, "", "cannot rename temporary file into place: " + ec.message());
  }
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
