// Extending and branching runs (docs/extend.md), shear_cell.packing, and the per-group
// forces and work of the particles scenario (issue 16, items 2–4):
//   - `wetdem run --resume DIR --set protocol.measure_cycles=N` (or time.t_end) continues a
//     finished run; its outputs equal, byte for byte, a fresh run with those end conditions;
//   - any other --set on a resume is refused (exit 2) and changes nothing;
//   - `wetdem run --from DIR --out NEW` starts a new run from DIR's last state with its
//     springs and bridges, recording where it came from; particle-set keys are refused;
//   - a pack written from a run's final_state.csv restarts a shear cell; bad packs exit 2;
//   - fixed_f*, driven_f*, driven_work of timeseries.csv against the pair forces (momentum
//     balance) and the trapezoid of the shear cell's wall work.
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "contact/contact_table.hpp"
#include "run/output_schemas.hpp"
#include "sim/sim_config.hpp"
#include "sim/simulation.hpp"
#include "support/test_support.hpp"

namespace fs = std::filesystem;
using wetdem::test::read_text;
using wetdem::test::run_cli;
using wetdem::test::summary_without_timing;
using wetdem::test::temp_dir;
using wetdem::test::write_text;

namespace {

/// A small, short shear cell: compression to t = 40, one cycle of each phase before the
/// measure cycles, T = 100 (5000 steps); rows, snapshots and checkpoints out of step.
std::string small_cell(int measure_cycles) {
  return fmt::format(
      "--set shear_cell.lx=20 --set shear_cell.ly=10 --set protocol.period=100 --set protocol.compress_max_time=40 "
      "--set protocol.servo_max_cycles=1 --set protocol.fixed_max_cycles=1 --set protocol.measure_cycles={} "
      "--set output.every=300 --set output.snapshot_every=1300 --set checkpoint.every=700",
      measure_cycles);
}

void expect_same_outputs(const std::string& ref, const std::string& got, const std::vector<std::string>& files) {
  for (const auto& f : files) {
    ASSERT_TRUE(fs::exists(ref + "/" + f)) << f;
    ASSERT_TRUE(fs::exists(got + "/" + f)) << f;
    const std::string a = read_text(ref + "/" + f), b = read_text(got + "/" + f);
    EXPECT_TRUE(a == b) << f << " differs (" << a.size() << " vs " << b.size() << " bytes)";
    EXPECT_FALSE(fs::exists(got + "/" + f + ".partial")) << f;
  }
  EXPECT_EQ(summary_without_timing(read_text(ref + "/summary.json")),
            summary_without_timing(read_text(got + "/summary.json")));
}

/// Content of every file under `dir` (to see that a refusal changed nothing).
std::map<std::string, std::string> contents(const std::string& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) m[fs::relative(e.path(), dir).string()] = read_text(e.path().string());
  return m;
}

/// The system rows of a run's final_state.csv as a particle CSV.
std::string system_rows(const std::string& final_state) {
  const auto csv = wetdem::test::read_csv(final_state);
  std::string out = "x,y,vx,vy,omega,d,group\n";
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    if (csv.str(r, "group") != "system") continue;
    out += fmt::format("{},{},{},{},{},{},system\n", csv.str(r, "x"), csv.str(r, "y"), csv.str(r, "vx"),
                       csv.str(r, "vy"), csv.str(r, "omega"), csv.str(r, "d"));
  }
  return out;
}

/// A two-wall cell of the particles scenario: periodic in x (width 12), a fixed bottom row
/// at y = 0, four rows of system disks, a driven top row moving along +x and slowly down,
/// so that both walls press and rub on the pack. Returns the CSV text.
std::string two_wall_cell() {
  std::string csv = "x,y,vx,vy,omega,d,group\n";
  const int n = 12;
  for (int k = 0; k < n; ++k) csv += fmt::format("{},0,0,0,0,1,fixed\n", k + 0.5);
  for (int row = 1; row <= 4; ++row)
    for (int k = 0; k < n; ++k) {
      const double d = 0.94 + 0.05 * std::fmod(0.37 * (k + 13 * row), 1.0);
      csv += fmt::format("{},{},{},0,0,{},system\n", k + 0.5 + (row % 2 ? 0.25 : -0.25), row * 0.97,
                         0.01 * std::sin(k + row), d);
    }
  for (int k = 0; k < n; ++k) csv += fmt::format("{},4.9,0.05,-0.004,0,1,driven\n", k + 0.5);
  return csv;
}

}  // namespace

