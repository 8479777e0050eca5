#include "sim/checkpoint.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstring>

#include "core/error.hpp"
#include "core/hash.hpp"
#include "io/binio.hpp"
#include "io/files.hpp"
#include "sim/simulation.hpp"

namespace wetdem {

namespace {
constexpr char kMagic[8] = {'W', 'E', 'T', 'D', 'E', 'M', 'C', 'K'};
}

// Each piece of state is one field list, visited by the writer (save) and by the reader
// (load) alike, so the two cannot drift apart. `A` is io::FieldWriter or io::FieldReader,
// `S` the struct (const when saving).
template <class A, class S>
void stored_fields(A& a, S& s) {
  a.field("e_kin_trans", s.e_kin_trans);
  a.field("e_kin_rot", s.e_kin_rot);
  a.field("e_el_n", s.e_el_n);
  a.field("e_el_t", s.e_el_t);
  a.field("e_cap", s.e_cap);
  a.field("e_cap_overlap", s.e_cap_overlap);
  a.field("e_grav", s.e_grav);
  a.field("n_contacts", s.n_contacts);
  a.field("n_bridges", s.n_bridges);
  a.field("max_overlap", s.max_overlap);
}

template <class A, class S>
void ledger_fields(A& a, S& s) {
  a.field("e_w", s.e_w);
  a.field("e_bb", s.e_bb);
  a.field("e_bf", s.e_bf);
  a.field("damp_n", s.damp_n);
  a.field("damp_t", s.damp_t);
  a.field("slip", s.slip);
  a.field("formed", s.formed);
  a.field("ruptured", s.ruptured);
}

// StepTotals has its own field list (contact/step_totals.hpp).
template <class A, class S>
void totals_fields(A& a, S& s) {
  StepTotals::for_each_field([&](const char* name, auto& v) { a.field(name, v); }, s);
}

template <class A, class S>
void sample_fields(A& a, S& s) {
  a.field("p1", s.p1);
  a.field("p2", s.p2);
  a.field("p_cf", s.p_cf);
  a.field("p_stress", s.p_stress);
  a.field("sxx", s.sxx);
  a.field("sxy", s.sxy);
  a.field("syy", s.syy);
  a.field("gap", s.gap);
  a.field("n_contacts", s.n_contacts);
  a.field("n_bridges", s.n_bridges);
}

template <class A, class S>
void cycle_state_fields(A& a, S& s) {
  a.field("active", s.active);
  a.field("cycle", s.cycle);
  a.field("start_step", s.start_step);
  a.field("phase", s.phase);
  a.section("start");
  stored_fields(a, s.start);
  a.section("sums");
  a.field("e_w", s.e_w);
  a.field("e_bb", s.e_bb);
  a.field("e_bf", s.e_bf);
  a.field("damp_n", s.damp_n);
  a.field("damp_t", s.damp_t);
  a.field("slip", s.slip);
  a.field("formed", s.formed);
  a.field("ruptured", s.ruptured);
  sample_fields(a, s.sum);
  a.field("nc_sum", s.nc_sum);
  a.field("nb_sum", s.nb_sum);
  a.field("n_samples", s.n_samples);
  a.field("d2_sum", s.d2_sum);
  a.field("d2_n", s.d2_n);
  a.field("nb_last", s.nb_last);
  a.field("nb_drops", s.nb_drops);
}

template <class A, class S>
void bin_fields(A& a, S& s) {
  a.field("e_bb", s.e_bb);
  a.field("e_w", s.e_w);
  a.field("e_l_direct", s.e_l_direct);
  a.field("n_ruptured", s.n_ruptured);
  a.field("n_formed", s.n_formed);
  a.field("steps", s.steps);
  a.field("d2_sum", s.d2_sum);
  a.field("d2_n", s.d2_n);
  a.field("pcf_sum", s.pcf_sum);
  a.field("n_samples", s.n_samples);
}

/// The profiles' accumulators (output.profiles; diag/profiles.hpp).
template <class A, class S>
void profile_fields(A& a, S& s) {
  a.field("active", s.active);
  a.field("periodic", s.periodic);
  a.field("y0", s.y0);
  a.field("ly", s.ly);
  a.field("lx", s.lx);
  a.field("e_damp_n", s.e_dn);
  a.field("e_damp_t", s.e_dt);
  a.field("e_slip", s.e_sl);
  a.field("e_bb", s.e_bb);
  a.field("n_ruptured", s.n_rup);
  a.field("area", s.area);
  a.field("mass", s.mass);
  a.field("mvx", s.mvx);
  a.field("mvy", s.mvy);
  a.field("mvxvy", s.mvxvy);
  a.field("mvyvy", s.mvyvy);
  a.field("vir_xy", s.vir_xy);
  a.field("vir_yy", s.vir_yy);
  a.field("n_samples", s.n_samples);
}

/// profiles.alpha's accumulators (a section of its own after the profiles').
template <class A, class S>
void profile_alpha_fields(A& a, S& s) {
  a.field("e_damp_n", s.a_dn);
  a.field("e_damp_t", s.a_dt);
  a.field("e_slip", s.a_sl);
  a.field("e_bb", s.a_bb);
  a.field("n_ruptured", s.a_rup);
}

/// profiles.map's accumulators (a section of its own after profiles_alpha).
template <class A, class S>
void profile_map_fields(A& a, S& s) {
  a.field("x0", s.x0);
  a.field("periodic_x", s.periodic_x);
  a.field("nx", s.nx);
  a.field("e_damp_n", s.m_dn);
  a.field("e_damp_t", s.m_dt);
  a.field("e_slip", s.m_sl);
  a.field("e_bb", s.m_bb);
  a.field("n_ruptured", s.m_rup);
  a.field("area", s.m_area);
  a.field("mass", s.m_mass);
  a.field("mvx", s.m_mvx);
  a.field("mvy", s.m_mvy);
}

/// The pairs' own sums at their last deposit (a section of its own after profiles_map),
/// indexed like the checkpoint's pair list, and the own sums themselves (PairList::own_*:
/// without output.dissipation nothing else keeps them).
template <class A, class S, class V>
void profile_deposited_fields(A& a, S& s, V& own_dn, V& own_dt, V& own_sl) {
  a.field("slot", s.pend_slot);
  a.field("any", s.pend_any);
  a.field("stale", s.stale);
  a.field("dep_e_damp_n", s.dep_dn);
  a.field("dep_e_damp_t", s.dep_dt);
  a.field("dep_e_slip", s.dep_sl);
  a.field("own_e_damp_n", own_dn);
  a.field("own_e_damp_t", own_dt);
  a.field("own_e_slip", own_sl);
}

/// What a checkpoint says of the pairs' pending profile sums: its own sums (profiles_deposited),
/// or the sums of the earlier layout (profiles_pending: each pair's losses not yet deposited).
struct ProfilePairSums {
  bool present = false, legacy = false;
  std::array<std::vector<double>, 3> own;   ///< profiles_deposited: PairList::own_*
  std::vector<double> dn, dt, sl, bb, rup;  ///< profiles_pending
};

void load_profile_pairs(io::FieldReader& r, Profiles::State& s, ProfilePairSums& ps) {
  if (r.next_is("profiles_deposited")) {
    r.section("profiles_deposited");
    ps.present = true;
    profile_deposited_fields(r, s, ps.own[0], ps.own[1], ps.own[2]);
  } else if (r.next_is("profiles_pending")) {
    r.section("profiles_pending");
    ps.present = ps.legacy = true;
    r.field("slot", s.pend_slot);
    r.field("any", s.pend_any);
    r.field("e_damp_n", ps.dn);
    r.field("e_damp_t", ps.dt);
    r.field("e_slip", ps.sl);
    r.field("e_bb", ps.bb);
    r.field("n_ruptured", ps.rup);
  }
}

/// The fine cells of the profiles (a section of its own after profiles_deposited).
template <class A, class S>
void profile_fine_fields(A& a, S& s) {
  a.field("cells", s.fine_cells);
  a.field("sums", s.fine);
}

/// The α-bin, map, pair-sum and fine sections, written only when on and in use (a
/// checkpoint without them is the one of before).
template <class S>
void save_profile_extras(io::FieldWriter& w, S& s, const PairList& pl) {
  if (!s.a_dn.empty()) {
    w.section("profiles_alpha");
    profile_alpha_fields(w, s);
  }
  if (!s.m_dn.empty()) {
    w.section("profiles_map");
    profile_map_fields(w, s);
  }
  if (!s.dep_dn.empty()) {
    w.section("profiles_deposited");
    profile_deposited_fields(w, s, pl.own_damp_n, pl.own_damp_t, pl.own_slip);
  }
  if (!s.fine.empty()) {
    w.section("profiles_fine");
    profile_fine_fields(w, s);
  }
}

/// The sections of save_profile_extras, where present, checked against the run's keys.
template <class S>
void load_profile_extras(io::FieldReader& r, S& s, ProfilePairSums& ps, const ProfileParams& par, bool check) {
  if (r.next_is("profiles_alpha")) {
    r.section("profiles_alpha");
    profile_alpha_fields(r, s);
  }
  if (r.next_is("profiles_map")) {
    r.section("profiles_map");
    profile_map_fields(r, s);
  }
  load_profile_pairs(r, s, ps);
  if (r.next_is("profiles_fine")) {
    r.section("profiles_fine");
    profile_fine_fields(r, s);
    if (s.fine.size() != Profiles::kFineFields * s.fine_cells)
      throw InputError("checkpoint: the profiles' fine cells do not match their count (corrupted)");
  }
  if (!check || !s.active) return;
  const auto nb = static_cast<std::size_t>(par.bins);
  const std::size_t na = static_cast<std::size_t>(2 * par.alpha_bins) * nb;
  const std::size_t nm = par.map ? static_cast<std::size_t>(std::max<std::int64_t>(0, s.nx)) * nb : 0;
  bool bad = par.map && s.nx < 1;
  for (const auto* v : {&s.a_dn, &s.a_dt, &s.a_sl, &s.a_bb, &s.a_rup}) bad = bad || v->size() != na;
  for (const auto* v : {&s.m_dn, &s.m_dt, &s.m_sl, &s.m_bb, &s.m_rup, &s.m_area, &s.m_mass, &s.m_mvx, &s.m_mvy})
    bad = bad || v->size() != nm;
  if (bad)
    throw InputError(
        "checkpoint: its α-bin profiles or maps do not match the run's profiles.alpha, profiles.map and "
        "profiles.bins: it belongs to another run");
}

/// The particle arrays.
template <class A, class P>
void particle_fields(A& a, P& p) {
  a.field("x", p.x);
  a.field("y", p.y);
  a.field("vx", p.vx);
  a.field("vy", p.vy);
  a.field("omega", p.omega);
  a.field("fx", p.fx);
  a.field("fy", p.fy);
  a.field("torque", p.tq);
  a.field("d", p.d);
  a.field("m", p.m);
  a.field("inv_m", p.inv_m);
  a.field("inv_I", p.inv_I);
  a.field("group", p.group);
  a.field("wall", p.wall);
  a.field("id", p.id);
}

/// The pair list: topology, per-pair constants, history and the block scatter structure
/// (neighbor/pair_list.hpp). The one place that knows which arrays a PairList holds.
template <class A, class L>
void pair_list_fields(A& a, L& l) {
  a.section("pair_list");
  a.field("i", l.i);
  a.field("j", l.j);
  a.field("dsum_half", l.dsum_half);
  a.field("m_red", l.m_red);
  a.field("cap_d", l.cap_d);
  a.field("cap_f0", l.cap_f0);
  a.field("cap_k", l.cap_k);
  a.field("s_max", l.s_max);
  a.field("ec_smax", l.ec_smax);
  a.field("xi", l.xi);
  a.field("fdn", l.fdn);
  a.field("fdt", l.fdt);
  a.field("flags", l.flags);
  a.field("block_rows", l.block_rows);
  a.field("block_pair_begin", l.block_pair_begin);
  a.field("spill_slot", l.spill_slot);
  a.field("spill_order", l.spill_order);
  a.field("spill_target", l.spill_target);
  a.field("spill_pair", l.spill_pair);
  a.field("spill_block_begin", l.spill_block_begin);
  a.field("n_spill", l.n_spill);
}

void save_pair_list(io::FieldWriter& w, const PairList& l) {
  pair_list_fields(w, l);
}

/// Reads and checks a pair list of a system of `n` particles.
PairList load_pair_list(io::FieldReader& r, std::size_t n) {
  PairList l;
  pair_list_fields(r, l);
  const std::size_t np = l.i.size();
  for (const auto* v :
       {&l.dsum_half, &l.m_red, &l.cap_d, &l.cap_f0, &l.cap_k, &l.s_max, &l.ec_smax, &l.xi, &l.fdn, &l.fdt})
    if (v->size() != np) throw InputError("checkpoint: inconsistent pair arrays");
  if (l.j.size() != np || l.flags.size() != np || l.spill_slot.size() != np)
    throw InputError("checkpoint: inconsistent pair arrays");
  for (std::size_t q = 0; q < np; ++q)
    if (l.i[q] < 0 || l.j[q] < 0 || static_cast<std::size_t>(l.i[q]) >= n || static_cast<std::size_t>(l.j[q]) >= n)
      throw InputError("checkpoint: pair list refers to particles that do not exist");
  if (l.block_rows != static_cast<std::int32_t>(par::block_rows(n)))
    throw InputError("checkpoint: the pair list's row blocks do not match its particles (corrupted)");
  return l;
}

struct CheckpointIO {
  static void save(io::FieldWriter& w, const Simulation& s) {
    w.section("counters");
    w.field("step", s.step_);
    w.field("last_sample_step", s.last_sample_step_);
    w.section("particles");
    w.field("n_system", static_cast<std::uint64_t>(s.p_.n_system));
    particle_fields(w, s.p_);
    save_pair_list(w, s.pl_);
    w.section("neighbor");
    w.field("ref_x", s.nb_.ref_x());
    w.field("ref_y", s.nb_.ref_y());
    w.field("le_travel_at_build", s.nb_.travel_at_build());
    w.field("builds", s.nb_.stats().builds);
    w.field("sorts", s.nb_.stats().sorts);
    w.section("scenario");
    w.field("type", std::string(s.scen_->type()));
    s.scen_->save(w);
    w.section("cycle_stats");
    cycle_state_fields(w, s.stats_.state());
    w.field("n_bins", static_cast<std::uint64_t>(s.stats_.bins().size()));
    for (const auto& b : s.stats_.bins()) bin_fields(w, b);
    w.section("ledger");
    ledger_fields(w, s.ledger_);
    w.section("stored_at_start");
    stored_fields(w, s.stored0_);
    w.section("last_totals");
    totals_fields(w, s.last_tot_);
    w.section("rng");
    const auto& rs = s.rng_.state();
    w.field("state", std::vector<std::uint64_t>(rs.begin(), rs.end()));
    w.section("d2min");
    w.field("active", s.d2_.active);
    w.field("start_step", s.d2_.start_step);
    w.field("x0", s.d2_.x0);
    w.field("y0", s.d2_.y0);
    w.field("last", s.d2_last_);
    w.section("bridge_events");
    std::vector<std::uint64_t> keys;
    std::vector<std::int64_t> births;
    s.events_.births(keys, births);
    w.field("pairs", keys);
    w.field("births", births);
    if (s.prof_) {  // only with output.profiles: the checkpoint of a run without it is unchanged
      w.section("profiles");
      profile_fields(w, s.prof_->state());
      save_profile_extras(w, s.prof_->state(), s.pl_);
    }
    if (s.shares_.on) save_shares(w, s.shares_, s.pl_);
  }

