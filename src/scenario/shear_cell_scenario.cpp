#include "scenario/shear_cell_scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "core/error.hpp"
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
  return build_shear_cell(cfg_, ctx_.mass_scaling, rng, geo_, &pack);
}

void ShearCellScenario::attach(const Particles& p) { proto_.init(cfg_, ctx_.dt, ctx_.gravity, geo_, p); }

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
      return fmt::format("step {} (t = {:.6g}, phase {}): particle id {} left the cell at ({:.4g}, {:.4g}) "
                         "(limits: bottom y = {:.4g}, top y = {:.4g} at that x, sides x = ±{:.4g}); the "
                         "confinement is too weak or the time step too large: raise protocol.p_init "
                         "or lower time.dt",
                         step, t, phase_name(proto_.phase()), p.id[k], p.x[k], p.y[k], ybot - wd, ytop + wd, hl + wd);
  }
  return {};
}

std::string ShearCellScenario::restart_as_new_run(const Particles& p) {
  // the walls must be flat (compressing, or at a cycle boundary, α = 0): the new protocol
  // starts by compressing with flat walls at the baselines they have now
  for (const WallId id : {WallId::bottom, WallId::top}) {
    const WallState& w = proto_.wall(id);
    for (std::int32_t k = w.begin; k < w.end; ++k)
      if (std::fabs(p.y[static_cast<std::size_t>(k)] - w.base) > 1e-12 * std::max(1.0, std::fabs(w.base)))
        return fmt::format("the {} wall of the source run is sheared at its last checkpoint (step within a cycle, α ≠ 0): a new "
                           "run starts with flat walls; take a source stopped at a cycle boundary (a finished run, or one "
                           "stopped while compressing)", wall_name(id));
  }
  const double bot = proto_.wall(WallId::bottom).base, top = proto_.wall(WallId::top).base;
  proto_.init(cfg_, ctx_.dt, ctx_.gravity, geo_, p);
  proto_.wall(WallId::bottom).base = bot;
  proto_.wall(WallId::top).base = top;
  return {};
}

const ShearCellScenario& as_shear_cell(const Scenario& s) {
  const auto* c = dynamic_cast<const ShearCellScenario*>(&s);
  if (!c) throw RuntimeError(fmt::format("this run's scenario is \"{}\", not a shear cell", s.type()));
  return *c;
}

ShearCellScenario& as_shear_cell(Scenario& s) {
  return const_cast<ShearCellScenario&>(as_shear_cell(static_cast<const Scenario&>(s)));
}

}  // namespace wetdem
