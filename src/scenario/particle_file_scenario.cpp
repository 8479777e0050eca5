#include "scenario/particle_file_scenario.hpp"
#include "scenario/packing_check.hpp"
#include "scenario/periodic_box.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "core/error.hpp"
#include "io/particle_csv.hpp"

namespace wetdem {

std::vector<ParticleSpec> ParticleFileScenario::build(Rng& rng) {
  (void)rng;
  if (!given_) {
    std::vector<ParticleSpec> specs = io::read_particles_csv(cfg_.file);
    const bool torus = cfg_.periodic_x && cfg_.periodic_y;
    check_pack_crowding(specs, cfg_.max_overlap, fmt::format("particles.file '{}'", cfg_.file),
                        torus ? (cfg_.xhi - cfg_.xlo) * (cfg_.yhi - cfg_.ylo) : 0.0,
                        fmt::format("the periodic box, (domain.xhi − domain.xlo) × (domain.yhi − domain.ylo)"));
    return specs;
  }
  return std::move(specs_);  // built once; a copy would only weigh on clone()
}

Domain ParticleFileScenario::domain() const {
  Domain d;
  d.periodic_x = cfg_.periodic_x;
  d.periodic_y = cfg_.periodic_y;
  d.xlo = cfg_.xlo;
  d.xhi = cfg_.xhi;
  d.ylo = cfg_.ylo;
  d.yhi = cfg_.yhi;
  return d;
}

void ParticleFileScenario::attach(const Particles& p) {
  specs_.clear();
  dfx_prev_.assign(p.size() - p.n_system, 0.0);
  dfy_prev_.assign(p.size() - p.n_system, 0.0);
}

std::int64_t ParticleFileScenario::end_step() const {
  return std::llround(ctx_.t_end / ctx_.dt);
}

void ParticleFileScenario::protocol(Particles& p, Domain& dom, std::int64_t step) {
  (void)p, (void)dom, (void)step;
}

double ParticleFileScenario::ledger(Particles& p, const Domain& dom, const StepTotals& t, bool initial) {
  (void)dom, (void)t;
  // driven particles (no wall) moved by v dt during the step; their force on the system
  // is −f (trapezoid, as for the walls)
  double w = 0.0;
  const double dt = ctx_.dt;
  for (std::size_t k = p.n_system; k < p.size(); ++k) {
    const std::size_t q = k - p.n_system;
    if (!initial && p.group[k] == Group::driven && p.wall[k] < 0)
      w -= 0.5 * ((dfx_prev_[q] + p.fx[k]) * p.vx[k] + (dfy_prev_[q] + p.fy[k]) * p.vy[k]) * dt;
    dfx_prev_[q] = p.fx[k];
    dfy_prev_[q] = p.fy[k];
  }
  if (!initial) driven_work_ += w;
  return w;
}

double ParticleFileScenario::fill_sample(Sample& s, const Domain& dom) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  s.p1 = s.p2 = s.p_cf = s.gap = nan;
  if (dom.periodic_x && dom.periodic_y) return dom.lx() * dom.ly();
  return cfg_.area > 0 ? cfg_.area : nan;
}

template <class A, class S>
void ParticleFileScenario::state_fields(A& a, S& s, const ParticleFileScenario& built) {
  a.section("particles_scenario");
  a.field("driven_fx_prev", s.dfx_prev_);
  a.field("driven_fy_prev", s.dfy_prev_);
  a.field("driven_work", s.driven_work_);
  if constexpr (io::reads<A>)
    if (s.dfx_prev_.size() != built.dfx_prev_.size() || s.dfy_prev_.size() != built.dfy_prev_.size())
      a.bad("driven_fx_prev", "has another number of non-system particles than the run's config");
}

void ParticleFileScenario::save(io::FieldWriter& w) const {
  state_fields(w, *this, *this);
}

void ParticleFileScenario::load(io::FieldReader& r) {
  ParticleFileScenario s = *this;  // parse into a copy: *this changes only if all of it is good
  state_fields(r, s, *this);
  *this = std::move(s);
}

std::string ParticleFileScenario::check_initial(const Particles& p) const {
  // a periodic box must be more than twice the interaction range (largest diameter plus
  // the bridge reach), or a particle would meet a neighbour and one of its images at once
  // (or itself): minimum-image physics would be silently wrong
  if ((!cfg_.periodic_x && !cfg_.periodic_y) || p.size() == 0) return {};
  const InteractionRange range = interaction_range(p, ctx_.capillary, ctx_.bridge);
  for (const auto& [on, axis, lo, hi] :
       {std::tuple{cfg_.periodic_x, "x", cfg_.xlo, cfg_.xhi}, std::tuple{cfg_.periodic_y, "y", cfg_.ylo, cfg_.yhi}})
    if (on)
      if (const std::string why = periodic_length_too_small(hi - lo, range); !why.empty())
        return fmt::format("domain.{0}hi − domain.{0}lo = {1} is too small for this pack: {2}; enlarge the box", axis,
                           hi - lo, why);
  return {};
}

