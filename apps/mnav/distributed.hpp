// The tool's processes under an MPI launcher (mpirun, or mpirun inside a
// Slurm allocation): which rank this is, and the few collective steps the
// commands need (docs/distributed.md). Built without MPI (MNAV_WITH_MPI
// off, or Open MPI not found), the tool is one process; started by a
// launcher with more than one process, it refuses to run instead of letting
// every process write the same outputs.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "mnav/core/metrics.hpp"

namespace mnav::app::dist {

/// This process's place in the job: rank 0 of 1 when not under a launcher.
struct World {
  int rank = 0;
  int size = 1;
};

/// Starts MPI when the process was started by a launcher with more than
/// one process (its environment says so: OMPI_COMM_WORLD_SIZE, PMI_SIZE or
/// PMIX_SIZE), else does nothing. Call once, from main(), before any thread
/// is started. Throws mnav::Error when launched with several processes by
/// a tool built without MPI.
void init(int& argc, char**& argv);
/// Ends MPI (every rank, at the end of main()); nothing when not started.
void finalize() noexcept;
const World& world();
inline bool root() { return world().rank == 0; }

/// Every rank's part of a failure check: true when any rank failed. Each
/// rank calls it at the same points in the same order. A rank that fails
/// between two such points calls fail() instead, which takes part in the
/// next check as "failed" and so releases the other ranks there.
bool any_failed(bool failed);
/// The lowest rank that reported failure at the last any_failed() that
/// returned true (-1 when none).
int failed_rank();
/// For a rank whose command threw: takes part in the check the others are
/// waiting in, so that they stop too (with status 2, and no line of their
/// own: the failing rank prints one line naming itself).
void fail() noexcept;

/// After a command's last collective step (its gather): from here on a
/// failing rank has no one to release, and fail() does nothing (the
/// launcher sees its exit status).
void end_collectives() noexcept;

/// From here on a failure at this rank ends the whole job at once
/// (MPI_Abort, after its line): for commands whose ranks may be anywhere in
/// a long sequence of collective steps (training) when one fails.
void abort_on_failure() noexcept;

/// In place, the element-wise sum over the ranks, the same bits at every
/// rank (reduced at rank 0 in rank order, then broadcast).
void sum(double* data, std::size_t n);
void sum(float* data, std::size_t n);
/// At every rank: every rank's `mine`, in rank order.
std::vector<std::string> all_gather(const std::string& mine);

/// Thrown at a rank that stops because another rank failed: main() ends it
/// with status 2 and no line of its own.
struct Stopped {};

/// any_failed(false), throwing Stopped when another rank failed.
inline void sync() {
  if (any_failed(false)) throw Stopped{};
}

/// At rank 0: every rank's `mine`, in rank order (rank 0's own first); at
/// the other ranks: empty. A collective call (each rank calls it once at
/// the same point).
std::vector<std::string> gather(const std::string& mine);

/// A byte string of values, for gather(): written and read in the same
/// order. Doubles travel as their bits, so every value arrives exactly.
class Pack {
 public:
  void u64(std::uint64_t v);
  void f64(double v);
  void str(const std::string& s);
  const std::string& bytes() const { return b_; }

 private:
  std::string b_;
};

class Unpack {
 public:
  explicit Unpack(const std::string& b) : b_(b) {}
  std::uint64_t u64();
  double f64();
  std::string str();
  bool done() const { return at_ == b_.size(); }

 private:
  void need(std::size_t n) const;
  const std::string& b_;
  std::size_t at_ = 0;
};

/// The outputs a rank other than 0 made for its share, as (path, content),
/// for rank 0 to stage with the rest.
using Files = std::vector<std::pair<std::string, std::string>>;

void put(Pack& p, const Files& f);
Files get_files(Unpack& u);
/// An episode's metrics, every field exactly.
void put(Pack& p, const Metrics& m);
Metrics get_metrics(Unpack& u);

}  // namespace mnav::app::dist
