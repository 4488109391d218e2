// [[plant.disturbance]] (framework/plant/disturbance.hpp): when a push acts, with which wrench, its
// random draws, its config errors, and that ImperfectPlant hands it to the plant beside the motor
// torques, on a plant that records the wrenches it is handed.
#include "ffmpc/plant/disturbance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "ffmpc/core/config.hpp"
#include "ffmpc/multibody/urdf.hpp"
#include "ffmpc/plant/imperfect_plant.hpp"

namespace ffmpc::plant {
namespace {

struct Wrench {
  double t;
  std::size_t frame;
  Eigen::Vector3d force, torque;
};

// Records the wrenches and torques of each step; refuses frame 0 as a real robot would any.
class PushablePlant final : public Plant {
 public:
  explicit PushablePlant(int n) : n_(n) {
    state_.q.setZero(n);
    state_.v.setZero(n);
  }
  int nq() const override { return n_; }
  int nv() const override { return n_; }
  double rate_hz() const override { return 1000.0; }
  Status reset(const Eigen::Ref<const Eigen::VectorXd>& q0,
               const Eigen::Ref<const Eigen::VectorXd>& v0) override {
    state_.time = 0.0;
    state_.q = q0;
    state_.v = v0;
    return {};
  }
  void step(const Eigen::Ref<const Eigen::VectorXd>& tau) override {
    torques.emplace_back(tau);
    state_.time += 1.0 / rate_hz();
  }
  const PlantState& state() const override { return state_; }
  Status check_external_wrench(multibody::FrameId frame) const override {
    if (frame.value == 0) return fail(ErrorKind::config, "the base does not move");
    return {};
  }
  void apply_external_wrench(multibody::FrameId frame, const Eigen::Vector3d& force,
                             const Eigen::Vector3d& torque) override {
    wrenches.push_back({state_.time, frame.value, force, torque});
  }
  std::vector<Wrench> wrenches;
  std::vector<Eigen::VectorXd> torques;

 private:
  int n_;
  PlantState state_;
};

const multibody::Model& iiwa() {
  static const multibody::Model model = [] {
    auto m = multibody::load_urdf("robots/iiwa14_ft_shell.urdf", {{"A7", 0.0}});
    EXPECT_TRUE(m) << m.error().to_string();
    return std::move(*m);
  }();
  return model;
}

Result<std::vector<DisturbanceSettings>> read(const std::string& toml) {
  auto config = Config::parse("[plant]\n" + toml, "push.toml");
  if (!config) return std::unexpected(config.error());
  auto plant = config->root().table("plant");
  if (!plant) return std::unexpected(plant.error());
  return read_disturbances(*plant, iiwa());
}

// The wrenches applied over `seconds` at 1 kHz.
std::vector<Wrench> run(const std::string& toml, double seconds, std::uint64_t seed = 7) {
  auto settings = read(toml);
  EXPECT_TRUE(settings) << settings.error().to_string();
  Disturbances d(std::move(*settings));
  d.reset(seed);
  PushablePlant plant(6);
  const auto steps = static_cast<int>(std::lround(seconds * plant.rate_hz()));
  for (int k = 0; k < steps; ++k) {
    d.apply(plant.state().time, plant);
    plant.step(Eigen::VectorXd::Zero(6));
  }
  return plant.wrenches;
}

TEST(Disturbance, AConstantPushActsOverItsWindowOnly) {
  const auto w = run(R"([[plant.disturbance]]
frame = "contact"
start = 0.1
duration = 0.05
force = [0.0, 20.0, 0.0]
torque = [0.0, 0.0, 1.5]
)",
                     0.3);
  ASSERT_EQ(w.size(), 50u);  // 0.100, 0.101, ..., 0.149
  EXPECT_NEAR(w.front().t, 0.1, 1e-12);
  EXPECT_NEAR(w.back().t, 0.149, 1e-12);
  for (const Wrench& x : w) {
    EXPECT_EQ(x.frame, iiwa().frame_id("contact")->value);
    EXPECT_EQ(x.force, Eigen::Vector3d(0.0, 20.0, 0.0));
    EXPECT_EQ(x.torque, Eigen::Vector3d(0.0, 0.0, 1.5));
  }
}

TEST(Disturbance, APeriodicPushRepeats) {
  const auto w = run(R"([[plant.disturbance]]
frame = "L4"
start = 0.0
duration = 0.01
period = 0.1
force = [1.0, 0.0, 0.0]
)",
                     0.35);
  ASSERT_EQ(w.size(), 40u);  // 4 pushes of 10 cycles, at 0, 0.1, 0.2, 0.3 s
  for (const Wrench& x : w) {
    const double phase = std::fmod(x.t + 1e-9, 0.1);
    EXPECT_LT(phase, 0.01) << x.t;
  }
}

