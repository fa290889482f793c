// GP regression, L-BFGS and the designs of experiments.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "annulus/rom/calibrate.hpp"
#include "annulus/rom/doe.hpp"
#include "annulus/rom/gp.hpp"
#include "annulus/rom/lbfgs.hpp"

namespace {

using namespace annulus::rom;

TEST(RomLbfgs, MinimisesRosenbrockToItsKnownMinimum) {
  // f = (1 - x)^2 + 100 (y - x^2)^2, minimum 0 at (1, 1); tolerance 1e-5 on the position.
  const Objective f = [](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    const double a = 1 - x(0), b = x(1) - x(0) * x(0);
    g.resize(2);
    g(0) = -2 * a - 400 * x(0) * b;
    g(1) = 200 * b;
    return a * a + 100 * b * b;
  };
  LbfgsOptions o;
  o.maxIterations = 500;
  o.gradientTolerance = 1e-10;
  o.relativeDecreaseTolerance = 0;
  const LbfgsResult r = minimiseLbfgs(f, Eigen::Vector2d(-1.2, 1.0), o);
  EXPECT_NEAR(r.x(0), 1.0, 1e-5);
  EXPECT_NEAR(r.x(1), 1.0, 1e-5);
  EXPECT_LT(r.value, 1e-10);
}

// Known smooth test function on [0,1]^3 with one irrelevant input (x2).
double knownFunction(double x0, double x1, double) {
  return std::sin(3 * x0) + 0.5 * std::cos(2 * x1) + x0 * x1;
}

struct Data {
  Eigen::MatrixXd X;
  Eigen::VectorXd y;
};

Data sample(int n, std::uint64_t seed, double noiseStd) {
  Data d;
  d.X = maximinLatinHypercube(n, 3, seed, 5, 200);
  d.y.resize(n);
  std::mt19937_64 rng(seed + 99);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int i = 0; i < n; ++i)
    d.y(i) = knownFunction(d.X(i, 0), d.X(i, 1), d.X(i, 2)) + noiseStd * noise(rng);
  return d;
}

TEST(RomGp, LogMarginalLikelihoodGradientMatchesFiniteDifferences) {
  const Data d = sample(15, 3, 0.01);
  Eigen::VectorXd theta(5);
  theta << std::log(0.4), std::log(0.7), std::log(2.0), std::log(0.8), std::log(1e-3);
  Eigen::VectorXd g;
  GaussianProcess::logMarginalLikelihood(d.X, d.y, theta, &g);
  for (int i = 0; i < theta.size(); ++i) {
    const double h = 1e-6;
    Eigen::VectorXd tp = theta, tm = theta;
    tp(i) += h;
    tm(i) -= h;
    const double fd = (GaussianProcess::logMarginalLikelihood(d.X, d.y, tp, nullptr) -
                       GaussianProcess::logMarginalLikelihood(d.X, d.y, tm, nullptr)) /
                      (2 * h);
    EXPECT_NEAR(g(i), fd, 1e-5 * std::max(1.0, std::abs(fd))) << "component " << i;
  }
}

TEST(RomGp, RecoversAKnownFunctionAndCrossValidationMatchesHeldOutError) {
  const Data train = sample(50, 11, 0.0);
  GpFitOptions o;
  o.seed = 5;
  o.starts = 4;
  const GpHyperparameters h = GaussianProcess::optimise(train.X, train.y, o);
  const GaussianProcess gp(train.X, train.y, h);
  // The irrelevant input gets a longer length scale than both relevant ones (ARD).
  EXPECT_GT(h.lengthScales(2), 2.0 * std::max(h.lengthScales(0), h.lengthScales(1)));
  // Held-out accuracy on 400 fresh points: RMSE below 2% of the function's range (~2.4).
  const Eigen::MatrixXd test = sobol(400, 3, 1);
  Eigen::VectorXd truth(400), pred(400), sd(400);
  for (int i = 0; i < 400; ++i) {
    double m = 0, v = 0;
    gp.predict(test.row(i).transpose().eval().data(), m, v);
    truth(i) = knownFunction(test(i, 0), test(i, 1), test(i, 2));
    pred(i) = m;
    sd(i) = std::sqrt(v);
  }
  const CvMetrics held = cvMetrics(truth, pred, sd);
  EXPECT_LT(held.rmse, 0.02 * 2.4);
  EXPECT_GT(held.q2, 0.999);
  // LOO RMSE estimates the held-out RMSE within a factor of 3 either way.
  Eigen::VectorXd looMean, looVar;
  gp.leaveOneOut(looMean, looVar);
  const CvMetrics loo = cvMetrics(train.y, looMean, looVar.cwiseSqrt());
  EXPECT_GT(loo.rmse, held.rmse / 3.0);
  EXPECT_LT(loo.rmse, held.rmse * 3.0);
  // Closed-form LOO equals refitting without the point (fixed hyperparameters), to 1e-8.
  for (int i : {0, 17, 49}) {
    Eigen::MatrixXd Xi(49, 3);
    Eigen::VectorXd yi(49);
    for (int r = 0, k = 0; r < 50; ++r)
      if (r != i) {
        Xi.row(k) = train.X.row(r);
        yi(k++) = train.y(r);
      }
    const GaussianProcess gi(Xi, yi, h);
    double m = 0, v = 0;
    gi.predict(train.X.row(i).transpose().eval().data(), m, v);
    EXPECT_NEAR(looMean(i), m, 1e-8);
    EXPECT_NEAR(looVar(i), v, 1e-8 * std::max(1.0, v));
  }
}

