#include "scenario/scenario.hpp"

#include <fmt/format.h>

#include <limits>

#include "core/error.hpp"

namespace wetdem {

// The built-in scenario types, in the order of scenario.type's choices
// (io/config_registry.cpp). Each function is in its scenario's own .cpp; a new scenario
// adds its line here.
ScenarioType shear_cell_scenario_type();
ScenarioType particle_file_scenario_type();
ScenarioType lees_edwards_scenario_type();

namespace {

std::vector<ScenarioType>& registry() {
  static std::vector<ScenarioType> r = [] {
    std::vector<ScenarioType> v;
    for (ScenarioType (*make)() : {shear_cell_scenario_type, particle_file_scenario_type, lees_edwards_scenario_type})
      v.push_back(make());
    return v;
  }();
  return r;
}

}  // namespace

const std::vector<PhaseRecord>& Scenario::history() const {
  static const std::vector<PhaseRecord> none;
  return none;
}

double Scenario::fill_sample(Sample& s, const Domain& dom) const {
  (void)dom;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  s.p1 = s.p2 = s.p_cf = s.gap = nan;
  return nan;
}

double Scenario::driven_work() const { return std::numeric_limits<double>::quiet_NaN(); }

double ScenarioReport::cell_width() const { return std::numeric_limits<double>::quiet_NaN(); }

const std::vector<ScenarioType>& scenario_types() { return registry(); }

void register_scenario(ScenarioType type) {
  if (type.name.empty() || !type.make) throw RuntimeError("register_scenario: a scenario type needs a name and a factory");
  for (const ScenarioType& t : registry())
    if (t.name == type.name) throw RuntimeError(fmt::format("register_scenario: scenario.type \"{}\" is registered already", type.name));
  registry().push_back(std::move(type));
}

std::string scenario_type_list() {
  std::string known;
  for (const ScenarioType& t : registry()) known += fmt::format("{}\"{}\"", known.empty() ? "" : ", ", t.name);
  return known;
}

const ScenarioType* find_scenario_type(const std::string& name) {
  for (const ScenarioType& t : registry())
    if (t.name == name) return &t;
  return nullptr;
}

const ScenarioType& scenario_type(const std::string& name) {
  if (const ScenarioType* t = find_scenario_type(name)) return *t;
  throw InputError(fmt::format("scenario.type = \"{}\" is not a scenario; allowed: {}", name, scenario_type_list()));
}

std::unique_ptr<Scenario> make_scenario(const std::string& type, const ScenarioContext& ctx, const std::any& config) {
  return scenario_type(type).make(ctx, config);
}

}  // namespace wetdem