TEST(Disturbance, RandomPushesStayInTheirConeAndRangeAndReplayForASeed) {
  const std::string toml = R"([[plant.disturbance]]
frame = "contact"
start = 0.0
duration = 0.002
period = 0.01
magnitude = [20.0, 60.0]
direction = [0.0, 1.0, 0.0]
cone_deg = 30.0
)";
  const auto w = run(toml, 2.0);
  ASSERT_EQ(w.size(), 400u);  // 200 pushes of 2 cycles
  double min_norm = 1e9, max_norm = 0.0, max_angle = 0.0;
  for (std::size_t i = 0; i < w.size(); i += 2) {
    // One draw per push: its two cycles carry the same force.
    EXPECT_EQ(w[i].force, w[i + 1].force);
    const double norm = w[i].force.norm();
    min_norm = std::min(min_norm, norm);
    max_norm = std::max(max_norm, norm);
    max_angle = std::max(max_angle, std::acos(w[i].force.y() / norm) * 180.0 / std::numbers::pi);
  }
  EXPECT_GE(min_norm, 20.0);
  EXPECT_LE(max_norm, 60.0);
  EXPECT_LT(min_norm, 25.0);  // 200 draws cover the range
  EXPECT_GT(max_norm, 55.0);
  EXPECT_LE(max_angle, 30.0 + 1e-9);
  EXPECT_GT(max_angle, 25.0);
  // The same seed gives the same pushes; another seed others.
  const auto again = run(toml, 2.0);
  const auto other = run(toml, 2.0, 8);
  for (std::size_t i = 0; i < w.size(); ++i) EXPECT_EQ(w[i].force, again[i].force);
  EXPECT_NE(w[0].force, other[0].force);
}

// duration = [min, max]: each push lasts its own draw, in the range, replayed for a seed; active()
// says whether the last apply pushed.
TEST(Disturbance, RandomDurationsStayInTheirRangeAndActiveSaysWhenAPushActs) {
  auto settings = read(R"([[plant.disturbance]]
frame = "contact"
start = 0.0
duration = [0.003, 0.008]
period = 0.01
force = [0.0, 10.0, 0.0]
)");
  ASSERT_TRUE(settings) << settings.error().to_string();
  Disturbances d(std::move(*settings));
  d.reset(7);
  PushablePlant plant(6);
  std::vector<int> lengths(100, 0);
  for (int k = 0; k < 1000; ++k) {
    const std::size_t before = plant.wrenches.size();
    d.apply(plant.state().time, plant);
    EXPECT_EQ(d.active(), plant.wrenches.size() > before) << k;
    plant.step(Eigen::VectorXd::Zero(6));
    if (d.active()) ++lengths[k / 10];
  }
  int shortest = 99, longest = 0;
  for (const int n : lengths) {
    shortest = std::min(shortest, n);
    longest = std::max(longest, n);
  }
  // Cycles of 1 ms: a push of duration in [3, 8] ms acts for 3 to 8 cycles; 100 draws cover both
  // ends of the range.
  EXPECT_GE(shortest, 3);
  EXPECT_LE(longest, 8);
  EXPECT_LE(shortest, 4);
  EXPECT_GE(longest, 7);
  const auto first = run(R"([[plant.disturbance]]
frame = "contact"
start = 0.0
duration = [0.003, 0.008]
period = 0.01
force = [0.0, 10.0, 0.0]
)",
                         1.0);
  std::size_t total = 0;
  for (const int n : lengths) total += static_cast<std::size_t>(n);
  EXPECT_EQ(first.size(), total);  // the same seed, the same durations
}

