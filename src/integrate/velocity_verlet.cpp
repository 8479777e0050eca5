#include "integrate/velocity_verlet.hpp"

#include "core/parallel.hpp"

namespace wetdem {

void half_kick(Particles& p, double dt, int threads) {
  const double h = 0.5 * dt;
  double* __restrict vx = p.vx.data();
  double* __restrict vy = p.vy.data();
  double* __restrict w = p.w.data();
  const double* __restrict fx = p.fx.data();
  const double* __restrict fy = p.fy.data();
  const double* __restrict tq = p.tq.data();
  const double* __restrict im = p.inv_m.data();
  const double* __restrict ii = p.inv_I.data();
  par::for_blocks(p.size(), p.n_system, threads, [=](std::size_t lo, std::size_t hi) {
    // omp simd: the arrays never alias (SoA), so no runtime alias checks are needed
#pragma omp simd
    for (std::size_t k = lo; k < hi; ++k) {
      vx[k] += h * fx[k] * im[k];
      vy[k] += h * fy[k] * im[k];
      w[k] += h * tq[k] * ii[k];
    }
  });
}

void drift(Particles& p, double dt, int threads) {
  double* __restrict x = p.x.data();
  double* __restrict y = p.y.data();
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  par::for_blocks(p.size(), p.n_system, threads, [=](std::size_t lo, std::size_t hi) {
#pragma omp simd
    for (std::size_t k = lo; k < hi; ++k) {
      x[k] += dt * vx[k];
      y[k] += dt * vy[k];
    }
  });
  for (std::size_t k = p.n_system; k < p.size(); ++k) {
    if (p.group[k] == Group::driven && p.wall[k] < 0) {
      x[k] += dt * vx[k];
      y[k] += dt * vy[k];
    }
  }
}

}  // namespace wetdem
