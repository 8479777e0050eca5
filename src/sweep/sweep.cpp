// `wetdem sweep`: plan (parse, expand, validate every run, look at what is already on
// disk), write the plan's files, run what is left — N child processes at a time on this
// machine, or spread over MPI ranks — and write sweep.csv from the runs' summary.json.
// Everything that decides something is in sweep_plan / run_state / sweep_table (pure,
// unit-tested); this file only strings them together. Layout of OUT: docs/sweeps.md.
#include "sweep/sweep.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include "core/error.hpp"
#include "io/files.hpp"
#include "sweep/executor.hpp"
#include "sweep/mpi_session.hpp"
#include "sweep/run_state.hpp"
#include "sweep/sweep_plan.hpp"
#include "sweep/sweep_table.hpp"

namespace wetdem::sweep {

namespace fs = std::filesystem;

namespace {

/// One sweep at a time per output directory (advisory lock, held until exit).
class DirLock {
 public:
  explicit DirLock(const std::string& dir) {
    const std::string path = dir + "/.sweep.lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError(fmt::format("cannot create the lock file '{}'", path));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw InputError(fmt::format(
          "another `wetdem sweep` is using '{}' (it holds {}); wait for it or use another --out", dir, path));
    }
  }
  ~DirLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

 private:
  int fd_ = -1;
};

// The plan as one string (for MPI_Bcast): "<total>\n<njobs>\n" then per job a line of
// sizes and the raw fields.
std::string pack(std::size_t total, const std::vector<Job>& jobs) {
  std::string s = fmt::format("{}\n{}\n", total, jobs.size());
  for (const auto& j : jobs) {
    s += fmt::format("{} {} {} {} {} {}\n", j.index, static_cast<int>(j.action), j.name.size(), j.dir.size(),
                     j.config_text.size(), j.why.size());
    s += j.name + j.dir + j.config_text + j.why;
  }
  return s;
}

std::vector<Job> unpack(const std::string& s, std::size_t* total) {
  std::vector<Job> jobs;
  std::size_t pos = 0;
  auto line = [&] {
    const auto e = s.find('\n', pos);
    if (e == std::string::npos) throw RuntimeError("internal: truncated sweep plan");
    std::string l = s.substr(pos, e - pos);
    pos = e + 1;
    return l;
  };
  *total = std::stoull(line());
  const std::size_t n = std::stoull(line());
  for (std::size_t k = 0; k < n; ++k) {
    std::istringstream in(line());
    Job j;
    int action = 0;
    std::size_t ln = 0, ld = 0, lc = 0, lw = 0;
    in >> j.index >> action >> ln >> ld >> lc >> lw;
    j.action = static_cast<Action>(action);
    if (pos + ln + ld + lc + lw > s.size()) throw RuntimeError("internal: truncated sweep plan");
    j.name = s.substr(pos, ln);
    pos += ln;
    j.dir = s.substr(pos, ld);
    pos += ld;
    j.config_text = s.substr(pos, lc);
    pos += lc;
    j.why = s.substr(pos, lw);
    pos += lw;
    jobs.push_back(std::move(j));
  }
  return jobs;
}

}  // namespace

