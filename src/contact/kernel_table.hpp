#pragma once
// The compiled pair loops of one instruction set as a table of function pointers, and the
// instruction sets this build compiled. Included by the force pass (force_pass.cpp), the
// loops (pair_loop.hpp) and the tests and benchmarks that pick a loop: its size names
// every model of the laws (laws/law_models.hpp).
#include "contact/kernel_args.hpp"
#include "contact/laws/law_models.hpp"

namespace wetdem::contact {

/// The compiled pair loop's choice for these laws (laws::Choice, the last index of
/// KernelTable::fn).
constexpr int law_choice(const PairLaws& law) {
  return laws::choice_index(law.tangential.rule, law.normal.model);
}

/// The variants of one instruction set, indexed [periodic][capillary][sample][law choice]
/// (laws::Choice: slip rule and normal model; contact::law_choice), and the packing of the
/// records its loops read.
struct KernelTable {
  const char* name;  ///< "avx512", "avx2", "neon", "scalar"
  int width;         ///< pairs per pack
  KernelFn fn[2][2][2][laws::kChoices];
  PackFn pack;  ///< fills the records its loops read; nullptr for the reference (it reads the arrays)
};

// Defined by the translation units of src/contact/arch/ that the build compiles (CMake
// option WETDEM_SIMD); each returns nullptr when the running CPU lacks its instructions.
const KernelTable* kernels_scalar();
const KernelTable* kernels_avx512();
const KernelTable* kernels_avx2();
const KernelTable* kernels_neon();

}  // namespace wetdem::contact
