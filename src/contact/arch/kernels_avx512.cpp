// The pair loops for AVX-512 (8 pairs a pack). Compiled with -mavx512f -mavx512cd
// -mavx512dq -mavx512bw -mavx512vl whatever the build's baseline (CMake option
// WETDEM_SIMD); force_pass.cpp calls them only on a CPU that has these instructions.
#define WETDEM_ARCH_NS arch_avx512
// GCC 12's own AVX-512 headers trip -Wmaybe-uninitialized (_mm512_undefined_pd inside the
// unpack intrinsics): a false positive in system headers, silenced for this file
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include "contact/pair_loop.hpp"

namespace wetdem::contact {
namespace {
constexpr KernelTable kTable = make_kernel_table<PackLanes<xsimd::avx512bw>, HotLanes>("avx512");
}
const KernelTable* kernels_avx512() {
  return &kTable;
}
}  // namespace wetdem::contact
