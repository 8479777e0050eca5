// Issue 19 through the command line: the version (with the git commit) that --version,
// summary.json and config.toml report; the end-of-run table of measured means ± errors
// and the warning for a phase that ended at its cycle limit; a shear cell cut by
// time.t_end says so; progress lines are plain lines when stderr is not a terminal; a bad
// output.vtk_encoding is refused (exit 2) with the key, the value and what is allowed.
#include <gtest/gtest.h>

#include <filesystem>

#include "io/json.hpp"
#include "run/progress.hpp"
#include "support/test_support.hpp"

using namespace wetdem;
namespace fs = std::filesystem;

namespace {

const std::string kShort =
    " --set protocol.period=200 --set protocol.servo_max_cycles=1 --set protocol.fixed_max_cycles=0"
    " --set protocol.fixed_min_cycles=0 --set protocol.measure_cycles=2 --set output.final_snapshot=false";

}  // namespace

TEST(ReleaseInfo, VersionAndCommitInVersionSummaryAndConfig) {
  std::string v;
  ASSERT_EQ(test::run_cli("--version", &v), 0) << v;
  EXPECT_NE(v.find(std::string("wetdem ") + WETDEM_VERSION), std::string::npos) << v;
  EXPECT_TRUE(v.find("(git ") != std::string::npos || v.find("(commit unknown)") != std::string::npos) << v;

  const std::string out = test::temp_dir("version");
  std::string log;
  ASSERT_EQ(
      test::run_cli("run " + std::string(WETDEM_SOURCE_DIR_T) + "/examples/two_disks.toml --out " + out + " -q", &log),
      0)
      << log;
  const io::JsonDoc s = io::parse_json(test::read_text(out + "/summary.json"), "summary.json");
  EXPECT_EQ(s.at("wetdem_version").get<std::string>(), WETDEM_VERSION);
  ASSERT_TRUE(s.contains("wetdem_commit"));
  const std::string commit = s.at("wetdem_commit").get<std::string>();
  EXPECT_FALSE(commit.empty());
  EXPECT_NE(v.find(commit), std::string::npos)
      << "--version and summary.json name different commits: " << v << " / " << commit;
  EXPECT_EQ(s.at("ended_by").get<std::string>(), "t_end");  // a particles run ends at t_end
  // new keys are appended: the first key is still the version, the old ones keep their order
  EXPECT_EQ(s.begin().key(), "wetdem_version");
  const std::string cfg = test::read_text(out + "/config.toml");
  EXPECT_EQ(cfg.rfind(std::string("# written by wetdem ") + WETDEM_VERSION, 0), 0u) << cfg.substr(0, 80);
  EXPECT_NE(cfg.substr(0, cfg.find('\n')).find(commit), std::string::npos);
}

TEST(ReleaseInfo, EndOfRunTableAndPhaseLimitWarning) {
  const std::string out = test::temp_dir("table");
  std::string log;
  // not -q: the closing lines are what is tested
  ASSERT_EQ(test::run_cli("run --out " + out + kShort, &log), 0) << log;
  for (const char* s : {"result over 2 measure cycles", "P_cf", "E_diss", "E_bb", "E_l ", "residual", " ± ",
                        "energy per particle per cycle", "done: "})
    EXPECT_NE(log.find(s), std::string::npos) << "missing '" << s << "' in:\n" << log;
  // servo_max_cycles = 1 ends the servo phase at its limit, never by convergence
  EXPECT_NE(log.find("WARNING: phase shear_servo ended at its limit (servo_max_cycles = 1 reached)"), std::string::npos)
      << log;
  // the measure phase ends by its count, no warning for it
  EXPECT_EQ(log.find("WARNING: phase measure"), std::string::npos) << log;
  // stderr is a pipe here: plain progress lines, no carriage returns
  EXPECT_EQ(log.find('\r'), std::string::npos) << log;
  EXPECT_NE(log.find("[done       ] cycle"), std::string::npos) << log;  // the last progress line, a plain line
  // the table's numbers are summary.json's
  const io::JsonDoc s = io::parse_json(test::read_text(out + "/summary.json"), "summary.json");
  EXPECT_EQ(s.at("ended_by").get<std::string>(), "protocol");
  const double pcf = s["measure"]["per_cycle"]["p_cf"]["mean"].get<double>();
  EXPECT_NE(log.find(fmt::format("{:.4g}", pcf)), std::string::npos) << pcf << "\n" << log;
  // the shear cell's table has no Lees–Edwards rows
  EXPECT_EQ(log.find("mu_eff"), std::string::npos) << log;
  // the built-in default's shortened phases stop at their limits by design: the same lines
  // are a NOTE there, never a WARNING; a user's run (this one: --set) keeps the WARNING
  const std::string as_default = run::result_text(s, true);
  EXPECT_NE(as_default.find("NOTE: phase shear_servo ended at its limit (servo_max_cycles = 1 reached)"),
            std::string::npos)
      << as_default;
  EXPECT_EQ(as_default.find("WARNING"), std::string::npos) << as_default;
  EXPECT_EQ(run::result_text(s, false).find("NOTE"), std::string::npos);
}

TEST(ReleaseInfo, ShearCellCutByTEndSaysSo) {
  const std::string out = test::temp_dir("tend");
  std::string log;
  ASSERT_EQ(test::run_cli("run --out " + out + kShort + " --set time.t_end=50", &log), 0) << log;
  EXPECT_NE(log.find("stopped at time.t_end = 50"), std::string::npos) << log;
  EXPECT_NE(log.find("before the protocol finished"), std::string::npos) << log;
  EXPECT_EQ(log.find("done: "), std::string::npos) << log;
  const io::JsonDoc s = io::parse_json(test::read_text(out + "/summary.json"), "summary.json");
  EXPECT_EQ(s.at("ended_by").get<std::string>(), "t_end");
  EXPECT_EQ(s.at("status").get<std::string>(), "complete");  // the status values are a contract (resume, sweeps)
}

TEST(ReleaseInfo, BadVtkEncodingIsRefused) {
  const std::string out = test::temp_dir("badenc");
  std::string log;
  EXPECT_EQ(test::run_cli("run --out " + out + "/r --set output.vtk_encoding=hex", &log), 2) << log;
  for (const char* s : {"output.vtk_encoding", "\"hex\"", "\"ascii\"", "\"base64\""})
    EXPECT_NE(log.find(s), std::string::npos) << s << " in:\n" << log;
  EXPECT_FALSE(fs::exists(out + "/r/summary.json"));
}
