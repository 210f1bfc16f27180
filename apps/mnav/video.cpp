// mnav run --video FILE: the recorded run as a video, frames drawn by
// mnav::render_frame (through renderer(): opened on demand) and encoded by
// ffmpeg (Debian's), fed raw RGB through a pipe. Written to a temporary
// file beside FILE and renamed.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "mnav/core/error.hpp"
#include "mnav/core/io.hpp"

extern char** environ;

namespace mnav::app {

namespace {

std::string find_on_path(const std::string& exe) {
  const char* path = std::getenv("PATH");
  std::string list = path ? path : "";
  std::size_t pos = 0;
  while (pos <= list.size()) {
    const std::size_t end = std::min(list.find(':', pos), list.size());
    const std::string dir = list.substr(pos, end - pos);
    pos = end + 1;
    if (dir.empty()) continue;
    const std::string f = dir + "/" + exe;
    if (::access(f.c_str(), X_OK) == 0) return f;
  }
  return "";
}

// Restores the SIGPIPE disposition on scope exit: a dying encoder must
// give a write error here, not kill the tool.
struct IgnorePipe {
  struct sigaction old {};
  IgnorePipe() {
    struct sigaction sa {};
    sa.sa_handler = SIG_IGN;
    sigaction(SIGPIPE, &sa, &old);
  }
  ~IgnorePipe() { sigaction(SIGPIPE, &old, nullptr); }
};

}  // namespace

void check_video_args(const std::string& path, double fps, int size) {
  namespace fs = std::filesystem;
  const std::string ext = fs::path(path).extension().string();
  if (ext != ".mp4" && ext != ".webm") throw Error("", "--video", "'" + path + "': the file name must end in .mp4 or .webm");
  if (!(fps >= 1.0 && fps <= 240.0)) throw Error("", "--fps", "must be in [1, 240] frames per second");
  if (size < 64 || size > 4096 || size % 2) throw Error("", "--video-size", "must be an even number of pixels in [64, 4096]");
  if (find_on_path("ffmpeg").empty()) throw Error("", "--video", "needs ffmpeg on PATH (Debian: apt-get install ffmpeg)");
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw Error(path, "--video", "is a directory");
  const fs::path dir = fs::path(path).parent_path();
  if (!dir.empty() && !fs::is_directory(dir, ec)) throw Error(path, "--video", "its directory does not exist");
  renderer();  // the frames' library
}

void write_video(const std::string& path, const Scene& scene, const Trajectory& tr, double fps, int size) {
  namespace fs = std::filesystem;
  check_video_args(path, fps, size);
  const std::string ext = fs::path(path).extension().string();
  const std::vector<std::string> codec = ext == ".mp4"
      ? std::vector<std::string>{"-c:v", "libx264", "-pix_fmt", "yuv420p", "-f", "mp4"}
      : std::vector<std::string>{"-c:v", "libvpx-vp9", "-pix_fmt", "yuv420p", "-f", "webm"};
  if (tr.samples() == 0) throw Error("", "--video", "nothing was recorded");
  const std::string ffmpeg = find_on_path("ffmpeg");
  std::error_code ec;

  const std::string tmp = path + ".tmp-" + std::to_string(::getpid()) + ext;
  const std::string log = path + ".tmp-" + std::to_string(::getpid()) + ".log";
  char fps_text[32], size_text[32];
  std::snprintf(fps_text, sizeof fps_text, "%.6g", fps);
  std::snprintf(size_text, sizeof size_text, "%dx%d", size, size);
  std::vector<std::string> args = {ffmpeg, "-hide_banner", "-loglevel", "error", "-nostdin", "-y",
                                   "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", size_text, "-r", fps_text,
                                   "-i", "pipe:0"};
  args.insert(args.end(), codec.begin(), codec.end());
  args.push_back(tmp);
  std::vector<char*> argv;
  for (auto& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);

  int fds[2];
  if (::pipe(fds) != 0) throw Error("", "--video", std::string("pipe: ") + std::strerror(errno));
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[0], 0);
  posix_spawn_file_actions_addclose(&fa, fds[1]);
  posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, ffmpeg.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(fds[0]);
  auto cleanup = [&] {
    fs::remove(tmp, ec);
    fs::remove(log, ec);
  };
  if (rc != 0) {
    ::close(fds[1]);
    cleanup();
    throw Error("", "--video", "cannot start " + ffmpeg + ": " + std::strerror(rc));
  }
  bool write_failed = false;
  {
    IgnorePipe guard;
    for (std::size_t k = 0; k < tr.samples() && !write_failed; ++k) {
      const auto rgb = renderer().render_frame(scene, tr, k, size, size);
      const std::uint8_t* p = rgb.data();
      std::size_t left = rgb.size();
      while (left > 0) {
        const ssize_t w = ::write(fds[1], p, left);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) {
          write_failed = true;
          break;
        }
        p += w;
        left -= static_cast<std::size_t>(w);
      }
    }
    ::close(fds[1]);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (write_failed || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string first;
    std::ifstream in(log);
    std::getline(in, first);
    cleanup();
    throw Error("", "--video", "ffmpeg failed" + (first.empty() ? std::string() : ": " + one_line(first)));
  }
  fs::remove(log, ec);
  fs::rename(tmp, path, ec);
  if (ec) {
    cleanup();
    throw Error(path, "--video", "cannot write: " + ec.message());
  }
}

}  // namespace mnav::app
