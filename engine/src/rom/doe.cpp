#include "annulus/rom/doe.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

namespace annulus::rom {

double minimumDistance(const Eigen::MatrixXd& p) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    for (Eigen::Index j = 0; j < i; ++j) best = std::min(best, (p.row(i) - p.row(j)).squaredNorm());
  return std::sqrt(best);
}

Eigen::MatrixXd maximinLatinHypercube(int n, int d, std::uint64_t seed, int candidates,
                                      int swapIterations) {
  if (n < 1 || d < 1) throw std::invalid_argument("maximinLatinHypercube: n and d must be >= 1");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Strata permutation per dimension plus a jitter inside each stratum.
  auto randomDesign = [&]() {
    Eigen::MatrixXd p(n, d);
    std::vector<int> perm(n);
    for (int j = 0; j < d; ++j) {
      std::iota(perm.begin(), perm.end(), 0);
      std::shuffle(perm.begin(), perm.end(), rng);
      for (int i = 0; i < n; ++i) p(i, j) = (perm[i] + unit(rng)) / n;
    }
    return p;
  };
  Eigen::MatrixXd best = randomDesign();
  double bestD = minimumDistance(best);
  for (int c = 1; c < candidates; ++c) {
    Eigen::MatrixXd p = randomDesign();
    const double dist = minimumDistance(p);
    if (dist > bestD) {
      bestD = dist;
      best = std::move(p);
    }
  }
  // Swapping two points' coordinates in one dimension keeps the Latin property.
  if (n >= 2) {
    std::uniform_int_distribution<int> pick(0, n - 1), dim(0, d - 1);
    for (int it = 0; it < swapIterations; ++it) {
      const int a = pick(rng), b = pick(rng), j = dim(rng);
      if (a == b) continue;
      std::swap(best(a, j), best(b, j));
      const double dist = minimumDistance(best);
      if (dist > bestD)
        bestD = dist;
      else
        std::swap(best(a, j), best(b, j));
    }
  }
  return best;
}

namespace {

struct SobolDirection {
  int s;                      // degree of the primitive polynomial
  unsigned a;                 // its interior coefficients
  std::array<unsigned, 5> m;  // initial direction integers m_1..m_s
};

// Joe & Kuo (2008), new-joe-kuo-6.21201, dimensions 2..10 (dimension 1 is the van der Corput
// sequence).
constexpr std::array<SobolDirection, kSobolMaxDimension - 1> kDirections = {{
    {1, 0, {1, 0, 0, 0, 0}},
    {2, 1, {1, 3, 0, 0, 0}},
    {3, 1, {1, 3, 1, 0, 0}},
    {3, 2, {1, 1, 1, 0, 0}},
    {4, 1, {1, 1, 3, 3, 0}},
    {4, 4, {1, 3, 5, 13, 0}},
    {5, 2, {1, 1, 5, 5, 17}},
    {5, 4, {1, 1, 5, 5, 5}},
    {5, 7, {1, 1, 7, 11, 19}},
}};

constexpr int kBits = 32;

}  // namespace

Eigen::MatrixXd sobol(int n, int d, int skip) {
  if (d < 1 || d > kSobolMaxDimension)
    throw std::invalid_argument("sobol: dimension must be 1.." +
                                std::to_string(kSobolMaxDimension));
  std::vector<std::array<std::uint32_t, kBits>> v(d);
  for (int k = 0; k < kBits; ++k) v[0][k] = std::uint32_t(1) << (kBits - 1 - k);
  for (int j = 1; j < d; ++j) {
    const SobolDirection& dir = kDirections[j - 1];
    for (int k = 0; k < dir.s; ++k) v[j][k] = dir.m[k] << (kBits - 1 - k);
    for (int k = dir.s; k < kBits; ++k) {
      std::uint32_t x = v[j][k - dir.s] ^ (v[j][k - dir.s] >> dir.s);
      for (int b = 1; b < dir.s; ++b)
        if ((dir.a >> (dir.s - 1 - b)) & 1u) x ^= v[j][k - b];
      v[j][k] = x;
    }
  }
  // Gray-code construction (Antonov & Saleev): point i+1 = point i xor v[c], c = lowest zero bit of
  // i.
  Eigen::MatrixXd out(n, d);
  std::vector<std::uint32_t> x(d, 0);
  const int total = skip + n;
  for (int i = 0; i < total; ++i) {
    if (i >= skip)
      for (int j = 0; j < d; ++j) out(i - skip, j) = double(x[j]) / 4294967296.0;
    int c = 0;
    for (unsigned t = static_cast<unsigned>(i); t & 1u; t >>= 1) ++c;
    for (int j = 0; j < d; ++j) x[j] ^= v[j][c];
  }
  return out;
}

}  // namespace annulus::rom
