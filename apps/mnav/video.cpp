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

namespace {

// Whether `file` is a complete container of the kind `ext` names: an MP4
// whose top-level boxes tile the file and include 'moov' (the index ffmpeg
// writes last, missing when the trailer could not be written), or a
// non-empty WebM that starts with the EBML magic.
bool complete_container(const std::string& file, const std::string& ext, std::string& why) {
  std::ifstream in(file, std::ios::binary);
  in.seekg(0, std::ios::end);
  const std::uint64_t total = in ? static_cast<std::uint64_t>(in.tellg()) : 0;
  if (total == 0) {
    why = "empty";
    return false;
  }
  auto read_at = [&](std::uint64_t at, unsigned char* b, std::size_t n) {
    in.clear();
    in.seekg(static_cast<std::streamoff>(at));
    in.read(reinterpret_cast<char*>(b), static_cast<std::streamsize>(n));
    return static_cast<std::size_t>(in.gcount()) == n;
  };
  unsigned char h[16];
  if (ext == ".webm") {
    const bool magic = read_at(0, h, 4) && h[0] == 0x1A && h[1] == 0x45 && h[2] == 0xDF && h[3] == 0xA3;
    if (!magic) why = "not a WebM file (no EBML header)";
    return magic;
  }
  bool moov = false;
  std::uint64_t at = 0;
  while (at + 8 <= total) {
    read_at(at, h, 8);
    std::uint64_t size = std::uint64_t{h[0]} << 24 | std::uint64_t{h[1]} << 16 | std::uint64_t{h[2]} << 8 | h[3];
    const std::string type(reinterpret_cast<const char*>(h + 4), 4);
    if (size == 1) {  // a 64-bit size follows
      if (!read_at(at + 8, h + 8, 8)) break;
      size = 0;
      for (int k = 8; k < 16; ++k) size = size << 8 | h[k];
    } else if (size == 0) {
      size = total - at;  // to the end of the file
    }
    if (size < 8 || size > total - at) {
      why = "truncated (box '" + one_line(type) + "' runs past the end of the file)";
      return false;
    }
    moov = moov || type == "moov";
    at += size;
  }
  if (at != total) why = "truncated (a partial box at the end)";
  else if (!moov) why = "incomplete: no 'moov' index (the encoder could not finish the file)";
  return at == total && moov;
}

}  // namespace

void stage_video(OutputFiles& files, const std::string& path, const Scene& scene, const Trajectory& tr, double fps,
                 int size) {
  namespace fs = std::filesystem;
  check_video_args(path, fps, size);
  const std::string ext = fs::path(path).extension().string();
  const std::vector<std::string> codec = ext == ".mp4"
      ? std::vector<std::string>{"-c:v", "libx264", "-pix_fmt", "yuv420p", "-f", "mp4"}
      : std::vector<std::string>{"-c:v", "libvpx-vp9", "-pix_fmt", "yuv420p", "-f", "webm"};
  if (tr.samples() == 0) throw Error(path, "--video", "nothing was recorded");
  const std::string ffmpeg = find_on_path("ffmpeg");
  std::error_code ec;

  const std::string tmp = path + ".tmp-" + std::to_string(::getpid()) + ext;
  const std::string log = path + ".tmp-" + std::to_string(::getpid()) + ".log";
  cleanup::add_file(tmp);
  cleanup::add_file(log);
  auto remove_temporaries = [&] {
    fs::remove(tmp, ec);
    fs::remove(log, ec);
    cleanup::remove_file(tmp);
    cleanup::remove_file(log);
  };
  // Both temporaries are made here first, so that a directory we cannot
  // write to is reported as such, naming the file.
  for (const std::string& f : {tmp, log}) {
    const int fd = ::open(f.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
      const std::string why = std::strerror(errno);
      remove_temporaries();
      throw Error(f, "--video", "cannot create the video's temporary file: " + why);
    }
    ::close(fd);
  }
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
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    const std::string why = std::strerror(errno);
    remove_temporaries();
    throw Error(path, "--video", "pipe: " + why);
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[0], 0);
  posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  // The encoder gets the default signal mask and dispositions: the tool
  // blocks SIGINT and SIGTERM in its threads (cleanup::handle_termination_signals).
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, ffmpeg.c_str(), &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  ::close(fds[0]);
  if (rc != 0) {
    ::close(fds[1]);
    remove_temporaries();
    throw Error(path, "--video", "cannot start " + ffmpeg + ": " + std::strerror(rc));
  }
  cleanup::add_child(pid);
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
  cleanup::remove_child(pid);
  // ffmpeg can exit 0 after failing to write its trailer (a full disk): its
  // error log and the file itself are checked as well as its status.
  std::string first;
  {
    std::ifstream in(log);
    std::getline(in, first);
  }
  std::string why;
  const bool exited_ok = !write_failed && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (!exited_ok || !first.empty() || !complete_container(tmp, ext, why)) {
    remove_temporaries();
    std::string msg = exited_ok ? "ffmpeg reported an error" : "ffmpeg failed";
    if (!first.empty()) msg += ": " + one_line(first);
    else if (!why.empty()) msg += ": " + why;
    if (exited_ok && first.empty()) msg = "the encoded video is " + why;
    throw Error(path, "--video", msg);
  }
  fs::remove(log, ec);
  cleanup::remove_file(log);
  cleanup::remove_file(tmp);  // adopt() registers it again
  files.adopt(path, tmp);
}

}  // namespace mnav::app
