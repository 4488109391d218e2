#include "ffmpc/ocp/state.hpp"

#include <cassert>

namespace ffmpc::ocp {

State::State(StateLayout layout)
    : State(layout, layout.nq + layout.nv + layout.ntau + layout.nlambda) {}

State::State(StateLayout layout, int ndx) : layout_(layout), ndx_(ndx) {
  assert(layout.nq >= 0 && layout.nv >= 0 && layout.ntau >= 0 && layout.nlambda >= 0);
  assert(ndx >= 0);
}

void State::integrate(const Eigen::Ref<const Eigen::VectorXd>& x,
                      const Eigen::Ref<const Eigen::VectorXd>& dx,
                      Eigen::Ref<Eigen::VectorXd> out) const {
  assert(ndx_ == nx() && "a manifold state overrides integrate");
  assert(x.size() == nx() && dx.size() == ndx_ && out.size() == nx());
  out = x + dx;
}

void State::difference(const Eigen::Ref<const Eigen::VectorXd>& x0,
                       const Eigen::Ref<const Eigen::VectorXd>& x1,
                       Eigen::Ref<Eigen::VectorXd> out) const {
  assert(ndx_ == nx() && "a manifold state overrides difference");
  assert(x0.size() == nx() && x1.size() == nx() && out.size() == ndx_);
  out = x1 - x0;
}

void State::integrate_jacobian(const Eigen::Ref<const Eigen::VectorXd>& /*x*/,
                               const Eigen::Ref<const Eigen::VectorXd>& /*dx*/,
                               Eigen::Ref<Eigen::MatrixXd> J, Argument /*wrt*/) const {
  assert(ndx_ == nx() && J.rows() == ndx_ && J.cols() == ndx_);
  J.setIdentity();
}

void State::difference_jacobian(const Eigen::Ref<const Eigen::VectorXd>& /*x0*/,
                                const Eigen::Ref<const Eigen::VectorXd>& /*x1*/,
                                Eigen::Ref<Eigen::MatrixXd> J, Argument wrt) const {
  assert(ndx_ == nx() && J.rows() == ndx_ && J.cols() == ndx_);
  J.setIdentity();
  if (wrt == Argument::first) J = -J;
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
