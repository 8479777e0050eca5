#include "state/particles.hpp"

#include <cmath>

#include "core/parallel.hpp"

namespace wetdem {

const char* group_name(Group g) {
  switch (g) {
    case Group::system:
      return "system";
    case Group::fixed:
      return "fixed";
    case Group::driven:
      return "driven";
  }
  return "?";
}

void Particles::resize(std::size_t n) {
  for (auto* v : {&x, &y, &vx, &vy, &omega, &fx, &fy, &tq, &d, &m, &inv_m, &inv_I}) v->resize(n, 0.0);
  group.resize(n, Group::system);
  wall.resize(n, -1);
  id.resize(n, 0);
}

/// v[perm[k]] into v[k], through `spare`: on return spare holds v's old array, which the
/// next array of the same type reuses (one allocation per type, not one per array).
template <class T>
static void apply_perm(std::vector<T>& v, const std::vector<std::int32_t>& perm, int threads, std::vector<T>& spare) {
  spare.resize(perm.size());
  par::for_ranges(perm.size(), threads, [&](std::size_t lo, std::size_t hi, int) {
    for (std::size_t k = lo; k < hi; ++k) spare[k] = v[static_cast<std::size_t>(perm[k])];
  });
  v.swap(spare);
}

void Particles::permute(const std::vector<std::int32_t>& perm, int threads) {
  std::vector<double> spare_d;
  for (auto* v : {&x, &y, &vx, &vy, &omega, &fx, &fy, &tq, &d, &m, &inv_m, &inv_I})
    apply_perm(*v, perm, threads, spare_d);
  std::vector<std::int32_t> spare_i;
  for (auto* v : {&wall, &id}) apply_perm(*v, perm, threads, spare_i);
  std::vector<Group> spare_g;
  apply_perm(group, perm, threads, spare_g);
}

Particles make_particles(const std::vector<ParticleSpec>& specs, MassScaling scaling) {
  Particles p;
  std::size_t ns = 0;
  for (const auto& s : specs) ns += (s.group == Group::system);
  p.resize(specs.size());
  p.n_system = ns;
  std::size_t ks = 0, ko = ns;
  for (std::size_t q = 0; q < specs.size(); ++q) {
    const auto& s = specs[q];
    const std::size_t k = (s.group == Group::system) ? ks++ : ko++;
    p.x[k] = s.x;
    p.y[k] = s.y;
    p.vx[k] = s.vx;
    p.vy[k] = s.vy;
    p.omega[k] = s.group == Group::system ? s.omega : 0.0;
    p.d[k] = s.d;
    p.group[k] = s.group;
    p.wall[k] = s.wall;
    p.id[k] = static_cast<std::int32_t>(q);
    if (s.group == Group::system) {
      // mass ∝ d² (disks of equal areal density, m(d̄) = 1) or ∝ d³ (spheres)
      const double m = scaling == MassScaling::d2 ? s.d * s.d : s.d * s.d * s.d;
      p.m[k] = m;
      p.inv_m[k] = 1.0 / m;
      p.inv_I[k] = 8.0 / (m * s.d * s.d);  // I = m d² / 8
    } else {
      // non-system particles count with mass m̄ = 1 in the reduced mass (docs/model.md §2)
      p.m[k] = 1.0;
      p.inv_m[k] = 0.0;
      p.inv_I[k] = 0.0;
    }
  }
  return p;
}

}  // namespace wetdem
