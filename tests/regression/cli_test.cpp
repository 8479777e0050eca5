// Whole runs through the command line: the hand-written two-disk scenario of the
// README, the default shear cell's outputs, `wetdem config`, and determinism across
// thread counts (bit-identical final_state.csv).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/rng.hpp"
#include "scenario/scenario.hpp"
#include "support/test_support.hpp"

using namespace wetdem;
namespace fs = std::filesystem;

namespace {

std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(test::read_text(path));
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string x;
    while (std::getline(ls, x, ',')) f.push_back(x);
    rows.push_back(f);
  }
  return rows;
}

}  // namespace

TEST(Cli, AnUnknownScenarioTypeIsRefusedWithTheRegisteredTypes) {
  // never validated or run as another scenario: exit 2, the key, the value and every
  // registered type named, nothing written
  const std::string dir = test::temp_dir("cli_gas");
  std::string log;
  EXPECT_EQ(test::run_cli("run --out " + dir + "/out --set scenario.type=gas", &log), 2) << log;
  EXPECT_NE(log.find("scenario.type"), std::string::npos) << log;
  EXPECT_NE(log.find("\"gas\""), std::string::npos) << log;
  for (const ScenarioType& t : scenario_types())
    EXPECT_NE(log.find("\"" + t.name + "\""), std::string::npos) << t.name << ": " << log;
  EXPECT_FALSE(fs::exists(dir + "/out"));
}

TEST(Cli, TwoDiskParticlesScenarioFromTheReadme) {
  const std::string out = test::temp_dir("two_disks");
  std::string log;
  const int rc =
      test::run_cli(std::string("run ") + WETDEM_SOURCE_DIR_T + "/examples/two_disks.toml --out " + out + " -q", &log);
  ASSERT_EQ(rc, 0) << log;
  for (const char* f : {"config.toml", "timeseries.csv", "final_state.csv", "summary.json"})
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  EXPECT_FALSE(fs::exists(out + "/timeseries.csv.partial"));
  // output.final_snapshot (default on): the last step as a snapshot, for wetdem render
  EXPECT_TRUE(fs::exists(out + "/snapshots/particles_000000.vtp"));
  EXPECT_TRUE(fs::exists(out + "/particles.pvd"));
  EXPECT_FALSE(fs::exists(out + "/snapshots/particles_000001.vtp"));
  const auto ts = read_csv(out + "/timeseries.csv");
  ASSERT_GT(ts.size(), 10u);
  for (const char* col : {"t", "e_kin", "e_el_n", "e_el_t", "n_contacts"})
    EXPECT_NE(std::find(ts[0].begin(), ts[0].end(), col), ts[0].end()) << col;
  const auto fsv = read_csv(out + "/final_state.csv");
  ASSERT_EQ(fsv.size(), 3u);
  EXPECT_EQ(fsv[0], (std::vector<std::string>{"id", "x", "y", "vx", "vy", "omega", "d", "group"}));
  // the collision happened: momentum conserved, disks moving apart, some spin from friction
  const double vx0 = std::stod(fsv[1][3]), vx1 = std::stod(fsv[2][3]);
  EXPECT_NEAR(vx0 + vx1, 0.0, 1e-12);
  EXPECT_LT(vx0, 0.0);
  EXPECT_GT(vx1, 0.0);
  EXPECT_NE(std::stod(fsv[1][5]), 0.0);
  // the resolved config records every key, including the derived μ
  const std::string cfg = test::read_text(out + "/config.toml");
  EXPECT_NE(cfg.find("mu = 0.29"), std::string::npos);
  EXPECT_NE(cfg.find("[shear_cell]"), std::string::npos);
}

TEST(Cli, ConfigPrintsEveryKeyAndItsOrigin) {
  std::string out;
  ASSERT_EQ(test::run_cli("config --set material.restitution=0.7", &out), 0);
  EXPECT_NE(out.find("restitution = 0.7"), std::string::npos);
  EXPECT_NE(out.find("--set material.restitution"), std::string::npos);
  EXPECT_NE(out.find("period = 2000.0"), std::string::npos);
  EXPECT_NE(out.find("sigma_sim"), std::string::npos);
  for (const auto& k : config_registry()->keys())
    EXPECT_NE(out.find(k.key.substr(k.key.find('.') + 1) + " = "), std::string::npos) << k.key;
}

