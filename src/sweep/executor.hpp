#pragma once
// Runs of a sweep as child processes of this one, N at a time: each is the same wetdem
// binary (`/proc/self/exe run RUN/sweep_config.toml --out RUN -q`, or `run --resume RUN
// -q`), so a crash, a NaN or a memory blow-up in one run cannot take the sweep down, and
// every run writes exactly what a hand-started `wetdem run` would.
//
// Signals: SIGINT/SIGTERM/SIGHUP to the sweep are forwarded to the running children
// (the runner then writes a checkpoint and exits with 128+sig); no new run starts, the
// sweep waits for the children and returns the signal. If the sweep itself is killed
// (SIGKILL, a dead MPI rank), the kernel sends SIGTERM to its children
// (PR_SET_PDEATHSIG), so they checkpoint instead of running on unsupervised.
#include <cstddef>
#include <string>
#include <vector>

#include "sweep/run_state.hpp"

namespace wetdem::sweep {

struct Job {
  std::size_t index = 0;
  std::string name;         ///< run directory name
  std::string dir;          ///< absolute run directory
  std::string config_text;  ///< RUN/sweep_config.toml
  Action action = Action::fresh;
  std::string why;
};

struct JobResult {
  std::size_t index = 0;
  int exit_code = 0;   ///< of the last child (0 for skipped jobs)
  std::string status;  ///< summary.json status afterwards ("" if none)
  double seconds = 0;
};

struct PoolOptions {
  int jobs = 1;
  bool quiet = false;
  std::string exe;        ///< the wetdem binary
  std::string label;      ///< prefix of progress lines ("rank 1: ")
  std::size_t total = 0;  ///< runs in the whole sweep (for "[k/N]")
};

/// Execute the jobs that are not skip, `jobs` at a time. Returns one result per job
/// started. *signal_out is the signal that stopped the pool (0: none).
std::vector<JobResult> run_jobs(const std::vector<Job>& jobs, const PoolOptions& opt, int* signal_out);

/// The command line (argv) a job runs, for messages and tests.
std::vector<std::string> job_argv(const Job& job, const std::string& exe);

/// Absolute path of the running binary (/proc/self/exe, else argv0).
std::string self_exe(const char* argv0);

}  // namespace wetdem::sweep
