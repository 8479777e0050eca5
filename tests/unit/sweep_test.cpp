// `wetdem sweep` without running anything heavy: the sweep file's expansion (count,
// order, names, configs), its validation (every mistake an InputError naming the line),
// the resume decision from what is on disk, and sweep.csv rows from summary.json.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "contact/laws/law_models.hpp"
#include "core/error.hpp"
#include "scenario/scenario.hpp"
#include "support/test_support.hpp"
#include "sweep/executor.hpp"
#include "sweep/run_state.hpp"
#include "sweep/sweep_plan.hpp"
#include "sweep/sweep_table.hpp"

namespace fs = std::filesystem;
using namespace wetdem;
using namespace wetdem::sweep;

namespace {

SweepSpec spec_of(const std::string& text, const std::string& dir = ".") {
  return parse_sweep(text, "test.toml", dir);
}

std::string error_of(const std::string& text, const std::string& dir = ".") {
  try {
    expand(spec_of(text, dir));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kGrid = R"(
[sweep]
seeds = [1, 2]
[set]
"protocol.period" = 300.0
[grid]
"protocol.p_init" = [0.06, 0.1, 0.2]
"capillary.enabled" = [true, false]
)";

}  // namespace

TEST(SweepPlan, GridCountOrderAndNames) {
  const auto spec = spec_of(kGrid);
  const auto runs = expand(spec);
  ASSERT_EQ(runs.size(), 12u);
  // first grid key slowest, seeds fastest
  EXPECT_EQ(runs[0].name, "run_0000_p_init=0.06_enabled=true_seed=1");
  EXPECT_EQ(runs[1].name, "run_0001_p_init=0.06_enabled=true_seed=2");
  EXPECT_EQ(runs[2].name, "run_0002_p_init=0.06_enabled=false_seed=1");
  EXPECT_EQ(runs[11].name, "run_0011_p_init=0.2_enabled=false_seed=2");
  for (std::size_t k = 0; k < runs.size(); ++k) EXPECT_EQ(runs[k].index, k);
  EXPECT_EQ(coord_columns(spec), (std::vector<std::string>{"protocol.p_init", "capillary.enabled", "scenario.seed"}));
  EXPECT_EQ(context_columns(spec), (std::vector<std::string>{"protocol.period", "material.mu"}));
  ASSERT_EQ(runs[2].coords.size(), 3u);
  EXPECT_EQ(runs[2].coords[0].value, "0.06");
  EXPECT_EQ(runs[2].coords[1].value, "false");
  EXPECT_EQ(runs[2].coords[2].value, "1");
  // context: resolved values (μ derived from wet/dry)
  EXPECT_EQ(runs[0].context[0].value, "300.0");
  EXPECT_EQ(runs[0].context[1].value, "0.25");
  EXPECT_EQ(runs[2].context[1].value, "0.29");
  // the flattened config holds every set value and parses back to the same values
  config::Tree t = config_tree();
  config::parse_toml(runs[3].config_text, "cfg", t);
  EXPECT_DOUBLE_EQ(t.get_real("protocol.p_init"), 0.06);
  EXPECT_FALSE(t.get_bool("capillary.enabled"));
  EXPECT_EQ(t.get_int("scenario.seed"), 2);
  EXPECT_DOUBLE_EQ(t.get_real("protocol.period"), 300.0);
  // deterministic: the same text twice gives the same plan
  const auto again = expand(spec_of(kGrid));
  for (std::size_t k = 0; k < runs.size(); ++k) {
    EXPECT_EQ(again[k].name, runs[k].name);
    EXPECT_EQ(again[k].config_text, runs[k].config_text);
  }
}

TEST(SweepPlan, KeysInFileOrderNotAlphabetical) {
  const auto runs = expand(spec_of(R"(
[grid]
"protocol.period" = [200.0, 400.0]
"capillary.volume" = [0.005, 0.01]
)"));
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[0].name, "run_0000_period=200.0_volume=0.005");
  EXPECT_EQ(runs[1].name, "run_0001_period=200.0_volume=0.01");
  EXPECT_EQ(runs[2].name, "run_0002_period=400.0_volume=0.005");
}

TEST(SweepPlan, DottedAndNestedKeysAreTheSame) {
  const auto a = expand(spec_of("[set]\n\"protocol.period\" = 300.0\n[grid]\n\"protocol.p_init\" = [0.1]\n"));
  const auto b = expand(spec_of("[set]\nprotocol.period = 300.0\n[grid.protocol]\np_init = [0.1]\n"));
  const auto c = expand(spec_of("[set.protocol]\nperiod = 300\n[grid]\nprotocol.p_init = [0.1]\n"));
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].config_text, b[0].config_text);
  EXPECT_EQ(a[0].config_text, c[0].config_text);
}

