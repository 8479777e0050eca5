#pragma once
// The parameters of each contact law, and the model choices each law offers, as plain
// structs and enums: no SIMD, no templates, nothing of the laws' code. Most of the
// program names these (the config, the force pass's interface, the checkpoint); the laws
// themselves (normal.hpp, tangential.hpp, capillary.hpp) are included only where a force
// is evaluated, so that editing a law rebuilds the contact layer and its tests only.
//
// A law's model selector sits in its own parameters (as LAMMPS GRANULAR's sub-models)
// and the law's functions dispatch on it: the pair evaluator, the stored energies and the
// contact table call `normal_force(…, params)` and never name a model. In the pair loops
// the selectors are compile-time (Choice below, one compiled loop per choice); elsewhere
// the law's functions switch on them at run time.
//
// The strings of the config keys are turned into these enums in one place, resolve()
// (sim/sim_config.cpp).

namespace wetdem::laws {

/// Normal force model (config `material.normal_law`, docs/model.md §2.1).
enum class NormalModel : int { linear = 0 };
inline constexpr int kNormalModels = 1;

struct NormalParams {
  double kn = 0.0;     ///< spring constant (simulation units, π²/2)
  double eta_n = 0.0;  ///< damping rate; multiplied by the reduced mass of the pair
  NormalModel model = NormalModel::linear;
};

/// Spring update while sliding (config `material.slip_rule`, docs/model.md §2.4;
/// laws/tangential.hpp).
enum class SlipRule : int { scaled = 0, luding = 1, untruncated = 2 };
inline constexpr int kSlipRules = 3;

struct TangentialParams {
  double kt = 0.0;     ///< tangential spring constant
  double eta_t = 0.0;  ///< tangential damping rate (× reduced mass)
  double mu = 0.0;     ///< Coulomb friction coefficient
  SlipRule rule = SlipRule::scaled;
};

/// The compile-time choices of one compiled pair loop: one loop per Choice (the last
/// index of contact::KernelTable::fn). A new model of an existing law adds values to its
/// enum and its count above; the loops, the table and their filling need no edit.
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

/// Rupture-distance rule (config `capillary.rupture`, docs/model.md §3.2).
enum class Rupture : int { willett, paper_printed, paper_corrected, lian };

/// How a bridge forms (config `capillary.formation`, docs/model.md §3.3).
///  contact   (default, the paper): only when the disks touch (S ≤ 0), then it lives on
///            until S > S_max (hysteresis);
///  distance  whenever S ≤ S_max, so a bridge exists exactly while S ≤ S_max (no hysteresis;
///            the bridge force is then conservative).
enum class Formation : int { contact = 0, distance = 1 };

struct Params {
  double sigma = 0.0;      ///< surface tension, simulation units
  double cos_theta = 1.0;  ///< cos of the contact angle
  double volume = 7.4e-3;  ///< bridge liquid volume, d̄³
  double theta = 0.0;      ///< contact angle in radians (enters S_max)
  Rupture rupture = Rupture::willett;
  Formation formation = Formation::contact;
};

}  // namespace wetdem::capillary
