// Every analytic derivative against central finite differences (relative error < 1e-6), on the
// iiwa and on random chains (1..12 DoF) and trees of revolute/prismatic joints with random axes.

#include <gtest/gtest.h>

#include "test_models.hpp"

namespace ffmpc::multibody::test {
namespace {

constexpr double tol = 1e-6;
constexpr int trials = 5;

std::vector<Case> cases() {
  return model_cases(200u, {{9, 11u}});
}

const ReferenceFrame all_frames[] = {ReferenceFrame::local, ReferenceFrame::world,
                                     ReferenceFrame::local_world_aligned};
const ReferenceFrame force_frames[] = {ReferenceFrame::local, ReferenceFrame::local_world_aligned};

struct State {
  Eigen::VectorXd q, v, a, tau;
  Force lambda;
};

State random_state(std::mt19937& rng, const Model& m) {
  State s{random_vector(rng, m.nq, 3.0), random_vector(rng, m.nv, 2.0),
          random_vector(rng, m.nv, 2.0), random_vector(rng, m.nv, 5.0), Force::Zero()};
  const Eigen::VectorXd l = random_vector(rng, 6, 20.0);
  s.lambda = l;
  return s;
}

TEST(MultibodyDerivatives, Rnea) {
  for (Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const Model& m = c.model;
    Data d(m), dfd(m);
    std::mt19937 rng(1);
    for (int t = 0; t < trials; ++t) {
      const State s = random_state(rng, m);
      compute_rnea_derivatives(m, d, s.q, s.v, s.a);
      auto by_q = [&](const Eigen::VectorXd& x) {
        return Eigen::VectorXd(rnea(m, dfd, x, s.v, s.a));
      };
      auto by_v = [&](const Eigen::VectorXd& x) {
        return Eigen::VectorXd(rnea(m, dfd, s.q, x, s.a));
      };
      EXPECT_LT(rel_error(d.dtau_dq, finite_differences(by_q, s.q)), tol);
      EXPECT_LT(rel_error(d.dtau_dv, finite_differences(by_v, s.v)), tol);
      EXPECT_LT(rel_error(d.M, Eigen::MatrixXd(crba(m, dfd, s.q))), 1e-12);
      EXPECT_LT(rel_error(d.tau, Eigen::VectorXd(rnea(m, dfd, s.q, s.v, s.a))), 1e-12);
      for (ReferenceFrame rf : force_frames) {
        const ExternalForce f{last_frame(m), rf, s.lambda};
        compute_rnea_derivatives(m, d, s.q, s.v, s.a, f);
        auto fq = [&](const Eigen::VectorXd& x) {
          return Eigen::VectorXd(rnea(m, dfd, x, s.v, s.a, f));
        };
        EXPECT_LT(rel_error(d.dtau_dq, finite_differences(fq, s.q)), tol) << static_cast<int>(rf);
        auto fv = [&](const Eigen::VectorXd& x) {
          return Eigen::VectorXd(rnea(m, dfd, s.q, x, s.a, f));
        };
        EXPECT_LT(rel_error(d.dtau_dv, finite_differences(fv, s.v)), tol);
      }
    }
  }
}

TEST(MultibodyDerivatives, StaticTorque) {
  for (Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const Model& m = c.model;
    Data d(m), dfd(m);
    std::mt19937 rng(2);
    for (int t = 0; t < trials; ++t) {
      const State s = random_state(rng, m);
      for (ReferenceFrame rf : force_frames) {
        const ExternalForce f{last_frame(m), rf, s.lambda};
        compute_static_torque_derivatives(m, d, s.q, f);
        EXPECT_LT(rel_error(d.tau, Eigen::VectorXd(static_torque(m, dfd, s.q, f))), 1e-12);
        auto fq = [&](const Eigen::VectorXd& x) {
          return Eigen::VectorXd(static_torque(m, dfd, x, f));
        };
        EXPECT_LT(rel_error(d.dtau_dq, finite_differences(fq, s.q)), tol) << static_cast<int>(rf);
      }
    }
  }
}

TEST(MultibodyDerivatives, Aba) {
  for (Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const Model& m = c.model;
    Data d(m), dfd(m);
    std::mt19937 rng(3);
    for (int t = 0; t < trials; ++t) {
      const State s = random_state(rng, m);
      compute_aba_derivatives(m, d, s.q, s.v, s.tau);
      EXPECT_LT(rel_error(d.ddq, Eigen::VectorXd(aba(m, dfd, s.q, s.v, s.tau))), 1e-12);
      auto by_q = [&](const Eigen::VectorXd& x) {
        return Eigen::VectorXd(aba(m, dfd, x, s.v, s.tau));
      };
      auto by_v = [&](const Eigen::VectorXd& x) {
        return Eigen::VectorXd(aba(m, dfd, s.q, x, s.tau));
      };
      auto by_tau = [&](const Eigen::VectorXd& x) {
        return Eigen::VectorXd(aba(m, dfd, s.q, s.v, x));
      };
      EXPECT_LT(rel_error(d.ddq_dq, finite_differences(by_q, s.q)), tol);
      EXPECT_LT(rel_error(d.ddq_dv, finite_differences(by_v, s.v)), tol);
      EXPECT_LT(rel_error(d.Minv, finite_differences(by_tau, s.tau)), tol);
      // The M⁻¹ fused into the ABA sweeps against CRBA + a dense inverse, to rounding.
      const Eigen::MatrixXd M = crba(m, dfd, s.q);
      const Eigen::MatrixXd Minv_ref = M.llt().solve(Eigen::MatrixXd::Identity(M.rows(), M.cols()));
      EXPECT_LT(rel_error(d.Minv, Minv_ref), 1e-9);
      EXPECT_LT(
          rel_error(Eigen::MatrixXd(d.Minv * M), Eigen::MatrixXd::Identity(M.rows(), M.cols())),
          1e-9);
      for (ReferenceFrame rf : force_frames) {
        ExternalForce f{last_frame(m), rf, s.lambda};
        compute_aba_derivatives(m, d, s.q, s.v, s.tau, f);
        EXPECT_LT(rel_error(d.Minv, Minv_ref), 1e-9);
        EXPECT_LT(rel_error(d.ddq, Eigen::VectorXd(aba(m, dfd, s.q, s.v, s.tau, f))), 1e-12);
        auto fq = [&](const Eigen::VectorXd& x) {
          return Eigen::VectorXd(aba(m, dfd, x, s.v, s.tau, f));
        };
        auto fv = [&](const Eigen::VectorXd& x) {
          return Eigen::VectorXd(aba(m, dfd, s.q, x, s.tau, f));
        };
        auto fl = [&](const Eigen::VectorXd& x) {
          ExternalForce g = f;
          g.wrench = x;
          return Eigen::VectorXd(aba(m, dfd, s.q, s.v, s.tau, g));
        };
        EXPECT_LT(rel_error(d.ddq_dq, finite_differences(fq, s.q)), tol) << static_cast<int>(rf);
        EXPECT_LT(rel_error(d.ddq_dv, finite_differences(fv, s.v)), tol);
        EXPECT_LT(rel_error(d.ddq_dforce, finite_differences(fl, Eigen::VectorXd(s.lambda))), tol);
      }
    }
  }
}

// compute_aba_derivatives_after_aba (the fast path the Dynamics use after calc's aba) against the
// full compute_aba_derivatives at the same point, to rounding, with and without a force, on a data
// that last held another point; and a second call without a new aba gives the same result.
TEST(MultibodyDerivatives, AbaAfterAbaEqualsTheFullDerivatives) {
  auto rel = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    return (a - b).lpNorm<Eigen::Infinity>() / std::max(1.0, b.lpNorm<Eigen::Infinity>());
  };
  for (Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const Model& m = c.model;
    Data d(m), ref(m);
    std::mt19937 rng(5);
    for (int t = 0; t < trials; ++t) {
      const State other = random_state(rng, m);
      const State s = random_state(rng, m);
      for (int with_force = 0; with_force <= 2; ++with_force) {
        SCOPED_TRACE(with_force);
        const ReferenceFrame rf =
            with_force == 1 ? ReferenceFrame::local : ReferenceFrame::local_world_aligned;
        const ExternalForce f{last_frame(m), rf, s.lambda};
        compute_aba_derivatives(m, d, other.q, other.v, other.tau);  // stale content
        if (with_force == 0) {
          compute_aba_derivatives(m, ref, s.q, s.v, s.tau);
          aba(m, d, s.q, s.v, s.tau);
        } else {
          compute_aba_derivatives(m, ref, s.q, s.v, s.tau, f);
          aba(m, d, s.q, s.v, s.tau, f);
        }
        for (int call = 0; call < 2; ++call) {
          if (with_force == 0) {
            compute_aba_derivatives_after_aba(m, d);
          } else {
            compute_aba_derivatives_after_aba(m, d, f);
          }
          EXPECT_LT(rel(d.ddq, ref.ddq), 1e-12);
          EXPECT_LT(rel(d.ddq_dq, ref.ddq_dq), 1e-12);
          EXPECT_LT(rel(d.ddq_dv, ref.ddq_dv), 1e-12);
          EXPECT_LT(rel(d.Minv, ref.Minv), 1e-12);
          EXPECT_LT(rel(d.dtau_dq, ref.dtau_dq), 1e-12);
          EXPECT_LT(rel(d.dtau_dv, ref.dtau_dv), 1e-12);
          EXPECT_LT(rel(d.J, ref.J), 1e-12);
          EXPECT_LT(rel(d.dJ, ref.dJ), 1e-12);
          for (std::size_t i = 1; i < m.njoints(); ++i) {
            EXPECT_LT(rel(d.oa[i], ref.oa[i]), 1e-12);
            EXPECT_LT(rel(d.ov[i], ref.ov[i]), 1e-12);
          }
          if (with_force != 0) {
            EXPECT_LT(rel(d.ddq_dforce, ref.ddq_dforce), 1e-12);
          }
        }
      }
    }
  }
}

TEST(MultibodyDerivatives, FrameVelocityAndAcceleration) {
  for (Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const Model& m = c.model;
    const auto nv = m.nv;
    Data d(m), dfd(m);
    std::mt19937 rng(4);
    const FrameId fr = last_frame(m);
    Eigen::MatrixXd dv_dq(6, nv), dv_dv(6, nv), da_dq(6, nv), da_dv(6, nv), da_da(6, nv);
    Eigen::MatrixXd cq(3, nv), cv(3, nv), ca(3, nv);
    for (int t = 0; t < trials; ++t) {
      const State s = random_state(rng, m);
      compute_kinematics_derivatives(m, d, s.q, s.v, s.a);
      for (ReferenceFrame rf : all_frames) {
        SCOPED_TRACE(static_cast<int>(rf));
        frame_acceleration_derivatives(m, d, fr, rf, dv_dq, dv_dv, da_dq, da_dv, da_da);
        auto vel = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
          forward_kinematics(m, dfd, q, v);
          return Eigen::VectorXd(frame_velocity(m, dfd, fr, rf));
        };
        auto acc = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                       const Eigen::VectorXd& a) {
          forward_kinematics(m, dfd, q, v, a);
          return Eigen::VectorXd(frame_acceleration(m, dfd, fr, rf));
        };
        EXPECT_LT(rel_error(dv_dq, finite_differences(
                                       [&](const Eigen::VectorXd& x) { return vel(x, s.v); }, s.q)),
                  tol);
        EXPECT_LT(rel_error(dv_dv, finite_differences(
                                       [&](const Eigen::VectorXd& x) { return vel(s.q, x); }, s.v)),
                  tol);
        EXPECT_LT(
            rel_error(da_dq, finite_differences(
                                 [&](const Eigen::VectorXd& x) { return acc(x, s.v, s.a); }, s.q)),
            tol);
        EXPECT_LT(
            rel_error(da_dv, finite_differences(
                                 [&](const Eigen::VectorXd& x) { return acc(s.q, x, s.a); }, s.v)),
            tol);
        EXPECT_LT(
            rel_error(da_da, finite_differences(
                                 [&](const Eigen::VectorXd& x) { return acc(s.q, s.v, x); }, s.a)),
            tol);
        Eigen::MatrixXd dv_dq2(6, nv), dv_dv2(6, nv);
        frame_velocity_derivatives(m, d, fr, rf, dv_dq2, dv_dv2);
        EXPECT_EQ(dv_dq2, dv_dq);
        EXPECT_EQ(dv_dv2, dv_dv);
        if (rf == ReferenceFrame::world) continue;
        frame_classical_acceleration_derivatives(m, d, fr, rf, cq, cv, ca);
        auto cls = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                       const Eigen::VectorXd& a) {
          forward_kinematics(m, dfd, q, v, a);
          return Eigen::VectorXd(frame_classical_acceleration(m, dfd, fr, rf));
        };
        EXPECT_LT(
            rel_error(cq, finite_differences(
                              [&](const Eigen::VectorXd& x) { return cls(x, s.v, s.a); }, s.q)),
            tol);
        EXPECT_LT(
            rel_error(cv, finite_differences(
                              [&](const Eigen::VectorXd& x) { return cls(s.q, x, s.a); }, s.v)),
            tol);
        EXPECT_LT(
            rel_error(ca, finite_differences(
                              [&](const Eigen::VectorXd& x) { return cls(s.q, s.v, x); }, s.a)),
            tol);
      }
      // frame_point_derivatives (one sweep for a contact point) against finite differences of
      // ṗ and p̈ in LOCAL_WORLD_ALIGNED, at the last frame and at one on a middle body.
      std::vector<FrameId> frames{fr};
      for (std::size_t k = 0; k < m.frames.size(); ++k) {
        if (m.frames[k].parent.value == std::max<std::size_t>(1, m.njoints() / 2)) {
          frames.push_back(FrameId{k});
          break;
        }
      }
      constexpr auto lwa = ReferenceFrame::local_world_aligned;
      for (FrameId f2 : frames) {
        Eigen::MatrixXd pq = Eigen::MatrixXd::Constant(3, nv, 7.0), aq = pq, av = pq;
        frame_point_derivatives(m, d, f2, pq, aq, av);
        auto pvel = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
          forward_kinematics(m, dfd, q, v);
          return Eigen::VectorXd(frame_velocity(m, dfd, f2, lwa).head<3>());
        };
        auto pacc = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
          forward_kinematics(m, dfd, q, v, s.a);
          return Eigen::VectorXd(frame_classical_acceleration(m, dfd, f2, lwa));
        };
        EXPECT_LT(rel_error(pq, finite_differences(
                                    [&](const Eigen::VectorXd& x) { return pvel(x, s.v); }, s.q)),
                  tol);
        EXPECT_LT(rel_error(aq, finite_differences(
                                    [&](const Eigen::VectorXd& x) { return pacc(x, s.v); }, s.q)),
                  tol);
        EXPECT_LT(rel_error(av, finite_differences(
                                    [&](const Eigen::VectorXd& x) { return pacc(s.q, x); }, s.v)),
                  tol);
      }
    }
  }
}

}  // namespace
}  // namespace ffmpc::multibody::test
