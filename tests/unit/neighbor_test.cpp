// The Verlet list against brute force, history across rebuilds and spatial sorting,
// and the block/spill structure that makes the threaded force pass deterministic.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "core/rng.hpp"
#include "neighbor/pair_list.hpp"
#include "support/test_support.hpp"

using namespace wetdem;

namespace {

std::set<std::pair<std::int32_t, std::int32_t>> brute_force(const Particles& p, const Domain& dom, double extra) {
  std::set<std::pair<std::int32_t, std::int32_t>> s;
  for (std::size_t a = 0; a < p.size(); ++a)
    for (std::size_t b = a + 1; b < p.size(); ++b) {
      if (p.group[a] != Group::system && p.group[b] != Group::system) continue;
      double dx = p.x[a] - p.x[b], dy = p.y[a] - p.y[b];
      dom.min_image(dx, dy);
      const double c = 0.5 * (p.d[a] + p.d[b]) + extra;
      if (dx * dx + dy * dy < c * c) s.insert({std::min(p.id[a], p.id[b]), std::max(p.id[a], p.id[b])});
    }
  return s;
}

std::set<std::pair<std::int32_t, std::int32_t>> listed(const Particles& p, const PairList& pl) {
  std::set<std::pair<std::int32_t, std::int32_t>> s;
  for (std::size_t q = 0; q < pl.size(); ++q) {
    EXPECT_LT(pl.i[q], pl.j[q]);
    const auto a = p.id[pl.i[q]], b = p.id[pl.j[q]];
    s.insert({std::min(a, b), std::max(a, b)});
  }
  return s;
}

Particles random_particles(std::uint64_t seed, std::size_t n, double lx, double ly, double dmin, double dmax,
                           std::size_t nfixed) {
  Rng rng(seed);
  std::vector<ParticleSpec> specs;
  for (std::size_t k = 0; k < n + nfixed; ++k) {
    ParticleSpec s;
    s.x = rng.uniform(0, lx);
    s.y = rng.uniform(0, ly);
    s.d = rng.uniform(dmin, dmax);
    s.group = k < n ? Group::system : Group::fixed;
    specs.push_back(s);
  }
  return make_particles(specs, MassScaling::d2);
}

/// Every array of two lists equal: rows, constants, history, own losses and blocks.
void expect_same_list(const PairList& a, const PairList& b) {
  EXPECT_EQ(a.i, b.i);
  EXPECT_EQ(a.j, b.j);
  for (auto [x, y] : {std::pair{&a.dsum_half, &b.dsum_half},
                      {&a.m_red, &b.m_red},
                      {&a.cap_d, &b.cap_d},
                      {&a.cap_f0, &b.cap_f0},
                      {&a.cap_k, &b.cap_k},
                      {&a.s_max, &b.s_max},
                      {&a.ec_smax, &b.ec_smax},
                      {&a.xi, &b.xi},
                      {&a.fdn, &b.fdn},
                      {&a.fdt, &b.fdt},
                      {&a.own_damp_n, &b.own_damp_n},
                      {&a.own_damp_t, &b.own_damp_t},
                      {&a.own_slip, &b.own_slip}})
    EXPECT_EQ(*x, *y);
  EXPECT_EQ(a.flags, b.flags);
  EXPECT_EQ(a.block_pair_begin, b.block_pair_begin);
  EXPECT_EQ(a.spill_slot, b.spill_slot);
  EXPECT_EQ(a.spill_order, b.spill_order);
  EXPECT_EQ(a.spill_target, b.spill_target);
  EXPECT_EQ(a.spill_pair, b.spill_pair);
  EXPECT_EQ(a.spill_block_begin, b.spill_block_begin);
  EXPECT_EQ(a.n_spill, b.n_spill);
}

}  // namespace

class VerletVsBruteForce : public ::testing::TestWithParam<std::tuple<bool, double, bool>> {};

TEST_P(VerletVsBruteForce, SamePairs) {
  const auto [periodic, reach, sort] = GetParam();
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Particles p = random_particles(seed, 900, 30.0, 24.0, 0.5, 1.5, periodic ? 0 : 60);
    Domain dom;
    dom.periodic_x = dom.periodic_y = periodic;
    dom.xlo = 0;
    dom.xhi = 30;
    dom.ylo = 0;
    dom.yhi = 24;
    NeighborBuilder nb(0.3, sort);
    PairList pl;
    std::vector<std::int32_t> perm;
    nb.build(p, dom, reach, pl, perm);
    EXPECT_EQ(listed(p, pl), brute_force(p, dom, reach + 0.3)) << "seed " << seed;
    // pairs sorted by (i, j), rows of system particles only
    for (std::size_t q = 1; q < pl.size(); ++q)
      EXPECT_TRUE(pl.i[q - 1] < pl.i[q] || (pl.i[q - 1] == pl.i[q] && pl.j[q - 1] < pl.j[q]));
    for (std::size_t q = 0; q < pl.size(); ++q) EXPECT_EQ(p.group[pl.i[q]], Group::system);
  }
}

