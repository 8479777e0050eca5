// The run directory as wetdem's (issue 15, items 2-9): what `wetdem run` may do with an
// --out directory and a --resume directory, through the binary.
//
// Why: a run's directory holds days of work and, sometimes, the user's own files. So:
// `--resume ""` is never a fresh run; one process at a time runs in a directory (flock on
// OUT/.wetdem.lock); a fresh run never overwrites a file wetdem did not write (OUT/.wetdem-run
// marks wetdem's files and holds the hash of the config.toml it wrote) and never silently
// replaces a complete run (--force); a checkpoint resumes only into the directory of its own
// run (run id) with the config it started with; nonsense (a step longer than half the skin,
// non-finite energies) is a failure, not "complete"; a sweep checks every run before any.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <string>
#include <thread>
#include <vector>

#include "support/test_support.hpp"

namespace fs = std::filesystem;
using wetdem::test::read_text;
using wetdem::test::run_cli;
using wetdem::test::spawn_sh;
using wetdem::test::temp_dir;
using wetdem::test::wait_for_file;
using wetdem::test::wait_rc;
using wetdem::test::write_text;

namespace {

const char* kShort =
    "--set protocol.period=100 --set protocol.compress_max_time=100 --set protocol.servo_max_cycles=1 "
    "--set protocol.fixed_max_cycles=1 --set protocol.measure_cycles=1 --set output.final_snapshot=false";

bool has(const std::string& s, const std::string& what) {
  return s.find(what) != std::string::npos;
}

}  // namespace

// ---------------------------------------------------------------- item 2

TEST(RunDir, ResumeOfAnEmptyPathIsRefusedAndTouchesNothing) {
  const std::string dir = temp_dir("rd_empty");
  const std::string cwd = fs::current_path().string();
  fs::current_path(dir);
  fs::create_directories("out");
  write_text("out/keep.txt", "mine\n");
  std::string msg;
  const int rc = run_cli("run -q --resume \"\"", &msg);
  const int rc2 = run_cli("run -q --resume \"\" --set time.dt=0.01", &msg);
  fs::current_path(cwd);
  EXPECT_EQ(rc, 2);
  EXPECT_EQ(rc2, 2) << msg;
  EXPECT_TRUE(has(msg, "--resume: the directory is empty")) << msg;
  EXPECT_EQ(wetdem::test::dir_contents(dir + "/out").size(), 1u) << "a refused --resume \"\" wrote into ./out";
  if (!HasFailure()) fs::remove_all(dir);
}

// ---------------------------------------------------------------- item 3

TEST(RunDir, SecondRunOrResumeIntoARunningDirectoryIsRefusedNamingTheHolder) {
  const std::string dir = temp_dir("rd_lock");
  const std::string out = dir + "/out";
  // a run long enough to be caught running (the default protocol, some seconds)
  const pid_t pid = spawn_sh(
      fmt::format("exec {} run -q --set checkpoint.every=200 --out {} > {}/log 2>&1", WETDEM_BINARY, out, dir));
  ASSERT_TRUE(wait_for_file(out + "/checkpoint.bin")) << read_text(dir + "/log");
  std::string m1, m2;
  const int fresh = run_cli(fmt::format("run -q {} --out {}", kShort, out), &m1);
  const int resume = run_cli(fmt::format("run -q --resume {}", out), &m2);
  ::kill(pid, SIGKILL);
  wait_rc(pid);
  EXPECT_EQ(fresh, 2) << m1;
  EXPECT_EQ(resume, 2) << m2;
  const std::string holder = fmt::format("in use by another wetdem (pid {}", pid);
  EXPECT_TRUE(has(m1, holder)) << m1;
  EXPECT_TRUE(has(m2, holder)) << m2;
  // the lock dies with its holder: now the resume may go on (and is stopped again here)
  std::string m3;
  EXPECT_EQ(run_cli(fmt::format("run -q --resume {} --set x=1", out), &m3),
            2);  // (--set of a non-end condition is refused)
  EXPECT_TRUE(has(m3, "x cannot change when a run continues")) << m3;
  if (!HasFailure()) fs::remove_all(dir);
}

// ---------------------------------------------------------------- item 4

