// The coupled solver's strip distribution (annulus/coupling/strip_comm.hpp) without MPI: threads
// of this process stand in for ranks through a shared-memory StripComm, so the ownership, the
// exact -0.0-filled sums and the agreed cancellation are checked in every build. The MPI path
// itself is tests/integration/mpi_strips_test.cpp.
#include <gtest/gtest.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "annulus/coupling/coupled_solver.hpp"
#include "annulus/coupling/strip_comm.hpp"
#include "annulus/run/physics_from_scenario.hpp"

using namespace annulus;
using namespace annulus::coupling;
using namespace annulus::structure;

namespace {

// Element-wise reductions among `size` threads (a generation counter makes it reusable).
class SharedReduction {
 public:
  explicit SharedReduction(int size) : size_(size) {}
  void reduce(double* data, int n, bool max) {
    std::unique_lock<std::mutex> lock(m_);
    const long long generation = generation_;
    if (arrived_ == 0)
      acc_.assign(data, data + n);
    else
      for (int i = 0; i < n; ++i) acc_[i] = max ? std::max(acc_[i], data[i]) : acc_[i] + data[i];
    if (++arrived_ == size_) {
      result_ = acc_;
      arrived_ = 0;
      ++generation_;
      cv_.notify_all();
    } else {
      cv_.wait(lock, [&] { return generation_ != generation; });
    }
    std::copy(result_.begin(), result_.begin() + n, data);
  }

 private:
  int size_;
  std::mutex m_;
  std::condition_variable cv_;
  int arrived_ = 0;
  long long generation_ = 0;
  std::vector<double> acc_, result_;
};

class ThreadComm final : public StripComm {
 public:
  ThreadComm(int rank, int size, SharedReduction& r) : rank_(rank), size_(size), r_(r) {}
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void allreduceSum(double* data, int n) override { r_.reduce(data, n, false); }
  void allreduceMax(double* data, int n) override { r_.reduce(data, n, true); }

 private:
  int rank_, size_;
  SharedReduction& r_;
};

// A 1.5 m vertical pipe, plucked laterally and spinning, with 3 strips: of 2 ranks, rank 0 owns
// strips 0 and 2, rank 1 strip 1.
Scenario scenario(int strips = 3, double flowRate_L_min = 0.0) {
  std::string text = R"(
name: strip-comm
well: {hole_diameter_m: 0.076, inclination_deg: 0.0,
       formation: {youngs_modulus_Pa: 52.0e9, poisson_ratio: 0.26}}
string: {length_m: 1.5, outer_diameter_m: 0.071, inner_diameter_m: 0.061, elements: 12,
         material: {youngs_modulus_Pa: 205.0e9, poisson_ratio: 0.29, density_kg_m3: 7850}}
fluid: {density_kg_m3: 1000, flow_rate_L_min: FLOW,
        rheology: {model: newtonian, kinematic_viscosity_m2_s: 1.0e-6},
        particle_spacing_m: 0.0006, strips: STRIPS}
operation: {rotary_speed_rpm: 300, feed_force_N: 0, pump_pressure_Pa: 0}
contact: {friction_coefficient: 0.3}
boundary: {top_lateral: centred, bit_lateral: centred}
simulation: {end_time_s: 0.1, output_interval_s: 0.001, rho_infinity: 1.0}
)";
  text.replace(text.find("FLOW"), 4, std::to_string(flowRate_L_min));
  text.replace(text.find("STRIPS"), 6, std::to_string(strips));
  return loadScenarioText(text);
}

struct Outcome {
  Eigen::VectorXd q, v;
  std::vector<StripReport> strips;
  long long iterations = 0, fluidSteps = 0;
  double torque = 0.0;
  Eigen::Vector2d force = Eigen::Vector2d::Zero();
  std::vector<std::vector<fluid::Vec3>> ownedParticles;  // by strip; empty where not owned
  std::string error;
};

Outcome run(std::shared_ptr<StripComm> comm, int couplingSteps,
            std::function<bool()> cancelled = {}, int threads = 1, const Scenario& s = scenario()) {
#ifdef _OPENMP
  omp_set_num_threads(threads);  // this thread's regions (1: the comparison is about the ranks)
#endif
  Outcome o;
  try {
    const DerivedQuantities d = derive(s);
    CouplingOptions co;
    co.couplingStep_s = 5e-4;
    co.comm = comm;
    co.cancelled = std::move(cancelled);
    CoupledSolver c(coupledModelFromScenario(s, d), solverOptionsFromScenario(s), co);
    StructureSolver& st = c.structure();
    const StructureModel& m = st.model();
    Eigen::VectorXd q = st.positions(), v = Eigen::VectorXd::Zero(q.size());
    for (int i = 0; i < m.nodes; ++i) {
      const double z = m.length_m() * i / (m.nodes - 1);
      q(6 * i + kX) = 0.4e-3 * std::sin(kPi * z / m.length_m());
      q(6 * i + kSlopeX) = 0.4e-3 * kPi / m.length_m() * std::cos(kPi * z / m.length_m());
    }
    st.setState(0.0, q, v);
    for (int k = 0; k < couplingSteps; ++k) c.advance(c.couplingStep_s());
    o.q = st.positions();
    o.v = st.velocities();
    o.strips = c.strips();
    o.iterations = c.statistics().iterations;
    o.fluidSteps = c.statistics().fluidSteps;
    o.torque = c.fluidTorque_Nm();
    o.force = c.fluidForce_N();
    for (int k = 0; k < c.map().strips(); ++k)
      o.ownedParticles.push_back(c.ownsStrip(k) ? c.strip(k).particles().position_m
                                                : std::vector<fluid::Vec3>{});
  } catch (const std::exception& e) {
    o.error = e.what();
  }
  return o;
}

