// Numerical health checks through the `wetdem` binary: each one must stop the run with
// exit code 1 and a message that says what happened, where (step, time, particle ids,
// positions) and what to change, after writing a last checkpoint, the outputs so far
// (timeseries.csv.partial, ...), final_state.csv and summary.json with status "failed".
//
// Why through the binary: what the user gets is the message and the files left behind;
// both are produced by the runner around Simulation::check_health, so they are tested
// together. A time step too large for the stiffness is known before the first step and
// refused as a bad input (exit 2; bad_input_test.cpp, DtTooLargeForStiffness).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <string>

#include "support/test_support.hpp"

namespace fs = std::filesystem;
using wetdem::test::read_text;
using wetdem::test::temp_dir;
using wetdem::test::write_text;

namespace {

const char* kShort =
    "--set protocol.period=100 --set protocol.compress_max_time=100 --set protocol.servo_max_cycles=1 "
    "--set protocol.fixed_max_cycles=1 --set protocol.measure_cycles=1";

struct Failed {
  int rc = 0;
  std::string msg, summary;
};

/// Run, expect the failure, and check what a failed run must leave behind.
Failed run_failing(const std::string& args, const std::string& out, bool shear_cell) {
  Failed f;
  f.rc = wetdem::test::run_cli(args + " -q --out " + out, &f.msg);
  EXPECT_EQ(f.rc, 1) << f.msg;
  EXPECT_NE(f.msg.find("wetdem: run stopped: step "), std::string::npos) << f.msg;
  EXPECT_NE(f.msg.find("outputs so far are in " + out), std::string::npos) << f.msg;
  EXPECT_TRUE(fs::exists(out + "/checkpoint.bin")) << "no last checkpoint";
  EXPECT_TRUE(fs::exists(out + "/config.toml"));
  EXPECT_TRUE(fs::exists(out + "/final_state.csv"));
  EXPECT_TRUE(fs::exists(out + "/timeseries.csv.partial"));
  EXPECT_FALSE(fs::exists(out + "/timeseries.csv")) << "a failed run must not look finished";
  if (shear_cell) {
    EXPECT_TRUE(fs::exists(out + "/cycles.csv.partial"));
    EXPECT_TRUE(fs::exists(out + "/alpha_bins.csv.partial"));
  }
  // the timeseries so far: a header and at least the row of step 0
  const std::string ts = read_text(out + "/timeseries.csv.partial");
  EXPECT_EQ(ts.rfind("t,step,phase,", 0), 0u);
  EXPECT_GE(std::count(ts.begin(), ts.end(), '\n'), 2);
  f.summary = read_text(out + "/summary.json");
  EXPECT_NE(f.summary.find("\"status\": \"failed\""), std::string::npos) << f.summary;
  EXPECT_NE(f.summary.find("\"failure\": \"health\""), std::string::npos) << f.summary;
  EXPECT_NE(f.summary.find("\"message\": \"step "), std::string::npos) << f.summary;
  return f;
}

/// A resume of a run that failed a health check is refused: it would fail again.
void expect_resume_refused(const std::string& out) {
  std::string msg;
  EXPECT_EQ(wetdem::test::run_cli("run -q --resume " + out, &msg), 2) << msg;
  EXPECT_NE(msg.find("stopped on a failed numerical health check"), std::string::npos) << msg;
}

}  // namespace

