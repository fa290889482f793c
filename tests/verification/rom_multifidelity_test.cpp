// Verification of the two-level co-kriging (engine/include/annulus/rom/cokriging.hpp) on the
// published one-dimensional two-fidelity case of Forrester, Sobester & Keane (2007), "Multi-
// fidelity optimization via surrogate modelling", Proc. R. Soc. A 463: y_h(x) = (6x - 2)^2
// sin(12x - 4), y_l(x) = 0.5 y_h(x) + 10 (x - 0.5) - 5 on [0, 1], 11 coarse points and the 4
// nested fine points x = 0, 0.4, 0.6, 1. In the paper co-kriging recovers y_h from these 4 fine
// points where kriging of the fine points alone misses the minimum near x = 0.76; y_h = 2 y_l +
// 20 - 20 x, so the scale factor is rho = 2 exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "annulus/rom/cokriging.hpp"

namespace annulus::rom {
namespace {

double forresterHigh(double x) { return (6 * x - 2) * (6 * x - 2) * std::sin(12 * x - 4); }
double forresterLow(double x) { return 0.5 * forresterHigh(x) + 10 * (x - 0.5) - 5; }

Eigen::MatrixXd column(const std::vector<double>& xs) {
  Eigen::MatrixXd X(static_cast<Eigen::Index>(xs.size()), 1);
  for (std::size_t i = 0; i < xs.size(); ++i) X(static_cast<Eigen::Index>(i), 0) = xs[i];
  return X;
}

Eigen::VectorXd values(const Eigen::MatrixXd& X, double (*f)(double)) {
  Eigen::VectorXd y(X.rows());
  for (Eigen::Index i = 0; i < X.rows(); ++i) y(i) = f(X(i, 0));
  return y;
}

// Both levels normalised by the coarse data's mean and std (as the calibration does).
struct Normalisation {
  double mean = 0, scale = 1;
  explicit Normalisation(const Eigen::VectorXd& y) {
    mean = y.mean();
    scale = std::sqrt((y.array() - mean).square().sum() / double(y.size() - 1));
  }
  Eigen::VectorXd apply(const Eigen::VectorXd& y) const { return (y.array() - mean) / scale; }
};

GaussianProcess fitGp(const Eigen::MatrixXd& X, const Eigen::VectorXd& t) {
  GpFitOptions o;
  o.seed = 11;
  return GaussianProcess(X, t, GaussianProcess::optimise(X, t, o));
}

const std::vector<double> kCoarseX = {0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
const std::vector<double> kFineX = {0, 0.4, 0.6, 1.0};

struct ForresterCase {
  Eigen::MatrixXd Xc = column(kCoarseX), Xf = column(kFineX);
  Eigen::VectorXd yc = values(Xc, forresterLow), yf = values(Xf, forresterHigh);
  Normalisation norm{yc};
  GaussianProcess coarse = fitGp(Xc, norm.apply(yc));
  CoKriging fine() const {
    GpFitOptions o;
    o.seed = 12;
    const Eigen::VectorXd t = norm.apply(yf);
    return CoKriging(coarse, Xf, t, CoKriging::fit(coarse, Xf, t, o));
  }
};

// RMSE against y_h on 201 evenly spaced points of [0, 1] of a predictor in normalised units.
template <class Predict>
double rmseOnGrid(const Predict& predict, double mean, double scale) {
  double ss = 0;
  constexpr int kGrid = 201;
  for (int i = 0; i < kGrid; ++i) {
    const double x = i / double(kGrid - 1);
    const double e = mean + scale * predict(x) - forresterHigh(x);
    ss += e * e;
  }
  return std::sqrt(ss / kGrid);
}

TEST(RomMultiFidelity, ForresterSobesterKeane2007CoKrigingBeatsBothSingleLevels) {
  const ForresterCase c;
  const CoKriging ck = c.fine();
  // rho = 2 in the paper's construction; with 4 fine points ML recovers it within 10 %.
  EXPECT_NEAR(ck.parameters().rho, 2.0, 0.2);
  const double rmseCoKriging = rmseOnGrid(
      [&](double x) {
        double m = 0, v = 0;
        ck.predict(&x, m, v);
        return m;
      },
      c.norm.mean, c.norm.scale);
  // The coarse GP served as if it were the fine level.
  const double rmseCoarse = rmseOnGrid(
      [&](double x) {
        double m = 0, v = 0;
        c.coarse.predict(&x, m, v);
        return m;
      },
      c.norm.mean, c.norm.scale);
  // Kriging of the 4 fine points alone (normalised by their own mean and std).
  const Normalisation fineNorm(c.yf);
  const GaussianProcess single = fitGp(c.Xf, fineNorm.apply(c.yf));
  const double rmseSingle = rmseOnGrid(
      [&](double x) {
        double m = 0, v = 0;
        single.predict(&x, m, v);
        return m;
      },
      fineNorm.mean, fineNorm.scale);
  // "Far below": y_h spans -6 .. 16 on [0, 1]; co-kriging at most a tenth of either error.
  EXPECT_LT(rmseCoKriging, 0.1 * rmseCoarse);
  EXPECT_LT(rmseCoKriging, 0.1 * rmseSingle);
  EXPECT_LT(rmseCoKriging, 0.5);
  RecordProperty("rho", std::to_string(ck.parameters().rho));
  RecordProperty("rmse_cokriging", std::to_string(rmseCoKriging));
  RecordProperty("rmse_coarse", std::to_string(rmseCoarse));
  RecordProperty("rmse_single_fine", std::to_string(rmseSingle));
}

TEST(RomMultiFidelity, ForresterVarianceIsRhoSquaredCoarsePlusDelta) {
  const ForresterCase c;
  const CoKriging ck = c.fine();
  const double rho = ck.parameters().rho;
  for (double x : {0.05, 0.33, 0.76, 0.95}) {
    double m = 0, v = 0, mc = 0, vc = 0, md = 0, vd = 0;
    ck.predict(&x, m, v);
    c.coarse.predict(&x, mc, vc);
    ck.delta().predict(&x, md, vd);
    EXPECT_NEAR(m, rho * mc + ck.parameters().beta + md, 1e-12 * (1 + std::abs(m)));
    EXPECT_NEAR(v, rho * rho * vc + vd, 1e-12 * (1 + v));
  }
  // The interval covers y_h over the grid at the 95 % level for at least 90 % of the points.
  int inside = 0;
  for (int i = 0; i <= 100; ++i) {
    const double x = i / 100.0;
    double m = 0, v = 0;
    ck.predict(&x, m, v);
    const double y = (forresterHigh(x) - c.norm.mean) / c.norm.scale;
    inside += std::abs(y - m) <= 1.96 * std::sqrt(v) ? 1 : 0;
  }
  EXPECT_GE(inside, 91);
}

// Fine data equal to the coarse data at nested points: rho = 1, beta = 0, delta = 0, and the
// fine level predicts what the coarse level does (to 1e-3 of the normalised target's unit).
TEST(RomMultiFidelity, ExactnessFineEqualToCoarseGivesUnitScaleAndZeroDelta) {
  const ForresterCase c;
  const Eigen::VectorXd tf = c.norm.apply(values(c.Xf, forresterLow));
  GpFitOptions o;
  o.seed = 5;
  const CoKrigingParameters p = CoKriging::fit(c.coarse, c.Xf, tf, o);
  EXPECT_NEAR(p.rho, 1.0, 1e-3);
  EXPECT_NEAR(p.beta, 0.0, 1e-3);
  const CoKriging ck(c.coarse, c.Xf, tf, p);
  for (int i = 0; i <= 50; ++i) {
    const double x = i / 50.0;
    double m = 0, v = 0, mc = 0, vc = 0, md = 0, vd = 0;
    ck.predict(&x, m, v);
    c.coarse.predict(&x, mc, vc);
    ck.delta().predict(&x, md, vd);
    EXPECT_NEAR(md, 0.0, 1e-3) << "x = " << x;
    EXPECT_NEAR(m, mc, 2e-3) << "x = " << x;
  }
}

// The closed-form LOO (fixed rho, beta, hyperparameters) equals refitting delta without each
// fine point and predicting it, to 1e-9 relative.
TEST(RomMultiFidelity, LeaveOneOutOverTheFinePointsEqualsExplicitRefits) {
  const ForresterCase c;
  const CoKriging ck = c.fine();
  Eigen::VectorXd looMean, looVar;
  ck.leaveOneOut(looMean, looVar);
  const Eigen::VectorXd t = c.norm.apply(c.yf);
  ASSERT_EQ(looMean.size(), t.size());
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    Eigen::MatrixXd X(t.size() - 1, 1);
    Eigen::VectorXd y(t.size() - 1);
    for (Eigen::Index j = 0, r = 0; j < t.size(); ++j)
      if (j != i) {
        X(r, 0) = c.Xf(j, 0);
        y(r++) = t(j);
      }
    const CoKriging without(c.coarse, X, y, ck.parameters());
    double m = 0, v = 0;
    const double x = c.Xf(i, 0);
    without.predict(&x, m, v);
    EXPECT_NEAR(looMean(i), m, 1e-9 * (1 + std::abs(m))) << "fine point " << i;
    EXPECT_NEAR(looVar(i), v, 1e-9 * (1 + v)) << "fine point " << i;
  }
}

TEST(RomMultiFidelity, FitIsDeterministicForASeed) {
  const ForresterCase c;
  const CoKriging a = c.fine(), b = c.fine();
  EXPECT_EQ(a.parameters().rho, b.parameters().rho);
  EXPECT_EQ(a.parameters().beta, b.parameters().beta);
  EXPECT_EQ(a.parameters().delta.lengthScales(0), b.parameters().delta.lengthScales(0));
}

}  // namespace
}  // namespace annulus::rom