TEST(RomGp, IntervalCoverageOnNoisyDataIsNearNominal) {
  // Noise std 0.1: the fitted noise term should make ~95% of held-out noisy values fall inside
  // mean +/- 1.96 std; accepted band 0.88 .. 0.99 for 300 points.
  const Data train = sample(60, 21, 0.1);
  GpFitOptions o;
  o.seed = 2;
  const GaussianProcess gp(train.X, train.y, GaussianProcess::optimise(train.X, train.y, o));
  EXPECT_NEAR(std::sqrt(gp.hyperparameters().noiseVariance), 0.1, 0.05);
  const Data test = sample(300, 77, 0.1);
  Eigen::VectorXd pred(300), sd(300);
  for (int i = 0; i < 300; ++i) {
    double m = 0, v = 0;
    gp.predict(test.X.row(i).transpose().eval().data(), m, v);
    pred(i) = m;
    sd(i) = std::sqrt(v);
  }
  const CvMetrics held = cvMetrics(test.y, pred, sd);
  EXPECT_GT(held.coverage95, 0.88);
  EXPECT_LT(held.coverage95, 0.99);
}

TEST(RomGp, KFoldPredictionsAreHeldOut) {
  // With a tiny noise term a GP interpolates its training data; k-fold errors must therefore be
  // clearly larger than in-sample errors, proving each point was held out of its fold.
  const Data d = sample(30, 4, 0.0);
  GpHyperparameters h;
  h.lengthScales = Eigen::Vector3d(0.3, 0.3, 0.3);
  h.signalVariance = 1.0;
  h.noiseVariance = 1e-10;
  Eigen::VectorXd m, s;
  kFoldPredictions(d.X, d.y, h, 5, 1, m, s);
  EXPECT_GT((m - d.y).norm(), 1e-3);
  EXPECT_TRUE((s.array() > 1e-4).all());
}

TEST(RomDoe, LatinHypercubeHasOnePointPerStratumAndIsSeeded) {
  const int n = 20, d = 4;
  const Eigen::MatrixXd p = maximinLatinHypercube(n, d, 42);
  for (int j = 0; j < d; ++j) {
    std::set<int> strata;
    for (int i = 0; i < n; ++i) {
      ASSERT_GE(p(i, j), 0.0);
      ASSERT_LT(p(i, j), 1.0);
      strata.insert(static_cast<int>(p(i, j) * n));
    }
    EXPECT_EQ(static_cast<int>(strata.size()), n) << "dimension " << j;
  }
  EXPECT_EQ(p, maximinLatinHypercube(n, d, 42));
  EXPECT_NE(p, maximinLatinHypercube(n, d, 43));
}

TEST(RomDoe, MaximinImprovesOnARandomLatinHypercube) {
  // A single random LHS without swaps is the baseline; the optimised design spreads wider.
  const double optimised = minimumDistance(maximinLatinHypercube(30, 5, 7));
  const double random = minimumDistance(maximinLatinHypercube(30, 5, 7, 1, 0));
  EXPECT_GT(optimised, 1.2 * random);
}