INSTANTIATE_TEST_SUITE_P(Configurations, VerletVsBruteForce,
                         ::testing::Values(std::make_tuple(false, 0.0, true), std::make_tuple(false, 0.25, true),
                                           std::make_tuple(true, 0.0, true), std::make_tuple(true, 0.25, false),
                                           std::make_tuple(false, 0.0, false)));

TEST(Verlet, SmallAndMixedPeriodicBoxesListWhatBruteForceFinds) {
  // cells of dmax + reach + skin = 2.05: boxes of 1 to 5 cells across (a cell reached twice,
  // or both through the boundary and not), periodic in x only with walls, in both, and
  // Lees–Edwards at several shifts (whole rows of cells across y from 4 cells on); the
  // particles sorted by cell or not
  const std::vector<double> sides{2.1, 4.5, 6.3, 8.5, 10.5};
  int boxes = 0;
  for (const int kind : {0, 1, 2})
    for (const double lx : sides)
      for (const double ly : sides)
        for (const bool sort : {true, false}) {
          Domain dom;
          dom.periodic_x = true;
          dom.periodic_y = kind != 0;
          dom.lees_edwards = kind == 2;
          dom.xhi = lx;
          dom.yhi = ly;
          dom.le_shift = kind == 2 ? std::fmod(0.37 * lx * (1 + boxes % 3), lx) : 0.0;
          const auto n = static_cast<std::size_t>(1.2 * lx * ly);
          Particles p =
              random_particles(100 + static_cast<std::uint64_t>(boxes), n, lx, ly, 0.5, 1.5, kind == 0 ? n / 4 : 0);
          NeighborBuilder nb(0.3, sort);
          PairList pl;
          std::vector<std::int32_t> perm;
          nb.build(p, dom, 0.25, pl, perm);
          SCOPED_TRACE(fmt::format("kind {} box {} x {} sort {}", kind, lx, ly, sort));
          EXPECT_EQ(listed(p, pl), brute_force(p, dom, 0.25 + 0.3));
          for (std::size_t q = 1; q < pl.size(); ++q)
            EXPECT_TRUE(pl.i[q - 1] < pl.i[q] || (pl.i[q - 1] == pl.i[q] && pl.j[q - 1] < pl.j[q]));
          ++boxes;
        }
  EXPECT_EQ(boxes, 150);
}

TEST(Verlet, TwoThreadsListTheSamePairsInTheSameOrder) {
  // enough system particles that the rows are listed on both threads (pair_list.cpp,
  // par::kRangeMin), in a periodic and an open box
  for (const bool periodic : {false, true}) {
    SCOPED_TRACE(periodic ? "periodic" : "open");
    Domain dom;
    dom.periodic_x = dom.periodic_y = periodic;
    dom.xhi = 110;
    dom.yhi = 90;
    Particles p1 = random_particles(11, 9000, 110.0, 90.0, 0.5, 1.5, periodic ? 0 : 200), p2 = p1;
    NeighborBuilder nb1(0.3, true), nb2(0.3, true);
    PairList l1, l2;
    std::vector<std::int32_t> perm1, perm2;
    nb1.build(p1, dom, 0.2, l1, perm1, 1);
    nb2.build(p2, dom, 0.2, l2, perm2, 2);
    ASSERT_GT(l1.size(), 9000u);
    EXPECT_EQ(perm1, perm2);
    EXPECT_EQ(p1.id, p2.id);
    EXPECT_EQ(l1.i, l2.i);
    EXPECT_EQ(l1.j, l2.j);
    EXPECT_EQ(listed(p2, l2), brute_force(p2, dom, 0.2 + 0.3));
  }
}

