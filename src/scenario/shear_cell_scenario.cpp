#include "scenario/shear_cell_scenario.hpp"
#include "scenario/packing_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

#include "core/error.hpp"
#include "core/units.hpp"
#include "diag/energy.hpp"
#include "io/files.hpp"
#include "io/particle_csv.hpp"

namespace wetdem {

std::vector<ParticleSpec> ShearCellScenario::build(Rng& rng) {
  if (packing_given_) {
    std::vector<ParticleSpec> specs = build_shear_cell(cfg_, ctx_.mass_scaling, rng, geo_, &packing_);
    packing_.clear();
    packing_.shrink_to_fit();
    return specs;
  }
  if (cfg_.packing.empty()) return build_shear_cell(cfg_, ctx_.mass_scaling, rng, geo_);
  io::check_input_file(cfg_.packing, "shear_cell.packing", "a CSV file");
  if (std::filesystem::is_directory(cfg_.packing))
    throw InputError(fmt::format("shear_cell.packing '{}' is a directory, not a CSV file", cfg_.packing));
  if (!std::filesystem::exists(cfg_.packing))
    throw InputError(fmt::format("shear_cell.packing '{}' does not exist", cfg_.packing));
  const std::vector<ParticleSpec> pack = io::read_particles_csv(cfg_.packing);
  check_packing(pack, cfg_, cfg_.packing_max_overlap, cfg_.packing);
  check_pack_crowding(pack, cfg_.packing_max_overlap, fmt::format("shear_cell.packing '{}'", cfg_.packing));
  return build_shear_cell(cfg_, ctx_.mass_scaling, rng, geo_, &pack);
}

void ShearCellScenario::attach(const Particles& p) {
  proto_.init(cfg_, ctx_.dt, ctx_.gravity, geo_, p);
}

std::int64_t ShearCellScenario::end_step() const {
  // the protocol decides; time.t_end > 0 is a hard limit
  return ctx_.t_end > 0 ? std::llround(ctx_.t_end / ctx_.dt) : -1;
}

void ShearCellScenario::protocol(Particles& p, Domain& dom, std::int64_t step) {
  (void)dom;
  proto_.move_walls(p, step);
}

double ShearCellScenario::ledger(Particles& p, const Domain& dom, const StepTotals& t, bool initial) {
  (void)dom, (void)t;
  if (initial) proto_.set_previous_positions(p);
  return proto_.after_force(p, initial);
}

double ShearCellScenario::fill_sample(Sample& s, const Domain& dom) const {
  (void)dom;
  s.p1 = proto_.wall(WallId::top).pressure;
  s.p2 = proto_.wall(WallId::bottom).pressure;
  s.p_cf = 0.5 * (s.p1 + s.p2);
  s.gap = proto_.gap();
  return proto_.area();
}

bool ShearCellScenario::on_sample(const Particles& p, std::int64_t step, double dt_since_last) {
  if (proto_.phase() != Phase::compress) return false;
  const double ke = kinetic_energy(p) / static_cast<double>(std::max<std::size_t>(1, p.n_system));
  return proto_.compress_sample(step, ke, dt_since_last);
}

bool ShearCellScenario::on_cycle_end(std::int64_t step, const CycleRow& row) {
  return proto_.cycle_end(step, row.gap, row.p_stress);
}

std::string ShearCellScenario::check_health(const Particles& p, std::int64_t step, double t) const {
  // a system particle outside the walls (their current shape) by more than a wall
  // diameter has escaped the cell
  const double hl = 0.5 * geo_.lx, wd = geo_.wall_d;
  const double h = 0.5 * geo_.lx * std::tan(proto_.clock().alpha_at(step));
  for (std::size_t k = 0; k < p.n_system; ++k) {
    const double xr = 2.0 * p.x[k] / geo_.lx;
    const double shape = std::max(0.0, 1.0 - xr * xr);
    const double ybot = proto_.wall(WallId::bottom).base + h * shape, ytop = proto_.wall(WallId::top).base + h * shape;
    if (std::fabs(p.x[k]) > hl + wd || p.y[k] < ybot - wd || p.y[k] > ytop + wd)
      return fmt::format(
          "step {} (t = {:.6g}, phase {}): particle id {} left the cell at ({:.4g}, {:.4g}) "
          "(limits: bottom y = {:.4g}, top y = {:.4g} at that x, sides x = ±{:.4g}); the "
          "confinement is too weak or the time step too large: raise protocol.p_init "
          "or lower time.dt",
          step, t, phase_name(proto_.phase()), p.id[k], p.x[k], p.y[k], ybot - wd, ytop + wd, hl + wd);
  }
  return {};
}

std::int64_t ShearCellScenario::cycles_left() const {
  std::int64_t left = cfg_.measure_cycles;
  switch (proto_.phase()) {
    case Phase::compress:
      return -1;
    case Phase::shear_servo:
      return left + cfg_.servo_max_cycles + cfg_.fixed_max_cycles;
    case Phase::shear_fixed:
      return left + cfg_.fixed_max_cycles;
    default:
      return left;
  }
}

namespace {
bool shortened(const ShearCellConfig& c) {
  return std::fabs(c.period - paper_period()) > 1e-6 * paper_period() || c.measure_cycles < 15;
}
}  // namespace

std::string ShearCellScenario::shortened_note() const {
  if (!shortened(cfg_)) return {};
  return fmt::format(
      "protocol.period = {} (paper {:.6g}), protocol.measure_cycles = {} (paper 15): "
      "a shortened protocol; see examples/paper_wet.toml for the paper's",
      cfg_.period, paper_period(), cfg_.measure_cycles);
}

std::string ShearCellScenario::shortened_banner() const {
  if (!shortened(cfg_)) return {};
  return fmt::format(
      "NOTE: shortened protocol (period T = {:g} vs the paper's {:.6g}; {} measure cycles vs 15). "
      "examples/paper_wet.toml runs the paper's protocol.",
      cfg_.period, paper_period(), cfg_.measure_cycles);
}

std::optional<std::string> ShearCellScenario::restart_as_new_run(const Particles& p) {
  // the walls must be flat (compressing, or at a cycle boundary, α = 0): the new protocol
  // starts by compressing with flat walls at the baselines they have now
  for (const WallId id : {WallId::bottom, WallId::top}) {
    const WallState& w = proto_.wall(id);
    for (std::int32_t k = w.begin; k < w.end; ++k)
      if (std::fabs(p.y[static_cast<std::size_t>(k)] - w.base) > 1e-12 * std::max(1.0, std::fabs(w.base)))
        return fmt::format(
            "the {} wall of the source run is sheared at its last checkpoint (step within a cycle, α ≠ 0): a new "
            "run starts with flat walls; take a source stopped at a cycle boundary (a finished run, or one "
            "stopped while compressing)",
            wall_name(id));
  }
  const double bot = proto_.wall(WallId::bottom).base, top = proto_.wall(WallId::top).base;
  proto_.init(cfg_, ctx_.dt, ctx_.gravity, geo_, p);
  proto_.wall(WallId::bottom).base = bot;
  proto_.wall(WallId::top).base = top;
  return std::string();
}

const ShearCellScenario& as_shear_cell(const Scenario& s) {
  const auto* c = dynamic_cast<const ShearCellScenario*>(&s);
  if (!c) throw RuntimeError(fmt::format("this run's scenario is \"{}\", not a shear cell", s.type()));
  return *c;
}

ShearCellScenario& as_shear_cell(Scenario& s) {
  return const_cast<ShearCellScenario&>(as_shear_cell(static_cast<const Scenario&>(s)));
}

double paper_period() {
  // docs/model.md §6: T = 2π h_max / v_max, h_max = 23.5 tan 4°, v_max = 1e-4 π / 2
  const double hmax = 23.5 * std::tan(4.0 * std::numbers::pi / 180.0);
  const double vmax = 1e-4 * std::numbers::pi / 2.0;
  return 2.0 * std::numbers::pi * hmax / vmax;
}

namespace {

/// Contradictions between the shear-cell keys (and with time.dt, analysis.*).
void check_shear_cell(const config::Tree& t, const ShearCellConfig& cell) {
  auto where = [&](const char* key) { return fmt::format("{} ({})", key, t.origin(key)); };
  const double dt = t.get_real("time.dt"), d2min_interval = t.get_real("analysis.d2min_interval");
  const std::int64_t sample_every = t.get_int("analysis.sample_every");
  if (t.get_bool("domain.periodic_x") || t.get_bool("domain.periodic_y"))
    throw InputError("domain.periodic_x/periodic_y are for the particles scenario; the shear cell has walls");
  if (t.get_real("domain.area") > 0)
    throw InputError(fmt::format("{} = {} is for the particles scenario; the shear cell's stress area is Lx × gap",
                                 where("domain.area"), t.get_real("domain.area")));
  if (cell.d_min > cell.d_max)
    throw InputError(fmt::format("shear_cell.d_min = {} is larger than shear_cell.d_max = {}: need d_min ≤ d_max",
                                 cell.d_min, cell.d_max));
  if (cell.wall_spacing > cell.wall_d)
    throw InputError(
        fmt::format("shear_cell.wall_spacing = {} exceeds shear_cell.wall_d = {}: the walls would have gaps; "
                    "allowed wall_spacing ≤ wall_d",
                    cell.wall_spacing, cell.wall_d));
  const double gs = cell.grid_spacing > 0 ? cell.grid_spacing : cell.d_max;
  if (gs < cell.d_max)
    throw InputError(fmt::format(
        "shear_cell.grid_spacing = {} is smaller than d_max = {}: the initial grid would overlap", gs, cell.d_max));
  if (gs > cell.lx || gs > cell.ly)
    throw InputError(fmt::format("shear_cell.grid_spacing = {} does not fit the box {} x {}", gs, cell.lx, cell.ly));
  const double hmax = 0.5 * cell.lx * std::tan(cell.alpha_max_deg * std::numbers::pi / 180.0);
  if (hmax > 0.25 * cell.ly)
    throw InputError(
        fmt::format("protocol.alpha_max_deg = {} bends the walls by {:.3g} (half the width × tan α_m), more "
                    "than a quarter of shear_cell.ly = {}: the walls would cross the pack; reduce alpha_max_deg",
                    cell.alpha_max_deg, hmax, cell.ly));
  if (cell.servo_min_cycles > cell.servo_max_cycles)
    throw InputError(
        fmt::format("protocol.servo_min_cycles = {} > protocol.servo_max_cycles = {}: need servo_min_cycles ≤ "
                    "servo_max_cycles",
                    cell.servo_min_cycles, cell.servo_max_cycles));
  if (cell.fixed_min_cycles > cell.fixed_max_cycles)
    throw InputError(
        fmt::format("protocol.fixed_min_cycles = {} > protocol.fixed_max_cycles = {}: need fixed_min_cycles ≤ "
                    "fixed_max_cycles",
                    cell.fixed_min_cycles, cell.fixed_max_cycles));
  // sizes: the builder places nx × ny grid sites and rows of lx / wall_spacing wall particles
  constexpr double kMaxSites = 1e8, kMaxWall = 1e7;
  const double sites = std::floor(cell.lx / gs + 1e-9) * std::floor(cell.ly / gs + 1e-9);
  if (sites > kMaxSites)
    throw InputError(
        fmt::format("the shear cell {} x {} with grid spacing {} has {:.3g} grid sites: allowed at most {:.0e}; "
                    "raise shear_cell.grid_spacing (or d_max) or shrink shear_cell.lx/ly",
                    cell.lx, cell.ly, gs, sites, kMaxSites));
  const double wall_n = std::max(cell.lx, cell.ly + 4.0 * cell.wall_d) / cell.wall_spacing;
  if (wall_n > kMaxWall)
    throw InputError(
        fmt::format("{} = {} makes walls of {:.3g} particles: allowed at most {:.0e}; raise wall_spacing (≤ wall_d)",
                    where("shear_cell.wall_spacing"), cell.wall_spacing, wall_n, kMaxWall));
  if (cell.period / dt > kMaxRunSteps)
    throw InputError(fmt::format("{} = {} is {:.3g} time steps of time.dt = {}: allowed at most {:.0e} steps per cycle",
                                 where("protocol.period"), cell.period, cell.period / dt, dt, kMaxRunSteps));
  if (cell.compress_max_time / dt > kMaxRunSteps)
    throw InputError(fmt::format("{} = {} is {:.3g} time steps of time.dt = {}: allowed at most {:.0e} steps",
                                 where("protocol.compress_max_time"), cell.compress_max_time,
                                 cell.compress_max_time / dt, dt, kMaxRunSteps));
  // servo walls: the damping −γ M v is integrated explicitly (unstable for γ dt > 4),
  // and a light wall pressed by its N particle contacts oscillates at sqrt(N kn / M)
  if (cell.wall_damping * dt > 2.0)
    throw InputError(
        fmt::format("{} = {} with time.dt = {} gives damping × dt = {:.3g}: the servo wall integration is "
                    "unstable above 2; allowed walls.damping ≤ {:.6g}",
                    where("walls.damping"), cell.wall_damping, dt, cell.wall_damping * dt, 2.0 / dt));
  if (cell.wall_mass > 0) {
    const double n_wall = std::floor(cell.lx / cell.wall_spacing + 0.5) + 1.0;
    const double m_min = n_wall * units::kn_sim() * dt * dt;
    if (cell.wall_mass < m_min)
      throw InputError(
          fmt::format("{} = {} is too light for time.dt = {}: a wall of {:.0f} particles, each touching the pack, "
                      "would oscillate faster than the time step resolves; allowed walls.mass ≥ {:.4g} "
                      "(N × kn × dt²), or 0 (the default: N = {:.0f})",
                      where("walls.mass"), cell.wall_mass, dt, n_wall, m_min, n_wall));
  }
  if (cell.period < 100.0 * dt)
    throw InputError(
        fmt::format("protocol.period = {} is shorter than 100 time steps (time.dt = {}): allowed period ≥ {}",
                    cell.period, dt, 100.0 * dt));
  const double steps_per_cycle = std::llround(cell.period / dt);
  if (d2min_interval * steps_per_cycle < 1.0)
    throw InputError(
        fmt::format("analysis.d2min_interval = {} of a period is shorter than one time step", d2min_interval));
  if (static_cast<double>(sample_every) > steps_per_cycle)
    throw InputError(
        fmt::format("{} = {} steps is longer than a shear cycle ({} steps = protocol.period / time.dt): the "
                    "cycle means would have no samples; allowed analysis.sample_every ≤ {}",
                    where("analysis.sample_every"), sample_every, steps_per_cycle, steps_per_cycle));
}

/// The [shear_cell] keys, and the [walls] and [protocol] keys: two blocks, before
/// [analysis] (the Lees–Edwards box puts its section between them).
std::vector<config::KeyBlock> shear_cell_keys() {
  using namespace config::key;
  std::vector<config::KeyDef> r;
  // [shear_cell]
  r.push_back(real("shear_cell.lx", 47.0, 4.0, 1e6, false, false, "d̄", "initial box width between the side walls"));
  r.push_back(
      real("shear_cell.ly", 17.0, 3.0, 1e6, false, false, "d̄", "initial box height between the top and bottom walls"));
  r.push_back(real("shear_cell.d_min", 0.8, 0.0, 10.0, true, false, "d̄", "smallest system particle diameter"));
  r.push_back(real("shear_cell.d_max", 1.2, 0.0, 10.0, true, false, "d̄", "largest system particle diameter"));
  r.push_back(real("shear_cell.wall_d", 1.0, 0.0, 10.0, true, false, "d̄", "diameter of the wall particles"));
  r.push_back(real("shear_cell.wall_spacing", 1.0, 0.0, 10.0, true, false, "d̄",
                   "centre distance of neighbouring wall particles (≤ wall_d: no gaps)"));
  r.push_back(real("shear_cell.grid_spacing", 0.0, 0.0, 10.0, false, false, "d̄", "initial grid spacing (0 = d_max)"));
  r.push_back(real("shear_cell.init_speed", 0.1, 0.0, 10.0, false, false, "d̄/τc",
                   "initial velocity components uniform in ±init_speed"));
  r.push_back(integer("shear_cell.n_particles", 0, 0, 1e9, "", "number of system particles (0 = fill the grid)"));
  r.push_back(string("shear_cell.packing", "", {},
                     "CSV of the system particles (columns x,y,vx,vy,omega,d,group as particles.file, every row "
                     "group = system; relative to the config file) placed inside the cell instead of the generated "
                     "grid; the walls are still built from lx, ly, wall_d, wall_spacing (empty = generate the pack)"));
  std::vector<config::KeyDef> w;
  // [walls]
  w.push_back(real("walls.mass", 0.0, 0.0, 1e12, false, false, "m̄",
                   "mass of a servo-driven wall (0 = number of its particles)"));
  w.push_back(real("walls.damping", 1.0, 0.0, 1e6, false, false, "1/τc",
                   "servo wall damping rate: force −damping·mass·velocity"));
  // [protocol]
  w.push_back(real("protocol.p_init", 0.2, 0.0, 10.0, true, false, "m̄/τc² (force per unit wall length)",
                   "confining pressure P_init (force per unit wall length)"));
  w.push_back(real("protocol.period", 2000.0, 0.0, inf, true, false, "τc",
                   "shear period T (paper: 6.573e4; the default is shortened for a one-minute run)"));
  w.push_back(real("protocol.alpha_max_deg", 4.0, 0.0, 30.0, true, true, "degree", "largest shear angle α_m"));
  w.push_back(string("protocol.first_direction", "up", {"up", "down"},
                     "direction of the first quarter cycle: up (α rises to +α_m first, the paper) or down"));
  w.push_back(real("protocol.compress_max_time", 5000.0, 0.0, inf, true, false, "τc",
                   "compression stops here even if not at rest"));
  w.push_back(real("protocol.compress_ke_tol", 1e-8, 0.0, inf, true, false, "m̄d̄²/τc² per particle",
                   "at rest when the kinetic energy per system particle is below this"));
  w.push_back(
      real("protocol.compress_v_tol", 1e-4, 0.0, inf, true, false, "d̄/τc", "... and both wall speeds are below this"));
  w.push_back(real("protocol.compress_p_tol", 0.01, 0.0, 1.0, true, false, "",
                   "... and both wall pressures are within this fraction of P_init"));
  w.push_back(
      real("protocol.compress_hold_time", 20.0, 0.0, inf, false, false, "τc", "... continuously for this long"));
  w.push_back(integer("protocol.servo_min_cycles", 1, 0, 1e6, "cycles",
                      "phase A (top wall under P_init): at least this many cycles"));
  w.push_back(integer("protocol.servo_max_cycles", 2, 0, 1e6, "cycles", "phase A: at most this many cycles"));
  w.push_back(real("protocol.servo_tol", 2e-3, 0.0, 1.0, true, false, "",
                   "phase A ends when the cycle-mean gap changes by less than this fraction"));
  w.push_back(integer("protocol.fixed_min_cycles", 1, 0, 1e6, "cycles",
                      "phase B (both baselines fixed): at least this many cycles"));
  w.push_back(integer("protocol.fixed_max_cycles", 2, 0, 1e6, "cycles", "phase B: at most this many cycles"));
  w.push_back(real("protocol.fixed_tol", 0.02, 0.0, 1.0, true, false, "",
                   "phase B ends when the cycle-mean stress-tensor pressure changes by less than this fraction"));
  w.push_back(
      integer("protocol.measure_cycles", 3, 1, 1e6, "cycles", "cycles averaged for the statistics (paper: 15)"));
  return {{"analysis", std::move(r)}, {"analysis", std::move(w)}};
}

/// The [shear_cell], [walls] and [protocol] keys.
ShearCellConfig resolve_shear_cell(const config::Tree& t) {
  ShearCellConfig c;
  c.lx = t.get_real("shear_cell.lx");
  c.ly = t.get_real("shear_cell.ly");
  c.d_min = t.get_real("shear_cell.d_min");
  c.d_max = t.get_real("shear_cell.d_max");
  c.wall_d = t.get_real("shear_cell.wall_d");
  c.wall_spacing = t.get_real("shear_cell.wall_spacing");
  c.grid_spacing = t.get_real("shear_cell.grid_spacing");
  c.init_speed = t.get_real("shear_cell.init_speed");
  c.n_particles = t.get_int("shear_cell.n_particles");
  c.packing = t.get_string("shear_cell.packing");
  if (!c.packing.empty() && c.packing[0] != '/' && t.base_dir != ".") c.packing = t.base_dir + "/" + c.packing;
  c.packing_max_overlap = t.get_real("health.max_overlap");
  c.wall_mass = t.get_real("walls.mass");
  c.wall_damping = t.get_real("walls.damping");
  c.p_init = t.get_real("protocol.p_init");
  c.period = t.get_real("protocol.period");
  c.alpha_max_deg = t.get_real("protocol.alpha_max_deg");
  c.first_down = t.get_string("protocol.first_direction") == "down";
  c.compress_max_time = t.get_real("protocol.compress_max_time");
  c.compress_ke_tol = t.get_real("protocol.compress_ke_tol");
  c.compress_v_tol = t.get_real("protocol.compress_v_tol");
  c.compress_p_tol = t.get_real("protocol.compress_p_tol");
  c.compress_hold_time = t.get_real("protocol.compress_hold_time");
  c.servo_min_cycles = t.get_int("protocol.servo_min_cycles");
  c.servo_max_cycles = t.get_int("protocol.servo_max_cycles");
  c.servo_tol = t.get_real("protocol.servo_tol");
  c.fixed_min_cycles = t.get_int("protocol.fixed_min_cycles");
  c.fixed_max_cycles = t.get_int("protocol.fixed_max_cycles");
  c.fixed_tol = t.get_real("protocol.fixed_tol");
  c.measure_cycles = t.get_int("protocol.measure_cycles");
  c.alpha_max = c.alpha_max_deg * std::numbers::pi / 180.0;
  check_shear_cell(t, c);
  return c;
}

}  // namespace

ScenarioType shear_cell_scenario_type() {
  ScenarioType st;
  st.name = "shear_cell";
  st.doc = "the paper's shear cell";
  st.keys = shear_cell_keys();
  st.resolve = [](const config::Tree& t) { return std::any(resolve_shear_cell(t)); };
  st.make = [](const ScenarioContext& ctx, const std::any& c) -> std::unique_ptr<Scenario> {
    return std::make_unique<ShearCellScenario>(ctx, scenario_config_as<ShearCellConfig>(c, "shear_cell"));
  };
  // the system particles of the checkpoint as the pack, whether the cell generated its own
  // (the same diameters, so the same list reach), read shear_cell.packing or started --from
  // another run (whose particles its seed does not make)
  st.with_particles = [](const ScenarioContext& ctx, const std::any& c,
                         std::vector<ParticleSpec> specs) -> std::unique_ptr<Scenario> {
    std::vector<ParticleSpec> sys;
    for (const ParticleSpec& q : specs)
      if (q.group == Group::system) sys.push_back(q);
    return std::make_unique<ShearCellScenario>(ctx, scenario_config_as<ShearCellConfig>(c, "shear_cell"),
                                               std::move(sys));
  };
  st.resume_keys = {"protocol.measure_cycles"};
  st.from_fixed_keys = {"shear_cell.lx",           "shear_cell.ly",          "shear_cell.d_min",
                        "shear_cell.d_max",        "shear_cell.wall_d",      "shear_cell.wall_spacing",
                        "shear_cell.grid_spacing", "shear_cell.n_particles", "shear_cell.packing"};
  st.events_by_default = true;  // bridge events are rare: output.events on
  return st;
}

}  // namespace wetdem