TEST(Health, OverlapBeyondTheLimitStopsTheRunAtACheckStep) {
  const std::string dir = temp_dir("health_overlap");
  const std::string out = dir + "/out";
  const Failed f =
      run_failing(fmt::format("run {} --set health.max_overlap=0.001 --set health.check_every=37", kShort), out, true);
  // what, where and what to change
  EXPECT_NE(f.msg.find("overlap by"), std::string::npos) << f.msg;
  EXPECT_NE(f.msg.find("particles id "), std::string::npos) << f.msg;
  EXPECT_NE(f.msg.find("of the smaller diameter (limit health.max_overlap = 0.001)"), std::string::npos) << f.msg;
  EXPECT_NE(f.msg.find("lower protocol.p_init or time.dt, or raise health.max_overlap"), std::string::npos) << f.msg;
  // checked every 37 steps: the failing step is a multiple of 37
  const auto p = f.msg.find("run stopped: step ") + 18;
  const long step = std::stol(f.msg.substr(p));
  EXPECT_GT(step, 0);
  EXPECT_EQ(step % 37, 0) << f.msg;
  EXPECT_NE(f.summary.find(fmt::format("\"steps\": {}", step)), std::string::npos) << f.summary;
  expect_resume_refused(out);
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(Health, LargePressureOverlapStops) {
  // the physical version of the same check: P_init far above the paper's range
  const std::string dir = temp_dir("health_pinit");
  const std::string out = dir + "/out";
  const Failed f = run_failing(fmt::format("run {} --set protocol.p_init=10", kShort), out, true);
  EXPECT_NE(f.msg.find("of the smaller diameter (limit health.max_overlap = "), std::string::npos) << f.msg;
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(Health, NonFiniteStateStopsTheRun) {
  // two overlapping particles approaching at ±1e308: the relative speed overflows to
  // infinity in the dashpot, the state becomes NaN
  const std::string dir = temp_dir("health_nan");
  write_text(dir + "/p.csv",
             "x,y,vx,vy,omega,d,group\n0,0,1e308,0,0,1,system\n0.9,0,-1e308,0,0,1,system\n5,5,0,0,0,1,system\n");
  const std::string out = dir + "/out";
  const Failed f =
      run_failing(fmt::format("run --set scenario.type=particles --set particles.file={}/p.csv --set time.t_end=10 "
                              "--set health.check_every=1",
                              dir),
                  out, false);
  EXPECT_NE(f.msg.find("has a non-finite state"), std::string::npos) << f.msg;
  EXPECT_NE(f.msg.find("the integration blew up; reduce time.dt"), std::string::npos) << f.msg;
  EXPECT_NE(read_text(out + "/final_state.csv").find("nan"), std::string::npos);
  expect_resume_refused(out);
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(Health, ParticleLeavingTheCellStopsTheRun) {
  // a pack that is not confined: no cohesion, a vanishing P_init, energetic particles and
  // an undamped servo; the top wall drifts off and particles leave past the side walls
  const std::string dir = temp_dir("health_escape");
  const std::string out = dir + "/out";
  const Failed f = run_failing(fmt::format("run {} --set protocol.p_init=1e-6 --set shear_cell.init_speed=1 --set "
                                           "capillary.enabled=false --set walls.damping=0 --set health.max_overlap=1",
                                           kShort),
                               out, true);
  EXPECT_NE(f.msg.find("left the cell at ("), std::string::npos) << f.msg;
  EXPECT_NE(f.msg.find("phase compress"), std::string::npos) << f.msg;
  EXPECT_NE(f.msg.find("raise protocol.p_init or lower time.dt"), std::string::npos) << f.msg;
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(Health, NumericalFailureInsideAStepStopsTheRunLikeAHealthCheck) {
  // a particle jumps more than the Verlet skin in one step: the neighbour build notices
  // (between two health checks) and the runner treats it as a failed health check
  const std::string dir = temp_dir("health_skin");
  write_text(dir + "/p.csv", "x,y,vx,vy,omega,d,group\n0,0,-20,0,0,1,system\n0.9,0,20,0,0,1,system\n");
  const std::string out = dir + "/out";
  const Failed f =
      run_failing(fmt::format("run --set scenario.type=particles --set particles.file={}/p.csv --set time.t_end=1 "
                              "--set capillary.enabled=false --set health.check_every=1000",
                              dir),
                  out, false);
  EXPECT_NE(f.msg.find("run stopped: step 1 (t = 0.02): neighbour rebuild lost the history"), std::string::npos)
      << f.msg;
  EXPECT_NE(f.msg.find("reduce time.dt or raise neighbor.skin"), std::string::npos) << f.msg;
  expect_resume_refused(out);
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(Health, HealthyRunPassesEveryCheck) {
  // the default checks do not fire on a normal (short) run, checked at every step
  const std::string dir = temp_dir("health_ok");
  std::string msg;
  EXPECT_EQ(wetdem::test::run_cli(fmt::format("run -q {} --set health.check_every=1 --out {}/out", kShort, dir), &msg),
            0)
      << msg;
  EXPECT_NE(read_text(dir + "/out/summary.json").find("\"status\": \"complete\""), std::string::npos);
  if (!HasFailure()) fs::remove_all(dir);
}
