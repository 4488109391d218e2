#include "ffmpc_test/iiwa_reach.hpp"

#include <numbers>

#include "ffmpc/ocp/costs/frame_costs.hpp"
#include "ffmpc/ocp/costs/signal_regularisation.hpp"
#include "ffmpc/ocp/costs/static_torque_regularisation.hpp"
#include "value_or_abort.hpp"

namespace ffmpc::test {

namespace {

void add(ocp::Action& action, const char* name, std::unique_ptr<ocp::Cost> cost, double weight) {
  cost->set_weight(weight);
  value_or_abort(action.add_cost(name, std::move(cost)));
}

}  // namespace

Eigen::VectorXd iiwa_q0() {
  Eigen::VectorXd q(7);
  q << 0.0, std::numbers::pi / 3.0, 0.0, -1.1344640137963142, 0.2, std::numbers::pi / 4.0, 0.0;
  return q;
}

ocp::Problem make_iiwa_reach(std::shared_ptr<const multibody::Model> model, int horizon,
                             double dt) {
  const int n = model->nv;
  const multibody::FrameId frame = value_or_abort(model->frame_id("contact"));
  auto dynamics = std::make_shared<FreeDynamics>(model, dt);
  const Eigen::Vector3d target(0.65, 0.0, 0.01);

  auto translation = [&] {
    auto c = std::make_unique<ocp::FrameTranslation>(frame);
    c->set_reference(target);
    return c;
  };
  auto posture = [&] {
    auto c = std::make_unique<ocp::SignalRegularisation>(ocp::Signal::q, n);
    c->set_reference(iiwa_q0().head(n));
    return c;
  };
  auto velocity = [&] { return std::make_unique<ocp::SignalRegularisation>(ocp::Signal::v, n); };
  auto ee_velocity = [&] {
    return std::make_unique<ocp::FrameVelocity>(frame,
                                                multibody::ReferenceFrame::local_world_aligned);
  };

  ocp::Action running(dynamics, false);
  add(running, "joint_configuration", posture(), 0.2);
  add(running, "joint_velocity", velocity(), 0.2);
  add(running, "torque", std::make_unique<ocp::StaticTorqueRegularisation>(model, ocp::Signal::tau),
      1e-4);
  add(running, "ee_translation", translation(), 65.0);
  add(running, "ee_velocity", ee_velocity(), 0.05);

  auto terminal = std::make_unique<ocp::Action>(dynamics, true);
  add(*terminal, "joint_configuration", posture(), 0.2);
  add(*terminal, "joint_velocity", velocity(), 1.0);
  add(*terminal, "ee_translation", translation(), 100.0);
  add(*terminal, "ee_velocity", ee_velocity(), 1.0);

  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(2 * n);
  x0.head(n) = iiwa_q0().head(n);
  return value_or_abort(ocp::Problem::make(x0, running, horizon, std::move(terminal)));
}

}  // namespace ffmpc::test