TEST(SweepPlan, NoGridIsOneRun) {
  const auto runs = expand(spec_of(""));
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].name, "run_0000");
  EXPECT_EQ(context_columns(spec_of("")).size(), context_keys().size());
}

TEST(SweepPlan, ShortNamesClashUseFullKeys) {
  // output.every and checkpoint.every share their last part: both get their full key
  const auto runs = expand(spec_of(R"(
[grid]
"output.every" = [1000]
"checkpoint.every" = [0]
"shear_cell.lx" = [47.0]
)"));
  EXPECT_EQ(runs[0].name, "run_0000_output.every=1000_checkpoint.every=0_lx=47.0");
}

TEST(SweepPlan, VariantsWithTheirOwnBase) {
  const std::string dir = test::temp_dir("sweep_variants");
  test::write_text(dir + "/wet.toml", "[capillary]\nenabled = true\n[protocol]\nperiod = 250.0\n");
  test::write_text(dir + "/dry.toml", "[capillary]\nenabled = false\n[protocol]\nperiod = 250.0\n");
  const std::string text = R"(
[sweep]
base = "wet.toml"
[grid]
"protocol.p_init" = [0.1, 0.2]
[[variant]]
name = "wet"
[[variant]]
name = "dry"
base = "dry.toml"
"material.restitution" = 0.7
)";
  test::write_text(dir + "/s.toml", text);
  const auto spec = parse_sweep_file(dir + "/s.toml");
  const auto runs = expand(spec);
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[0].name, "run_0000_wet_p_init=0.1");
  EXPECT_EQ(runs[3].name, "run_0003_dry_p_init=0.2");
  EXPECT_EQ(coord_columns(spec)[0], "variant");
  EXPECT_EQ(runs[3].coords[0].value, "dry");
  config::Tree t = config_tree();
  config::parse_toml(runs[3].config_text, "cfg", t);
  EXPECT_FALSE(t.get_bool("capillary.enabled"));
  EXPECT_DOUBLE_EQ(t.get_real("material.restitution"), 0.7);
  EXPECT_DOUBLE_EQ(t.get_real("protocol.period"), 250.0);
  config::Tree w = config_tree();
  config::parse_toml(runs[0].config_text, "cfg", w);
  EXPECT_TRUE(w.get_bool("capillary.enabled"));
  EXPECT_FALSE(w.is_set("material.restitution"));
  fs::remove_all(dir);
}

TEST(SweepPlan, ParticlesFileBecomesAbsolute) {
  const std::string dir = test::temp_dir("sweep_pfile");
  test::write_text(dir + "/base.toml",
                   "[scenario]\ntype = \"particles\"\n[particles]\nfile = \"pack.csv\"\n[time]\nt_end = 1.0\n");
  test::write_text(dir + "/s.toml", "[sweep]\nbase = \"base.toml\"\n[grid]\n\"material.mu\" = [0.1, 0.2]\n");
  // planning checks every run as its first step would: the file must exist and be valid
  test::write_text(dir + "/pack.csv", "x,y,vx,vy,omega,d,group\n0,0,0,0,0,1,system\n2,0,0.1,0,0,1,system\n");
  const auto runs = expand(parse_sweep_file(dir + "/s.toml"));
  config::Tree t = config_tree();
  config::parse_toml(runs[0].config_text, "cfg", t);
  EXPECT_EQ(t.get_string("particles.file"), fs::path(dir).lexically_normal().string() + "/pack.csv");
  fs::remove_all(dir);
}