TEST(Extend, FinishedRunResumedWithMoreMeasureCyclesEqualsAFreshRunByteForByte) {
  // fresh with measure_cycles = 3, extended to 5 by --resume --set, against a fresh run with 5
  const std::string base = temp_dir("extend_mc");
  const std::string a = base + "/a", b = base + "/b";
  ASSERT_EQ(run_cli("run -q --out " + a + " " + small_cell(3)), 0);
  ASSERT_EQ(run_cli("run -q --out " + b + " " + small_cell(5)), 0);
  // the finished run keeps its final checkpoint, which is what an extension continues from
  ASSERT_TRUE(fs::exists(a + "/checkpoint.bin"));
  std::string out;
  ASSERT_EQ(run_cli("run -q --resume " + a + " --set protocol.measure_cycles=5", &out), 0) << out;
  expect_same_outputs(b, a,
                      {"timeseries.csv", "cycles.csv", "alpha_bins.csv", "events.csv", "final_state.csv",
                       "snapshots/index.csv", "particles.pvd"});
  EXPECT_NE(
      read_text(a + "/config.toml").find("# changed by wetdem run --resume --set: protocol.measure_cycles: 3 -> 5"),
      std::string::npos);
  // the same command again: the run is complete with those end conditions, nothing to do
  const auto before = contents(a);
  ASSERT_EQ(run_cli("run -q --resume " + a + " --set protocol.measure_cycles=5", &out), 0) << out;
  EXPECT_TRUE(before == contents(a));
  // and its config reads back
  EXPECT_EQ(run_cli("config " + a + "/config.toml", &out), 0) << out;
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(Extend, ProfilesPerAlphaBinAndMapsOfAnExtendedRunEqualTheLongerRun) {
  // output.profiles with profiles.alpha and profiles.map: 2 -> 3 measure cycles vs a fresh 3
  const std::string base = temp_dir("extend_profiles");
  const std::string a = base + "/a", b = base + "/b";
  const std::string keys = " --set output.profiles=true --set profiles.alpha=true --set profiles.map=true";
  ASSERT_EQ(run_cli("run -q --out " + a + " " + small_cell(2) + keys), 0);
  ASSERT_EQ(run_cli("run -q --out " + b + " " + small_cell(3) + keys), 0);
  std::string out;
  ASSERT_EQ(run_cli("run -q --resume " + a + " --set protocol.measure_cycles=3", &out), 0) << out;
  expect_same_outputs(b, a,
                      {"cycles.csv", "profiles.csv", "profiles_alpha.csv", "maps.pvd", "maps/cycle_000004.vti",
                       "maps/cycle_000005.vti"});
  EXPECT_FALSE(fs::exists(a + "/maps/cycle_000006.vti"));
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(Extend, ExtensionKilledAtAnyMomentIsCompletedByResumingAgain) {
  // SIGKILL at every step of the extension's switch 3 -> 5 (the fault points of
  // WETDEM_TEST_KILL_SWITCH_AT, src/run/runner.cpp: after the streams are reopened, the mark,
  // each of the two checkpoints, config.toml, the final mark), at two moments of the
  // extended run's steps and at its end (the streams finished, then final_state.csv: the
  // finished run's summary.json must not make that look complete); a plain --resume, then
  // the same --resume --set again, end with the bytes of the fresh run with 5
  const std::string base = temp_dir("extend_kill");
  const std::string a = base + "/a", b = base + "/b";
  ASSERT_EQ(run_cli("run -q --out " + a + " " + small_cell(3)), 0);
  ASSERT_EQ(run_cli("run -q --out " + b + " " + small_cell(5)), 0);
  struct Kill {
    int point;     ///< a fault point of the switch (0: none)
    double after;  ///< else a SIGKILL after this many seconds
  };
  for (const Kill k : {Kill{1, 0}, Kill{2, 0}, Kill{3, 0}, Kill{4, 0}, Kill{5, 0}, Kill{6, 0}, Kill{7, 0}, Kill{8, 0},
                       Kill{0, 0.6}, Kill{0, 1.5}}) {
    SCOPED_TRACE(k.point ? fmt::format("killed at switch point {}", k.point)
                         : fmt::format("killed after {} s", k.after));
    const std::string c = base + fmt::format("/c{}_{}", k.point, static_cast<int>(k.after * 100));
    fs::copy(a, c, fs::copy_options::recursive);
    const std::string cmd =
        k.point
            ? fmt::format(
                  "WETDEM_TEST_KILL_SWITCH_AT={} {} run -q --resume {} --set protocol.measure_cycles=5 > /dev/null "
                  "2>&1",
                  k.point, WETDEM_BINARY, c)
            : fmt::format("timeout -s KILL {} {} run -q --resume {} --set protocol.measure_cycles=5 > /dev/null 2>&1",
                          k.after, WETDEM_BINARY, c);
    (void)std::system(cmd.c_str());
    std::string out;
    EXPECT_EQ(run_cli("run -q --resume " + c, &out), 0) << out;
    EXPECT_EQ(run_cli("run -q --resume " + c + " --set protocol.measure_cycles=5", &out), 0) << out;
    expect_same_outputs(b, c,
                        {"timeseries.csv", "cycles.csv", "alpha_bins.csv", "final_state.csv", "snapshots/index.csv"});
  }
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(Extend, ParticlesRunResumedWithALaterTEndEqualsAFreshRunByteForByte) {
  // t_end 30 -> 50 (its last row, at step 1500, is off the output grid of 200 steps)
  const std::string base = temp_dir("extend_tend");
  write_text(base + "/cell.csv", two_wall_cell());
  const std::string sets = "--set scenario.type=particles --set particles.file=" + base +
                           "/cell.csv --set domain.periodic_x=true --set domain.xhi=12 --set output.every=200 "
                           "--set output.snapshot_every=700 --set checkpoint.every=300 --set domain.area=60 "
                           "--set output.events=true";
  ASSERT_EQ(run_cli("run -q --out " + base + "/a " + sets + " --set time.t_end=30"), 0);
  ASSERT_EQ(run_cli("run -q --out " + base + "/b " + sets + " --set time.t_end=50"), 0);
  std::string out;
  ASSERT_EQ(run_cli("run -q --resume " + base + "/a --set time.t_end=50", &out), 0) << out;
  expect_same_outputs(base + "/b", base + "/a",
                      {"timeseries.csv", "events.csv", "final_state.csv", "snapshots/index.csv"});
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(Extend, ResumeRefusesOtherKeysAndEndConditionsAlreadyPassedWithExit2ChangingNothing) {
  const std::string base = temp_dir("extend_refuse");
  const std::string a = base + "/a";
  ASSERT_EQ(run_cli("run -q --out " + a + " " + small_cell(2)), 0);
  const auto before = contents(a);
  std::string out;
  // a key that changes the trajectory: the message names it and what may change
  EXPECT_EQ(run_cli("run -q --resume " + a + " --set protocol.p_init=0.3", &out), 2) << out;
  EXPECT_NE(out.find("protocol.p_init cannot change"), std::string::npos) << out;
  EXPECT_NE(out.find("protocol.measure_cycles, lees_edwards.measure_cycles, time.t_end"), std::string::npos) << out;
  EXPECT_NE(out.find("--from"), std::string::npos) << out;
  // fewer measure cycles than done
  EXPECT_EQ(run_cli("run -q --resume " + a + " --set protocol.measure_cycles=1", &out), 2) << out;
  EXPECT_NE(out.find("allowed protocol.measure_cycles ≥ 2"), std::string::npos) << out;
  // a time limit before the time reached
  EXPECT_EQ(run_cli("run -q --resume " + a + " --set time.t_end=10", &out), 2) << out;
  EXPECT_NE(out.find("time.t_end"), std::string::npos) << out;
  // an end condition that still ends the run where it ended
  EXPECT_EQ(run_cli("run -q --resume " + a + " --set time.t_end=100000", &out), 2) << out;
  EXPECT_NE(out.find("nothing to continue"), std::string::npos) << out;
  EXPECT_TRUE(before == contents(a));
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(Extend, FromStartsANewRunWithTheSpringsAndBridgesAndRecordsItsSource) {
  const std::string base = temp_dir("extend_from");
  const std::string a = base + "/a", n = base + "/new";
  ASSERT_EQ(run_cli("run -q --out " + a + " " + small_cell(1)), 0);
  const auto src_before = contents(a);
  std::string out;
  ASSERT_EQ(
      run_cli("run -q --from " + a + " --out " + n + " --set protocol.p_init=0.3 --set capillary.volume=0.01", &out), 0)
      << out;
  // the source is untouched
  EXPECT_TRUE(src_before == contents(a));
  // provenance: config.toml comments (the file reads back) and summary.json
  const std::string cfg = read_text(n + "/config.toml");
  const std::string run_id =
      read_text(a + "/.wetdem-run").substr(read_text(a + "/.wetdem-run").find("run_id = ") + 9, 32);
  EXPECT_NE(cfg.find("# provenance.from = \"" + fs::absolute(a).lexically_normal().string() + "\""), std::string::npos)
      << cfg.substr(0, 600);
  EXPECT_NE(cfg.find("# provenance.run_id = \"" + run_id + "\""), std::string::npos);
  const auto src_ts = wetdem::test::read_csv(a + "/timeseries.csv");
  const std::string src_step = src_ts.str(src_ts.rows.size() - 1, "step");
  EXPECT_NE(cfg.find("# provenance.step = " + src_step + "\n"), std::string::npos);
  EXPECT_EQ(run_cli("config " + n + "/config.toml", &out), 0) << out;
  const std::string sum = read_text(n + "/summary.json");
  EXPECT_NE(sum.find("\"provenance\""), std::string::npos);
  EXPECT_NE(sum.find("\"run_id\": \"" + run_id + "\""), std::string::npos);
  EXPECT_NE(sum.find("\"step\": " + src_step), std::string::npos);
  // step 0 of the new run is the source's last state: its bridges and springs are there,
  // carried rather than formed anew
  const auto ts = wetdem::test::read_csv(n + "/timeseries.csv");
  EXPECT_EQ(ts.num(0, "step"), 0);
  EXPECT_EQ(ts.str(0, "phase"), "compress");
  EXPECT_EQ(ts.num(0, "n_bridges"), src_ts.num(src_ts.rows.size() - 1, "n_bridges"));
  EXPECT_EQ(ts.num(0, "n_formed"), 0);
  EXPECT_GT(ts.num(0, "e_el_t"), 0);
  // the same particles as the source's end
  const auto fs0 = wetdem::test::read_csv(a + "/final_state.csv");
  EXPECT_EQ(wetdem::test::read_csv(n + "/final_state.csv").rows.size(), fs0.rows.size());
  // an extension of the new run keeps its provenance
  ASSERT_EQ(run_cli("run -q --resume " + n + " --set protocol.measure_cycles=2", &out), 0) << out;
  EXPECT_NE(read_text(n + "/config.toml").find("# provenance.run_id = \"" + run_id + "\""), std::string::npos);
  EXPECT_NE(read_text(n + "/summary.json").find("\"run_id\": \"" + run_id + "\""), std::string::npos);
  // a run started --from (with another seed: its particles are not the seed's) stopped by
  // SIGINT and resumed is the uninterrupted one, byte for byte
  {
    const std::string u = base + "/u", v = base + "/v", args = " --set scenario.seed=7 --set protocol.measure_cycles=1";
    ASSERT_EQ(run_cli("run -q --from " + a + " --out " + u + args, &out), 0) << out;
    const std::string cmd =
        fmt::format("timeout -s INT 0.5 {} run -q --from {} --out {}{} > /dev/null 2>&1", WETDEM_BINARY, a, v, args);
    (void)std::system(cmd.c_str());
    EXPECT_EQ(run_cli("run -q --resume " + v, &out), 0) << out;
    expect_same_outputs(u, v, {"timeseries.csv", "cycles.csv", "alpha_bins.csv", "final_state.csv"});
  }
  // with a CONFIG: its values, the particle-set keys it leaves out taken from the source
  // (lx = 20, ly = 10 here), refused where it sets them otherwise
  write_text(base + "/new.toml", "[protocol]\np_init = 0.3\n[time]\nt_end = 4\n");
  ASSERT_EQ(run_cli("run " + base + "/new.toml --from " + a + " --out " + base + "/n2 -q", &out), 0) << out;
  const std::string cfg2 = read_text(base + "/n2/config.toml");
  EXPECT_NE(cfg2.find("lx = 20"), std::string::npos);
  EXPECT_NE(cfg2.find("p_init = 0.3"), std::string::npos);
  EXPECT_NE(cfg2.find("# provenance.run_id = \"" + run_id + "\""), std::string::npos);
  EXPECT_EQ(wetdem::test::read_csv(base + "/n2/final_state.csv").rows.size(), fs0.rows.size());
  write_text(base + "/other.toml", "[shear_cell]\nlx = 47\n");
  EXPECT_EQ(run_cli("run " + base + "/other.toml --from " + a + " --out " + base + "/n3 -q", &out), 2) << out;
  EXPECT_NE(out.find("shear_cell.lx = 47"), std::string::npos) << out;
  EXPECT_NE(out.find("the source run has 20"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(base + "/n3"));
  // keys that change the particles or the scenario, and the source's own directory
  const std::string m = base + "/m";
  EXPECT_EQ(run_cli("run -q --from " + a + " --out " + m + " --set shear_cell.lx=30", &out), 2) << out;
  EXPECT_NE(out.find("shear_cell.lx = 30"), std::string::npos) << out;
  EXPECT_EQ(run_cli("run -q --from " + a + " --out " + m + " --set scenario.type=particles", &out), 2) << out;
  EXPECT_EQ(run_cli("run -q --from " + a + " --out " + a, &out), 2) << out;
  EXPECT_EQ(run_cli("run -q --from " + base + "/nope --out " + m, &out), 2) << out;
  // a run that is still going: its checkpoint may be replaced while it is read
  {
    const std::string r = base + "/running";
    const std::string cmd = fmt::format(
        "{} run -q --out {} {} --set protocol.measure_cycles=50 --set checkpoint.every=100 "
        "> /dev/null 2>&1 & echo $! > {}/pid",
        WETDEM_BINARY, r, small_cell(50), base);
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    for (int k = 0; k < 200 && !fs::exists(r + "/checkpoint.bin"); ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    EXPECT_EQ(run_cli("run -q --from " + r + " --out " + m, &out), 2) << out;
    EXPECT_NE(out.find("the run there is still going"), std::string::npos) << out;
    const long pid = std::stol(read_text(base + "/pid"));
    ::kill(static_cast<pid_t>(pid), SIGKILL);
    for (int k = 0; k < 100 && ::kill(static_cast<pid_t>(pid), 0) == 0; ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_FALSE(fs::exists(m));
  EXPECT_TRUE(src_before == contents(a));
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(Extend, PackFromFinalStateRestartsAShearCellAndBadPacksExit2) {
  const std::string base = temp_dir("extend_pack");
  const std::string a = base + "/a";
  ASSERT_EQ(run_cli("run -q --out " + a + " " + small_cell(1)), 0);
  const std::string pack = system_rows(a + "/final_state.csv");
  write_text(base + "/pack.csv", pack);
  std::string out;
  ASSERT_EQ(
      run_cli("run -q --out " + base + "/p " + small_cell(1) + " --set shear_cell.packing=" + base + "/pack.csv", &out),
      0)
      << out;
  // the system particles of the new cell are the pack's, in order, at t = 0
  const auto ts = wetdem::test::read_csv(base + "/p/timeseries.csv");
  ASSERT_GT(ts.rows.size(), 1u);
  const auto fa = wetdem::test::read_csv(a + "/final_state.csv");
  std::size_t n_sys = 0;
  for (std::size_t r = 0; r < fa.rows.size(); ++r) n_sys += fa.str(r, "group") == "system";
  EXPECT_NE(read_text(base + "/p/summary.json").find(fmt::format("\"n_system\": {}", n_sys)), std::string::npos);
  EXPECT_NE(read_text(base + "/p/config.toml").find("packing = \"" + base + "/pack.csv\""), std::string::npos);
  // refusals: exit 2, a message naming the particle, where it is and the limits, nothing written
  const std::string hdr = "x,y,vx,vy,omega,d,group\n";
  const std::vector<std::pair<std::string, std::string>> bad = {
      {hdr + "0,0,0,0,0,1,system\n30,1,0,0,0,1,system\n",
       "particle 1 (data row 2) at (30, 1) with d = 1 is outside the walls"},
      {hdr + "0,0,0,0,0,1,system\n0,4.95,0,0,0,1,system\n",
       "particle 1 (data row 2) at (0, 4.95) with d = 1 is outside the walls"},
      {hdr + "0,0,0,0,0,1,system\n3,0,0,0,0,1,fixed\n", "has group 'fixed'"},
      {hdr + "0,0,0,0,0,6,system\n", "has d = 6: allowed 0 < d ≤ 5"},
      {hdr + "0,0,0,0,0,0,system\n", "must be > 0"},
  };
  for (std::size_t k = 0; k < bad.size(); ++k) {
    const std::string f = base + fmt::format("/bad{}.csv", k), o = base + fmt::format("/out{}", k);
    write_text(f, bad[k].first);
    EXPECT_EQ(run_cli("run -q --out " + o + " " + small_cell(1) + " --set shear_cell.packing=" + f, &out), 2) << out;
    EXPECT_NE(out.find(bad[k].second), std::string::npos) << out;
    if (k < 2) {
      EXPECT_NE(out.find("x ∈ [-10, 10], y ∈ [-5, 5]"), std::string::npos) << out;
    }
    EXPECT_FALSE(fs::exists(o)) << o;
  }
  EXPECT_EQ(
      run_cli("run -q --out " + base + "/o " + small_cell(1) + " --set shear_cell.packing=" + base + "/nope.csv", &out),
      2);
  EXPECT_NE(out.find("does not exist"), std::string::npos) << out;
  EXPECT_EQ(run_cli("run -q --out " + base + "/o --set scenario.type=particles --set particles.file=" + base +
                        "/pack.csv --set time.t_end=1 --set shear_cell.packing=" + base + "/pack.csv",
                    &out),
            2);
  EXPECT_FALSE(fs::exists(base + "/o"));
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(GroupForces, TwoWallCellForcesBalanceThePairForcesAndTheDrivenWorkIsTheWallTrapezoid) {
  const std::string base = temp_dir("group_forces");
  write_text(base + "/cell.csv", two_wall_cell());
  using wetdem::Group;
  for (const bool with_area : {true, false}) {
    std::vector<std::string> sets = {"scenario.type=particles", "particles.file=" + base + "/cell.csv",
                                     "time.t_end=60",           "domain.periodic_x=true",
                                     "domain.xhi=12",           "output.every=50"};
    if (with_area) sets.push_back("domain.area=60");
    wetdem::SimConfig c = wetdem::resolve(wetdem::test::tree(sets));
    wetdem::Simulation sim(c);
    const auto& p = sim.particles();
    const auto& schema = wetdem::run::timeseries_schema();
    const auto names = schema.names();
    auto col = [&](const std::string& row, const std::string& name) {
      std::vector<std::string> f;
      std::stringstream ss(row);
      for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
      const auto k = static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
      return std::stod(f.at(k));
    };
    auto totals = [&](Group g, double& fx, double& fy) {
      fx = fy = 0;
      for (std::size_t k = p.n_system; k < p.size(); ++k)
        if (p.group[k] == g) {
          fx += p.fx[k];
          fy += p.fy[k];
        }
    };
    double fx_prev = 0, fy_prev = 0, work = 0;
    totals(Group::driven, fx_prev, fy_prev);
    int checked = 0;
    double largest = 0;
    while (!sim.finished()) {
      const wetdem::StepEvents ev = sim.step();
      double fx = 0, fy = 0;
      totals(Group::driven, fx, fy);
      // the trapezoid of the walls: −½ (F_old + F_new)·Δx with Δx = v dt of the driven row
      work -= 0.5 * ((fx_prev + fx) * 0.05 + (fy_prev + fy) * -0.004) * c.dt;
      fx_prev = fx;
      fy_prev = fy;
      ASSERT_NEAR(sim.scenario().driven_work(), work, 1e-12 * std::max(1.0, std::fabs(work)));
      EXPECT_EQ(sim.scenario().driven_work(), sim.ledger().e_w);
      if (!ev.sampled) continue;
      const std::string row = schema.row(wetdem::run::TimeseriesRow(sim, ev.sample));
      // the force on each group from the system, against the pair forces of the contact laws
      double sys_from[3][2] = {{0, 0}, {0, 0}, {0, 0}};
      for (const auto& e : wetdem::contact::contact_table(p, sim.pairs(), sim.domain(), sim.force_params())) {
        const auto i = static_cast<std::size_t>(e.i), j = static_cast<std::size_t>(e.j);
        if (p.group[j] == Group::system) continue;  // system pairs: i < j, so j is the wall particle
        const double r = std::hypot(e.dx, e.dy), nx = e.dx / r, ny = e.dy / r;
        const double fn = (e.contact ? e.fn : 0.0) - (e.bridge ? e.fcap : 0.0);
        const int g = static_cast<int>(p.group[j]);
        sys_from[g][0] += fn * nx - e.ft * ny;  // on the system particle i (t = (−n_y, n_x))
        sys_from[g][1] += fn * ny + e.ft * nx;
        (void)i;
      }
      const int F = static_cast<int>(Group::fixed), D = static_cast<int>(Group::driven);
      const double tol = 1e-9;
      EXPECT_NEAR(col(row, "fixed_fx"), -sys_from[F][0], tol);
      EXPECT_NEAR(col(row, "fixed_fy"), -sys_from[F][1], tol);
      EXPECT_NEAR(col(row, "driven_fx"), -sys_from[D][0], tol);
      EXPECT_NEAR(col(row, "driven_fy"), -sys_from[D][1], tol);
      EXPECT_EQ(col(row, "driven_work"), std::stod(fmt::format("{}", sim.scenario().driven_work())));
      // momentum balance: the total force on the system (no gravity) is minus the walls'
      double sx = 0, sy = 0;
      for (std::size_t k = 0; k < p.n_system; ++k) {
        sx += p.fx[k];
        sy += p.fy[k];
      }
      EXPECT_NEAR(sx, -(col(row, "fixed_fx") + col(row, "driven_fx")), tol);
      EXPECT_NEAR(sy, -(col(row, "fixed_fy") + col(row, "driven_fy")), tol);
      // the stress tensor has an area only when one is given (a box periodic in x only)
      EXPECT_EQ(std::isfinite(col(row, "sxx")), with_area);
      largest = std::max(largest, std::fabs(col(row, "driven_fy")) + std::fabs(col(row, "fixed_fy")));
      ++checked;
    }
    EXPECT_GT(checked, 50);
    EXPECT_GT(largest, 0.1);  // the walls did press on the pack
    EXPECT_GT(std::fabs(work), 0.0);
  }
  // domain.area is refused where it has no meaning
  std::string out;
  EXPECT_EQ(run_cli("run -q --out " + base + "/x --set domain.area=10", &out), 2);
  EXPECT_NE(out.find("domain.area"), std::string::npos) << out;
  EXPECT_EQ(run_cli("run -q --out " + base + "/x --set scenario.type=particles --set particles.file=" + base +
                        "/cell.csv --set time.t_end=1 --set domain.periodic_x=true --set domain.periodic_y=true "
                        "--set domain.xhi=12 --set domain.yhi=12 --set domain.area=10",
                    &out),
            2);
  EXPECT_NE(out.find("a box periodic in x and y takes the stress tensor's area from the box"), std::string::npos)
      << out;
  EXPECT_FALSE(fs::exists(base + "/x"));
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(Extend, LeesEdwardsRunResumedWithMoreMeasureWindowsEqualsAFreshRunByteForByte) {
  // the same for the Lees–Edwards box: lees_edwards.measure_cycles 2 -> 3 vs a fresh run with 3
  const std::string base = temp_dir("extend_le");
  const std::string a = base + "/a", b = base + "/b";
  auto le = [](int m) {
    return fmt::format(
        "--set scenario.type=lees_edwards --set lees_edwards.n_particles=120 --set lees_edwards.window=0.05 "
        "--set lees_edwards.shear_rate=2e-3 --set lees_edwards.compress_max_time=100 "
        "--set lees_edwards.measure_cycles={} --set output.every=300 --set checkpoint.every=700",
        m);
  };
  ASSERT_EQ(run_cli("run -q --out " + a + " " + le(2)), 0);
  ASSERT_EQ(run_cli("run -q --out " + b + " " + le(3)), 0);
  std::string out;
  ASSERT_EQ(run_cli("run -q --resume " + a + " --set lees_edwards.measure_cycles=3", &out), 0) << out;
  expect_same_outputs(b, a, {"timeseries.csv", "cycles.csv", "alpha_bins.csv", "events.csv", "final_state.csv"});
  // fewer than done: refused, exit 2
  EXPECT_EQ(run_cli("run -q --resume " + a + " --set lees_edwards.measure_cycles=1", &out), 2) << out;
  EXPECT_NE(out.find("allowed lees_edwards.measure_cycles ≥ 3"), std::string::npos) << out;
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}
