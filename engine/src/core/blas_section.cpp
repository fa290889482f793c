#include "core/blas_section.hpp"

#include <dlfcn.h>

namespace annulus::core {

namespace {
enum class Mode { Free, Serialise };

Mode mode() {
  static const Mode m = [] {
    using GetParallel = int (*)();
    using SetThreads = void (*)(int);
    const auto getParallel =
        reinterpret_cast<GetParallel>(dlsym(RTLD_DEFAULT, "openblas_get_parallel"));
    if (!getParallel) return Mode::Free;
    if (getParallel() == 0) return Mode::Serialise;  // built without threads, so without locks
    if (const auto setThreads =
            reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads")))
      setThreads(1);
    return Mode::Free;
  }();
  return m;
}

std::mutex& blasMutex() {
  static std::mutex m;
  return m;
}
}  // namespace

BlasSection::BlasSection(bool needed) {
  if (needed && mode() == Mode::Serialise) lock_.emplace(blasMutex());
}

bool BlasSection::serialised() { return mode() == Mode::Serialise; }

}  // namespace annulus::core