TEST(SweepPlan, ValidationErrorsNameTheProblem) {
  auto has = [](const std::string& e, const std::string& what) {
    EXPECT_NE(e.find(what), std::string::npos) << "message: '" << e << "' lacks '" << what << "'";
  };
  has(error_of("[grid]\n\"protocol.p_int\" = [0.1]\n"), "unknown config key 'protocol.p_int'");
  has(error_of("[grid]\n\"protocol.p_int\" = [0.1]\n"), "did you mean 'protocol.p_init'");
  has(error_of("[grid]\n\"protocol.p_int\" = [0.1]\n"), "test.toml:2");
  has(error_of("[set]\n\"capillary.enabld\" = true\n"), "unknown config key");
  has(error_of("[grd]\n\"protocol.p_init\" = [0.1]\n"), "unknown table 'grd'");
  has(error_of("[grd]\n\"protocol.p_init\" = [0.1]\n"), "did you mean 'grid'");
  has(error_of("[sweep]\nseed = [1]\n"), "unknown key 'sweep.seed'");
  has(error_of("[set]\n\"protocol.p_init\" = [0.1, 0.2]\n"), "lists of values go in [grid]");
  has(error_of("[grid]\n\"protocol.p_init\" = 0.1\n"), "must be a list");
  has(error_of("[grid]\n\"protocol.p_init\" = []\n"), "empty list");
  has(error_of("[grid]\n\"protocol.p_init\" = [0.1, 0.1]\n"), "twice");
  has(error_of("[grid]\n\"protocol.p_init\" = [0.1, -0.2]\n"), "out of range");
  has(error_of("[grid]\n\"protocol.p_init\" = [0.1, -0.2]\n"), "test.toml:2");
  has(error_of("[grid]\n\"protocol.p_init\" = [\"high\"]\n"), "must be a number");
  has(error_of("[grid]\n\"capillary.enabled\" = [1, 0]\n"), "must be a boolean");
  has(error_of("[grid]\n\"capillary.rupture\" = [\"willet\"]\n"), "is not allowed");
  has(error_of("[grid]\n\"protocol.measure_cycles\" = [1.5]\n"), "must be a whole number");
  has(error_of("[sweep]\nseeds = [1, 1]\n"), "seed 1 twice");
  has(error_of("[sweep]\nseeds = []\n"), "non-empty list");
  has(error_of("[sweep]\nseeds = [1]\n[grid]\n\"scenario.seed\" = [1, 2]\n"), "use one of them");
  has(error_of("[set]\n\"protocol.p_init\" = 0.1\n[grid]\n\"protocol.p_init\" = [0.2]\n"),
      "both in [set] and in [grid]");
  has(error_of("[sweep]\nbase = \"no_such_file.toml\"\n"), "does not exist");
  has(error_of("[[variant]]\n\"capillary.enabled\" = false\n"), "needs a name");
  has(error_of("[[variant]]\nname = \"a b\"\n"), "variant name");
  has(error_of("[[variant]]\nname = \"a\"\n[[variant]]\nname = \"a\"\n"), "two variants");
  has(error_of("[grid\n"), "malformed TOML");
  // contradictions between keys are found by resolve() for the run that has them
  const std::string e = error_of("[set]\n\"shear_cell.d_max\" = 1.0\n[grid]\n\"shear_cell.d_min\" = [0.8, 1.1]\n");
  has(e, "run 1");
  has(e, "d_min");
}

TEST(SweepPlan, BadSweepFileIsExitTwoBeforeAnythingRuns) {
  const std::string dir = test::temp_dir("sweep_cli_bad");
  test::write_text(dir + "/bad.toml", "[grid]\n\"protocol.p_int\" = [0.1, 0.2]\n");
  std::string out;
  const int rc = test::run_cli("sweep " + dir + "/bad.toml --out " + dir + "/out", &out);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("did you mean 'protocol.p_init'"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir + "/out"));
  EXPECT_EQ(test::run_cli("sweep " + dir + "/missing.toml --out " + dir + "/out", &out), 2);
  fs::remove_all(dir);
}

