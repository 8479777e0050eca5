// The reference pair loop: one pair at a time from the particle arrays, with the same
// evaluator as the SIMD loops (contact/pair_eval.hpp), compiled for the build's baseline.
#define WETDEM_ARCH_NS arch_scalar
#include "contact/pair_loop.hpp"

namespace wetdem::contact {
namespace {
constexpr KernelTable kTable = make_kernel_table<SoaLanes, SoaLanes>("scalar");
}
const KernelTable* kernels_scalar() {
  return &kTable;
}
}  // namespace wetdem::contact
