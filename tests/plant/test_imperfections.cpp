// Unit tests of the imperfections of framework/plant (eq. 30-33) on a toy plant.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ffmpc/plant/actuation.hpp"
#include "ffmpc/plant/delay_line.hpp"
#include "ffmpc/plant/imperfect_plant.hpp"
#include "ffmpc/plant/random.hpp"
#include "ffmpc/plant/sensing.hpp"
#include "ffmpc/plant/torque_pid.hpp"

namespace ffmpc::plant {
namespace {

// Unit inertias, no coupling: v += τ dt, q += v dt. Records the torques it was given.
class ToyPlant final : public Plant {
 public:
  explicit ToyPlant(int n, double rate_hz = 2000.0) : n_(n), rate_(rate_hz) {
    state_.q.setZero(n);
    state_.v.setZero(n);
  }
  int nq() const override { return n_; }
  int nv() const override { return n_; }
  double rate_hz() const override { return rate_; }
  Status reset(const Eigen::Ref<const Eigen::VectorXd>& q0,
               const Eigen::Ref<const Eigen::VectorXd>& v0) override {
    if (q0.size() != n_ || v0.size() != n_) return fail(ErrorKind::invalid_argument, "size");
    state_.time = 0.0;
    state_.q = q0;
    state_.v = v0;
    state_.contact_force.setZero();
    state_.normal_force = 0.0;
    applied.clear();
    return {};
  }
  void step(const Eigen::Ref<const Eigen::VectorXd>& tau) override {
    const double dt = 1.0 / rate_;
    applied.emplace_back(tau);
    state_.v += dt * tau;
    state_.q += dt * state_.v;
    state_.time += dt;
    // A force that tells the cycles apart, for the delay tests.
    state_.contact_force = Eigen::Vector3d(1.0, 2.0, 3.0) * state_.time;
    state_.normal_force = state_.force_axis.dot(state_.contact_force);
  }
  const PlantState& state() const override { return state_; }

  std::vector<Eigen::VectorXd> applied;

 private:
  int n_;
  double rate_;
  PlantState state_;
};

// Dynamic-size vectors only: GCC 12 with AVX-512 warns falsely on fixed-size ones passed as
// Eigen::Ref<VectorXd>.
Eigen::VectorXd vec(std::initializer_list<double> values) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double value : values) x[i++] = value;
  return x;
}

// Mean and standard deviation of a sample.
std::pair<double, double> moments(const std::vector<double>& x) {
  double mean = 0.0;
  for (double xi : x) mean += xi;
  mean /= static_cast<double>(x.size());
  double var = 0.0;
  for (double xi : x) var += (xi - mean) * (xi - mean);
  return {mean, std::sqrt(var / static_cast<double>(x.size() - 1))};
}

TEST(Rng, SameSeedSameSequenceOtherSeedOther) {
  Rng a(19), b(19), c(71);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const double xa = a.normal(), xb = b.normal(), xc = c.normal();
    EXPECT_EQ(xa, xb);
    differs = differs || xa != xc;
    EXPECT_EQ(a.uniform01(), b.uniform01());
  }
  EXPECT_TRUE(differs);
}

TEST(Rng, UniformBoundsAndDegenerateRange) {
  Rng rng(7);
  std::vector<double> x;
  for (int i = 0; i < 100000; ++i) {
    x.push_back(rng.uniform(0.8, 1.2));
    ASSERT_GE(x.back(), 0.8);
    ASSERT_LT(x.back(), 1.2);
  }
  const auto [mean, sd] = moments(x);
  // Mean 1, standard deviation 0.4 / sqrt(12); 5 standard errors of tolerance.
  EXPECT_NEAR(mean, 1.0, 5.0 * 0.1155 / std::sqrt(1e5));
  EXPECT_NEAR(sd, 0.4 / std::sqrt(12.0), 2e-3);
  EXPECT_EQ(rng.uniform(2.0, 2.0), 2.0);
}

