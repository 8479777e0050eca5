// events.csv through the binary (output.events; issue 29 item 1): the file adds up to the
// ledger of summary.json (row counts, Σ energy per kind, from the printed numbers), and it
// is the same bytes on 1 and 2 threads (several row blocks), after a SIGKILL and
// --resume, and after an extension (--resume --set protocol.measure_cycles) against the
// run that was that long from the start.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <string>
#include <thread>

#include "support/test_support.hpp"

namespace fs = std::filesystem;
using wetdem::test::read_csv;
using wetdem::test::read_text;
using wetdem::test::run_cli;
using wetdem::test::temp_dir;

namespace {

const char* kHeader = "step,t,phase,cycle,alpha,kind,id_i,id_j,x,y,gap,energy,age,wall\n";

std::string small_cell(int measure_cycles) {
  return fmt::format(
      "--set shear_cell.lx=20 --set shear_cell.ly=10 --set protocol.period=100 --set protocol.compress_max_time=40 "
      "--set protocol.servo_max_cycles=1 --set protocol.fixed_max_cycles=1 --set protocol.measure_cycles={} "
      "--set output.every=300 --set checkpoint.every=700",
      measure_cycles);
}

double ledger_field(const std::string& summary, const std::string& key) {
  const auto l = summary.find("\"ledger\"");
  const auto k = summary.find("\"" + key + "\": ", l);
  EXPECT_NE(k, std::string::npos) << key;
  return std::stod(summary.substr(k + key.size() + 4));
}

/// events.csv of `dir` against its summary.json's ledger.
void expect_file_matches_ledger(const std::string& dir) {
  SCOPED_TRACE(dir);
  const std::string text = read_text(dir + "/events.csv");
  ASSERT_EQ(text.rfind(kHeader, 0), 0u) << text.substr(0, 200);
  const auto csv = read_csv(dir + "/events.csv");
  const std::string summary = read_text(dir + "/summary.json");
  double e_bb = 0, e_bf = 0;
  std::int64_t formed = 0, ruptured = 0;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const std::string& kind = csv.str(r, "kind");
    if (kind == "rupture") {
      ++ruptured;
      e_bb += csv.num(r, "energy");
    } else {
      ASSERT_TRUE(kind == "form_contact" || kind == "form_distance") << kind;
      ++formed;
      e_bf += csv.num(r, "energy");
    }
  }
  EXPECT_EQ(static_cast<double>(formed), ledger_field(summary, "n_formed"));
  EXPECT_EQ(static_cast<double>(ruptured), ledger_field(summary, "n_ruptured"));
  EXPECT_GT(ruptured, 0);
  const double lbb = ledger_field(summary, "e_bb"), lbf = ledger_field(summary, "e_bf");
  EXPECT_NEAR(e_bb, lbb, 1e-12 * std::max(1.0, lbb));
  EXPECT_NEAR(e_bf, lbf, 1e-12 * std::max(1.0, std::fabs(lbf)));
}

pid_t spawn_sh(const std::string& cmd) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setsid();
    ::execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

}  // namespace