TEST(SweepResume, DecisionTable) {
  RunDirInfo none;
  EXPECT_EQ(decide(none).action, Action::fresh);
  RunDirInfo i;
  i.exists = true;
  EXPECT_EQ(decide(i).action, Action::fresh);  // empty directory
  i.config_present = true;
  i.config_matches = false;
  i.summary_status = "complete";
  i.checkpoint = true;
  EXPECT_EQ(decide(i).action, Action::fresh);  // another config's results
  i.config_matches = true;
  EXPECT_EQ(decide(i).action, Action::skip);
  i.summary_status = "failed";
  i.summary_failure = "health";
  EXPECT_EQ(decide(i).action, Action::skip);  // deterministic failure: not repeated
  i.summary_failure = "io";
  EXPECT_EQ(decide(i).action, Action::resume);  // disk full etc.: try again from the checkpoint
  i.summary_failure = "";
  i.summary_status = "interrupted";
  EXPECT_EQ(decide(i).action, Action::resume);
  i.summary_status = "";
  EXPECT_EQ(decide(i).action, Action::resume);  // killed hard after a periodic checkpoint
  i.checkpoint = false;
  EXPECT_EQ(decide(i).action, Action::fresh);  // killed before its first checkpoint
  i.summary_status = "interrupted";
  EXPECT_EQ(decide(i).action, Action::fresh);
}

TEST(SweepResume, InspectRunDirectory) {
  const std::string dir = test::temp_dir("sweep_inspect");
  const std::string run = dir + "/run_0000";
  EXPECT_FALSE(inspect_run_dir(run, "cfg").exists);
  fs::create_directories(run);
  test::write_text(run + "/sweep_config.toml", "cfg");
  auto info = inspect_run_dir(run, "cfg");
  EXPECT_TRUE(info.exists && info.config_present && info.config_matches);
  EXPECT_EQ(info.summary_status, "");
  EXPECT_FALSE(info.checkpoint);
  EXPECT_FALSE(inspect_run_dir(run, "other").config_matches);
  test::write_text(run + "/checkpoint.bin", "x");
  test::write_text(run + "/summary.json", "{\n  \"wetdem_version\": \"0.1.0\",\n  \"status\": \"interrupted\"\n}\n");
  info = inspect_run_dir(run, "cfg");
  EXPECT_TRUE(info.checkpoint);
  EXPECT_EQ(info.summary_status, "interrupted");
  EXPECT_EQ(decide(info).action, Action::resume);
  test::write_text(run + "/summary.json", "{ \"status\": \"compl");  // half-written: unreadable
  EXPECT_EQ(inspect_run_dir(run, "cfg").summary_status, "");
  fs::remove_all(dir);
}

TEST(SweepResume, JobCommandLines) {
  Job j;
  j.dir = "/o/run_0001";
  j.action = Action::fresh;
  EXPECT_EQ(job_argv(j, "/bin/wetdem"), (std::vector<std::string>{"/bin/wetdem", "run", "/o/run_0001/sweep_config.toml",
                                                                  "--out", "/o/run_0001", "-q"}));
  j.action = Action::resume;
  EXPECT_EQ(job_argv(j, "/bin/wetdem"),
            (std::vector<std::string>{"/bin/wetdem", "run", "--resume", "/o/run_0001", "-q"}));
}

TEST(SweepSpec, CommandLineSetsApplyToEveryRun) {
  auto spec = spec_of("[set]\n\"protocol.period\" = 500.0\n[grid]\n\"protocol.p_init\" = [0.1, 0.2]\n");
  add_command_line_sets(spec, {"protocol.period=300", "time.dt=0.01"});
  const auto runs = expand(spec);
  ASSERT_EQ(runs.size(), 2u);
  for (const auto& r : runs) {
    EXPECT_NE(r.config_text.find("period = 300.0"), std::string::npos) << r.config_text;
    EXPECT_NE(r.config_text.find("dt = 0.01"), std::string::npos) << r.config_text;
  }
  EXPECT_THROW(add_command_line_sets(spec, {"protocol.p_init=0.3"}), InputError);  // also in [grid]
  EXPECT_THROW(add_command_line_sets(spec, {"time.dtt=0.01"}), InputError);
  EXPECT_THROW(add_command_line_sets(spec, {"time.dt=5"}), InputError);  // out of range
}

