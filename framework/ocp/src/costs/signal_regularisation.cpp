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
  data.R.setZero();
  signals.chain_identity(signal_, 1.0, data.R);
  data.col_begin = signals.col_begin(signal_);
  data.col_end = signals.col_end(signal_);
  // A selection signal's R is the identity on its columns.
  const SignalShape& shape = signals.layout()[signal_];
  data.identity_col = shape.structure == SignalStructure::selection ? shape.offset : -1;
  data.dense_begin = data.dense_end = 0;
}

std::unique_ptr<Cost> SignalRegularisation::clone() const {
  return std::make_unique<SignalRegularisation>(*this);
}

}  // namespace ffmpc::ocp