TEST(Rng, NormalMoments) {
  Rng rng(41);
  std::vector<double> x;
  int beyond_3_sigma = 0;
  for (int i = 0; i < 200000; ++i) {
    x.push_back(rng.normal(0.5, 2.0));
    beyond_3_sigma += std::abs(x.back() - 0.5) > 6.0;
  }
  const auto [mean, sd] = moments(x);
  EXPECT_NEAR(mean, 0.5, 5.0 * 2.0 / std::sqrt(2e5));
  EXPECT_NEAR(sd, 2.0, 0.02);
  // P(|z| > 3) = 0.0027: a uniform or a truncated transform would fail this.
  EXPECT_NEAR(beyond_3_sigma / 2e5, 0.0027, 0.0006);
}

TEST(DelayLine, DelaysByExactlyTheGivenSamples) {
  for (int delay : {0, 1, 3}) {
    DelayLine line(delay, 2);
    line.fill(vec({-1.0, -1.0}));
    for (int k = 0; k < 10; ++k) {
      const Eigen::VectorXd& out = line.push(vec({1.0 * k, 10.0 * k}));
      const double expected = k < delay ? -1.0 : k - delay;
      EXPECT_EQ(out[0], expected) << "delay " << delay << " k " << k;
    }
  }
}

PlantState sample_state(int n, double time) {
  PlantState s;
  s.time = time;
  s.q = Eigen::VectorXd::Constant(n, time);
  s.v = Eigen::VectorXd::Constant(n, -time);
  s.contact_force = Eigen::Vector3d(0.0, 0.0, 10.0 * time);
  s.force_axis = Eigen::Vector3d::UnitZ();
  s.normal_force = 10.0 * time;
  return s;
}

TEST(SensingModel, DelayIsExactWithoutNoise) {
  SensingSettings settings;
  settings.delay_cycles = 2;
  settings.state_noise.reset();
  settings.force_noise.reset();
  SensingModel sensing(settings, 3, 3);
  Rng rng(1);
  Measurement m;
  sensing.reset(sample_state(3, 0.0), rng, m);
  EXPECT_EQ(m.q[0], 0.0);
  for (int k = 1; k <= 6; ++k) {
    sensing.sense(sample_state(3, k), rng, m);
    const double expected = std::max(0, k - 2);
    EXPECT_EQ(m.time, k);
    EXPECT_EQ(m.q[2], expected);
    EXPECT_EQ(m.v[1], -expected);
    EXPECT_EQ(m.contact_force.z(), 10.0 * expected);
    EXPECT_EQ(m.normal_force, 10.0 * expected);
  }
}

