#include "sweep/sweep.hpp"

#include "core/error.hpp"

namespace wetdem::sweep {

int run_sweep(const std::string&, const std::string&, int, bool, const char*) {
  throw InputError("wetdem sweep is not yet available in this build");
}

}  // namespace wetdem::sweep
