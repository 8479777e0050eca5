#include "sim/sim_config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <numbers>
#include <string_view>
#include <utility>

#include "core/error.hpp"
#include "contact/laws/capillary.hpp"
#include "core/units.hpp"
#include "io/h5md.hpp"

namespace wetdem {

double SimConfig::paper_period() {
  // docs/model.md §6: T = 2π h_max / v_max, h_max = 23.5 tan 4°, v_max = 1e-4 π / 2
  const double hmax = 23.5 * std::tan(4.0 * std::numbers::pi / 180.0);
  const double vmax = 1e-4 * std::numbers::pi / 2.0;
  return 2.0 * std::numbers::pi * hmax / vmax;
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
      t, "capillary.formation", {{"contact", capillary::Formation::contact}, {"distance", capillary::Formation::distance}});
}

/// A run must count its steps in 64-bit integers with room to spare.
constexpr double kMaxSteps = 1e15;

/// Contradictions between the shear-cell keys (and with time.dt).
void check_shear_cell(const config::Tree& t, const SimConfig& c) {
  auto where = [&](const char* key) { return fmt::format("{} ({})", key, t.origin(key)); };
  if (c.particles.periodic_x || c.particles.periodic_y)
    throw InputError("domain.periodic_x/periodic_y are for the particles scenario; the shear cell has walls");
  if (c.particles.area > 0)
    throw InputError(fmt::format("{} = {} is for the particles scenario; the shear cell's stress area is Lx × gap",
                                 where("domain.area"), c.particles.area));
  if (c.cell.d_min > c.cell.d_max)
    throw InputError(fmt::format("shear_cell.d_min = {} is larger than shear_cell.d_max = {}: need d_min ≤ d_max", c.cell.d_min, c.cell.d_max));
  if (c.cell.wall_spacing > c.cell.wall_d)
    throw InputError(fmt::format("shear_cell.wall_spacing = {} exceeds shear_cell.wall_d = {}: the walls would have gaps; "
                                 "allowed wall_spacing ≤ wall_d", c.cell.wall_spacing, c.cell.wall_d));
  const double gs = c.cell.grid_spacing > 0 ? c.cell.grid_spacing : c.cell.d_max;
  if (gs < c.cell.d_max)
    throw InputError(fmt::format("shear_cell.grid_spacing = {} is smaller than d_max = {}: the initial grid would overlap",
                                 gs, c.cell.d_max));
  if (gs > c.cell.lx || gs > c.cell.ly)
    throw InputError(fmt::format("shear_cell.grid_spacing = {} does not fit the box {} x {}", gs, c.cell.lx, c.cell.ly));
  const double hmax = 0.5 * c.cell.lx * std::tan(c.cell.alpha_max_deg * std::numbers::pi / 180.0);
  if (hmax > 0.25 * c.cell.ly)
    throw InputError(fmt::format("protocol.alpha_max_deg = {} bends the walls by {:.3g} (half the width × tan α_m), more "
                                 "than a quarter of shear_cell.ly = {}: the walls would cross the pack; reduce alpha_max_deg",
                                 c.cell.alpha_max_deg, hmax, c.cell.ly));
  if (c.cell.servo_min_cycles > c.cell.servo_max_cycles)
    throw InputError(fmt::format("protocol.servo_min_cycles = {} > protocol.servo_max_cycles = {}: need servo_min_cycles ≤ "
                                 "servo_max_cycles", c.cell.servo_min_cycles, c.cell.servo_max_cycles));
  if (c.cell.fixed_min_cycles > c.cell.fixed_max_cycles)
    throw InputError(fmt::format("protocol.fixed_min_cycles = {} > protocol.fixed_max_cycles = {}: need fixed_min_cycles ≤ "
                                 "fixed_max_cycles", c.cell.fixed_min_cycles, c.cell.fixed_max_cycles));
  // sizes: the builder places nx × ny grid sites and rows of lx / wall_spacing wall particles
  constexpr double kMaxSites = 1e8, kMaxWall = 1e7;
  const double sites = std::floor(c.cell.lx / gs + 1e-9) * std::floor(c.cell.ly / gs + 1e-9);
  if (sites > kMaxSites)
    throw InputError(fmt::format("the shear cell {} x {} with grid spacing {} has {:.3g} grid sites: allowed at most {:.0e}; "
                                 "raise shear_cell.grid_spacing (or d_max) or shrink shear_cell.lx/ly",
                                 c.cell.lx, c.cell.ly, gs, sites, kMaxSites));
  const double wall_n = std::max(c.cell.lx, c.cell.ly + 4.0 * c.cell.wall_d) / c.cell.wall_spacing;
  if (wall_n > kMaxWall)
    throw InputError(fmt::format("{} = {} makes walls of {:.3g} particles: allowed at most {:.0e}; raise wall_spacing (≤ wall_d)",
                                 where("shear_cell.wall_spacing"), c.cell.wall_spacing, wall_n, kMaxWall));
  if (c.cell.period / c.dt > kMaxSteps)
    throw InputError(fmt::format("{} = {} is {:.3g} time steps of time.dt = {}: allowed at most {:.0e} steps per cycle",
                                 where("protocol.period"), c.cell.period, c.cell.period / c.dt, c.dt, kMaxSteps));
  if (c.cell.compress_max_time / c.dt > kMaxSteps)
    throw InputError(fmt::format("{} = {} is {:.3g} time steps of time.dt = {}: allowed at most {:.0e} steps",
                                 where("protocol.compress_max_time"), c.cell.compress_max_time, c.cell.compress_max_time / c.dt, c.dt,
                                 kMaxSteps));
  // servo walls: the damping −γ M v is integrated explicitly (unstable for γ dt > 4),
  // and a light wall pressed by its N particle contacts oscillates at sqrt(N kn / M)
  if (c.cell.wall_damping * c.dt > 2.0)
    throw InputError(fmt::format("{} = {} with time.dt = {} gives damping × dt = {:.3g}: the servo wall integration is "
                                 "unstable above 2; allowed walls.damping ≤ {:.6g}",
                                 where("walls.damping"), c.cell.wall_damping, c.dt, c.cell.wall_damping * c.dt, 2.0 / c.dt));
  if (c.cell.wall_mass > 0) {
    const double n_wall = std::floor(c.cell.lx / c.cell.wall_spacing + 0.5) + 1.0;
    const double m_min = n_wall * units::kn_sim() * c.dt * c.dt;
    if (c.cell.wall_mass < m_min)
      throw InputError(fmt::format("{} = {} is too light for time.dt = {}: a wall of {:.0f} particles, each touching the pack, "
                                   "would oscillate faster than the time step resolves; allowed walls.mass ≥ {:.4g} "
                                   "(N × kn × dt²), or 0 (the default: N = {:.0f})",
                                   where("walls.mass"), c.cell.wall_mass, c.dt, n_wall, m_min, n_wall));
  }
  if (c.cell.period < 100.0 * c.dt)
    throw InputError(fmt::format("protocol.period = {} is shorter than 100 time steps (time.dt = {}): allowed period ≥ {}",
                                 c.cell.period, c.dt, 100.0 * c.dt));
  const double steps_per_cycle = std::llround(c.cell.period / c.dt);
  if (c.d2min_interval * steps_per_cycle < 1.0)
    throw InputError(fmt::format("analysis.d2min_interval = {} of a period is shorter than one time step", c.d2min_interval));
  if (static_cast<double>(c.sample_every) > steps_per_cycle)
    throw InputError(fmt::format("{} = {} steps is longer than a shear cycle ({} steps = protocol.period / time.dt): the "
                                 "cycle means would have no samples; allowed analysis.sample_every ≤ {}",
                                 where("analysis.sample_every"), c.sample_every, steps_per_cycle, steps_per_cycle));
}

