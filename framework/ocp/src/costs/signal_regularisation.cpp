#include "ffmpc/ocp/costs/signal_regularisation.hpp"

#include <string>

namespace ffmpc::ocp {

SignalRegularisation::SignalRegularisation(Signal signal, int dim)
    : Cost(dim, dim), signal_(signal) {}

Status SignalRegularisation::check(const SignalLayout& layout) const {
  const std::string who = std::string("the regularisation of ") + to_string(signal_);
  if (Status ok = require_signal(layout, signal_, who); !ok) return ok;
  if (layout[signal_].dim != nr()) {
    return fail(ErrorKind::config, who + " has size " + std::to_string(nr()) +
                                       ", the formulation's signal has size " +
                                       std::to_string(layout[signal_].dim));
  }
  return {};
}

void SignalRegularisation::calc(CostData& data, const Signals& signals) const {
  data.r = signals.value(signal_) - reference();
}

void SignalRegularisation::calc_diff(CostData& data, const Signals& signals) const {
  const SignalShape& shape = signals.layout()[signal_];
  // A selection signal's R is constant: formed at the first calc_diff on this data (made for
  // this layout), then kept.
  if (shape.structure == SignalStructure::selection && data.identity_col() == shape.offset) return;
  data.R.setZero();
  signals.chain_identity(signal_, 1.0, data.R);
  data.col_begin = signals.col_begin(signal_);
  data.col_end = signals.col_end(signal_);
  // A selection signal's R is the identity on its columns.
  data.clear_columns();
  if (shape.structure == SignalStructure::selection) {
    data.declare_identity(shape.offset);
  } else {
    data.add_dense_columns(data.col_begin, data.col_end);
  }
}

std::unique_ptr<Cost> SignalRegularisation::clone() const {
  return std::make_unique<SignalRegularisation>(*this);
}

}  // namespace ffmpc::ocp
