// Issue 19 item 3: every JSON document wetdem writes goes through nlohmann-json
// (io/json.hpp) and reads back to the same document and the same text: the sweep
// manifest (with a description that needs escaping) and a run's summary.json.
#include <gtest/gtest.h>

#include "io/json.hpp"
#include "support/test_support.hpp"
#include "sweep/sweep_plan.hpp"
#include "sweep/sweep_table.hpp"

using namespace wetdem;

TEST(JsonRoundTrip, SweepManifestReadsBackToTheSameDocumentAndText) {
  const char* text = R"(
[sweep]
description = "quote \" backslash \\ tab \t newline \n unicode αβ ✓"
seeds = [1, 2]
[set]
"protocol.period" = 300.0
[grid]
"protocol.p_init" = [0.06, 0.2]
"capillary.enabled" = [true, false]
)";
  const sweep::SweepSpec spec = sweep::parse_sweep(text, "test.toml", ".");
  const auto runs = sweep::expand(spec);
  const std::string m = sweep::manifest_json(spec, runs);
  const io::JsonDoc j = io::parse_json(m, "manifest");
  EXPECT_EQ(io::json_text(j), m);
  EXPECT_EQ(j.at("description").get<std::string>(), spec.description);
  EXPECT_EQ(j.at("n_runs").get<std::int64_t>(), static_cast<std::int64_t>(runs.size()));
  ASSERT_EQ(j.at("runs").size(), runs.size());
  for (std::size_t k = 0; k < runs.size(); ++k) EXPECT_EQ(j["runs"][k]["dir"].get<std::string>(), runs[k].name);
  EXPECT_EQ(j.at("grid").at("protocol.p_init").size(), 2u);
}

TEST(JsonRoundTrip, SummaryJsonOfARunReadsBackToTheSameText) {
  const std::string out = test::temp_dir("json_rt");
  std::string log;
  ASSERT_EQ(
      test::run_cli("run " + std::string(WETDEM_SOURCE_DIR_T) + "/examples/two_disks.toml --out " + out + " -q", &log),
      0)
      << log;
  const std::string text = test::read_text(out + "/summary.json");
  const io::JsonDoc j = io::parse_json(text, "summary.json");
  EXPECT_EQ(io::json_text(j), text);
  EXPECT_TRUE(j.contains("wetdem_commit") && j.contains("ended_by"));
}
