// Whole sweeps of four tiny runs (2 P_init × wet/dry, a protocol of a few thousand steps):
//  - stopped mid-way by SIGTERM (forwarded: the running run checkpoints) and by SIGKILL
//    of the sweep alone (its children get SIGTERM from the kernel and checkpoint), then
//    resumed: finished runs are not redone (their summary.json is untouched), the
//    interrupted one is continued from its checkpoint, and sweep.csv is byte-identical
//    to that of an uninterrupted sweep;
//  - `mpirun -n 2 wetdem sweep` gives the same sweep.csv as `--jobs 2` (when this build
//    has MPI and mpirun exists; a build without MPI must refuse mpirun -n 2 clearly).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "support/test_support.hpp"
#include "sweep/mpi_session.hpp"

namespace fs = std::filesystem;
using namespace wetdem;

using wetdem::test::wait_rc;

namespace {

const char* kSweep = R"(
[sweep]
description = "regression: tiny sweep"
[set]
"protocol.period" = 100.0
"protocol.compress_max_time" = 100.0
"protocol.servo_min_cycles" = 1
"protocol.servo_max_cycles" = 1
"protocol.fixed_min_cycles" = 1
"protocol.fixed_max_cycles" = 1
"protocol.measure_cycles" = 3
"output.every" = 50
[grid]
"protocol.p_init" = [0.1, 0.2]
"capillary.enabled" = [true, false]
)";

const char* kRun[] = {"run_0000_p_init=0.1_enabled=true", "run_0001_p_init=0.1_enabled=false",
                      "run_0002_p_init=0.2_enabled=true", "run_0003_p_init=0.2_enabled=false"};

pid_t spawn_sweep(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> a = {WETDEM_BINARY, "sweep"};
  a.insert(a.end(), args.begin(), args.end());
  std::vector<char*> av;
  for (auto& s : a) av.push_back(s.data());
  av.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execv(WETDEM_BINARY, av.data());
    ::_exit(127);
  }
  return pid;
}

std::int64_t mtime_ns(const std::string& p) {
  struct stat s {};
  if (::stat(p.c_str(), &s) != 0) return -1;
  return static_cast<std::int64_t>(s.st_mtim.tv_sec) * 1000000000 + s.st_mtim.tv_nsec;
}

std::string status_of(const std::string& run_dir) {
  const std::string j = test::read_text(run_dir + "/summary.json");
  const auto k = j.find("\"status\": \"");
  if (k == std::string::npos) return "";
  const auto a = k + 11;
  return j.substr(a, j.find('"', a) - a);
}

bool wait_for(const std::function<bool()>& cond, double seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

class SweepRegression : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::temp_dir("sweep_regression");
    test::write_text(dir_ + "/tiny.toml", kSweep);
    // the reference: uninterrupted, 2 at a time
    std::string out;
    const int rc = test::run_cli("sweep " + dir_ + "/tiny.toml --jobs 2 --out " + dir_ + "/ref", &out);
    ASSERT_EQ(rc, 0) << out;
    ref_ = test::read_text(dir_ + "/ref/sweep.csv");
    // (checked here: every test of this suite runs as its own process under CTest)
    EXPECT_EQ(std::count(ref_.begin(), ref_.end(), '\n'), 5);
    EXPECT_EQ(ref_.find(",pending,"), std::string::npos);
    for (const char* r : kRun) EXPECT_EQ(status_of(dir_ + "/ref/" + r), "complete") << r;
    EXPECT_TRUE(fs::exists(dir_ + "/ref/runs.csv"));
    EXPECT_TRUE(fs::exists(dir_ + "/ref/sweep_manifest.json"));
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  /// Start a sweep with --jobs 1, stop it with `sig` once run 0 is complete and run 1
  /// is stepping, then resume it with --jobs 2 and check everything.
  static void interrupt_and_resume(int sig, const std::string& tag) {
    const std::string out = dir_ + "/" + tag;
    const pid_t pid = spawn_sweep({dir_ + "/tiny.toml", "--jobs", "1", "--out", out}, out + ".log1");
    const std::string r0 = out + "/" + kRun[0], r1 = out + "/" + kRun[1];
    const bool ok = wait_for(
        [&] {
          return status_of(r0) == "complete" && fs::exists(r1 + "/timeseries.csv.partial") &&
                 fs::file_size(r1 + "/timeseries.csv.partial") > 0;
        },
        60);
    ::kill(pid, sig);
    const int rc1 = wait_rc(pid);
    ASSERT_TRUE(ok) << "the first run did not finish in time:\n" << test::read_text(out + ".log1");
    EXPECT_EQ(rc1, 128 + sig) << test::read_text(out + ".log1");
    // with SIGKILL the children are stopped by the kernel's SIGTERM: wait for run 1's checkpoint
    wait_for([&] { return status_of(r1) == "interrupted"; }, 20);
    ASSERT_EQ(status_of(r1), "interrupted") << "run 1 should have checkpointed:\n" << test::read_text(out + ".log1");
    EXPECT_TRUE(fs::exists(r1 + "/checkpoint.bin"));
    EXPECT_FALSE(fs::exists(out + "/" + kRun[3] + "/summary.json"));
    const std::int64_t t0 = mtime_ns(r0 + "/summary.json");
    const std::string cycles0 = test::read_text(r0 + "/cycles.csv");

    std::string log;
    const int rc2 = test::run_cli("sweep " + dir_ + "/tiny.toml --jobs 2 --out " + out, &log);
    ASSERT_EQ(rc2, 0) << log;
    EXPECT_NE(log.find("1 finished (skipped), 1 to resume, 2 to start"), std::string::npos) << log;
    EXPECT_NE(log.find(std::string("resume ") + kRun[1]), std::string::npos) << log;
    EXPECT_EQ(log.find(std::string("start  ") + kRun[0]), std::string::npos) << "finished run redone:\n" << log;
    EXPECT_EQ(mtime_ns(r0 + "/summary.json"), t0) << "finished run's summary.json was rewritten";
    EXPECT_EQ(test::read_text(r0 + "/cycles.csv"), cycles0);
    EXPECT_EQ(test::read_text(r1 + "/run.log").find("== wetdem sweep: resume"),
              test::read_text(r1 + "/run.log").rfind("== wetdem sweep: resume"));
    EXPECT_EQ(test::read_text(out + "/sweep.csv"), ref_)
        << "sweep.csv of the resumed sweep differs from the uninterrupted one";
    // a third call finds everything done and changes nothing
    const std::int64_t t1 = mtime_ns(r1 + "/summary.json");
    ASSERT_EQ(test::run_cli("sweep " + dir_ + "/tiny.toml --out " + out, &log), 0) << log;
    EXPECT_NE(log.find("4 finished (skipped), 0 to resume, 0 to start"), std::string::npos) << log;
    EXPECT_EQ(mtime_ns(r1 + "/summary.json"), t1);
    EXPECT_EQ(test::read_text(out + "/sweep.csv"), ref_);
  }

  static std::string dir_, ref_;
};
std::string SweepRegression::dir_, SweepRegression::ref_;

}  // namespace

