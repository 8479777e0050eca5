#pragma once
// Velocity Verlet for translation and rotation of the system particles:
//
//   v(t+dt/2) = v(t) + F(t) dt / 2m,    ω(t+dt/2) = ω(t) + τ(t) dt / 2I
//   x(t+dt)   = x(t) + v(t+dt/2) dt
//   [forces at t+dt from x(t+dt) and the half-step velocities]
//   v(t+dt)   = v(t+dt/2) + F(t+dt) dt / 2m, likewise ω.
//
// Over a step it changes the kinetic energy by exactly Σ ½(F(t) + F(t+dt))·Δx (plus a
// term that telescopes, Δ(F² dt²/8m)): the energy ledger integrates every force with
// the same trapezoid so the discrete budget closes (docs/model.md).
// Driven particles that belong to no wall move with their prescribed (constant)
// velocity; fixed particles never move; walls are moved by their drivers.
#include <cstddef>

#include "neighbor/pair_list.hpp"
#include "state/particles.hpp"

namespace wetdem {

/// v += F dt/(2m), ω += τ dt/(2I) for system particles (threads: core/parallel.hpp).
void half_kick(Particles& p, double dt, int threads = 1);
/// x += v dt for system particles and free driven particles.
void drift(Particles& p, double dt, int threads = 1);

/// Work that a later stage wants done on the rows [lo, hi) while they are in cache: the
/// force pass's preparation (contact::ForcePrep::rows). Called once per chunk of rows,
/// possibly from several threads at once. The integrator knows no more of it.
struct RowWork {
  void (*fn)(const void* obj, std::size_t lo, std::size_t hi) = nullptr;
  const void* obj = nullptr;
  void operator()(std::size_t lo, std::size_t hi) const { fn(obj, lo, hi); }
};

/// The RowWork that calls w.rows(lo, hi) (w must outlive it).
template <class W>
RowWork row_work(const W& w) {
  return {[](const void* o, std::size_t lo, std::size_t hi) { static_cast<const W*>(o)->rows(lo, hi); }, &w};
}

/// The step's kick_drift stage in one pass over the particles: half_kick, drift, the
/// neighbour list's rebuild check (`check`, count_far) and the force pass's preparation
/// (`prep`: zeroed forces, packed records; row_work(ForcePrep)), applied to one chunk of rows after another
/// (within the blocks of core/parallel.hpp), so that the arrays come from memory once
/// instead of four times. Each row's result depends only on that row, so it is bit for bit
/// that of half_kick, drift, NeighborBuilder::needs_rebuild and ForcePrep::rows run one
/// after the other. Returns true when the neighbour list must be rebuilt.
bool kick_drift_prepare(Particles& p, double dt, int threads, const DriftCheck& check, const RowWork& prep);

}  // namespace wetdem
