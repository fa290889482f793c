#pragma once
// Calls into the BLAS from threads that may run at the same time. CHOLMOD's supernodal
// factorisation and UMFPACK call the BLAS, and strips (OpenMP threads) and calibration runs
// (`calibrate --jobs N`, std::threads) call them at the same time. Debian's serial OpenBLAS (the
// one deploy/install-deps.sh installs) has no locks: blas_memory_alloc can hand two threads the
// same packing buffer, and the factors come out wrong (two threads factorising side by side:
// 13 to 18 of 150 factorisations failed as "not positive definite" and 26 to 32 solutions were
// wrong, test FluidPpeThreads; CI saw a 2-rank run leave the serial figures).
//
// With such a BLAS every section that reaches it takes one process-wide lock (and the PPE keeps
// sparse factors simplicial, which never call the BLAS: fluid/ppe.cpp); a threaded OpenBLAS has
// locks, and its own threads are turned off instead (the strips and runs are the parallelism);
// any other BLAS is taken as thread safe. The check is at run time, because Debian's
// alternatives choose the BLAS after the build.
#include <mutex>
#include <optional>

namespace annulus::core {

class BlasSection {
 public:
  // needed: the calls inside will reach the BLAS (false: a path that never does, no lock).
  explicit BlasSection(bool needed = true);
  BlasSection(const BlasSection&) = delete;
  BlasSection& operator=(const BlasSection&) = delete;
  // Whether this process's BLAS makes the sections take turns (a serial OpenBLAS).
  static bool serialised();

 private:
  std::optional<std::lock_guard<std::mutex>> lock_;
};

}  // namespace annulus::core