// A plant whose force sensor does not read the true force (PlantState::sensed_force): the
// measurement is that reading, delayed as the rest; without one, the true force again.
TEST(SensingModel, ReadsTheSensedForceWhenThePlantHasOne) {
  SensingSettings settings;
  settings.delay_cycles = 1;
  settings.state_noise.reset();
  settings.force_noise.reset();
  SensingModel sensing(settings, 1, 1);
  Rng rng(1);
  Measurement m;
  sensing.reset(sample_state(1, 0.0), rng, m);
  PlantState faulty = sample_state(1, 1.0);
  faulty.sensed_force = Eigen::Vector3d(1.0, 2.0, 3.0);
  sensing.sense(faulty, rng, m);
  EXPECT_EQ(m.normal_force, 0.0);  // the sample of cycle 0
  sensing.sense(sample_state(1, 2.0), rng, m);
  EXPECT_EQ(m.contact_force, Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_EQ(m.normal_force, 3.0);
  sensing.sense(sample_state(1, 3.0), rng, m);
  EXPECT_EQ(m.normal_force, 20.0);
}

TEST(SensingModel, NoiseHasTheConfiguredDeviations) {
  SensingSettings settings;
  settings.delay_cycles = 0;
  settings.state_noise = StateNoise{.sigma_q = 1e-3, .sigma_v = 2e-3};
  settings.force_noise = ForceNoise{.sigma = 0.01};
  SensingModel sensing(settings, 2, 2);
  Rng rng(83);
  Measurement m;
  const PlantState truth = sample_state(2, 1.0);
  sensing.reset(truth, rng, m);
  std::vector<double> eq, ev, ef, en;
  for (int k = 0; k < 50000; ++k) {
    sensing.sense(truth, rng, m);
    eq.push_back(m.q[1] - truth.q[1]);
    ev.push_back(m.v[0] - truth.v[0]);
    ef.push_back(m.contact_force.x() - truth.contact_force.x());
    en.push_back(m.normal_force - truth.normal_force);
    ASSERT_DOUBLE_EQ(m.normal_force, m.contact_force.z());
  }
  EXPECT_NEAR(moments(eq).second, 1e-3, 2e-5);
  EXPECT_NEAR(moments(ev).second, 2e-3, 4e-5);
  EXPECT_NEAR(moments(ef).second, 0.01, 2e-4);
  EXPECT_NEAR(moments(en).second, 0.01, 2e-4);
  EXPECT_NEAR(moments(en).first, 0.0, 5.0 * 0.01 / std::sqrt(5e4));
}

ActuationSettings no_actuation_imperfection() {
  ActuationSettings s;
  s.delay_cycles = 0;
  s.bias.reset();
  s.noise.reset();
  s.static_friction.reset();
  s.viscous_friction.reset();
  return s;
}

TEST(ActuationModel, BiasIsAffineWithDrawnScale) {
  ActuationSettings settings = no_actuation_imperfection();
  settings.bias = TorqueBias{};
  ActuationModel actuation(settings, 6);
  Rng rng(19);
  actuation.reset(rng);
  for (int i = 0; i < 6; ++i) {
    EXPECT_GE(actuation.scale()[i], 0.8);
    EXPECT_LT(actuation.scale()[i], 1.2);
    EXPECT_EQ(actuation.offset()[i], 2.0);
  }
  EXPECT_NE(actuation.scale()[0], actuation.scale()[1]);
  Eigen::VectorXd tau(6), out(6);
  tau << 10, -20, 5, 0, 1, -3;
  actuation.apply(tau, Eigen::VectorXd::Zero(6), rng, out);
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(out[i], actuation.scale()[i] * tau[i] + 2.0);
  // The same seed draws the same bias.
  ActuationModel again(settings, 6);
  Rng rng2(19);
  again.reset(rng2);
  EXPECT_EQ(again.scale(), actuation.scale());
}

TEST(ActuationModel, FrictionOpposesTheMeasuredVelocity) {
  ActuationSettings settings = no_actuation_imperfection();
  settings.static_friction = StaticFriction{};
  settings.viscous_friction = ViscousFriction{};
  ActuationModel actuation(settings, 3);
  Rng rng(1);
  actuation.reset(rng);
  const Eigen::VectorXd tau = vec({1.0, 2.0, 3.0}), v = vec({0.05, -0.3, 0.0});
  Eigen::VectorXd out(3);
  actuation.apply(tau, v, rng, out);
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(out[i], tau[i] - 1.0 * std::tanh(10.0 * v[i]) - 0.5 * v[i]);
  }
}

TEST(ActuationModel, NoiseHasThePerJointDeviations) {
  ActuationSettings settings = no_actuation_imperfection();
  settings.noise = TorqueNoise{reference_torque_noise()};
  ActuationModel actuation(settings, 6);
  Rng rng(89);
  actuation.reset(rng);
  std::vector<std::vector<double>> err(6);
  Eigen::VectorXd tau = Eigen::VectorXd::LinSpaced(6, -5.0, 5.0), out(6);
  for (int k = 0; k < 40000; ++k) {
    actuation.apply(tau, Eigen::VectorXd::Zero(6), rng, out);
    for (int i = 0; i < 6; ++i) err[i].push_back(out[i] - tau[i]);
  }
  for (int i = 0; i < 6; ++i) {
    const double sigma = reference_torque_noise()[i];
    EXPECT_NEAR(moments(err[i]).second, sigma, 0.02 * sigma) << "joint " << i;
    EXPECT_NEAR(moments(err[i]).first, 0.0, 5.0 * sigma / std::sqrt(4e4)) << "joint " << i;
  }
}

