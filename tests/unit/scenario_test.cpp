// The scenario seam (scenario/scenario.hpp): the registry, a scenario added to it from
// here alone, and a scenario that is not in it driving the whole pipeline of Simulation.
//
// Why: Simulation must not know which scenario it runs. A new scenario (a Lees–Edwards
// box, say) plugs in by implementing Scenario (and the optional parts it has) and
// registering its type; the cycle statistics follow its clock, its phases end the run,
// its health check and its boundary work reach the run, an unknown type is refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "io/config.hpp"
#include "scenario/scenario.hpp"
#include "support/test_support.hpp"

using namespace wetdem;

namespace {

/// A periodic gas whose clock starts at the first sample and which ends after two
/// cycles; it counts the stages Simulation calls and reports a constant work per step.
class CyclingBox final : public Scenario, public ScenarioCycles {
 public:
  int protocol_calls = 0, ledger_calls = 0;

  std::unique_ptr<Scenario> clone() const override { return std::make_unique<CyclingBox>(*this); }
  const char* type() const override { return "cycling_box"; }
  std::vector<ParticleSpec> build(Rng& rng) override {
    (void)rng;
    return test::lattice_pack(3, 8, 8, 1.3, 0.9, 1.1, 0.05);
  }
  Domain domain() const override {
    Domain d;
    d.periodic_x = d.periodic_y = true;
    d.xhi = 8 * 1.3;
    d.yhi = 8 * 1.3 * std::sqrt(3.0) / 2.0;
    return d;
  }
  void attach(const Particles& p) override { (void)p; }
  std::int64_t end_step() const override { return -1; }
  void protocol(Particles& p, Domain& dom, std::int64_t step) override {
    (void)p, (void)dom, (void)step;
    ++protocol_calls;
  }
  double ledger(Particles& p, const Domain& dom, const StepTotals& t, bool initial) override {
    (void)p, (void)dom, (void)t;
    if (!initial) ++ledger_calls;
    return 1e-3;
  }
  bool samples_regularly() const override { return true; }
  double fill_sample(Sample& s, const Domain& dom) const override {
    s.p1 = s.p2 = s.p_cf = s.gap = 0.0;
    return dom.lx() * dom.ly();
  }
  ScenarioCycles* cycles() override { return this; }
  const ScenarioCycles* cycles() const override { return this; }
  const CycleClock& clock() const override { return clock_; }
  std::int64_t cycles_left() const override { return clock_.started() ? 2 : -1; }
  Phase phase() const override { return phase_; }
  bool finished() const override { return phase_ == Phase::done; }
  bool on_sample(const Particles& p, std::int64_t step, double dt_since_last) override {
    (void)p, (void)dt_since_last;
    if (clock_.started()) return false;
    clock_.start(step);
    phase_ = Phase::measure;
    return true;
  }
  bool on_cycle_end(std::int64_t step, const CycleRow& row) override {
    (void)step;
    if (row.cycle < 2) return false;
    phase_ = Phase::done;
    return true;
  }
  std::string check_health(const Particles& p, std::int64_t step, double t) const override {
    (void)p, (void)t;
    return step >= fail_at ? "the box says no" : "";
  }
  void save(io::FieldWriter& w) const override { w.field("shear_start", clock_.shear_start()); }
  void load(io::FieldReader& r) override { clock_.start(r.get<std::int64_t>("shear_start")); }

  std::int64_t fail_at = 1 << 30;

 private:
  CycleClock clock_{0.05, 100, 0.02};
  Phase phase_ = Phase::compress;
};

}  // namespace

TEST(Scenario, RegistryKnowsTheShearCellAndParticlesAndRefusesOthers) {
  EXPECT_STREQ(make_scenario("shear_cell", {})->type(), "shear_cell");
  EXPECT_STREQ(make_scenario("particles", {})->type(), "particles");
  EXPECT_STREQ(make_scenario("lees_edwards", {})->type(), "lees_edwards");
  try {
    (void)make_scenario("couette", {});
    FAIL() << "an unknown scenario was built";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "\"couette\" is not a scenario; allowed: \"shear_cell\", \"particles\", \"lees_edwards\""),
              std::string::npos)
        << e.what();
  }
}

