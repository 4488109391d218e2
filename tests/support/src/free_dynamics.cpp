#include "ffmpc_test/free_dynamics.hpp"

#include <cstdlib>
#include <iostream>

#include "ffmpc/multibody/aba.hpp"
#include "ffmpc/multibody/aba_derivatives.hpp"
#include "ffmpc/multibody/urdf.hpp"

namespace ffmpc::test {

namespace {

struct FreeDynamicsData final : ocp::DynamicsData {
  FreeDynamicsData(const FreeDynamics& dynamics, const multibody::Model& model)
      : DynamicsData(dynamics), data(model) {
    signals.model = &model;
    signals.kinematics = &data;
  }
  multibody::Data data;
};

std::shared_ptr<const ocp::State> free_state(const multibody::Model& model) {
  const int n = model.nv;
  return std::make_shared<ocp::State>(ocp::StateLayout{n, n, 0, 0});
}

ocp::SignalLayout free_layout(const multibody::Model& model) {
  const int n = model.nv;
  ocp::SignalLayout layout;
  layout.ndx = 2 * n;
  layout.nu = n;
  layout[ocp::Signal::q] = ocp::SignalShape::selection(n, 0);
  layout[ocp::Signal::v] = ocp::SignalShape::selection(n, n);
  layout[ocp::Signal::tau] = ocp::SignalShape::selection(n, 2 * n);
  return layout;
}

}  // namespace

FreeDynamics::FreeDynamics(std::shared_ptr<const multibody::Model> model, double dt)
    : Dynamics(free_state(*model), model->nv, dt, free_layout(*model)), model_(std::move(model)) {}

std::unique_ptr<ocp::DynamicsData> FreeDynamics::make_data() const {
  return std::make_unique<FreeDynamicsData>(*this, *model_);
}

void FreeDynamics::calc(ocp::DynamicsData& d, const ocp::ContactMode&,
                        const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& u) const {
  auto& fd = static_cast<FreeDynamicsData&>(d);
  const int n = nu();
  const auto q = x.head(n);
  const auto v = x.tail(n);
  const Eigen::VectorXd& a = multibody::aba(*model_, fd.data, q, v, u);
  d.xnext.tail(n) = v + dt() * a;
  d.xnext.head(n) = q + dt() * d.xnext.tail(n);
  d.signals.value(ocp::Signal::q) = q;
  d.signals.value(ocp::Signal::v) = v;
  d.signals.value(ocp::Signal::tau) = u;
}

void FreeDynamics::calc_diff(ocp::DynamicsData& d, const ocp::ContactMode&,
                             const Eigen::Ref<const Eigen::VectorXd>& /*x*/,
                             const Eigen::Ref<const Eigen::VectorXd>& /*u*/) const {
  auto& fd = static_cast<FreeDynamicsData&>(d);
  const int n = nu();
  // calc ran aba at this (x, u) on fd.data (the Dynamics contract): reuse it.
  multibody::compute_aba_derivatives_after_aba(*model_, fd.data);
  const double h = dt();
  const multibody::Data& md = fd.data;
  // v+ = v + h a(q, v, tau); q+ = q + h v+: column by column (7-row blocks), then the identities.
  const double h2 = h * h;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double aq = md.ddq_dq(i, j), av = md.ddq_dv(i, j), au = md.Minv(i, j);
      d.Fx(n + i, j) = h * aq;
      d.Fx(i, j) = h2 * aq;
      d.Fx(n + i, n + j) = h * av;
      d.Fx(i, n + j) = h2 * av;
      d.Fu(n + i, j) = h * au;
      d.Fu(i, j) = h2 * au;
    }
  }
  for (int i = 0; i < n; ++i) {
    d.Fx(n + i, n + i) += 1.0;
    d.Fx(i, n + i) += h;
    d.Fx(i, i) += 1.0;
  }
}

std::shared_ptr<const multibody::Model> load_iiwa(const char* path) {
  Result<multibody::Model> model = multibody::load_urdf(path);
  if (!model) {
    std::cerr << model.error().to_string() << "\n";
    std::abort();
  }
  return std::make_shared<const multibody::Model>(std::move(*model));
}

}  // namespace ffmpc::test