TEST(Disturbance, ConfigErrorsNameTheKey) {
  const auto error_of = [](const std::string& toml) {
    auto r = read(toml);
    EXPECT_FALSE(r);
    return r ? std::string() : r.error().to_string();
  };
  EXPECT_NE(error_of("[[plant.disturbance]]\nframe = \"nope\"\nstart = 0\nduration = 1\n"
                     "force = [0, 0, 1]\n")
                .find("push.toml:3"),
            std::string::npos);
  EXPECT_NE(error_of("[[plant.disturbance]]\nframe = \"contact\"\nstart = 0\nduration = 0\n"
                     "force = [0, 0, 1]\n")
                .find("plant.disturbance"),
            std::string::npos);
  const std::string both = error_of(
      "[[plant.disturbance]]\nframe = \"contact\"\nstart = 0\nduration = 1\n"
      "force = [0, 0, 1]\nmagnitude = [1, 2]\ndirection = [0, 0, 1]\n");
  EXPECT_NE(both.find("either force"), std::string::npos) << both;
  EXPECT_NE(error_of("[[plant.disturbance]]\nframe = \"contact\"\nstart = 0\nduration = 1\n"
                     "force = [0, 1]\n")
                .find("needs 3 values"),
            std::string::npos);
  EXPECT_NE(error_of("[[plant.disturbance]]\nframe = \"contact\"\nstart = 0\nduration = 0.2\n"
                     "period = 0.1\nforce = [0, 0, 1]\n")
                .find("longer than duration"),
            std::string::npos);
  EXPECT_NE(error_of("[[plant.disturbance]]\nframe = \"contact\"\nstart = 0\n"
                     "duration = [0.2, 0.1]\nforce = [0, 0, 1]\n")
                .find("range [min, max]"),
            std::string::npos);
  EXPECT_NE(error_of("[[plant.disturbance]]\nframe = \"contact\"\nstart = 0\n"
                     "duration = [0.05, 0.2]\nperiod = 0.1\nforce = [0, 0, 1]\n")
                .find("longer than duration = 0.2"),
            std::string::npos);
  EXPECT_NE(error_of("[[plant.disturbance]]\nframe = \"contact\"\nstart = 0\nduration = 1\n"
                     "force = [0, 0, 1]\nforse = 2\n")
                .find("forse"),
            std::string::npos);
}

TEST(Disturbance, ImperfectPlantPushesBesideTheMotorTorquesAndRefusesAFrameItCannotPush) {
  auto settings = read(R"([[plant.disturbance]]
frame = "contact"
start = 0.0
duration = 1.0
force = [0.0, 0.0, -5.0]
)");
  ASSERT_TRUE(settings);
  ImperfectionSettings settings_of_run;  // the default imperfections: bias, noise, friction, PID
  auto pushable = std::make_unique<PushablePlant>(6);
  PushablePlant* raw = pushable.get();
  auto plant =
      ImperfectPlant::create(std::move(pushable), settings_of_run, {}, {}, Disturbances(*settings));
  ASSERT_TRUE(plant) << plant.error().to_string();
  auto unpushed_plant = std::make_unique<PushablePlant>(6);
  PushablePlant* unpushed = unpushed_plant.get();
  auto reference = ImperfectPlant::create(std::move(unpushed_plant), settings_of_run);
  ASSERT_TRUE(reference);
  ASSERT_TRUE(plant->reset(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6), 19));
  ASSERT_TRUE(reference->reset(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6), 19));
  const Eigen::VectorXd tau = Eigen::VectorXd::Constant(6, 1.0);
  for (int k = 0; k < 3; ++k) {
    plant->step(tau);
    reference->step(tau);
  }
  ASSERT_EQ(raw->wrenches.size(), 3u);
  EXPECT_EQ(plant->disturbances().force(), Eigen::Vector3d(0.0, 0.0, -5.0));
  EXPECT_EQ(reference->disturbances().force(), Eigen::Vector3d::Zero());
  // The motor torques, and every draw of the imperfections, are those of the run without it.
  ASSERT_EQ(raw->torques.size(), unpushed->torques.size());
  for (std::size_t k = 0; k < raw->torques.size(); ++k) {
    EXPECT_EQ(raw->torques[k], unpushed->torques[k]);
  }
  EXPECT_EQ(plant->measurement().q, reference->measurement().q);

  // A plant that cannot push the frame is refused when the plant is assembled.
  DisturbanceSettings on_base = settings->front();
  on_base.frame = multibody::FrameId{0};
  on_base.frame_name = "world";
  auto refused = ImperfectPlant::create(std::make_unique<PushablePlant>(6), settings_of_run, {}, {},
                                        Disturbances({on_base}));
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().to_string().find("cannot push frame 'world'"), std::string::npos)
      << refused.error().to_string();
}

}  // namespace
}  // namespace ffmpc::plant