TEST(Scenario, ScenarioTypeChoicesAndKeysAreThoseOfTheRegisteredTypes) {
  // the config keys come from the registry of scenario types: scenario.type's choices (in
  // docs/config.md and the "not allowed" message) are the registered names, in order, and
  // every type's own keys are keys of the config
  const auto keys = config_registry();
  const config::KeyDef* k = keys->find("scenario.type");
  ASSERT_NE(k, nullptr);
  std::vector<std::string> names;
  for (const ScenarioType& t : scenario_types()) {
    names.push_back(t.name);
    EXPECT_TRUE(t.resolve && t.make) << t.name;
    EXPECT_FALSE(t.doc.empty()) << t.name;
    EXPECT_NE(k->doc.find(t.doc), std::string::npos) << k->doc;
    for (const config::KeyBlock& b : t.keys)
      for (const config::KeyDef& own : b.keys) EXPECT_NE(keys->find(own.key), nullptr) << t.name << ": " << own.key;
  }
  EXPECT_EQ(k->choices, names);
  EXPECT_EQ(std::get<std::string>(k->def), names.front());
  for (const std::string name : {"shear_cell", "particles", "lees_edwards"})
    EXPECT_EQ(resolve(test::tree({"scenario.type=" + name,
                                  name == "particles" ? "particles.file=x.csv" : "time.t_end=1", "time.t_end=1"}))
                  .scenario,
              name);
  // the shear cell's keys are its own (io declares none of them)
  const ScenarioType* cell = find_scenario_type("shear_cell");
  ASSERT_NE(cell, nullptr);
  ASSERT_FALSE(cell->keys.empty());
  EXPECT_EQ(cell->keys.front().keys.front().key, "shear_cell.lx");
  EXPECT_EQ(find_scenario_type("gas"), nullptr);
}

TEST(Scenario, KeysThatDoNotFitTheRegistryAreRefusedAtRegistration) {
  const std::size_t n = scenario_types().size();
  auto type = [](std::string name, std::string before, std::string key) {
    ScenarioType t;
    t.name = std::move(name);
    t.doc = "a test";
    t.make = [](const ScenarioContext&, const std::any&) -> std::unique_ptr<Scenario> { return nullptr; };
    t.keys = {{std::move(before), {config::key::boolean(std::move(key), false, "a test key")}}};
    return t;
  };
  // a key in a section that is another's, a key twice, a place that is no section
  EXPECT_THROW(register_scenario(type("test_bad_a", "analysis", "time.test_flag")), RuntimeError);
  EXPECT_THROW(register_scenario(type("test_bad_b", "analysis", "shear_cell.lx")), RuntimeError);
  EXPECT_THROW(register_scenario(type("test_bad_c", "no_such_section", "test_bad_c.flag")), RuntimeError);
  EXPECT_EQ(scenario_types().size(), n);  // none of them was registered
  EXPECT_EQ(config_registry()->find("test_bad_c.flag"), nullptr);
}

namespace {

/// scenario.type = "test_two_disks": two disks in an open box moving head-on, apart after
/// one collision; its config is the gap between them (the test's own struct).
struct TwoDisksConfig {
  double gap = 0.2;
  double speed = 0.1;
};

class TwoDisks final : public Scenario {
 public:
  TwoDisks(const ScenarioContext& ctx, const TwoDisksConfig& c) : ctx_(ctx), cfg_(c) {}
  std::unique_ptr<Scenario> clone() const override { return std::make_unique<TwoDisks>(*this); }
  const char* type() const override { return "test_two_disks"; }
  std::vector<ParticleSpec> build(Rng& rng) override {
    (void)rng;
    ParticleSpec a, b;
    a.x = -0.5 - 0.5 * cfg_.gap;
    b.x = 0.5 + 0.5 * cfg_.gap;
    a.vx = cfg_.speed;
    b.vx = -cfg_.speed;
    return {a, b};
  }
  std::int64_t end_step() const override { return std::llround(ctx_.t_end / ctx_.dt); }

