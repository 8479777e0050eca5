#pragma once
// What one force pass dissipated and counted, as a plain struct whose field list is
// written once (TotalsOf::for_each_field): the sum over blocks (StepTotals::add), the pair
// loops' per-lane sums and their reduction (contact/pair_loop.hpp, Sums and add_sums) and
// the checkpoint (sim/checkpoint.cpp) all visit it, in its order.
#include <cstdint>

namespace wetdem {

/// The fields of the totals over a number type: `Real` for the energies and sums, `Count`
/// for the counts (StepTotals: double and int64; the pair loops' per-lane sums: one SIMD
/// pack for both). Initialised with parentheses: `batch{0.0}` is xsimd's per-lane list.
/// `Tag`: a type of the instruction set's own namespace for the loops' sums, so that no
/// instantiation is shared between translation units compiled for different sets.
template <class Real, class Count, class Tag = void>
struct TotalsOf {
  Real damp_n = Real(0.0), damp_t = Real(0.0), slip = Real(0.0), e_bb = Real(0.0);
  Real e_bf = Real(0.0);  ///< energy brought by bridges formed apart (capillary.formation = "distance")
  Count formed = Count(0.0), ruptured = Count(0.0);
  // Σ ℓ ⊗ F over pairs (only when sampling): ℓ from the contact point side of the system
  Real vxx = Real(0.0), vxy = Real(0.0), vyx = Real(0.0), vyy = Real(0.0);
  // Lees–Edwards: Σ k F over pairs, F on i, k the boxes between j and i's nearest image of
  // it (neighbor/domain.hpp); the boundary work of a step is this times the images' travel
  Real le_fx = Real(0.0), le_fy = Real(0.0);

  /// f(name, s.field...) for every field in order, the same field of each of the structs
  /// `s` (one to visit, two to combine); the one list of the fields.
  template <class F, class... S>
  static void for_each_field(F&& f, S&... s) {
    f("damp_n", s.damp_n...);
    f("damp_t", s.damp_t...);
    f("slip", s.slip...);
    f("e_bb", s.e_bb...);
    f("e_bf", s.e_bf...);
    f("formed", s.formed...);
    f("ruptured", s.ruptured...);
    f("vxx", s.vxx...);
    f("vxy", s.vxy...);
    f("vyx", s.vyx...);
    f("vyy", s.vyy...);
    f("le_fx", s.le_fx...);
    f("le_fy", s.le_fy...);
  }
};

/// What one force pass dissipated and counted (summed over blocks in block order).
struct StepTotals : TotalsOf<double, std::int64_t> {
  void add(const StepTotals& o) {
    for_each_field([](const char*, auto& a, const auto& b) { a += b; }, *this, o);
  }
};

}  // namespace wetdem