std::vector<Outcome> runRanks(int size, int couplingSteps,
                              std::function<std::function<bool()>(int)> cancelled = {}) {
  SharedReduction shared(size);
  std::vector<Outcome> out(static_cast<std::size_t>(size));
  std::vector<std::thread> threads;
  for (int r = 0; r < size; ++r)
    threads.emplace_back([&, r] {
      out[static_cast<std::size_t>(r)] =
          run(std::make_shared<ThreadComm>(r, size, shared), couplingSteps,
              cancelled ? cancelled(r) : std::function<bool()>{});
    });
  for (auto& t : threads) t.join();
  return out;
}

}  // namespace

TEST(StripComm, OwnershipIsStripModuloRanks) {
  SharedReduction unused(3);
  const ThreadComm r1(1, 3, unused);
  EXPECT_FALSE(r1.owns(0));
  EXPECT_TRUE(r1.owns(1));
  EXPECT_TRUE(r1.owns(4));
  const StripComm serial;
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(serial.owns(k));
  EXPECT_EQ(serial.size(), 1);
}

TEST(StripComm, NegativeZeroFillersSumToTheOwnersValuesBitForBit) {
  // The reduction's premise: x + -0.0 == x for every x, +0.0 and -0.0 included (a +0.0 filler
  // would turn an owner's -0.0 into +0.0).
  for (const double x : {0.0, -0.0, 1e-310, -3.5, 1e300}) {
    const double y = x + -0.0;
    EXPECT_EQ(std::signbit(x), std::signbit(y)) << x;
    EXPECT_EQ(x, y);
  }
  EXPECT_TRUE(std::isnan(std::nan("") + -0.0));
}

TEST(StripComm, TwoRanksInOneProcessGiveTheSerialCoupledRunExactly) {
  const Outcome serial = run(nullptr, 4);
  ASSERT_TRUE(serial.error.empty()) << serial.error;
  const std::vector<Outcome> ranks = runRanks(2, 4);
  ASSERT_GT(serial.fluidSteps, 0);
  for (std::size_t r = 0; r < ranks.size(); ++r) {
    const Outcome& o = ranks[r];
    ASSERT_TRUE(o.error.empty()) << "rank " << r << ": " << o.error;
    EXPECT_TRUE(o.q == serial.q) << "rank " << r << " positions, max diff "
                                 << (o.q - serial.q).cwiseAbs().maxCoeff();
    EXPECT_TRUE(o.v == serial.v) << "rank " << r << " velocities";
    EXPECT_EQ(o.iterations, serial.iterations);
    EXPECT_EQ(o.fluidSteps, serial.fluidSteps);
    EXPECT_EQ(o.torque, serial.torque);
    EXPECT_TRUE(o.force == serial.force);
    ASSERT_EQ(o.strips.size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_TRUE(o.strips[k].force_N_m == serial.strips[k].force_N_m)
          << "rank " << r << " strip " << k;
      EXPECT_EQ(o.strips[k].torque_Nm_m, serial.strips[k].torque_Nm_m)
          << "rank " << r << " strip " << k;
      EXPECT_EQ(o.strips[k].eccentricity, serial.strips[k].eccentricity);
      EXPECT_EQ(o.strips[k].offsetClamped, serial.strips[k].offsetClamped);
      EXPECT_EQ(o.strips[k].particles, serial.strips[k].particles);
      // Only the owner stepped the strip, and its particles are where the serial run's are.
      EXPECT_EQ(!o.ownedParticles[k].empty(), static_cast<int>(k) % 2 == static_cast<int>(r));
      if (!o.ownedParticles[k].empty()) {
        EXPECT_TRUE(o.ownedParticles[k] == serial.ownedParticles[k]) << k;
      }
    }
    EXPECT_NE(serial.strips[1].torque_Nm_m, 0.0);  // the spin loads the strips: not a trivial zero
  }
}

TEST(StripComm, ACancellationSeenByOneRankEndsEveryRank) {
  // Rank 1 alone is cancelled at its third poll; rank 0 never is. Neither may be left waiting.
  const std::vector<Outcome> ranks = runRanks(2, 6, [](int r) -> std::function<bool()> {
    auto polls = std::make_shared<int>(0);
    return [r, polls] { return r == 1 && ++*polls >= 3; };
  });
  for (std::size_t r = 0; r < ranks.size(); ++r)
    EXPECT_EQ(ranks[r].error, "cancelled") << "rank " << r;
}

#ifdef _OPENMP
TEST(StripComm, OneStripOnTwoThreadsGivesTheOneThreadRunBitForBit) {
  // Fewer strips than threads: the strip's own particle loops take the threads (chunked, with the
  // wall loads summed in particle order), and the result must not depend on how many there are.
  // With an axial flow, the axial field's viscous step reads its neighbours' old values.
  const Scenario s = scenario(1, 40.0);
  const Outcome one = run(nullptr, 4, {}, 1, s);
  const Outcome two = run(nullptr, 4, {}, 2, s);
  ASSERT_TRUE(one.error.empty()) << one.error;
  ASSERT_TRUE(two.error.empty()) << two.error;
  ASSERT_GT(one.fluidSteps, 0);
  EXPECT_TRUE(two.q == one.q) << "max position difference "
                              << (two.q - one.q).cwiseAbs().maxCoeff();
  EXPECT_TRUE(two.v == one.v);
  EXPECT_EQ(two.iterations, one.iterations);
  EXPECT_EQ(two.torque, one.torque);
  EXPECT_TRUE(two.force == one.force);
  ASSERT_EQ(two.ownedParticles.size(), 1u);
  EXPECT_TRUE(two.ownedParticles[0] == one.ownedParticles[0]);
  omp_set_num_threads(1);
}
#endif
