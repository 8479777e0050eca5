#pragma once
// The sweep's use of MPI, kept behind this small class so the rest of the sweep does
// not depend on it and a build without MPI works the same on one machine.
//
// MPI is only initialised when the process was started by an MPI launcher (mpirun /
// mpiexec / srun --mpi=...; detected from the launcher's environment), so a plain
// `wetdem sweep` never touches it. Under a launcher, rank 0 plans the sweep and
// broadcasts the plan (run names and their config texts: the other ranks need nothing
// but the shared output directory), each rank runs its share, and rank 0 writes
// sweep.csv after all have finished. A build without MPI that finds itself under a
// launcher with more than one rank refuses to start, rather than run K copies of the
// same sweep into the same directory.
#include <string>

namespace wetdem::sweep {

class MpiSession {
 public:
  /// Initialise MPI if launched by an MPI launcher. Throws InputError if launched with
  /// several ranks by a build without MPI.
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  bool active() const { return size_ > 1; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  /// Rank 0's string on every rank.
  std::string broadcast(const std::string& s) const;
  /// The largest v over the ranks (a barrier too).
  int max_over_ranks(int v) const;

  /// Whether this build has MPI.
  static bool compiled();
  /// The number of ranks a launcher's environment announces (0: not launched by one).
  static int launcher_size();

 private:
  int rank_ = 0, size_ = 1;
  bool initialised_ = false;
};

}  // namespace wetdem::sweep
