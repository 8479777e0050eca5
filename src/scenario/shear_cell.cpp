#include "scenario/shear_cell.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace wetdem {

const char* wall_name(WallId w) {
  switch (w) {
    case WallId::bottom:
      return "bottom";
    case WallId::top:
      return "top";
    case WallId::left:
      return "left";
    case WallId::right:
      return "right";
  }
  return "?";
}

void check_packing(const std::vector<ParticleSpec>& specs, const ShearCellConfig& c, double max_overlap,
                   const std::string& name) {
  if (specs.empty()) throw InputError(fmt::format("shear_cell.packing '{}': no particles", name));
  if (c.n_particles > 0 && static_cast<std::int64_t>(specs.size()) != c.n_particles)
    throw InputError(
        fmt::format("shear_cell.packing '{}' holds {} particles, shear_cell.n_particles = {}: with a packing "
                    "leave n_particles at 0 (the file decides)",
                    name, specs.size(), c.n_particles));
  const double hx = 0.5 * c.lx, hy = 0.5 * c.ly, dcap = std::min(10.0, 0.5 * std::min(c.lx, c.ly));
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const ParticleSpec& q = specs[k];
    const std::size_t row = k + 1;
    if (q.group != Group::system)
      throw InputError(
          fmt::format("shear_cell.packing '{}': particle {} (data row {}) has group '{}': a packing holds the "
                      "system particles only (the cell builds its walls); keep the rows with group = system",
                      name, k, row, q.group == Group::fixed ? "fixed" : "driven"));
    if (!(q.d > 0 && q.d <= dcap))
      throw InputError(
          fmt::format("shear_cell.packing '{}': particle {} (data row {}) at ({}, {}) has d = {}: allowed "
                      "0 < d ≤ {} (at most 10 d̄ and half the smaller side of the cell, lx = {}, ly = {})",
                      name, k, row, q.x, q.y, q.d, dcap, c.lx, c.ly));
    const double tol = max_overlap * std::min(q.d, c.wall_d), r = 0.5 * q.d;
    if (!(std::fabs(q.x) + r <= hx + tol) || !(std::fabs(q.y) + r <= hy + tol))
      throw InputError(
          fmt::format("shear_cell.packing '{}': particle {} (data row {}) at ({}, {}) with d = {} is outside the "
                      "walls or overlaps them: its disk must lie within x ∈ [{}, {}], y ∈ [{}, {}] (the faces of "
                      "the walls, x = ±lx/2, y = ±ly/2, x = 0 at the centre of the cell), up to an overlap of "
                      "{:.4g} (health.max_overlap × the smaller diameter); move it, or enlarge shear_cell.lx/ly",
                      name, k, row, q.x, q.y, q.d, -hx, hx, -hy, hy, tol));
  }
}

std::vector<ParticleSpec> build_shear_cell(const ShearCellConfig& c, MassScaling mass_scaling, Rng& rng,
                                           ShearCellGeometry& geo, const std::vector<ParticleSpec>* packing) {
  geo.lx = c.lx;
  geo.ly = c.ly;
  geo.wall_d = c.wall_d;
  geo.c_bottom0 = -0.5 * c.ly - 0.5 * c.wall_d;
  geo.c_top0 = 0.5 * c.ly + 0.5 * c.wall_d;

  std::vector<ParticleSpec> specs;
  // system particles on a grid, centred
  const double s = c.grid_spacing > 0 ? c.grid_spacing : c.d_max;
  const auto nx = static_cast<std::int64_t>(std::floor(c.lx / s + 1e-9));
  const auto ny = static_cast<std::int64_t>(std::floor(c.ly / s + 1e-9));
  geo.n_grid_x = nx;
  geo.n_grid_y = ny;
  std::int64_t n = nx * ny;
  if (packing) {
    for (ParticleSpec p : *packing) {
      p.group = Group::system;
      p.wall = -1;
      specs.push_back(p);
    }
    n = 0;  // no grid
  } else if (c.n_particles > 0) {
    if (c.n_particles > n)
      throw InputError("shear_cell.n_particles = " + std::to_string(c.n_particles) + " does not fit the grid of " +
                       std::to_string(n) + " sites (lx / grid_spacing × ly / grid_spacing); allowed 1 … " +
                       std::to_string(n));
    n = c.n_particles;
  }
  const double x0 = -0.5 * c.lx + 0.5 * (c.lx - static_cast<double>(nx) * s) + 0.5 * s;
  const double y0 = -0.5 * c.ly + 0.5 * (c.ly - static_cast<double>(ny) * s) + 0.5 * s;
  double mvx = 0, mvy = 0, msum = 0;
  for (std::int64_t k = 0; k < n; ++k) {
    ParticleSpec p;
    p.x = x0 + static_cast<double>(k % nx) * s;
    p.y = y0 + static_cast<double>(k / nx) * s;
    p.d = rng.uniform(c.d_min, c.d_max);
    p.vx = rng.uniform(-c.init_speed, c.init_speed);
    p.vy = rng.uniform(-c.init_speed, c.init_speed);
    p.group = Group::system;
    const double m = mass_scaling == MassScaling::d2 ? p.d * p.d : p.d * p.d * p.d;
    mvx += m * p.vx;
    mvy += m * p.vy;
    msum += m;
    specs.push_back(p);
  }
  if (n > 0)
    for (auto& p : specs) {  // zero total momentum
      p.vx -= mvx / msum;
      p.vy -= mvy / msum;
    }

  // top and bottom rows: centres from −Lx/2 to Lx/2
  const auto nw = static_cast<std::int64_t>(std::llround(c.lx / c.wall_spacing));
  const double dxw = c.lx / static_cast<double>(nw);
  for (const WallId wall : {WallId::bottom, WallId::top}) {
    const double yc = wall == WallId::bottom ? geo.c_bottom0 : geo.c_top0;
    for (std::int64_t k = 0; k <= nw; ++k) {
      ParticleSpec p;
      p.x = -0.5 * c.lx + static_cast<double>(k) * dxw;
      p.y = yc;
      p.d = c.wall_d;
      p.group = Group::driven;
      p.wall = index(wall);
      specs.push_back(p);
    }
  }
  // side columns: cover every position of the top/bottom walls (they only move inward
  // when compressing; the endpoints are fixed while shearing) with a margin
  const double ylo = geo.c_bottom0 - 2.0 * c.wall_d, yhi = geo.c_top0 + 2.0 * c.wall_d;
  const auto nc = static_cast<std::int64_t>(std::ceil((yhi - ylo) / c.wall_spacing));
  const double dyw = (yhi - ylo) / static_cast<double>(nc);
  for (const WallId wall : {WallId::left, WallId::right}) {
    const double xc = (wall == WallId::left ? -1.0 : 1.0) * (0.5 * c.lx + 0.5 * c.wall_d);
    for (std::int64_t k = 0; k <= nc; ++k) {
      ParticleSpec p;
      p.x = xc;
      p.y = ylo + static_cast<double>(k) * dyw;
      p.d = c.wall_d;
      p.group = Group::fixed;
      p.wall = index(wall);
      specs.push_back(p);
    }
  }
  return specs;
}

}  // namespace wetdem
