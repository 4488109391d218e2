// Identities of the rigid-body algorithms on the iiwa and on random chains and trees.

#include <gtest/gtest.h>

#include <numbers>

#include "test_models.hpp"

namespace ffmpc::multibody::test {
namespace {

std::vector<Case> cases() {
  return model_cases(100u, {{8, 7u}, {12, 8u}});
}

TEST(MultibodyDynamics, GravityOfTheIiwaMatchesTheReference) {
  const Model m = iiwa();
  Data d(m);
  Eigen::VectorXd q(7);
  q << 0, std::numbers::pi / 3, 0, -1.1344640137963142, 0.2, std::numbers::pi / 4, 0;
  Eigen::VectorXd expected(7);
  expected << 0, -64.26, -1.17, 20.79, -0.99, -0.06, 0;
  const Eigen::VectorXd g = compute_generalized_gravity(m, d, q);
  EXPECT_LT((g - expected).cwiseAbs().maxCoeff(), 0.005) << g.transpose();
}

TEST(MultibodyDynamics, Identities) {
  for (Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const Model& m = c.model;
    Data d(m);
    std::mt19937 rng(42);
    const FrameId f = last_frame(m);
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd q = random_vector(rng, m.nq, 3.0);
      const Eigen::VectorXd v = random_vector(rng, m.nv, 2.0);
      const Eigen::VectorXd a = random_vector(rng, m.nv, 2.0);
      const Eigen::VectorXd tau_rnea = rnea(m, d, q, v, a);
      // M symmetric positive definite, and M a = RNEA(q, v, a) - RNEA(q, v, 0).
      const Eigen::MatrixXd M = crba(m, d, q);
      EXPECT_LT(rel_error(M, Eigen::MatrixXd(M.transpose())), 1e-14);
      EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(M).info(), Eigen::Success);
      const Eigen::VectorXd h = nonlinear_effects(m, d, q, v);
      EXPECT_LT(rel_error(Eigen::VectorXd(M * a + h), tau_rnea), 1e-11);
      const Eigen::VectorXd g = compute_generalized_gravity(m, d, q);
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(m.nv);
      EXPECT_LT(rel_error(g, Eigen::VectorXd(rnea(m, d, q, zero, zero))), 1e-14);
      // ABA(q, v, RNEA(q, v, a)) = a.
      EXPECT_LT(rel_error(Eigen::VectorXd(aba(m, d, q, v, tau_rnea)), a), 1e-9);
      // M⁻¹ M = I.
      const Eigen::MatrixXd Minv = compute_minverse(m, d, q);
      const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(M.rows(), M.cols());
      EXPECT_LT(rel_error(Eigen::MatrixXd(Minv * M), I), 1e-9);
      // Frame velocity = J v in every reference frame; classical acceleration = J a + dJ v.
      forward_kinematics(m, d, q, v, a);
      compute_joint_jacobians_time_variation(m, d, q, v);
      Eigen::MatrixXd J(6, m.nv), dJ(6, m.nv);
      for (ReferenceFrame rf :
           {ReferenceFrame::local, ReferenceFrame::world, ReferenceFrame::local_world_aligned}) {
        frame_jacobian(m, d, f, rf, J);
        frame_jacobian_time_variation(m, d, f, rf, dJ);
        EXPECT_LT(rel_error(Motion(J * v), frame_velocity(m, d, f, rf)), 1e-12);
        // J a + dJ v = d/dt (J v): the spatial acceleration in LOCAL and WORLD; in
        // LOCAL_WORLD_ALIGNED it is the classical acceleration of the origin (and the angular one).
        Motion expected = frame_acceleration(m, d, f, rf);
        if (rf == ReferenceFrame::local_world_aligned) {
          expected.head<3>() = frame_classical_acceleration(m, d, f, rf);
        }
        EXPECT_LT(rel_error(Motion(J * a + dJ * v), expected), 1e-11);
      }
      // Classical acceleration of the frame origin = d/dt of its velocity (finite differences
      // along the motion).
      {
        const double dt = 1e-6;
        auto point_velocity = [&](double t) {
          Data dd(m);
          const Eigen::VectorXd qt = q + v * t + 0.5 * a * t * t;
          const Eigen::VectorXd vt = v + a * t;
          forward_kinematics(m, dd, qt, vt);
          return Eigen::Vector3d(
              frame_velocity(m, dd, f, ReferenceFrame::local_world_aligned).head<3>());
        };
        const Eigen::Vector3d fd = (point_velocity(dt) - point_velocity(-dt)) / (2 * dt);
        forward_kinematics(m, d, q, v, a);
        EXPECT_LT(
            rel_error(frame_classical_acceleration(m, d, f, ReferenceFrame::local_world_aligned),
                      fd),
            1e-6);
      }
      // External force: RNEA subtracts Jᵀλ, ABA adds it, the static torque is g - Jᵀλ.
      for (ReferenceFrame rf : {ReferenceFrame::local, ReferenceFrame::local_world_aligned}) {
        ExternalForce force{f, rf, Force::Zero()};
        force.wrench = Eigen::Matrix<double, 6, 1>::Random() * 10.0;
        compute_joint_jacobians(m, d, q);
        frame_jacobian(m, d, f, rf, J);
        const Eigen::VectorXd jtl = J.transpose() * force.wrench;
        EXPECT_LT(
            rel_error(Eigen::VectorXd(rnea(m, d, q, v, a, force)), Eigen::VectorXd(tau_rnea - jtl)),
            1e-12);
        EXPECT_LT(
            rel_error(Eigen::VectorXd(static_torque(m, d, q, force)), Eigen::VectorXd(g - jtl)),
            1e-12);
        const Eigen::VectorXd ddq = aba(m, d, q, v, tau_rnea, force);
        EXPECT_LT(rel_error(ddq, Eigen::VectorXd(a + M.llt().solve(jtl))), 1e-9);
        // ABA, its derivatives and RNEA leave the kinematics of (q, v, q̈) in data, as
        // forward_kinematics does: the frame quantities read from it agree.
        Data dk(m);
        forward_kinematics(m, dk, q, v, ddq);
        for (int pass = 0; pass < 3; ++pass) {
          if (pass == 0) {
            aba(m, d, q, v, tau_rnea, force);
          } else if (pass == 1) {
            compute_aba_derivatives(m, d, q, v, tau_rnea, force);
          } else {
            rnea(m, d, q, v, ddq, force);  // RNEA too (at a = q̈)
          }
          const SE3 pd = update_frame_placement(m, d, f);
          const SE3 pk = update_frame_placement(m, dk, f);
          EXPECT_LT(rel_error(pd.translation, pk.translation), 1e-12);
          EXPECT_LT((pd.rotation - pk.rotation).cwiseAbs().maxCoeff(), 1e-12);
          for (ReferenceFrame r2 : {ReferenceFrame::local, ReferenceFrame::world,
                                    ReferenceFrame::local_world_aligned}) {
            EXPECT_LT(rel_error(frame_velocity(m, d, f, r2), frame_velocity(m, dk, f, r2)), 1e-12);
            EXPECT_LT(rel_error(frame_acceleration(m, d, f, r2), frame_acceleration(m, dk, f, r2)),
                      1e-12);
          }
        }
      }
    }
  }
}

TEST(MultibodyDynamics, FramePlacementsAndKinematicsAgree) {
  const Model m = iiwa();
  Data d(m);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  forward_kinematics(m, d, q);
  update_frame_placements(m, d);
  const FrameId contact = *m.frame_id("contact");
  // Upright arm: A2 at 0.36 m, A4 0.42 m above, A6 0.40 m above, L7 0.081 m further, the
  // shell flange 0.045 m beyond L7 (0.126 m from A6) and the contact 0.115 m beyond L7.
  const Vector3 p = frame_placement(d, contact).translation;
  EXPECT_NEAR(p.x(), 0.0, 1e-6);
  EXPECT_NEAR(p.y(), 0.0, 1e-6);
  EXPECT_NEAR(p.z(), 0.36 + 0.42 + 0.40 + 0.081 + 0.115, 1e-6);
  EXPECT_NEAR(d.oMi[7].translation.z(), 0.36 + 0.42 + 0.40 + 0.081, 1e-6);
  EXPECT_TRUE(update_frame_placement(m, d, contact).translation.isApprox(p));
}

}  // namespace
}  // namespace ffmpc::multibody::test
