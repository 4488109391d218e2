#include "ffmpc/ocp/cost.hpp"

#include <algorithm>
#include <cassert>
#include <string>
#include <typeinfo>

#include "ffmpc/core/log.hpp"
#include "ffmpc/core/type_name.hpp"
#include "ffmpc/multibody/kinematics.hpp"
#include "ffmpc/ocp/numdiff.hpp"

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

NumericalCostWorkspace::NumericalCostWorkspace(const Signals& s, int nr)
    : signals(s.layout()),
      kinematics(s.model != nullptr ? std::make_unique<multibody::Data>(*s.model) : nullptr),
      r(Eigen::VectorXd::Zero(nr)),
      r_plus(Eigen::VectorXd::Zero(nr)) {
  int widest = 0;
  for (const SignalShape& shape : s.layout().shapes) widest = std::max(widest, shape.dim);
  dr_ds = Eigen::MatrixXd::Zero(nr, widest);
}

void Cost::calc_diff(CostData& data, const Signals& signals) const {
  std::call_once(*numerical_notice_, [this] {
    log_info(
        "cost term {} is differentiated numerically: central differences of its calc over the "
        "signals",
        differentiated_name());
  });
  if (!data.numdiff) data.numdiff = std::make_unique<NumericalCostWorkspace>(signals, nr_);
  NumericalCostWorkspace& w = *data.numdiff;
  w.r = data.r;
  for (std::size_t i = 0; i < kSignalCount; ++i) {
    const auto s = static_cast<Signal>(i);
    if (signals.has(s)) w.signals.value(s) = signals.value(s);
  }
  w.signals.model = signals.model;
  data.R.setZero();
  for (std::size_t i = 0; i < kSignalCount; ++i) {
    const auto s = static_cast<Signal>(i);
    if (!signals.has(s)) continue;
    // The kinematics are a function of (q, v): at a perturbed q or v they are computed again.
    const bool moves_robot = (s == Signal::q || s == Signal::v) && w.kinematics;
    Eigen::VectorXd& value = w.signals.value(s);
    const int dim = signals.dim(s);
    for (int j = 0; j < dim; ++j) {
      const double x = value[j];
      const double h = central_difference_step(x);
      for (const double sign : {1.0, -1.0}) {
        value[j] = x + sign * h;
        if (moves_robot) {
          multibody::forward_kinematics(*signals.model, *w.kinematics, w.signals.value(Signal::q),
                                        w.signals.value(Signal::v));
        }
        w.signals.kinematics = moves_robot ? w.kinematics.get() : signals.kinematics;
        calc(data, w.signals);
        if (sign > 0.0) w.r_plus = data.r;
      }
      value[j] = x;
      w.dr_ds.col(j) = (w.r_plus - data.r) / (2.0 * h);
    }
    // A signal the term does not read adds nothing.
    if (dim > 0 && w.dr_ds.leftCols(dim).cwiseAbs().maxCoeff() > 0.0) {
      signals.chain(s, w.dr_ds.leftCols(dim), data.R);
    }
  }
  data.r = w.r;
  data.col_begin = 0;
  data.col_end = static_cast<int>(data.R.cols());
}

std::string Cost::differentiated_name() const {
  return type_name(typeid(*this));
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
