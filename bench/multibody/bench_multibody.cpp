// Multibody kernels on the iiwa (Arg 7: full model, Arg 6: A7 locked at 0), cycling through a
// pool of random states drawn once, as in ../shared/reference/anchor_timings.md.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "ffmpc/multibody/multibody.hpp"

namespace {

using namespace ffmpc::multibody;

struct Fixture {
  Model model;
  FrameId contact;
  std::vector<Eigen::VectorXd> q, v, a, tau;
};

const Fixture& fixture(int dof) {
  static Fixture fixtures[2];
  Fixture& f = fixtures[dof == 6 ? 0 : 1];
  if (f.q.empty()) {
    LockedJoints lock;
    if (dof == 6) lock["A7"] = 0.0;
    auto m = load_urdf(FFMPC_SOURCE_DIR "/robots/iiwa14_ft_shell.urdf", lock);
    if (!m) {
      std::fprintf(stderr, "%s\n", m.error().to_string().c_str());
      std::exit(1);
    }
    f.model = std::move(*m);
    f.contact = *f.model.frame_id("contact");
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const auto n = f.model.nv;
    for (int i = 0; i < 1024; ++i) {
      Eigen::VectorXd q(n), v(n), a(n), t(n);
      for (Eigen::Index k = 0; k < n; ++k) {
        q[k] = 2.5 * u(rng);
        v[k] = 2.0 * u(rng);
        a[k] = 5.0 * u(rng);
        t[k] = 20.0 * u(rng);
      }
      f.q.push_back(q);
      f.v.push_back(v);
      f.a.push_back(a);
      f.tau.push_back(t);
    }
  }
  return f;
}

template <class Kernel>
void run(benchmark::State& state, Kernel&& kernel) {
  const Fixture& f = fixture(static_cast<int>(state.range(0)));
  Data data(f.model);
  std::size_t i = 0;
  for (auto _ : state) {
    kernel(f, data, i);
    benchmark::ClobberMemory();
    i = (i + 1) & 1023;
  }
}

void BM_FK(benchmark::State& state) {
  run(state, [](const Fixture& f, Data& d, std::size_t i) {
    forward_kinematics(f.model, d, f.q[i], f.v[i], f.a[i]);
  });
}

void BM_FrameJacobian(benchmark::State& state) {
  Eigen::MatrixXd J(6,
                    static_cast<Eigen::Index>(fixture(static_cast<int>(state.range(0))).model.nv));
  run(state, [&J](const Fixture& f, Data& d, std::size_t i) {
    compute_joint_jacobians(f.model, d, f.q[i]);
    frame_jacobian(f.model, d, f.contact, ReferenceFrame::local_world_aligned, J);
    benchmark::DoNotOptimize(J.data());
  });
}

void BM_RNEA(benchmark::State& state) {
  run(state, [](const Fixture& f, Data& d, std::size_t i) {
    benchmark::DoNotOptimize(rnea(f.model, d, f.q[i], f.v[i], f.a[i]).data());
  });
}

void BM_CRBA(benchmark::State& state) {
  run(state, [](const Fixture& f, Data& d, std::size_t i) {
    benchmark::DoNotOptimize(crba(f.model, d, f.q[i]).data());
  });
}

void BM_ABA(benchmark::State& state) {
  run(state, [](const Fixture& f, Data& d, std::size_t i) {
    benchmark::DoNotOptimize(aba(f.model, d, f.q[i], f.v[i], f.tau[i]).data());
  });
}

void BM_Minv(benchmark::State& state) {
  run(state, [](const Fixture& f, Data& d, std::size_t i) {
    benchmark::DoNotOptimize(compute_minverse(f.model, d, f.q[i]).data());
  });
}

void BM_RNEADerivatives(benchmark::State& state) {
  run(state, [](const Fixture& f, Data& d, std::size_t i) {
    compute_rnea_derivatives(f.model, d, f.q[i], f.v[i], f.a[i]);
    benchmark::DoNotOptimize(d.dtau_dq.data());
  });
}

void BM_ABADerivatives(benchmark::State& state) {
  run(state, [](const Fixture& f, Data& d, std::size_t i) {
    compute_aba_derivatives(f.model, d, f.q[i], f.v[i], f.tau[i]);
    benchmark::DoNotOptimize(d.ddq_dq.data());
  });
}

// What the analytic derivatives replace: forward differences of ABA in q, v and τ
// (3 nv + 1 ABA calls), preallocated.
void BM_ABADerivativesFiniteDiff(benchmark::State& state) {
  const Fixture& fx = fixture(static_cast<int>(state.range(0)));
  const auto n = fx.model.nv;
  Eigen::VectorXd x(n), ddq0(n);
  Eigen::MatrixXd dq(n, n), dv(n, n), dt(n, n);
  run(state, [&](const Fixture& f, Data& d, std::size_t i) {
    constexpr double h = 1e-8;
    ddq0 = aba(f.model, d, f.q[i], f.v[i], f.tau[i]);
    for (Eigen::Index k = 0; k < n; ++k) {
      x = f.q[i];
      x[k] += h;
      dq.col(k) = (aba(f.model, d, x, f.v[i], f.tau[i]) - ddq0) / h;
      x = f.v[i];
      x[k] += h;
      dv.col(k) = (aba(f.model, d, f.q[i], x, f.tau[i]) - ddq0) / h;
      x = f.tau[i];
      x[k] += h;
      dt.col(k) = (aba(f.model, d, f.q[i], f.v[i], x) - ddq0) / h;
    }
    benchmark::DoNotOptimize(dq.data());
    benchmark::DoNotOptimize(dv.data());
    benchmark::DoNotOptimize(dt.data());
  });
}

void BM_FrameAccelerationDerivatives(benchmark::State& state) {
  const auto n = static_cast<Eigen::Index>(fixture(static_cast<int>(state.range(0))).model.nv);
  Eigen::MatrixXd v_q(6, n), v_v(6, n), a_q(6, n), a_v(6, n), a_a(6, n);
  run(state, [&](const Fixture& f, Data& d, std::size_t i) {
    compute_kinematics_derivatives(f.model, d, f.q[i], f.v[i], f.a[i]);
    frame_acceleration_derivatives(f.model, d, f.contact, ReferenceFrame::local_world_aligned, v_q,
                                   v_v, a_q, a_v, a_a);
    benchmark::DoNotOptimize(a_q.data());
  });
}

// force_feedback's per-node sequence: aba with the contact force held in LOCAL_WORLD_ALIGNED
// (calc), then the derivatives from aba's results (calc_diff).
ExternalForce contact_force(const Fixture& f) {
  return {f.contact, ReferenceFrame::local_world_aligned,
          (Force() << 1.0, -2.0, 50.0, 0.0, 0.0, 0.0).finished()};
}

void BM_ABAWithForce(benchmark::State& state) {
  const ExternalForce force = contact_force(fixture(static_cast<int>(state.range(0))));
  run(state, [&force](const Fixture& f, Data& d, std::size_t i) {
    benchmark::DoNotOptimize(aba(f.model, d, f.q[i], f.v[i], f.tau[i], force).data());
  });
}

void BM_ABADerivativesAfterABAWithForce(benchmark::State& state) {
  const ExternalForce force = contact_force(fixture(static_cast<int>(state.range(0))));
  run(state, [&force](const Fixture& f, Data& d, std::size_t i) {
    aba(f.model, d, f.q[i], f.v[i], f.tau[i], force);
    compute_aba_derivatives_after_aba(f.model, d, force);
    benchmark::DoNotOptimize(d.ddq_dq.data());
  });
}

// The contact point's and the frame velocity's derivatives on aba's kinematics (the Jacobian-
// like sweeps of force_feedback's calc_diff and of the ee_velocity cost), after one aba.
void BM_FramePointDerivatives(benchmark::State& state) {
  const Fixture& fx = fixture(static_cast<int>(state.range(0)));
  const auto n = fx.model.nv;
  Eigen::MatrixXd p_q(3, n), a_q(3, n), a_v(3, n);
  Data d(fx.model);
  aba(fx.model, d, fx.q[0], fx.v[0], fx.tau[0]);
  for (auto _ : state) {
    frame_point_derivatives(fx.model, d, fx.contact, p_q, a_q, a_v);
    benchmark::DoNotOptimize(a_q.data());
    benchmark::ClobberMemory();
  }
}

void BM_FrameVelocityDerivatives(benchmark::State& state) {
  const Fixture& fx = fixture(static_cast<int>(state.range(0)));
  const auto n = fx.model.nv;
  Eigen::MatrixXd v_q(6, n), v_v(6, n);
  Data d(fx.model);
  aba(fx.model, d, fx.q[0], fx.v[0], fx.tau[0]);
  for (auto _ : state) {
    frame_velocity_derivatives(fx.model, d, fx.contact, ReferenceFrame::local_world_aligned, v_q,
                               v_v);
    benchmark::DoNotOptimize(v_q.data());
    benchmark::ClobberMemory();
  }
}

void BM_FrameJacobianOnly(benchmark::State& state) {
  const Fixture& fx = fixture(static_cast<int>(state.range(0)));
  Eigen::MatrixXd J(6, fx.model.nv);
  Data d(fx.model);
  aba(fx.model, d, fx.q[0], fx.v[0], fx.tau[0]);
  for (auto _ : state) {
    frame_jacobian(fx.model, d, fx.contact, ReferenceFrame::local_world_aligned, J);
    benchmark::DoNotOptimize(J.data());
    benchmark::ClobberMemory();
  }
}

}  // namespace

