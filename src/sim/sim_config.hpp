#pragma once
// The typed configuration of a run: one field per common config key (io/config_registry.cpp),
// plus the quantities derived from them (σ in simulation units, ηn, ...). Built once
// from a config::Tree by resolve(), which also checks contradictions between keys. The
// sections of each scenario are its own struct, filled and checked by its registry entry
// (ScenarioType::resolve, scenario/scenario.hpp) and held here without its type.
#include <any>
#include <cstdint>
#include <string>

#include "contact/force_params.hpp"
#include "core/error.hpp"
#include "diag/profiles.hpp"
#include "io/config.hpp"
#include "scenario/scenario_config.hpp"
#include "state/particles.hpp"

namespace wetdem {

struct SimConfig {
  // [scenario]
  std::string scenario = "shear_cell";
  std::uint64_t seed = 1;
  /// The config of the scenario: its ScenarioType::resolve's result (ShearCellConfig for
  /// "shear_cell", ...); read it with scenario_as<T>().
  std::any scenario_config;
  // [material]
  double kn_paper = 4000, restitution = 0.5, mu = 0.25, kt_over_kn = 6.0 / 7.0, eta_t_over_eta_n = 1.0;
  MassScaling mass_scaling = MassScaling::d2;
  // [time]
  double dt = 0.02, t_end = 0;
  // [physics]
  bool gravity = false;
  // [capillary]
  bool capillary = true;
  double volume = 7.4e-3, contact_angle_deg = 12, surface_tension = 0.072;
  bool wall_bridges = true;
  // [physical]
  double diameter_m = 5e-4, density = 2500, g_phys = 9.81;
  // [analysis]
  std::int64_t sample_every = 10, alpha_bins = 9;
  double d2min_interval = 1.0 / 72.0, d2min_radius = 2.5;
  // [output]
  std::int64_t output_every = 1000, snapshot_every = 0;
  std::string snapshot_format = "vtp";
  std::string vtk_encoding = "ascii";  ///< output.vtk_encoding: ascii or base64
  bool h5md = false;                   ///< output.h5md: OUT/trajectory.h5
  bool gsd = false;                    ///< output.gsd: OUT/trajectory.gsd
  bool events = false;                 ///< output.events: OUT/events.csv (its default: the scenario type's)
  bool final_snapshot = true;
  bool progress = true;
  bool dissipation = false;  ///< output.dissipation: per-particle shares of the losses (diag/dissipation.hpp)
  bool profiles = false;     ///< output.profiles: OUT/profiles.csv (diag/profiles.hpp)
  // [profiles]
  ProfileParams profile;                     ///< profiles.bins, .kernel, .width, .map, .map_bins_x
  bool profiles_alpha = false;               ///< profiles.alpha: OUT/profiles_alpha.csv (the α bins: the simulation's)
  std::int64_t profiles_every = 0;           ///< profiles.every: steps per window where a scenario has no cycles
  std::int64_t profiles_sample_every = 100;  ///< profiles.sample_every: steps between the profiles' samples
  // [neighbor]
  double skin = 0.3;
  bool sort = true;
  // [checkpoint]
  std::int64_t checkpoint_every = 500000;
  // [health]
  std::int64_t health_every = 100;
  double max_overlap = 0.4;

  // ---- derived ----
  /// The contact laws in simulation units with their models (material.normal_law,
  /// material.slip_rule, material.friction_normal, capillary.rupture, capillary.formation):
  /// what the force pass reads, as it is (ForceParams::law).
  contact::PairLaws law;
  double g_sim = 0;      ///< gravity in simulation units (0 when off)
  double sigma_sim = 0;  ///< surface tension in simulation units
  double tau_c_s = 0;    ///< τc in seconds
  double mass_kg = 0;    ///< m̄ in kg
  bool mu_derived = false;
  bool events_derived = false;  ///< output.events not set: the scenario type's default

  /// Paper protocol values used to say whether a run is shortened.
  static double paper_period();

  /// The scenario's config as its type T (tests and tools that know the scenario);
  /// RuntimeError when the run's scenario has another.
  template <class T>
  const T& scenario_as() const {
    if (const T* c = std::any_cast<T>(&scenario_config)) return *c;
    throw RuntimeError("SimConfig::scenario_as: scenario.type = \"" + scenario + "\" has another config type");
  }
  template <class T>
  T& scenario_as() {
    return const_cast<T&>(static_cast<const SimConfig*>(this)->scenario_as<T>());
  }
};

/// Build and validate. Throws InputError naming the keys involved.
SimConfig resolve(const config::Tree& tree);

/// The derived values to print in the resolved config.
config::Resolved resolved_extras(const SimConfig& c);

}  // namespace wetdem