 private:
  ScenarioContext ctx_;
  TwoDisksConfig cfg_;
};

/// Registers "test_two_disks" once: its name, its keys (a section of its own), its config
/// from the tree, its factory; nothing else. No file of src/ names it.
const ScenarioType& two_disks_type() {
  static const bool once = [] {
    ScenarioType t;
    t.name = "test_two_disks";
    t.doc = "two disks colliding head-on (a test)";
    t.keys = {{"analysis",
               {config::key::real("test_two_disks.gap", 0.2, 0.0, 1.0, true, false, "d̄", "gap between the two disks"),
                config::key::real("test_two_disks.speed", 0.1, 0.0, 1.0, true, false, "d̄/τc", "speed of each disk")}}};
    t.resolve = [](const config::Tree& tree) {
      TwoDisksConfig c;
      c.gap = tree.get_real("test_two_disks.gap");
      c.speed = tree.get_real("test_two_disks.speed");
      return std::any(c);
    };
    t.make = [](const ScenarioContext& ctx, const std::any& c) -> std::unique_ptr<Scenario> {
      return std::make_unique<TwoDisks>(ctx, scenario_config_as<TwoDisksConfig>(c, "test_two_disks"));
    };
    register_scenario(std::move(t));
    return true;
  }();
  (void)once;
  return scenario_type("test_two_disks");
}

}  // namespace

TEST(Scenario, AScenarioAddedThroughTheRegistryAloneRunsThroughSimulation) {
  const bool first = find_scenario_type("test_two_disks") == nullptr;
  const config::Tree before = config_tree();  // made over the keys before the registration
  const ScenarioType& type = two_disks_type();
  EXPECT_THROW(register_scenario(type), RuntimeError);  // a name is registered once
  EXPECT_NE(scenario_type_list().find("\"test_two_disks\""), std::string::npos);

  // its keys reach its config through the public parse path: a TOML file and --set
  config::Tree tree = config_tree();
  config::parse_toml(
      "[scenario]\ntype = \"test_two_disks\"\n[capillary]\nenabled = false\n[time]\nt_end = 20.0\n"
      "[test_two_disks]\ngap = 0.3\n[output]\nevery = 100\n",
      "two_disks.toml", tree);
  config::apply_override("test_two_disks.speed=0.05", tree);
  const SimConfig c = resolve(tree);
  EXPECT_EQ(c.scenario, "test_two_disks");
  EXPECT_DOUBLE_EQ(c.scenario_as<TwoDisksConfig>().gap, 0.3);
  EXPECT_DOUBLE_EQ(c.scenario_as<TwoDisksConfig>().speed, 0.05);
  // they are checked as io's are (range, unknown names in its section) and rendered in
  // its section, before [analysis]
  try {
    config::apply_override("test_two_disks.gap=2", tree);
    FAIL() << "an out-of-range gap was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'test_two_disks.gap' = 2.0 is out of range: allowed (0, 1]"),
              std::string::npos)
        << e.what();
  }
  try {
    config::apply_override("test_two_disks.gapp=0.1", tree);
    FAIL() << "an unknown key was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'test_two_disks.gap'"), std::string::npos) << e.what();
  }
  const std::string text = config::render(tree, resolved_extras(c));
  const auto own = text.find("\n[test_two_disks]\n");
  ASSERT_NE(own, std::string::npos) << text;
  EXPECT_LT(text.find("\n[protocol]\n"), own);
  EXPECT_LT(own, text.find("\n[analysis]\n"));
  EXPECT_NE(text.find("# gap between the two disks\n#   [two_disks.toml:8; unit d̄; allowed (0, 1]]\ngap = 0.3\n"),
            std::string::npos)
      << text.substr(own, 400);
  // the rendered config reads back (a checkpoint's config does)
  config::Tree again = config_tree();
  config::parse_toml(text, "config.toml", again);
  EXPECT_DOUBLE_EQ(resolve(again).scenario_as<TwoDisksConfig>().gap, 0.3);
  // a tree keeps the keys it was made over
  config::Tree old = before;
  if (first) {
    EXPECT_THROW(old.set("test_two_disks.gap", 0.3, "--set"), InputError);
  }

  Simulation sim(c);
  EXPECT_STREQ(sim.scenario().type(), "test_two_disks");
  EXPECT_EQ(sim.clock(), nullptr);  // a minimal scenario: no optional part
  EXPECT_EQ(sim.scenario().report(), nullptr);
  ASSERT_EQ(sim.particles().n_system, 2u);
  const double v0 = sim.particles().vx[0];
  ASSERT_DOUBLE_EQ(v0, 0.05);
  EXPECT_NEAR(sim.particles().x[1] - sim.particles().x[0], 1.3, 1e-12);  // unit diameters, gap 0.3
  while (!sim.finished()) sim.step();
  EXPECT_EQ(sim.step_count(), std::llround(20.0 / c.dt));
  // they met and bounced (restitution < 1): apart, each going back, momentum kept
  const Particles& p = sim.particles();
  EXPECT_LT(p.vx[0], 0.0);
  EXPECT_GT(p.vx[1], 0.0);
  EXPECT_LT(-p.vx[0], v0);
  EXPECT_NEAR(p.m[0] * p.vx[0] + p.m[1] * p.vx[1], 0.0, 1e-12);
  EXPECT_GT(std::fabs(p.x[1] - p.x[0]), 1.0);
  // it cannot start a new run from another's state: it has no extension part
  EXPECT_NE(sim.start_as_new_run().find("scenario \"test_two_disks\" cannot start a new run"), std::string::npos);
}