  /// output.dissipation (diag/dissipation.hpp): the shares by id and each pair's own losses,
  /// a last section written only when on (a checkpoint without it is the one of before).
  static void save_shares(io::FieldWriter& w, const LossShares& sh, const PairList& pl) {
    w.section("dissipation");
    w.field("flushed", sh.flushed);
    const auto own = own_loss_arrays(pl);
    for (std::size_t c = 0; c < LossShares::kOwnChannels; ++c)
      w.field(std::string("own_") + LossShares::kNames[c], *own[c]);
  }

  static constexpr std::size_t kAnySize = static_cast<std::size_t>(-1);
  /// The section of save_shares, when the checkpoint has one (false: none), checked against
  /// `n_ids` particle ids (kAnySize: not checked) and `n_pairs` pairs.
  static bool load_shares(io::FieldReader& r, LossShares& sh, std::array<std::vector<double>, 3>& own,
                          std::size_t n_ids, std::size_t n_pairs) {
    if (!r.next_is("dissipation")) return false;  // a look ahead: nothing is consumed
    r.section("dissipation");
    r.field("flushed", sh.flushed);
    for (std::size_t c = 0; c < LossShares::kOwnChannels; ++c)
      r.field(std::string("own_") + LossShares::kNames[c], own[c]);
    bool bad = sh.flushed.size() % LossShares::kChannels != 0 || (n_ids != kAnySize && sh.n_ids() != n_ids);
    for (const auto& v : own) bad = bad || v.size() != n_pairs;
    if (bad) throw InputError("checkpoint: inconsistent dissipation arrays (corrupted)");
    sh.on = true;
    return true;
  }

