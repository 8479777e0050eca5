#pragma once
// The evaluator of one pair (HOOMD-blue's evaluator pattern): the contact laws of
// src/contact/laws/ composed into the force on i, the torques, the new history and what
// the step dissipated. Written once over the number type T (core/simd.hpp) and called by
// every pair loop: the reference loop and the remainder loop (T = double) and the SIMD
// loops (T = a pack), so the per-pair results are the same bits in all of them.
//
// Energy accounting (docs/model.md §5): velocity Verlet changes the kinetic energy by the
// trapezoid work ½(F_old + F_new)·Δr of every force, so the dashpot losses are integrated
// with the trapezoid too, from the dashpot forces of the previous step kept in the pair
// history; a contact that opens during the step still gets the half step of its last
// forces, and a spring that is released gives back its trapezoid energy through the slip
// channel. Bridge rupture counts E_c(S_max) once. A bridge that forms between disks that do
// not touch (capillary.formation = "distance") brings its stored energy with it: that
// energy, and the work its force does in the step it appears, is the channel e_bf.
//
// Switches of the model (docs/model.md §2.3, §2.4, §3.3), each one select or branch here:
//  - PairLaws::friction_net: the Coulomb cap μ|F_n| on the net normal force, contact minus
//    capillary attraction, instead of the contact force alone;
//  - PairLaws::bridge.formation: bridges form on contact (hysteresis) or whenever S ≤ S_max;
//  - the slip rule: the untruncated rule's split of the non-spring part (below).
// The models of each law (the normal model, the slip rule) are chosen inside the law's
// functions, at compile time here (laws::Choice C, one compiled loop per choice): a new
// model of an existing law needs no edit of this file.
#include "contact/force_params.hpp"
#include "contact/laws/capillary.hpp"
#include "contact/laws/normal.hpp"
#include "contact/laws/tangential.hpp"
#include "core/simd.hpp"

