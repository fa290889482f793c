#include "fluid/ppe.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/IterativeLinearSolvers>
#include <algorithm>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "annulus/core/binary_io.hpp"
#include "core/blas_section.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace annulus::fluid {

constexpr double kDirectResidualLimit = 1e-6;
constexpr double kSupernodalSwitchSerialised = 100.0;

// Eigen's CHOLMOD wrapper with one more way to analyse: with a given fill-reducing order.
class OrderedCholmod : public Eigen::CholmodDecomposition<SparseMatrix, Eigen::Lower> {
 public:
  // perm empty: CHOLMOD's own ordering (AMD); else that order. Either way perm comes back as the
  // order used (postordered) and the factor's nonzero count as lnz.
  // postorder false (a saved order that is already CHOLMOD's postordered result): taken as it is.
  void analyze(const SparseMatrix& a, std::vector<int>& perm, double& lnz,
               PressureSolver::Factorisation f, bool serialisedBlas, bool postorder = true) {
    switch (f) {
      case PressureSolver::Factorisation::Simplicial:
        setMode(Eigen::CholmodSimplicialLLt);
        break;
      case PressureSolver::Factorisation::Supernodal:
        setMode(Eigen::CholmodSupernodalLLt);
        break;
      case PressureSolver::Factorisation::Auto:
        setMode(Eigen::CholmodAuto);
        break;
    }
    // CHOLMOD goes supernodal at 40 flops per factor entry. A BLAS that must take turns makes
    // supernodal dearer, so then the switch is at kSupernodalSwitchSerialised: the annulus strips
    // (32-46 at the calibration preset) stay simplicial, as fast on one thread and never waiting
    // (two calibration runs side by side waited on each other 23 % of the time); a 10k particle
    // channel (146) stays supernodal, 1.9x faster than simplicial.
    cholmod().supernodal_switch = serialisedBlas ? kSupernodalSwitchSerialised : 40.0;
    if (m_cholmodFactor) {
      cholmod_free_factor(&m_cholmodFactor, &cholmod());
      m_cholmodFactor = nullptr;
    }
    cholmod_sparse A = Eigen::viewAsCholmod(a.selfadjointView<Eigen::Lower>());
    const int savedMethods = cholmod().nmethods, savedOrdering = cholmod().method[0].ordering;
    if (!perm.empty()) {
      cholmod().nmethods = 1;
      cholmod().method[0].ordering = CHOLMOD_GIVEN;
      const int savedPostorder = cholmod().postorder;
      cholmod().postorder = postorder ? savedPostorder : 0;
      m_cholmodFactor = cholmod_analyze_p(&A, perm.data(), nullptr, 0, &cholmod());
      cholmod().postorder = savedPostorder;
      cholmod().nmethods = savedMethods;
      cholmod().method[0].ordering = savedOrdering;
    } else {
      m_cholmodFactor = cholmod_analyze(&A, &cholmod());
    }
    lnz = cholmod().lnz;
    perm.clear();
    if (m_cholmodFactor && m_cholmodFactor->Perm) {
      const int* p = static_cast<const int*>(m_cholmodFactor->Perm);
      perm.assign(p, p + a.cols());
    }
    m_isInitialized = true;
    m_info = m_cholmodFactor ? Eigen::Success : Eigen::NumericalIssue;
    m_analysisIsOk = m_cholmodFactor != nullptr;
    m_factorizationIsOk = false;
  }
  bool supernodal() const { return m_cholmodFactor && m_cholmodFactor->is_super; }
};

namespace {
class SerialOpenMpSection;
}  // namespace