TEST_F(SweepRegression, SigtermMidwayThenResume) {
  interrupt_and_resume(SIGTERM, "term");
}

TEST_F(SweepRegression, SigkillOfTheSweepThenResume) {
  interrupt_and_resume(SIGKILL, "kill");
}

TEST_F(SweepRegression, ChangedConfigIsRerunNotSkipped) {
  // copy the reference, change one [set] value: every run's config differs -> all start clean
  const std::string out = dir_ + "/changed";
  fs::copy(dir_ + "/ref", out, fs::copy_options::recursive);
  std::string text = kSweep;
  text.replace(text.find("\"protocol.measure_cycles\" = 3"), 29, "\"protocol.measure_cycles\" = 2");
  test::write_text(dir_ + "/changed.toml", text);
  std::string log;
  ASSERT_EQ(test::run_cli("sweep " + dir_ + "/changed.toml --jobs 2 --out " + out, &log), 0) << log;
  EXPECT_NE(log.find("0 finished (skipped), 0 to resume, 4 to start"), std::string::npos) << log;
  EXPECT_NE(test::read_text(out + "/sweep.csv"), ref_);
  EXPECT_NE(test::read_text(out + "/sweep.csv").find(",complete,546,2,"), std::string::npos);
}

TEST_F(SweepRegression, MpirunTwoRanksEqualsJobsTwo) {
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun not found: MPI sweep not tested";
  const std::string root = ::geteuid() == 0 ? "--allow-run-as-root " : "";
  const std::string out = dir_ + "/mpi";
  const std::string cmd = "timeout 180 mpirun " + root + "--oversubscribe -n 2 " + std::string(WETDEM_BINARY) +
                          " sweep " + dir_ + "/tiny.toml --out " + out + " 2>&1";
  FILE* f = ::popen(cmd.c_str(), "r");
  ASSERT_NE(f, nullptr);
  std::string log;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) log.append(buf, n);
  const int st = ::pclose(f);
  const int rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  if (!sweep::MpiSession::compiled()) {
    // a build without MPI must refuse rather than run the sweep twice
    EXPECT_NE(rc, 0) << log;
    EXPECT_NE(log.find("built without MPI"), std::string::npos) << log;
    GTEST_SKIP() << "this build has no MPI: checked that mpirun -n 2 is refused";
  }
  ASSERT_EQ(rc, 0) << log;
  EXPECT_NE(log.find("rank 1: "), std::string::npos) << "rank 1 ran nothing:\n" << log;
  EXPECT_NE(log.find("on each of 2 MPI ranks"), std::string::npos) << log;
  EXPECT_EQ(test::read_text(out + "/sweep.csv"), ref_) << "mpirun -n 2 sweep.csv differs from --jobs 2:\n" << log;
}
