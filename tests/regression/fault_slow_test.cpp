// Fault injection in the manner of SQLite's crash and I/O-error tests: not a handful of
// chosen moments but many drawn ones, so that a class of bug (a window in which a kill or
// a failed write leaves a directory that cannot be resumed, or resumes into other bytes)
// is caught, not only the cases someone thought of.
//
//  - Kill: a run (a small shear cell, and one of > 2048 disks, several row blocks; on 1 and
//    2 threads) is SIGKILLed at moments drawn from a seeded generator, some of them the
//    moment a checkpoint is being written (checkpoint.new.bin seen), resumed and killed
//    again, up to 6 times, then resumed to its end: every output must equal the
//    uninterrupted reference run's bytes.
//  - Disk full: the same run under a file size limit (RLIMIT_FSIZE, SIGXFSZ at its default
//    disposition) at fractions of the largest file it writes, so the write fails at many
//    moments and in different files: exit 1 with "cannot write 'FILE'" and the summary
//    "failure": "io"; then resumed without the limit (or started again when the failure
//    came before the first checkpoint): the reference's bytes again.
//
// Time: bounded by the draws (fixed seed) and the run lengths (small: 1.3 s a run; large,
// about 2080 disks: 5-28 s a run): 30-60 s on 2 shared cores.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fmt/format.h>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "support/test_support.hpp"

namespace fs = std::filesystem;
using wetdem::test::read_text;
using wetdem::test::summary_without_timing;
using wetdem::test::temp_dir;

