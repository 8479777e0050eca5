#pragma once
// The parameters of each contact law as plain structs: no SIMD, no templates, nothing of
// the laws' code, and not even the lists of their models (the enums are declared here and
// defined in laws/law_models.hpp). Most of the program names these structs (the config,
// the force pass's interface, the checkpoint); the laws themselves (normal.hpp,
// tangential.hpp, capillary.hpp) and their lists of models are included only where a
// force is evaluated or a model chosen, so that editing a law or adding a model to it
// rebuilds the contact layer, resolve() and their tests only.
//
// A law's model selector sits in its own parameters (as LAMMPS GRANULAR's sub-models)
// and the law's functions dispatch on it: the pair evaluator, the stored energies and the
// contact table call `normal_force(…, params)` and never name a model. The value 0 of
// each selector is its default model.

namespace wetdem::laws {

enum class NormalModel : int;  ///< material.normal_law (laws/law_models.hpp)
enum class SlipRule : int;     ///< material.slip_rule (laws/law_models.hpp)

struct NormalParams {
  double kn = 0.0;      ///< spring constant (simulation units, π²/2)
  double eta_n = 0.0;   ///< damping rate; multiplied by the reduced mass of the pair
  NormalModel model{};  ///< linear
};

struct TangentialParams {
  double kt = 0.0;     ///< tangential spring constant
  double eta_t = 0.0;  ///< tangential damping rate (× reduced mass)
  double mu = 0.0;     ///< Coulomb friction coefficient
  SlipRule rule{};     ///< scaled
};

}  // namespace wetdem::laws

namespace wetdem::capillary {

enum class Rupture : int;    ///< capillary.rupture (laws/law_models.hpp)
enum class Formation : int;  ///< capillary.formation (laws/law_models.hpp)

struct Params {
  double sigma = 0.0;      ///< surface tension, simulation units
  double cos_theta = 1.0;  ///< cos of the contact angle
  double volume = 7.4e-3;  ///< bridge liquid volume, d̄³
  double theta = 0.0;      ///< contact angle in radians (enters S_max)
  Rupture rupture{};       ///< willett
  Formation formation{};   ///< contact
};

}  // namespace wetdem::capillary