/// Contradictions between the Lees–Edwards keys (and with time.dt).
void check_lees_edwards(const config::Tree& t, const SimConfig& c) {
  auto where = [&](const char* key) { return fmt::format("{} ({})", key, t.origin(key)); };
  const LeesEdwardsConfig& e = c.lees_edwards;
  if (c.particles.periodic_x || c.particles.periodic_y)
    throw InputError("domain.periodic_x/periodic_y are for the particles scenario; the Lees–Edwards box is periodic by construction");
  if (c.gravity)
    throw InputError(fmt::format("{} = true is not allowed with scenario.type = \"lees_edwards\" (a box periodic in y has no "
                                 "floor); allowed: false", where("physics.gravity")));
  if (e.d_min > e.d_max)
    throw InputError(fmt::format("lees_edwards.d_min = {} is larger than lees_edwards.d_max = {}: need d_min ≤ d_max", e.d_min, e.d_max));
  if (!e.oscillatory && e.shear_rate == 0.0)
    throw InputError(fmt::format("{} = 0 with lees_edwards.mode = \"steady\": allowed a non-zero rate in [-10, 10]",
                                 where("lees_edwards.shear_rate")));
  const double spc = e.oscillatory ? e.period / c.dt : e.window / (std::fabs(e.shear_rate) * c.dt);
  if (spc < 100.0)
    throw InputError(fmt::format("a cycle of the Lees–Edwards shear is {:.3g} time steps ({}): allowed at least 100; "
                                 "raise lees_edwards.{} or lower time.dt", spc,
                                 e.oscillatory ? "period / time.dt" : "window / (|shear_rate| time.dt)",
                                 e.oscillatory ? "period" : "window (or lower |shear_rate|)"));
  if (spc > kMaxSteps)
    throw InputError(fmt::format("a cycle of the Lees–Edwards shear is {:.3g} time steps: allowed at most {:.0e}", spc, kMaxSteps));
  if (static_cast<double>(c.sample_every) > spc)
    throw InputError(fmt::format("{} = {} steps is longer than a cycle of the shear ({:.0f} steps): allowed "
                                 "analysis.sample_every ≤ {:.0f}", where("analysis.sample_every"), c.sample_every, spc, spc));
  if (c.d2min_interval * spc < 1.0)
    throw InputError(fmt::format("analysis.d2min_interval = {} of a cycle is shorter than one time step", c.d2min_interval));
}

