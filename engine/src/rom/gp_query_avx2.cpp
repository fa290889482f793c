// Built with -mavx2 -mfma where the compiler takes them (engine/CMakeLists.txt); otherwise the
// "AVX2" entry point is the portable kernel and never selected.
#include "gp_query.hpp"

namespace annulus::rom::detail {
#if defined(__AVX2__) && defined(__FMA__)
#define ANNULUS_GP_QUERY_NAME gpQueryAvx2
#include "gp_query.inc"
#undef ANNULUS_GP_QUERY_NAME
bool gpQueryAvx2Usable() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}
#else
void gpQueryAvx2(const GpQueryData& g, const double* x, double* k, double& mean, double& variance) {
  gpQueryPortable(g, x, k, mean, variance);
}
bool gpQueryAvx2Usable() { return false; }
#endif
}  // namespace annulus::rom::detail
