#pragma once
// The processes that share one coupled run's fluid strips (CoupledSolver). The strips are
// independent within a coupling step, so rank r of n steps only the strips k with k % n == r and
// the per-strip results are summed over the ranks; every other rank contributes -0.0, the exact
// neutral element of IEEE addition (x + -0.0 == x bit for bit, +0.0 included), so every rank gets
// the serial values exactly and solves the (cheap, deterministic) structure redundantly.
//
// The default communicator is one process and communicates nothing; the MPI one exists only in a
// build with ANNULUS_WITH_MPI (CMake found MPI), and this header never includes <mpi.h>.
#include <memory>
#include <stdexcept>
#include <string>

namespace annulus::coupling {

class StripComm {
 public:
  virtual ~StripComm() = default;
  virtual int rank() const { return 0; }
  virtual int size() const { return 1; }
  // In place, element-wise over the ranks, the result on every rank (collective: every rank
  // calls it with the same n). One process: nothing to do.
  virtual void allreduceSum(double* data, int n) {
    (void)data;
    (void)n;
  }
  virtual void allreduceMax(double* data, int n) {
    (void)data;
    (void)n;
  }
  // Ends every process of the run with this exit code: for an error that not every rank saw, on
  // which the others would wait forever in their next collective. One process: std::exit.
  [[noreturn]] virtual void abort(int code);

  bool owns(int strip) const { return strip % size() == rank(); }
};

// Thrown on every rank at once when a strip failed on some rank (the ranks agree on a failure
// before any of them throws, so none is left waiting in a collective). local(): this rank's own
// strip failed and what() is its message; otherwise what() says which rank failed.
class StripFailure : public std::runtime_error {
 public:
  StripFailure(const std::string& what, bool local) : std::runtime_error(what), local_(local) {}
  bool local() const { return local_; }

 private:
  bool local_;
};

// Whether this build has the MPI communicator.
bool mpiAvailable();
// The number of processes an MPI launcher started this one among (OMPI_COMM_WORLD_SIZE, PMI_SIZE;
// 1 when only PMIX_RANK or PMI_RANK says it was launched), 0 when no launcher started it. Reads
// the environment only: no MPI call.
int mpiLaunchSize();
// MPI_Init_thread (funneled: only the calling thread communicates) and MPI_COMM_WORLD; the last
// reference dropped calls MPI_Finalize. Throws std::runtime_error in a build without MPI.
std::shared_ptr<StripComm> initMpiStripComm();

}  // namespace annulus::coupling