/// The [lees_edwards] keys.
LeesEdwardsConfig resolve_lees_edwards(const config::Tree& t) {
  LeesEdwardsConfig le;
  le.n_particles = t.get_int("lees_edwards.n_particles");
  le.d_min = t.get_real("lees_edwards.d_min");
  le.d_max = t.get_real("lees_edwards.d_max");
  le.phi_init = t.get_real("lees_edwards.phi_init");
  le.aspect = t.get_real("lees_edwards.aspect");
  le.oscillatory = t.get_string("lees_edwards.mode") == "oscillatory";
  le.shear_rate = t.get_real("lees_edwards.shear_rate");
  le.amplitude = t.get_real("lees_edwards.amplitude");
  le.period = t.get_real("lees_edwards.period");
  le.window = t.get_real("lees_edwards.window");
  le.constant_stress = t.get_string("lees_edwards.normal") == "stress";
  le.p_target = t.get_real("lees_edwards.p_target");
  le.servo_damping = t.get_real("lees_edwards.servo_damping");
  le.compress_max_time = t.get_real("lees_edwards.compress_max_time");
  le.compress_ke_tol = t.get_real("lees_edwards.compress_ke_tol");
  le.compress_p_tol = t.get_real("lees_edwards.compress_p_tol");
  le.compress_hold_time = t.get_real("lees_edwards.compress_hold_time");
  le.settle_cycles = t.get_int("lees_edwards.settle_cycles");
  le.measure_cycles = t.get_int("lees_edwards.measure_cycles");
  return le;
}

}  // namespace