TEST(Verlet, TwoThreadsRebuildTheSameListHistoryAndBlocks) {
  // every pass of a rebuild (history kept, spatial sort, constants, history carried, the
  // block scatter) on 2 threads gives what 1 thread gives, with walls and own losses
  Domain dom;
  dom.xhi = 110;
  dom.yhi = 90;
  Particles p0 = random_particles(13, 9000, 110.0, 90.0, 0.5, 1.5, 300);
  NeighborBuilder nb0(0.3, true);
  PairList l0;
  l0.own_losses = true;
  std::vector<std::int32_t> perm0;
  nb0.build(p0, dom, 0.2, l0, perm0, 1);
  // history on every third pair within reach (walls among them), then the particles move
  // less than half the skin
  std::size_t wall_pairs = 0;
  for (std::size_t q = 0; q < l0.size(); q += 3) {
    const double dx = p0.x[l0.i[q]] - p0.x[l0.j[q]], dy = p0.y[l0.i[q]] - p0.y[l0.j[q]];
    if (std::hypot(dx, dy) > l0.dsum_half[q] + 0.2) continue;
    l0.flags[q] |= (q % 2) ? pairflag::contact : (pairflag::contact | pairflag::bridge);
    l0.xi[q] = 1e-3 * static_cast<double>(q);
    l0.fdn[q] = -0.5 * static_cast<double>(q);
    l0.fdt[q] = 0.25 * static_cast<double>(q);
    l0.own_damp_n[q] = 2.0 * static_cast<double>(q);
    l0.own_slip[q] = 3.0 * static_cast<double>(q);
    wall_pairs += (l0.flags[q] & pairflag::wall) ? 1 : 0;
  }
  ASSERT_GT(wall_pairs, 0u);
  Rng rng(4);
  for (std::size_t k = 0; k < p0.n_system; ++k) {
    p0.x[k] += rng.uniform(-0.1, 0.1);
    p0.y[k] += rng.uniform(-0.1, 0.1);  // |Δr| < 0.15: a pair parts by < 0.3, the skin
  }
  Particles p1 = p0, p2 = p0;
  PairList l1 = l0, l2 = l0;
  NeighborBuilder nb1 = nb0, nb2 = nb0;
  std::vector<std::int32_t> perm1, perm2;
  nb1.build(p1, dom, 0.2, l1, perm1, 1);
  nb2.build(p2, dom, 0.2, l2, perm2, 2);
  ASSERT_GT(l1.n_spill, 0);
  EXPECT_EQ(perm1, perm2);
  EXPECT_EQ(p1.id, p2.id);
  EXPECT_EQ(p1.x, p2.x);
  EXPECT_EQ(p1.vx, p2.vx);
  expect_same_list(l1, l2);
  // the history arrived: as many carried pairs, with their sums
  const auto carried = [](const PairList& l) {
    return std::count_if(l.flags.begin(), l.flags.end(),
                         [](std::uint8_t f) { return (f & (pairflag::contact | pairflag::bridge)) != 0; });
  };
  ASSERT_GE(static_cast<std::size_t>(carried(l0)), par::kRangeMin);  // the carry runs on both threads
  EXPECT_EQ(carried(l2), carried(l0));
  double own0 = 0, own2 = 0;
  for (std::size_t q = 0; q < l0.size(); ++q) own0 += l0.own_damp_n[q] + l0.own_slip[q];
  for (std::size_t q = 0; q < l2.size(); ++q) own2 += l2.own_damp_n[q] + l2.own_slip[q];
  EXPECT_DOUBLE_EQ(own2, own0);
  // and a pair torn apart is an error on 2 threads too
  std::size_t q = 0;
  while (q < l2.size() && !(l2.flags[q] & pairflag::contact)) ++q;
  ASSERT_LT(q, l2.size());
  p2.x[static_cast<std::size_t>(l2.i[q])] += 5.0;
  EXPECT_THROW(nb2.build(p2, dom, 0.2, l2, perm2, 2), RuntimeError);
}