TEST(BridgeEventsFile, SameBytesOnOneAndTwoThreadsAndAddsUpToTheLedger) {
  // > 2048 particles: several row blocks, pairs spilling across them; compression and the
  // first steps of the shear
  const std::string base = temp_dir("events_threads");
  const std::string sets =
      "--set shear_cell.lx=100 --set shear_cell.ly=30 --set protocol.period=100 --set protocol.compress_max_time=40 "
      "--set time.t_end=44 --set capillary.formation=distance";
  std::string out;
  ASSERT_EQ(run_cli(fmt::format("run -q --threads 1 --out {}/one {}", base, sets), &out), 0) << out;
  ASSERT_EQ(run_cli(fmt::format("run -q --threads 2 --out {}/two {}", base, sets), &out), 0) << out;
  const std::string a = read_text(base + "/one/events.csv"), b = read_text(base + "/two/events.csv");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "events.csv differs between 1 and 2 threads";
  expect_file_matches_ledger(base + "/one");
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(BridgeEventsFile, SameBytesAfterAKillAndResume) {
  const std::string base = temp_dir("events_kill");
  std::string out;
  ASSERT_EQ(run_cli(fmt::format("run -q --out {}/ref {}", base, small_cell(1)), &out), 0) << out;
  expect_file_matches_ledger(base + "/ref");
  // killed (as a power cut) at a few moments after its first checkpoint, resumed to the end
  for (const int delay_ms : {0, 40, 120}) {
    SCOPED_TRACE(fmt::format("killed {} ms after the first checkpoint", delay_ms));
    const std::string dir = fmt::format("{}/k{}", base, delay_ms);
    const pid_t pid =
        spawn_sh(fmt::format("{} run -q --out {} {} > /dev/null 2>&1", WETDEM_BINARY, dir, small_cell(1)));
    for (int k = 0; k < 200000 && !fs::exists(dir + "/checkpoint.bin"); ++k)
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    ::kill(-pid, SIGKILL);
    int st = 0;
    ::waitpid(pid, &st, 0);
    if (!fs::exists(dir + "/summary.json") || read_text(dir + "/summary.json").find("complete") == std::string::npos) {
      ASSERT_EQ(run_cli("run -q --resume " + dir, &out), 0) << out;
    }
    EXPECT_TRUE(read_text(base + "/ref/events.csv") == read_text(dir + "/events.csv"));
    EXPECT_FALSE(fs::exists(dir + "/events.csv.partial"));
  }
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(BridgeEventsFile, ExtendedRunEqualsTheLongerRunByteForByte) {
  const std::string base = temp_dir("events_extend");
  const std::string a = base + "/a", b = base + "/b";
  std::string out;
  ASSERT_EQ(run_cli("run -q --out " + a + " " + small_cell(1)), 0);
  ASSERT_EQ(run_cli("run -q --out " + b + " " + small_cell(2)), 0);
  const std::string short_events = read_text(a + "/events.csv");
  ASSERT_EQ(run_cli("run -q --resume " + a + " --set protocol.measure_cycles=2", &out), 0) << out;
  const std::string ea = read_text(a + "/events.csv"), eb = read_text(b + "/events.csv");
  EXPECT_TRUE(ea == eb) << "events.csv of the extended run differs (" << ea.size() << " vs " << eb.size() << " bytes)";
  EXPECT_GT(eb.size(), short_events.size());
  EXPECT_EQ(eb.rfind(short_events, 0), 0u);  // the shorter run's rows are the start of the longer's
  EXPECT_TRUE(read_text(a + "/cycles.csv") == read_text(b + "/cycles.csv"));
  expect_file_matches_ledger(a);
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(BridgeEventsFile, ParticlesScenarioWritesThemWhenAskedAndNotByDefault) {
  const std::string base = temp_dir("events_particles");
  auto gas = wetdem::test::random_gas(5, 120, 14.0, 14.0, 0.8, 1.2, 0.3, 0.02);
  std::string csv = "x,y,vx,vy,omega,d,group\n";
  for (std::size_t k = 0; k < gas.size(); ++k)
    csv += fmt::format("{},{},{},{},{},{},{}\n", gas[k].x, gas[k].y, k < 3 ? 0.0 : gas[k].vx, k < 3 ? 0.0 : gas[k].vy,
                       k < 3 ? 0.0 : gas[k].omega, gas[k].d, k < 3 ? "fixed" : "system");
  wetdem::test::write_text(base + "/gas.csv", csv);
  const std::string sets = fmt::format(
      "--set scenario.type=particles --set particles.file={}/gas.csv --set time.t_end=150 --set domain.periodic_x=true "
      "--set domain.periodic_y=true --set domain.xhi=14 --set domain.yhi=14 --set material.slip_rule=untruncated",
      base);
  std::string out;
  ASSERT_EQ(run_cli(fmt::format("run -q --out {}/off {}", base, sets), &out), 0) << out;
  EXPECT_FALSE(fs::exists(base + "/off/events.csv"));
  EXPECT_NE(read_text(base + "/off/config.toml").find("events = false"), std::string::npos);
  ASSERT_EQ(run_cli(fmt::format("run -q --out {}/on {} --set output.events=true", base, sets), &out), 0) << out;
  expect_file_matches_ledger(base + "/on");
  EXPECT_NE(read_text(base + "/on/events.csv").find(",1\n"), std::string::npos);  // a bridge to a fixed disk
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}