SimConfig resolve(const config::Tree& t) {
  SimConfig c;
  c.scenario = t.get_string("scenario.type");
  c.seed = static_cast<std::uint64_t>(t.get_int("scenario.seed"));
  c.particles.file = t.get_string("particles.file");
  if (!c.particles.file.empty() && c.particles.file[0] != '/' && t.base_dir != ".")
    c.particles.file = t.base_dir + "/" + c.particles.file;
  c.particles.periodic_x = t.get_bool("domain.periodic_x");
  c.particles.periodic_y = t.get_bool("domain.periodic_y");
  c.particles.xlo = t.get_real("domain.xlo");
  c.particles.xhi = t.get_real("domain.xhi");
  c.particles.ylo = t.get_real("domain.ylo");
  c.particles.yhi = t.get_real("domain.yhi");
  c.particles.area = t.get_real("domain.area");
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
  c.lees_edwards = resolve_lees_edwards(t);
  c.cell.lx = t.get_real("shear_cell.lx");
  c.cell.ly = t.get_real("shear_cell.ly");
  c.cell.d_min = t.get_real("shear_cell.d_min");
  c.cell.d_max = t.get_real("shear_cell.d_max");
  c.cell.wall_d = t.get_real("shear_cell.wall_d");
  c.cell.wall_spacing = t.get_real("shear_cell.wall_spacing");
  c.cell.grid_spacing = t.get_real("shear_cell.grid_spacing");
  c.cell.init_speed = t.get_real("shear_cell.init_speed");
  c.cell.n_particles = t.get_int("shear_cell.n_particles");
  c.cell.packing = t.get_string("shear_cell.packing");
  if (!c.cell.packing.empty() && c.cell.packing[0] != '/' && t.base_dir != ".")
    c.cell.packing = t.base_dir + "/" + c.cell.packing;
  c.cell.packing_max_overlap = t.get_real("health.max_overlap");
  c.cell.wall_mass = t.get_real("walls.mass");
  c.cell.wall_damping = t.get_real("walls.damping");
  c.cell.p_init = t.get_real("protocol.p_init");
  c.cell.period = t.get_real("protocol.period");
  c.cell.alpha_max_deg = t.get_real("protocol.alpha_max_deg");
  c.cell.first_down = t.get_string("protocol.first_direction") == "down";
  c.cell.compress_max_time = t.get_real("protocol.compress_max_time");
  c.cell.compress_ke_tol = t.get_real("protocol.compress_ke_tol");
  c.cell.compress_v_tol = t.get_real("protocol.compress_v_tol");
  c.cell.compress_p_tol = t.get_real("protocol.compress_p_tol");
  c.cell.compress_hold_time = t.get_real("protocol.compress_hold_time");
  c.cell.servo_min_cycles = t.get_int("protocol.servo_min_cycles");
  c.cell.servo_max_cycles = t.get_int("protocol.servo_max_cycles");
  c.cell.servo_tol = t.get_real("protocol.servo_tol");
  c.cell.fixed_min_cycles = t.get_int("protocol.fixed_min_cycles");
  c.cell.fixed_max_cycles = t.get_int("protocol.fixed_max_cycles");
  c.cell.fixed_tol = t.get_real("protocol.fixed_tol");
  c.cell.measure_cycles = t.get_int("protocol.measure_cycles");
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
    throw InputError(fmt::format("output.h5md ({}) = true is not allowed by this build: it was built without HDF5; allowed: false. "
                                 "Install libhdf5-dev and rebuild (CMake finds it), or leave output.h5md at false",
                                 t.origin("output.h5md")));
  c.final_snapshot = t.get_bool("output.final_snapshot");
  c.progress = t.get_bool("output.progress");
  c.skin = t.get_real("neighbor.skin");
  c.sort = t.get_bool("neighbor.sort");
  c.checkpoint_every = t.get_int("checkpoint.every");
  c.health_every = t.get_int("health.check_every");
  c.max_overlap = t.get_real("health.max_overlap");

  auto where = [&](const char* key) { return fmt::format("{} ({})", key, t.origin(key)); };

  // ---- bounds that involve the time step ----
  if (c.t_end / c.dt > kMaxSteps)
    throw InputError(fmt::format("{} = {} is {:.3g} time steps of time.dt = {}: allowed at most {:.0e} steps (time.t_end ≤ {:.6g})",
                                 where("time.t_end"), c.t_end, c.t_end / c.dt, c.dt, kMaxSteps, kMaxSteps * c.dt));

  // ---- contradictions between keys ----
  if (c.scenario == "particles") {
    if (c.particles.file.empty())
      throw InputError("scenario.type = \"particles\" needs particles.file (a CSV with columns x,y,vx,vy,omega,d,group)");
    if (!(c.t_end > 0.0))
      throw InputError(fmt::format("scenario.type = \"particles\" needs time.t_end > 0 (got {})", c.t_end));
    if (c.particles.periodic_x && !(c.particles.xhi > c.particles.xlo))
      throw InputError(fmt::format("domain.periodic_x needs domain.xhi > domain.xlo (got xlo = {}, xhi = {})", c.particles.xlo, c.particles.xhi));
    if (c.particles.periodic_y && !(c.particles.yhi > c.particles.ylo))
      throw InputError(fmt::format("domain.periodic_y needs domain.yhi > domain.ylo (got ylo = {}, yhi = {})", c.particles.ylo, c.particles.yhi));
    if (c.particles.area > 0 && c.particles.periodic_x && c.particles.periodic_y)
      throw InputError(fmt::format("{} = {}: a box periodic in x and y takes the stress tensor's area from the box, "
                                   "(xhi − xlo)(yhi − ylo) = {}; domain.area is for open or half-periodic boxes: remove it",
                                   where("domain.area"), c.particles.area,
                                   (c.particles.xhi - c.particles.xlo) * (c.particles.yhi - c.particles.ylo)));
    if (!t.get_string("shear_cell.packing").empty())
      throw InputError("shear_cell.packing is for scenario.type = \"shear_cell\"; the particles scenario reads particles.file");
  } else if (c.scenario == "lees_edwards") {
    check_lees_edwards(t, c);
  } else {
    check_shear_cell(t, c);
  }

  // ---- derived ----
  resolve_laws(t, c);
  c.g_sim = c.gravity ? units::g_sim(c.kn_paper) : 0.0;
  c.tau_c_s = units::tau_c_seconds(c.diameter_m, c.g_phys, c.kn_paper);
  c.mass_kg = units::mass_kg(c.diameter_m, c.density);
  c.sigma_sim = units::sigma_sim(c.surface_tension, c.diameter_m, c.density, c.g_phys, c.kn_paper);
  c.law.bridge.sigma = c.sigma_sim;
  c.cell.alpha_max = c.cell.alpha_max_deg * std::numbers::pi / 180.0;
  return c;
}

config::Resolved resolved_extras(const SimConfig& c) {
  config::Resolved r;
  if (c.mu_derived)
    r.derived["material.mu"] = {c.mu, c.capillary ? "capillary.enabled = true -> μ_wet = 0.25" : "capillary.enabled = false -> μ_dry = 0.29"};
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
  r.info.push_back({"E_c(S_max) for d = 1", f(capillary::energy(capillary::s_max(1.0, c.law.bridge), 1.0, c.law.bridge))});
  r.info.push_back({"g_sim (simulation units, if gravity on)", f(units::g_sim(c.kn_paper))});
  r.info.push_back({"paper period T (τc)", f(SimConfig::paper_period())});
  return r;
}

}  // namespace wetdem