TEST(Verlet, ABuilderReusingItsBuffersBuildsWhatAFreshOneBuilds) {
  // a builder keeps its buffers, and the new list the old one's arrays, from build to build:
  // through lists that grow and shrink (reach 0.4, then 0, 0.4, 0.1, 0.4), on 1 and 2 threads, each
  // build equals that of a fresh builder from a list holding only the history (what the
  // build reads), so nothing of an earlier build leaks into a later one
  Domain dom;
  dom.xhi = 110;
  dom.yhi = 90;
  Particles p = random_particles(17, 9000, 110.0, 90.0, 0.5, 1.5, 300);
  NeighborBuilder nb(0.3, true);
  PairList pl;
  pl.own_losses = true;
  std::vector<std::int32_t> perm;
  nb.build(p, dom, 0.4, pl, perm, 2);
  Rng rng(9);
  int step = 0;
  for (const double reach : {0.0, 0.4, 0.1, 0.4}) {
    const int threads = 1 + step % 2;
    SCOPED_TRACE(fmt::format("reach {} threads {}", reach, threads));
    // history on the touching pairs only: they stay listed at any reach
    std::size_t marked = 0;
    // (the others get values no build may keep: the old list's and the seed's differ)
    const auto no_history = [](PairList& l, std::size_t q, double v) {
      for (auto* a : {&l.xi, &l.fdn, &l.fdt, &l.own_damp_n, &l.own_damp_t, &l.own_slip}) (*a)[q] = v;
    };
    for (std::size_t q = 0; q < pl.size(); ++q) {
      pl.flags[q] &= static_cast<std::uint8_t>(~(pairflag::contact | pairflag::bridge));
      const double dx = p.x[pl.i[q]] - p.x[pl.j[q]], dy = p.y[pl.i[q]] - p.y[pl.j[q]];
      if (std::hypot(dx, dy) >= pl.dsum_half[q]) {
        no_history(pl, q, -999.0);
        continue;
      }
      pl.flags[q] |= (q % 2) ? pairflag::contact : (pairflag::contact | pairflag::bridge);
      pl.xi[q] = 1e-3 * static_cast<double>(q + static_cast<std::size_t>(step));
      pl.fdn[q] = -0.5 * static_cast<double>(q);
      pl.fdt[q] = 0.25 * static_cast<double>(q);
      pl.own_damp_n[q] = 2.0 * static_cast<double>(q);
      pl.own_damp_t[q] = 1.5 * static_cast<double>(q);
      pl.own_slip[q] = 3.0 * static_cast<double>(q);
      ++marked;
    }
    ASSERT_GT(marked, 1000u);
    for (std::size_t k = 0; k < p.n_system; ++k) {
      p.x[k] += rng.uniform(-0.035, 0.035);
      p.y[k] += rng.uniform(-0.035, 0.035);
    }
    PairList seed;  // what the build reads of the old list, in fresh arrays
    seed.own_losses = true;
    seed.i = pl.i;
    seed.j = pl.j;
    seed.flags = pl.flags;
    seed.xi = pl.xi;
    seed.fdn = pl.fdn;
    seed.fdt = pl.fdt;
    seed.own_damp_n = pl.own_damp_n;
    seed.own_damp_t = pl.own_damp_t;
    seed.own_slip = pl.own_slip;
    for (std::size_t q = 0; q < seed.size(); ++q)
      if (!(seed.flags[q] & (pairflag::contact | pairflag::bridge))) no_history(seed, q, 12345.0);
    Particles pf = p;
    NeighborBuilder fresh(0.3, true);
    std::vector<std::int32_t> perm_f;
    nb.build(p, dom, reach, pl, perm, threads);
    fresh.build(pf, dom, reach, seed, perm_f, threads);
    ASSERT_GT(pl.n_spill, 0);
    EXPECT_EQ(perm, perm_f);
    EXPECT_EQ(p.id, pf.id);
    expect_same_list(pl, seed);
    EXPECT_EQ(listed(p, pl), brute_force(p, dom, reach + 0.3));
    ++step;
  }
}

TEST(Verlet, RebuildTriggerIsHalfTheSkin) {
  Particles p = random_particles(7, 100, 20, 20, 0.8, 1.2, 0);
  Domain dom;
  const double reach = 0.0;
  NeighborBuilder nb(0.4, true);
  PairList pl;
  std::vector<std::int32_t> perm;
  nb.build(p, dom, reach, pl, perm);
  EXPECT_FALSE(nb.needs_rebuild(p));
  p.x[5] += 0.199;
  EXPECT_FALSE(nb.needs_rebuild(p));
  p.x[5] += 0.002;
  EXPECT_TRUE(nb.needs_rebuild(p));
}

