#pragma once
// Plan: what one solve produces, and all that its readers need (the controller's command and its
// safety fallback, the logs): the state and control trajectories, the feedback gains, the start
// time and the time step of every node. Node k is at time start_time + dt[0] + .. + dt[k-1]; its
// feedback law is the Riccati policy linearised at the plan,
//     u = us[k] + K[k] (x ⊖ xs[k])      (⊖: State::difference)
// Copying a plan onto one of the same sizes allocates nothing.
#include <vector>

#include <Eigen/Core>

namespace ffmpc::solver {

struct Plan {
  Plan() = default;
  // Zeros: N + 1 states of size nx, N controls and N gains (nu x ndx), dt[k] = dt.
  Plan(int horizon, int nx, int ndx, int nu, double dt);

  std::vector<Eigen::VectorXd> xs;  // x_0 .. x_N
  std::vector<Eigen::VectorXd> us;  // u_0 .. u_{N-1}
  std::vector<Eigen::MatrixXd> K;   // K_0 .. K_{N-1}
  double start_time = 0.0;          // the time of x_0 (s)
  std::vector<double> dt;           // dt[k]: from node k to node k + 1 (s)

  [[nodiscard]] int horizon() const { return static_cast<int>(us.size()); }
};

}  // namespace ffmpc::solver