namespace {

/// The [particles] and [domain] keys, and their contradictions.
ParticleFileConfig resolve_particle_file(const config::Tree& t) {
  ParticleFileConfig c;
  auto where = [&](const char* key) { return fmt::format("{} ({})", key, t.origin(key)); };
  c.file = t.get_string("particles.file");
  if (!c.file.empty() && c.file[0] != '/' && t.base_dir != ".") c.file = t.base_dir + "/" + c.file;
  c.periodic_x = t.get_bool("domain.periodic_x");
  c.periodic_y = t.get_bool("domain.periodic_y");
  c.xlo = t.get_real("domain.xlo");
  c.xhi = t.get_real("domain.xhi");
  c.ylo = t.get_real("domain.ylo");
  c.yhi = t.get_real("domain.yhi");
  c.area = t.get_real("domain.area");
  c.max_overlap = t.get_real("health.max_overlap");
  const double t_end = t.get_real("time.t_end");
  if (c.file.empty())
    throw InputError("scenario.type = \"particles\" needs particles.file (a CSV with columns x,y,vx,vy,omega,d,group)");
  if (!(t_end > 0.0))
    throw InputError(fmt::format("scenario.type = \"particles\" needs time.t_end > 0 (got {})", t_end));
  if (c.periodic_x && !(c.xhi > c.xlo))
    throw InputError(
        fmt::format("domain.periodic_x needs domain.xhi > domain.xlo (got xlo = {}, xhi = {})", c.xlo, c.xhi));
  if (c.periodic_y && !(c.yhi > c.ylo))
    throw InputError(
        fmt::format("domain.periodic_y needs domain.yhi > domain.ylo (got ylo = {}, yhi = {})", c.ylo, c.yhi));
  if (c.area > 0 && c.periodic_x && c.periodic_y)
    throw InputError(
        fmt::format("{} = {}: a box periodic in x and y takes the stress tensor's area from the box, "
                    "(xhi − xlo)(yhi − ylo) = {}; domain.area is for open or half-periodic boxes: remove it",
                    where("domain.area"), c.area, (c.xhi - c.xlo) * (c.yhi - c.ylo)));
  if (!t.get_string("shear_cell.packing").empty())
    throw InputError(
        "shear_cell.packing is for scenario.type = \"shear_cell\"; the particles scenario reads particles.file");
  return c;
}

/// The [particles] and [domain] keys, before [material].
std::vector<config::KeyBlock> particle_file_keys() {
  using namespace config::key;
  std::vector<config::KeyDef> r;
  // [particles]
  r.push_back(
      string("particles.file", "", {},
             "CSV with columns x,y,vx,vy,omega,d,group (group: system|fixed|driven); relative to the config file"));
  // [domain]
  r.push_back(boolean("domain.periodic_x", false, "periodic in x (particles scenario only; box [xlo, xhi))"));
  r.push_back(boolean("domain.periodic_y", false, "periodic in y (particles scenario only; box [ylo, yhi))"));
  r.push_back(real("domain.xlo", 0.0, -inf, inf, false, false, "d̄", "periodic box, lower x"));
  r.push_back(real("domain.xhi", 0.0, -inf, inf, false, false, "d̄", "periodic box, upper x"));
  r.push_back(real("domain.ylo", 0.0, -inf, inf, false, false, "d̄", "periodic box, lower y"));
  r.push_back(real("domain.yhi", 0.0, -inf, inf, false, false, "d̄", "periodic box, upper y"));
  r.push_back(real("domain.area", 0.0, 0.0, 1e15, false, false, "d̄²",
                   "area A of the stress tensor (sxx, sxy, syy, p_stress) for a box that is open or periodic in one "
                   "direction only (particles scenario; 0 = none: those columns are nan); a box periodic in x and y "
                   "uses its own area (xhi − xlo)(yhi − ylo) and refuses this key"));
  return {{"material", std::move(r)}};
}

}  // namespace

ScenarioType particle_file_scenario_type() {
  ScenarioType st;
  st.name = "particles";
  st.doc = "particles read from [particles] file";
  st.keys = particle_file_keys();
  st.resolve = [](const config::Tree& t) { return std::any(resolve_particle_file(t)); };
  st.make = [](const ScenarioContext& ctx, const std::any& c) -> std::unique_ptr<Scenario> {
    return std::make_unique<ParticleFileScenario>(ctx, scenario_config_as<ParticleFileConfig>(c, "particles"));
  };
  // a resume or --from takes the particles from the checkpoint: the file is not read again
  st.with_particles = [](const ScenarioContext& ctx, const std::any& c,
                         std::vector<ParticleSpec> specs) -> std::unique_ptr<Scenario> {
    return std::make_unique<ParticleFileScenario>(ctx, scenario_config_as<ParticleFileConfig>(c, "particles"),
                                                  std::move(specs));
  };
  st.from_fixed_keys = {"particles.file", "domain.periodic_x", "domain.periodic_y", "domain.xlo",
                        "domain.xhi",     "domain.ylo",        "domain.yhi"};
  return st;
}

}  // namespace wetdem
