#include "ffmpc/ocp/state.hpp"

#include <cassert>

namespace ffmpc::ocp {

State::State(StateLayout layout) : layout_(layout) {
  assert(layout.nq >= 0 && layout.nv >= 0 && layout.ntau >= 0 && layout.nlambda >= 0);
}

void State::fill(const Eigen::Ref<const Eigen::VectorXd>& q,
                 const Eigen::Ref<const Eigen::VectorXd>& v,
                 const Eigen::Ref<const Eigen::VectorXd>& tau,
                 const Eigen::Ref<const Eigen::VectorXd>& lambda,
                 Eigen::Ref<Eigen::VectorXd> x) const {
  assert(x.size() == nx());
  assert(q.size() == layout_.nq && v.size() == layout_.nv);
  x.segment(q_offset(), layout_.nq) = q;
  x.segment(v_offset(), layout_.nv) = v;
  if (layout_.ntau > 0) {
    assert(tau.size() == layout_.ntau);
    x.segment(tau_offset(), layout_.ntau) = tau;
  }
  if (layout_.nlambda > 0) {
    assert(lambda.size() == layout_.nlambda);
    x.segment(lambda_offset(), layout_.nlambda) = lambda;
  }
}

}  // namespace ffmpc::ocp
