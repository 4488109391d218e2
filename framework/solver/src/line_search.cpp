#include "ffmpc/solver/line_search.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace ffmpc::solver {

FilterLineSearch::FilterLineSearch(const SqpOptions& options) {
  set_options(options);
}

void FilterLineSearch::set_options(const SqpOptions& options) {
  assert(options.filter_size >= 1 && options.line_search_steps >= 1);
  steps_ = options.line_search_steps;
  size_ = options.filter_size;
  cost_.assign(static_cast<std::size_t>(size_), 0.0);
  gap_.assign(static_cast<std::size_t>(size_), 0.0);
  count_ = next_ = 0;
}

bool FilterLineSearch::accepts(const Merit& m) const {
  for (int j = 0; j < count_; ++j) {
    const auto i = static_cast<std::size_t>(j);
    if (m.cost >= cost_[i] && m.gap_norm >= gap_[i]) return false;
  }
  return true;
}

void FilterLineSearch::push(const Merit& m) {
  cost_[static_cast<std::size_t>(next_)] = m.cost;
  gap_[static_cast<std::size_t>(next_)] = m.gap_norm;
  next_ = (next_ + 1) % size_;
  count_ = std::min(count_ + 1, size_);
}

void FilterLineSearch::start(const SqpIterate& it) {
  count_ = next_ = 0;
  push(it.merit);
}

double FilterLineSearch::search(SqpIterate& it, const BackwardPass& step) {
  double alpha = 1.0;
  for (int n = 0; n < steps_; ++n, alpha *= 0.5) {
    const Merit trial = it.try_step(alpha, step);
    if (std::isfinite(trial.cost) && std::isfinite(trial.gap_norm) && accepts(trial)) {
      it.accept_trial(trial);
      push(trial);
      return alpha;
    }
  }
  it.reject_trials();
  return 0.0;
}

}  // namespace ffmpc::solver
