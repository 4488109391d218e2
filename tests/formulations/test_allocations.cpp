// After setup, the formulations allocate nothing on the heap: the dynamics' calc and calc_diff
// (every formulation × contact dimension × contact on/off), a warm-started MPC solve of the
// study's contact phase, and the Controller's cycles of the shipped configs, task included, with
// each plan's record written to plans.bin (docs/architecture.md: the real-time loop must not
// allocate).
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>
#include <tuple>

#include "ffmpc/experiment/plans_file.hpp"
#include "ffmpc/mpc/build_controller.hpp"
#include "ffmpc/solver/sqp.hpp"
#include "ffmpc_test/allocation_counter.hpp"
#include "ffmpc_test/contact_ocp.hpp"
#include "ffmpc_test/polishing_config.hpp"
#include "fixture.hpp"

namespace ffmpc::test {
namespace {

using Eigen::VectorXd;

std::string toml(const std::string& name, const std::string& axes) {
  std::string t = "[controller]\n[controller.contact]\naxes = \"" + axes + "\"\n";
  if (name == "force_feedback") {
    t += "stiffness = [1000.0]\ndamping = [100.0]\n";
  } else {
    t += "baumgarte = [5.0, 10.0]\n";
  }
  if (name == "torque_feedback") t += "[controller.actuation]\ncutoff_hz = 50.0\n";
  return t;
}

using Case = std::tuple<std::string, std::string>;  // formulation, axes

class FormulationAllocations : public ::testing::TestWithParam<Case> {};

TEST_P(FormulationAllocations, CalcAndCalcDiffAllocateNothing) {
  const auto& [name, axes] = GetParam();
  auto f = make_formulation(name, toml(name, axes));
  ASSERT_TRUE(f.has_value()) << f.error().to_string();
  const auto& dyn = *(*f)->dynamics();
  auto data = dyn.make_data();
  auto fdata = (*f)->make_data();
  const int nq = (*f)->state()->nq();
  VectorXd x = VectorXd::Zero((*f)->nx());
  x.head(nq) = study_q0();
  VectorXd u = VectorXd::Zero((*f)->nu());
  const ocp::ContactMode on{true, (*f)->contact_position(*fdata, x)};
  const ocp::ContactMode off{false, {}};
  (*f)->initial_control(*fdata, x, on, Eigen::Vector3d(0.0, 0.0, 50.0), u);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (const ocp::ContactMode& mode : {on, off}) {
    SCOPED_TRACE(mode.active ? "contact" : "free");
    dyn.calc(*data, mode, x, u);  // the first calls may size nothing either, but are not counted
    dyn.calc_diff(*data, mode, x, u);
    reset_allocation_count();
    for (int i = 0; i < 5; ++i) {
      for (Eigen::Index j = 0; j < x.size(); ++j) x[j] += noise(rng);
      dyn.calc(*data, mode, x, u);
      dyn.calc_diff(*data, mode, x, u);
    }
    EXPECT_EQ(allocation_count(), 0u);
  }
  // The counter is live in this binary: making a Data allocates.
  reset_allocation_count();
  auto another = dyn.make_data();
  EXPECT_GT(allocation_count(), 0u);
}

TEST_P(FormulationAllocations, WarmStartedSolvesAllocateNothing) {
  const auto& [name, axes] = GetParam();
  auto f = make_formulation(name, toml(name, axes));
  ASSERT_TRUE(f.has_value()) << f.error().to_string();
  auto ocp = make_contact_ocp(**f, robot().model, study_q0(), 5, 50.0);
  solver::SqpOptions options;
  options.max_iterations = 8;
  options.kkt_tolerance = 1e-4;
  solver::SqpSolver sqp(*ocp.problem, options);
  sqp.set_initial_guess(ocp.xs, ocp.us);
  sqp.solve();
  std::mt19937 rng(19);
  std::normal_distribution<double> noise(0.0, 1.0);
  VectorXd x0((*f)->nx());
  int iterations = 0;
  reset_allocation_count();
  for (int cycle = 0; cycle < 20; ++cycle) {
    // The benchmark's MPC cycle: x0 = previous x₁ + noise, shift, re-solve warm-started.
    noisy_next_state(**f, sqp.xs()[1], rng, noise, x0);
    ocp.problem->set_x0(x0);
    sqp.shift();
    iterations += sqp.solve().iterations;
  }
  EXPECT_EQ(allocation_count(), 0u);
  EXPECT_GT(iterations, 0);  // the solves did work
}

INSTANTIATE_TEST_SUITE_P(Formulations, FormulationAllocations,
                         ::testing::Combine(::testing::Values("classical", "torque_feedback",
                                                              "force_feedback"),
                                            ::testing::Values("z", "xyz")),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return std::get<0>(info.param) + "_" + std::get<1>(info.param);
                         });

// The controller's cycle (observe, plan with the task's update and the nodes' settings applied,
// command, plans.bin's record) of each shipped config, over the task's phases: 0.2 s to 3.6 s, a
// plan every 10 ms.
class ControllerAllocations : public ::testing::TestWithParam<const char*> {};

TEST_P(ControllerAllocations, PlansOfTheShippedConfigsAllocateNothing) {
  auto config = Config::load(std::string("configs/") + GetParam() + ".toml");
  ASSERT_TRUE(config) << config.error().to_string();
  const plugin::Registry registry = project_registry();
  auto robot = multibody::read_robot(*config->root().table("robot"));
  ASSERT_TRUE(robot) << robot.error().to_string();
  auto built = mpc::build_controller(config->root(), registry, *robot);
  ASSERT_TRUE(built) << built.error().to_string();
  mpc::Controller& controller = **built;
  const Eigen::VectorXd tau0 = Eigen::VectorXd::Zero(robot->v0.size());
  const mpc::Measurement m{robot->q0, robot->v0, tau0, Eigen::Vector3d(0.0, 0.0, 10.0)};
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(robot->v0.size());
  const std::filesystem::path plans_path =
      std::filesystem::temp_directory_path() / (std::string("ffmpc_allocations_") + GetParam());
  auto plans = experiment::PlansFile::create(plans_path, controller.formulation(),
                                             controller.problem().horizon());
  ASSERT_TRUE(plans) << plans.error().to_string();
  controller.start(m);
  const auto cycle = [&](double t) {
    controller.observe(m);
    controller.plan(t);
    controller.command(m, tau);
    plans->write(controller.commanded_plan(), controller.problem());
  };
  cycle(0.1);  // the first plan after the offline solve
  reset_allocation_count();
  for (int i = 20; i <= 360; ++i) cycle(0.01 * i);
  EXPECT_EQ(allocation_count(), 0u);
  EXPECT_EQ(controller.plans(), 342);
  ASSERT_TRUE(plans->file().sync());
  // The records reached the file: more than one buffer of them was written during the cycles.
  EXPECT_GT(std::filesystem::file_size(plans_path), 3u << 16);
  std::filesystem::remove(plans_path);
  EXPECT_GT(controller.force_reference(), 0.0);  // the task reached its contact phase
}

INSTANTIATE_TEST_SUITE_P(Configs, ControllerAllocations,
                         ::testing::Values("polishing_classical", "polishing_torque_feedback",
                                           "polishing_force_feedback", "force_profile",
                                           "trajectory_file"));

}  // namespace
}  // namespace ffmpc::test