struct PressureSolver::Impl {
  // A factorisation that finds the matrix not positive definite falls back to CG (solve below),
  // so CHOLMOD's own warning on stderr (print level 2) is noise: at the 20 m benchmark's own
  // resolution it printed 1909 times in 7 minutes. Errors (level 1) still print.
  Impl() { cholmod.cholmod().print = 1; }
  OrderedCholmod cholmod;
  bool analysed = false;
  std::vector<int> lastOuter, lastInner;
  // The fill-reducing order of the last analysis, over the unknowns' particles.
  std::vector<int> perm, permParticles;
  double freshLnz = 0.0;  // fill of the last fresh (AMD) order
  int reusedInARow = 0;
  int maxReuse = 0;
  double fillLimit = 1.25;
  PressureSolver::Factorisation factorisation = PressureSolver::Factorisation::Auto;
  // The last numeric factor, kept as a preconditioner for systems over the same unknowns.
  bool factorValid = false;
  bool factorStale = false;  // the last reuse needed many iterations: factorise the next system
  std::vector<int> factorParticles;
  SparseMatrix factored;  // the matrix of the kept factor (for a checkpoint)
  int reuseIterations = 0;
  int refreshIterations = 0;
  double reuseTolerance = 1e-10;

  bool solveWithKeptFactor(PressureSystem& s, PressureSolveInfo& info,
                           std::optional<SerialOpenMpSection>& serial);
  bool samePattern(const SparseMatrix& a) const;
  bool analyse(const PressureSystem& s, PressureSolveInfo& info);
};

PressureSolver::PressureSolver() : impl_(std::make_unique<Impl>()) {}
PressureSolver::~PressureSolver() = default;

bool PressureSolver::blasCallsSerialised() { return core::BlasSection::serialised(); }

void PressureSolver::setFactorisation(Factorisation f) {
  impl_->factorisation = f;
  impl_->analysed = false;  // the next call analyses for the new kind of factor
  impl_->factorValid = false;
}

void PressureSolver::setFactorReuse(int maxIterations, int refreshIterations, double tolerance) {
  impl_->reuseIterations = std::max(0, maxIterations);
  impl_->refreshIterations = std::clamp(refreshIterations, 0, impl_->reuseIterations);
  impl_->reuseTolerance = tolerance > 0.0 ? tolerance : 1e-10;
}

void PressureSolver::setOrderingReuse(int maxReuse, double fillLimit) {
  impl_->maxReuse = std::max(0, maxReuse);
  impl_->fillLimit = std::max(1.0, fillLimit);
}