  /// The particle arrays (after the step counters), checked for consistency.
  static Particles read_particles(io::FieldReader& r) {
    Particles p;
    r.section("particles");
    const auto ns = r.get<std::uint64_t>("n_system");
    particle_fields(r, p);
    const std::size_t n = p.x.size();
    for (const auto* v : {&p.y, &p.vx, &p.vy, &p.omega, &p.fx, &p.fy, &p.tq, &p.d, &p.m, &p.inv_m, &p.inv_I})
      if (v->size() != n) throw InputError("checkpoint: inconsistent particle arrays (corrupted)");
    if (p.group.size() != n || p.wall.size() != n || p.id.size() != n || ns > n)
      throw InputError("checkpoint: inconsistent particle arrays (corrupted)");
    for (const Group g : p.group)
      if (g != Group::system && g != Group::fixed && g != Group::driven)
        throw InputError("checkpoint: unknown particle group (corrupted)");
    p.n_system = static_cast<std::size_t>(ns);
    return p;
  }

  static void read_counters(io::FieldReader& r, std::int64_t& step, std::int64_t& last_sample_step) {
    r.section("counters");
    r.field("step", step);
    r.field("last_sample_step", last_sample_step);
  }

  static std::vector<ParticleSpec> specs(io::FieldReader& r) {
    std::int64_t step = 0, last = 0;
    read_counters(r, step, last);
    const Particles p = read_particles(r);
    const std::size_t n = p.size();
    std::vector<ParticleSpec> out(n);
    std::vector<bool> seen(n, false);
    for (std::size_t k = 0; k < n; ++k) {
      const auto id = p.id[k];
      if (id < 0 || static_cast<std::size_t>(id) >= n || seen[static_cast<std::size_t>(id)])
        throw InputError("checkpoint: particle ids are not 0 … n−1 (corrupted)");
      seen[static_cast<std::size_t>(id)] = true;
      ParticleSpec& q = out[static_cast<std::size_t>(id)];
      q.x = p.x[k];
      q.y = p.y[k];
      q.vx = p.vx[k];
      q.vy = p.vy[k];
      q.omega = p.omega[k];
      q.d = p.d[k];
      q.group = p.group[k];
      q.wall = p.wall[k];
    }
    return out;
  }

