// The fuzzing harness (docs/reliability.md, "Fuzzing"): one program, one
// target per input format. Each target takes bytes and must either accept
// them or refuse them with mnav::Error; anything else (another exception, a
// crash, a sanitizer report) is a finding.
//
//   mnav_fuzz TARGET [--corpus DIR] [--runs N] [--seconds S] [--seed K]
//                    [--crashes DIR]
//
// replays every file of the corpus, then mutates corpus entries (seeded:
// the same seed makes the same inputs) for N runs or S seconds. A finding
// is written to the crashes directory (default .) as crash-TARGET-HASH and
// the program exits 1 (an unexpected exception) or dies (a crash). The
// targets also have libFuzzer's entry point shape (bytes in, 0 out), so a
// clang build with -fsanitize=fuzzer can drive them too.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include "mnav/core/error.hpp"
#include "mnav/core/parallel.hpp"
#include "mnav/core/rng.hpp"
#include "targets.hpp"

namespace fs = std::filesystem;

namespace {

// The input being run, for the watchdog: an input that takes longer than
// kTimeout seconds is a finding too (saved as timeout-TARGET).
const std::string* g_current = nullptr;
std::string g_timeout_file;
// Sanitized builds stretch the parsers' deadlines and this watchdog alike.
const unsigned kTimeout = static_cast<unsigned>(10.0 * mnav::deadline_scale());

void on_alarm(int) {
  const int fd = ::open(g_timeout_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0 && g_current) {
    [[maybe_unused]] const auto w = ::write(fd, g_current->data(), g_current->size());
    ::close(fd);
  }
  static const char msg[] = "mnav_fuzz: an input ran longer than the timeout (saved as timeout-TARGET)\n";
  [[maybe_unused]] const auto w = ::write(2, msg, sizeof msg - 1);
  ::_exit(1);
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (char c : s) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return h;
}

// One mutation of `in`: bit flips, byte edits, insertions and deletions,
// copies of a span within the input or from another corpus entry, and
// tokens of the format's dictionary.
std::string mutate(std::string in, const std::vector<std::string>& corpus, const std::vector<std::string>& dict,
                   mnav::Rng& rng) {
  const int n = 1 + static_cast<int>(rng.below(4));
  for (int k = 0; k < n; ++k) {
    const std::size_t len = in.size();
    const std::size_t at = len ? rng.below(len) : 0;
    switch (rng.below(8)) {
      case 0:
        if (len) in[at] = static_cast<char>(in[at] ^ (1 << rng.below(8)));
        break;
      case 1:
        if (len) in[at] = static_cast<char>(rng.below(256));
        break;
      case 2:
        in.insert(at, 1, static_cast<char>(rng.below(256)));
        break;
      case 3:
        if (len) in.erase(at, 1 + rng.below(std::min<std::size_t>(len - at, 16)));
        break;
      case 4:
        if (len) {
          const std::size_t from = rng.below(len), span = 1 + rng.below(std::min<std::size_t>(len - from, 32));
          in.insert(rng.below(len + 1), in.substr(from, span));
        }
        break;
      case 5:
        if (!corpus.empty()) {
          const std::string& o = corpus[rng.below(corpus.size())];
          if (!o.empty()) {
            const std::size_t from = rng.below(o.size());
            in.insert(at, o.substr(from, 1 + rng.below(std::min<std::size_t>(o.size() - from, 64))));
          }
        }
        break;
      default:
        if (!dict.empty()) {
          const std::string& t = dict[rng.below(dict.size())];
          if (rng.below(2) && len) in.replace(at, std::min<std::size_t>(t.size(), len - at), t);
          else in.insert(at, t);
        }
        break;
    }
  }
  if (in.size() > 1 << 16) in.resize(1 << 16);
  return in;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: mnav_fuzz TARGET [--corpus DIR] [--runs N] [--seconds S] [--seed K] [--crashes DIR]\n"
                         "targets:");
    for (const auto& t : mnav::fuzz::targets()) std::fprintf(stderr, " %s", t.name);
    std::fprintf(stderr, "\n");
    return 2;
  }
  const std::string name = argv[1];
  const mnav::fuzz::Target* target = nullptr;
  for (const auto& t : mnav::fuzz::targets())
    if (name == t.name) target = &t;
  if (!target) {
    std::fprintf(stderr, "mnav_fuzz: unknown target '%s'\n", name.c_str());
    return 2;
  }
  std::string corpus_dir, crashes = ".";
  long long runs = 0;
  double seconds = 0;
  std::uint64_t seed = 1;
  for (int k = 2; k + 1 < argc; k += 2) {
    const std::string o = argv[k], v = argv[k + 1];
    if (o == "--corpus") corpus_dir = v;
    else if (o == "--runs") runs = std::stoll(v);
    else if (o == "--seconds") seconds = std::stod(v);
    else if (o == "--seed") seed = std::stoull(v);
    else if (o == "--crashes") crashes = v;
    else {
      std::fprintf(stderr, "mnav_fuzz: unknown option '%s'\n", o.c_str());
      return 2;
    }
  }
  std::vector<std::string> corpus;
  if (!corpus_dir.empty()) {
    std::error_code ec;
    if (!fs::is_directory(corpus_dir, ec)) {
      std::fprintf(stderr, "mnav_fuzz: %s: corpus directory not found\n", corpus_dir.c_str());
      return 2;
    }
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(corpus_dir))
      if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      std::ifstream in(f, std::ios::binary);
      corpus.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
  }
  if (corpus.empty()) corpus.emplace_back();
  mnav::fuzz::Context ctx;
  target->setup(ctx);
  long long done = 0, refused = 0;
  g_timeout_file = crashes + "/timeout-" + name;
  std::signal(SIGALRM, on_alarm);
  auto one = [&](const std::string& input) {
    g_current = &input;
    ::alarm(kTimeout);
    try {
      if (!target->run(ctx, input)) ++refused;
    } catch (const std::exception& e) {
      const std::string file = crashes + "/crash-" + name + "-" + std::to_string(fnv1a(input));
      std::ofstream(file, std::ios::binary) << input;
      std::fprintf(stderr, "mnav_fuzz: %s: unexpected exception: %s (input saved as %s)\n", name.c_str(), e.what(),
                   file.c_str());
      std::exit(1);
    }
    ::alarm(0);
    ++done;
  };
  for (const auto& c : corpus) one(c);
  const long long replayed = done;
  mnav::Rng rng(seed, 7);
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  while ((runs > 0 && done - replayed < runs) || (seconds > 0 && elapsed() < seconds)) {
    one(mutate(corpus[rng.below(corpus.size())], corpus, target->dictionary, rng));
  }
  std::printf("mnav_fuzz %s: %lld inputs (%lld from the corpus), %lld refused with mnav::Error, no finding\n",
              name.c_str(), done, replayed, refused);
  return 0;
}