TEST(SweepTable, FlattenJson) {
  const auto j =
      flatten_json(R"({"a": 1.5e-3, "s": "x\"y", "o": {"b": null, "t": true, "arr": [1, {"c": -2}]}, "e": {}})");
  EXPECT_EQ(j.at("a"), "1.5e-3");
  EXPECT_EQ(j.at("s"), "x\"y");
  EXPECT_EQ(j.at("o.b"), "null");
  EXPECT_EQ(j.at("o.t"), "true");
  EXPECT_EQ(j.at("o.arr.0"), "1");
  EXPECT_EQ(j.at("o.arr.1.c"), "-2");
  EXPECT_THROW(flatten_json("{\"a\": 1"), RuntimeError);
  EXPECT_THROW(flatten_json("{\"a\": 1} x"), RuntimeError);
}

TEST(SweepTable, RowsCopySummaryDigitsVerbatim) {
  const std::string dir = test::temp_dir("sweep_table");
  const auto spec = spec_of("[grid]\n\"protocol.p_init\" = [0.1, 0.2, 0.3]\n");
  const auto runs = expand(spec);
  const std::string header = sweep_csv_header(spec);
  EXPECT_EQ(header.rfind("run,dir,protocol.p_init,capillary.enabled,protocol.period,material.mu,scenario.seed,status,n_"
                         "system,measure_cycles,p1_mean,p1_stderr,",
                         0),
            0u);
  EXPECT_NE(header.find(",e_diss_mean,e_diss_stderr,"), std::string::npos);
  EXPECT_NE(header.find(",d2min_mean_mean,d2min_mean_stderr,"), std::string::npos);
  EXPECT_EQ(header.find("wall_seconds"), std::string::npos);
  // run 0: complete with a summary; run 1: interrupted; run 2: nothing yet
  const std::string r0 = dir + "/" + runs[0].name;
  fs::create_directories(r0);
  test::write_text(r0 + "/sweep_config.toml", runs[0].config_text);
  test::write_text(r0 + "/summary.json", R"({
  "status": "complete", "n_system": 546, "wall_seconds": 12.5, "state_hash": "00ab",
  "measure": {"cycles": 3, "per_cycle": {
    "p_cf": {"mean": 0.16033104109276300, "stderr": 0.0052193473290153836, "mean_per_particle": 1, "stderr_per_particle": 1},
    "e_diss": {"mean": 12.75, "stderr": null}}}
})");
  const std::string r1 = dir + "/" + runs[1].name;
  fs::create_directories(r1);
  test::write_text(r1 + "/sweep_config.toml", runs[1].config_text);
  test::write_text(r1 + "/summary.json", R"({"status": "interrupted", "n_system": 546})");
  const std::string csv = sweep_csv(spec, runs, dir);
  std::vector<std::string> lines;
  for (std::size_t a = 0, b; (b = csv.find('\n', a)) != std::string::npos; a = b + 1)
    lines.push_back(csv.substr(a, b - a));
  ASSERT_EQ(lines.size(), 4u);
  auto cells = [](const std::string& l) {
    std::vector<std::string> c;
    for (std::size_t a = 0;;) {
      const auto b = l.find(',', a);
      c.push_back(l.substr(a, b == std::string::npos ? std::string::npos : b - a));
      if (b == std::string::npos) break;
      a = b + 1;
    }
    return c;
  };
  const auto h = cells(lines[0]);
  auto col = [&](const std::string& name) {
    for (std::size_t k = 0; k < h.size(); ++k)
      if (h[k] == name) return k;
    ADD_FAILURE() << "no column " << name;
    return std::size_t{0};
  };
  const auto c0 = cells(lines[1]), c1 = cells(lines[2]), c2 = cells(lines[3]);
  EXPECT_EQ(c0[col("status")], "complete");
  EXPECT_EQ(c0[col("n_system")], "546");
  EXPECT_EQ(c0[col("measure_cycles")], "3");
  EXPECT_EQ(c0[col("p_cf_mean")], "0.16033104109276300");  // digits as written, not re-formatted
  EXPECT_EQ(c0[col("e_diss_mean")], "12.75");
  EXPECT_EQ(c0[col("e_diss_stderr")], "nan");  // null
  EXPECT_EQ(c0[col("e_bb_mean")], "nan");      // absent
  EXPECT_EQ(c0[col("state_hash")], "00ab");
  EXPECT_EQ(c1[col("status")], "interrupted");
  EXPECT_EQ(c1[col("n_system")], "nan");  // only complete runs give numbers
  EXPECT_EQ(c2[col("status")], "pending");
  EXPECT_EQ(c2[col("protocol.p_init")], "0.3");
  // another config in the directory: stale, not this run's numbers
  test::write_text(r0 + "/sweep_config.toml", "something else");
  EXPECT_NE(sweep_csv_row(runs[0], r0).find(",stale,"), std::string::npos);
  EXPECT_EQ(csv_cell("a,b"), "\"a,b\"");
  EXPECT_EQ(runs_csv(spec, runs).substr(0, 24), "run,dir,protocol.p_init,");
  fs::remove_all(dir);
}

