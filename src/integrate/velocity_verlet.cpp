#include "integrate/velocity_verlet.hpp"

#include "core/parallel.hpp"

#include <algorithm>

namespace wetdem {

namespace {

// The row loops take their arrays as restrict parameters: called through a lambda that
// captured the pointers, GCC 12 does not vectorise them (docs/performance.md).
void kick_rows(double* __restrict vx, double* __restrict vy, double* __restrict w, const double* __restrict fx,
               const double* __restrict fy, const double* __restrict tq, const double* __restrict im,
               const double* __restrict ii, double h, std::size_t lo, std::size_t hi) {
#pragma omp simd
  for (std::size_t k = lo; k < hi; ++k) {
    vx[k] += h * fx[k] * im[k];
    vy[k] += h * fy[k] * im[k];
    w[k] += h * tq[k] * ii[k];
  }
}

void drift_rows(double* __restrict x, double* __restrict y, const double* __restrict vx, const double* __restrict vy,
                double dt, std::size_t lo, std::size_t hi) {
#pragma omp simd
  for (std::size_t k = lo; k < hi; ++k) {
    x[k] += dt * vx[k];
    y[k] += dt * vy[k];
  }
}

// free driven particles (not on a wall) move with their prescribed velocity
void drift_free_driven(Particles& p, double dt) {
  for (std::size_t k = p.n_system; k < p.size(); ++k) {
    if (p.group[k] == Group::driven && p.wall[k] < 0) {
      p.x[k] += dt * p.vx[k];
      p.y[k] += dt * p.vy[k];
    }
  }
}

// The arrays the row loops work on, taken once per stage.
struct Rows {
  double *x, *y, *vx, *vy, *w;
  const double *fx, *fy, *tq, *im, *ii;
  explicit Rows(Particles& p)
      : x(p.x.data()),
        y(p.y.data()),
        vx(p.vx.data()),
        vy(p.vy.data()),
        w(p.omega.data()),
        fx(p.fx.data()),
        fy(p.fy.data()),
        tq(p.tq.data()),
        im(p.inv_m.data()),
        ii(p.inv_I.data()) {}
  void kick(double h, std::size_t lo, std::size_t hi) const { kick_rows(vx, vy, w, fx, fy, tq, im, ii, h, lo, hi); }
  void drift(double dt, std::size_t lo, std::size_t hi) const { drift_rows(x, y, vx, vy, dt, lo, hi); }
};

}  // namespace

void half_kick(Particles& p, double dt, int threads) {
  const double h = 0.5 * dt;
  const Rows r(p);
  par::for_blocks(p.size(), p.n_system, threads, [r, h](std::size_t lo, std::size_t hi) { r.kick(h, lo, hi); });
}

void drift(Particles& p, double dt, int threads) {
  const Rows r(p);
  par::for_blocks(p.size(), p.n_system, threads, [r, dt](std::size_t lo, std::size_t hi) { r.drift(dt, lo, hi); });
  drift_free_driven(p, dt);
}

bool kick_drift_prepare(Particles& p, double dt, int threads, const DriftCheck& check, const RowWork& prep) {
  // 256 rows: the chunk's ten streamed arrays and records (≈ 36 KiB) stay in L1/L2
  // between its four loops
  constexpr std::size_t kChunk = 256;
  const double h = 0.5 * dt;
  const Rows r(p);
  const bool watch = !check.always;
  std::size_t far = 0;
  par::for_blocks(p.size(), p.n_system, threads, [&](std::size_t lo, std::size_t hi) {
    std::size_t f = 0;
    for (std::size_t c = lo; c < hi; c += kChunk) {
      const std::size_t ce = std::min(c + kChunk, hi);
      r.kick(h, c, ce);
      r.drift(dt, c, ce);
      if (watch) f += count_far(r.x, r.y, check, c, ce);
      prep(c, ce);
    }
    if (f != 0) {
#pragma omp atomic
      far += f;
    }
  });
  // the rows after the system's (walls, driven and fixed particles): the free driven ones
  // drift, then all are checked and prepared
  drift_free_driven(p, dt);
  if (watch) far += count_far(r.x, r.y, check, p.n_system, p.size());
  prep(p.n_system, p.size());
  return check.always || far != 0;
}

}  // namespace wetdem
