#include "ffmpc/ocp/cost.hpp"

#include <algorithm>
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

void CostData::add_dense_columns(int begin, int end) {
  assert(ndense_ >= 0 && "clear_columns first");
  assert(0 <= begin && begin <= end && end <= R.cols());
  if (begin == end) return;
  // Merge with every span that overlaps or touches [begin, end), keep the others in order.
  std::array<ColumnSpan, kMaxDenseSpans + 1> out{};
  int n = 0;
  bool placed = false;
  for (int i = 0; i < ndense_; ++i) {
    const ColumnSpan s = dense_[static_cast<std::size_t>(i)];
    if (s.end < begin) {
      out[static_cast<std::size_t>(n++)] = s;
    } else if (end < s.begin) {
      if (!placed) out[static_cast<std::size_t>(n++)] = {begin, end};
      placed = true;
      out[static_cast<std::size_t>(n++)] = s;
    } else {
      begin = std::min(begin, s.begin);
      end = std::max(end, s.end);
    }
  }
  if (!placed) out[static_cast<std::size_t>(n++)] = {begin, end};
  assert(n <= kMaxDenseSpans && "more disjoint dense spans than kMaxDenseSpans");
  for (int i = 0; i < n; ++i)
    dense_[static_cast<std::size_t>(i)] = out[static_cast<std::size_t>(i)];
  ndense_ = n;
}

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
