#include "ffmpc/ocp/cost.hpp"

#include <cassert>
#include <string>

namespace ffmpc::ocp {

CostData::CostData(const Cost& cost, const SignalLayout& layout)
    : r(Eigen::VectorXd::Zero(cost.nr())),
      R(Eigen::MatrixXd::Zero(cost.nr(), layout.nz())),
      col_begin(0),
      col_end(layout.nz()),
      scaled_w2(Eigen::VectorXd::Zero(cost.nr())),
      weighted_r(Eigen::VectorXd::Zero(cost.nr())),
      weighted_R(Eigen::MatrixXd::Zero(cost.nr(), layout.nz())) {}

Cost::Cost(int nr, int reference_size)
    : nr_(nr),
      axes_weights_(Eigen::VectorXd::Ones(nr)),
      reference_(Eigen::VectorXd::Zero(reference_size)) {
  assert(nr >= 0 && reference_size >= 0);
}

void Cost::set_axes_weights(const Eigen::Ref<const Eigen::VectorXd>& w) {
  assert(w.size() == nr_);
  axes_weights_ = w;
}

void Cost::set_reference(const Eigen::Ref<const Eigen::VectorXd>& reference) {
  assert(reference.size() == reference_.size());
  reference_ = reference;
}

std::unique_ptr<CostData> Cost::make_data(const SignalLayout& layout) const {
  return std::make_unique<CostData>(*this, layout);
}

double Cost::value(const CostData& data) const {
  return 0.5 * weight_ * axes_weights_.cwiseProduct(data.r).squaredNorm();
}

Status require_signal(const SignalLayout& layout, Signal s, std::string_view who) {
  if (!layout.has(s)) {
    return fail(ErrorKind::config, std::string(who) + " needs the signal '" + to_string(s) +
                                       "', which this formulation does not have");
  }
  return {};
}

}  // namespace ffmpc::ocp
