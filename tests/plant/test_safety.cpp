// The plant's safety layer (framework/plant/safety.hpp) inside ImperfectPlant, with the study's
// imperfections and low-level PID, on the iiwa model (its URDF limits) and a plant that records
// the torques it is handed.
#include "ffmpc/plant/safety.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ffmpc/core/config.hpp"
#include "ffmpc/multibody/urdf.hpp"
#include "ffmpc/plant/imperfect_plant.hpp"

namespace ffmpc::plant {
namespace {

// Stays where it is put (set_state), records every torque it is handed.
class StillPlant final : public Plant {
 public:
  explicit StillPlant(int n) : n_(n) {
    state_.q.setZero(n);
    state_.v.setZero(n);
  }
  int nq() const override { return n_; }
  int nv() const override { return n_; }
  double rate_hz() const override { return 2000.0; }
  Status reset(const Eigen::Ref<const Eigen::VectorXd>& q0,
               const Eigen::Ref<const Eigen::VectorXd>& v0) override {
    state_.time = 0.0;
    state_.q = q0;
    state_.v = v0;
    return {};
  }
  void step(const Eigen::Ref<const Eigen::VectorXd>& tau) override {
    applied.emplace_back(tau);
    state_.time += 1.0 / rate_hz();
  }
  const PlantState& state() const override { return state_; }
  void set_state(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
    state_.q = q;
    state_.v = v;
  }
  std::vector<Eigen::VectorXd> applied;

 private:
  int n_;
  PlantState state_;
};

std::shared_ptr<const multibody::Model> iiwa() {
  auto model = multibody::load_urdf("robots/iiwa14_ft_shell.urdf", {{"A7", 0.0}});
  EXPECT_TRUE(model) << model.error().to_string();
  return std::make_shared<const multibody::Model>(std::move(*model));
}

Eigen::VectorXd q0() {
  Eigen::VectorXd q(6);
  q << 0.0, 1.0471975511965976, 0.0, -1.1344640137963142, 0.2, 0.7853981633974483;
  return q;
}

// The study's imperfections (bias with a up to 1.2, friction, torque noise, delays) and PID.
ImperfectionSettings study() {
  ImperfectionSettings s;
  s.actuation.noise = TorqueNoise{reference_torque_noise()};
  s.ocp_delay = OcpDelay{};
  return s;
}

struct Rig {
  std::shared_ptr<const multibody::Model> model = iiwa();
  StillPlant* still = nullptr;
  std::optional<ImperfectPlant> plant;

