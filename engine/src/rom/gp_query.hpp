#pragma once
// The GP query kernel (GaussianProcess::predict's inner loops) on raw arrays, compiled twice: a
// portable build and, where the compiler can, an AVX2+FMA build chosen at run time when the CPU
// has both (gp_query_avx2.cpp). The body (gp_query.inc) uses no library templates, so the two
// builds cannot share an inline function compiled for the other instruction set.
namespace annulus::rom::detail {

struct GpQueryData {
  const double* points = nullptr;  // n x d, column-major: training input j of every point, / l_j
  const double* invLengthScales = nullptr;  // d
  const double* alpha = nullptr;            // n: (K + sigma_n^2 I)^-1 y
  const double* linv = nullptr;  // L^-1, column-major, ld rows (a multiple of 16 >= n; zeros above
                                 // the diagonal and in the padding)
  int n = 0, d = 0, ld = 0;
  double signalVariance = 1.0, noiseVariance = 0.0;
};

// k: a workspace of n doubles. Mean and variance of a noisy observation at x.
using GpQueryFn = void (*)(const GpQueryData&, const double* x, double* k, double& mean,
                           double& variance);

void gpQueryPortable(const GpQueryData&, const double* x, double* k, double& mean,
                     double& variance);
void gpQueryAvx2(const GpQueryData&, const double* x, double* k, double& mean, double& variance);
bool gpQueryAvx2Usable();  // built with AVX2+FMA and the CPU has both

}  // namespace annulus::rom::detail
