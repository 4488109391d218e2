#include "ffmpc/solver/backward_pass.hpp"

#include <algorithm>

namespace ffmpc::solver {

RiccatiBackwardPass::RiccatiBackwardPass(const SqpIterate& it)
    : riccati_step_(select_riccati_step(it.ndx, it.nu)),
      ws_(it.ndx, it.nu),
      tmp_x_(Eigen::VectorXd::Zero(it.ndx)),
      tmp_u_(Eigen::VectorXd::Zero(it.nu)) {}

bool RiccatiBackwardPass::backward(SqpIterate& it) {
  const auto n = static_cast<std::size_t>(it.N);
  const int ndx = it.ndx;
  const ocp::ActionData& dT = *it.data[n];
  it.Vxx[n] = dT.Lzz.topLeftCorner(ndx, ndx);
  it.Vx[n] = dT.Lz.head(ndx);
  it.Vxx[n].diagonal().array() += it.mu;
  for (std::size_t i = n; i-- > 0;) {
    const ocp::ActionData& d = *it.data[i];
    const RiccatiInput in{d.Lzz,          d.Lz,          d.Fx(),       d.Fu(),
                          it.gaps[i + 1], it.Vxx[i + 1], it.Vx[i + 1], it.mu};
    RiccatiOutput out{it.Vxx[i], it.Vx[i], it.plan.K[i], it.k[i]};
    if (!riccati_step_(in, out, ws_)) return false;
  }
  return true;
}

bool RiccatiBackwardPass::compute_step(SqpIterate& it) {
  while (!backward(it)) {
    it.mu = std::max(it.mu * it.options.reg_factor, it.options.reg_fallback);
    if (it.mu > it.options.reg_max) return false;
  }
  rollout(it);
  return true;
}

void RiccatiBackwardPass::rollout(SqpIterate& it) {
  const auto n = static_cast<std::size_t>(it.N);
  it.dx[0] = it.gaps[0];
  for (std::size_t i = 0; i < n; ++i) {
    const ocp::ActionData& d = *it.data[i];
    it.du[i] = it.k[i];
    it.du[i].noalias() += it.plan.K[i] * it.dx[i];
    it.dx[i + 1] = it.gaps[i + 1];
    it.dx[i + 1].noalias() += d.Fx() * it.dx[i];
    it.dx[i + 1].noalias() += d.Fu() * it.du[i];
  }
  for (std::size_t i = 0; i <= n; ++i) {
    it.lambda[i] = it.Vx[i];
    it.lambda[i].noalias() += it.Vxx[i] * it.dx[i];
  }
}

double RiccatiBackwardPass::kkt(SqpIterate& it) {
  double worst = 0.0;
  const int ndx = it.ndx;
  const int nu = it.nu;
  Eigen::VectorXd& gx = tmp_x_;
  Eigen::VectorXd& gu = tmp_u_;
  const auto n = static_cast<std::size_t>(it.N);
  for (std::size_t i = 0; i < n; ++i) {
    const ocp::ActionData& d = *it.data[i];
    gx = d.Lz.head(ndx) - it.lambda[i];
    gx.noalias() += d.Fx().transpose() * it.lambda[i + 1];
    gu = d.Lz.tail(nu);
    gu.noalias() += d.Fu().transpose() * it.lambda[i + 1];
    worst = std::max(
        {worst, gx.lpNorm<Eigen::Infinity>(), nu > 0 ? gu.lpNorm<Eigen::Infinity>() : 0.0});
  }
  gx = it.data[n]->Lz.head(ndx) - it.lambda[n];
  worst = std::max(worst, gx.lpNorm<Eigen::Infinity>());
  for (const Eigen::VectorXd& f : it.gaps) worst = std::max(worst, f.lpNorm<Eigen::Infinity>());
  return worst;
}

}  // namespace ffmpc::solver
