// Body of the GP query kernel: included by gp_query_portable.cpp and gp_query_avx2.cpp with
// ANNULUS_GP_QUERY_NAME set. Plain loops the compiler vectorises; nothing here may call an inline
// function with external linkage (it could be merged with the other build's copy).
namespace {

// exp(-a) for a >= 0 (clamped at 700: exp(-700) = 1e-304, below anything a kernel value can use)
// without a library call, so the loop vectorises: n = round(-a / ln 2) by the 1.5 * 2^52 shift,
// r = -a - n ln 2 (ln 2 in two parts, |r| <= ln2 / 2), Taylor to r^13 (truncation 4e-18), 2^n
// from the exponent bits. Agrees with std::exp to a few ulp.
inline double expNegative(double a) {
  const double x = a < 700.0 ? -a : -700.0;
  constexpr double kShift = 6755399441055744.0;  // 1.5 * 2^52
  const double kd = x * 1.4426950408889634074 + kShift;
  const double nd = kd - kShift;
  const double r = (x - nd * 6.93147180369123816490e-01) - nd * 1.90821492927058770002e-10;
  double p = 1.0 / 6227020800.0;
  p = p * r + 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  unsigned long long bits;
  __builtin_memcpy(&bits, &kd, sizeof bits);
  bits = (bits + 1023ULL) << 52;  // low bits of kd hold n: the biased exponent of 2^n
  double scale;
  __builtin_memcpy(&scale, &bits, sizeof scale);
  return p * scale;
}

}  // namespace

void ANNULUS_GP_QUERY_NAME(const GpQueryData& g, const double* x, double* k, double& mean,
                           double& variance) {
  const int n = g.n;
  for (int i = 0; i < n; ++i) k[i] = 0.0;
  for (int j = 0; j < g.d; ++j) {
    const double xs = x[j] * g.invLengthScales[j];
    const double* col = g.points + static_cast<long>(j) * n;
    for (int i = 0; i < n; ++i) {
      const double t = col[i] - xs;
      k[i] += t * t;
    }
  }
  constexpr double kSqrt5 = 2.23606797749978969641;
  const double s2 = g.signalVariance;
  for (int i = 0; i < n; ++i) {
    const double a = kSqrt5 * __builtin_sqrt(k[i]);
    k[i] = s2 * (1.0 + a + a * a * (1.0 / 3.0)) * expNegative(a);
  }
  double m = 0.0;
  for (int i = 0; i < n; ++i) m += k[i] * g.alpha[i];
    // |v|^2 with v = L^-1 k, 16 rows at a time held in registers while the columns stream past (a
    // row block needs columns 0..its last row: L^-1 is lower). An axpy per column instead would
    // store and reload v 80 times. L^-1 is stored with ld >= n rows, the padding zero, so a block
    // may run past row n-1 and the padded rows add 0.
#if defined(__AVX__)
  typedef double Vec
      __attribute__((vector_size(32)));  // GCC vector extension: one register of doubles
#else
  typedef double Vec __attribute__((vector_size(16)));
#endif
  constexpr int kLanes = static_cast<int>(sizeof(Vec) / sizeof(double));
  constexpr int kAcc = 16 / kLanes;
  double q = 0.0;
  for (int i0 = 0; i0 < n; i0 += 16) {
    Vec acc[kAcc] = {};
    const int jEnd = i0 + 16 < n ? i0 + 16 : n;
    for (int j = 0; j < jEnd; ++j) {
      const double kj = k[j];
      const double* c = g.linv + static_cast<long>(j) * g.ld + i0;
      for (int a = 0; a < kAcc; ++a) {
        Vec ca;  // an unaligned load
        __builtin_memcpy(&ca, c + a * kLanes, sizeof ca);
        acc[a] += ca * kj;
      }
    }
    Vec sq = acc[0] * acc[0];
    for (int a = 1; a < kAcc; ++a) sq += acc[a] * acc[a];
    for (int l = 0; l < kLanes; ++l) q += sq[l];
  }
  mean = m;
  const double var = s2 - q;
  variance = (var > 0.0 ? var : 0.0) + g.noiseVariance;
}
