// The split loop's pieces in one process (no DDS traffic): the Riccati command put on the wire
// gives, through the plant-side law transport::command_torque, the torque the in-process
// controller applies with controller.command = "riccati", at every plant cycle of a run through
// contact; and the split settings are read and refused as documented.
#include <gtest/gtest.h>

#include <cmath>

#include "ffmpc/experiment/closed_loop.hpp"
#include "ffmpc/split/split_loop.hpp"
#include "ffmpc_test/polishing_config.hpp"

namespace ffmpc::split {
namespace {

using test::load_polishing;
using test::LoadedConfig;

// The in-process channel, plus at each cycle: the command the newest plan puts on the wire,
// applied by the plant-side law to the cycle's measurement, against the in-process torque.
class CheckingChannel final : public experiment::CommandChannel {
 public:
  CheckingChannel(mpc::Controller& c, int divider, double rate)
      : inner_(c, divider, rate, nullptr), controller_(c) {}
  Status start(const plant::Measurement& m0) override { return inner_.start(m0); }
  Status exchange(std::int64_t i, double t, const plant::Measurement& m,
                  Eigen::Ref<Eigen::VectorXd> tau) override {
    if (auto s = inner_.exchange(i, t, m, tau); !s) return s;
    if (i % 4 == 0) wire_command(controller_, wire_);  // a new plan: a new command
    to_wire(m, state_);
    Eigen::VectorXd applied(tau.size());
    transport::command_torque(wire_, state_, scratch_, applied);
    worst_ = std::max(worst_, (applied - tau).cwiseAbs().maxCoeff());
    // The correction itself, so that the comparison is not of two held commands.
    correction_ =
        std::max(correction_, (tau - controller_.planned_command()).cwiseAbs().maxCoeff());
    if (wire_.feedback == transport::FeedbackState::q_v_force) ++force_feedback_cycles_;
    if (wire_.feedback == transport::FeedbackState::q_v) ++q_v_cycles_;
    return {};
  }
  experiment::TaskReferences references() const override { return inner_.references(); }

  double worst_ = 0.0, correction_ = 0.0;
  int force_feedback_cycles_ = 0, q_v_cycles_ = 0;

 private:
  experiment::InProcessChannel inner_;
  mpc::Controller& controller_;
  transport::JointCommand wire_;
  transport::RobotState state_;
  Eigen::VectorXd scratch_;
};

class RiccatiOnTheWire : public ::testing::TestWithParam<const char*> {};

TEST_P(RiccatiOnTheWire, PlantSideLawEqualsTheInProcessCommand) {
  const std::string formulation = GetParam();
  // 1.3 s: out of contact, then contact on at 1.0 s (force_feedback's force state in x).
  LoadedConfig l =
      load_polishing(formulation, {"plant.duration=1.3", "controller.command=\"riccati\""});
  auto e = experiment::Experiment::from_config(l.config.root(), l.registry);
  ASSERT_TRUE(e) << e.error().to_string();
  const auto dir = std::filesystem::temp_directory_path() / ("ffmpc_riccati_wire_" + formulation);
  std::filesystem::create_directories(dir);
  auto log = experiment::RunLog::create(dir, (*e)->nq(), (*e)->nv(), (*e)->nv());
  ASSERT_TRUE(log);
  CheckingChannel channel((*e)->mutable_controller(), (*e)->plan_divider(),
                          (*e)->plant().rate_hz());
  auto s = experiment::run_closed_loop((*e)->plant_side(), channel, *log);
  ASSERT_TRUE(s) << s.error().to_string();
  EXPECT_EQ(s->plant_cycles, 2600);
  EXPECT_LE(channel.worst_, 1e-9) << formulation;
  EXPECT_GT(channel.correction_, 1e-3) << "the Riccati correction is not exercised";
  if (formulation == "force_feedback") {
    EXPECT_GT(channel.force_feedback_cycles_, 500);  // in contact from 1.0 s
    EXPECT_GT(channel.q_v_cycles_, 1500);            // before
  } else {
    EXPECT_EQ(channel.q_v_cycles_, 2600);
  }
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Formulations, RiccatiOnTheWire,
                         ::testing::Values("classical", "force_feedback"));

TEST(WireCommand, HoldSendsNoGain) {
  LoadedConfig l = load_polishing("torque_feedback", {});
  auto e = experiment::Experiment::from_config(l.config.root(), l.registry);
  ASSERT_TRUE(e) << e.error().to_string();
  transport::JointCommand c;
  c.gain = transport::RowMajorMatrixXd::Ones(2, 2);
  wire_command((*e)->controller(), c);
  EXPECT_EQ(c.feedback, transport::FeedbackState::none);
  EXPECT_EQ(c.gain.size(), 0);
  EXPECT_EQ(c.x_ref.size(), 0);
  EXPECT_EQ(c.tau_ff.size(), (*e)->nv());
}

}  // namespace
}  // namespace ffmpc::split