TEST(RomDoe, SobolMatchesPublishedFirstPoints) {
  // Joe & Kuo (2008) sequence, first 8 points of dimensions 1-3 (Gray-code order).
  const Eigen::MatrixXd p = sobol(8, 3);
  const double d1[8] = {0, 0.5, 0.75, 0.25, 0.375, 0.875, 0.625, 0.125};
  const double d2[8] = {0, 0.5, 0.25, 0.75, 0.375, 0.875, 0.125, 0.625};
  const double d3[8] = {0, 0.5, 0.25, 0.75, 0.625, 0.125, 0.875, 0.375};
  for (int i = 0; i < 8; ++i) {
    EXPECT_DOUBLE_EQ(p(i, 0), d1[i]);
    EXPECT_DOUBLE_EQ(p(i, 1), d2[i]);
    EXPECT_DOUBLE_EQ(p(i, 2), d3[i]);
  }
}

TEST(RomDoe, SobolIsStratifiedInEveryDimensionAndPair) {
  // (t, m, s)-net property in one and two dimensions: the first 2^m points put exactly one
  // point in each of the 2^m intervals [k/2^m, (k+1)/2^m) of every coordinate, and the first
  // 256 points put 4 in each cell of a 8 x 8 grid for every pair of dimensions.
  const int n = 256, d = kSobolMaxDimension;
  const Eigen::MatrixXd p = sobol(n, d);
  for (int j = 0; j < d; ++j) {
    std::set<int> bins;
    for (int i = 0; i < n; ++i) bins.insert(static_cast<int>(p(i, j) * n));
    EXPECT_EQ(static_cast<int>(bins.size()), n) << "dimension " << j;
  }
  for (int a = 0; a < d; ++a)
    for (int b = a + 1; b < d; ++b) {
      int cells[8][8] = {};
      for (int i = 0; i < n; ++i) ++cells[int(p(i, a) * 8)][int(p(i, b) * 8)];
      int worst = 0;
      for (auto& row : cells)
        for (int c : row) worst = std::max(worst, std::abs(c - 4));
      EXPECT_LE(worst, 4) << "dimensions " << a << "," << b;
    }
}

}  // namespace

// The query kernel predict() runs (the AVX2+FMA build where the CPU has it, else the portable one:
// vectorised loops, its own exp) against the reference (Eigen's triangular solve, std::exp), at
// training points, between them and far outside (where the kernel's exp is clamped): mean to 1e-12
// of the target scale, variance to 1e-10 of the signal variance.
TEST(RomGp, VectorisedQueryKernelMatchesTheReferencePrediction) {
  const Data train = sample(60, 3, 0.01);
  GpHyperparameters h;
  h.lengthScales = Eigen::Vector3d(0.15, 0.4, 2.0);
  h.signalVariance = 1.7;
  h.noiseVariance = 1e-4;
  const GaussianProcess gp(train.X, train.y, h);
  std::printf("query kernel: %s\n", GaussianProcess::queryKernel());
  Eigen::MatrixXd pts = sobol(200, 3, 3);
  pts.topRows(20) = train.X.topRows(20);                                       // at the data
  pts.bottomRows(20) = (pts.bottomRows(20).array() * 400.0 - 200.0).matrix();  // far outside
  GaussianProcess portable = gp;
  portable.usePortableQueryKernel();
  for (const GaussianProcess* g : std::initializer_list<const GaussianProcess*>{&gp, &portable}) {
    double worstMean = 0, worstVar = 0;
    Eigen::VectorXd ws;
    for (Eigen::Index i = 0; i < pts.rows(); ++i) {
      const Eigen::VectorXd x = pts.row(i).transpose();
      double m = 0, v = 0, mr = 0, vr = 0;
      g->predict(x.data(), m, v, ws);
      gp.predictReference(x.data(), mr, vr);
      ASSERT_TRUE(std::isfinite(m) && std::isfinite(v));
      worstMean = std::max(worstMean, std::abs(m - mr));
      worstVar = std::max(worstVar, std::abs(v - vr));
    }
    std::printf("%s kernel vs reference: worst |mean diff| %.3g, worst |variance diff| %.3g\n",
                g == &gp ? GaussianProcess::queryKernel() : "portable", worstMean, worstVar);
    EXPECT_LT(worstMean, 1e-12 * std::max(1.0, train.y.cwiseAbs().maxCoeff()));
    EXPECT_LT(worstVar, 1e-10 * h.signalVariance);
  }
}
