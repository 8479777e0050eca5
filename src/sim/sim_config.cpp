#include "sim/sim_config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <numbers>
#include <string_view>
#include <tuple>
#include <utility>

#include "contact/laws/capillary.hpp"
#include "core/error.hpp"
#include "core/units.hpp"
#include "io/files.hpp"
#include "io/h5md.hpp"
#include "scenario/scenario.hpp"
#include "scenario/shear_cell.hpp"

namespace wetdem {

double SimConfig::paper_period() {
  return wetdem::paper_period();
}

namespace {

/// The model of a choice key (its string is one of the registry's choices, checked before).
template <class E>
E model_of(const config::Tree& t, const char* key, std::initializer_list<std::pair<std::string_view, E>> models) {
  const std::string v = t.get_string(key);
  std::string names;
  for (const auto& [name, e] : models) {
    if (v == name) return e;
    names += fmt::format("{}\"{}\"", names.empty() ? "" : ", ", name);
  }
  throw InputError(fmt::format("{} ({}) = \"{}\" is not allowed; allowed: {}", key, t.origin(key), v, names));
}

/// The contact laws (SimConfig::law): their parameters in simulation units and their
/// models, the only place where the models' config strings are read.
void resolve_laws(const config::Tree& t, SimConfig& c) {
  using laws::NormalModel;
  using laws::SlipRule;
  contact::PairLaws& law = c.law;
  law.normal.kn = units::kn_sim();
  law.normal.eta_n = units::eta_n_from_restitution(c.restitution);
  law.normal.model = model_of<NormalModel>(t, "material.normal_law", {{"linear", NormalModel::linear}});
  law.tangential.kt = c.kt_over_kn * law.normal.kn;
  law.tangential.eta_t = c.eta_t_over_eta_n * law.normal.eta_n;
  law.tangential.mu = c.mu;
  law.tangential.rule = model_of<SlipRule>(
      t, "material.slip_rule",
      {{"scaled", SlipRule::scaled}, {"luding", SlipRule::luding}, {"untruncated", SlipRule::untruncated}});
  law.friction_net = model_of<bool>(t, "material.friction_normal", {{"contact", false}, {"net", true}});
  law.wet = c.capillary;
  law.dt = c.dt;
  capillary::Params& b = law.bridge;
  b.theta = c.contact_angle_deg * std::numbers::pi / 180.0;
  b.cos_theta = std::cos(b.theta);
  b.volume = c.volume;
  b.rupture = model_of<capillary::Rupture>(t, "capillary.rupture",
                                           {{"willett", capillary::Rupture::willett},
                                            {"paper_printed", capillary::Rupture::paper_printed},
                                            {"paper_corrected", capillary::Rupture::paper_corrected},
                                            {"lian", capillary::Rupture::lian}});
  b.formation = model_of<capillary::Formation>(
      t, "capillary.formation",
      {{"contact", capillary::Formation::contact}, {"distance", capillary::Formation::distance}});
}

/// Refuse (InputError) a key that only another scenario reads, set to a value other than
/// its default: it would do nothing in this run. A key at its default passes, as every key
/// of a config.toml that wetdem wrote is (it renders all of them).
void refuse_other_scenarios_keys(const config::Tree& t, const std::string& scenario) {
  // the keys each registered scenario declares are read by it alone
  for (const auto& [key, v] : t.values()) {
    for (const ScenarioType& other : scenario_types()) {
      if (other.name == scenario) continue;
      for (const config::KeyBlock& block : other.keys)
        for (const config::KeyDef& def : block.keys) {
          if (def.key != key || config::value_to_string(def.def) == config::value_to_string(v.value)) continue;
          throw InputError(
              fmt::format("{} ({}) = {}: [{}] is read only by scenario.type = \"{}\", and this run's is \"{}\": "
                          "the key would do nothing; remove it (or leave it at its default, {})",
                          key, v.origin, io::shortened(config::value_to_string(v.value)), key.substr(0, key.find('.')),
                          other.name, scenario, config::value_to_string(def.def)));
        }
    }
  }
}

}  // namespace

SimConfig resolve(const config::Tree& t) {
  SimConfig c;
  c.scenario = t.get_string("scenario.type");
  c.seed = static_cast<std::uint64_t>(t.get_int("scenario.seed"));
  c.kn_paper = t.get_real("material.kn");
  c.restitution = t.get_real("material.restitution");
  c.capillary = t.get_bool("capillary.enabled");
  if (t.is_set("material.mu")) {
    c.mu = t.get_real("material.mu");
  } else {
    c.mu = c.capillary ? 0.25 : 0.29;
    c.mu_derived = true;
  }
  c.kt_over_kn = t.get_real("material.kt_over_kn");
  c.eta_t_over_eta_n = t.get_real("material.eta_t_over_eta_n");
  c.mass_scaling = t.get_string("material.mass_scaling") == "d3" ? MassScaling::d3 : MassScaling::d2;
  c.dt = t.get_real("time.dt");
  c.t_end = t.get_real("time.t_end");
  c.gravity = t.get_bool("physics.gravity");
  c.volume = t.get_real("capillary.volume");
  c.contact_angle_deg = t.get_real("capillary.contact_angle_deg");
  c.surface_tension = t.get_real("capillary.surface_tension");
  c.wall_bridges = t.get_bool("capillary.wall_bridges");
  c.diameter_m = t.get_real("physical.diameter");
  c.density = t.get_real("physical.density");
  c.g_phys = t.get_real("physical.g");
  c.sample_every = t.get_int("analysis.sample_every");
  c.d2min_interval = t.get_real("analysis.d2min_interval");
  c.d2min_radius = t.get_real("analysis.d2min_radius");
  c.alpha_bins = t.get_int("analysis.alpha_bins");
  c.output_every = t.get_int("output.every");
  c.snapshot_every = t.get_int("output.snapshot_every");
  c.snapshot_format = t.get_string("output.snapshot_format");
  c.vtk_encoding = t.get_string("output.vtk_encoding");
  c.h5md = t.get_bool("output.h5md");
  if (c.h5md && !h5md_available())
    throw InputError(
        fmt::format("output.h5md ({}) = true is not allowed by this build: it was built without HDF5; allowed: false. "
                    "Install libhdf5-dev and rebuild (CMake finds it), or leave output.h5md at false",
                    t.origin("output.h5md")));
  c.gsd = t.get_bool("output.gsd");
  c.final_snapshot = t.get_bool("output.final_snapshot");
  c.progress = t.get_bool("output.progress");
  c.dissipation = t.get_bool("output.dissipation");
  c.profiles = t.get_bool("output.profiles");
  c.profile.bins = t.get_int("profiles.bins");
  c.profile.kernel = t.get_string("profiles.kernel") == "box" ? ProfileKernel::box : ProfileKernel::gaussian;
  c.profile.width = t.get_real("profiles.width");
  c.profile.map = t.get_bool("profiles.map");
  c.profile.map_bins_x = t.get_int("profiles.map_bins_x");
  c.profiles_alpha = t.get_bool("profiles.alpha");
  c.profiles_every = t.get_int("profiles.every");
  c.profiles_sample_every = t.get_int("profiles.sample_every");
  // the keys that add to the profiles need them on
  const std::tuple<const char*, bool, std::string> adds[] = {
      {"profiles.alpha", c.profiles_alpha, "true"},
      {"profiles.map", c.profile.map, "true"},
      {"profiles.every", c.profiles_every != 0, std::to_string(c.profiles_every)}};
  for (const auto& [key, on, value] : adds)
    if (on && !c.profiles)
      throw InputError(
          fmt::format("{} = {} ({}) needs output.profiles = true, which is false: it adds to the "
                      "profiles; set output.profiles = true, or leave {} at its default",
                      key, value, t.origin(key), key));
  c.skin = t.get_real("neighbor.skin");
  c.sort = t.get_bool("neighbor.sort");
  c.checkpoint_every = t.get_int("checkpoint.every");
  c.health_every = t.get_int("health.check_every");
  c.max_overlap = t.get_real("health.max_overlap");

  auto where = [&](const char* key) { return fmt::format("{} ({})", key, t.origin(key)); };

  // ---- bounds that involve the time step ----
  if (c.t_end / c.dt > kMaxRunSteps)
    throw InputError(
        fmt::format("{} = {} is {:.3g} time steps of time.dt = {}: allowed at most {:.0e} steps (time.t_end ≤ {:.6g})",
                    where("time.t_end"), c.t_end, c.t_end / c.dt, c.dt, kMaxRunSteps, kMaxRunSteps * c.dt));

  // ---- the scenario: its registry entry fills and checks its config (an unknown type is
  // refused, naming the registered ones) ----
  const ScenarioType* type = find_scenario_type(c.scenario);
  if (!type)
    throw InputError(fmt::format("{} = \"{}\" is not a scenario: allowed {}", where("scenario.type"), c.scenario,
                                 scenario_type_list()));
  if (type->resolve) c.scenario_config = type->resolve(t);
  c.events_derived = !t.is_set("output.events");
  c.events = c.events_derived ? type->events_by_default : t.get_bool("output.events");
  refuse_other_scenarios_keys(t, c.scenario);

  // ---- derived ----
  resolve_laws(t, c);
  c.g_sim = c.gravity ? units::g_sim(c.kn_paper) : 0.0;
  c.tau_c_s = units::tau_c_seconds(c.diameter_m, c.g_phys, c.kn_paper);
  c.mass_kg = units::mass_kg(c.diameter_m, c.density);
  c.sigma_sim = units::sigma_sim(c.surface_tension, c.diameter_m, c.density, c.g_phys, c.kn_paper);
  c.law.bridge.sigma = c.sigma_sim;
  return c;
}

config::Resolved resolved_extras(const SimConfig& c) {
  config::Resolved r;
  if (c.mu_derived)
    r.derived["material.mu"] = {
        c.mu, c.capillary ? "capillary.enabled = true -> μ_wet = 0.25" : "capillary.enabled = false -> μ_dry = 0.29"};
  if (c.events_derived)
    r.derived["output.events"] = {c.events,
                                  fmt::format("scenario.type = \"{}\" -> {}", c.scenario, c.events ? "true" : "false")};
  auto f = [](double v) { return fmt::format("{:.10g}", v); };
  r.info.push_back({"kn_sim (simulation units)", f(c.law.normal.kn)});
  r.info.push_back({"kt_sim", f(c.law.tangential.kt)});
  r.info.push_back({"eta_n (1/τc, × reduced mass)", f(c.law.normal.eta_n)});
  r.info.push_back({"eta_t", f(c.law.tangential.eta_t)});
  r.info.push_back({"collision time of two average particles (τc)", f(units::collision_time(c.restitution))});
  r.info.push_back({"tau_c (s)", f(c.tau_c_s)});
  r.info.push_back({"m_bar (kg)", f(c.mass_kg)});
  r.info.push_back({"sigma_sim (surface tension, simulation units)", f(c.sigma_sim)});
  r.info.push_back({"F_c(0) for d = 1 (simulation units)", f(capillary::force_at_contact(1.0, c.law.bridge))});
  r.info.push_back({"S_max for d = 1", f(capillary::s_max(1.0, c.law.bridge))});
  r.info.push_back(
      {"E_c(S_max) for d = 1", f(capillary::energy(capillary::s_max(1.0, c.law.bridge), 1.0, c.law.bridge))});
  r.info.push_back({"g_sim (simulation units, if gravity on)", f(units::g_sim(c.kn_paper))});
  r.info.push_back({"paper period T (τc)", f(SimConfig::paper_period())});
  return r;
}

}  // namespace wetdem
