#include "diag/energy.hpp"

#include <algorithm>
#include <cmath>

#include "contact/laws/capillary.hpp"
#include "contact/laws/normal.hpp"
#include "contact/laws/tangential.hpp"

namespace wetdem {

double kinetic_energy(const Particles& p) {
  double e = 0.0;
  for (std::size_t k = 0; k < p.n_system; ++k) {
    const double m = p.m[k];
    e += 0.5 * m * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]);
    e += 0.5 * p.omega[k] * p.omega[k] / p.inv_I[k];
  }
  return e;
}

Stored stored_energies(const Particles& p, const PairList& pl, const Domain& dom, const ForceParams& fp) {
  Stored s;
  for (std::size_t k = 0; k < p.n_system; ++k) {
    s.e_kin_trans += 0.5 * p.m[k] * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]);
    s.e_kin_rot += 0.5 * p.omega[k] * p.omega[k] / p.inv_I[k];
    if (fp.gravity != 0.0) s.e_grav += p.m[k] * fp.gravity * p.y[k];
  }
  for (std::size_t q = 0; q < pl.size(); ++q) {
    const std::uint8_t f = pl.flags[q];
    if (!(f & (pairflag::contact | pairflag::bridge))) continue;
    const auto i = static_cast<std::size_t>(pl.i[q]), j = static_cast<std::size_t>(pl.j[q]);
    double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
    dom.min_image(dx, dy);
    const double r = std::sqrt(dx * dx + dy * dy);
    const double ov = pl.dsum_half[q] - r;
    if (f & pairflag::contact) {
      ++s.n_contacts;
      s.e_el_n += laws::normal_energy(ov, fp.law.normal);
      s.max_overlap = std::max(s.max_overlap, ov / std::min(p.d[i], p.d[j]));
      s.e_el_t += laws::tangential_energy(pl.xi[q], fp.law.tangential);
    }
    if (f & pairflag::bridge) {
      ++s.n_bridges;
      if (ov > 0.0)
        s.e_cap_overlap += capillary::energy_overlapping(-ov, pl.cap_f0[q]);
      else
        s.e_cap += capillary::energy(-ov, pl.cap_d[q], fp.law.bridge);
    }
  }
  return s;
}

}  // namespace wetdem
