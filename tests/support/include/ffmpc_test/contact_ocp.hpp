#pragma once
// The study's contact phase as a short OCP for one formulation: hold 50 N on a flat table at the
// study's posture (every node in contact, the anchor at the contact point of q0), with the
// reference's cost terms (polishing settings: posture, velocity, torque around τ_g, end-effector
// translation in the plane and velocity, contact force; w around τ_g for torque_feedback; the force
// rate for force_feedback). And the MPC loop's noisy measurements on it. Used by the tests and
// bench_formulations (header only: its users link ffmpc::mpc).
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include "ffmpc/mpc/formulation.hpp"
#include "ffmpc/ocp/costs/frame_costs.hpp"
#include "ffmpc/ocp/costs/signal_regularisation.hpp"
#include "ffmpc/ocp/costs/static_torque_regularisation.hpp"
#include "ffmpc/ocp/problem.hpp"

namespace ffmpc::test {

struct ContactOcp {
  std::unique_ptr<ocp::Problem> problem;
  Eigen::VectorXd x0;
  std::vector<Eigen::VectorXd> xs, us;  // initial guess: x0 and the static torque
};

inline ContactOcp make_contact_ocp(const mpc::Formulation& f,
                                   const std::shared_ptr<const multibody::Model>& model,
                                   const Eigen::VectorXd& q0, int horizon, double force_ref) {
  auto check = [](auto&& r) {
    if (!r) throw std::runtime_error(r.error().to_string());
    return std::move(*r);
  };
  const int nq = f.state()->nq(), nv = f.state()->nv();
  const auto& layout = f.dynamics()->signal_layout();
  const int nc = layout.contact.naxes;
  const std::string name(f.name());
  auto data = f.make_data();
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(f.nx());
  x0.head(nq) = q0;
  const Eigen::Vector3d p0 = f.contact_position(*data, x0);
  const Eigen::Vector3d force(0.0, 0.0, force_ref);
  ocp::ContactMode mode{true, p0};
  if (name == "torque_feedback") f.initial_control(*data, x0, mode, force, x0.tail(nv));
  if (name == "force_feedback") x0.tail(nc)(nc - 1) = force_ref;
  Eigen::VectorXd force_ref_vec = Eigen::VectorXd::Zero(nc);
  force_ref_vec(nc - 1) = force_ref;

  auto add = [&](ocp::Action& a, const char* n, std::unique_ptr<ocp::Cost> c, double w) {
    c->set_weight(w);
    check(a.add_cost(n, std::move(c)));
  };
  auto terms = [&](ocp::Action& a, bool terminal) {
    auto posture = std::make_unique<ocp::SignalRegularisation>(ocp::Signal::q, nq);
    posture->set_reference(q0);
    add(a, "posture", std::move(posture), 0.02);
    add(a, "velocity", std::make_unique<ocp::SignalRegularisation>(ocp::Signal::v, nv),
        terminal ? 1.0 : 0.02);
    auto translation = std::make_unique<ocp::FrameTranslation>(layout.contact.frame);
    translation->set_reference(p0);
    translation->set_axes_weights(Eigen::Vector3d(1.0, 1.0, 0.0));
    add(a, "translation", std::move(translation), terminal ? 100.0 : 50.0);
    add(a, "ee_velocity",
        std::make_unique<ocp::FrameVelocity>(layout.contact.frame,
                                             multibody::ReferenceFrame::local_world_aligned),
        terminal ? 1.0 : 0.05);
    if (terminal) return;
    add(a, "torque", std::make_unique<ocp::StaticTorqueRegularisation>(model, ocp::Signal::tau),
        1e-4);
    auto force_cost = std::make_unique<ocp::SignalRegularisation>(ocp::Signal::lambda, nc);
    force_cost->set_reference(force_ref_vec);
    add(a, "force", std::move(force_cost), name == "force_feedback" ? 0.01 : 1000.0);
    if (name == "torque_feedback") {
      add(a, "w", std::make_unique<ocp::StaticTorqueRegularisation>(model, ocp::Signal::w), 1e-4);
    }
    if (name == "force_feedback") {
      add(a, "force_rate",
          std::make_unique<ocp::SignalRegularisation>(ocp::Signal::lambda_rate, nc), 6e-7);
    }
  };
  ocp::Action running(f.dynamics(), false);
  terms(running, false);
  running.contact() = mode;
  auto terminal = std::make_unique<ocp::Action>(f.dynamics(), true);
  terms(*terminal, true);
  terminal->contact() = mode;
  ContactOcp out;
  out.problem = std::make_unique<ocp::Problem>(
      check(ocp::Problem::make(x0, running, horizon, std::move(terminal))));
  out.x0 = x0;
  Eigen::VectorXd u0(f.nu());
  f.initial_control(*data, x0, mode, force, u0);
  out.xs.assign(static_cast<std::size_t>(horizon + 1), x0);
  out.us.assign(static_cast<std::size_t>(horizon), u0);
  return out;
}

// The MPC loop's next measurement (bench_formulations' protocol): the previous plan's x₁ plus
// Gaussian noise, σ 1e-3 on q, 1e-2 on v, 0.5 N on λ (τ of torque_feedback unperturbed).
// Allocates nothing when x0 has the state's size.
inline void noisy_next_state(const mpc::Formulation& f, const Eigen::VectorXd& x1,
                             std::mt19937& rng, std::normal_distribution<double>& noise,
                             Eigen::VectorXd& x0) {
  const int nq = f.state()->nq(), nv = f.state()->nv();
  const int nl = f.state()->layout().nlambda;
  x0 = x1;
  for (int j = 0; j < nq; ++j) x0[j] += 1e-3 * noise(rng);
  for (int j = 0; j < nv; ++j) x0[nq + j] += 1e-2 * noise(rng);
  for (int j = 0; j < nl; ++j) x0[nq + nv + j] += 0.5 * noise(rng);
}

}  // namespace ffmpc::test
