// Whole shear-cell runs of the default protocol at the low and high ends of the paper's
// pressures (no particle may leave the cell: the health check looks every 100 steps, and
// the final state is checked here), and short runs of the full-protocol examples.
#include <gtest/gtest.h>

#include <cmath>

#include "support/test_support.hpp"

using namespace wetdem;

namespace {

void expect_inside(const std::string& dir) {
  const auto fs = test::read_csv(dir + "/final_state.csv");
  double ymin_wall = 1e9, ymax_wall = -1e9, xmax_wall = 0;
  for (std::size_t k = 0; k < fs.rows.size(); ++k) {
    if (fs.str(k, "group") == "system") continue;
    xmax_wall = std::max(xmax_wall, std::fabs(fs.num(k, "x")));
  }
  // the top/bottom rows are the driven particles
  for (std::size_t k = 0; k < fs.rows.size(); ++k)
    if (fs.str(k, "group") == "driven") {
      ymin_wall = std::min(ymin_wall, fs.num(k, "y"));
      ymax_wall = std::max(ymax_wall, fs.num(k, "y"));
    }
  std::size_t n = 0;
  for (std::size_t k = 0; k < fs.rows.size(); ++k) {
    if (fs.str(k, "group") != "system") continue;
    ++n;
    EXPECT_LT(std::fabs(fs.num(k, "x")), xmax_wall);
    EXPECT_GT(fs.num(k, "y"), ymin_wall);
    EXPECT_LT(fs.num(k, "y"), ymax_wall);
  }
  EXPECT_EQ(n, 546u);
}

}  // namespace

class DefaultProtocol : public ::testing::TestWithParam<std::tuple<double, bool>> {};

TEST_P(DefaultProtocol, NoParticleLeavesTheCell) {
  const auto [P, wet] = GetParam();
  const std::string dir = test::temp_dir(fmt::format("proto_{}_{}", P, wet));
  std::string log;
  const int rc = test::run_cli(
      fmt::format("run --out {} -q --set protocol.p_init={} --set capillary.enabled={}", dir, P, wet), &log);
  ASSERT_EQ(rc, 0) << log;
  const std::string sum = test::read_text(dir + "/summary.json");
  EXPECT_NE(sum.find("\"status\": \"complete\""), std::string::npos);
  expect_inside(dir);
  const auto c = test::read_csv(dir + "/cycles.csv");
  EXPECT_GE(c.rows.size(), 5u);
  EXPECT_EQ(c.str(c.rows.size() - 1, "phase"), "measure");
}

INSTANTIATE_TEST_SUITE_P(PaperPressureRange, DefaultProtocol,
                         ::testing::Values(std::make_tuple(0.08, true), std::make_tuple(0.4, true),
                                           std::make_tuple(0.08, false), std::make_tuple(0.4, false)));

TEST(PaperExamples, ShortRunsOfTheFullProtocolWork) {
  // the paper's period (3.3 million steps per cycle) cut by time.t_end: compression and
  // the start of phase A, through the real example files
  for (const char* ex : {"paper_wet.toml", "paper_dry.toml"}) {
    const std::string dir = test::temp_dir(std::string("paper_") + ex);
    std::string log;
    const int rc = test::run_cli(
        std::string("run ") + WETDEM_SOURCE_DIR_T + "/examples/" + ex + " --out " + dir + " -q --set time.t_end=1500",
        &log);
    ASSERT_EQ(rc, 0) << log;
    const auto ts = test::read_csv(dir + "/timeseries.csv");
    EXPECT_EQ(ts.str(ts.rows.size() - 1, "phase"), "shear_servo") << ex;
    EXPECT_NEAR(ts.num(ts.rows.size() - 1, "t"), 1500.0, 1e-9);
    const std::string cfg = test::read_text(dir + "/config.toml");
    EXPECT_NE(cfg.find("period = 65731.2032268998"), std::string::npos);
    EXPECT_NE(cfg.find("measure_cycles = 15"), std::string::npos);
    const std::string sum = test::read_text(dir + "/summary.json");
    EXPECT_NE(sum.find("\"shortened\": false"), std::string::npos) << ex;
  }
}

TEST(PaperExamples, TheBuiltInDefaultEndsWithNotesNotWarnings) {
  // `wetdem run` with no CONFIG and no --set (about a minute): its phases stop at their
  // limits, which it reports as NOTE lines
  const std::string out = test::temp_dir("builtin");
  std::string log;
  ASSERT_EQ(test::run_cli("run --out " + out, &log), 0) << log;
  EXPECT_NE(log.find("NOTE: shortened protocol"), std::string::npos) << log;  // the banner
  EXPECT_NE(log.find("NOTE: phase "), std::string::npos) << log;
  EXPECT_EQ(log.find("WARNING"), std::string::npos) << log;
}