namespace wetdem::contact {

/// What the evaluator reads of a pair (i, j): relative geometry and motion, the pair's
/// constants and its history.
template <class T>
struct PairIn {
  using M = simd::mask_t<T>;
  T dx, dy;          ///< r_i − r_j (minimum image)
  T dvx, dvy;        ///< v_i − v_j
  T wi, wj, ri, rj;  ///< spins and radii
  T dsum_half, m_red;
  T xi, fdn, fdt;                   ///< history: spring, dashpot forces of the last step
  T cap_f0, cap_k, s_max, ec_smax;  ///< bridge constants (read only when wet)
  M bridged, allowed, wall;         ///< flags: bridge before the step, bridge allowed, j not a system particle
};

/// What it returns: the force on i (−F on j), the torques, the new history and flags,
/// the losses of this step and, when sampling, the virial terms.
template <class T>
struct PairOut {
  using M = simd::mask_t<T>;
  T fx, fy, tq_i, tq_j;
  T xi, fdn, fdt;
  M contact, bridge;
  T damp_n, damp_t, slip, e_bb, e_bf;
  M formed, ruptured;
  T vxx, vxy, vyx, vyy;
};

inline namespace WETDEM_ARCH_NS {

/// The first stage of the evaluator: distance and normal. Its square root and division
/// are the longest chain of a pair, so the SIMD loop issues this stage of the next pack
/// before the rest of the current one (contact/pair_loop.hpp); the numbers are the same.
template <class T>
struct PairGeometry {
  T r, inv_r, nx, ny;
};

template <class T>
WETDEM_INLINE PairGeometry<T> pair_geometry(const PairIn<T>& in) {
  PairGeometry<T> g;
  g.r = simd::sqrt(in.dx * in.dx + in.dy * in.dy);
  g.inv_r = T(1.0) / g.r;
  g.nx = in.dx * g.inv_r;
  g.ny = in.dy * g.inv_r;
  return g;
}

template <bool Capillary, bool Sample, laws::Choice C, class T>
WETDEM_INLINE PairOut<T> evaluate_pair(const PairIn<T>& in, const PairGeometry<T>& g, const PairLaws& law) {
  using M = simd::mask_t<T>;
  constexpr laws::SlipRule Rule = C.rule;
  const T zero(0.0);
  PairOut<T> o;
  const T r = g.r, inv_r = g.inv_r, nx = g.nx, ny = g.ny;
  const T ov = in.dsum_half - r;
  const T vn = in.dvx * nx + in.dvy * ny;
  const T vt = -in.dvx * ny + in.dvy * nx - (in.ri * in.wi + in.rj * in.wj);
  const M touching = ov > zero;

  const laws::NormalForce<T> nf = laws::normal_force<C.normal>(ov, vn, in.m_red, law.normal);
  const T fnc = nf.total();

  // the bridge first: the net normal force of the Coulomb cap needs its force
  T f_cap = zero;
  if constexpr (Capillary) {
    const bool at_distance = law.bridge.formation == capillary::Formation::distance;
    const capillary::BridgeStep<T> b =
        capillary::bridge_step(ov, in.bridged, in.allowed, in.cap_f0, in.cap_k, in.s_max, in.ec_smax, at_distance);
    o.formed = b.formed;
    o.ruptured = b.ruptured;
    o.e_bb = b.e_rupture;
    o.bridge = b.alive;
    f_cap = b.force;
    if (at_distance) {
      // energy that enters with a bridge formed apart (S = −x > 0): its stored E_c(S) plus
      // the trapezoid work ½ F_c(S) (−v_n dt) its force does on the pair in this step
      const T S = simd::select(b.apart, -ov, zero);
      const T e_new = capillary::stored_energy(S, in.cap_f0, in.cap_k) - T(0.5 * law.dt) * b.force * vn;
      o.e_bf = simd::select(b.apart, e_new, zero);
    } else {
      o.e_bf = zero;
    }
  } else {
    o.formed = o.ruptured = o.bridge = M(false);
    o.e_bb = o.e_bf = zero;
  }

  const T fn_cap = law.friction_net ? simd::abs(fnc - f_cap) : simd::abs(fnc);
  const laws::TangentialStep<T> ts = laws::tangential_step<Rule>(in.xi, vt, fn_cap, in.m_red, law.dt, law.tangential);

  // losses: trapezoid with the dashpot forces of the last step (a pair that is not
  // touching and was not has zero history, so its terms vanish)
  const T half_dt(0.5 * law.dt);
  o.damp_n = -(in.fdn + simd::select(touching, nf.damp, zero)) * half_dt * vn;
  o.damp_t = -(in.fdt + simd::select(touching, ts.damp, zero)) * half_dt * vt;
  o.slip = simd::select(touching, ts.slip, T(0.5) * T(law.tangential.kt) * in.xi * ts.xi_trial);
  if constexpr (Rule == laws::SlipRule::untruncated) {
    // The force is not spring + dashpot while sliding: the trapezoid of the non-spring part
    // (o.damp_t above) is split into the dashpot's share of the capped force, s ηt m̄ v_t² dt
    // with s = |F_t|/|F*| as in the scaled rule (midpoint in time), and the cap's share,
    // booked as slip (negative when the spring stores more than the force does work: the
    // active law of docs/model.md §2.4). The sum is exact; the split is not unique.
    const M slide = touching && ts.sliding;
    const T f_trial = -T(law.tangential.kt) * ts.xi_trial - T(law.tangential.eta_t) * in.m_red * vt;
    const T s = simd::abs(ts.force) / simd::select(slide, simd::abs(f_trial), T(1.0));
    const T dash = s * T(law.tangential.eta_t) * in.m_red * vt * vt * T(law.dt);
    o.slip = simd::select(slide, o.damp_t - dash, o.slip);
    o.damp_t = simd::select(slide, dash, o.damp_t);
  }
  {
    // The last step's forces did their half of the trapezoid along the last step's normal
    // and tangent, not the ones above: over the relative displacement a = Δv dt the pair
    // turned by (t·a)/r, so (n_old − n)·a = −(t·a)²/r and (t_old − t)·a = (n·a)(t·a)/r to
    // first order in a/r (the error left is O(dt³) a step, as the rest of the scheme).
    // Without this the ledger misses ½ f_old·(dir_old − dir)·a, O(dt²) a step: an O(dt)
    // residual that grows with the sliding (docs/model.md §5.2).
    const T an = vn * T(law.dt);
    const T at = (-in.dvx * ny + in.dvy * nx) * T(law.dt);
    const T turn = at * inv_r;
    // Each share goes to its force's channel: the dashpots' to e_damp_n and e_damp_t, the
    // spring's to e_slip (under untruncated the whole non-spring part is the cap's, slip).
    const T half_turn = T(0.5) * turn;
    o.damp_n = o.damp_n + in.fdn * at * half_turn;
    const T spring_share = T(law.tangential.kt) * in.xi * an * half_turn;
    const T damp_share = -in.fdt * an * half_turn;
    if constexpr (Rule == laws::SlipRule::untruncated) {
      o.slip = o.slip + spring_share + damp_share;
    } else {
      o.damp_t = o.damp_t + damp_share;
      o.slip = o.slip + spring_share;
    }
  }
  o.xi = simd::select(touching, ts.xi, zero);
  o.fdn = simd::select(touching, nf.damp, zero);
  o.fdt = simd::select(touching, ts.damp, zero);
  o.contact = touching;
  const T fn = simd::select(touching, fnc, zero) - f_cap;
  const T ft = simd::select(touching, ts.force, zero);

  o.fx = fn * nx - ft * ny;
  o.fy = fn * ny + ft * nx;
  o.tq_i = -in.ri * ft;
  o.tq_j = -in.rj * ft;
  if constexpr (Sample) {
    // the system side of a wall contact: branch to the contact point
    const T arm = in.ri - T(0.5) * ov;
    const T lx = simd::select(in.wall, arm * nx, in.dx), ly = simd::select(in.wall, arm * ny, in.dy);
    o.vxx = lx * o.fx;
    o.vxy = lx * o.fy;
    o.vyx = ly * o.fx;
    o.vyy = ly * o.fy;
  } else {
    o.vxx = o.vxy = o.vyx = o.vyy = zero;
  }
  return o;
}

template <bool Capillary, bool Sample, laws::Choice C, class T>
WETDEM_INLINE PairOut<T> evaluate_pair(const PairIn<T>& in, const PairLaws& law) {
  return evaluate_pair<Capillary, Sample, C>(in, pair_geometry(in), law);
}

}  // namespace WETDEM_ARCH_NS
}  // namespace wetdem::contact