TEST(Cli, ConfigReferenceDocIsUpToDate) {
  // docs/config.md is generated from the registry (scripts/gen_config_doc.sh)
  std::string md;
  ASSERT_EQ(test::run_cli("config --markdown", &md), 0);
  const std::string doc = test::read_text(std::string(WETDEM_SOURCE_DIR_T) + "/docs/config.md");
  EXPECT_NE(doc.find(md), std::string::npos) << "docs/config.md is stale: run scripts/gen_config_doc.sh";
}

TEST(Cli, OutputsReferenceDocIsUpToDate) {
  // the column tables of docs/outputs.md are generated from the output schemas
  // (scripts/gen_outputs_doc.sh); each generated block must be in the document as it is
  std::string md;
  ASSERT_EQ(test::run_cli("outputs --markdown", &md), 0);
  const std::string doc = test::read_text(std::string(WETDEM_SOURCE_DIR_T) + "/docs/outputs.md");
  int blocks = 0;
  for (std::size_t a = md.find("<!-- BEGIN"); a != std::string::npos; a = md.find("<!-- BEGIN", a + 1)) {
    const std::size_t e = md.find("-->\n", md.find("<!-- END", a)) + 4;
    const std::string block = md.substr(a, e - a);
    EXPECT_NE(doc.find(block), std::string::npos) << "docs/outputs.md is stale: run scripts/gen_outputs_doc.sh\n"
                                                  << block;
    ++blocks;
  }
  EXPECT_EQ(blocks, 8);  // timeseries, cycles, alpha_bins, profiles, profiles_alpha, final_state, events, summary
  for (const char* col : {"| `e_l_balance` |", "| `d2min_mean` |", "| `branch` |", "| `omega` |",
                          "| `derived.kn_sim` |", "| `state_hash` |", "| `e_bb_count` |", "| `age` |"})
    EXPECT_NE(md.find(col), std::string::npos) << col;
}

// `--set KEY=VALUE` takes exactly one assignment, so a positional file after it stays the
// file (it once swallowed it: `wetdem config --set time.dt=0.01 examples/two_disks.toml`).
TEST(Cli, SetBeforeThePositionalFile) {
  const std::string ex = std::string(WETDEM_SOURCE_DIR_T) + "/examples/two_disks.toml";
  std::string out;
  ASSERT_EQ(test::run_cli("config --set time.dt=0.001 --set time.t_end=0.5 " + ex, &out), 0) << out;
  EXPECT_NE(out.find("type = \"particles\""), std::string::npos) << "the file was not read";
  EXPECT_NE(out.find("dt = 0.001\n"), std::string::npos);
  EXPECT_NE(out.find("t_end = 0.5\n"), std::string::npos);
  // two values after one --set: the second is not an assignment but a file that is not there
  EXPECT_EQ(test::run_cli("config --set time.dt=0.001 time.t_end=0.5", &out), 2);

  const std::string dir = test::temp_dir("set_before_file");
  ASSERT_EQ(test::run_cli("run --set time.t_end=0.5 --set output.every=50 " + ex + " --out " + dir + "/run -q", &out),
            0)
      << out;
  const std::string cfg = test::read_text(dir + "/run/config.toml");
  EXPECT_NE(cfg.find("t_end = 0.5\n"), std::string::npos);
  EXPECT_NE(cfg.find("type = \"particles\""), std::string::npos);

  test::write_text(dir + "/sweep.toml",
                   "[sweep]\nbase = \"" + ex + "\"\n[grid]\n\"material.restitution\" = [0.5, 0.6]\n");
  ASSERT_EQ(test::run_cli("sweep --set time.t_end=0.25 " + dir + "/sweep.toml --out " + dir + "/sweep -q", &out), 0)
      << out;
  int runs = 0;
  for (const auto& e : fs::directory_iterator(dir + "/sweep"))
    if (e.is_directory()) {
      const std::string rc = test::read_text(e.path().string() + "/sweep_config.toml");
      EXPECT_NE(rc.find("t_end = 0.25"), std::string::npos) << e.path();
      EXPECT_NE(test::read_text(e.path().string() + "/config.toml").find("t_end = 0.25\n"), std::string::npos);
      ++runs;
    }
  EXPECT_EQ(runs, 2);
  // a key both on the command line and in [grid] is refused, naming both
  EXPECT_EQ(
      test::run_cli("sweep --set material.restitution=0.7 " + dir + "/sweep.toml --out " + dir + "/sweep2 -q", &out),
      2);
  EXPECT_NE(out.find("material.restitution"), std::string::npos) << out;
  fs::remove_all(dir);
}