int run_sweep(const std::string& sweep_file, const std::vector<std::string>& sets, const std::string& out_dir_in,
              int jobs, bool quiet, const char* argv0) {
  MpiSession mpi;  // InputError if several ranks but no MPI in this build
  const std::string exe = self_exe(argv0);
  const std::string out_dir = fs::absolute(out_dir_in).lexically_normal().string();
  auto say = [&](const std::string& s) {
    if (!quiet) std::fprintf(stderr, "%s\n", s.c_str());
  };

  // ---- plan (rank 0) ----
  SweepSpec spec;
  std::vector<RunSpec> runs;
  std::unique_ptr<DirLock> lock;
  std::string blob;
  std::string error;
  if (mpi.rank() == 0) {
    try {
      spec = parse_sweep_file(sweep_file);
      add_command_line_sets(spec, sets);
      runs = expand(spec);
      io::make_dirs(out_dir);
      lock = std::make_unique<DirLock>(out_dir);
      io::write_atomic(out_dir + "/runs.csv", runs_csv(spec, runs));
      io::write_atomic(out_dir + "/sweep_manifest.json", manifest_json(spec, runs));
      std::vector<Job> todo;
      std::size_t n_skip = 0, n_resume = 0, n_fresh = 0, n_failed = 0;
      for (const auto& r : runs) {
        Job j;
        j.index = r.index;
        j.name = r.name;
        j.dir = out_dir + "/" + r.name;
        j.config_text = r.config_text;
        const RunDirInfo info = inspect_run_dir(j.dir, r.config_text);
        const Decision d = decide(info);
        j.action = d.action;
        j.why = d.why;
        if (d.action == Action::skip) {
          ++n_skip;
          if (info.summary_status == "failed") ++n_failed;
          continue;
        }
        (d.action == Action::resume ? n_resume : n_fresh) += 1;
        todo.push_back(std::move(j));
      }
      say(fmt::format("wetdem sweep: {} runs in {}: {} finished{} (skipped), {} to resume, {} to start; {} at a time{}",
                      runs.size(), out_dir, n_skip, n_failed ? fmt::format(", {} of them failed", n_failed) : "",
                      n_resume, n_fresh, jobs,
                      mpi.active() ? fmt::format(" on each of {} MPI ranks", mpi.size()) : ""));
      blob = pack(runs.size(), todo);
    } catch (const InputError& e) {
      if (!mpi.active()) throw;
      error = e.what();
      blob = "!" + error;
    }
  }
  blob = mpi.broadcast(blob);
  if (!blob.empty() && blob[0] == '!') {
    if (mpi.rank() == 0) throw InputError(error);
    return 2;
  }

  // ---- run this rank's share ----
  std::size_t total = 0;
  const std::vector<Job> all = unpack(blob, &total);
  std::vector<Job> mine;
  for (std::size_t k = 0; k < all.size(); ++k)
    if (static_cast<int>(k % static_cast<std::size_t>(mpi.size())) == mpi.rank()) mine.push_back(all[k]);
  PoolOptions opt;
  opt.jobs = jobs;
  opt.quiet = quiet;
  opt.exe = exe;
  opt.total = total;
  opt.label = mpi.active() ? fmt::format("rank {}: ", mpi.rank()) : "";
  int sig = 0;
  int rc = 0;
  try {
    const auto results = run_jobs(mine, opt, &sig);
    for (const auto& r : results)
      if (r.status != "complete" && !(sig && r.exit_code > 128)) rc = std::max(rc, 1);
  } catch (const std::exception& e) {
    if (!mpi.active()) throw;
    std::fprintf(stderr, "%swetdem sweep: error: %s\n", opt.label.c_str(), e.what());
    rc = 1;
  }
  if (sig) rc = 128 + sig;
  rc = mpi.max_over_ranks(rc);

  // ---- collect (rank 0) ----
  if (mpi.rank() == 0) {
    const std::string csv = sweep_csv(spec, runs, out_dir);
    io::write_atomic(out_dir + "/sweep.csv", csv);
    std::size_t complete = 0, failed = 0, other = 0;
    for (const auto& r : runs) {
      const std::string st = run_status(r, out_dir + "/" + r.name);
      (st == "complete" ? complete : st == "failed" ? failed : other) += 1;
    }
    if (rc == 0 && complete != runs.size()) rc = 1;
    say(fmt::format("wetdem sweep: {} of {} runs complete{}{}; {}/sweep.csv written{}", complete, runs.size(),
                    failed ? fmt::format(", {} failed", failed) : "",
                    other ? fmt::format(", {} not finished", other) : "", out_dir,
                    sig ? fmt::format("; stopped by signal {}: run the same command again to resume", sig) : ""));
  }
  return rc;
}

}  // namespace wetdem::sweep
