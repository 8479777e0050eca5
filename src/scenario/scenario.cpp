#include "scenario/scenario.hpp"

#include <fmt/format.h>

#include <limits>
#include <mutex>

#include "core/error.hpp"

namespace wetdem {

// The built-in scenario types, in the order of scenario.type's choices (the first is its
// default). Each function is in its scenario's own .cpp; a new scenario adds its line here.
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

config::Registry make_config_registry(const std::vector<ScenarioType>& types) {
  std::vector<config::TypeChoice> choices;
  std::vector<config::KeyBlock> blocks;
  for (const ScenarioType& t : types) {
    choices.push_back({t.name, t.doc});
    blocks.insert(blocks.end(), t.keys.begin(), t.keys.end());
  }
  return config::Registry(choices, blocks);
}

std::mutex& config_mutex() {
  static std::mutex m;
  return m;
}
std::shared_ptr<const config::Registry>& config_cache() {
  static std::shared_ptr<const config::Registry> r;
  return r;
}

}  // namespace

std::shared_ptr<const config::Registry> config_registry() {
  const std::lock_guard<std::mutex> lock(config_mutex());
  auto& r = config_cache();
  if (!r) r = std::make_shared<const config::Registry>(make_config_registry(registry()));
  return r;
}

config::Tree config_tree() {
  return config::Tree(config_registry());
}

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

double Scenario::driven_work() const {
  return std::numeric_limits<double>::quiet_NaN();
}

double ScenarioReport::cell_width() const {
  return std::numeric_limits<double>::quiet_NaN();
}

const std::vector<ScenarioType>& scenario_types() {
  return registry();
}

void register_scenario(ScenarioType type) {
  if (type.name.empty() || !type.make)
    throw RuntimeError("register_scenario: a scenario type needs a name and a factory");
  for (const ScenarioType& t : registry())
    if (t.name == type.name)
      throw RuntimeError(fmt::format("register_scenario: scenario.type \"{}\" is registered already", type.name));
  std::vector<ScenarioType> with = registry();
  with.push_back(type);
  std::shared_ptr<const config::Registry> keys;
  try {
    keys = std::make_shared<const config::Registry>(make_config_registry(with));
  } catch (const RuntimeError& e) {
    throw RuntimeError(fmt::format("register_scenario: scenario.type \"{}\": {}", type.name, e.what()));
  }
  const std::lock_guard<std::mutex> lock(config_mutex());
  registry().push_back(std::move(type));
  config_cache() = std::move(keys);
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
