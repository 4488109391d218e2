// After Data is made, the algorithms allocate nothing (the MPC loop's zero-allocation test
// depends on it). Counts every heap allocation of this process while they run.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>

#include "test_models.hpp"

// Eigen allocates with malloc (not operator new): interpose glibc's allocator entry points.
namespace {
std::atomic<long> allocations{0};
std::atomic<bool> counting{false};
void count() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1);
}
}  // namespace

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  count();
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
int posix_memalign(void** p, std::size_t alignment, std::size_t n) {
  count();
  *p = __libc_memalign(alignment, n);
  return *p != nullptr ? 0 : 12;  // ENOMEM
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  count();
  return __libc_memalign(alignment, n);
}
}

namespace ffmpc::multibody::test {
namespace {

TEST(MultibodyAllocations, AlgorithmsAllocateNothingAfterData) {
  for (const LockedJoints& lock : {LockedJoints{}, LockedJoints{{"A7", 0.0}}}) {
    const Model m = iiwa(lock);
    Data d(m);
    const auto nv = m.nv;
    std::mt19937 rng(5);
    const Eigen::VectorXd q = random_vector(rng, m.nv), v = random_vector(rng, m.nv),
                          a = random_vector(rng, m.nv);
    const FrameId f = *m.frame_id("contact");
    const ExternalForce local{f, ReferenceFrame::local, Force::Ones()};
    const ExternalForce lwa{f, ReferenceFrame::local_world_aligned, Force::Ones()};
    Eigen::MatrixXd J(6, nv), A(6, nv), B(6, nv), C(6, nv), D(6, nv), E(6, nv);
    Eigen::MatrixXd c1(3, nv), c2(3, nv), c3(3, nv);
    allocations = 0;
    counting = true;
    forward_kinematics(m, d, q, v, a);
    update_frame_placements(m, d);
    compute_joint_jacobians_time_variation(m, d, q, v);
    frame_jacobian(m, d, f, ReferenceFrame::local_world_aligned, J);
    frame_jacobian_time_variation(m, d, f, ReferenceFrame::local, J);
    rnea(m, d, q, v, a);
    rnea(m, d, q, v, a, lwa);
    compute_generalized_gravity(m, d, q);
    nonlinear_effects(m, d, q, v);
    crba(m, d, q);
    aba(m, d, q, v, a);
    aba(m, d, q, v, a, local);
    compute_minverse(m, d, q);
    static_torque(m, d, q, lwa);
    compute_static_torque_derivatives(m, d, q, lwa);
    compute_rnea_derivatives(m, d, q, v, a, local);
    compute_aba_derivatives(m, d, q, v, a);
    compute_aba_derivatives(m, d, q, v, a, lwa);
    aba(m, d, q, v, a, lwa);
    compute_aba_derivatives_after_aba(m, d, lwa);
    aba(m, d, q, v, a);
    compute_aba_derivatives_after_aba(m, d);
    compute_kinematics_derivatives(m, d, q, v, a);
    frame_acceleration_derivatives(m, d, f, ReferenceFrame::local_world_aligned, A, B, C, D, E);
    frame_classical_acceleration_derivatives(m, d, f, ReferenceFrame::local_world_aligned, c1, c2,
                                             c3);
    frame_point_derivatives(m, d, f, c1, c2, c3);
    counting = false;
    EXPECT_EQ(allocations.load(), 0);
  }
}

}  // namespace
}  // namespace ffmpc::multibody::test