TEST(ActuationModel, DelayIsExact) {
  ActuationSettings settings = no_actuation_imperfection();
  settings.delay_cycles = 3;
  ActuationModel actuation(settings, 1);
  Rng rng(1);
  actuation.reset(rng);
  Eigen::VectorXd out(1);
  for (int k = 0; k < 8; ++k) {
    actuation.apply(Eigen::VectorXd::Constant(1, 100.0 + k), Eigen::VectorXd::Zero(1), rng, out);
    // Before the first torque was applied, the line holds the first torque.
    EXPECT_EQ(out[0], 100.0 + std::max(0, k - 3));
  }
}

TEST(TorquePid, MatchesAHandComputation) {
  const PidGains gains{.kp = 0.7, .ki = 0.01, .kd = 1e-5};
  TorquePid pid(gains, 2, 1e-3);
  pid.reset();
  Eigen::VectorXd motor(2);
  // Cycle 1: e = τ̂ - τ^d = (1, -2); Σe = e; no derivative on the first cycle.
  pid.step(vec({10.0, 20.0}), vec({11.0, 18.0}), motor);
  EXPECT_NEAR(motor[0], 10.0 - 0.7 * 1.0 - 0.01 * 1.0, 1e-12);
  EXPECT_NEAR(motor[1], 20.0 - 0.7 * -2.0 - 0.01 * -2.0, 1e-12);
  // Cycle 2: e = (-1, 1), Σe = (0, -1), dτ̂/dt = ((9 - 11), (21 - 18)) / 1e-3.
  pid.step(vec({10.0, 20.0}), vec({9.0, 21.0}), motor);
  EXPECT_NEAR(motor[0], 10.0 - 0.7 * -1.0 - 0.01 * 0.0 - 1e-5 * (-2.0 / 1e-3), 1e-12);
  EXPECT_NEAR(motor[1], 20.0 - 0.7 * 1.0 - 0.01 * -1.0 - 1e-5 * (3.0 / 1e-3), 1e-12);
  // A reset forgets the integral and the previous measurement.
  pid.reset();
  pid.step(vec({0.0, 0.0}), vec({1.0, 1.0}), motor);
  EXPECT_NEAR(motor[0], -0.71, 1e-12);
}

ImperfectionSettings perfect() {
  ImperfectionSettings s;
  s.sensing.delay_cycles = 0;
  s.sensing.state_noise.reset();
  s.sensing.force_noise.reset();
  s.actuation = no_actuation_imperfection();
  s.ocp_delay.reset();
  s.pid.reset();
  return s;
}

TEST(ImperfectPlant, WithoutImperfectionsAppliesTheDesiredTorque) {
  ImperfectionSettings settings = perfect();
  settings.low_level_rate_hz = 2000.0;  // no hold between low-level cycles
  auto plant = ImperfectPlant::create(std::make_unique<ToyPlant>(2), settings);
  ASSERT_TRUE(plant) << plant.error().to_string();
  ASSERT_TRUE(plant->reset(vec({0.1, 0.2}), Eigen::VectorXd::Zero(2), 5));
  for (int k = 0; k < 5; ++k) {
    plant->step(vec({1.0 * k, -1.0 * k}));
    EXPECT_EQ(plant->applied_torque(), vec({1.0 * k, -1.0 * k}));
    EXPECT_EQ(plant->measurement().q, plant->true_state().q);
    EXPECT_EQ(plant->measurement().normal_force, plant->true_state().normal_force);
  }
}

TEST(ImperfectPlant, OcpDelayAndLowLevelHoldAreExact) {
  ImperfectionSettings settings = perfect();
  settings.ocp_delay = OcpDelay{.seconds = 5e-3};
  auto plant = ImperfectPlant::create(std::make_unique<ToyPlant>(1), settings);
  ASSERT_TRUE(plant) << plant.error().to_string();
  EXPECT_EQ(plant->ocp_delay_cycles(), 10);
  EXPECT_EQ(plant->low_level_divider(), 2);
  ASSERT_TRUE(plant->reset(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1), 5));
  std::vector<double> desired, applied;
  for (int k = 0; k < 30; ++k) {
    desired.push_back(k);
    plant->step(Eigen::VectorXd::Constant(1, k));
    applied.push_back(plant->applied_torque()[0]);
  }
  // τ^d(t - 10 cycles), sampled by the 1 kHz low level every second plant cycle.
  for (int k = 0; k < 30; ++k) {
    const int sampled = k - k % 2;
    EXPECT_EQ(applied[k], std::max(0, sampled - 10)) << "cycle " << k;
  }
}