TEST(Scenario, AnUnknownTypeIsRefusedWithTheRegisteredTypes) {
  try {
    (void)scenario_type("gas");
    FAIL() << "an unknown scenario type was found";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("scenario.type = \"gas\""), std::string::npos) << m;
    for (const ScenarioType& t : scenario_types()) EXPECT_NE(m.find("\"" + t.name + "\""), std::string::npos) << m;
  }
  SimConfig c = resolve(test::tree({}));
  c.scenario = "gas";
  EXPECT_THROW(Simulation{c}, InputError);
}

TEST(Scenario, AScenarioOutsideTheRegistryDrivesThePipelineAndItsCycles) {
  SimConfig c = test::particles_config({"analysis.sample_every=10"});
  auto box = std::make_unique<CyclingBox>();
  Simulation sim(c, std::move(box));
  const auto& sc = dynamic_cast<const CyclingBox&>(sim.scenario());
  ASSERT_NE(sim.clock(), nullptr);
  std::vector<std::int64_t> cycles;
  bool done = false;
  for (int k = 0; k < 1000 && !done; ++k) {
    const StepEvents ev = sim.step();
    if (ev.cycle_ended) {
      cycles.push_back(ev.cycle_row.cycle);
      // the scenario's boundary work of every step of the cycle is in the cycle's e_w
      EXPECT_NEAR(ev.cycle_row.e_w, 100 * 1e-3, 1e-12);
    }
    done = ev.done;
  }
  EXPECT_TRUE(done);
  EXPECT_TRUE(sim.finished());
  EXPECT_EQ(cycles, (std::vector<std::int64_t>{1, 2}));
  EXPECT_EQ(sim.step_count(), 10 + 200);  // clock started at the first sample (step 10)
  EXPECT_EQ(sc.protocol_calls, 210);
  EXPECT_EQ(sc.ledger_calls, 210);
  EXPECT_EQ(sim.phase(), Phase::done);
  EXPECT_NEAR(sim.ledger().e_w, 210 * 1e-3, 1e-12);
}

TEST(Scenario, ItsHealthCheckStopsTheRun) {
  SimConfig c = test::particles_config();
  auto box = std::make_unique<CyclingBox>();
  box->fail_at = 5;
  Simulation sim(c, std::move(box));
  for (int k = 0; k < 4; ++k) sim.step();
  EXPECT_NO_THROW(sim.check_health());
  sim.step();
  EXPECT_THROW(sim.check_health(), HealthError);
}