  /// `new_run`: only the particles, the pair list, the neighbour references and the
  /// scenario's state are taken (Simulation::start_as_new_run resets the rest); the
  /// statistics may then have another layout (analysis.alpha_bins).
  static void load(io::FieldReader& r, Simulation& s, bool new_run = false) {
    std::int64_t step = 0, last_sample_step = 0;
    read_counters(r, step, last_sample_step);
    Particles p = read_particles(r);
    const std::size_t n = p.size();
    if (n != s.p_.size() || p.n_system != s.p_.n_system)
      throw InputError(
          fmt::format("checkpoint: it holds {} particles ({} system), the run's config builds {} ({} system): "
                      "it belongs to another run",
                      n, p.n_system, s.p_.size(), s.p_.n_system));
    PairList l = load_pair_list(r, n);
    std::vector<double> rx, ry;
    double travel = 0;
    NeighborBuilder::Stats nst;
    r.section("neighbor");
    r.field("ref_x", rx);
    r.field("ref_y", ry);
    r.field("le_travel_at_build", travel);
    r.field("builds", nst.builds);
    r.field("sorts", nst.sorts);
    r.section("scenario");
    const auto type = r.get<std::string>("type");
    if (type != s.scen_->type())
      throw InputError(
          fmt::format("checkpoint: it holds a \"{}\" scenario, the run's config builds \"{}\": it belongs to "
                      "another run",
                      type, s.scen_->type()));
    std::unique_ptr<Scenario> scen = s.scen_->clone();
    scen->load(r);
    CycleStats::State cst;
    r.section("cycle_stats");
    cycle_state_fields(r, cst);
    const auto nbins = r.get<std::uint64_t>("n_bins");
    if (!new_run && nbins != s.stats_.bins().size())
      throw InputError("checkpoint: statistics layout differs from the run's config: it belongs to another run");
    std::vector<CycleStats::Acc> bins(static_cast<std::size_t>(nbins));
    for (auto& b : bins) bin_fields(r, b);
    Ledger led;
    r.section("ledger");
    ledger_fields(r, led);
    Stored st0;
    r.section("stored_at_start");
    stored_fields(r, st0);
    StepTotals lt;
    r.section("last_totals");
    totals_fields(r, lt);
    r.section("rng");
    const auto rngv = r.get<std::vector<std::uint64_t>>("state");
    if (rngv.size() != 4) r.bad("state", "is not a generator state");
    Simulation::D2State d2;
    std::vector<double> d2last;
    r.section("d2min");
    r.field("active", d2.active);
    r.field("start_step", d2.start_step);
    r.field("x0", d2.x0);
    r.field("y0", d2.y0);
    r.field("last", d2last);
    std::vector<std::uint64_t> ev_keys;
    std::vector<std::int64_t> ev_births;
    r.section("bridge_events");
    r.field("pairs", ev_keys);
    r.field("births", ev_births);
    Profiles::State prof;
    ProfilePairSums prof_pairs;
    const bool has_prof = r.next_is("profiles");
    if (has_prof) {
      r.section("profiles");
      profile_fields(r, prof);
      load_profile_extras(r, prof, prof_pairs, s.prof_ ? s.prof_->params() : ProfileParams{}, !new_run && s.prof_);
    }
    if (!new_run && has_prof != s.prof_.has_value())
      throw InputError(
          fmt::format("checkpoint: it was written {} output.profiles, the run's config has it {}: it "
                      "belongs to another run",
                      has_prof ? "with" : "without", s.prof_ ? "on" : "off"));
    if (has_prof && prof.active && !new_run)
      for (const auto* v : {&prof.e_dn, &prof.e_dt, &prof.e_sl, &prof.e_bb, &prof.n_rup, &prof.area, &prof.mass,
                            &prof.mvx, &prof.mvy, &prof.mvxvy, &prof.mvyvy, &prof.vir_xy, &prof.vir_yy})
        if (v->size() != static_cast<std::size_t>(s.cfg_.profile.bins))
          throw InputError(
              "checkpoint: the profiles' bins differ from the run's profiles.bins: it belongs to another "
              "run");
    LossShares shares;
    std::array<std::vector<double>, 3> own;
    const bool has_shares =
        load_shares(r, shares, own, !new_run && s.shares_.on ? s.shares_.n_ids() : kAnySize, l.size());
    if (!new_run && has_shares != s.shares_.on)
      throw InputError(
          fmt::format("checkpoint: it was written with output.dissipation = {}, the run's config has {}: "
                      "it belongs to another run",
                      has_shares, s.shares_.on));
    if (r.raw().left() != 0) throw InputError("checkpoint: unexpected data after the state (corrupted)");
    for (const auto* v :
         {&prof.dep_dn, &prof.dep_dt, &prof.dep_sl, &prof_pairs.own[0], &prof_pairs.own[1], &prof_pairs.own[2],
          &prof_pairs.dn, &prof_pairs.dt, &prof_pairs.sl, &prof_pairs.bb, &prof_pairs.rup})
      if (!v->empty() && v->size() != l.size())
        throw InputError("checkpoint: the profiles' pending pair sums do not match its pair list (corrupted)");
    if (prof_pairs.present && !prof_pairs.legacy &&
        (prof.dep_dn.size() != prof.dep_dt.size() || prof.dep_dn.size() != prof.dep_sl.size() ||
         prof_pairs.own[0].size() != l.size() || prof_pairs.own[1].size() != l.size() ||
         prof_pairs.own[2].size() != l.size()))
      throw InputError("checkpoint: the profiles' pending pair sums do not match its pair list (corrupted)");
    if (rx.size() != n || ry.size() != n || d2.x0.size() != d2.y0.size() || ev_keys.size() != ev_births.size())
      throw InputError("checkpoint: inconsistent array sizes (corrupted)");
    if (step < 0 || last_sample_step < 0 || last_sample_step > step)
      throw InputError("checkpoint: corrupted step counters");

    // everything parsed: commit
    if (new_run) {
      s.p_ = std::move(p);
      s.pl_ = std::move(l);
      s.pl_.own_losses = s.shares_.on || s.prof_.has_value();  // this run's own sums (zero: a new run)
      for (auto* v : own_loss_arrays(s.pl_)) v->assign(s.pl_.own_losses ? s.pl_.size() : 0, 0.0);
      s.nb_.set_reference(std::move(rx), std::move(ry));
      s.scen_ = std::move(scen);
      s.dom_ = s.scen_->domain();
      s.scratch_.resize(s.pl_);
      return;
    }
    s.step_ = step;
    s.last_sample_step_ = last_sample_step;
    s.p_ = std::move(p);
    s.pl_ = std::move(l);
    s.nb_.set_reference(std::move(rx), std::move(ry), travel);
    s.nb_.stats() = nst;
    s.scen_ = std::move(scen);
    s.dom_ = s.scen_->domain();
    s.stats_.state() = cst;
    s.stats_.bins() = std::move(bins);
    s.ledger_ = led;
    s.stored0_ = st0;
    s.last_tot_ = lt;
    s.rng_.set_state({rngv[0], rngv[1], rngv[2], rngv[3]});
    s.d2_ = std::move(d2);
    s.d2_last_ = std::move(d2last);
    s.events_.set_births(ev_keys, ev_births);
    s.events_.clear_fresh();
    if (has_shares) {
      s.shares_ = std::move(shares);
      s.pl_.own_losses = true;
      const auto dst = own_loss_arrays(s.pl_);
      for (std::size_t c = 0; c < LossShares::kOwnChannels; ++c) *dst[c] = std::move(own[c]);
    }
    if (s.prof_) commit_profile_pairs(s, std::move(prof), std::move(prof_pairs), has_shares);
    s.scratch_.resize(s.pl_);
  }

