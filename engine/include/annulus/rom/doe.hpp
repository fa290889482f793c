#pragma once
// Designs of experiments on the unit hypercube [0,1]^d (rows are points): maximin Latin
// hypercube and the Sobol low-discrepancy sequence. Seeded: same arguments -> same design.
#include <Eigen/Dense>
#include <cstdint>

namespace annulus::rom {

// Latin hypercube with n points in d dimensions (one point per 1/n stratum in every dimension),
// chosen to maximise the minimum pairwise distance: best of `candidates` random designs, then
// improved by pairwise coordinate swaps (Morris & Mitchell 1995 criterion, min distance only).
Eigen::MatrixXd maximinLatinHypercube(int n, int d, std::uint64_t seed, int candidates = 20,
                                      int swapIterations = 2000);

// Minimum pairwise Euclidean distance between rows (the maximin criterion).
double minimumDistance(const Eigen::MatrixXd& points);

inline constexpr int kSobolMaxDimension = 10;

// Points `skip` .. `skip + n - 1` of the Sobol sequence (Joe & Kuo 2008 direction numbers,
// new-joe-kuo-6.21201), d <= kSobolMaxDimension. Point 0 is the origin.
Eigen::MatrixXd sobol(int n, int d, int skip = 0);

}  // namespace annulus::rom
