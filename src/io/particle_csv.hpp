#pragma once
// Particle CSV files: the input of the `particles` scenario (columns x,y,vx,vy,omega,d,group,
// in any order, header required) and final_state.csv (id,x,y,vx,vy,omega,d,group).
// Errors name the file, the line and the column.
#include <string>
#include <vector>

#include "state/particles.hpp"

namespace wetdem::io {

std::vector<ParticleSpec> read_particles_csv(const std::string& path);
/// Parse CSV text (for tests and the fuzzer); `name` appears in messages.
std::vector<ParticleSpec> parse_particles_csv(const std::string& text, const std::string& name);

/// final_state.csv content, rows sorted by id.
std::string final_state_csv(const Particles& p);

}  // namespace wetdem::io
