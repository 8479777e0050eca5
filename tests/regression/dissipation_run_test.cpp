// output.dissipation (issue 29, item 2) across threads, checkpoints and extensions: the
// shares (and each contact's own losses) are state, added serially in pair order, and
// checkpointed, so
//   - 1 and 2 threads on a cell of several row blocks give the same bytes (in process and
//     final_state.csv through the binary);
//   - a checkpoint written mid-run and loaded into a fresh Simulation continues to the
//     very bytes of the uninterrupted run;
//   - a finished run extended by --resume --set equals a fresh run with those end
//     conditions, shares and contact tables included;
//   - a checkpoint written without the output is refused by a run with it and vice versa
//     (it belongs to another run).
// (The SIGKILL/SIGTERM resumes are restart_test.cpp's, Restart.DissipationShares...)
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "run/output_schemas.hpp"
#include "sim/checkpoint.hpp"
#include "sim/sim_config.hpp"
#include "sim/simulation.hpp"
#include "support/test_support.hpp"

namespace fs = std::filesystem;
using namespace wetdem;
using test::read_text;
using test::run_cli;
using test::temp_dir;

namespace {

/// > 2048 particles: several row blocks, spill slots (core/parallel.hpp)
const std::vector<std::string> kLargeCell = {"shear_cell.lx=100",           "shear_cell.ly=30",
                                             "protocol.period=100",         "protocol.compress_max_time=40",
                                             "protocol.servo_max_cycles=1", "protocol.fixed_max_cycles=1",
                                             "protocol.measure_cycles=1",   "output.dissipation=true"};

bool same_bytes(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

void expect_same_shares(const Simulation& a, const Simulation& b) {
  EXPECT_TRUE(same_bytes(a.loss_shares().flushed, b.loss_shares().flushed));
  EXPECT_TRUE(same_bytes(a.loss_shares_now(), b.loss_shares_now()));
  const auto oa = own_loss_arrays(a.pairs()), ob = own_loss_arrays(b.pairs());
  for (std::size_t c = 0; c < LossShares::kOwnChannels; ++c) EXPECT_TRUE(same_bytes(*oa[c], *ob[c])) << c;
  EXPECT_EQ(a.state_hash(), b.state_hash());
}

std::string small_cell(int measure_cycles) {
  return fmt::format(
      "--set shear_cell.lx=20 --set shear_cell.ly=10 --set protocol.period=100 --set protocol.compress_max_time=40 "
      "--set protocol.servo_max_cycles=1 --set protocol.fixed_max_cycles=1 --set protocol.measure_cycles={} "
      "--set output.every=300 --set output.snapshot_every=1300 --set checkpoint.every=700 "
      "--set output.dissipation=true --set output.snapshot_format=both",
      measure_cycles);
}

}  // namespace

TEST(DissipationRun, OneAndTwoThreadsAndACheckpointMidRunGiveTheSameBytes) {
  const SimConfig c = resolve(test::tree(kLargeCell));
  const std::int64_t stop = 1100, end = 2300;  // compression to step 2000, then shear
  Simulation one(c), two(c);
  two.set_threads(2);
  ASSERT_GT(one.pairs().n_blocks(), 1u);
  while (one.step_count() < stop) one.step();
  while (two.step_count() < stop) two.step();
  expect_same_shares(one, two);
  const std::string base = temp_dir("dissipation_ck");
  const std::string ck = base + "/ck.bin";
  write_checkpoint(ck, two, RunnerState{});
  Simulation resumed(c);
  resumed.set_threads(2);
  RunnerState rs;
  load_checkpoint(ck, resumed, rs);
  expect_same_shares(two, resumed);
  while (one.step_count() < end) one.step();
  while (resumed.step_count() < end) resumed.step();
  expect_same_shares(one, resumed);
  const auto s1 = one.loss_shares_now(), s2 = resumed.loss_shares_now();
  EXPECT_EQ(run::final_state_csv(one.particles(), &s1), run::final_state_csv(resumed.particles(), &s2));
  EXPECT_GT(one.ledger().ruptured, 0);
  // the checkpoint of a run with the output is refused by the same run without it
  std::vector<std::string> off_sets = kLargeCell;
  off_sets.back() = "output.dissipation=false";
  Simulation off(resolve(test::tree(off_sets)));
  try {
    load_checkpoint(ck, off, rs);
    ADD_FAILURE() << "loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("output.dissipation = true"), std::string::npos) << e.what();
  }
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(DissipationRun, FinalStateOnOneAndTwoThreadsIsByteIdentical) {
  const std::string base = temp_dir("dissipation_threads");
  std::string sets;
  for (const auto& s : kLargeCell) sets += " --set " + s;
  sets += " --set time.t_end=24 --set output.snapshot_every=600";
  std::string out;
  ASSERT_EQ(run_cli("run -q --threads 1 --out " + base + "/a" + sets, &out), 0) << out;
  ASSERT_EQ(run_cli("run -q --threads 2 --out " + base + "/b" + sets, &out), 0) << out;
  for (const char* f : {"final_state.csv", "snapshots/contacts_000001.csv", "snapshots/particles_000001.vtp"}) {
    const std::string a = read_text(base + "/a/" + f), b = read_text(base + "/b/" + f);
    EXPECT_TRUE(a == b) << f;
  }
  EXPECT_NE(read_text(base + "/a/final_state.csv").find(",d_damp_n,d_damp_t,d_slip,d_bb\n"), std::string::npos);
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(DissipationRun, ExtendedRunEqualsAFreshRunByteForByte) {
  const std::string base = temp_dir("dissipation_extend");
  const std::string a = base + "/a", b = base + "/b";
  std::string out;
  ASSERT_EQ(run_cli("run -q --out " + a + " " + small_cell(2), &out), 0) << out;
  ASSERT_EQ(run_cli("run -q --out " + b + " " + small_cell(3), &out), 0) << out;
  ASSERT_EQ(run_cli("run -q --resume " + a + " --set protocol.measure_cycles=3", &out), 0) << out;
  std::vector<std::string> files = {"timeseries.csv", "final_state.csv", "snapshots/index.csv",
                                    "snapshots/dump.lammpstrj"};
  for (const auto& e : fs::directory_iterator(b + "/snapshots")) {
    const std::string n = e.path().filename().string();
    if (n.rfind("contacts_", 0) == 0 || n.rfind("particles_", 0) == 0) files.push_back("snapshots/" + n);
  }
  ASSERT_GT(files.size(), 10u);
  for (const auto& f : files) {
    ASSERT_TRUE(fs::exists(a + "/" + f)) << f;
    EXPECT_TRUE(read_text(a + "/" + f) == read_text(b + "/" + f)) << f << " differs";
  }
  // the output cannot be switched on (or off) when a run continues
  EXPECT_EQ(run_cli("run -q --resume " + a + " --set output.dissipation=false", &out), 2) << out;
  EXPECT_NE(out.find("output.dissipation cannot change"), std::string::npos) << out;
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}
