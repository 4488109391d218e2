#include "ffmpc/solver/sqp.hpp"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <limits>

namespace ffmpc::solver {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The seconds since `t`, and t <- now: one clock read per boundary between the solve's phases (a
// read costs 0.1-0.2 us on this kind of VM, whose kvm-clock is read through a system call).
double lap(Clock::time_point& t) {
  const Clock::time_point now = Clock::now();
  const double s = std::chrono::duration<double>(now - t).count();
  t = now;
  return s;
}

}  // namespace

const SolveReport& run_sqp(SqpIterate& it, BackwardPass& step, LineSearch& search,
                           double start_time) {
  const Clock::time_point start = Clock::now();
  const SqpOptions& o = it.options;
  SolveReport& r = it.report;
  r.converged = false;
  r.failed = false;
  r.iterations = 0;
  r.kkt = std::numeric_limits<double>::infinity();
  r.step_lengths.clear();
  r.step_lengths.reserve(static_cast<std::size_t>(o.max_iterations));
  r.time_derivatives = r.time_backward_pass = r.time_line_search = 0.0;
  r.qp_iterations = 0;
  it.plan.start_time = start_time;
  it.mu = std::max(o.reg_init, o.reg_min);

  step.project(it.plan.xs, it.plan.us);
  Clock::time_point t = start;
  it.merit = it.calc(it.plan.xs, it.plan.us, it.gaps);
  r.time_derivatives += lap(t);
  search.start(it);

  bool need_diff = true;
  for (int iter = 0; iter < o.max_iterations; ++iter) {
    if (need_diff) {
      it.calc_diff();
      r.time_derivatives += lap(t);
    }
    if (!step.compute_step(it)) {
      r.failed = true;
      r.time_backward_pass += lap(t);
      break;
    }
    r.kkt = step.kkt(it);
    r.time_backward_pass += lap(t);
    if (r.kkt <= o.kkt_tolerance) {
      r.converged = true;
      break;
    }
    const double alpha = search.search(it, step);
    r.time_line_search += lap(t);
    const bool accepted = alpha > 0.0;
    need_diff = accepted;
    if (accepted) {
      ++r.iterations;
      r.step_lengths.push_back(alpha);
    }
    if (alpha >= 0.5) {
      it.mu = std::max(it.mu / o.reg_factor, o.reg_min);
    } else if (alpha <= 1.0 / 128.0) {
      it.mu = std::max(it.mu * o.reg_factor, o.reg_fallback);
      if (it.mu > o.reg_max) {
        r.failed = true;
        break;
      }
    }
  }
  r.cost = it.merit.cost;
  r.gap_norm = it.merit.gap_norm;
  r.regularisation = it.mu;
  r.time_total = seconds_since(start);
  return r;
}

namespace {

// The keys of [controller] (the defaults are the controller's, not SqpOptions'). The counts are
// bounded so that they fit the solver's ints (and the filter, allocated up front, stays small).
struct SqpKeys {
  int max_iterations = 8;
  double kkt_tolerance = 1e-4;
  int filter_size = 1;
  static void declare(Declaration<SqpKeys>& d) {
    d.key("max_iterations", &SqpKeys::max_iterations)
        .bounds(in(1, 1000))
        .doc("SQP iterations per solve");
    d.key("kkt_tolerance", &SqpKeys::kkt_tolerance)
        .bounds(positive())
        .doc("a solve stops when the KKT residual is below it");
    d.key("filter_size", &SqpKeys::filter_size)
        .bounds(in(1, 1000))
        .doc("entries of the line search's filter");
  }
};

}  // namespace

Result<SqpOptions> read_sqp_options(const ConfigView& c) {
  const SqpKeys k = FFMPC_TRY(parse<SqpKeys>(c));
  SqpOptions o;
  o.max_iterations = k.max_iterations;
  o.kkt_tolerance = k.kkt_tolerance;
  o.filter_size = k.filter_size;
  return o;
}

KeyList sqp_option_keys() {
  return keys<SqpKeys>();
}

SqpSolver::SqpSolver(ocp::Problem& problem, SqpOptions options)
    : it_(problem, options), step_(it_), search_(options) {
  set_options(options);
}

const SolveReport& SqpSolver::solve(double start_time) {
  return run_sqp(it_, step_, search_, start_time);
}

void SqpSolver::set_options(const SqpOptions& options) {
  assert(options.max_iterations >= 0 && options.filter_size >= 1 && options.line_search_steps >= 1);
  it_.options = options;
  it_.set_max_iterations(options.max_iterations);
  search_.set_options(options);
}

}  // namespace ffmpc::solver