TEST(Verlet, HistorySurvivesRebuildAndSort) {
  Particles p = random_particles(11, 600, 25, 25, 0.8, 1.2, 0);
  Domain dom;
  const double reach = 0.2;
  NeighborBuilder nb(0.3, true);
  PairList pl;
  std::vector<std::int32_t> perm;
  nb.build(p, dom, reach, pl, perm);
  // mark some pairs as contacts / bridges with history keyed by the particle ids
  std::map<std::pair<int, int>, std::tuple<double, double, double, std::uint8_t>> expect;
  for (std::size_t q = 0; q < pl.size(); q += 3) {
    const std::uint8_t fl = (q % 2) ? pairflag::contact : (pairflag::contact | pairflag::bridge);
    pl.flags[q] |= fl;
    pl.xi[q] = 0.001 * static_cast<double>(q);
    pl.fdn[q] = -0.5 * static_cast<double>(q);
    pl.fdt[q] = 0.25 * static_cast<double>(q);
    const int a = p.id[pl.i[q]], b = p.id[pl.j[q]];
    expect[{std::min(a, b), std::max(a, b)}] = {pl.xi[q], pl.fdn[q], pl.fdt[q], fl};
  }
  // scramble the particle order so the sort has work to do, then rebuild
  std::vector<std::int32_t> rev(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) rev[k] = static_cast<std::int32_t>(p.size() - 1 - k);
  // keep the pair list consistent with the reversed order (as the simulation would)
  p.permute(rev);
  for (std::size_t q = 0; q < pl.size(); ++q) {
    const auto a = static_cast<std::int32_t>(p.size() - 1 - static_cast<std::size_t>(pl.i[q]));
    const auto b = static_cast<std::int32_t>(p.size() - 1 - static_cast<std::size_t>(pl.j[q]));
    pl.i[q] = a;
    pl.j[q] = b;
  }
  nb.build(p, dom, reach, pl, perm);
  EXPECT_FALSE(perm.empty());  // a real re-ordering happened
  std::size_t found = 0;
  for (std::size_t q = 0; q < pl.size(); ++q) {
    const int a = p.id[pl.i[q]], b = p.id[pl.j[q]];
    auto it = expect.find({std::min(a, b), std::max(a, b)});
    if (it == expect.end()) {
      EXPECT_EQ(pl.flags[q] & (pairflag::contact | pairflag::bridge), 0);
      EXPECT_EQ(pl.xi[q], 0.0);
      continue;
    }
    ++found;
    EXPECT_EQ(pl.xi[q], std::get<0>(it->second));
    EXPECT_EQ(pl.fdn[q], std::get<1>(it->second));
    EXPECT_EQ(pl.fdt[q], std::get<2>(it->second));
    EXPECT_EQ(pl.flags[q] & (pairflag::contact | pairflag::bridge), std::get<3>(it->second));
  }
  EXPECT_EQ(found, expect.size());
}

TEST(Verlet, LostHistoryIsAnError) {
  // a touching pair whose particles jumped apart (more than the skin in one step)
  Particles p = random_particles(3, 2, 1, 1, 1, 1, 0);
  p.x[0] = 0;
  p.y[0] = 0;
  p.x[1] = 0.99;
  p.y[1] = 0;
  Domain dom;
  const double reach = 0.0;
  NeighborBuilder nb(0.3, true);
  PairList pl;
  std::vector<std::int32_t> perm;
  nb.build(p, dom, reach, pl, perm);
  ASSERT_EQ(pl.size(), 1u);
  pl.flags[0] |= pairflag::contact;
  p.x[1] = 5.0;
  EXPECT_THROW(nb.build(p, dom, reach, pl, perm), RuntimeError);
}

TEST(Blocks, SpillSlotsCoverCrossBlockPairsInOrder) {
  Particles p = random_particles(5, 9000, 120, 80, 0.8, 1.2, 0);
  Domain dom;
  const double reach = 0.0;
  NeighborBuilder nb(0.3, true);
  PairList pl;
  std::vector<std::int32_t> perm;
  nb.build(p, dom, reach, pl, perm);
  const std::int32_t B = pl.block_rows;
  ASSERT_GT(pl.n_blocks(), 2u);
  std::int32_t nspill = 0;
  for (std::size_t q = 0; q < pl.size(); ++q) {
    const bool cross = pl.i[q] / B != pl.j[q] / B;
    EXPECT_EQ(pl.spill_slot[q] >= 0, cross);
    if (cross) {
      EXPECT_EQ(pl.spill_slot[q], nspill);
      EXPECT_EQ(pl.spill_target[static_cast<std::size_t>(nspill)], pl.j[q]);
      ++nspill;
    }
  }
  EXPECT_EQ(nspill, pl.n_spill);
  // spill order: by target, then by slot; grouped by target block
  for (std::size_t k = 1; k < pl.spill_order.size(); ++k) {
    const auto a = pl.spill_order[k - 1], b = pl.spill_order[k];
    EXPECT_TRUE(pl.spill_target[a] < pl.spill_target[b] || (pl.spill_target[a] == pl.spill_target[b] && a < b));
  }
  for (std::size_t b = 0; b < pl.n_blocks(); ++b)
    for (std::int32_t s = pl.spill_block_begin[b]; s < pl.spill_block_begin[b + 1]; ++s)
      EXPECT_EQ(pl.spill_target[pl.spill_order[s]] / B, static_cast<std::int32_t>(b));
  // spatial sort: every row block is a compact band, so few pairs cross blocks
  EXPECT_LT(static_cast<double>(pl.n_spill), 0.15 * static_cast<double>(pl.size()));
}