  explicit Rig(const SafetySettings& safety, const ImperfectionSettings& imperfections = study()) {
    auto p = std::make_unique<StillPlant>(6);
    still = p.get();
    auto layer = SafetyLayer::create(model, safety, 2000.0);
    EXPECT_TRUE(layer) << layer.error().to_string();
    auto made = ImperfectPlant::create(std::move(p), imperfections, std::move(*layer),
                                       SafeTorque(model, safety.damping));
    EXPECT_TRUE(made) << made.error().to_string();
    plant.emplace(std::move(*made));
    EXPECT_TRUE(plant->reset(q0(), Eigen::VectorXd::Zero(6), 7));
  }
  [[nodiscard]] const SafetyCounts& counts() const { return plant->safety()->counts(); }
};

SafetySettings defaults(const multibody::Model& model) {
  SafetySettings s;
  s.torque_limit = model.effort_limit;
  return s;
}

// The largest |τ_i| / limit_i over every torque the plant was handed.
double worst_ratio(const std::vector<Eigen::VectorXd>& applied, const Eigen::VectorXd& limit) {
  double worst = 0.0;
  for (const Eigen::VectorXd& tau : applied) {
    worst = std::max(worst, tau.cwiseAbs().cwiseQuotient(limit).maxCoeff());
  }
  return worst;
}

TEST(SafetyLayer, TenTimesTheLimitIsRejectedAndThePreviousCommandKept) {
  Rig rig(defaults(*iiwa()));
  Rig twin(defaults(*iiwa()));
  const Eigen::VectorXd limit = rig.model->effort_limit;
  const Eigen::VectorXd good = 0.3 * limit;
  for (int k = 0; k < 400; ++k) {
    rig.plant->step(good);
    twin.plant->step(good);
  }
  for (int k = 0; k < 2000; ++k) {
    rig.plant->step(10.0 * limit);
    twin.plant->step(good);
  }
  EXPECT_LE(worst_ratio(rig.still->applied, limit), 1.0);
  EXPECT_EQ(rig.counts().rejected_commands, 2000);
  EXPECT_EQ(rig.counts().safe_cycles, 0);
  // The kept command is the good one: the same torques, to the bit, as a twin (same seed) that
  // was sent the good command throughout.
  ASSERT_EQ(rig.still->applied.size(), twin.still->applied.size());
  for (std::size_t k = 0; k < rig.still->applied.size(); ++k) {
    ASSERT_EQ(rig.still->applied[k], twin.still->applied[k]) << "cycle " << k;
  }
}

TEST(SafetyLayer, ASquareWaveAtTheLimitNeverMakesThePlantApplyMore) {
  ImperfectionSettings imperfections = study();
  imperfections.actuation.bias = TorqueBias{.scale = {1.2, 1.2}, .offset = {2.0, 2.0}};
  Rig rig(defaults(*iiwa()), imperfections);
  const Eigen::VectorXd limit = rig.model->effort_limit;
  for (int k = 0; k < 4000; ++k) {
    const double sign = (k / 200) % 2 == 0 ? 1.0 : -1.0;  // 5 Hz
    rig.plant->step(sign * limit);
  }
  EXPECT_LE(worst_ratio(rig.still->applied, limit), 1.0);
  // a = 1.2 and the PID's overshoot ask for more: the clamp acted.
  EXPECT_GT(rig.counts().clamped_cycles, 1000);
  EXPECT_EQ(rig.counts().rejected_commands, 0);
}

// τ^d twice the limit (accepted: below reject_factor) for 1 s, then 0.2 × the limit: without
// anti-windup the integral summed (limit - 2 limit) for 1000 cycles and kept the torque at the
// limit long after the drop.
TEST(SafetyLayer, ThePidIntegratorDoesNotWindUpAgainstTheClamp) {
  ImperfectionSettings imperfections = study();
  imperfections.actuation.noise.reset();
  Rig rig(defaults(*iiwa()), imperfections);
  const Eigen::VectorXd limit = rig.model->effort_limit;
  for (int k = 0; k < 2000; ++k) rig.plant->step(2.0 * limit);
  EXPECT_GT(rig.counts().clamped_cycles, 1900);
  for (int k = 0; k < 200; ++k) rig.plant->step(0.2 * limit);
  // 100 ms after the drop the torque tracks 0.2 × the limit (the bias and friction move it by a
  // few N·m), far from the limit.
  const Eigen::VectorXd& last = rig.still->applied.back();
  for (int i = 0; i < 6; ++i) {
    EXPECT_LT(std::abs(last[i]) / limit[i], 0.5) << "joint " << i << ": " << last[i];
  }
}

TEST(SafetyLayer, TheRateLimitBoundsEveryStep) {
  SafetySettings s = defaults(*iiwa());
  s.torque_rate_limit = 200.0;  // N·m/s: 0.1 N·m per cycle
  Rig rig(s);
  const Eigen::VectorXd limit = rig.model->effort_limit;
  for (int k = 0; k < 600; ++k) rig.plant->step((k / 100) % 2 == 0 ? 0.1 * limit : -0.1 * limit);
  double largest = 0.0;
  for (std::size_t k = 1; k < rig.still->applied.size(); ++k) {
    largest = std::max(largest,
                       (rig.still->applied[k] - rig.still->applied[k - 1]).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(largest, 0.1 + 1e-12);
  EXPECT_GT(rig.counts().rate_limited_cycles, 100);
}

TEST(SafetyLayer, LeavingAPositionOrVelocityLimitLatchesTheSafeTorque) {
  ImperfectionSettings exact = study();
  exact.sensing.state_noise.reset();  // q̂ = q exactly: the safe torque is known to the bit
  for (const bool velocity : {false, true}) {
    Rig rig(defaults(*iiwa()), exact);
    const Eigen::VectorXd limit = rig.model->effort_limit;
    for (int k = 0; k < 100; ++k) rig.plant->step(0.1 * limit);
    Eigen::VectorXd q = q0(), v = Eigen::VectorXd::Zero(6);
    if (velocity) {
      v[2] = 1.1 * rig.model->velocity_limit[2];
    } else {
      q[1] = rig.model->upper_position_limit[1] + 0.06;  // beyond the 0.05 rad margin
    }
    rig.still->set_state(q, v);
    for (int k = 0; k < 10; ++k) rig.plant->step(0.1 * limit);
    rig.still->set_state(q0(), Eigen::VectorXd::Zero(6));  // back inside: still latched
    for (int k = 0; k < 100; ++k) rig.plant->step(0.1 * limit);
    EXPECT_TRUE(rig.plant->safety()->safe_mode());
    EXPECT_GT(rig.counts().safe_cycles_after_command, 100);
    EXPECT_EQ(rig.counts().safe_cycles, rig.counts().safe_cycles_after_command);
    EXPECT_GT(velocity ? rig.counts().velocity_limit_cycles : rig.counts().position_limit_cycles,
              0);
    // The safe torque at rest at q0: gravity compensation (within the limits).
    SafeTorque safe(rig.model, defaults(*rig.model).damping);
    Eigen::VectorXd g(6);
    safe(q0(), Eigen::VectorXd::Zero(6), g);
    EXPECT_LT((rig.still->applied.back() - g).cwiseAbs().maxCoeff(), 1e-12)
        << rig.still->applied.back().transpose() << " vs " << g.transpose();
    EXPECT_LE(worst_ratio(rig.still->applied, limit), 1.0);
  }
}

TEST(SafetyLayer, NoAcceptedCommandMeansTheSafeTorqueButNoFailure) {
  Rig rig(defaults(*iiwa()));
  const Eigen::VectorXd limit = rig.model->effort_limit;
  for (int k = 0; k < 50; ++k) rig.plant->step(10.0 * limit);
  EXPECT_FALSE(rig.counts().command_accepted);
  EXPECT_EQ(rig.counts().safe_cycles, 50);
  EXPECT_EQ(rig.counts().safe_cycles_after_command, 0);
  EXPECT_FALSE(rig.plant->safety()->safe_mode());
  for (int k = 0; k < 50; ++k) rig.plant->step(0.1 * limit);
  EXPECT_TRUE(rig.counts().command_accepted);
  EXPECT_EQ(rig.counts().safe_cycles, 50);
}

TEST(SafetyLayer, ANonFiniteCommandIsRejected) {
  Rig rig(defaults(*iiwa()));
  const Eigen::VectorXd limit = rig.model->effort_limit;
  for (int k = 0; k < 10; ++k) rig.plant->step(0.1 * limit);
  Eigen::VectorXd bad = 0.1 * limit;
  bad[3] = std::nan("");
  rig.plant->step(bad);
  EXPECT_EQ(rig.counts().rejected_commands, 1);
  EXPECT_TRUE(rig.still->applied.back().allFinite());
}

// A controller's safe hold: the plant applies g(q̂) - d v̂ past the PID and the actuation (its
// bias would move it), clamped; the next command is applied again and leaves no safe mode behind.
TEST(SafetyLayer, ASafeHoldAppliesTheSafeTorqueAndTheNextCommandIsAppliedAgain) {
  ImperfectionSettings exact = study();
  exact.sensing.state_noise.reset();
  exact.actuation.bias = TorqueBias{.scale = {1.2, 1.2}, .offset = {2.0, 2.0}};
  Rig rig(defaults(*iiwa()), exact);
  const Eigen::VectorXd limit = rig.model->effort_limit;
  for (int k = 0; k < 10; ++k) rig.plant->step(0.1 * limit);
  SafeTorque safe(rig.model, defaults(*rig.model).damping);
  Eigen::VectorXd g(6);
  safe(q0(), Eigen::VectorXd::Zero(6), g);
  for (int k = 0; k < 5; ++k) {
    rig.plant->step_safe_hold();
    EXPECT_LT((rig.still->applied.back() - g).cwiseAbs().maxCoeff(), 1e-12)
        << rig.still->applied.back().transpose() << " vs " << g.transpose();
  }
  EXPECT_FALSE(rig.plant->safety()->safe_mode());
  EXPECT_EQ(rig.counts().safe_cycles, 0);
  rig.plant->step(0.1 * limit);
  EXPECT_GT((rig.still->applied.back() - g).cwiseAbs().maxCoeff(), 1.0);
  EXPECT_LE(worst_ratio(rig.still->applied, limit), 1.0);
}

TEST(SafetyLayer, WithoutALayerThePlantAppliesWhatTheActuationGives) {
  // The same square wave without the layer exceeds the limit: the test above is not vacuous.
  ImperfectionSettings imperfections = study();
  imperfections.actuation.bias = TorqueBias{.scale = {1.2, 1.2}, .offset = {2.0, 2.0}};
  auto model = iiwa();
  auto p = std::make_unique<StillPlant>(6);
  StillPlant* still = p.get();
  auto plant = ImperfectPlant::create(std::move(p), imperfections);
  ASSERT_TRUE(plant);
  ASSERT_TRUE(plant->reset(q0(), Eigen::VectorXd::Zero(6), 7));
  for (int k = 0; k < 4000; ++k)
    plant->step(((k / 200) % 2 == 0 ? 1.0 : -1.0) * model->effort_limit);
  EXPECT_GT(worst_ratio(still->applied, model->effort_limit), 1.1);
}

Result<std::optional<SafetySettings>> read(std::string_view text) {
  auto config = Config::parse(text, "configs/x.toml");
  EXPECT_TRUE(config) << config.error().to_string();
  auto plant = config->root().table("plant");
  EXPECT_TRUE(plant) << plant.error().to_string();
  auto settings = read_safety(*plant, *iiwa());
  if (!settings) return settings;
  if (auto unknown = config->check_unknown_keys(); !unknown) {
    return std::unexpected(unknown.error());
  }
  return settings;
}

TEST(SafetyConfig, DefaultsAreTheUrdfLimitsWithoutARateLimit) {
  auto s = read("[plant]\n");
  ASSERT_TRUE(s) << s.error().to_string();
  ASSERT_TRUE(*s);
  EXPECT_EQ((*s)->torque_limit, iiwa()->effort_limit);
  EXPECT_FALSE((*s)->torque_rate_limit);
  EXPECT_EQ((*s)->reject_factor, 3.0);
  EXPECT_EQ((*s)->position_margin, 0.05);
  EXPECT_EQ((*s)->damping, 2.0);
}

TEST(SafetyConfig, EveryKeyAndTheSwitch) {
  auto s = read(R"([plant.safety]
torque_limit = [100, 100, 50, 50, 20, 20]
torque_rate_limit = 5000
reject_factor = 2
position_margin = 0.1
damping = 1
)");
  ASSERT_TRUE(s) << s.error().to_string();
  ASSERT_TRUE(*s);
  EXPECT_EQ((*s)->torque_limit[2], 50.0);
  EXPECT_EQ((*s)->torque_rate_limit, 5000.0);
  EXPECT_EQ((*s)->reject_factor, 2.0);
  EXPECT_EQ((*s)->position_margin, 0.1);
  EXPECT_EQ((*s)->damping, 1.0);
  auto off = read("[plant.safety]\nenabled = false\ntorque_rate_limit = 10\n");
  ASSERT_TRUE(off) << off.error().to_string();
  EXPECT_FALSE(*off);
}

TEST(SafetyConfig, BadValuesNameTheKeyAndTheLine) {
  auto size = read("[plant.safety]\ntorque_limit = [1, 2]\n");
  ASSERT_FALSE(size);
  EXPECT_EQ(size.error().to_string().rfind("configs/x.toml:2:", 0), 0u) << size.error().to_string();
  EXPECT_NE(size.error().to_string().find("torque_limit"), std::string::npos);
  EXPECT_NE(size.error().to_string().find("needs 6 values"), std::string::npos);
  auto factor = read("[plant.safety]\n\nreject_factor = 0.5\n");
  ASSERT_FALSE(factor);
  EXPECT_EQ(factor.error().to_string().rfind("configs/x.toml:3:", 0), 0u)
      << factor.error().to_string();
  auto typo = read("[plant.safety]\ntorque_rate_limt = 5\n");
  ASSERT_FALSE(typo);
  EXPECT_NE(typo.error().to_string().find("unknown key 'torque_rate_limt' in [plant.safety]"),
            std::string::npos)
      << typo.error().to_string();
}

}  // namespace
}  // namespace ffmpc::plant
