// The pair loops for ARM NEON (AArch64: 2 pairs a pack; NEON is part of the baseline).
#define WETDEM_ARCH_NS arch_neon
#include "contact/pair_loop.hpp"

namespace wetdem::contact {
namespace {
constexpr KernelTable kTable = make_kernel_table<PackLanes<xsimd::neon64>, HotLanes>("neon");
}
const KernelTable* kernels_neon() {
  return &kTable;
}
}  // namespace wetdem::contact