TEST(ImperfectPlant, SameSeedGivesTheSameRunAndResetForgetsTheLastOne) {
  ImperfectionSettings settings;  // the study's defaults, PID on
  settings.actuation.noise = TorqueNoise{reference_torque_noise()};
  settings.ocp_delay = OcpDelay{};
  auto plant = ImperfectPlant::create(std::make_unique<ToyPlant>(6), settings);
  ASSERT_TRUE(plant) << plant.error().to_string();
  const auto run = [&](std::uint64_t seed) {
    EXPECT_TRUE(plant->reset(Eigen::VectorXd::Constant(6, 0.3), Eigen::VectorXd::Zero(6), seed));
    std::vector<double> trace;
    for (int k = 0; k < 200; ++k) {
      plant->step(Eigen::VectorXd::LinSpaced(6, 1.0, 6.0) * std::sin(0.01 * k));
      for (double x : plant->applied_torque()) trace.push_back(x);
      for (double x : plant->measurement().q) trace.push_back(x);
      trace.push_back(plant->measurement().normal_force);
    }
    return trace;
  };
  const auto first = run(19), other = run(71), second = run(19);
  EXPECT_EQ(first, second);
  EXPECT_NE(first, other);
}

TEST(ImperfectPlant, PidDrivesTheMeasuredTorqueTowardTheDesiredOne) {
  // With bias only (a ~ U[0.8, 1.2], b = 2), the integral removes the steady-state error that the
  // open loop keeps.
  ImperfectionSettings settings = perfect();
  settings.actuation.bias = TorqueBias{};
  const Eigen::VectorXd desired = Eigen::VectorXd::Constant(3, 20.0);
  const auto final_error = [&](bool with_pid) {
    settings.pid = with_pid ? std::optional<PidGains>(PidGains{}) : std::nullopt;
    auto plant = ImperfectPlant::create(std::make_unique<ToyPlant>(3), settings);
    EXPECT_TRUE(plant->reset(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3), 29));
    for (int k = 0; k < 4000; ++k) plant->step(desired);
    double error = 0.0;
    for (int i = 0; i < 3; ++i) {
      error = std::max(error, std::abs(plant->applied_torque()[i] - desired[i]));
    }
    return error;
  };
  const double open_loop = final_error(false), closed_loop = final_error(true);
  // Open loop, τ̂ - τ^d = (a - 1)·20 + 2 per joint; this seed draws an error above 1 N·m.
  EXPECT_GT(open_loop, 1.0);
  EXPECT_LT(closed_loop, 1e-3);
}

TEST(ImperfectPlant, RefusesInconsistentSettings) {
  ImperfectionSettings settings = perfect();
  settings.low_level_rate_hz = 3000.0;
  auto bad_rate = ImperfectPlant::create(std::make_unique<ToyPlant>(2), settings);
  ASSERT_FALSE(bad_rate);
  EXPECT_EQ(bad_rate.error().context().front().key_path, "plant.low_level_rate_hz");

  settings = perfect();
  settings.actuation.noise = TorqueNoise{reference_torque_noise()};
  auto bad_size = ImperfectPlant::create(std::make_unique<ToyPlant>(2), settings);
  ASSERT_FALSE(bad_size);
  EXPECT_NE(bad_size.error().message().find("6 standard deviations"), std::string::npos);

  settings = perfect();
  settings.ocp_delay = OcpDelay{.seconds = 1.2e-3};
  auto bad_delay = ImperfectPlant::create(std::make_unique<ToyPlant>(2), settings);
  ASSERT_FALSE(bad_delay);
}

}  // namespace
}  // namespace ffmpc::plant