TEST(Cli, HelpAndVersion) {
  std::string out;
  EXPECT_EQ(test::run_cli("--version", &out), 0);
  EXPECT_NE(out.find("wetdem 0."), std::string::npos);
  EXPECT_EQ(test::run_cli("--help", &out), 0);
  EXPECT_NE(out.find("run"), std::string::npos);
  EXPECT_EQ(test::run_cli("run --threads 0", &out), 2);
  EXPECT_EQ(test::run_cli("frobnicate", &out), 2);
}

TEST(Determinism, ThreadsGiveBitIdenticalFinalState) {
  // 6000 wet frictional disks in a periodic box: three blocks of rows, so the threaded
  // force pass and its spill slots are exercised
  const std::string dir = test::temp_dir("determinism");
  const double L = 90.0;
  const auto specs = test::random_gas(5, 6000, L, L, 0.8, 1.2, 0.3);
  std::ostringstream csv;
  csv.precision(17);
  csv << "x,y,vx,vy,omega,d,group\n";
  for (const auto& s : specs)
    csv << s.x << "," << s.y << "," << s.vx << "," << s.vy << "," << s.omega << "," << s.d << ",system\n";
  test::write_text(dir + "/gas.csv", csv.str());
  test::write_text(dir + "/gas.toml",
                   "[scenario]\ntype = \"particles\"\n[particles]\nfile = \"gas.csv\"\n[time]\nt_end = 20.0\n"
                   "[domain]\nperiodic_x = true\nperiodic_y = true\nxlo = 0.0\nxhi = 90.0\nylo = 0.0\nyhi = 90.0\n"
                   "[output]\nevery = 100\n");
  std::string log;
  ASSERT_EQ(test::run_cli("run " + dir + "/gas.toml --out " + dir + "/t1 --threads 1 -q", &log), 0) << log;
  ASSERT_EQ(test::run_cli("run " + dir + "/gas.toml --out " + dir + "/t2 --threads 2 -q", &log), 0) << log;
  const std::string a = test::read_text(dir + "/t1/final_state.csv"), b = test::read_text(dir + "/t2/final_state.csv");
  ASSERT_GT(a.size(), 100000u);
  EXPECT_EQ(a, b);
  EXPECT_EQ(test::read_text(dir + "/t1/timeseries.csv"), test::read_text(dir + "/t2/timeseries.csv"));
}

TEST(Determinism, ShearCellThreadsAndRepeatGiveIdenticalOutputs) {
  const std::string dir = test::temp_dir("det_cell");
  const std::string args =
      " --set protocol.period=200 --set protocol.servo_max_cycles=1 --set protocol.fixed_max_cycles=0 --set "
      "protocol.fixed_min_cycles=0 "
      "--set protocol.measure_cycles=1 --set shear_cell.lx=120 -q";
  std::string log;
  ASSERT_EQ(test::run_cli("run --out " + dir + "/a --threads 1" + args, &log), 0) << log;
  ASSERT_EQ(test::run_cli("run --out " + dir + "/b --threads 2" + args, &log), 0) << log;
  for (const char* f : {"final_state.csv", "timeseries.csv", "cycles.csv", "alpha_bins.csv"})
    EXPECT_EQ(test::read_text(dir + "/a/" + f), test::read_text(dir + "/b/" + f)) << f;
}