BENCHMARK(BM_FK)->Arg(6)->Arg(7);
BENCHMARK(BM_FrameJacobian)->Arg(6)->Arg(7);
BENCHMARK(BM_RNEA)->Arg(6)->Arg(7);
BENCHMARK(BM_CRBA)->Arg(6)->Arg(7);
BENCHMARK(BM_ABA)->Arg(6)->Arg(7);
BENCHMARK(BM_Minv)->Arg(6)->Arg(7);
BENCHMARK(BM_RNEADerivatives)->Arg(6)->Arg(7);
BENCHMARK(BM_ABADerivatives)->Arg(6)->Arg(7);
BENCHMARK(BM_ABADerivativesFiniteDiff)->Arg(6)->Arg(7);
BENCHMARK(BM_FrameAccelerationDerivatives)->Arg(6)->Arg(7);
BENCHMARK(BM_ABAWithForce)->Arg(6)->Arg(7);
BENCHMARK(BM_ABADerivativesAfterABAWithForce)->Arg(6)->Arg(7);
BENCHMARK(BM_FramePointDerivatives)->Arg(6)->Arg(7);
BENCHMARK(BM_FrameVelocityDerivatives)->Arg(6)->Arg(7);
BENCHMARK(BM_FrameJacobianOnly)->Arg(6)->Arg(7);

BENCHMARK_MAIN();
