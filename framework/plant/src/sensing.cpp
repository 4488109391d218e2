#include "ffmpc/plant/sensing.hpp"

#include <cassert>

namespace ffmpc::plant {

SensingModel::SensingModel(const SensingSettings& settings, int nq, int nv)
    : settings_(settings),
      nq_(nq),
      nv_(nv),
      delay_(settings.delay_cycles, nq + nv + 6),
      sample_(nq + nv + 6) {
  assert(settings.delay_cycles >= 0);
}

void SensingModel::pack(const PlantState& state) {
  assert(state.q.size() == nq_ && state.v.size() == nv_);
  sample_.head(nq_) = state.q;
  sample_.segment(nq_, nv_) = state.v;
  sample_.segment<3>(nq_ + nv_) = state.sensed_force.value_or(state.contact_force);
  sample_.tail<3>() = state.force_axis;
}

void SensingModel::unpack_with_noise(const Eigen::VectorXd& delayed, double time, Rng& rng,
                                     Measurement& out) const {
  out.time = time;
  out.q = delayed.head(nq_);
  out.v = delayed.segment(nq_, nv_);
  out.contact_force = delayed.segment<3>(nq_ + nv_);
  if (settings_.state_noise) {
    for (int i = 0; i < nq_; ++i) out.q[i] += settings_.state_noise->sigma_q * rng.normal();
    for (int i = 0; i < nv_; ++i) out.v[i] += settings_.state_noise->sigma_v * rng.normal();
  }
  if (settings_.force_noise) {
    for (int i = 0; i < 3; ++i) out.contact_force[i] += settings_.force_noise->sigma * rng.normal();
  }
  // The scalar is the projection of the noisy vector: its noise has the same σ for a unit axis.
  out.normal_force = delayed.tail<3>().dot(out.contact_force);
}

void SensingModel::reset(const PlantState& initial, Rng& rng, Measurement& out) {
  pack(initial);
  delay_.fill(sample_);
  out.tau.setZero(nv_);
  unpack_with_noise(sample_, initial.time, rng, out);
}

void SensingModel::sense(const PlantState& state, Rng& rng, Measurement& out) {
  pack(state);
  unpack_with_noise(delay_.push(sample_), state.time, rng, out);
}

}  // namespace ffmpc::plant
