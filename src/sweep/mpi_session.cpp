// MPI for the sweep (see mpi_session.hpp); everything MPI is behind WETDEM_HAVE_MPI, so a
// build without MPI compiles the same file and refuses only a multi-rank launch.
#include "sweep/mpi_session.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "core/error.hpp"

#ifdef WETDEM_HAVE_MPI
#include <mpi.h>
#endif

namespace wetdem::sweep {

namespace {

int env_int(const char* name) {
  const char* v = std::getenv(name);
  if (!v || !*v) return 0;
  return std::atoi(v);
}

}  // namespace

bool MpiSession::compiled() {
#ifdef WETDEM_HAVE_MPI
  return true;
#else
  return false;
#endif
}

int MpiSession::launcher_size() {
  // Open MPI's mpirun, MPICH/Intel hydra and Slurm's PMI-2, PMIx (srun --mpi=pmix)
  if (int n = env_int("OMPI_COMM_WORLD_SIZE"); n > 0) return n;
  if (int n = env_int("PMI_SIZE"); n > 0) return n;
  if (std::getenv("PMIX_RANK")) {
    if (int n = env_int("SLURM_STEP_NUM_TASKS"); n > 0) return n;
    if (int n = env_int("SLURM_NTASKS"); n > 0) return n;
    return 1;
  }
  return 0;
}

MpiSession::MpiSession() {
  const int n = launcher_size();
  if (n == 0) return;
#ifdef WETDEM_HAVE_MPI
  // the ranks fork/exec their runs; Open MPI warns about fork() unless told it is fine
  ::setenv("OMPI_MCA_mpi_warn_on_fork", "0", 0);
  int flag = 0;
  MPI_Initialized(&flag);
  if (!flag) {
    if (MPI_Init(nullptr, nullptr) != MPI_SUCCESS) throw RuntimeError("MPI_Init failed");
    initialised_ = true;
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
#else
  if (n > 1)
    throw InputError(fmt::format(
        "started by an MPI launcher with {} ranks, but this wetdem was built without MPI, so every rank would run the "
        "whole sweep into the same directory. Rebuild with MPI (apt install libopenmpi-dev; cmake -DWETDEM_MPI=ON) or "
        "run "
        "on one machine with `wetdem sweep SWEEP.toml --jobs N`",
        n));
#endif
}

MpiSession::~MpiSession() {
#ifdef WETDEM_HAVE_MPI
  if (initialised_) MPI_Finalize();
#endif
}

std::string MpiSession::broadcast(const std::string& s) const {
#ifdef WETDEM_HAVE_MPI
  if (size_ > 1) {
    unsigned long long len = s.size();
    MPI_Bcast(&len, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
    std::string out = rank_ == 0 ? s : std::string(len, '\0');
    // in chunks: MPI counts are int
    const unsigned long long chunk = 1ull << 30;
    for (unsigned long long off = 0; off < len; off += chunk) {
      const int n = static_cast<int>(std::min(chunk, len - off));
      MPI_Bcast(out.data() + off, n, MPI_CHAR, 0, MPI_COMM_WORLD);
    }
    return out;
  }
#endif
  return s;
}

int MpiSession::max_over_ranks(int v) const {
#ifdef WETDEM_HAVE_MPI
  if (size_ > 1) {
    // wait for the other ranks without spinning: a blocking collective polls a core at
    // 100% while the other ranks' runs still need the CPUs of this node
    MPI_Request req;
    MPI_Ibarrier(MPI_COMM_WORLD, &req);
    for (int done = 0;;) {
      MPI_Test(&req, &done, MPI_STATUS_IGNORE);
      if (done) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    int out = v;
    MPI_Allreduce(&v, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    return out;
  }
#endif
  return v;
}

}  // namespace wetdem::sweep
