// The pair loops for AVX2 (4 pairs a pack). Compiled with -mavx2 (and -mno-avx512f, so
// that a -march=native build on an AVX-512 machine still measures true AVX2 code);
// force_pass.cpp calls them only on a CPU that has AVX2.
#define WETDEM_ARCH_NS arch_avx2
#include "contact/pair_loop.hpp"

namespace wetdem::contact {
namespace {
constexpr KernelTable kTable = make_kernel_table<PackLanes<xsimd::avx2>, HotLanes>("avx2");
}
const KernelTable* kernels_avx2() {
  return &kTable;
}
}  // namespace wetdem::contact
