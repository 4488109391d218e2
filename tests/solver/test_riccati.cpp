// The Riccati step kernels: the fixed-size ones against the dynamic one, and the dynamic one
// against the textbook formulas evaluated with dense inverses, on random problems.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <set>
#include <utility>

#include "ffmpc/solver/riccati.hpp"

namespace ffmpc {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

MatrixXd random_spd(int n) {
  const MatrixXd A = MatrixXd::Random(n, n);
  return A * A.transpose() + 0.1 * MatrixXd::Identity(n, n);
}

struct RandomStep {
  RandomStep(int ndx, int nu)
      : Lzz(random_spd(ndx + nu)),
        Lz(VectorXd::Random(ndx + nu)),
        Fx(MatrixXd::Identity(ndx, ndx) + 0.3 * MatrixXd::Random(ndx, ndx)),
        Fu(MatrixXd::Random(ndx, nu)),
        f(VectorXd::Random(ndx)),
        V_next(random_spd(ndx)),
        v_next(VectorXd::Random(ndx)) {}
  MatrixXd Lzz;
  VectorXd Lz;
  MatrixXd Fx, Fu;
  VectorXd f;
  MatrixXd V_next;
  VectorXd v_next;
};

struct StepResult {
  StepResult(int ndx, int nu)
      : V(MatrixXd::Constant(ndx, ndx, 7.0)),
        v(VectorXd::Constant(ndx, 7.0)),
        K(MatrixXd::Constant(nu, ndx, 7.0)),
        k(VectorXd::Constant(nu, 7.0)) {}
  MatrixXd V;
  VectorXd v;
  MatrixXd K;
  VectorXd k;
};

bool run(solver::RiccatiStep step, const RandomStep& p, double mu, StepResult& r) {
  const int ndx = static_cast<int>(p.Fx.rows());
  const int nu = static_cast<int>(p.Fu.cols());
  solver::RiccatiWorkspace ws(ndx, nu);
  const solver::RiccatiInput in{p.Lzz, p.Lz, p.Fx, p.Fu, p.f, p.V_next, p.v_next, mu};
  solver::RiccatiOutput out{r.V, r.v, r.K, r.k};
  return step(in, out, ws);
}

double relative(const MatrixXd& a, const MatrixXd& b) {
  return (a - b).lpNorm<Eigen::Infinity>() / std::max(1.0, b.lpNorm<Eigen::Infinity>());
}

TEST(Riccati, DynamicStepMatchesTheFormulasWithDenseInverses) {
  std::srand(11);
  for (const auto& [ndx, nu] : {std::pair{4, 2}, std::pair{14, 7}, std::pair{6, 1}}) {
    const RandomStep p(ndx, nu);
    const double mu = 1e-3;
    StepResult r(ndx, nu);
    ASSERT_TRUE(run(&solver::riccati_step_dynamic, p, mu, r));
    const VectorXd vplus = p.v_next + p.V_next * p.f;
    const MatrixXd Qxx = p.Lzz.topLeftCorner(ndx, ndx) + p.Fx.transpose() * p.V_next * p.Fx;
    const MatrixXd Qux = p.Lzz.bottomLeftCorner(nu, ndx) + p.Fu.transpose() * p.V_next * p.Fx;
    const MatrixXd Quu = p.Lzz.bottomRightCorner(nu, nu) + p.Fu.transpose() * p.V_next * p.Fu +
                         mu * MatrixXd::Identity(nu, nu);
    const VectorXd Qx = p.Lz.head(ndx) + p.Fx.transpose() * vplus;
    const VectorXd Qu = p.Lz.tail(nu) + p.Fu.transpose() * vplus;
    const MatrixXd Quu_inv = Quu.inverse();
    const MatrixXd K = -Quu_inv * Qux;
    const VectorXd k = -Quu_inv * Qu;
    MatrixXd V = Qxx + Qux.transpose() * K;
    V = 0.5 * (V + V.transpose()) + mu * MatrixXd::Identity(ndx, ndx);
    const VectorXd v = Qx + Qux.transpose() * k;
    EXPECT_LT(relative(r.K, K), 1e-10) << ndx << " " << nu;
    EXPECT_LT(relative(r.k, k), 1e-10);
    EXPECT_LT(relative(r.V, V), 1e-10);
    EXPECT_LT(relative(r.v, v), 1e-10);
    EXPECT_EQ((r.V - r.V.transpose()).lpNorm<Eigen::Infinity>(), 0.0);
  }
}

TEST(Riccati, FixedSizeStepsMatchTheDynamicOne) {
  std::srand(5);
  // The sizes of riccati.hpp: (q, v), (q, v, λ) 1D and 3D, (q, v, τ) of the 6- and 7-DoF robots.
  std::set<std::pair<int, int>> expected;
  if (solver::kFixedRiccatiKernels)
    expected = {{12, 6}, {13, 6}, {15, 6}, {14, 7}, {15, 7}, {17, 7}};
  if (solver::kFixedKernelsForTorqueStates) expected.insert({{18, 6}, {21, 7}});
  std::set<std::pair<int, int>> compiled;
  for (int ndx = 1; ndx <= 24; ++ndx) {
    for (int nu = 1; nu <= 8; ++nu) {
      const solver::RiccatiStep fixed = solver::riccati_step_fixed(ndx, nu);
      EXPECT_EQ(solver::select_riccati_step(ndx, nu),
                fixed != nullptr ? fixed : &solver::riccati_step_dynamic);
      if (fixed == nullptr) continue;
      compiled.insert({ndx, nu});
      for (int trial = 0; trial < 5; ++trial) {
        const RandomStep p(ndx, nu);
        const double mu = trial == 0 ? 0.0 : 1e-6;
        StepResult a(ndx, nu), b(ndx, nu);
        ASSERT_TRUE(run(fixed, p, mu, a));
        ASSERT_TRUE(run(&solver::riccati_step_dynamic, p, mu, b));
        EXPECT_LT(relative(a.K, b.K), 1e-12) << ndx << " x " << nu;
        EXPECT_LT(relative(a.k, b.k), 1e-12) << ndx << " x " << nu;
        EXPECT_LT(relative(a.V, b.V), 1e-12) << ndx << " x " << nu;
        EXPECT_LT(relative(a.v, b.v), 1e-12) << ndx << " x " << nu;
        EXPECT_EQ((a.V - a.V.transpose()).lpNorm<Eigen::Infinity>(), 0.0);
      }
    }
  }
  EXPECT_EQ(compiled, expected);
}

TEST(Riccati, BothKernelsReportAnIndefiniteQuu) {
  std::srand(9);
  for (const auto& [ndx, nu] :
       {std::pair{14, 7}, std::pair{13, 6}, std::pair{18, 6}, std::pair{21, 7}, std::pair{4, 2}}) {
    RandomStep p(ndx, nu);
    p.Lzz.bottomRightCorner(nu, nu) -= 1e3 * MatrixXd::Identity(nu, nu);
    StepResult r(ndx, nu);
    EXPECT_FALSE(run(solver::select_riccati_step(ndx, nu), p, 0.0, r));
    EXPECT_FALSE(run(&solver::riccati_step_dynamic, p, 0.0, r));
  }
}

}  // namespace
}  // namespace ffmpc
