#include "ffmpc/multibody/data.hpp"

namespace ffmpc::multibody {

Data::Data(const Model& model)
    : liMi(model.njoints()),
      oMi(model.njoints()),
      oMf(model.nframes()),
      ov(model.njoints(), Motion::Zero()),
      oa(model.njoints(), Motion::Zero()),
      J(Matrix6X::Zero(6, model.nv)),
      dJ(Matrix6X::Zero(6, model.nv)),
      tau(Eigen::VectorXd::Zero(model.nv)),
      g(Eigen::VectorXd::Zero(model.nv)),
      nle(Eigen::VectorXd::Zero(model.nv)),
      ddq(Eigen::VectorXd::Zero(model.nv)),
      M(Eigen::MatrixXd::Zero(model.nv, model.nv)),
      Minv(M),
      dtau_dq(M),
      dtau_dv(M),
      ddq_dq(M),
      ddq_dv(M),
      ddq_dforce(Eigen::MatrixXd::Zero(model.nv, 6)),
      oa_gf(model.njoints(), Motion::Zero()),
      oYcrb(model.njoints(), Matrix6::Zero()),
      oYb(model.njoints(), Matrix6::Zero()),
      oB(model.njoints(), Matrix6::Zero()),
      of(model.njoints(), Force::Zero()),
      pA(model.njoints(), Force::Zero()),
      IA(model.njoints(), Matrix6::Zero()),
      U(J),
      Dinv(tau),
      u(tau),
      psi(J),
      phi(J),
      Fcrb(model.njoints(), J),
      dF(J),
      dFv(J),
      llt(model.nv),
      tmp_nv(M) {}

}  // namespace ffmpc::multibody
