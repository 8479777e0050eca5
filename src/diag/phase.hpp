#pragma once
// The phases a scenario goes through (docs/model.md §6). Statistics rows
// carry the phase they were taken in, so the enum lives below the scenarios.
#include <cstdint>

namespace wetdem {

enum class Phase : std::int32_t {
  compress = 0,
  shear_servo = 1,
  shear_fixed = 2,
  measure = 3,
  done = 4,
  free = 5,
  settle = 6
};
inline constexpr std::int32_t kLastPhase = 6;

inline const char* phase_name(Phase p) {
  switch (p) {
    case Phase::compress:
      return "compress";
    case Phase::shear_servo:
      return "shear_servo";
    case Phase::shear_fixed:
      return "shear_fixed";
    case Phase::measure:
      return "measure";
    case Phase::done:
      return "done";
    case Phase::free:
      return "free";
    case Phase::settle:
      return "settle";
  }
  return "?";
}

}  // namespace wetdem
