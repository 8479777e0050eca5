// libFuzzer target: the particle CSV parser (input of the `particles` scenario).
//
// Why: the file may come from anywhere (scripts, spreadsheets, other codes). Whatever the
// bytes, the parser must return particles that are all finite with d > 0 and at least
// one system particle, or throw an InputError; anything else is a bug. And what it
// accepts must round-trip through final_state.csv (which is written with the shortest
// exact representation and is itself a valid input) without changing a bit of the state.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/particle_csv.hpp"
#include "state/particles.hpp"

namespace {

bool same(const wetdem::Particles& a, const wetdem::Particles& b) {
  if (a.size() != b.size() || a.n_system != b.n_system) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (a.x[k] != b.x[k] || a.y[k] != b.y[k] || a.vx[k] != b.vx[k] || a.vy[k] != b.vy[k] || a.omega[k] != b.omega[k] ||
        a.d[k] != b.d[k] || a.group[k] != b.group[k] || a.id[k] != b.id[k])
      return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<wetdem::ParticleSpec> specs;
  try {
    specs = wetdem::io::parse_particles_csv(text, "fuzz.csv");
  } catch (const wetdem::InputError&) {
    return 0;
  }
  bool any_system = false;
  for (const auto& s : specs) {
    if (!std::isfinite(s.x) || !std::isfinite(s.y) || !std::isfinite(s.vx) || !std::isfinite(s.vy) ||
        !std::isfinite(s.omega) || !(s.d > 0.0) || !std::isfinite(s.d))
      __builtin_trap();
    any_system |= s.group == wetdem::Group::system;
  }
  if (!any_system) __builtin_trap();
  const wetdem::Particles p = wetdem::make_particles(specs, wetdem::MassScaling::d2);
  try {
    const auto again = wetdem::io::parse_particles_csv(wetdem::io::final_state_csv(p), "final_state.csv");
    if (!same(p, wetdem::make_particles(again, wetdem::MassScaling::d2))) __builtin_trap();
  } catch (const wetdem::InputError&) {
    __builtin_trap();  // final_state.csv of an accepted input is refused
  }
  return 0;
}
