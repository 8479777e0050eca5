#include "contact/contact_table.hpp"

#include <cmath>

#include "contact/laws/capillary.hpp"
#include "contact/laws/normal.hpp"
#include "contact/laws/tangential.hpp"

namespace wetdem::contact {

std::vector<ContactRecord> contact_table(const Particles& p, const PairList& pl, const Domain& dom,
                                         const ForceParams& fp) {
  std::vector<ContactRecord> out;
  out.reserve(pl.size());
  for (std::size_t q = 0; q < pl.size(); ++q) {
    const std::uint8_t f = pl.flags[q];
    if (!(f & (pairflag::contact | pairflag::bridge))) continue;
    ContactRecord c{};
    c.q = static_cast<std::int32_t>(q);
    c.i = pl.i[q];
    c.j = pl.j[q];
    const auto i = static_cast<std::size_t>(c.i), j = static_cast<std::size_t>(c.j);
    c.dx = p.x[i] - p.x[j];
    c.dy = p.y[i] - p.y[j];
    dom.min_image(c.dx, c.dy);
    c.overlap = pl.dsum_half[q] - std::sqrt(c.dx * c.dx + c.dy * c.dy);
    c.contact = (f & pairflag::contact) != 0;
    c.bridge = (f & pairflag::bridge) != 0;
    if (c.contact) {
      c.fn = laws::normal_spring(c.overlap, fp.law.normal) + pl.fdn[q];
      c.ft = laws::tangential_spring(pl.xi[q], fp.law.tangential) + pl.fdt[q];
    }
    if (c.bridge) c.fcap = capillary::force(-c.overlap, pl.cap_d[q], fp.law.bridge);
    out.push_back(c);
  }
  return out;
}

}  // namespace wetdem::contact
