#pragma once
// The models of each contact law: the values of the selectors in the laws' parameters
// (laws/law_params.hpp). Included by the laws, the pair loops' table, resolve()
// (sim/sim_config.cpp, the only place the config strings become these) and the tests
// that name a model: adding a model rebuilds those only.
//
// In the pair loops the selectors are compile-time (Choice below, one compiled loop per
// choice); elsewhere the law's functions switch on them at run time.
#include "contact/laws/law_params.hpp"

namespace wetdem::laws {

/// Normal force model (config `material.normal_law`, docs/model.md §2.2; laws/normal.hpp).
enum class NormalModel : int { linear = 0 };
inline constexpr int kNormalModels = 1;

/// Spring update while sliding (config `material.slip_rule`, docs/model.md §2.4;
/// laws/tangential.hpp).
enum class SlipRule : int { scaled = 0, luding = 1, untruncated = 2 };
inline constexpr int kSlipRules = 3;

/// The compile-time choices of one compiled pair loop: one loop per Choice (the last
/// index of contact::KernelTable::fn, contact/kernel_table.hpp). A new model of an
/// existing law adds a value to its enum and its count above; the loops, the table and
/// their filling need no edit.
struct Choice {
  SlipRule rule = SlipRule::scaled;
  NormalModel normal = NormalModel::linear;
};
inline constexpr int kChoices = kSlipRules * kNormalModels;

/// The index of a choice in the table, and the choice at an index (its inverse).
constexpr int choice_index(SlipRule rule, NormalModel normal) {
  return static_cast<int>(normal) * kSlipRules + static_cast<int>(rule);
}
constexpr Choice choice_at(int k) {
  return {static_cast<SlipRule>(k % kSlipRules), static_cast<NormalModel>(k / kSlipRules)};
}

}  // namespace wetdem::laws

namespace wetdem::capillary {

/// Rupture-distance rule (config `capillary.rupture`, docs/model.md §3.4).
enum class Rupture : int { willett = 0, paper_printed, paper_corrected, lian };

/// How a bridge forms (config `capillary.formation`, docs/model.md §3.3).
///  contact   (default, the paper): only when the disks touch (S ≤ 0), then it lives on
///            until S > S_max (hysteresis);
///  distance  whenever S ≤ S_max, so a bridge exists exactly while S ≤ S_max (no hysteresis;
///            the bridge force is then conservative).
enum class Formation : int { contact = 0, distance = 1 };

}  // namespace wetdem::capillary