namespace {
// y = A x for a PPE matrix (symmetric, both triangles stored, columns sorted): row i is column i,
// so each y_i is the sum Eigen's column-major product forms, term for term in the same order
// (the same bits), and the rows go to the threads in chunks (measured in
// docs/performance-history.md). With b: b - A x, each b_i
// less the terms one by one, as Eigen forms b - A * x.
Eigen::VectorXd symmetricProduct(const SparseMatrix& a, const Eigen::VectorXd& x,
                                 const Eigen::VectorXd* b = nullptr) {
  const int n = static_cast<int>(a.cols());
  Eigen::VectorXd y(n);
  const int* outer = a.outerIndexPtr();
  const int* inner = a.innerIndexPtr();
  const double* value = a.valuePtr();
#pragma omp parallel for schedule(static, 512) if (n >= 2048)
  for (int i = 0; i < n; ++i) {
    double sum = b ? (*b)[i] : 0.0;
    if (b)
      for (int k = outer[i]; k < outer[i + 1]; ++k) sum -= x[inner[k]] * value[k];
    else
      for (int k = outer[i]; k < outer[i + 1]; ++k) sum += x[inner[k]] * value[k];
    y[i] = sum;
  }
  return y;
}

double residualOf(const SparseMatrix& a, const Eigen::VectorXd& x, const Eigen::VectorXd& b) {
  const double nb = b.norm();
  const Eigen::VectorXd ax = symmetricProduct(a, x);
  return nb > 0.0 ? (ax - b).norm() / nb : ax.norm();
}

// CHOLMOD's supernodal factorisation opens OpenMP regions of a fixed 4 threads of its own
// (SuiteSparse 5, whatever OMP_NUM_THREADS says) for copying update matrices. Those threads
// then spin-wait: on a pinned core they took the CPU from the factorisation itself (a 10k
// particle step: 83 ms wall for 69 ms CPU). While any PPE factorises, no OpenMP region may go
// parallel; the count makes that safe for concurrent solvers on different threads.
class SerialOpenMpSection {
 public:
  SerialOpenMpSection() {
#ifdef _OPENMP
    std::lock_guard lock(mutex());
    if (depth()++ == 0) {
      saved() = omp_get_max_active_levels();
      omp_set_max_active_levels(0);
    }
#endif
  }
  ~SerialOpenMpSection() {
#ifdef _OPENMP
    std::lock_guard lock(mutex());
    if (--depth() == 0) omp_set_max_active_levels(saved());
#endif
  }
  SerialOpenMpSection(const SerialOpenMpSection&) = delete;
  SerialOpenMpSection& operator=(const SerialOpenMpSection&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static int& depth() {
    static int d = 0;
    return d;
  }
  static int& saved() {
    static int v = 1;
    return v;
  }
};

PressureSolveInfo solveCg(PressureSystem& s, double tolerance, int maxIterations) {
  Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower | Eigen::Upper,
                           Eigen::DiagonalPreconditioner<double>>
      cg;
  cg.setTolerance(tolerance);
  cg.setMaxIterations(maxIterations);
  cg.compute(s.matrix);
  s.solution = cg.solveWithGuess(s.rhs, s.guess);
  PressureSolveInfo info;
  info.iterations = static_cast<int>(cg.iterations());
  info.relativeResidual = residualOf(s.matrix, s.solution, s.rhs);
  return info;
}

// Conjugate gradients on s preconditioned with the factor of an earlier matrix over the same
// unknowns (a near-exact preconditioner: a few iterations). False when it did not reach the
// tolerance within maxIterations, or met a direction of non-positive curvature.
bool solveWithOldFactor(PressureSystem& s, OrderedCholmod& factor, double tolerance,
                        int maxIterations, PressureSolveInfo& info) {
  const SparseMatrix& a = s.matrix;
  const Eigen::VectorXd& b = s.rhs;
  const double nb = b.norm();
  if (!(nb > 0.0)) return false;
  Eigen::VectorXd x = s.guess.size() == b.size() ? s.guess : Eigen::VectorXd::Zero(b.size());
  Eigen::VectorXd r = symmetricProduct(a, x, &b);
  int it = 0;
  if (r.norm() > tolerance * nb) {
    Eigen::VectorXd z = factor.solve(r);
    Eigen::VectorXd p = z;
    double rz = r.dot(z);
    for (;;) {
      if (it == maxIterations) return false;
      ++it;
      const Eigen::VectorXd ap = symmetricProduct(a, p);
      const double pap = p.dot(ap);
      if (!(pap > 0.0) || !(rz > 0.0)) return false;
      const double alpha = rz / pap;
      x += alpha * p;
      r -= alpha * ap;
      if (r.norm() <= tolerance * nb) break;
      z = factor.solve(r);
      const double rzNext = r.dot(z);
      p = z + (rzNext / rz) * p;
      rz = rzNext;
    }
  }
  // The recurrence's residual drifts from the true one: accept on the true residual only.
  const double relative = residualOf(a, x, b);
  if (!(relative <= 10.0 * tolerance)) return false;
  s.solution = std::move(x);
  info.iterations = it;
  info.relativeResidual = relative;
  info.factorReused = true;
  return true;
}
}  // namespace

// Conjugate gradients preconditioned with the kept factor, when it is over the same unknowns and
// not stale. True when that answered (info filled); else info is left empty.
bool PressureSolver::Impl::solveWithKeptFactor(PressureSystem& s, PressureSolveInfo& info,
                                               std::optional<SerialOpenMpSection>& serial) {
  if (!(reuseIterations > 0 && factorValid && !factorStale && s.particleOf == factorParticles))
    return false;
  info.supernodal = cholmod.supernodal();
  if (info.supernodal) serial.emplace();
  const core::BlasSection blas(info.supernodal);
  if (solveWithOldFactor(s, cholmod, reuseTolerance, reuseIterations, info)) {
    factorStale = info.iterations > refreshIterations;
    return true;
  }
  info = PressureSolveInfo{};
  return false;
}

// The pattern changed (particles moved): a new symbolic analysis. Its fill-reducing order is the
// last one where the unknowns are the same particles (their neighbours changed a little), else a
// fresh AMD, which also comes every maxReuse analyses or when the fill has grown. False when
// CHOLMOD could not analyse (out of memory).
bool PressureSolver::Impl::analyse(const PressureSystem& s, PressureSolveInfo& info) {
  const int n = static_cast<int>(s.matrix.cols());
  const int nnz = static_cast<int>(s.matrix.nonZeros());
  const int* outer = s.matrix.outerIndexPtr();
  const int* inner = s.matrix.innerIndexPtr();
  const bool sameUnknowns = analysed && maxReuse > 0 && reusedInARow < maxReuse &&
                            static_cast<int>(perm.size()) == n && s.particleOf == permParticles;
  double lnz = 0.0;
  bool reused = false;
  if (sameUnknowns) {
    std::vector<int> order = perm;
    cholmod.analyze(s.matrix, order, lnz, factorisation, core::BlasSection::serialised());
    if (cholmod.info() == Eigen::Success && lnz <= fillLimit * freshLnz &&
        static_cast<int>(order.size()) == n) {
      perm = std::move(order);
      reused = true;
      ++reusedInARow;
    }
  }
  if (!reused) {
    perm.clear();
    cholmod.analyze(s.matrix, perm, lnz, factorisation, core::BlasSection::serialised());
    if (cholmod.info() != Eigen::Success) {
      analysed = false;
      perm.clear();
      return false;
    }
    freshLnz = lnz;
    reusedInARow = 0;
    permParticles = s.particleOf;
  }
  info.orderingReused = reused;
  lastOuter.assign(outer, outer + n + 1);
  lastInner.assign(inner, inner + nnz);
  analysed = true;
  return true;
}

bool PressureSolver::Impl::samePattern(const SparseMatrix& a) const {
  const int n = static_cast<int>(a.cols());
  const int nnz = static_cast<int>(a.nonZeros());
  return analysed && static_cast<int>(lastOuter.size()) == n + 1 &&
         static_cast<int>(lastInner.size()) == nnz &&
         std::equal(a.outerIndexPtr(), a.outerIndexPtr() + n + 1, lastOuter.begin()) &&
         std::equal(a.innerIndexPtr(), a.innerIndexPtr() + nnz, lastInner.begin());
}

PressureSolveInfo PressureSolver::solve(PressureSystem& s, Kind kind, double tolerance,
                                        int maxIterations) {
  if (s.matrix.rows() == 0) {
    s.solution.resize(0);
    return {};
  }
  if (kind == Kind::ConjugateGradient) return solveCg(s, tolerance, maxIterations);
  Impl& m = *impl_;
  PressureSolveInfo info;
  // Only CHOLMOD's supernodal path opens OpenMP regions of its own (the analysis is serialised
  // too, as it may choose supernodal); a simplicial factor leaves the products above parallel.
  std::optional<SerialOpenMpSection> serial;
  if (m.solveWithKeptFactor(s, info, serial)) return info;
  m.factorValid = false;
  m.factorStale = false;
  const bool same = m.samePattern(s.matrix);
  if (!same) {
    if (!serial) serial.emplace();
    if (!m.analyse(s, info)) return solveCg(s, tolerance, maxIterations);
  }
  info.symbolicReused = same;
  bool factorised = false;
  info.supernodal = m.cholmod.supernodal();
  if (!info.supernodal)
    serial.reset();
  else if (!serial)
    serial.emplace();
  {
    const core::BlasSection blas(info.supernodal);
    m.cholmod.factorize(s.matrix);
    factorised = m.cholmod.info() == Eigen::Success;
    if (factorised) s.solution = m.cholmod.solve(s.rhs);
  }
  if (!factorised) {
    // Not positive definite (an isolated block without a Dirichlet row): iterate instead.
    m.analysed = false;
    return solveCg(s, tolerance, maxIterations);
  }
  info.iterations = 1;
  info.relativeResidual = residualOf(s.matrix, s.solution, s.rhs);
  if (info.relativeResidual <= kDirectResidualLimit) {
    m.factorValid = true;
    m.factorParticles = s.particleOf;
    m.factored = s.matrix;
  } else {
    // A direct solve is exact to round-off (1e-14 to 1e-12 here); far more is a factor gone wrong.
    // The iteration, warm-started, is the safe answer; the next call analyses afresh.
    m.analysed = false;
    info = solveCg(s, tolerance, maxIterations);
    info.directRejected = true;
  }
  return info;
}

void PressureSolver::save(core::BinaryWriter& out) const {
  const Impl& m = *impl_;
  out.pod(m.analysed);
  out.vec(m.lastOuter);
  out.vec(m.lastInner);
  out.vec(m.perm);
  out.vec(m.permParticles);
  out.pod(m.freshLnz);
  out.pod(m.reusedInARow);
  out.pod(m.factorValid);
  out.pod(m.factorStale);
  out.vec(m.factorParticles);
  if (!m.analysed) return;
  // The kept factor's values (its pattern is lastOuter/lastInner, the last analysed one).
  const bool values =
      m.factorValid && m.factored.nonZeros() == static_cast<Eigen::Index>(m.lastInner.size());
  out.pod(values);
  if (values) {
    out.pod<std::int64_t>(m.factored.cols());
    out.bytes(m.factored.valuePtr(),
              static_cast<std::size_t>(m.factored.nonZeros()) * sizeof(double));
  }
}

void PressureSolver::load(core::BinaryReader& in) {
  Impl& m = *impl_;
  in.pod(m.analysed);
  in.vec(m.lastOuter);
  in.vec(m.lastInner);
  in.vec(m.perm);
  in.vec(m.permParticles);
  in.pod(m.freshLnz);
  in.pod(m.reusedInARow);
  in.pod(m.factorValid);
  in.pod(m.factorStale);
  in.vec(m.factorParticles);
  m.factored = SparseMatrix();
  if (!m.analysed) {
    m.factorValid = false;
    return;
  }
  const bool values = in.get<bool>();
  const int n = static_cast<int>(m.lastOuter.size()) - 1;
  if (n < 1 || static_cast<int>(m.perm.size()) != n ||
      m.lastOuter.back() != static_cast<int>(m.lastInner.size()))
    throw std::runtime_error("checkpoint data: inconsistent pressure-solver pattern");
  // The pattern with its values (or ones: the analysis reads the pattern only).
  SparseMatrix a(n, n);
  a.resizeNonZeros(static_cast<Eigen::Index>(m.lastInner.size()));
  std::copy(m.lastOuter.begin(), m.lastOuter.end(), a.outerIndexPtr());
  std::copy(m.lastInner.begin(), m.lastInner.end(), a.innerIndexPtr());
  std::fill(a.valuePtr(), a.valuePtr() + a.nonZeros(), 1.0);
  if (values) {
    if (in.get<std::int64_t>() != n)
      throw std::runtime_error("checkpoint data: bad pressure-solver factor");
    in.bytes(a.valuePtr(), static_cast<std::size_t>(a.nonZeros()) * sizeof(double));
  }
  std::vector<int> perm = m.perm;
  double lnz = 0.0;
  std::optional<SerialOpenMpSection> serial(std::in_place);
  m.cholmod.analyze(a, perm, lnz, m.factorisation, core::BlasSection::serialised(), false);
  if (m.cholmod.info() != Eigen::Success || perm != m.perm)
    throw std::runtime_error(
        "checkpoint: the pressure solver's saved order could not be analysed again");
  m.factorValid = false;
  if (!values) return;
  {
    const core::BlasSection blas(m.cholmod.supernodal());
    m.cholmod.factorize(a);
  }
  if (m.cholmod.info() != Eigen::Success)
    throw std::runtime_error(
        "checkpoint: the pressure solver's saved factor could not be computed again");
  m.factored = std::move(a);
  m.factorValid = true;
}

}  // namespace annulus::fluid
