// Reliability III (issue 28): branches that resume exactly, boxes too small to be right,
// and nothing of the user's ever touched — through the binary, as a hostile user would.
//
// Why: each test here is a failure found by trying; each drives the built `wetdem` (kills
// it at a chosen moment, links its directories to a user's, fills its disk, ...) and
// checks the exit code, the message and every byte the user owns.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "support/test_support.hpp"

namespace fs = std::filesystem;
using wetdem::test::read_text;
using wetdem::test::run_cli;
using wetdem::test::spawn_sh;
using wetdem::test::summary_without_timing;
using wetdem::test::temp_dir;
using wetdem::test::wait_for_file;
using wetdem::test::wait_rc;
using wetdem::test::write_text;

namespace {

bool has(const std::string& s, const std::string& what) {
  return s.find(what) != std::string::npos;
}

/// A short shear cell (the S, in a smaller cell): compression to t = 40, one cycle
/// of each phase, T = 100.
const char* kSmall =
    "--set shear_cell.lx=20 --set shear_cell.ly=10 --set protocol.period=100 --set protocol.compress_max_time=40 "
    "--set protocol.servo_max_cycles=1 --set protocol.fixed_max_cycles=1 --set protocol.measure_cycles=1";

/// `wetdem ARGS` under `timeout 20` (exit 124 when it hangs), output in `out`.
int run_timeout(const std::string& args, std::string* out) {
  const std::string log = temp_dir("rel3_timeout_log") + "/log";
  const int st = std::system(fmt::format("timeout -s KILL 20 {} {} > {} 2>&1", WETDEM_BINARY, args, log).c_str());
  *out = read_text(log);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string json_field(const std::string& json, const std::string& key) {
  const auto k = json.find("\"" + key + "\": ");
  if (k == std::string::npos) return {};
  auto a = k + key.size() + 4;
  if (json[a] == '"') ++a;
  const auto b = json.find_first_of("\",\n", a);
  return json.substr(a, b - a);
}

}  // namespace

// ---------------------------------------------------------------- item 1

TEST(Extend, FromBranchKilledBeforeItsFirstCheckpointResumesFromItsSourcesState) {
  const std::string base = temp_dir("rel3_branch");
  const std::string src = base + "/src", u = base + "/u", b = base + "/b", b2 = base + "/b2";
  std::string out;
  ASSERT_EQ(run_cli(fmt::format("run -q --out {} {}", src, kSmall), &out), 0) << out;
  // the branch, uninterrupted (checkpoint.every at its default: none before its end)
  const std::string branch = fmt::format("--from {} --set protocol.p_init=0.3", src);
  ASSERT_EQ(run_cli(fmt::format("run -q {} --out {}", branch, u), &out), 0) << out;
  // the same branch killed once its config.toml is written, before any checkpoint
  const pid_t pid = spawn_sh(fmt::format("{} run -q {} --out {} > /dev/null 2>&1", WETDEM_BINARY, branch, b));
  const bool running = wait_for_file(b + "/config.toml", pid);
  ::kill(-pid, SIGKILL);
  (void)wait_rc(pid);
  ASSERT_TRUE(running) << "the branch ended before it could be killed";
  ASSERT_FALSE(fs::exists(b + "/checkpoint.bin"));
  fs::copy(b, b2, fs::copy_options::recursive);
  // resumed: the source's state again, so the very run that was never stopped
  ASSERT_EQ(run_cli("run -q --resume " + b, &out), 0) << out;
  const std::string su = read_text(u + "/summary.json"), sb = read_text(b + "/summary.json");
  EXPECT_FALSE(json_field(su, "state_hash").empty());
  EXPECT_EQ(json_field(su, "state_hash"), json_field(sb, "state_hash"));
  EXPECT_EQ(summary_without_timing(su), summary_without_timing(sb));
  for (const char* f : {"timeseries.csv", "cycles.csv", "final_state.csv", "config.toml"})
    EXPECT_TRUE(read_text(u + "/" + f) == read_text(b + "/" + f)) << f;
  // the source gone: refused (exit 2), never a fresh start, nothing changed
  fs::rename(src, base + "/src_moved");
  const auto before = wetdem::test::dir_contents(b2);
  EXPECT_EQ(run_cli("run -q --resume " + b2, &out), 2) << out;
  EXPECT_TRUE(has(out, "started with --from")) << out;
  EXPECT_TRUE(has(out, "no such run directory")) << out;
  EXPECT_TRUE(before == wetdem::test::dir_contents(b2));
  EXPECT_FALSE(fs::exists(b2 + "/summary.json"));
  // the source continued since (another last state): refused too
  fs::rename(base + "/src_moved", src);
  ASSERT_EQ(run_cli("run -q --resume " + src + " --set protocol.measure_cycles=2", &out), 0) << out;
  EXPECT_EQ(run_cli("run -q --resume " + b2, &out), 2) << out;
  EXPECT_TRUE(has(out, "now holds another state")) << out;
  EXPECT_TRUE(before == wetdem::test::dir_contents(b2));
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

// ---------------------------------------------------------------- item 2

TEST(Health, LeesEdwardsBoxSmallerThanTwiceTheInteractionRangeIsRefusedAndWatched) {
  const std::string base = temp_dir("rel3_le_box");
  std::string out;
  const std::string le = "--set scenario.type=lees_edwards --set lees_edwards.compress_max_time=50 --set time.t_end=60";
  // too small at the start: exit 2 naming the keys and the limit, nothing written
  EXPECT_EQ(run_cli(fmt::format("run -q {} --set lees_edwards.n_particles=4 --out {}/a", le, base), &out), 2) << out;
  EXPECT_TRUE(has(out, "lees_edwards.n_particles = 4")) << out;
  EXPECT_TRUE(has(out, "twice the interaction range, 2 × (largest diameter")) << out;
  EXPECT_FALSE(fs::exists(base + "/a"));
  EXPECT_EQ(run_cli(fmt::format("run -q {} --set lees_edwards.n_particles=60 --set lees_edwards.aspect=20 --out {}/b",
                                le, base),
                    &out),
            2)
      << out;
  EXPECT_TRUE(has(out, "ly = ")) << out;
  EXPECT_TRUE(has(out, "lees_edwards.aspect = 20")) << out;
  EXPECT_FALSE(fs::exists(base + "/b"));
  // large enough at the start, too small once the servo has compressed it: a failed
  // health check (exit 1), not a "complete" run with wrong physics
  EXPECT_EQ(run_cli(fmt::format("run -q {} --set capillary.enabled=false --set lees_edwards.n_particles=16 "
                                "--set lees_edwards.aspect=6 --set lees_edwards.phi_init=0.3 --out {}/c",
                                le, base),
                    &out),
            1)
      << out;
  EXPECT_TRUE(has(out, "the Lees–Edwards box is ly = ")) << out;
  EXPECT_TRUE(has(out, "then the servo")) << out;
  const std::string sum = read_text(base + "/c/summary.json");
  EXPECT_TRUE(has(sum, "\"failure\": \"health\"")) << sum;
  // the particles scenario's box keeps its message (the same check)
  write_text(base + "/two.csv", "x,y,vx,vy,omega,d,group\n0.5,0.5,0,0,0,1,system\n");
  EXPECT_EQ(
      run_cli(fmt::format(
                  "run -q --set scenario.type=particles --set particles.file={}/two.csv --set domain.periodic_x=true "
                  "--set domain.xlo=0 --set domain.xhi=1.5 --set domain.ylo=0 --set domain.yhi=10 "
                  "--set time.t_end=1 --out {}/d",
                  base, base),
              &out),
      2)
      << out;
  EXPECT_TRUE(has(out, "domain.xhi − domain.xlo = 1.5 is too small for this pack: a periodic box must be wider"))
      << out;
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

// ---------------------------------------------------------------- item 3

TEST(RunDir, ASymlinkedSnapshotsDirectoryIsNeverWrittenOrClearedThrough) {
  const std::string base = temp_dir("rel3_snaplink");
  const std::string run = base + "/run", mine = base + "/mine";
  std::string out;
  const std::string args =
      "--set scenario.type=particles --set time.t_end=2 --set output.snapshot_every=20 "
      "--set particles.file=" WETDEM_SOURCE_DIR_T "/examples/two_disks.csv";
  ASSERT_EQ(run_cli(fmt::format("run -q {} --out {}", args, run), &out), 0) << out;
  // the user's directory, with files of wetdem's snapshot names, linked in as snapshots/
  fs::create_directories(mine);
  write_text(mine + "/particles_000000.vtp", "my own file\n");
  write_text(mine + "/index.csv", "mine\n");
  fs::remove_all(run + "/snapshots");
  fs::create_directory_symlink(mine, run + "/snapshots");
  const auto before = wetdem::test::dir_contents(mine);
  EXPECT_EQ(run_cli(fmt::format("run -q {} --force --out {}", args, run), &out), 2) << out;
  EXPECT_TRUE(has(out, "is a symbolic link")) << out;
  EXPECT_TRUE(before == wetdem::test::dir_contents(mine));
  EXPECT_TRUE(fs::exists(run + "/summary.json"));  // the earlier run is not cleared either
  // a fresh directory with the link: the same
  fs::create_directories(base + "/fresh");
  fs::create_directory_symlink(mine, base + "/fresh/snapshots");
  EXPECT_EQ(run_cli(fmt::format("run -q {} --out {}/fresh", args, base), &out), 2) << out;
  EXPECT_TRUE(before == wetdem::test::dir_contents(mine));
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

// ---------------------------------------------------------------- item 4

TEST(Sweep, ARerunRemovesOnlyWetdemsFilesFromTheRunDirectory) {
  const std::string base = temp_dir("rel3_sweep_rerun");
  const std::string sweep = base + "/sweep.toml", out_dir = base + "/out";
  const auto plan = [&](double t_end) {
    write_text(
        sweep,
        fmt::format(
            "[sweep]\ndescription = \"rerun\"\n[set]\n\"scenario.type\" = \"particles\"\n\"particles.file\" = \"{}\"\n"
            "\"time.t_end\" = {}\n[grid]\n\"material.mu\" = [0.3]\n",
            WETDEM_SOURCE_DIR_T "/examples/two_disks.csv", t_end));
  };
  plan(1);
  std::string out;
  ASSERT_EQ(run_cli(fmt::format("sweep {} --out {} --jobs 1", sweep, out_dir), &out), 0) << out;
  std::string run;
  for (const auto& e : fs::directory_iterator(out_dir))
    if (e.is_directory() && fs::exists(e.path() / "sweep_config.toml")) run = e.path().string();
  ASSERT_FALSE(run.empty()) << out;
  write_text(run + "/my_notes.txt", "the user's notes\n");
  fs::create_directories(run + "/analysis");
  write_text(run + "/analysis/fit.py", "print(1)\n");
  // another config: the run is rerun from a clean start, the user's files stay
  plan(2);
  ASSERT_EQ(run_cli(fmt::format("sweep {} --out {} --jobs 1", sweep, out_dir), &out), 0) << out;
  EXPECT_EQ(read_text(run + "/my_notes.txt"), "the user's notes\n");
  EXPECT_EQ(read_text(run + "/analysis/fit.py"), "print(1)\n");
  EXPECT_TRUE(has(read_text(run + "/sweep_config.toml"), "t_end = 2")) << read_text(run + "/sweep_config.toml");
  EXPECT_TRUE(has(read_text(run + "/summary.json"), "\"status\": \"complete\""));
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

// ---------------------------------------------------------------- item 5

#ifdef WETDEM_TEST_HDF5
TEST(H5md, AFullDiskFailsTheRunWithExit1NotACrash) {
  // a real full disk at several sizes (the write fails in a snapshot, the checkpoint or the
  // trajectory): a failure reported and exit 1, never a crash at exit (exit 139)
  const std::string base = temp_dir("rel3_h5_full");
  for (const char* size : {"512k", "1m", "2m"}) {
    const std::string mnt = base + "/mnt_" + size;
    fs::create_directories(mnt);
    if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, (std::string("size=") + size).c_str()) != 0)
      GTEST_SKIP() << "cannot mount a tmpfs here: " << std::strerror(errno);
    std::string out;
    const int rc =
        run_cli(fmt::format("run -q --set protocol.period=100 --set protocol.compress_max_time=100 "
                            "--set protocol.servo_max_cycles=1 --set protocol.fixed_max_cycles=1 "
                            "--set protocol.measure_cycles=1 --set output.h5md=true --set output.snapshot_every=200 "
                            "--out {}/out",
                            mnt),
                &out);
    EXPECT_EQ(rc, 1) << size << ": " << out;
    EXPECT_TRUE(has(out, "No space left on device")) << size << ": " << out;
    ::umount(mnt.c_str());
  }
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

// ---------------------------------------------------------------- item 9

TEST(H5md, ATrajectoryRemovedWhileTheRunWritesItFailsTheRun) {
  const std::string base = temp_dir("rel3_h5_removed");
  const std::string run = base + "/run";
  const pid_t pid =
      spawn_sh(fmt::format("{} run -q --set protocol.period=100 --set protocol.compress_max_time=100 "
                           "--set protocol.servo_max_cycles=1 --set protocol.fixed_max_cycles=1 "
                           "--set protocol.measure_cycles=2 --set output.h5md=true --set output.snapshot_every=500 "
                           "--out {} > {}/log 2>&1",
                           WETDEM_BINARY, run, base));
  // once its layout is written (the first frame) and the run is under way
  const bool running = wait_for_file(run + "/snapshots/particles_000001.vtp", pid);
  fs::remove(run + "/trajectory.h5");
  const int rc = wait_rc(pid);
  ASSERT_TRUE(running) << "the run ended before its trajectory could be removed";
  const std::string log = read_text(base + "/log");
  EXPECT_EQ(rc, 1) << log;
  EXPECT_TRUE(has(log, "trajectory.h5: the file was removed or replaced while the run wrote it")) << log;
  EXPECT_TRUE(has(read_text(run + "/summary.json"), "\"failure\": \"io\""));
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}
#endif

// ---------------------------------------------------------------- item 8

TEST(BadInputRuntime, AFifoAsTheConfigOrParticleFileIsRefusedNotWaitedOn) {
  const std::string base = temp_dir("rel3_fifo");
  const std::string fifo = base + "/in.toml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  std::string out;
  // under `timeout`: a hang is the failure (exit 124), not a test that never ends
  EXPECT_EQ(run_timeout(fmt::format("run {} --out {}/o", fifo, base), &out), 2) << out;
  EXPECT_TRUE(has(out, "is a FIFO (named pipe), not a regular file")) << out;
  EXPECT_EQ(
      run_timeout(fmt::format("run --set scenario.type=particles --set particles.file={} --set time.t_end=1 --out {}/o",
                              fifo, base),
                  &out),
      2)
      << out;
  EXPECT_TRUE(has(out, "particles.file '" + fifo + "' is a FIFO")) << out;
  EXPECT_EQ(run_timeout(fmt::format("run --set shear_cell.packing={} --out {}/o", fifo, base), &out), 2) << out;
  EXPECT_TRUE(has(out, "shear_cell.packing '" + fifo + "' is a FIFO")) << out;
  EXPECT_FALSE(fs::exists(base + "/o"));
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

// ---------------------------------------------------------------- item 10

TEST(RunDir, ACheckpointWhoseStreamsAreShorterThanItSaysIsRefusedWithExit2) {
  const std::string base = temp_dir("rel3_short_stream");
  const std::string run = base + "/run";
  std::string out;
  // a run stopped at its end condition with its last checkpoint: the finished run extended
  // would continue the streams from the checkpoint's lengths
  ASSERT_EQ(
      run_cli(fmt::format("run -q {} --set checkpoint.every=700 --set output.every=300 --set time.t_end=40 --out {}",
                          kSmall, run),
              &out),
      0)
      << out;
  // a stopped run (SIGINT writes a checkpoint), its timeseries cut behind the checkpoint's back
  const pid_t pid = spawn_sh(
      fmt::format("{} run -q {} --set checkpoint.every=700 --set output.every=300 --set protocol.measure_cycles=5 "
                  "--out {}/b > /dev/null 2>&1",
                  WETDEM_BINARY, kSmall, base));
  const bool running = wait_for_file(base + "/b/checkpoint.bin", pid);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ::kill(-pid, SIGINT);
  EXPECT_EQ(wait_rc(pid), 130);
  ASSERT_TRUE(running);
  fs::resize_file(base + "/b/timeseries.csv.partial", 40);
  const auto before = wetdem::test::dir_contents(base + "/b");
  EXPECT_EQ(run_cli("run -q --resume " + base + "/b", &out), 2) << out;
  EXPECT_TRUE(has(out, "timeseries.csv.partial' at byte")) << out;
  EXPECT_TRUE(has(out, "has only 40 bytes")) << out;
  EXPECT_TRUE(before == wetdem::test::dir_contents(base + "/b"));
  // the extension of the finished run with its cycles.csv removed: the same
  fs::remove(run + "/cycles.csv");
  const auto before_run = wetdem::test::dir_contents(run);
  EXPECT_EQ(run_cli("run -q --resume " + run + " --set time.t_end=60", &out), 2) << out;
  EXPECT_TRUE(has(out, "is missing")) << out;
  EXPECT_TRUE(before_run == wetdem::test::dir_contents(run));
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

// ---------------------------------------------------------------- items 11, 12

TEST(BadInput, OverlongValuesAndLineBreaksAreRefusedNamingTheKeyAndQuotedShort) {
  const std::string base = temp_dir("rel3_long");
  std::string out;
  // a particles.file of 200 000 characters (from a TOML file: a single argument that long is
  // beyond the kernel's limit)
  write_text(base + "/long.toml",
             fmt::format("[scenario]\ntype = \"particles\"\n[particles]\nfile = \"{}\"\n[time]\nt_end = 1\n",
                         std::string(200000, 'a')));
  EXPECT_EQ(run_cli(fmt::format("run -q {}/long.toml --out {}/o", base, base), &out), 2) << out.substr(0, 600);
  EXPECT_TRUE(has(out, "particles.file '")) << out.substr(0, 600);
  EXPECT_TRUE(has(out, "the path is too long")) << out.substr(0, 600);
  EXPECT_FALSE(has(out, "unexpected error"));
  EXPECT_LT(out.size(), 2000u);
  // a value of 10 MB: quoted shortened, with its length
  write_text(base + "/big.toml", fmt::format("[scenario]\ntype = \"{}\"\n", std::string(10000000, 'x')));
  EXPECT_EQ(run_cli(fmt::format("run -q {}/big.toml --out {}/o", base, base), &out), 2) << out.substr(0, 600);
  EXPECT_TRUE(has(out, "scenario.type")) << out.substr(0, 600);
  EXPECT_TRUE(has(out, "(10000000 characters)")) << out.substr(0, 600);
  EXPECT_LT(out.size(), 2000u);
  // a --set key or value of 100 000 characters
  EXPECT_EQ(run_cli(fmt::format("run -q --set time.dt={} --out {}/o", std::string(100000, '7'), base), &out), 2)
      << out.substr(0, 600);
  EXPECT_LT(out.size(), 2000u) << out.substr(0, 600);
  EXPECT_EQ(run_cli(fmt::format("run -q --set {}=1 --out {}/o", std::string(100000, 'k'), base), &out), 2)
      << out.substr(0, 600);
  EXPECT_LT(out.size(), 2000u) << out.substr(0, 600);
  // a line break in --set smuggles TOML in
  EXPECT_EQ(run_cli(fmt::format("run -q --set 'time.dt=0.002\n[material]\nkn = 1' --out {}/o", base), &out), 2) << out;
  EXPECT_TRUE(has(out, "holds a line break")) << out;
  EXPECT_EQ(run_cli("config --set 'material.slip_rule=a\rb'", &out), 2) << out;
  EXPECT_TRUE(has(out, "holds a line break")) << out;
  EXPECT_FALSE(fs::exists(base + "/o"));
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

// ---------------------------------------------------------------- items 15, 16

TEST(RunDir, ARefusedResumeLeavesNothingAndResumeTakesNoOtherOut) {
  const std::string base = temp_dir("rel3_resume_dirs");
  const std::string empty = base + "/empty", run = base + "/run";
  fs::create_directories(empty);
  write_text(empty + "/notes.txt", "mine\n");
  std::string out;
  EXPECT_EQ(run_cli("run -q --resume " + empty, &out), 2) << out;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(empty)) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"notes.txt"});
  // --resume A --out B: refused (it would be ignored), B not made; --out A is A
  ASSERT_EQ(
      run_cli(fmt::format("run -q --set scenario.type=particles --set time.t_end=1 --set particles.file={} --out {}",
                          WETDEM_SOURCE_DIR_T "/examples/two_disks.csv", run),
              &out),
      0)
      << out;
  EXPECT_EQ(run_cli(fmt::format("run -q --resume {} --out {}/other", run, base), &out), 2) << out;
  EXPECT_TRUE(has(out, "a resumed run continues in its own directory")) << out;
  EXPECT_FALSE(fs::exists(base + "/other"));
  EXPECT_EQ(run_cli(fmt::format("run --resume {} --out {}/../run", run, run), &out), 0) << out;
  EXPECT_TRUE(has(out, "already complete")) << out;
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

// ---------------------------------------------------------------- item 18

TEST(Extend, ExtensionKilledInsideACheckpointWriteIsCompletedByResumingAgain) {
  // the extension 1 -> 2 measure cycles SIGKILLed the moment its k-th checkpoint.new.bin
  // appears (k = 1, 2: the switch's two writes; 3, 5: the extended run's own), i.e. while a
  // checkpoint is being written; a plain --resume, then the same --resume --set, end with
  // the bytes of a fresh run with 2 (config.toml apart: it records the change)
  const std::string base = temp_dir("rel3_ext_ck_kill");
  const std::string a = base + "/a", ref = base + "/ref";
  const std::string outs = " --set output.every=300 --set output.snapshot_every=1300 --set checkpoint.every=700";
  std::string out;
  ASSERT_EQ(run_cli(fmt::format("run -q --out {} {}{}", a, kSmall, outs), &out), 0) << out;
  ASSERT_EQ(run_cli(fmt::format("run -q --out {} {}{} --set protocol.measure_cycles=2", ref, kSmall, outs), &out), 0)
      << out;
  for (const int k : {1, 2, 3, 5}) {
    SCOPED_TRACE(fmt::format("killed at the appearance of checkpoint.new.bin number {}", k));
    const std::string c = base + fmt::format("/c{}", k);
    fs::copy(a, c, fs::copy_options::recursive);
    const pid_t pid = spawn_sh(
        fmt::format("{} run -q --resume {} --set protocol.measure_cycles=2 > /dev/null 2>&1", WETDEM_BINARY, c));
    int seen = 0;
    bool present = false, ended = false;
    const auto t0 = std::chrono::steady_clock::now();
    while (seen < k && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120)) {
      const bool now = fs::exists(c + "/checkpoint.new.bin");
      if (now && !present) ++seen;
      present = now;
      int st = 0;
      if (seen < k && ::waitpid(pid, &st, WNOHANG) == pid) {
        ended = true;
        break;
      }
    }
    if (!ended) {
      ::kill(-pid, SIGKILL);
      (void)wait_rc(pid);
    }
    EXPECT_EQ(run_cli("run -q --resume " + c, &out), 0) << out;
    EXPECT_EQ(run_cli("run -q --resume " + c + " --set protocol.measure_cycles=2", &out), 0) << out;
    for (const char* f : {"timeseries.csv", "cycles.csv", "alpha_bins.csv", "final_state.csv", "snapshots/index.csv"})
      EXPECT_TRUE(read_text(ref + "/" + f) == read_text(c + "/" + f)) << f;
    EXPECT_EQ(summary_without_timing(read_text(ref + "/summary.json")),
              summary_without_timing(read_text(c + "/summary.json")));
  }
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

// ---------------------------------------------------------------- item 14

TEST(BadInput, DiametersWhoseMassUnderflowsAreRefusedNamingTheirSource) {
  // d = 1e-200: d² underflows to 0, the collision time to 0, and the time-step message
  // would read "collision time 0 ... allowed time.dt ≤ 0"
  const std::string base = temp_dir("rel3_tiny_d");
  write_text(base + "/p.csv", "x,y,vx,vy,omega,d,group\n0,0,0,0,0,1e-200,system\n5,0,0,0,0,1,system\n");
  std::string out;
  EXPECT_EQ(run_cli(fmt::format("run -q --out {}/a --set scenario.type='\"particles\"' --set particles.file={}/p.csv "
                                "--set time.t_end=1",
                                base, base),
                    &out),
            2)
      << out;
  EXPECT_TRUE(has(out, "p.csv:2: column 'd' = 1e-200")) << out;
  EXPECT_TRUE(has(out, "allowed 1e-50 ≤ d ≤ 1e+50")) << out;
  EXPECT_FALSE(has(out, "collision time 0")) << out;
  EXPECT_FALSE(fs::exists(base + "/a"));
  // the shear cell's own diameters (no file): the keys that set them are named
  EXPECT_EQ(run_cli(fmt::format("run -q --out {}/b --set shear_cell.d_min=1e-200 --set shear_cell.d_max=1e-200 "
                                "--set shear_cell.grid_spacing=1",
                                base),
                    &out),
            2)
      << out;
  EXPECT_TRUE(has(out, "shear_cell.d_min / shear_cell.d_max")) << out;
  EXPECT_TRUE(has(out, "has d = 1e-200")) << out;
  EXPECT_FALSE(has(out, "collision time 0")) << out;
  EXPECT_FALSE(has(out, "time.dt ≤ 0")) << out;
  EXPECT_FALSE(fs::exists(base + "/b"));
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

// ---------------------------------------------------------------- item 6

namespace {

/// `wetdem ARGS` (output in `log`): its exit code, wall seconds and peak RSS in MiB.
struct Measured {
  int rc = -1;
  double seconds = 0, rss_mib = 0;
};
Measured run_measured(const std::string& args, const std::string& log) {
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = spawn_sh(fmt::format("{} {} > {} 2>&1", WETDEM_BINARY, args, log));
  int st = 0;
  struct rusage ru {};
  while (::wait4(pid, &st, 0, &ru) < 0 && errno == EINTR) {
  }
  Measured m;
  m.rc = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m.rss_mib = static_cast<double>(ru.ru_maxrss) / 1024.0;  // kilobytes on Linux
  return m;
}

}  // namespace

TEST(BadInput, AHugeOverlappingPackIsRefusedQuicklyInBoundedMemory) {
  // 50 176 disks on a unit grid with d = 10 (a file whose diameters are in the wrong
  // units): each disk overlaps ~300 others, so the neighbour list alone would hold millions
  // of pairs before the initial health check refused it
  const std::string base = temp_dir("rel3_crowded");
  std::string csv = "x,y,vx,vy,omega,d,group\n";
  const int n = 224;
  for (int k = 0; k < n * n; ++k) csv += fmt::format("{},{},0,0,0,10,system\n", k % n, k / n);
  write_text(base + "/big.csv", csv);
  const Measured m = run_measured(fmt::format("run -q --out {}/a --set scenario.type='\"particles\"' --set "
                                              "particles.file={}/big.csv --set time.t_end=1",
                                              base, base),
                                  base + "/log");
  std::string out = read_text(base + "/log");
  EXPECT_EQ(m.rc, 2) << out;
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer's shadow memory and quarantine make time and memory no measure here:
  // the release pass of the suite checks both bounds
  (void)m.seconds;
#else
  EXPECT_LT(m.seconds, 10.0) << out;
  EXPECT_LT(m.rss_mib, 200.0) << out;  // the file's text and its rows; no neighbour list
#endif
  EXPECT_TRUE(has(out, "particles.file '" + base + "/big.csv': its 50176 disks cover an area of")) << out;
  EXPECT_TRUE(has(out, "the bounding box of the disks, 233 × 233")) << out;
  EXPECT_TRUE(has(out, "is the file in units of the mean diameter")) << out;
  EXPECT_FALSE(fs::exists(base + "/a"));
  // a few duplicated rows in a pack of the right density: the overlaps are counted and the
  // first pair named, before any neighbour list is built
  std::string pack = "x,y,vx,vy,omega,d,group\n";
  for (int k = 0; k < 100; ++k) pack += fmt::format("{},{},0,0,0,1,system\n", -9.5 + 2 * (k % 10), -4.5 + (k / 10));
  pack += "-9.5,-4.5,0,0,0,1,system\n-7.5,-4.5,0,0,0,1,system\n-5.3,-4.5,0,0,0,1,system\n";
  write_text(base + "/pack.csv", pack);
  EXPECT_EQ(run_cli(fmt::format("run -q --out {}/b {} --set shear_cell.packing={}/pack.csv", base, kSmall, base), &out),
            2)
      << out;
  EXPECT_TRUE(has(out, "shear_cell.packing '" + base +
                           "/pack.csv': 3 pairs of disks overlap by more than health.max_overlap = 0.4"))
      << out;
  EXPECT_TRUE(has(out, "the first: particle 0 (data row 1) at (-9.5, -4.5) with d = 1 and particle 100 (data row 101)"))
      << out;
  EXPECT_FALSE(fs::exists(base + "/b"));
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

// ---------------------------------------------------------------- item 7

TEST(Extend, ARunFromALeesEdwardsRunStartsFromItsFinalStateAndCompletes) {
  const std::string base = temp_dir("rel3_le_from");
  const std::string src = base + "/src", b = base + "/b", one = base + "/one";
  const std::string le =
      "--set scenario.type=lees_edwards --set lees_edwards.n_particles=120 --set lees_edwards.window=0.05 "
      "--set lees_edwards.shear_rate=2e-3 --set lees_edwards.compress_max_time=100 --set lees_edwards.measure_cycles=1 "
      "--set output.every=300";
  std::string out;
  ASSERT_EQ(run_cli(fmt::format("run -q --out {} {}", src, le), &out), 0) << out;
  // a branch at another shear rate: its own protocol from the beginning, to its end
  ASSERT_EQ(run_cli(fmt::format("run -q --from {} --out {} --set lees_edwards.shear_rate=4e-3", src, b), &out), 0)
      << out;
  const std::string sb = read_text(b + "/summary.json");
  EXPECT_EQ(json_field(sb, "status"), "complete") << sb;
  EXPECT_TRUE(has(sb, "\"from\": \"" + src + "\"")) << sb;
  EXPECT_TRUE(has(read_text(b + "/config.toml"), "shear_rate = 0.004"));
  const auto ts = wetdem::test::read_csv(b + "/timeseries.csv");
  ASSERT_GT(ts.rows.size(), 1u);
  EXPECT_EQ(ts.num(0, "t"), 0.0);  // a new run: its clock and phases from the start
  EXPECT_EQ(ts.str(0, "phase"), "compress");
  // one step of the branch: the source's final particles, moved by at most a step
  ASSERT_EQ(run_cli(fmt::format("run -q --from {} --out {} --set time.t_end=0.02", src, one), &out), 0) << out;
  const auto f0 = wetdem::test::read_csv(src + "/final_state.csv"),
             f1 = wetdem::test::read_csv(one + "/final_state.csv");
  ASSERT_EQ(f0.rows.size(), f1.rows.size());
  std::size_t close = 0;
  for (std::size_t r = 0; r < f0.rows.size(); ++r) {
    EXPECT_EQ(f0.str(r, "d"), f1.str(r, "d")) << r;
    close += std::fabs(f0.num(r, "x") - f1.num(r, "x")) < 1e-2 && std::fabs(f0.num(r, "y") - f1.num(r, "y")) < 1e-2;
  }
  EXPECT_GE(close, f0.rows.size() - 5) << "the branch did not start from the source's final positions";
  // what makes the pack may not change
  EXPECT_EQ(run_cli(fmt::format("run -q --from {} --out {}/c --set lees_edwards.n_particles=121", src, base), &out), 2)
      << out;
  EXPECT_TRUE(has(out, "lees_edwards.n_particles = 121")) << out;
  EXPECT_FALSE(fs::exists(base + "/c"));
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

// ---------------------------------------------------------------- item 13

TEST(BadInput, KeysOnlyAnotherScenarioReadsAreRefusedUnlessAtTheirDefault) {
  const std::string base = temp_dir("rel3_other_keys");
  write_text(base + "/p.csv", "x,y,vx,vy,omega,d,group\n0,0,0,0,0,1,system\n3,0,0,0,0,1,system\n");
  const std::string particles =
      fmt::format("--set scenario.type='\"particles\"' --set particles.file={}/p.csv --set time.t_end=1", base);
  std::string out;
  // protocol.p_init does nothing in the particles scenario
  EXPECT_EQ(run_cli(fmt::format("run -q --out {}/a {} --set protocol.p_init=0.3", base, particles), &out), 2) << out;
  EXPECT_TRUE(has(out,
                  "protocol.p_init (--set protocol.p_init) = 0.3: [protocol] is read only by scenario.type = "
                  "\"shear_cell\", and this "
                  "run's is \"particles\""))
      << out;
  EXPECT_FALSE(fs::exists(base + "/a"));
  // a Lees–Edwards key in a shear cell, from a file
  write_text(base + "/cell.toml", "[lees_edwards]\nshear_rate = 0.01\n");
  EXPECT_EQ(run_cli(fmt::format("run -q {}/cell.toml --out {}/b {}", base, base, kSmall), &out), 2) << out;
  EXPECT_TRUE(has(out, "lees_edwards.shear_rate (" + base +
                           "/cell.toml:2) = 0.01: [lees_edwards] is read only by "
                           "scenario.type = \"lees_edwards\""))
      << out;
  EXPECT_FALSE(fs::exists(base + "/b"));
  // at its default it passes (every key of a config.toml wetdem wrote is set), and the
  // run's own config.toml runs again
  ASSERT_EQ(run_cli(fmt::format("run -q --out {}/c {} --set protocol.p_init=0.2", base, particles), &out), 0) << out;
  EXPECT_EQ(run_cli(fmt::format("run -q {}/c/config.toml --out {}/d", base, base), &out), 0) << out;
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}