TEST(SweepExamples, ShippedSweepFilesExpand) {
  const fs::path ex = fs::path(WETDEM_SOURCE_DIR_T) / "examples";
  int checked = 0;
  const std::pair<const char*, std::size_t> files[] = {
      {"quick_sweep.toml", 14}, {"paper_sweep.toml", 20}, {"shear_rate_sweep.toml", 18}};
  for (const auto& [name, count] : files) {
    const fs::path p = ex / name;
    ASSERT_TRUE(fs::exists(p)) << p;
    try {
      const auto spec = parse_sweep_file(p.string());
      const auto runs = expand(spec);
      EXPECT_EQ(runs.size(), count) << name;
      // wet and dry in every sweep, with the paper's friction coefficients
      bool wet = false, dry = false;
      for (const auto& r : runs) {
        config::Tree t = config_tree();
        config::parse_toml(r.config_text, name, t);
        const SimConfig c = resolve(t);
        (c.capillary ? wet : dry) = true;
        EXPECT_DOUBLE_EQ(c.mu, c.capillary ? 0.25 : 0.29) << name << " " << r.name;
      }
      EXPECT_TRUE(wet && dry) << name;
      ++checked;
    } catch (const InputError& e) {
      const std::string what = e.what();
      // the paper's base configs (examples/paper_wet.toml, paper_dry.toml) come separately
      if (what.find("base config") != std::string::npos && what.find("does not exist") != std::string::npos) {
        std::printf("note: %s not checked: %s\n", name, what.c_str());
        continue;
      }
      ADD_FAILURE() << name << ": " << what;
    }
  }
  EXPECT_GE(checked, 2);
}

TEST(SweepExamples, WetStudySweepsExpandToTheirVariants) {
  const fs::path ex = fs::path(WETDEM_SOURCE_DIR_T) / "examples";
  struct Case {
    const char* file;
    std::size_t count;
  };
  {
    const auto runs = expand(parse_sweep_file((ex / "direction_sweep.toml").string()));
    EXPECT_EQ(runs.size(), 6u);
  }
  for (const Case c : {Case{"variants_sweep.toml", 14}, Case{"sensitivity_sweep.toml", 14}}) {
    const auto runs = expand(parse_sweep_file((ex / c.file).string()));
    ASSERT_EQ(runs.size(), c.count) << c.file;
    int special = 0;
    for (const auto& r : runs) {
      config::Tree t = config_tree();
      config::parse_toml(r.config_text, c.file, t);
      const SimConfig s = resolve(t);
      EXPECT_TRUE(s.capillary) << r.name;
      special += (s.mu == 0.0) + (s.restitution == 1.0) + (s.law.bridge.rupture == capillary::Rupture::paper_printed) +
                 (s.diameter_m == 1e-3);
    }
    EXPECT_EQ(special, 14) << c.file;  // every run has exactly one of the studied changes
  }
}