  /// The profiles' state, with their pair sums: the own sums of the profiles' section where
  /// the shares' section has none; a checkpoint of the earlier layout (each pair's pending
  /// losses) read as own sums that far above their marks, its ruptures deposited now.
  static void commit_profile_pairs(Simulation& s, Profiles::State prof, ProfilePairSums ps, bool has_shares) {
    PairList& pl = s.pl_;
    const std::size_t np = pl.size();
    pl.own_losses = true;
    const auto own = own_loss_arrays(pl);
    if (!ps.legacy) {
      if (!has_shares)
        for (std::size_t c = 0; c < 3; ++c) *own[c] = ps.present ? std::move(ps.own[c]) : std::vector<double>(np, 0.0);
      if (!ps.present) {  // none: nothing was pending
        prof.dep_dn = pl.own_damp_n;
        prof.dep_dt = pl.own_damp_t;
        prof.dep_sl = pl.own_slip;
      }
      s.prof_->state() = std::move(prof);
      return;
    }
    const std::vector<double>* pend[3] = {&ps.dn, &ps.dt, &ps.sl};
    std::vector<double>* dep[3] = {&prof.dep_dn, &prof.dep_dt, &prof.dep_sl};
    for (std::size_t c = 0; c < 3; ++c) {
      if (!has_shares) own[c]->assign(np, 0.0);
      const std::vector<double>& pc = *pend[c];
      dep[c]->resize(np);
      for (std::size_t q = 0; q < np; ++q) (*dep[c])[q] = (*own[c])[q] - (pc.empty() ? 0.0 : pc[q]);
    }
    s.prof_->state() = std::move(prof);
    for (std::size_t q = 0; q < np; ++q) {
      const double bb = ps.bb.empty() ? 0.0 : ps.bb[q], nr = ps.rup.empty() ? 0.0 : ps.rup[q];
      if (bb != 0.0 || nr != 0.0) s.prof_->deposit_pair(s.p_, pl, s.dom_, q, 0.0, 0.0, 0.0, bb, nr);
    }
  }
};

namespace {

template <class A, class R>
void runner_fields(A& a, R& rs) {
  a.section("runner");
  a.field("config_text", rs.config_text);
  a.field("run_id", rs.run_id);
  a.field("off_timeseries", rs.off_timeseries);
  a.field("off_cycles", rs.off_cycles);
  a.field("off_bins", rs.off_bins);
  a.field("off_snap_index", rs.off_snap_index);
  a.field("off_dump", rs.off_dump);
  a.field("off_events", rs.off_events);
  a.field("snapshot_count", rs.snapshot_count);
  a.field("wall_seconds", rs.wall_seconds);
  a.field("at_end", rs.at_end);
  a.field("end_off_timeseries", rs.end_off_timeseries);
  a.field("end_off_cycles", rs.end_off_cycles);
  a.field("end_off_bins", rs.end_off_bins);
  a.field("end_off_snap_index", rs.end_off_snap_index);
  a.field("end_off_dump", rs.end_off_dump);
  a.field("end_off_events", rs.end_off_events);
  a.field("end_snapshot_count", rs.end_snapshot_count);
  a.field("end_rows_pending", rs.end_rows_pending);
  if constexpr (io::reads<A>) rs.profiles = a.next_is("off_profiles");
  if (rs.profiles) {  // only a run that writes profiles.csv
    a.field("off_profiles", rs.off_profiles);
    a.field("end_off_profiles", rs.end_off_profiles);
  }
  if constexpr (io::reads<A>) rs.profiles_alpha = a.next_is("off_profiles_alpha");
  if (rs.profiles_alpha) {  // only a run that writes profiles_alpha.csv
    a.field("off_profiles_alpha", rs.off_profiles_alpha);
    a.field("end_off_profiles_alpha", rs.end_off_profiles_alpha);
  }
}

constexpr std::size_t kHead = 8 + 4 + 4 + 8;  // magic, version, reserved, payload bytes

/// Read and verify the whole file; returns the payload.
std::string read_verified(const std::string& path) {
  if (!io::file_exists(path))
    throw InputError(
        fmt::format("no checkpoint at '{}': nothing to resume (a run writes one every checkpoint.every steps, "
                    "on SIGINT/SIGTERM and at its end)",
                    path));
  const std::string f = io::read_file(path);
  if (f.size() < 8 || std::memcmp(f.data(), kMagic, 8) != 0)
    throw InputError(fmt::format(
        "'{}' is not a wetdem checkpoint (it does not start with \"WETDEMCK\"); refusing to load it", path));
  if (f.size() < kHead + 8)
    throw InputError(fmt::format(
        "checkpoint '{}' is truncated ({} bytes, shorter than its header); refusing to load it", path, f.size()));
  std::uint32_t version;
  std::memcpy(&version, f.data() + 8, 4);
  if (version != kCheckpointVersion)
    throw InputError(
        fmt::format("'{}' is a version-{} checkpoint; this wetdem ({}) reads version {} only (the supported "
                    "one): resume it with the wetdem that wrote it, or start the run again",
                    path, version, WETDEM_VERSION, kCheckpointVersion));
  std::uint64_t size;
  std::memcpy(&size, f.data() + 16, 8);
  if (size != f.size() - kHead - 8)
    throw InputError(
        fmt::format("checkpoint '{}' is truncated or corrupted ({} payload bytes announced, {} present); "
                    "refusing to load it",
                    path, size, f.size() - kHead - 8));
  std::uint64_t sum;
  std::memcpy(&sum, f.data() + kHead + size, 8);
  Fnv1a h;
  h.add(f.data(), kHead + static_cast<std::size_t>(size));
  if (h.value() != sum)
    throw InputError(fmt::format("checkpoint '{}' is corrupted (checksum mismatch); refusing to load it", path));
  return f.substr(kHead, static_cast<std::size_t>(size));
}

}  // namespace

void write_checkpoint(const std::string& path, const Simulation& sim, const RunnerState& rs) {
  // The header announces the payload's length: a first pass counts it without keeping any
  // byte, the second passes the file to disk as it is made (a large pack's checkpoint is
  // never held whole in memory), hashing header and payload on the way.
  io::FieldWriter count(io::BinWriter::counter());
  runner_fields(count, rs);
  CheckpointIO::save(count, sim);
  const std::uint64_t size = count.raw().size();
  io::AtomicFile file(path, /*sync_dir=*/true);
  Fnv1a h;
  io::FieldWriter w(io::BinWriter(file.out(), h));
  const std::uint32_t version = kCheckpointVersion, reserved = 0;
  w.raw().bytes(kMagic, 8);
  w.raw().pod(version);
  w.raw().pod(reserved);
  w.raw().pod(size);
  runner_fields(w, rs);
  CheckpointIO::save(w, sim);
  if (w.raw().size() != kHead + size)
    throw RuntimeError(fmt::format("internal: checkpoint '{}': {} payload bytes counted, {} written", path, size,
                                   w.raw().size() - kHead));
  const std::uint64_t sum = h.value();
  file.out().bytes(&sum, 8);
  file.commit();
}

RunnerState read_checkpoint_header(const std::string& path) {
  const std::string payload = read_verified(path);
  io::BinReader b(payload.data(), payload.size(), "checkpoint '" + path + "'");
  io::FieldReader r(b, "checkpoint '" + path + "'");
  RunnerState rs;
  runner_fields(r, rs);
  return rs;
}

std::int64_t read_checkpoint_step(const std::string& path) {
  const std::string payload = read_verified(path);
  io::BinReader b(payload.data(), payload.size(), "checkpoint '" + path + "'");
  io::FieldReader r(b, "checkpoint '" + path + "'");
  RunnerState rs;
  runner_fields(r, rs);
  std::int64_t step = 0, last = 0;
  CheckpointIO::read_counters(r, step, last);
  return step;
}

std::vector<ParticleSpec> read_checkpoint_particles(const std::string& path) {
  const std::string payload = read_verified(path);
  io::BinReader b(payload.data(), payload.size(), "checkpoint '" + path + "'");
  io::FieldReader r(b, "checkpoint '" + path + "'");
  RunnerState rs;
  runner_fields(r, rs);
  return CheckpointIO::specs(r);
}

void load_checkpoint_as_new_run(const std::string& path, Simulation& sim) {
  const std::string payload = read_verified(path);
  io::BinReader b(payload.data(), payload.size(), "checkpoint '" + path + "'");
  io::FieldReader r(b, "checkpoint '" + path + "'");
  RunnerState tmp;
  runner_fields(r, tmp);
  CheckpointIO::load(r, sim, /*new_run=*/true);
}

void load_checkpoint(const std::string& path, Simulation& sim, RunnerState& rs) {
  const std::string payload = read_verified(path);
  io::BinReader b(payload.data(), payload.size(), "checkpoint '" + path + "'");
  io::FieldReader r(b, "checkpoint '" + path + "'");
  RunnerState tmp;
  runner_fields(r, tmp);
  CheckpointIO::load(r, sim);
  rs = tmp;
}

}  // namespace wetdem
