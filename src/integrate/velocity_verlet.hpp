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
#include "state/particles.hpp"

namespace wetdem {

/// v += F dt/(2m), ω += τ dt/(2I) for system particles (threads: core/parallel.hpp).
void half_kick(Particles& p, double dt, int threads = 1);
/// x += v dt for system particles and free driven particles.
void drift(Particles& p, double dt, int threads = 1);

}  // namespace wetdem