namespace {

struct Proc {
  int rc = -1;          ///< exit code, or 128 + signal
  bool killed = false;  ///< we killed it
  std::string log;
};

/// Run `wetdem ARGS`; `fsize` > 0: under that file size limit. `kill_after` >= 0: SIGKILL
/// after that many seconds; `kill_in_checkpoint`: SIGKILL as soon as `dir`/checkpoint.new.bin
/// appears (a checkpoint being written), whichever comes first.
Proc run(const std::vector<std::string>& args, const std::string& dir, double kill_after, bool kill_in_checkpoint,
         rlim_t fsize = 0) {
  const std::string log = dir + ".log";
  std::vector<std::string> all = {WETDEM_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setsid();
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    ::signal(SIGXFSZ, SIG_DFL);  // as in a shell: wetdem must ignore it itself
    if (fsize > 0) {
      struct rlimit rl {
        fsize, fsize
      };
      ::setrlimit(RLIMIT_FSIZE, &rl);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  Proc p;
  const auto t0 = std::chrono::steady_clock::now();
  int st = 0;
  for (;;) {
    const pid_t w = ::waitpid(pid, &st, WNOHANG);
    if (w == pid) break;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if ((kill_after >= 0 && el >= kill_after) || (kill_in_checkpoint && fs::exists(dir + "/checkpoint.new.bin")) ||
        el > 300) {
      ::kill(pid, SIGKILL);
      while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
      }
      p.killed = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(kill_in_checkpoint ? 20 : 200));
  }
  p.rc = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  if (p.killed && WIFEXITED(st)) p.killed = false;  // it had ended just before
  p.log = read_text(log);
  return p;
}

/// The files to compare: everything but the checkpoints (they hold wall time), the mark
/// (run id) and the lock.
std::vector<std::string> outputs(const std::string& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string r = fs::relative(e.path(), dir).string();
    if (e.is_directory() || r.rfind("checkpoint", 0) == 0 || r.rfind(".wetdem", 0) == 0) continue;
    v.push_back(r);
  }
  std::sort(v.begin(), v.end());
  return v;
}

void expect_same(const std::string& ref, const std::string& got, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(outputs(ref), outputs(got));
  for (const auto& f : outputs(ref)) {
    if (f == "summary.json") continue;
    EXPECT_TRUE(read_text(ref + "/" + f) == read_text(got + "/" + f)) << f << " differs";
  }
  EXPECT_EQ(summary_without_timing(read_text(ref + "/summary.json")),
            summary_without_timing(read_text(got + "/summary.json")));
}

struct Case {
  std::string name;
  std::vector<std::string> sets;
};

const std::vector<std::string> kCommon = {
    "capillary.enabled=false",   "protocol.servo_max_cycles=1", "protocol.fixed_max_cycles=1",
    "protocol.measure_cycles=1", "protocol.period=100",         "checkpoint.every=700",
    "output.every=300",          "output.snapshot_every=1300",  "output.snapshot_format=both"};

Case small_case() {
  Case c{"small", kCommon};
  c.sets.push_back("protocol.compress_max_time=20");
  return c;
}

Case large_case() {  // > 2048 disks: several row blocks of the deterministic scatter
  Case c{"large", kCommon};
  for (const char* s : {"shear_cell.lx=100", "shear_cell.ly=30", "protocol.compress_max_time=10"}) c.sets.push_back(s);
  return c;
}

std::vector<std::string> fresh_args(const Case& c, const std::string& out, int threads) {
  std::vector<std::string> a = {"run", "-q", "--threads", std::to_string(threads), "--out", out};
  for (const auto& s : c.sets) {
    a.push_back("--set");
    a.push_back(s);
  }
  return a;
}

std::vector<std::string> resume_args(const std::string& out, int threads) {
  return {"run", "-q", "--threads", std::to_string(threads), "--resume", out};
}

/// The reference run and its wall time.
double reference(const Case& c, const std::string& out) {
  const auto t0 = std::chrono::steady_clock::now();
  const Proc p = run(fresh_args(c, out, 1), out, -1, false);
  EXPECT_EQ(p.rc, 0) << p.log;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Continue a stopped run to its end: --resume, or a fresh start where nothing of it can be
/// resumed (stopped before its first checkpoint), as a user would.
void finish(const Case& c, const std::string& out, int threads, const std::string& what) {
  Proc p = run(resume_args(out, threads), out, -1, false);
  if (p.rc == 2 && !fs::exists(out + "/checkpoint.bin") && !fs::exists(out + "/checkpoint.prev.bin")) {
    p = run(fresh_args(c, out, threads), out, -1, false);
  }
  EXPECT_EQ(p.rc, 0) << what << ": " << p.log;
}

void kill_test(const Case& c, std::uint64_t seed, int trials) {
  const std::string base = temp_dir("fault_kill_" + c.name);
  const std::string ref = base + "/ref";
  const double t_ref = reference(c, ref);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int n_kills = 0, n_in_checkpoint = 0;
  for (int threads : {1, 2}) {
    for (int trial = 0; trial < trials; ++trial) {
      const std::string out = fmt::format("{}/t{}_{}", base, threads, trial);
      bool started = false, done = false;
      std::string what = fmt::format("{} threads {} trial {}:", c.name, threads, trial);
      for (int round = 0; round < 6 && !done; ++round) {
        const bool in_ck = u(rng) < 0.35;
        const double at = u(rng) * 0.9 * t_ref;
        Proc p =
            started ? run(resume_args(out, threads), out, at, in_ck) : run(fresh_args(c, out, threads), out, at, in_ck);
        if (!started && p.rc == 2 && !p.killed) {
          ADD_FAILURE() << what << p.log;
          break;
        }
        if (started && p.rc == 2 && !fs::exists(out + "/checkpoint.bin") && !fs::exists(out + "/checkpoint.prev.bin")) {
          started = false;  // killed before its first checkpoint and before config.toml: start again
          what += " (restarted)";
          continue;
        }
        started = true;
        what += fmt::format(" kill@{:.3f}s{}", at, in_ck ? "/ck" : "");
        if (!p.killed) {
          ASSERT_EQ(p.rc, 0) << what << ": " << p.log;
          done = true;
          break;
        }
        ++n_kills;
        if (in_ck) ++n_in_checkpoint;
      }
      if (!done) finish(c, out, threads, what);
      expect_same(ref, out, what);
      if (!::testing::Test::HasFailure()) fs::remove_all(out);
    }
  }
  std::printf("%s: %d kills (%d aimed at a checkpoint write)\n", c.name.c_str(), n_kills, n_in_checkpoint);
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

void disk_full_test(const Case& c) {
  const std::string base = temp_dir("fault_fsize_" + c.name);
  const std::string ref = base + "/ref";
  reference(c, ref);
  std::uintmax_t largest = 0;
  for (const auto& e : fs::recursive_directory_iterator(ref))
    if (e.is_regular_file()) largest = std::max(largest, e.file_size());
  for (double frac : {0.03, 0.15, 0.35, 0.55, 0.75, 0.97}) {
    const std::string out = fmt::format("{}/f{}", base, static_cast<int>(frac * 100));
    const auto limit = static_cast<rlim_t>(frac * static_cast<double>(largest));
    const std::string what = fmt::format("{}: file size limit {} bytes ({} of the largest file)", c.name, limit, frac);
    const Proc p = run(fresh_args(c, out, 1), out, -1, false, limit);
    if (p.rc != 0) {
      EXPECT_EQ(p.rc, 1) << what << ": " << p.log;
      EXPECT_NE(p.log.find("runtime error: cannot write '" + out + "/"), std::string::npos) << what << ": " << p.log;
      EXPECT_NE(p.log.find("File too large"), std::string::npos) << what << ": " << p.log;
      EXPECT_EQ(p.log.find("unexpected"), std::string::npos) << what << ": " << p.log;
      EXPECT_NE(read_text(out + "/summary.json").find("\"failure\": \"io\""), std::string::npos) << what;
      finish(c, out, 1, what);
    }
    expect_same(ref, out, what);
    if (!::testing::Test::HasFailure()) fs::remove_all(out);
  }
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

}  // namespace

TEST(Fault, SmallCellKilledAtRandomMomentsOnOneAndTwoThreadsResumesByteIdentically) {
  kill_test(small_case(), 15001, 3);
}
TEST(Fault, LargeCellKilledAtRandomMomentsOnOneAndTwoThreadsResumesByteIdentically) {
  kill_test(large_case(), 15002, 1);
}
TEST(Fault, SmallCellUnderAFileSizeLimitAtManyMomentsFailsCleanlyAndResumes) {
  disk_full_test(small_case());
}
