// Fill-reducing orderings for the pressure matrix of one annulus strip at the calibration preset
// (the study's 71 / 76 mm annulus at 0.6 mm: 3,080 pressure unknowns), straight through CHOLMOD:
// the fill, the analysis (a fresh order), the numeric factorisation and one solve, for AMD (what
// the PPE uses), METIS, CHOLMOD's nested dissection, and a METIS bisection with CAMD inside each
// part. The last also times a two-thread triangular solve over the two parts (the separator
// after them), against CHOLMOD's serial solve on the same factor: the measurement behind
// docs/performance-history.md sec. 3, "Pressure solve", on whether the solve can use the idle core.
// The matrix is the resting lattice's (the same neighbours and weights as a step's, not a moving
// step's values). Run: build/ci/tests/bench_ppe_orderings (label slow; CI does not run it).
#include <benchmark/benchmark.h>
#include <suitesparse/cholmod.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "annulus/fluid/mps_solver.hpp"
#include "annulus/fluid/neighbours.hpp"
#include "annulus/fluid/particles.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

using namespace annulus::fluid;

namespace {

// The lower triangle of the strip's PPE matrix, CSC: a_kk = sum of w_ij over the non-dummy
// neighbours, a_ik = -w_ij between unknowns, one fluid particle pinned (a closed domain).
struct Lower {
  int n = 0;
  std::vector<int> p, i;
  std::vector<double> x;
};

Lower stripMatrix() {
  const double l = 0.0006;
  const Domain d = makeAnnulus2d({0.0355, 0.038, l});
  const ParticleSet& ps = d.particles;
  const double re = MpsOptions{}.smallRadiusFactor * l;
  NeighbourList list;
  list.build(ps.position_m, re, 2, PeriodicBox{}, &ps.kind);
  std::vector<int> unknown(ps.size(), -1);
  int n = 0;
  bool pinned = false;
  for (std::size_t k = 0; k < ps.size(); ++k) {
    if (ps.kind[k] == ParticleKind::Dummy) continue;
    if (!pinned && ps.kind[k] == ParticleKind::Fluid) {
      pinned = true;
      continue;
    }
    unknown[k] = n++;
  }
  Lower a;
  a.n = n;
  a.p.assign(1, 0);
  for (std::size_t k = 0; k < ps.size(); ++k) {
    if (unknown[k] < 0) continue;
    std::vector<std::pair<int, double>> column;
    double diag = 0.0;
    for (int s = list.offsets()[k]; s < list.offsets()[k + 1]; ++s) {
      const int j = list.indices()[static_cast<std::size_t>(s)];
      if (ps.kind[static_cast<std::size_t>(j)] == ParticleKind::Dummy) continue;
      const double w =
          mpsWeight((ps.position_m[static_cast<std::size_t>(j)] - ps.position_m[k]).norm(), re);
      if (w <= 0.0) continue;
      diag += w;
      const int row = unknown[static_cast<std::size_t>(j)];
      if (row > unknown[k]) column.emplace_back(row, -w);
    }
    column.emplace_back(unknown[k], diag);
    std::sort(column.begin(), column.end());
    for (const auto& [row, value] : column) {
      a.i.push_back(row);
      a.x.push_back(value);
    }
    a.p.push_back(static_cast<int>(a.i.size()));
  }
  return a;
}

struct Cholmod {
  cholmod_common c;
  Cholmod() {
    cholmod_start(&c);
    c.supernodal = CHOLMOD_SIMPLICIAL;  // as the PPE factors the strips (ppe.cpp)
    c.final_ll = 1;
    c.nmethods = 1;
  }
  ~Cholmod() { cholmod_finish(&c); }
  Cholmod(const Cholmod&) = delete;
  Cholmod& operator=(const Cholmod&) = delete;
};

enum Ordering { kAmd, kMetis, kNesdis, kBisectCamd };

double secondsOf(const std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// L^-T L^-1 (permuted) with the two parts' columns on two threads and the separator after; the
// parts' updates of the separator are summed apart and added in a fixed order.
struct TwoPartSolve {
  const cholmod_factor& factor;
  int partEnd0, partEnd1;  // columns [0, partEnd0) part 0, [partEnd0, partEnd1) part 1, then S
  std::vector<double> y, acc0, acc1;

  // The factor's arrays as locals of each loop: members read through `this` may alias y, so the
  // compiler would have to reload them after every store to it.
  struct Columns {
    const int *lp, *li, *lnz;
    const double* lx;
  };
  Columns columns() const {
    return {static_cast<const int*>(factor.p), static_cast<const int*>(factor.i),
            static_cast<const int*>(factor.nz), static_cast<const double*>(factor.x)};
  }
  void forward(int lo, int hi, std::vector<double>& acc) {
    const auto [lp, li, lnz, lx] = columns();
    for (int j = lo; j < hi; ++j) {
      const double yj = y[static_cast<std::size_t>(j)] / lx[lp[j]];
      y[static_cast<std::size_t>(j)] = yj;
      for (int q = lp[j] + 1; q < lp[j] + lnz[j]; ++q) {
        const int r = li[q];
        if (r < partEnd1)
          y[static_cast<std::size_t>(r)] -= lx[q] * yj;
        else
          acc[static_cast<std::size_t>(r - partEnd1)] -= lx[q] * yj;
      }
    }
  }
  void forwardSeparator(int n) {  // its columns' rows are all in the separator
    const auto [lp, li, lnz, lx] = columns();
    for (int j = partEnd1; j < n; ++j) {
      const double yj = y[static_cast<std::size_t>(j)] / lx[lp[j]];
      y[static_cast<std::size_t>(j)] = yj;
      for (int q = lp[j] + 1; q < lp[j] + lnz[j]; ++q)
        y[static_cast<std::size_t>(li[q])] -= lx[q] * yj;
    }
  }
  void backward(int lo, int hi) {
    const auto [lp, li, lnz, lx] = columns();
    for (int j = hi - 1; j >= lo; --j) {
      double v = y[static_cast<std::size_t>(j)];
      for (int q = lp[j] + 1; q < lp[j] + lnz[j]; ++q)
        v -= lx[q] * y[static_cast<std::size_t>(li[q])];
      y[static_cast<std::size_t>(j)] = v / lx[lp[j]];
    }
  }
  void solve(const double* b, double* x) {
    const int n = static_cast<int>(factor.n);
    const int* perm = static_cast<const int*>(factor.Perm);
    y.resize(static_cast<std::size_t>(n));
    acc0.assign(static_cast<std::size_t>(n - partEnd1), 0.0);
    acc1.assign(static_cast<std::size_t>(n - partEnd1), 0.0);
    for (int k = 0; k < n; ++k) y[static_cast<std::size_t>(k)] = b[perm[k]];
#pragma omp parallel sections num_threads(2)
    {
#pragma omp section
      forward(0, partEnd0, acc0);
#pragma omp section
      forward(partEnd0, partEnd1, acc1);
    }
    for (int s = partEnd1; s < n; ++s)
      y[static_cast<std::size_t>(s)] += acc0[static_cast<std::size_t>(s - partEnd1)] +
                                        acc1[static_cast<std::size_t>(s - partEnd1)];
    forwardSeparator(n);
    backward(partEnd1, n);
#pragma omp parallel sections num_threads(2)
    {
#pragma omp section
      backward(0, partEnd0);
#pragma omp section
      backward(partEnd0, partEnd1);
    }
    for (int k = 0; k < n; ++k) x[perm[k]] = y[static_cast<std::size_t>(k)];
  }
};

void orderings(benchmark::State& state) {
  const auto which = static_cast<Ordering>(state.range(0));
  Lower m = stripMatrix();
  Cholmod cm;
  cholmod_sparse a{};
  a.nrow = a.ncol = static_cast<std::size_t>(m.n);
  a.nzmax = m.x.size();
  a.p = m.p.data();
  a.i = m.i.data();
  a.x = m.x.data();
  a.stype = -1;
  a.itype = CHOLMOD_INT;
  a.xtype = CHOLMOD_REAL;
  a.dtype = CHOLMOD_DOUBLE;
  a.sorted = 1;
  a.packed = 1;
  std::vector<int> part(static_cast<std::size_t>(m.n)), perm(static_cast<std::size_t>(m.n));
  int counts[3] = {0, 0, 0};
  const auto t0 = std::chrono::steady_clock::now();
  cholmod_factor* factor = nullptr;
  if (which == kBisectCamd) {
    cholmod_bisect(&a, nullptr, 0, 1, part.data(), &cm.c);
    for (const int q : part) ++counts[q];
    cholmod_camd(&a, nullptr, 0, part.data(), perm.data(), &cm.c);
    cm.c.method[0].ordering = CHOLMOD_GIVEN;
    cm.c.postorder = 0;  // keeps part 0, part 1, separator in that order
    factor = cholmod_analyze_p(&a, perm.data(), nullptr, 0, &cm.c);
  } else {
    cm.c.method[0].ordering = which == kAmd     ? CHOLMOD_AMD
                              : which == kMetis ? CHOLMOD_METIS
                                                : CHOLMOD_NESDIS;
    factor = cholmod_analyze(&a, &cm.c);
  }
  const double analyse = secondsOf(t0);
  if (!factor || !cholmod_factorize(&a, factor, &cm.c) || factor->is_super)
    throw std::runtime_error("bench_ppe_orderings: CHOLMOD failed");
  std::vector<double> ones(static_cast<std::size_t>(m.n), 1.0);
  cholmod_dense b{};
  b.nrow = b.d = static_cast<std::size_t>(m.n);
  b.ncol = 1;
  b.nzmax = ones.size();
  b.x = ones.data();
  b.xtype = CHOLMOD_REAL;
  b.dtype = CHOLMOD_DOUBLE;
  cholmod_dense *x = nullptr, *ys = nullptr, *e = nullptr;
  auto timeSolves = [&](auto&& one) {
    for (int r = 0; r < 200; ++r) one();
    const auto s0 = std::chrono::steady_clock::now();
    const int reps = 2000;
    for (int r = 0; r < reps; ++r) one();
    return secondsOf(s0) / reps;
  };
  const double serial = timeSolves(
      [&] { cholmod_solve2(CHOLMOD_A, factor, &b, nullptr, &x, nullptr, &ys, &e, &cm.c); });
  for (auto _ : state) {
    cholmod_factorize(&a, factor, &cm.c);
    benchmark::ClobberMemory();
  }
  state.counters["lnz"] = cm.c.lnz;
  state.counters["analyse_ms"] = 1e3 * analyse;
  state.counters["solve_us"] = 1e6 * serial;
  if (which == kBisectCamd) {
    state.counters["part0"] = counts[0];
    state.counters["part1"] = counts[1];
    state.counters["separator"] = counts[2];
    TwoPartSolve two{*factor, counts[0], counts[0] + counts[1], {}, {}, {}};
    std::vector<double> out(static_cast<std::size_t>(m.n));
    cholmod_solve2(CHOLMOD_A, factor, &b, nullptr, &x, nullptr, &ys, &e, &cm.c);
    two.solve(ones.data(), out.data());
    double diff = 0.0, size = 0.0;
    for (int k = 0; k < m.n; ++k) {
      diff = std::max(diff,
                      std::abs(out[static_cast<std::size_t>(k)] - static_cast<double*>(x->x)[k]));
      size = std::max(size, std::abs(static_cast<double*>(x->x)[k]));
    }
    state.counters["two_part_solve_us"] =
        1e6 * timeSolves([&] { two.solve(ones.data(), out.data()); });
    state.counters["two_part_difference"] = diff / size;
  }
  cholmod_free_dense(&x, &cm.c);
  cholmod_free_dense(&ys, &cm.c);
  cholmod_free_dense(&e, &cm.c);
  cholmod_free_factor(&factor, &cm.c);
}

}  // namespace

BENCHMARK(orderings)
    ->ArgName("AMD0_METIS1_NESDIS2_BisectCAMD3")
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