TEST(RunDir, FreshRunNeverOverwritesAUsersConfigOrTemporaries) {
  const std::string dir = temp_dir("rd_foreign");
  write_text(dir + "/config.toml", "[time]\ndt = 0.02\n");
  write_text(dir + "/notes.tmp.123", "my notes\n");
  const auto before = wetdem::test::dir_contents(dir);
  std::string msg;
  // `wetdem run config.toml --out .`
  const std::string cwd = fs::current_path().string();
  fs::current_path(dir);
  const int rc = run_cli(fmt::format("run -q config.toml {} --out .", kShort), &msg);
  fs::current_path(cwd);
  EXPECT_EQ(rc, 2) << msg;
  EXPECT_TRUE(has(msg, "'./config.toml' exists and was not written by wetdem")) << msg;
  EXPECT_EQ(wetdem::test::dir_contents(dir), before) << "a refused run changed the directory";
  // into a directory of its own the run goes, and a user's temporaries there survive it
  const std::string out = dir + "/out";
  fs::create_directories(out);
  write_text(out + "/notes.tmp.123", "my notes\n");
  ASSERT_EQ(run_cli(fmt::format("run -q {} --out {}", kShort, out), &msg), 0) << msg;
  EXPECT_EQ(read_text(out + "/notes.tmp.123"), "my notes\n");
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(RunDir, FreshRunOverACompleteRunNeedsForceAndReplacesOnlyWetdemsFiles) {
  const std::string dir = temp_dir("rd_force");
  const std::string out = dir + "/out";
  std::string msg;
  ASSERT_EQ(run_cli(fmt::format("run -q {} --out {}", kShort, out), &msg), 0) << msg;
  write_text(out + "/analysis.py", "print(1)\n");
  const auto before = wetdem::test::dir_contents(out);
  EXPECT_EQ(run_cli(fmt::format("run -q {} --set material.mu=0.3 --out {}", kShort, out), &msg), 2) << msg;
  EXPECT_TRUE(has(msg, "holds a complete earlier run")) << msg;
  EXPECT_TRUE(has(msg, "--force")) << msg;
  EXPECT_EQ(wetdem::test::dir_contents(out), before) << "a refused run changed the directory";
  // an edited config.toml is not wetdem's any more: refused even with --force
  write_text(out + "/config.toml", read_text(out + "/config.toml") + "# my edit\n");
  EXPECT_EQ(run_cli(fmt::format("run -q {} --force --out {}", kShort, out), &msg), 2) << msg;
  EXPECT_TRUE(has(msg, "is not the config wetdem wrote there")) << msg;
  fs::remove(out + "/config.toml");
  ASSERT_EQ(run_cli(fmt::format("run -q {} --set material.mu=0.3 --force --out {}", kShort, out), &msg), 0) << msg;
  EXPECT_EQ(read_text(out + "/analysis.py"), "print(1)\n");
  EXPECT_TRUE(has(read_text(out + "/config.toml"), "mu = 0.3")) << read_text(out + "/config.toml");
  if (!HasFailure()) fs::remove_all(dir);
}

// ---------------------------------------------------------------- item 5

TEST(RunDir, FileSizeLimitWithDefaultSigxfszFailsWithExit1AndTheFilesName) {
  const std::string dir = temp_dir("rd_xfsz");
  const std::string out = dir + "/out";
  // SIGXFSZ at its default disposition (which kills with exit 153 unless wetdem ignores it)
  const int rc =
      std::system(fmt::format("bash -c \"trap - XFSZ; ulimit -f 100; exec {} run -q {} --out {}\" > {}/log 2>&1",
                              WETDEM_BINARY, kShort, out, dir)
                      .c_str());
  const std::string msg = read_text(dir + "/log");
  ASSERT_TRUE(WIFEXITED(rc)) << msg;
  EXPECT_EQ(WEXITSTATUS(rc), 1) << msg;
  EXPECT_TRUE(has(msg, "cannot write '" + out + "/")) << msg;
  EXPECT_TRUE(has(msg, "File too large")) << msg;
  EXPECT_TRUE(has(read_text(out + "/summary.json"), "\"failure\": \"io\""));
  if (!HasFailure()) fs::remove_all(dir);
}

// ---------------------------------------------------------------- item 6

TEST(RunDir, DisksFasterThanHalfTheSkinPerStepStopTheRun) {
  const std::string dir = temp_dir("rd_fast");
  // two disks approaching at 100 d/τc: 2 d per step of 0.02, they would pass through each other
  write_text(dir + "/p.csv", "x,y,vx,vy,omega,d,group\n-5,0,100,0,0,1,system\n5,0,-100,0,0,1,system\n");
  std::string msg;
  const int rc =
      run_cli(fmt::format("run -q --set scenario.type=particles --set particles.file={}/p.csv --set time.t_end=1 "
                          "--set health.check_every=1 --out {}/out",
                          dir, dir),
              &msg);
  EXPECT_EQ(rc, 1) << msg;
  EXPECT_TRUE(has(msg, "run stopped: step 1 (t = 0.02): particle id 0 moves 2 per step")) << msg;
  EXPECT_TRUE(has(msg, "more than half the Verlet skin (neighbor.skin / 2 = 0.15)")) << msg;
  EXPECT_TRUE(has(read_text(dir + "/out/summary.json"), "\"failure\": \"health\""))
      << read_text(dir + "/out/summary.json");
  // with the default check_every (100) the check at the last step (50) still stops it
  EXPECT_EQ(run_cli(fmt::format("run -q --set scenario.type=particles --set particles.file={}/p.csv --set time.t_end=1 "
                                "--out {}/out2",
                                dir, dir),
                    &msg),
            1)
      << msg;
  EXPECT_TRUE(has(msg, "moves 2 per step")) << msg;
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(RunDir, AHugeVelocityOrDiameterIsAFailureNotComplete) {
  const std::string dir = temp_dir("rd_huge");
  std::string msg;
  write_text(dir + "/v.csv", "x,y,vx,vy,omega,d,group\n-5,0,1e200,0,0,1,system\n5,0,0,0,0,1,system\n");
  EXPECT_EQ(run_cli(fmt::format("run -q --set scenario.type=particles --set particles.file={}/v.csv --set time.t_end=1 "
                                "--out {}/o1",
                                dir, dir),
                    &msg),
            1)
      << msg;
  EXPECT_TRUE(has(msg, "run stopped: step ")) << msg;
  EXPECT_TRUE(has(msg, "non-finite state") || has(msg, "moves 2e+198 per step")) << msg;
  write_text(dir + "/d.csv", "x,y,vx,vy,omega,d,group\n0,0,0.1,0,0,1e200,system\n");
  EXPECT_EQ(run_cli(fmt::format("run -q --set scenario.type=particles --set particles.file={}/d.csv --set time.t_end=1 "
                                "--out {}/o2",
                                dir, dir),
                    &msg),
            2)
      << msg;
  // a diameter whose mass is not a finite double is a bad input, refused before any step
  EXPECT_TRUE(has(msg, "column 'd' = 1e+200") && has(msg, "allowed 1e-50 ≤ d ≤ 1e+50")) << msg;
  EXPECT_FALSE(fs::exists(dir + "/o2"));
  EXPECT_FALSE(has(read_text(dir + "/o1/summary.json"), "\"status\": \"complete\""));
  if (!HasFailure()) fs::remove_all(dir);
}

// ---------------------------------------------------------------- item 7

TEST(RunDir, ACheckpointResumesOnlyIntoItsOwnRunWithItsOwnConfig) {
  const std::string dir = temp_dir("rd_bind");
  const std::string a = dir + "/a", b = dir + "/b";
  std::string msg;
  // two interrupted runs: SIGTERM as soon as a checkpoint exists
  for (const auto& [o, mu] : {std::pair{a, "0.3"}, std::pair{b, "0.5"}}) {
    const pid_t pid =
        spawn_sh(fmt::format("exec {} run -q --set material.mu={} --set checkpoint.every=100 --out {} > {}.log 2>&1",
                             WETDEM_BINARY, mu, o, o));
    ASSERT_TRUE(wait_for_file(o + "/checkpoint.bin"));
    ::kill(pid, SIGTERM);
    ASSERT_EQ(wait_rc(pid), 143) << read_text(o + ".log");
  }
  // b's checkpoint copied into a
  const std::string a_ck = read_text(a + "/checkpoint.bin");
  fs::copy_file(b + "/checkpoint.bin", a + "/checkpoint.bin", fs::copy_options::overwrite_existing);
  const auto before = wetdem::test::dir_contents(a);
  EXPECT_EQ(run_cli("run -q --resume " + a, &msg), 2) << msg;
  EXPECT_TRUE(has(msg, "belongs to another run")) << msg;
  EXPECT_EQ(wetdem::test::dir_contents(a), before);
  write_text(a + "/checkpoint.bin", a_ck);
  // an edited config.toml is refused
  const std::string cfg = read_text(a + "/config.toml");
  write_text(a + "/config.toml", cfg + "# edited\n");
  EXPECT_EQ(run_cli("run -q --resume " + a, &msg), 2) << msg;
  EXPECT_TRUE(has(msg, "differs from the config the run started with")) << msg;
  // a deleted one is written again (and the resume runs to its end: stopped here by a kill)
  fs::remove(a + "/config.toml");
  const pid_t pid = spawn_sh(fmt::format("exec {} run -q --resume {} > {}/r.log 2>&1", WETDEM_BINARY, a, dir));
  ASSERT_TRUE(wait_for_file(a + "/config.toml"));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ::kill(pid, SIGKILL);
  wait_rc(pid);
  EXPECT_EQ(read_text(a + "/config.toml"), cfg);
  if (!HasFailure()) fs::remove_all(dir);
}

// ---------------------------------------------------------------- item 8

TEST(RunDir, SweepRefusesAPlanWithARunThatFailsAConstructorCheck) {
  const std::string dir = temp_dir("rd_sweep");
  write_text(dir + "/s.toml", fmt::format("[sweep]\n[set]\n\"protocol.period\" = 100\n\"protocol.measure_cycles\" = 1\n"
                                          "[grid]\n\"time.dt\" = [0.02, 0.1]\n"));
  std::string msg;
  const int rc = run_cli(fmt::format("sweep -q {}/s.toml --out {}/out", dir, dir), &msg);
  EXPECT_EQ(rc, 2) << msg;
  EXPECT_TRUE(has(msg, "run 1")) << msg;
  EXPECT_TRUE(has(msg, "too large for the stiffest pair")) << msg;
  EXPECT_FALSE(fs::exists(dir + "/out/") && fs::exists(dir + "/out/runs.csv")) << "the sweep started";
  write_text(dir + "/bad.csv", "x,y,vx,vy,omega,d,group\n0,0,0,0,0,-1,system\n");
  write_text(dir + "/good.csv", "x,y,vx,vy,omega,d,group\n0,0,0,0,0,1,system\n2,0,0.1,0,0,1,system\n");
  write_text(dir + "/p.toml", fmt::format("[sweep]\n[set]\n\"scenario.type\" = \"particles\"\n\"time.t_end\" = 1\n"
                                          "[grid]\n\"particles.file\" = [\"{0}/good.csv\", \"{0}/bad.csv\"]\n",
                                          dir));
  EXPECT_EQ(run_cli(fmt::format("sweep -q {}/p.toml --out {}/pout", dir, dir), &msg), 2) << msg;
  EXPECT_TRUE(has(msg, "column 'd' = -1 must be > 0")) << msg;
  EXPECT_FALSE(fs::exists(dir + "/pout/runs.csv"));
  if (!HasFailure()) fs::remove_all(dir);
}

// ---------------------------------------------------------------- item 9

TEST(RunDir, SigtermDuringStartUpLeavesAResumableRun) {
  const std::string dir = temp_dir("rd_startup");
  const std::string out = dir + "/out";
  // SIGKILL before the first checkpoint: mark and config.toml, no checkpoint
  std::string msg;
  const pid_t pid = spawn_sh(fmt::format("exec {} run -q --out {} > {}/log 2>&1", WETDEM_BINARY, out, dir));
  ASSERT_TRUE(wait_for_file(out + "/config.toml"));
  ::kill(pid, SIGKILL);
  wait_rc(pid);
  if (fs::exists(out + "/checkpoint.bin")) GTEST_SKIP() << "the run got to its first checkpoint before the kill";
  // the resume starts it again from its config.toml; stopped by SIGTERM it is resumable
  const pid_t p2 = spawn_sh(fmt::format("exec {} run -q --resume {} > {}/log2 2>&1", WETDEM_BINARY, out, dir));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // past exec, into the start-up or the first steps
  ::kill(p2, SIGTERM);
  const int rc = wait_rc(p2);
  EXPECT_TRUE(rc == 143 || rc == 0) << rc << read_text(dir + "/log2");
  EXPECT_TRUE(fs::exists(out + "/checkpoint.bin")) << read_text(dir + "/log2");
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(RunDir, SmallerInputCasesGetTheirReason) {
  const std::string dir = temp_dir("rd_small");
  std::string msg;
  // a byte-order mark is not a syntax error
  write_text(dir + "/bom.toml", "\xEF\xBB\xBF[time]\ndt = 0.01\n");
  EXPECT_EQ(run_cli(fmt::format("config {}/bom.toml", dir), &msg), 0) << msg;
  EXPECT_TRUE(has(msg, "dt = 0.01")) << msg;
  // 9.2e18 is a whole number (the largest seed allowed); 9.3e18 is out of range, not "not whole"
  write_text(dir + "/seed.toml", "[scenario]\nseed = 9.2e18\n");
  EXPECT_EQ(run_cli(fmt::format("config {}/seed.toml", dir), &msg), 0) << msg;
  write_text(dir + "/seed2.toml", "[scenario]\nseed = 9.3e18\n");
  EXPECT_EQ(run_cli(fmt::format("config {}/seed2.toml", dir), &msg), 2) << msg;
  EXPECT_TRUE(has(msg, "is out of range: allowed [0, 9200000000000000000]")) << msg;
  // inf for a key without a range: "any finite number"
  EXPECT_EQ(run_cli("config --set domain.xhi=inf", &msg), 2) << msg;
  EXPECT_TRUE(has(msg, "allowed any finite number")) << msg;
  // '+0.5' in the particle CSV is a number
  write_text(dir + "/p.csv", "x,y,vx,vy,omega,d,group\n+0.5,0,0,0,0,1,system\n5,0,+0.1,0,0,+1,system\n");
  EXPECT_EQ(
      run_cli(fmt::format("run -q --set scenario.type=particles --set particles.file={}/p.csv --set time.t_end=0.2 "
                          "--out {}/o",
                          dir, dir),
              &msg),
      0)
      << msg;
  // a device as a config or particle file: exit 2 with the reason (not a read that never ends)
  EXPECT_EQ(run_cli(fmt::format("run -q /dev/zero --out {}/o2", dir), &msg), 2) << msg;
  EXPECT_TRUE(has(msg, "config file '/dev/zero' is a device")) << msg;
  EXPECT_EQ(
      run_cli(fmt::format(
                  "run -q --set scenario.type=particles --set particles.file=/dev/zero --set time.t_end=1 --out {}/o3",
                  dir),
              &msg),
      2)
      << msg;
  EXPECT_TRUE(has(msg, "is a device")) << msg;
  // an over-long path
  EXPECT_EQ(run_cli(fmt::format("run -q --out {}/{}", dir, std::string(300, 'a')), &msg), 2) << msg;
  EXPECT_TRUE(has(msg, "File name too long")) << msg;
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(RunDir, ADamagedNewestCheckpointFallsBackToTheOlderOneAndSaysSo) {
  const std::string dir = temp_dir("rd_fallback");
  const std::string ref = dir + "/ref", out = dir + "/out";
  const std::string sets = std::string(kShort) + " --set capillary.enabled=false --set checkpoint.every=150";
  std::string msg;
  ASSERT_EQ(run_cli(fmt::format("run -q {} --out {}", sets, ref), &msg), 0) << msg;
  const pid_t pid = spawn_sh(fmt::format("exec {} run -q {} --out {} > {}/log 2>&1", WETDEM_BINARY, sets, out, dir));
  ASSERT_TRUE(wait_for_file(out + "/checkpoint.prev.bin"));
  ::kill(pid, SIGKILL);
  wait_rc(pid);
  if (fs::exists(out + "/summary.json")) GTEST_SKIP() << "the run ended before the kill";
  // a flipped byte in the newest checkpoint
  std::string ck = read_text(out + "/checkpoint.bin");
  ck[ck.size() / 2] = static_cast<char>(ck[ck.size() / 2] ^ 0x40);
  write_text(out + "/checkpoint.bin", ck);
  EXPECT_EQ(run_cli("run -q --resume " + out, &msg), 0) << msg;
  EXPECT_TRUE(has(msg, "is corrupted (checksum mismatch)")) << msg;
  EXPECT_TRUE(has(msg, "resuming from the older checkpoint '" + out + "/checkpoint.prev.bin' instead")) << msg;
  for (const char* f : {"timeseries.csv", "cycles.csv", "alpha_bins.csv", "final_state.csv", "config.toml"})
    EXPECT_TRUE(read_text(ref + "/" + f) == read_text(out + "/" + f)) << f << " differs from the uninterrupted run";
  // both damaged: refused with the newest one's reason
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(RunDir, ACellTooLargeForTheMemoryIsBadInputWithTheReason) {
  // a 9·10⁶-disk cell under a 400 MB address-space limit: std::bad_alloc while building it
  if (std::getenv("ASAN_OPTIONS") != nullptr) GTEST_SKIP() << "ASan reserves more address space than the limit";
  const std::string dir = temp_dir("rd_memory");
  const int rc = std::system(fmt::format("bash -c \"ulimit -v 400000; exec {} run -q --set shear_cell.lx=3000 "
                                         "--set shear_cell.ly=3000 --out {}/out\" > {}/log 2>&1",
                                         WETDEM_BINARY, dir, dir)
                                 .c_str());
  const std::string msg = read_text(dir + "/log");
  ASSERT_TRUE(WIFEXITED(rc)) << msg;
  EXPECT_EQ(WEXITSTATUS(rc), 2) << msg;
  EXPECT_TRUE(has(msg, "does not fit in this machine's memory")) << msg;
  EXPECT_FALSE(has(msg, "unexpected error")) << msg;
  EXPECT_FALSE(fs::exists(dir + "/out"));
  if (!HasFailure()) fs::remove_all(dir);
}
