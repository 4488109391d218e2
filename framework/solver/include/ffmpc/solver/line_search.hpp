#pragma once
// LineSearch: how the SQP (sqp.hpp) moves the iterate along a step, one of its two extension
// points (the other is BackwardPass). FilterLineSearch is mim_solvers' filter over
// (cost, ||gaps||_1); a solver outside the framework may bring another (a merit function, say).
#include <vector>

#include "ffmpc/solver/backward_pass.hpp"
#include "ffmpc/solver/sqp_iterate.hpp"

namespace ffmpc::solver {

class LineSearch {
 public:
  virtual ~LineSearch() = default;
  // A new solve starts at the iterate (its merit just evaluated).
  virtual void start(const SqpIterate& it) = 0;
  // Tries steps along (it.dx, it.du) with SqpIterate::try_step and accepts one
  // (SqpIterate::accept_trial); returns its length, or 0 when it accepted none (and called
  // SqpIterate::reject_trials).
  virtual double search(SqpIterate& it, const BackwardPass& step) = 0;
};

// alpha = 1, 1/2, .., 2^-(steps - 1): the first trial that no entry of the filter (the last
// filter_size accepted (cost, ||gaps||_1) pairs) dominates, i.e. that has a lower cost or a lower
// gap norm than each of them.
class FilterLineSearch final : public LineSearch {
 public:
  explicit FilterLineSearch(const SqpOptions& options);
  // Setup only (it may allocate).
  void set_options(const SqpOptions& options);

  void start(const SqpIterate& it) override;
  double search(SqpIterate& it, const BackwardPass& step) override;

 private:
  [[nodiscard]] bool accepts(const Merit& m) const;
  void push(const Merit& m);

  int steps_ = 1;
  int size_ = 1;
  std::vector<double> cost_, gap_;
  int count_ = 0;
  int next_ = 0;
};

}  // namespace ffmpc::solver
