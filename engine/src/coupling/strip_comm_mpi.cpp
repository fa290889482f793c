// The MPI strip communicator: compiled only when CMake found MPI (ANNULUS_WITH_MPI). The only
// engine file that includes <mpi.h>.
#include <mpi.h>

#include <stdexcept>
#include <string>

#include "annulus/coupling/strip_comm.hpp"

namespace annulus::coupling {
namespace {

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

class MpiStripComm final : public StripComm {
 public:
  MpiStripComm() {
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (!initialised) {
      int provided = 0;
      check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
      owner_ = true;
    }
    check(MPI_Comm_rank(MPI_COMM_WORLD, &rank_), "MPI_Comm_rank");
    check(MPI_Comm_size(MPI_COMM_WORLD, &size_), "MPI_Comm_size");
  }
  ~MpiStripComm() override {
    int finalised = 0;
    MPI_Finalized(&finalised);
    if (owner_ && !finalised) MPI_Finalize();
  }
  MpiStripComm(const MpiStripComm&) = delete;
  MpiStripComm& operator=(const MpiStripComm&) = delete;

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void allreduceSum(double* data, int n) override {
    if (n > 0)
      check(MPI_Allreduce(MPI_IN_PLACE, data, n, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD),
            "MPI_Allreduce");
  }
  void allreduceMax(double* data, int n) override {
    if (n > 0)
      check(MPI_Allreduce(MPI_IN_PLACE, data, n, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD),
            "MPI_Allreduce");
  }
  [[noreturn]] void abort(int code) override {
    MPI_Abort(MPI_COMM_WORLD, code);
    StripComm::abort(code);  // MPI_Abort does not return; in case it does
  }

 private:
  int rank_ = 0, size_ = 1;
  bool owner_ = false;
};

}  // namespace

bool mpiAvailable() { return true; }

std::shared_ptr<StripComm> initMpiStripComm() { return std::make_shared<MpiStripComm>(); }

}  // namespace annulus::coupling
