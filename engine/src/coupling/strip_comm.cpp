#include "annulus/coupling/strip_comm.hpp"

#include <cstdlib>

namespace annulus::coupling {

void StripComm::abort(int code) { std::exit(code); }

int mpiLaunchSize() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* v = std::getenv(var); v && *v) {
      const int n = std::atoi(v);
      return n > 0 ? n : 1;
    }
  for (const char* var : {"PMIX_RANK", "PMI_RANK"})
    if (const char* v = std::getenv(var); v && *v) return 1;
  return 0;
}

#ifndef ANNULUS_WITH_MPI
bool mpiAvailable() { return false; }
std::shared_ptr<StripComm> initMpiStripComm() {
  throw std::runtime_error(
      "this annulus was built without MPI (ANNULUS_WITH_MPI off or MPI not found)");
}
#endif

}  // namespace annulus::coupling
