#pragma once
// Particle state in structure-of-arrays form: the hot arrays (position, velocity,
// force) are flat and indexed by particle index; the step loops stream through them.
//
// Index order is a contract used everywhere:
//   [0, n_system)        system particles: integrated by velocity Verlet;
//   [n_system, size())   non-system particles (walls, fixed, driven): never integrated.
// System particles may be re-ordered (spatial sort at neighbour rebuilds); `id` keeps
// each particle's stable identity (its row in the input) for output and for carrying
// contact history across re-orderings.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace wetdem {

enum class Group : std::uint8_t { system = 0, fixed = 1, driven = 2 };

const char* group_name(Group g);

struct Particles {
  // hot state
  std::vector<double> x, y, vx, vy, omega;  ///< position, velocity, spin ω (counter-clockwise)
  std::vector<double> fx, fy, tq;           ///< force and torque (for walls: force of the system on them)
  // per-particle constants
  std::vector<double> d;      ///< diameter
  std::vector<double> m;      ///< mass (non-system: the m̄ = 1 of the reduced-mass rule)
  std::vector<double> inv_m;  ///< 1/m for system particles, 0 otherwise
  std::vector<double> inv_I;  ///< 1/I, I = m d²/8 (disk), 0 for non-system
  std::vector<Group> group;
  std::vector<std::int32_t> wall;  ///< wall index, or -1
  std::vector<std::int32_t> id;    ///< stable identity (row of the input / builder order)
  std::size_t n_system = 0;

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
  /// Apply a permutation to every per-particle array: new[k] = old[perm[k]] (on `threads`
  /// threads for many particles).
  void permute(const std::vector<std::int32_t>& perm, int threads = 1);
};

/// One particle as given by a scenario (input CSV or shear-cell builder).
struct ParticleSpec {
  double x = 0, y = 0, vx = 0, vy = 0, omega = 0, d = 1;
  Group group = Group::system;
  std::int32_t wall = -1;
};

enum class MassScaling { d2, d3 };

/// Build the SoA state from specs: system particles first (in spec order), then the
/// others (in spec order). `id` is the spec's position in the input vector.
Particles make_particles(const std::vector<ParticleSpec>& specs, MassScaling scaling);

}  // namespace wetdem
