// Restart exactness and checkpoint refusal, through the `wetdem` binary.
//
// Why: a checkpoint is only worth something if a run stopped at any moment and resumed
// gives the very bytes an uninterrupted run gives, and if a damaged or foreign
// checkpoint is refused before anything is touched. So every test here compares whole
// output files byte for byte (summary.json without its timing fields) against an
// uninterrupted reference run, for a wet and a dry shear cell and for the particles
// scenario, with the run killed by SIGKILL (no chance to clean up) or stopped by
// SIGTERM/SIGINT (checkpoint, summary "interrupted", exit 128 + signal).
//
// The kill moments come from a fixed-seed generator (reproducible), scaled by the wall
// time of the reference run (so they land at varied points of the run, mid-cycle, on any
// machine and under sanitizers). Checkpoints every 700 steps, timeseries rows every 300
// and snapshots every 1300 are deliberately out of step with each other and with the
// cycle length, so the stream offsets recorded in a checkpoint are exercised.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "core/hash.hpp"
#include "sim/checkpoint.hpp"
#include "support/test_support.hpp"

namespace fs = std::filesystem;
using wetdem::test::read_text;
using wetdem::test::summary_without_timing;
using wetdem::test::temp_dir;
using wetdem::test::write_text;

namespace {

// ---------------------------------------------------------------- processes

struct Exit {
  bool signaled = false;
  int code = -1;  ///< exit code, or the signal number when signaled
};

Exit decode(int status) {
  Exit e;
  if (WIFSIGNALED(status)) {
    e.signaled = true;
    e.code = WTERMSIG(status);
  } else if (WIFEXITED(status)) {
    e.code = WEXITSTATUS(status);
  }
  return e;
}

/// Start `wetdem ARGS` in its own session (so a signal to the group reaches only it),
/// stdout and stderr into `log`.
pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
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
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

Exit wait_for(pid_t pid) {
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  return decode(st);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Interrupted {
  bool interrupted = false;  ///< the signal arrived before the run ended
  Exit exit;
  std::string log;
};

/// Run `args`, wait until `dir`/checkpoint.bin exists, then `delay_s` more, then send
/// `sig` to it. If the run ends first, `interrupted` is false.
Interrupted run_and_signal(const std::vector<std::string>& args, const std::string& dir, int sig, double delay_s) {
  const std::string log = dir + ".log";
  const pid_t pid = spawn(args, log);
  Interrupted r;
  const auto t0 = std::chrono::steady_clock::now();
  int st = 0;
  bool ended = false;
  while (!fs::exists(dir + "/checkpoint.bin") && seconds_since(t0) < 300) {
    if (::waitpid(pid, &st, WNOHANG) == pid) {
      ended = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  const auto t1 = std::chrono::steady_clock::now();
  while (!ended && seconds_since(t1) < delay_s) {
    if (::waitpid(pid, &st, WNOHANG) == pid) {
      ended = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  if (ended) {
    r.exit = decode(st);
  } else {
    ::kill(-pid, sig);
    r.exit = wait_for(pid);
    r.interrupted = !(r.exit.code == 0 && !r.exit.signaled);
  }
  r.log = read_text(log);
  return r;
}

// ---------------------------------------------------------------- files

std::vector<std::string> listing(const std::string& dir) {
  std::vector<std::string> names;
  if (!fs::is_directory(dir)) return names;
  for (const auto& e : fs::recursive_directory_iterator(dir)) names.push_back(fs::relative(e.path(), dir).string());
  std::sort(names.begin(), names.end());
  return names;
}

/// The run in `got` has the outputs of the reference run `ref`, byte for byte.
void expect_same_outputs(const std::string& ref, const std::string& got) {
  SCOPED_TRACE("reference " + ref + " vs " + got);
  // the same set of files: no .partial, no temporaries, no extra or missing snapshot
  EXPECT_EQ(listing(ref), listing(got));
  for (const auto& f : listing(ref)) {
    // checkpoint.bin records the wall time spent: compared by the resumes it allows, not bytes
    // .wetdem-run holds the run id, .wetdem.lock is empty; checkpoint.prev.bin as checkpoint.bin
    if (fs::is_directory(ref + "/" + f) || f == "summary.json" || f.rfind("checkpoint", 0) == 0 ||
        f.rfind(".wetdem", 0) == 0)
      continue;
    const std::string a = read_text(ref + "/" + f), b = read_text(got + "/" + f);
    EXPECT_TRUE(a == b) << f << " differs (" << a.size() << " vs " << b.size() << " bytes)";
  }
  EXPECT_EQ(summary_without_timing(read_text(ref + "/summary.json")),
            summary_without_timing(read_text(got + "/summary.json")));
  EXPECT_NE(read_text(got + "/summary.json").find("\"status\": \"complete\""), std::string::npos);
}

struct FileState {
  std::uint64_t hash = 0;
  std::int64_t size = 0;
  std::int64_t mtime_ns = 0;
  bool operator==(const FileState&) const = default;
};

/// Content hash, size and mtime of every file under `dir`.
std::map<std::string, FileState> dir_state(const std::string& dir) {
  std::map<std::string, FileState> m;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string text = read_text(e.path().string());
    wetdem::Fnv1a h;
    h.add_string(text);
    struct stat st {};
    ::stat(e.path().c_str(), &st);
    m[fs::relative(e.path(), dir).string()] = {
        h.value(), static_cast<std::int64_t>(text.size()),
        static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec};
  }
  return m;
}

// ---------------------------------------------------------------- scenarios

/// Output settings shared by all scenarios: frequent checkpoints, rows and snapshots
/// (both formats), out of step with each other.
const std::vector<std::string> kOutputSets = {"checkpoint.every=700", "output.every=300", "output.snapshot_every=1300",
                                              "output.snapshot_format=both"};

std::vector<std::string> shear_sets(bool wet) {
  std::vector<std::string> s = {"protocol.period=100", "protocol.compress_max_time=100", "protocol.servo_max_cycles=1",
                                "protocol.fixed_max_cycles=1", "protocol.measure_cycles=1"};
  if (!wet) s.push_back("capillary.enabled=false");
  return s;
}

/// A periodic gas with four driven particles moving through it (so the driven-particle
/// work and its history are checkpointed too). Returns the config overrides.
std::vector<std::string> particles_sets(const std::string& dir) {
  auto gas = wetdem::test::random_gas(7, 204, 24.0, 24.0, 0.8, 1.2, 0.14, 0.05);
  std::string csv = "x,y,vx,vy,omega,d,group\n";
  for (std::size_t k = 0; k < gas.size(); ++k) {
    const auto& p = gas[k];
    if (k < 4)
      csv += fmt::format("{},{},0.1,0,0,{},driven\n", p.x, p.y, p.d);
    else
      csv += fmt::format("{},{},{},{},{},{},system\n", p.x, p.y, p.vx, p.vy, p.omega, p.d);
  }
  const std::string file = dir + "/gas.csv";
  write_text(file, csv);
  return {"scenario.type=particles", "particles.file=" + file, "time.t_end=1000", "domain.periodic_x=true",
          "domain.periodic_y=true",  "domain.xhi=24",          "domain.yhi=24",   "output.events=true"};
}

/// A wet Lees–Edwards box: compression by the box-height servo, then steady shear across
/// the sliding boundaries (bridges and springs across them are checkpointed too).
std::vector<std::string> lees_edwards_sets() {
  return {"scenario.type=lees_edwards",         "lees_edwards.n_particles=150", "lees_edwards.window=0.05",
          "lees_edwards.compress_max_time=200", "lees_edwards.settle_cycles=1", "lees_edwards.measure_cycles=2",
          "lees_edwards.shear_rate=2e-3"};
}

std::vector<std::string> run_args(const std::vector<std::string>& sets, const std::string& out) {
  std::vector<std::string> a = {"run", "-q", "--out", out};
  for (const auto& s : sets) {
    a.push_back("--set");
    a.push_back(s);
  }
  for (const auto& s : kOutputSets) {
    a.push_back("--set");
    a.push_back(s);
  }
  return a;
}

std::string cli(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) s += "'" + a + "' ";
  return s;
}

/// Reference run; returns its wall time.
double reference_run(const std::vector<std::string>& sets, const std::string& out) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string log;
  const int rc = wetdem::test::run_cli(cli(run_args(sets, out)), &log);
  EXPECT_EQ(rc, 0) << log;
  return seconds_since(t0);
}

/// Interrupt a run with `sig` at a moment drawn from `rng` (retrying earlier if the run
/// ended before it), with the given arguments; checks what the interruption must leave.
void interrupt(const std::vector<std::string>& args, const std::string& dir, int sig, double t_ref,
               std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.1, 0.8);
  double frac = u(rng);
  for (int attempt = 0; attempt < 5; ++attempt, frac *= 0.4) {
    const Interrupted r = run_and_signal(args, dir, sig, frac * t_ref);
    if (!r.interrupted) {
      ASSERT_EQ(r.exit.code, 0) << "the run failed on its own: " << r.log;
      // it ended before the signal: once more, earlier (a fresh run into a complete one
      // would be refused without --force: start from an empty directory)
      if (std::find(args.begin(), args.end(), "--resume") == args.end()) fs::remove_all(dir);
      continue;
    }
    if (sig == SIGKILL && !fs::exists(dir + "/timeseries.csv.partial") && fs::exists(dir + "/timeseries.csv")) {
      // killed while the run was finishing its outputs (its streams already have their
      // final names; on a loaded machine that window is wide): this test is about a kill
      // in mid-run, so once more, earlier
      if (std::find(args.begin(), args.end(), "--resume") == args.end()) fs::remove_all(dir);
      continue;
    }
    SCOPED_TRACE(fmt::format("signal {} after {:.3f} s ({:.2f} of the reference run)", sig, frac * t_ref, frac));
    if (sig == SIGKILL) {
      EXPECT_TRUE(r.exit.signaled && r.exit.code == SIGKILL) << r.log;
    } else {
      // the run notices the signal, writes a checkpoint and the summary, exits 128 + signal
      EXPECT_FALSE(r.exit.signaled) << r.log;
      EXPECT_EQ(r.exit.code, 128 + sig) << r.log;
      const std::string summary = read_text(dir + "/summary.json");
      EXPECT_NE(summary.find("\"status\": \"interrupted\""), std::string::npos) << summary;
      EXPECT_NE(summary.find("wetdem run --resume " + dir), std::string::npos) << summary;
    }
    EXPECT_TRUE(fs::exists(dir + "/checkpoint.bin"));
    EXPECT_TRUE(fs::exists(dir + "/timeseries.csv.partial"));
    EXPECT_FALSE(fs::exists(dir + "/timeseries.csv"));
    return;
  }
  FAIL() << "the run always ended before the signal";
}

void resume_to_end(const std::string& dir, const std::vector<std::string>& extra = {}) {
  std::string log;
  const int rc = wetdem::test::run_cli("run -q --resume " + dir + " " + cli(extra), &log);
  EXPECT_EQ(rc, 0) << log;
}

/// The whole check for one scenario: reference; SIGKILL, resume, SIGINT or SIGKILL again,
/// resume to the end; SIGTERM, resume to the end. Every result equals the reference.
void check_scenario(const std::string& tag, const std::vector<std::string>& sets, std::uint64_t seed,
                    const std::vector<std::string>& resume_extra = {}, const std::string& remove_before_resume = "") {
  const std::string base = temp_dir("restart_" + tag);
  std::mt19937_64 rng(seed);
  const std::string ref = base + "/ref";
  const double t_ref = reference_run(sets, ref);
  ASSERT_TRUE(fs::exists(ref + "/summary.json"));
  ASSERT_TRUE(fs::exists(ref + "/snapshots/dump.lammpstrj"));
  ASSERT_TRUE(fs::exists(ref + "/particles.pvd"));
  ASSERT_TRUE(fs::exists(ref + "/snapshots/particles_000003.vtp"));

  {  // SIGKILL, then the resumed run is stopped again (SIGINT), then resumed to the end
    SCOPED_TRACE("SIGKILL, resume, SIGINT, resume");
    const std::string dir = base + "/kill";
    interrupt(run_args(sets, dir), dir, SIGKILL, t_ref, rng);
    if (!remove_before_resume.empty()) fs::rename(remove_before_resume, remove_before_resume + ".away");
    std::vector<std::string> resume = {"run", "-q", "--resume", dir};
    resume.insert(resume.end(), resume_extra.begin(), resume_extra.end());
    std::uniform_real_distribution<double> u(0.0, 0.3);
    const Interrupted again = run_and_signal(resume, dir, SIGINT, u(rng) * t_ref);
    if (again.interrupted) {
      // 130 once the run has installed its handler; before that SIGINT kills it outright
      EXPECT_TRUE(again.exit.signaled ? again.exit.code == SIGINT : again.exit.code == 130) << again.log;
    } else {
      EXPECT_EQ(again.exit.code, 0) << again.log;
    }
    if (again.interrupted) resume_to_end(dir, resume_extra);
    if (!remove_before_resume.empty()) fs::rename(remove_before_resume + ".away", remove_before_resume);
    expect_same_outputs(ref, dir);
  }
  {  // a second SIGKILL at another moment
    SCOPED_TRACE("SIGKILL, resume");
    const std::string dir = base + "/kill2";
    interrupt(run_args(sets, dir), dir, SIGKILL, t_ref, rng);
    resume_to_end(dir, resume_extra);
    expect_same_outputs(ref, dir);
  }
  {  // SIGTERM
    SCOPED_TRACE("SIGTERM, resume");
    const std::string dir = base + "/term";
    interrupt(run_args(sets, dir), dir, SIGTERM, t_ref, rng);
    resume_to_end(dir, resume_extra);
    expect_same_outputs(ref, dir);
  }
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

}  // namespace

TEST(Restart, LeesEdwardsBoxKilledOrStoppedAndResumedIsByteIdentical) {
  check_scenario("lees_edwards", lees_edwards_sets(), 4242);
}

TEST(Restart, WetShearCellKilledOrStoppedAndResumedIsByteIdentical) {
  check_scenario("wet", shear_sets(true), 20240601);
}

TEST(Restart, DissipationSharesKilledOrStoppedAndResumedOnTwoThreadsAreByteIdentical) {
  // output.dissipation: the shares and each contact's own losses are checkpointed (final_state.csv,
  // the snapshots' columns and the contact tables equal the reference's)
  auto sets = shear_sets(true);
  sets.push_back("output.dissipation=true");
  check_scenario("dissipation", sets, 2929, {"--threads", "2"});
}

TEST(Restart, DryShearCellKilledOrStoppedAndResumedIsByteIdentical) {
  check_scenario("dry", shear_sets(false), 777);
}

namespace {

/// output.profiles with `sets`: the reference run, one on two threads and one killed and
/// resumed write the same `files` (and, killed, every file) byte for byte.
void check_profiles(const std::string& tag, const std::vector<std::string>& sets, std::uint64_t seed,
                    const std::vector<std::string>& files) {
  const std::string base = temp_dir("restart_" + tag);
  std::mt19937_64 rng(seed);
  const std::string ref = base + "/ref";
  const double t_ref = reference_run(sets, ref);
  const std::string prof = read_text(ref + "/profiles.csv");
  ASSERT_GT(std::count(prof.begin(), prof.end(), '\n'), 24);  // a header and at least one cycle of 24 bins
  // the checkpoint carries the stream's length and the accumulators
  EXPECT_NE(read_text(ref + "/checkpoint.bin").find("end_off_profiles"), std::string::npos);
  for (const auto& f : files) ASSERT_TRUE(fs::exists(ref + "/" + f)) << f;
  {
    SCOPED_TRACE("two threads");
    const std::string dir = base + "/threads2";
    std::vector<std::string> args = run_args(sets, dir);
    args.push_back("--threads");
    args.push_back("2");
    std::string log;
    EXPECT_EQ(wetdem::test::run_cli(cli(args), &log), 0) << log;
    for (const auto& f : files)
      EXPECT_TRUE(read_text(dir + "/" + f) == read_text(ref + "/" + f)) << f << " differs on 2 threads";
  }
  {
    SCOPED_TRACE("SIGKILL, resume");
    const std::string dir = base + "/kill";
    interrupt(run_args(sets, dir), dir, SIGKILL, t_ref, rng);
    EXPECT_TRUE(fs::exists(dir + "/profiles.csv.partial"));
    resume_to_end(dir);
    expect_same_outputs(ref, dir);  // the files among them, byte for byte (maps/ too)
  }
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

}  // namespace

TEST(Restart, ProfilesAreByteIdenticalOnTwoThreadsAndAfterAKillAndResume) {
  // output.profiles with profiles.alpha and profiles.map: profiles.csv, profiles_alpha.csv,
  // the maps and the accumulators in the checkpoint
  std::vector<std::string> sets = shear_sets(true);
  for (const char* s : {"output.profiles=true", "profiles.alpha=true", "profiles.map=true"}) sets.push_back(s);
  check_profiles("profiles", sets, 2912,
                 {"profiles.csv", "profiles_alpha.csv", "maps.pvd", "maps/cycle_000001.vti", "maps/cycle_000003.vti"});
}

TEST(Restart, ProfileWindowsOfTheParticlesScenarioAreByteIdenticalOnTwoThreadsAndAfterAKill) {
  // with output.dissipation too: the pairs' own sums that both read, and the profiles' marks
  const std::string base = temp_dir("restart_windows_input");
  std::vector<std::string> sets = particles_sets(base);
  for (const char* s : {"time.t_end=300", "output.profiles=true", "profiles.every=2500", "profiles.map=true",
                        "capillary.enabled=true", "output.dissipation=true"})
    sets.push_back(s);
  check_profiles("windows", sets, 4242, {"profiles.csv", "maps.pvd", "maps/window_000001.vti"});
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(Restart, ParticlesScenarioResumedWithoutItsInputFileOnTwoThreadsIsByteIdentical) {
  // the checkpoint holds the particles: the resumed run does not read the CSV again (it
  // is moved away meanwhile), and the thread count does not change the result
  const std::string base = temp_dir("restart_particles_input");
  const auto sets = particles_sets(base);
  check_scenario("particles", sets, 99, {"--threads", "2"}, base + "/gas.csv");
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

// ---------------------------------------------------------------- finishing and refusal

namespace {

/// A short wet run stopped by SIGTERM after its first checkpoint: a run directory that
/// `--resume` would continue.
std::string interrupted_run(const std::string& base) {
  const std::string dir = base + "/run";
  const auto args = run_args(shear_sets(true), dir);
  for (double delay = 0.05; delay > 1e-4; delay *= 0.3) {
    fs::remove_all(dir);
    const Interrupted r = run_and_signal(args, dir, SIGTERM, delay);
    if (r.interrupted) {
      EXPECT_EQ(r.exit.code, 143) << r.log;
      return dir;
    }
  }
  ADD_FAILURE() << "could not interrupt the run";
  return dir;
}

std::string checkpoint_with_checksum(std::string f) {
  // the checksum (FNV-1a over everything before it) of a patched file, so that only the
  // check aimed at can refuse it
  wetdem::Fnv1a h;
  h.add(f.data(), f.size() - 8);
  const std::uint64_t sum = h.value();
  std::memcpy(f.data() + f.size() - 8, &sum, 8);
  return f;
}

std::string with_payload_size(std::string f) {
  const std::uint64_t size = f.size() - 24 - 8;
  std::memcpy(f.data() + 16, &size, 8);
  return f;
}

struct Bad {
  std::string name;
  std::string content;
  std::string message;  ///< a substring the refusal must contain
};

}  // namespace

TEST(CheckpointRefusal, DamagedTruncatedOrOtherVersionCheckpointsAreRefusedAndChangeNothing) {
  const std::string base = temp_dir("ck_refusal");
  const std::string good = interrupted_run(base);
  // only one checkpoint: the fallback to the older one is tested in RunDir.* (run_dir_test.cpp)
  fs::remove(good + "/checkpoint.prev.bin");
  const std::string ck = read_text(good + "/checkpoint.bin");
  ASSERT_GT(ck.size(), 1000u);
  ASSERT_EQ(ck.substr(0, 8), "WETDEMCK");
  const std::size_t n = ck.size();

  std::vector<Bad> bad;
  for (std::size_t len : {std::size_t{0}, std::size_t{5}, std::size_t{8}, std::size_t{20}, std::size_t{31},
                          std::size_t{100}, n / 3, n / 2, n - 9, n - 1})
    bad.push_back({fmt::format("truncated to {} bytes", len), ck.substr(0, len),
                   len < 8 ? "not a wetdem checkpoint" : "truncated"});
  for (std::size_t at : {std::size_t{2}, std::size_t{8}, std::size_t{13}, std::size_t{17}, std::size_t{30},
                         std::size_t{200}, n / 2, n - 12, n - 1}) {
    std::string f = ck;
    f[at] = static_cast<char>(f[at] ^ 0x10);
    const char* msg = at < 8                ? "not a wetdem checkpoint"
                      : at < 12             ? "version-"
                      : at >= 16 && at < 24 ? "truncated or corrupted"
                                            : "corrupted";
    bad.push_back({fmt::format("byte {} flipped", at), f, msg});
  }
  {
    std::string f = ck;
    std::memcpy(f.data(), "WETDEMCX", 8);
    bad.push_back({"wrong magic", checkpoint_with_checksum(f), "not a wetdem checkpoint"});
  }
  bad.push_back({"a text file", "[time]\ndt = 0.02\n", "not a wetdem checkpoint"});
  for (std::uint32_t v : {0u, wetdem::kCheckpointVersion - 1, wetdem::kCheckpointVersion + 1,
                          1000u}) {  // two older and two newer formats
    std::string f = ck;
    std::memcpy(f.data() + 8, &v, 4);
    bad.push_back(
        {fmt::format("version {}", v), checkpoint_with_checksum(f), fmt::format("is a version-{} checkpoint", v)});
    bad.push_back({fmt::format("version {} (the supported one named)", v), checkpoint_with_checksum(f),
                   fmt::format("reads version {} only", wetdem::kCheckpointVersion)});
  }
  {
    std::string f = ck;
    f.insert(n - 8, "12345678");
    bad.push_back({"appended bytes, consistent length and checksum", checkpoint_with_checksum(with_payload_size(f)),
                   "unexpected data after the state"});
  }
  for (std::size_t cut : {std::size_t{40}, std::size_t{4000}, (n - 32) / 2, n - 40}) {
    // the payload cut short, the header and checksum made consistent: the reader must
    // notice that the data ends early, whatever field the cut falls in
    std::string f = ck.substr(0, 24 + cut) + ck.substr(n - 8);
    bad.push_back({fmt::format("payload cut to {} bytes, consistent length and checksum", cut),
                   checkpoint_with_checksum(with_payload_size(f)), "ends early"});
  }

  for (const auto& b : bad) {
    SCOPED_TRACE(b.name);
    const std::string dir = base + "/case";
    fs::remove_all(dir);
    fs::copy(good, dir, fs::copy_options::recursive);
    write_text(dir + "/checkpoint.bin", b.content);
    const auto before = dir_state(dir);
    std::string log;
    const int rc = wetdem::test::run_cli("run -q --resume " + dir, &log);
    EXPECT_EQ(rc, 2) << log;
    EXPECT_NE(log.find(b.message), std::string::npos) << log;
    EXPECT_NE(log.find("checkpoint"), std::string::npos) << log;
    EXPECT_EQ(log.find("unexpected error"), std::string::npos) << log;
    EXPECT_TRUE(dir_state(dir) == before) << "the run directory was modified";
  }
  {  // no checkpoint at all
    const std::string dir = base + "/case";
    fs::remove_all(dir);
    fs::copy(good, dir, fs::copy_options::recursive);
    fs::remove(dir + "/checkpoint.bin");
    const auto before = dir_state(dir);
    std::string log;
    EXPECT_EQ(wetdem::test::run_cli("run -q --resume " + dir, &log), 2) << log;
    EXPECT_NE(log.find("no checkpoint at"), std::string::npos) << log;
    EXPECT_TRUE(dir_state(dir) == before);
  }
  {  // and the intact one still resumes
    std::string log;
    EXPECT_EQ(wetdem::test::run_cli("run -q --resume " + good, &log), 0) << log;
  }
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(CheckpointRefusal, ResumeOfAMissingDirectoryIsRefused) {
  std::string log;
  EXPECT_EQ(wetdem::test::run_cli("run -q --resume /nonexistent/wetdem_run", &log), 2) << log;
  EXPECT_NE(log.find("no such run directory"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists("/nonexistent/wetdem_run"));
}

TEST(Restart, ResumeOfAFinishedRunChangesNothing) {
  // documented behaviour (docs/reliability.md): "already complete", exit 0, no file touched
  const std::string base = temp_dir("restart_finished");
  const std::string dir = base + "/run";
  reference_run(shear_sets(false), dir);
  const auto before = dir_state(dir);
  std::string log;
  EXPECT_EQ(wetdem::test::run_cli("run --resume " + dir, &log), 0) << log;
  EXPECT_NE(log.find("already complete"), std::string::npos) << log;
  EXPECT_TRUE(dir_state(dir) == before) << "a resume of a finished run modified it";
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(Restart, RunKilledWhileFinishingItsOutputsIsCompletedByResume) {
  // A kill can land after some streams were renamed to their final names and before the
  // summary is written. The run's final checkpoint (written before the streams are
  // finished) lets a resume complete it, taking the renamed files back.
  const std::string base = temp_dir("restart_finishing");
  const std::string ref = base + "/ref";
  reference_run(shear_sets(false), ref);
  const std::string dir = base + "/run";
  fs::copy(ref, dir, fs::copy_options::recursive);
  // as if killed between renaming timeseries.csv and cycles.csv
  fs::remove(dir + "/summary.json");
  fs::remove(dir + "/final_state.csv");
  fs::rename(dir + "/cycles.csv", dir + "/cycles.csv.partial");
  fs::rename(dir + "/alpha_bins.csv", dir + "/alpha_bins.csv.partial");
  fs::rename(dir + "/snapshots/index.csv", dir + "/snapshots/index.csv.partial");
  fs::rename(dir + "/snapshots/dump.lammpstrj", dir + "/snapshots/dump.lammpstrj.partial");
  write_text(dir + "/snapshots/particles_000002.vtp.tmp.99999", "half a file");  // a killed write_atomic
  resume_to_end(dir);
  expect_same_outputs(ref, dir);
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(Restart, FreshRunIntoAnOldRunDirectoryReplacesItsOutputs) {
  // nothing of the old run (its checkpoint, its later snapshots, its summary) survives:
  // the directory ends up exactly as if the new run had been written into an empty one
  const std::string base = temp_dir("restart_reuse");
  const std::string dir = base + "/run";
  reference_run(shear_sets(true), dir);
  ASSERT_TRUE(fs::exists(dir + "/snapshots/particles_000010.vtp"));
  ASSERT_TRUE(fs::exists(dir + "/snapshots/particles_000016.vtp"));
  auto sets = shear_sets(false);
  sets.push_back("protocol.compress_max_time=20");  // a shorter run: fewer snapshots
  // a complete run is only replaced with --force
  std::string log;
  EXPECT_EQ(wetdem::test::run_cli(cli(run_args(sets, dir)), &log), 2) << log;
  EXPECT_EQ(wetdem::test::run_cli(cli(run_args(sets, dir)) + " --force", &log), 0) << log;
  reference_run(sets, base + "/fresh");
  EXPECT_FALSE(fs::exists(dir + "/snapshots/particles_000014.vtp"));
  expect_same_outputs(base + "/fresh", dir);
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(Restart, SeveralRowBlocksOnTwoThreadsResumeBitIdentically) {
  // Above 2048 particles the rows are cut into several blocks (core/parallel.hpp) and a
  // contribution to a particle of another block goes through a spill slot. The block
  // structure (block_rows included) must come back from the checkpoint: with the default
  // block size a cross-block reaction was applied twice until the next rebuild (issue
  // 15.1). Stopped in the compression and in the shear, written, loaded into a fresh
  // Simulation, continued: the state equals the uninterrupted run's, bit for bit.
  const std::vector<std::string> sets = {"shear_cell.lx=100",           "shear_cell.ly=30",
                                         "protocol.period=100",         "protocol.compress_max_time=40",
                                         "protocol.servo_max_cycles=1", "protocol.fixed_max_cycles=1",
                                         "protocol.measure_cycles=1"};
  const wetdem::SimConfig c = wetdem::resolve(wetdem::test::tree(sets));
  const std::int64_t end = 2400;  // compression ends at t = 40 (step 2000), then shearing
  wetdem::Simulation ref(c);
  ref.set_threads(2);
  ASSERT_GT(ref.particles().size(), 2048u);
  ASSERT_GT(ref.pairs().n_blocks(), 1u);
  std::map<std::int64_t, std::uint64_t> ref_hash;
  for (const std::int64_t stop : {std::int64_t{700}, std::int64_t{2150}, end}) {
    while (ref.step_count() < stop) ref.step();
    ref_hash[stop] = ref.state_hash();
  }
  const std::string base = temp_dir("restart_blocks");
  for (const std::int64_t stop : {std::int64_t{700}, std::int64_t{2150}}) {
    SCOPED_TRACE(fmt::format("stopped at step {}", stop));
    const std::string ck = base + fmt::format("/ck_{}.bin", stop);
    {
      wetdem::Simulation first(c);
      first.set_threads(2);
      while (first.step_count() < stop) first.step();
      ASSERT_EQ(first.state_hash(), ref_hash[stop]);
      wetdem::write_checkpoint(ck, first, wetdem::RunnerState{});
    }
    wetdem::Simulation resumed(c);
    resumed.set_threads(2);
    wetdem::RunnerState rs;
    wetdem::load_checkpoint(ck, resumed, rs);
    ASSERT_EQ(resumed.step_count(), stop);
    EXPECT_EQ(resumed.pairs().block_rows,
              static_cast<std::int32_t>(wetdem::par::block_rows(resumed.particles().size())));
    while (resumed.step_count() < end) resumed.step();
    EXPECT_EQ(resumed.state_hash(), ref_hash[end]);
    EXPECT_EQ(resumed.ledger().e_w, ref.ledger().e_w);
    EXPECT_EQ(resumed.ledger().damp_n, ref.ledger().damp_n);
    EXPECT_EQ(resumed.phase(), ref.phase());
  }
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(Restart, LargeCellOfSeveralRowBlocksKilledAndResumedOnTwoThreadsIsByteIdentical) {
  // the report of issue 15.1 through the binary: > 2048 particles (several row blocks),
  // one cycle per phase, resumed on 2 threads; every output equals the reference's
  const std::vector<std::string> sets = {"shear_cell.lx=100",           "shear_cell.ly=30",
                                         "protocol.period=100",         "protocol.compress_max_time=40",
                                         "protocol.servo_max_cycles=1", "protocol.fixed_max_cycles=1",
                                         "protocol.measure_cycles=1"};
  check_scenario("blocks", sets, 4242, {"--threads", "2"});
}
